"""Plant-vs-model agreement on random states (the `aeroarm model check` command).

Two independent pictures of the same robot are compared: MuJoCo (the plant) and Pinocchio (the controller's
model, transformed to the paper's nu). Errors are maxima over the sampled states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, GRAVITY, JOINTS, Matrix, Vector, quat_wxyz_to_matrix, so3_exp
from aeroarm.model.dynamics import ControllerModel
from aeroarm.model.hover import static_hover_command
from aeroarm.plant.mujoco_plant import MujocoPlant, warnings_reported
from aeroarm.robot.description import RobotDescription
from aeroarm.state import RobotState

TOLERANCES = {
    "mass_matrix_rel": 1e-9,
    "bias_force_rel": 1e-9,
    "ee_position_m": 1e-12,
    "ee_jacobian": 1e-9,
    "mdot_residual_rel": 1e-6,
}


def random_state(description: RobotDescription, rng: np.random.Generator, speed: float = 1.0) -> RobotState:
    """q uniform within the joint limits (±pi for continuous joints), uniform random attitude,
    position in a 2 m cube, nu ~ N(0, speed^2)."""
    low = np.where(np.isfinite(description.q_min), description.q_min, -np.pi)
    high = np.where(np.isfinite(description.q_max), description.q_max, np.pi)
    return RobotState(
        position=rng.uniform(-1.0, 1.0, 3),
        rotation=quat_wxyz_to_matrix(rng.normal(size=4)),
        nu=speed * rng.normal(size=6 + description.n_joints),
        q=rng.uniform(low, high),
    )


def advance(state: RobotState, velocity: Vector, dt: float) -> RobotState:
    """Configuration moved along ``velocity`` (paper nu) for ``dt``: p += dt pdot, R <- R Exp(dt omega),
    q += dt qdot; nu unchanged."""
    return RobotState(
        position=state.position + dt * velocity[BASE_LINEAR],
        rotation=state.rotation @ so3_exp(dt * velocity[BASE_ANGULAR]),
        nu=state.nu,
        q=state.q + dt * velocity[JOINTS],
    )


def mass_matrix_rate_residual(model: ControllerModel, state: RobotState, coriolis: Matrix, eps: float = 1e-6) -> float:
    """max|Mdot - (C + C^T)| / max|Mdot|, with Mdot by central finite differences along nu."""
    m_plus = model.evaluate(advance(state, state.nu, eps)).mass
    m_minus = model.evaluate(advance(state, state.nu, -eps)).mass
    m_dot = (m_plus - m_minus) / (2.0 * eps)
    return float(np.abs(m_dot - (coriolis + coriolis.T)).max() / max(np.abs(m_dot).max(), 1e-12))


@dataclass(frozen=True)
class CheckReport:
    robot: str
    total_mass_kg: float
    hover_thrusts_N: list[float]
    thrust_to_weight: float
    n_states: int
    errors: dict[str, float]
    tolerances: dict[str, float]

    @property
    def ok(self) -> bool:
        return all(self.errors[k] <= self.tolerances[k] for k in self.tolerances)

    def as_dict(self) -> dict:
        return {
            "robot": self.robot,
            "total_mass_kg": self.total_mass_kg,
            "hover_thrusts_N": self.hover_thrusts_N,
            "thrust_to_weight": self.thrust_to_weight,
            "n_states": self.n_states,
            "errors": self.errors,
            "tolerances": self.tolerances,
            "ok": self.ok,
        }


def check_model(description: RobotDescription, n_states: int = 100, seed: int = 0) -> CheckReport:
    """Compare M, C nu + G, end-effector position and Jacobian of plant and model on random states."""
    plant = MujocoPlant(description)
    model = ControllerModel(description)
    rng = np.random.default_rng(seed)
    with warnings_reported():  # reported by the errors, never printed
        errors = _worst_errors(plant, model, description, rng, n_states)
    home = RobotState(np.zeros(3), np.eye(3), np.zeros(6 + description.n_joints), description.airframe.home_posture)
    hover, _ = static_hover_command(model, home)
    airframe = description.airframe
    return CheckReport(
        robot=str(description.source or description.name),
        total_mass_kg=description.total_mass,
        hover_thrusts_N=[float(f) for f in hover],
        thrust_to_weight=len(airframe.rotors) * airframe.thrust_max / (description.total_mass * GRAVITY),
        n_states=n_states,
        errors=errors,
        tolerances=dict(TOLERANCES),
    )


def _worst_errors(plant: MujocoPlant, model: ControllerModel, description: RobotDescription,
                  rng: np.random.Generator, n_states: int) -> dict[str, float]:
    """The largest plant-vs-model differences over ``n_states`` random states (keys of TOLERANCES)."""
    errors = dict.fromkeys(TOLERANCES, 0.0)
    for _ in range(n_states):
        state = random_state(description, rng)
        plant.reset(state)
        terms = model.evaluate(state)
        m_plant = plant.mass_matrix()
        bias_plant = plant.bias_force()
        ee_position, ee_jacobian = model.ee_world(state)
        current = {
            "mass_matrix_rel": np.abs(terms.mass - m_plant).max() / np.abs(m_plant).max(),
            "bias_force_rel": np.abs(terms.coriolis @ state.nu + terms.gravity - bias_plant).max()
            / max(np.abs(bias_plant).max(), 1.0),
            "ee_position_m": np.abs(ee_position - plant.observe().ee_position).max(),
            "ee_jacobian": np.abs(ee_jacobian - plant.ee_jacobian()).max(),
            "mdot_residual_rel": mass_matrix_rate_residual(model, state, terms.coriolis),
        }
        errors = {k: max(errors[k], float(v)) for k, v in current.items()}
    return errors
