"""aeroarm from Python: load a bundled scenario, change it, run it with two controllers and with a controller of
one's own, and read metrics and log arrays back.

    python examples/api_quickstart.py [OUT_DIR]

Runs three 6 s simulations of s2-tracking (about 10 s in all); with OUT_DIR the first is also written there as a
run directory (config.yaml, log.h5, metrics.json, figures/).
"""

from __future__ import annotations

import sys

import numpy as np

import aeroarm
from aeroarm.control.factory import make_controller
from aeroarm.model import ControllerModel


def main(out: str | None = None) -> None:
    # Any field can be changed with the same key=value overrides as `aeroarm run --set`.
    scenario = aeroarm.load_scenario("s2-tracking", ["duration_s=6", "controller.profile=tuned"])
    paper_qp = aeroarm.simulate(scenario, out=out)
    geometric = aeroarm.simulate("s2-tracking", ["duration_s=6", "controller.type=geometric"])

    # A controller of one's own: here the QP controller without its integral, built on the run's controller model.
    def no_integral(scenario, setup):
        config = scenario.controller.model_copy(update={"integral": False})
        return make_controller(config, ControllerModel(setup.model), scenario.control_period)

    custom = aeroarm.simulate(scenario, controller=no_integral)

    for label, result in (("wbc-qp, tuned", paper_qp), ("geometric", geometric), ("custom: no integral", custom)):
        rmse = np.round(1e3 * np.array(result.metrics.rmse_base_m), 2)  # a typed record (also by metrics.json's keys)
        print(f"{label:<20} {result.status:<4} {result.metrics.controller.name:<24} base RMSE {rmse} mm")
    a = paper_qp.arrays  # one row per control step; frames and units in aeroarm.conventions
    error = np.linalg.norm(a["ref_base_position"] - a["base_position"], axis=1)
    print(f"{len(a['time'])} control steps, largest base error {1e3 * error.max():.1f} mm at t = "
          f"{a['time'][error.argmax()]:.2f} s")
    if out is not None:
        print(f"written to {paper_qp.directory}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
