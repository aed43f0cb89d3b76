"""Run outputs: HDF5 logs (figures and reports follow)."""
