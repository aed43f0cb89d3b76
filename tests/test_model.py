"""Controller model (Pinocchio, paper nu) against the MuJoCo plant and against the math (docs/model.md)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aeroarm.conventions import velocity_transform
from aeroarm.model import ControllerModel
from aeroarm.model.check import TOLERANCES, advance, check_model, mass_matrix_rate_residual, random_state
from aeroarm.model.dynamics import pinocchio_configuration
from aeroarm.robot import paper_uncertainty


def test_unperturbed_model_agrees_with_plant_on_100_random_states(robot) -> None:
    report = check_model(robot, n_states=100, seed=7)
    for key, tolerance in TOLERANCES.items():
        assert report.errors[key] <= tolerance, key


def test_mass_matrix_symmetric_positive_definite(robot, rng) -> None:
    model = ControllerModel(robot)
    for _ in range(20):
        m = model.evaluate(random_state(robot, rng)).mass
        np.testing.assert_allclose(m, m.T, atol=1e-15)
        assert np.linalg.eigvalsh(m).min() > 0.0


def test_dropping_the_t_m_tdot_term_breaks_mdot_property(robot, rng) -> None:
    """The T M Tdot^T term of C' is needed for Mdot = C + C^T (closed loop hides it, this test does not)."""
    model = ControllerModel(robot)
    state = random_state(robot, rng, speed=2.0)
    terms = model.evaluate(state)
    assert mass_matrix_rate_residual(model, state, terms.coriolis) < 1e-6
    q_pin = pinocchio_configuration(state)
    t = velocity_transform(state.rotation, robot.n_joints)
    c_pin = pin.computeCoriolisMatrix(model.model, model.data, q_pin, t.T @ state.nu)
    assert mass_matrix_rate_residual(model, state, t @ c_pin @ t.T) > 1e-2


def test_inverse_dynamics_matches_m_c_g(robot, rng) -> None:
    """T5.2: M' nu_dot + C' nu + G' equals T rnea(q, T^T nu, T^T nu_dot + Tdot^T nu)."""
    model = ControllerModel(robot)
    for _ in range(10):
        state = random_state(robot, rng)
        nu_dot = rng.normal(size=11)
        terms = model.evaluate(state)
        expected = terms.mass @ nu_dot + terms.coriolis @ state.nu + terms.gravity
        np.testing.assert_allclose(model.inverse_dynamics(state, nu_dot), expected, atol=1e-10)


def test_pinocchio_free_flyer_velocity_conversion(robot, rng) -> None:
    """v_pin = T^T nu: integrating Pinocchio's configuration along v_pin moves p_B by dt * pdot (world)."""
    model = ControllerModel(robot)
    state = random_state(robot, rng)
    dt = 1e-7
    v_pin = velocity_transform(state.rotation, robot.n_joints).T @ state.nu
    q_next = pin.integrate(model.model, pinocchio_configuration(state), v_pin * dt)
    np.testing.assert_allclose((q_next[0:3] - state.position) / dt, state.linear_velocity, rtol=1e-6)
    q_expected = pinocchio_configuration(advance(state, state.nu, dt))
    np.testing.assert_allclose(q_next, q_expected, atol=1e-12)


def test_model_matches_pinocchio_urdf_parser(robot, rng) -> None:
    """Our description-built model equals the one Pinocchio's own URDF parser makes from the same file."""
    urdf = robot.source.parent / "robot.urdf"
    reference = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    ours = ControllerModel(robot).model
    q = pinocchio_configuration(random_state(robot, rng))
    v = rng.normal(size=11)
    m_ref = pin.crba(reference, reference.createData(), q)
    m_ours = pin.crba(ours, ours.createData(), q)
    np.testing.assert_allclose(np.triu(m_ours), np.triu(m_ref), atol=1e-12)
    np.testing.assert_allclose(pin.rnea(ours, ours.createData(), q, v, 0 * v),
                               pin.rnea(reference, reference.createData(), q, v, 0 * v), atol=1e-12)


def test_end_effector_base_frame_terms(robot, rng) -> None:
    """p_E^B, J_E^B against the plant; Jdot q̇ against finite differences of J_E^B along q̇."""
    from aeroarm.plant import MujocoPlant

    model = ControllerModel(robot)
    plant = MujocoPlant(robot)
    for _ in range(10):
        state = random_state(robot, rng)
        truth = plant.reset(state)
        terms = model.evaluate(state)
        np.testing.assert_allclose(terms.ee_position_base, truth.ee_position_base, atol=1e-12)
        np.testing.assert_allclose(terms.ee_jacobian_base, state.rotation.T @ plant.ee_jacobian()[:, 6:], atol=1e-12)
        eps = 1e-6
        _, j_plus, _ = model.arm_kinematics(state.q + eps * state.dq, state.dq)
        _, j_minus, _ = model.arm_kinematics(state.q - eps * state.dq, state.dq)
        np.testing.assert_allclose(terms.ee_drift_base, (j_plus - j_minus) / (2 * eps) @ state.dq, atol=1e-7)


def test_home_posture_end_effector(robot) -> None:
    p_e, _, _ = ControllerModel(robot).arm_kinematics(robot.airframe.home_posture, np.zeros(5))
    np.testing.assert_allclose(p_e, [0.30, 0.0, -0.30], atol=0.01)


def test_perturbed_model_total_mass(robot, rng) -> None:
    """The translational block of the paper-uncertainty model's M is (m_base + 0.9 m_arm) I at any state."""
    state = random_state(robot, rng)
    perturbed = ControllerModel(paper_uncertainty(robot)).evaluate(state).mass
    expected = robot.link(robot.base_link).inertial.mass + 0.9 * robot.mass_of(robot.arm_links)
    np.testing.assert_allclose(perturbed[0:3, 0:3], expected * np.eye(3), atol=1e-12)


def test_inverse_kinematics_finds_reachable_and_rejects_far_targets(robot) -> None:
    from aeroarm.model.inverse_kinematics import closest_configuration

    model = ControllerModel(robot)
    rng = np.random.default_rng(5)
    home = robot.airframe.home_posture
    zero = np.zeros(robot.n_joints)
    for _ in range(5):
        q = rng.uniform(robot.q_min, robot.q_max)
        target = model.arm_kinematics(q, zero)[0]
        solution = closest_configuration(model, target, robot.q_min, robot.q_max, [home])
        assert solution.distance_m < 1e-7
        assert np.all(solution.q >= robot.q_min) and np.all(solution.q <= robot.q_max)
        np.testing.assert_allclose(model.arm_kinematics(solution.q, zero)[0], target, atol=1e-7)
    reach = max(np.linalg.norm(model.arm_kinematics(rng.uniform(robot.q_min, robot.q_max), zero)[0])
                for _ in range(200))
    far = np.array([0.0, 0.0, -(reach + 1.0)])
    assert closest_configuration(model, far, robot.q_min, robot.q_max, [home]).distance_m > 0.9
    # Out of reach, the distance reported is (up to 1 mm) the smallest over 20000 random configurations, and is
    # met by the configuration returned.
    samples = np.array([model.arm_kinematics(q, zero)[0] for q in rng.uniform(robot.q_min, robot.q_max, (20000, 5))])
    for target in (np.array([0.5, 0.0, -0.1]), np.array([0.0, 0.0, -0.2]), np.array([0.1, -0.4, 0.1])):
        solution = closest_configuration(model, target, robot.q_min, robot.q_max, [home])
        sampled = float(np.linalg.norm(samples - target, axis=1).min())
        assert sampled > 0.01  # out of reach
        assert solution.distance_m <= sampled + 1e-3
        assert solution.distance_m == pytest.approx(np.linalg.norm(model.arm_kinematics(solution.q, zero)[0] - target))
