"""The OpenGL backend MuJoCo renders offscreen with: ``MUJOCO_GL`` as the user set it, else EGL, else OSMesa.

MuJoCo picks its backend when it is first imported, so :func:`choose_backend` must run before anything imports
``mujoco`` (the CLI calls it first thing for every command that renders). Each candidate is tried in a child
process (a failed GL initialisation can take its process down), once per process.
"""

from __future__ import annotations

import os
import subprocess
import sys
from functools import cache

from aeroarm.errors import InputError

CANDIDATES = ("egl", "osmesa")
_PROBE = ("import mujoco; r = mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8); "
          "r.render(); r.close()")


def _works(backend: str) -> bool:
    env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
    try:
        return subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, timeout=60).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


@cache
def choose_backend() -> str:
    """Set ``MUJOCO_GL`` (and PyOpenGL's platform) to a backend that renders here and return it; an
    :class:`InputError` when none does. A backend the user set is kept (and checked)."""
    chosen = os.environ.get("MUJOCO_GL")
    candidates = (chosen,) if chosen else CANDIDATES
    if "mujoco" in sys.modules and not chosen:
        raise InputError("rendering: mujoco was imported before a backend was chosen; set MUJOCO_GL=egl (or "
                         "osmesa) in the environment")
    for backend in candidates:
        if _works(backend):
            os.environ["MUJOCO_GL"] = backend
            if backend in CANDIDATES:
                os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            return backend
    if chosen:
        raise InputError(f"rendering: MUJOCO_GL={chosen} cannot render offscreen here; unset it to try "
                         f"{' then '.join(CANDIDATES)}")
    raise InputError("rendering: no offscreen OpenGL backend works here (tried EGL and OSMesa); install Mesa's EGL "
                     "(e.g. libegl1) or OSMesa (libosmesa6)")
