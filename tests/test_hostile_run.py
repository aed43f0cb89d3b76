"""`aeroarm run` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, cases, check_case


def bad_set(override: str, words: str, named: bool = True) -> Case:
    """``run s3-sensing --set OVERRIDE``: the error names the ``--set`` it comes from and then ``words`` (a field),
    or, for a pre-flight verdict on the resolved scenario (``named=False``), starts with ``words``."""
    return Case(f"set {override}", ("run", "s3-sensing", "--set", override, "--out", "{tmp}/run"),
                f"--set {override}: {words}" if named else words)


def bad_priorities(levels: str, words: str, named: bool = True) -> Case:
    """``run s3-sensing`` with ``wbc-hqp`` and ``controller.priorities=LEVELS``: a malformed list is the ``--set``'s
    error; one that does not fit the controller's tasks (``named=False``) is known once the controller is built."""
    override = f"controller.priorities={levels}"
    return Case(f"priorities {levels}", ("run", "s3-sensing", "--set", "controller.type=wbc-hqp", "--set", override,
                                         "--out", "{tmp}/run"), f"--set {override}: {words}" if named else words)


def write(name: str, text: str | bytes):
    """A setup that writes ``name`` in the case's folder."""

    def setup(tmp: Path) -> None:
        (tmp / name).write_bytes(text if isinstance(text, bytes) else text.encode())

    return setup


CASES = [
    bad_set('controller.gains.kp_base=[1, 2]', 'controller.gains.kp_base'),
    bad_set('controller.weights.ee=[-1, 1, 1]', 'controller.weights.ee'),
    bad_set('controller.solver=osqp', 'controller.solver'),
    bad_set('controller.regularisation.weight_joints=0', 'controller.regularisation.weight_joints'),
    bad_set('duration_s=-1', 'duration_s'),
    bad_set('controller.gain=3', 'controller.gain: unknown key'),
    bad_set('duration_s=long', 'duration_s'),
    bad_set('controller.profile=fast', 'controller.profile'),
    bad_set('reference.end_effector.segments.0.target=[0.5, 0, -0.1]', 'reference.end_effector.segments.0.target = [0.5, 0.0, -0.1] m (base frame) is not reachable', named=False),
    bad_set('reference.end_effector.start=[0.0, 0.0, 0.0]', 'reference.end_effector.start', named=False),
    bad_set('reference.yaw.segments.0.t_end=-1', 'reference.yaw.segments.0.t_end'),
    bad_set('reference.base.segments=[{target: [0, 0, 2], t_start: 2, t_end: 1}]', 'reference.base.segments.0'),
    bad_set('sensing.imu.gyroscope.noise_density=-1', 'sensing.imu.gyroscope.noise_density'),
    bad_set('sensing.gnss.horizontal_position_accuracy=-0.02', 'sensing.gnss.horizontal_position_accuracy'),
    bad_set('sensing.imu.rate_hz=0', 'sensing.imu.rate_hz'),
    bad_set('sensing.gnss.rate_hz=0', 'sensing.gnss.rate_hz'),
    bad_set('sensing.gnss.rate_hz=30', 'sensing.gnss.rate_hz (30.0 Hz) must divide imu.rate_hz'),
    bad_set('sensing.imu.rate_hz=300', 'sensing.imu.rate_hz (300.0 Hz) and control_rate_hz'),
    bad_set('sensing.estimator.k_R=20', 'sensing.estimator.k_R'),
    bad_set('sensing.encoder.bits=0', 'sensing.encoder.bits'),
    bad_set('sensing.controller_input=both', 'sensing.controller_input'),
    bad_set('seed=-1', 'seed'),
    bad_set('duration_s=.inf', 'duration_s'),
    bad_set('initial.yaw=.nan', 'initial.yaw'),
    bad_set('initial.joints=[0, 0]', 'initial.joints', named=False),
    bad_set('controller.joint_limits.margin_rad=3', 'controller.joint_limits.margin_rad', named=False),
    bad_set('rates.physics_hz=1e300', 'rates.physics_hz'),
    bad_set('rates.physics_hz=200000', 'rates.physics_hz (200000.0 Hz) is more than 100 physics steps per tick'),
    bad_set('rates.control_hz=.nan', 'rates.control_hz'),
    bad_set('sensing.imu.rate_hz=.inf', 'sensing.imu.rate_hz'),
    bad_set('sensing.gnss.velocity_accuracy=.nan', 'sensing.gnss.velocity_accuracy'),
    bad_set('sensing.imu.accelerometer.noise_density=.inf', 'sensing.imu.accelerometer.noise_density'),
    bad_set('sensing.joint_velocity_filter.time_constant_s=.nan', 'sensing.joint_velocity_filter.time_constant_s'),
    bad_set('sensing.imu.mount_position=[0, .nan, 0]', 'sensing.imu.mount_position'),
    bad_set('actuators.motor_time_constant=1e-9', 'actuators.motor_time_constant = 1e-09 s is shorter than the physics', named=False),
    bad_set('actuators.motor_time_constant=.inf', 'actuators.motor_time_constant'),
    bad_set('actuators.thrust_range=[0, 5]', 'actuators.thrust_range = [0, 5] N cannot hover', named=False),
    bad_set('name=../../x', 'name'),
    bad_set('name=/abs/path', 'name'),
    bad_set('health.lost_after_s=0', 'health.lost_after_s'),
    bad_set('health.warn_ee_error_m=0.5', 'health: warn_ee_error_m (0.5 m) must not exceed lost_ee_error_m'),
    bad_set('health.hover_margin=.nan', 'health.hover_margin'),
    bad_set('duration_s=0.001', 'duration_s (0.001 s) is shorter than one control period'),
    bad_set('controller.thrust_direction_min_norm=100', 'controller.thrust_direction_min_norm'),
    bad_set('duration_s=true', 'duration_s'),
    bad_set("duration_s='20'", 'duration_s'),
    bad_set('seed=18446744073709551616', 'seed'),
    bad_set('sensing.encoder.bits=2000', 'sensing.encoder.bits'),
    bad_set('controller.weights.base=[1e50, 1, 1]', 'controller.weights.base'),
    bad_set('controller.joint_limits.barrier_gain=1000', 'controller.joint_limits.barrier_gain (1000.0 1/s) times'),
    bad_set('initial.base_position=[1e300, 0, 0]', 'initial.base_position'),
    bad_set('initial.yaw=3.0', 'initial.yaw: the run starts', named=False),
    bad_set('reference.base.segments=[{target: [0, 0, -5], t_start: 1, t_end: 1.5}]', 'reference.base: at t = 1.00 s the base reference needs |pddot_d + g e3| =', named=False),
    bad_set("disturbances=[{type: payload, mass: 0.1, known_to_controller: 'yes'}]",
            "disturbances.0.known_to_controller: Input should be a valid boolean"),
    bad_set("disturbances=[{type: payload, mass: 0.1, offset: [1e6, 0, 0]}]", "disturbances.0.offset"),
    bad_set("disturbances=[{type: rotor_fault, rotor: 1, efficiency: 1.5}]", "disturbances.0.efficiency"),
    bad_set("controller.type=mpc", "controller.type: unknown type 'mpc'"),
    bad_set("controller.priorities=[[end_effector]]", "controller.priorities: only wbc-hqp orders its tasks"),
    bad_priorities("[[end_effector], [posture, end_effector]]",
                   "controller.priorities.1: task 'end_effector' is already in level 0"),
    bad_priorities("[[end_effector], []]", "controller.priorities.1: List should have at least 1 item"),
    bad_priorities("[[elbow]]", "controller.priorities.0.0: Input should be"),
    bad_priorities("[[rotor_redundancy], [end_effector, posture, thrust_direction, base_position, yaw_vector, "
                   "regularisation]]", "controller.priorities.0: this controller has no task 'rotor_redundancy'",
                   named=False),
    bad_priorities("[[end_effector]]", "controller.priorities: task 'base_position' is in no level", named=False),
    bad_set("controller.max_tilt_rad=2", "controller.max_tilt_rad"),
    bad_set("controller.min_thrust_share=1.5", "controller.min_thrust_share"),
    bad_set("controller.joint_observer_gain=150", "controller.joint_observer_gain (150.0 1/s) times the control period"),
    bad_set("controller.joint_observer_gain=-1", "controller.joint_observer_gain"),
    bad_set("disturbances=[{type: push, force: [1, 0, 0], t_start: 1, t_end: 2, duration_s: 0.3}]",
            "disturbances.0: give t_end or duration_s, not both"),
    bad_set("disturbances=[{type: push, force: [1, 0, 0], t_start: 1, duration_s: 0}]", "disturbances.0.duration_s"),
    bad_set("surfaces=[{type: wall, position: [1, 0, 1]}]", "surfaces.0.type"),
    bad_set("surfaces=[{type: box, position: [1, 0]}]", "surfaces.0.position"),
    bad_set("surfaces=[{type: box, position: [1, 0, 1], friction: -0.1}]", "surfaces.0.friction"),
    bad_set("surfaces=[{type: box, position: [1, 0, 1], size: [0.1, 0, 0.1]}]", "surfaces.0.size"),
    bad_set("surfaces=[{type: box, position: [1, 0, 1], solref: [0.001, 1.0]}]",
            "surfaces.0.solref: time constant 0.001 s must be at least twice the physics step"),
    bad_set("surfaces=[{type: box, position: [1, 0, 1], solimp: [0.9, 0.95, 0.001, 0.5, 0.5]}]", "surfaces.0.solimp"),
    bad_set("surfaces=[{type: plane, position: [0, 0, -1]}, {type: box, position: [0.2, -0.2, 1.0], size: [0.05, 0.05, "
            "0.05]}]", "surfaces.1: rotor 1 touches it at the start (initial state)", named=False),
    bad_set("surfaces=[{type: plane, position: [0, 0, 3]}]", "surfaces.0: the base touches it at the start", named=False),
    Case("F/T rate off the loop's", ("run", "s3-sensing", "--set", "surfaces=[{type: plane, position: [0, 0, -1]}]",
                                      "--set", "sensing.force_torque.rate_hz=300", "--out", "{tmp}/run"),
         "--set sensing.force_torque.rate_hz=300: sensing.force_torque.rate_hz (300.0 Hz) must divide, or be a "
         "multiple of, the control rate (200.0 Hz) and sensing.imu.rate_hz (200.0 Hz): every rate an integer divisor "
         "of the fastest"),
    bad_set("sensing.force_torque.cutoff_hz=-5", "sensing.force_torque.cutoff_hz"),
    Case("contact force beyond the tilt", ("run", "s11-wall-push", "--set", "contact.force=12", "--out", "{tmp}/run"),
         "contact.force: 12.0 N on surfaces.0 needs a tilt of 31.3 deg; at most 30.1 deg"),
    Case("contact on no surface", ("run", "s11-wall-push", "--set", "contact.surface=3", "--out", "{tmp}/run"),
         "--set contact.surface=3: contact.surface: there is no surface 3 (surfaces has 1)"),
    Case("contact hysteresis", ("run", "s11-wall-push", "--set", "contact.lost_n=0.6", "--out", "{tmp}/run"),
         "--set contact.lost_n=0.6: contact: lost_n (0.6 N) must be below detect_n (0.5 N): the hysteresis"),
    Case("contact with the geometric controller", ("run", "s11-wall-push", "--set", "controller.type=geometric",
                                                   "--out", "{tmp}/run"),
         "--set controller.type=geometric: controller.type: geometric has no contact mode yet"),
    bad_set("contact={start_s: 1.0}", "contact.force"),
    bad_set("sensing.force_torque.force.noise_density=-1", "sensing.force_torque.force.noise_density"),
    bad_set("reference.end_effector.start=[1, x, 2]", "reference.end_effector.start.1: Input should be a valid number"),
    bad_set("robot=nowhere/airframe.yaml", "{tmp}/nowhere/airframe.yaml: file not found", named=False),
    Case("unknown scenario", ("run", "s99-nothing"), "s99-nothing: no such scenario file"),
    Case("set without =", ("run", "s1-setpoint", "--set", "duration_s"), "--set duration_s: expected key=value"),
    Case("set an index of a default", ("run", "s1-setpoint", "--set", "disturbances.0.mass=1"),
         "--set disturbances.0.mass: 'disturbances' is not a list in the scenario file"),
    Case("nested thousands deep", ("run", "s1-setpoint", "--set", "duration_s=" + "[" * 3000 + "]" * 3000),
         "s1-setpoint: nested too deeply"),
    Case("seed not a number", ("run", "s1-setpoint", "--seed", "x"), "aeroarm run: argument --seed"),
    Case("negative seed", ("run", "s1-setpoint", "--seed", "-1"), "aeroarm run: argument --seed"),
    Case("no scenario", ("run",), "aeroarm run: the following arguments are required: scenario"),
    Case("empty out", ("run", "s1-setpoint", "--out", ""), "--out: expected a folder path"),
    Case("out is the current folder", ("run", "s1-setpoint", "--out", "."), "--out .: is the current directory"),
    Case("out is a file", ("run", "s1-setpoint", "--out", "notes.txt"), "--out notes.txt: exists and is not a directory",
         setup=write("notes.txt", "mine")),
    Case("out under a file", ("run", "s1-setpoint", "--out", "notes.txt/run"), "--out notes.txt/run: ",
         setup=write("notes.txt", "mine")),
    Case("out is a user's folder", ("run", "s1-setpoint", "--out", "{tmp}"), "--out ",
         setup=write("thesis.tex", "mine")),
    Case("out is another kind of output", ("run", "s1-setpoint", "--out", "{run}/csv"),
         "--out {run}/csv: is an aeroarm export output, which a run does not replace", setup=None),
    Case("out name too long", ("run", "s1-setpoint", "--out", "x" * 300), "--out " + "x" * 300 + ": cannot be used"),
    Case("scenario file not UTF-8", ("run", "bad.yaml"), "bad.yaml: cannot be read as UTF-8",
         setup=write("bad.yaml", b"name: x\n# \xff\xfe\n")),
    Case("scenario file not YAML", ("run", "bad.yaml"), "bad.yaml: not valid YAML", setup=write("bad.yaml", "a: [")),
    Case("scenario file not a mapping", ("run", "bad.yaml"), "bad.yaml: expected a mapping",
         setup=write("bad.yaml", "- 1")),
    Case("scenario extends itself", ("run", "loop.yaml"), "loop.yaml: extends: circular chain",
         setup=write("loop.yaml", "extends: loop.yaml\nname: loop\n")),
    Case("scenario extends nothing", ("run", "child.yaml"), "child.yaml: extends: missing.yaml: no such scenario file",
         setup=write("child.yaml", "extends: missing.yaml\n")),
    Case("video frame rate unbounded", ("run", "s1-setpoint", "--video", "--fps", "1e9"),
         "aeroarm run: argument --fps"),
    Case("video of too many frames", ("run", "s2-tracking", "--video", "--fps", "240", "--speed", "0.01"),
         "--fps 240 --speed 0.01: 960,001 frames for 40 s of run"),
]


@cases(CASES)
def test_run_refuses(case: Case, tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str],
                     monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, short_run, capsys, monkeypatch)
