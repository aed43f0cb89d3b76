"""Surfaces in the world and the robot's collision shapes: only the tool may touch a surface, any other shape
touching one is a strike with its time; without surfaces the plant is the free-flight model it was; the shapes add
no mass; a closed-loop flight into a box ends failed naming the rotor, and a surface out of reach changes nothing."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from aeroarm.plant import MujocoPlant
from aeroarm.sim.runner import run
from aeroarm.sim.scenario import load_scenario
from aeroarm.state import RobotState
from aeroarm.viz.scene import visual_model
from aeroarm.world.surfaces import Surface


def at_home(robot) -> RobotState:
    return RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(6 + robot.n_joints), robot.airframe.home_posture)


def hover(robot, plant: MujocoPlant, steps: int = 5) -> None:
    plant.step(np.full(len(robot.airframe.rotors), robot.weight / len(robot.airframe.rotors)),
               np.zeros(robot.n_joints), n_steps=steps)


def contacts(plant: MujocoPlant) -> set[tuple[str, str]]:
    return {tuple(sorted((plant.model.geom(c.geom1).name, plant.model.geom(c.geom2).name)))
            for c in plant.data.contact[: plant.data.ncon]}


def test_without_surfaces_the_plant_has_no_shapes_and_no_contacts(robot) -> None:
    plant = MujocoPlant(robot)
    contact_off = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    assert plant.model.ngeom == 0 and plant.model.opt.disableflags & contact_off
    with_surface = MujocoPlant(robot, surfaces=[Surface(type="plane", position=(0.0, 0.0, -5.0))])
    assert not with_surface.model.opt.disableflags & contact_off
    plant.reset(at_home(robot))
    with_surface.reset(at_home(robot))
    np.testing.assert_array_equal(plant.mass_matrix(), with_surface.mass_matrix())  # the shapes are massless


def test_a_tool_on_a_wall_is_a_contact_not_a_strike(robot) -> None:
    plant = MujocoPlant(robot)
    plant.reset(at_home(robot))
    tip, pointing = plant.ee_point.copy(), plant.observe().ee_rotation[:, 2]
    assert pointing[0] < -0.9  # at home the tool points along -x of its frame's z axis, which is world +x here
    wall = Surface(type="plane", position=(tip[0] + 0.8 * robot.airframe.collision.tool_radius, 0.0, 1.0),
                   rpy=(0.0, -np.pi / 2, 0.0))  # normal -x, facing the robot
    plant = MujocoPlant(robot, surfaces=[wall])
    plant.reset(at_home(robot))
    hover(robot, plant)
    assert contacts(plant) == {("surface:0", "tool")}
    assert plant.strike is None


@pytest.mark.parametrize(("rotor", "sign"), [(1, (1, -1)), (3, (1, 1)), (2, (-1, 1))])
def test_a_box_at_a_rotor_is_a_strike_of_that_rotor(robot, rotor, sign) -> None:
    position = robot.airframe.rotors[rotor - 1].position
    box = Surface(type="box", position=(position[0] + sign[0] * 0.1, position[1] + sign[1] * 0.1, 1.0),
                  size=(0.05, 0.05, 0.05))
    plant = MujocoPlant(robot, surfaces=[box])
    plant.reset(at_home(robot))
    hover(robot, plant, steps=1)
    assert plant.strike == f"t = 0.001 s: rotor {rotor} struck surfaces.0"
    plant.reset(at_home(robot))
    assert plant.strike is None


def test_a_flight_into_a_box_ends_failed_and_a_surface_out_of_reach_changes_nothing() -> None:
    box = "surfaces=[{type: box, position: [0.6, 0.0, 1.5], size: [0.05, 0.5, 0.1]}]"
    struck = run(load_scenario("s2-tracking", ["duration_s=10", box]))
    assert struck.status == "failed" and "rotor" in struck.cause and "struck surfaces.0" in struck.cause
    t = float(struck.cause.split()[2])
    assert 5.0 < t < 9.0  # during the first move, which passes through the box
    wrench = struck.read(["contact_wrench_tool"])["contact_wrench_tool"]  # logged and described with surfaces
    assert wrench.shape[1] == 6 and not wrench.any() and "contact_wrench_tool" in struck.steps.descriptions
    floor = "surfaces=[{type: plane, position: [0.0, 0.0, 0.0], size: [2.0, 2.0, 0.05]}]"
    free, with_floor = (run(load_scenario("s1-setpoint", ["duration_s=1", *extra])) for extra in ([], [floor]))
    assert with_floor.status == free.status == "ok"
    np.testing.assert_array_equal(free.read(["base_position"])["base_position"],
                                  with_floor.read(["base_position"])["base_position"])


def test_surfaces_are_drawn(robot) -> None:
    wall = Surface(type="box", position=(1.0, 0.0, 1.0), size=(0.05, 1.0, 1.0))
    model = visual_model(robot, [wall])
    geom = model.geom("surface:0")
    np.testing.assert_allclose(geom.pos, [1.0, 0.0, 1.0])
    assert geom.rgba[3] == 1.0 and geom.group[0] == 0  # visible; the robot's shapes are in the hidden group 3
    assert all(model.geom(name).group[0] == 3 for name in ("base", "rotor1", "tool"))


def test_a_run_with_a_surface_reports_the_strike_and_lists_the_surface(tmp_path) -> None:
    from aeroarm.cli import main

    box = "surfaces=[{type: box, position: [0.6, 0.0, 1.5], size: [0.05, 0.5, 0.1], friction: 0.3}]"
    out = tmp_path / "run"
    assert main(["run", "s2-tracking", "--set", "duration_s=9", "--set", box, "--out", str(out), "--quiet"]) == 1
    page = (out / "report.html").read_text()
    assert "struck surfaces.0" in page and "<h2>Surfaces</h2>" in page and "<td>0.3</td>" in page


def test_a_campaign_draws_a_surface_s_pose_and_friction(tmp_path) -> None:
    from aeroarm.experiments.campaign_spec import campaign_runs, load_campaign, run_scenarios

    (tmp_path / "walls.yaml").write_text(
        "name: walls\nbase: s1-setpoint\nruns: 4\nseed: 0\noverrides:\n  - duration_s=0.5\n"
        "  - 'surfaces=[{type: plane, position: [1.5, 0.0, 1.0], rpy: [0.0, -1.5708, 0.0]}]'\n"
        "parameters:\n  surfaces.0.friction: {uniform: [0.2, 0.8]}\n"
        "  surfaces.0.position: {uniform: [1.48, 1.52], size: 3}\n")
    spec, folder = load_campaign(tmp_path / "walls.yaml")
    scenarios = run_scenarios(spec, folder, campaign_runs(spec)[:4])
    frictions = [scenario.surfaces[0].friction for scenario in scenarios]
    assert all(0.2 <= f <= 0.8 for f in frictions) and len(set(frictions)) == 4
    assert all(1.48 <= x <= 1.52 for scenario in scenarios for x in scenario.surfaces[0].position)


def test_a_static_push_reads_the_same_on_the_wrist_sensor_as_in_mujoco_s_contact(robot) -> None:
    """No gravity; the arm stretched out (its tip 9 cm beyond the rotor discs) and held stiff (a joint PD at the
    physics rate on a test-only armature); 2 N pushes the vehicle towards a wall along a line through the tool tip,
    so that at rest the wall carries it all through the tool. The wrist sensor's reading, turned to the world, is
    MuJoCo's contact force on the tool (mj_contactForce, its own frame) and the 2 N applied, to 2 %, pointing away
    from the wall."""
    q0 = np.array([0.0, -1.4, 0.0, 0.0, -0.17])
    start = RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(6 + robot.n_joints), q0)
    free = MujocoPlant(robot)
    free.reset(start)
    tip = free.ee_point.copy()
    wall = Surface(type="plane", position=(tip[0] + 0.012, 0.0, 1.0), rpy=(0.0, -np.pi / 2, 0.0))  # normal -x
    plant = MujocoPlant(robot, surfaces=[wall])
    plant.model.opt.gravity[:] = 0.0
    plant.model.dof_armature[6:] = 0.01  # so that a stiff joint PD is stable at the physics step
    plant.reset(start)
    push, base = np.array([2.0, 0.0, 0.0]), robot.base_link

    def pushed(p: MujocoPlant) -> None:
        velocity, spin = p.data.qvel[0:3], p.data.xmat[p.body_id(base)].reshape(3, 3) @ p.data.qvel[3:6]
        p.apply_external_wrench(base, push - 3.0 * velocity, p.point_to_com(base, p.ee_point, push) - 0.5 * spin)

    for _ in range(3000):  # 3 s
        state = plant.observe().robot
        plant.step(np.zeros(len(robot.airframe.rotors)), 20.0 * (q0 - state.q) - 1.0 * state.dq, before_step=pushed)
    assert plant.strike is None and contacts(plant) == {("surface:0", "tool")}
    contact = plant.data.contact[0]
    local = np.zeros(6)
    mujoco.mj_contactForce(plant.model, plant.data, 0, local)
    on_tool = contact.frame.reshape(3, 3).T @ local[:3]  # on geom2 (the tool), world
    assert plant.model.geom(int(contact.geom2)).name == "tool"
    sensed = plant.observe().ee_rotation @ plant.tool_wrench()[:3]
    np.testing.assert_allclose(sensed, on_tool, atol=0.02 * 2.0)
    np.testing.assert_allclose(sensed, -push, atol=0.02 * 2.0)
    assert sensed[0] < -1.9  # the wall pushes the tool back, towards -x
