"""Seeing runs: a logged run replayed into the plant's MuJoCo model (no re-simulation), rendered offscreen to MP4
or shown in MuJoCo's viewer."""
