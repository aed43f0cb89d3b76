"""An effect of one's own, defined here and nowhere in the package, runs through aeroarm.simulate: the plant gets
its force, the log its columns, and the controller answers it as physics says it must."""

from __future__ import annotations

import numpy as np

import aeroarm
from aeroarm.world.effect import Effect
from aeroarm.world.plant_access import PlantAccess

PULL_N = 3.0
FROM_S = 0.5


class Tether(Effect):
    """A tether that pulls the base straight down with PULL_N from FROM_S on (unknown to the controller)."""

    on_plant = True

    def __init__(self) -> None:
        self.tension = 0.0

    def act(self, plant: PlantAccess, t: float) -> None:
        self.tension = PULL_N if t >= FROM_S else 0.0
        plant.add_wrench(plant.base, np.array([0.0, 0.0, -self.tension]))

    def columns(self) -> dict[str, float]:
        return {"tether_tension_N": self.tension}


def test_an_effect_of_ones_own_acts_on_the_plant_and_is_logged() -> None:
    scenario = aeroarm.load_scenario("s1-setpoint", ["duration_s=6", "reference.base.segments=[]",
                                                     "reference.end_effector.segments=[]", "reference.yaw.segments=[]"])
    free = aeroarm.simulate(scenario)
    pulled = aeroarm.simulate(scenario, effects=[Tether()])
    assert free.status == pulled.status == "ok"
    a, time = pulled.arrays, pulled.arrays["time"]
    during = time > FROM_S + 0.01
    np.testing.assert_array_equal(a["tether_tension_N"][during], PULL_N)
    np.testing.assert_array_equal(a["tether_tension_N"][time < FROM_S - 0.01], 0.0)
    np.testing.assert_allclose(a["disturbance_force_base"][during], [[0.0, 0.0, -PULL_N]] * int(during.sum()))
    assert "tether_tension_N" not in free.arrays and "disturbance_force_base" not in free.arrays
    # The vehicle sags, and its integral makes up the pull: 3 N more total thrust at the end than in free hover.
    assert pulled.metrics["peak_base_error_m"] > free.metrics["peak_base_error_m"] + 1e-3
    extra = a["thrusts"][-1].sum() - free.arrays["thrusts"][-1].sum()
    assert abs(extra - PULL_N) < 0.05 * PULL_N, extra
    assert pulled.metrics["final_base_error_m"] < 0.01
