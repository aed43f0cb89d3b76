"""Experiments: runs written to run directories, the paper's reproduction and controller comparisons. This layer
sits above the simulation (:mod:`aeroarm.sim`) and the files (:mod:`aeroarm.io`), which do not import it."""
