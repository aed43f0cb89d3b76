"""`aeroarm model check` against hostile robot descriptions and options: each case one line naming the file and
field, exit 2 (:mod:`hostile`)."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from aeroarm.robot.loader import robot_path
from hostile import Case, cases, check_case

HOME = "home_posture: [0.0, -0.6, -0.5, 0.0, -0.3]"


def robot(airframe: dict | None = None, urdf: tuple[str, str] | None = None, every: bool = False,
          text: tuple[str, str] | None = None, raw: bytes | None = None) -> Callable[[Path], None]:
    """A setup: the bundled robot copied to ``tmp/robot``, then its airframe's keys updated (``airframe``), a URDF
    fragment replaced (``urdf``: old, new; the first or ``every`` one), an airframe text replaced (``text``) or
    bytes appended (``raw``)."""

    def setup(tmp: Path) -> None:
        folder = tmp / "robot"
        shutil.copytree(robot_path(None).parent, folder)
        path = folder / "airframe.yaml"
        if airframe is not None:
            path.write_text(yaml.safe_dump({**yaml.safe_load(path.read_text()), **airframe}))
        if text is not None:
            assert text[0] in path.read_text()
            path.write_text(path.read_text().replace(*text))
        if raw is not None:
            path.write_bytes(path.read_bytes() + raw)
        if urdf is not None:
            file = folder / "robot.urdf"
            assert urdf[0] in file.read_text()
            file.write_text(file.read_text().replace(*urdf, -1 if every else 1))

    return setup


def bad_robot(id: str, words: str, **edits) -> Case:
    """``model check tmp/robot`` after ``edits`` (see :func:`robot`); ``words`` follow ``{tmp}/robot/``."""
    return Case(id, ("model", "check", "{tmp}/robot"), "{tmp}/robot/" + words, setup=robot(**edits))


SECOND_PARENT = ('<joint name="extra" type="revolute"><parent link="base_link"/><child link="link2"/>'
                 '<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="5" velocity="10"/></joint>\n  <link name="link1">')
LOOP = ('<joint name="loop" type="revolute"><parent link="link5"/><child link="link2"/><axis xyz="0 1 0"/>'
        '<limit lower="-1" upper="1" effort="5" velocity="10"/></joint>\n  <link name="end_effector"/>')
SINGULAR = [{"position": [x, 0.0, 0.0], "spin": s} for x, s in [(0.2, "ccw"), (-0.2, "ccw"), (0.1, "cw"), (-0.1, "cw")]]
NAN = float("nan")

CASES = [
    bad_robot("end effector not a link", "airframe.yaml: end_effector: frame 'gripper' is not a link",
              airframe={"end_effector": "gripper"}),
    bad_robot("unknown key", "airframe.yaml: colour: unknown key", airframe={"colour": "red"}),
    bad_robot("negative thrust", "airframe.yaml: thrust_range: expected [min, max] with 0 <= min < max",
              airframe={"thrust_range": [-1.0, 15.0]}),
    bad_robot("empty thrust range", "airframe.yaml: thrust_range", airframe={"thrust_range": [5.0, 5.0]}),
    bad_robot("singular allocation", "airframe.yaml: rotors: the allocation matrix is singular",
              airframe={"rotors": SINGULAR}),
    bad_robot("missing urdf", "missing.urdf: file not found", airframe={"urdf": "missing.urdf"}),
    bad_robot("nan posture", "airframe.yaml: home_posture.1: Input should be a finite number",
              airframe={"home_posture": [0.0, NAN, -0.5, 0.0, -0.3]}),
    bad_robot("nan damping", "airframe.yaml: joint_damping: Input should be a finite number",
              airframe={"joint_damping": NAN}),
    bad_robot("infinite damping of a joint", "airframe.yaml: joint_damping.elbow: Input should be a finite number",
              airframe={"joint_damping": {"elbow": float("inf")}}),
    bad_robot("damping of no joint", "airframe.yaml: joint_damping: unknown joint(s) ['foo']",
              airframe={"joint_damping": {"foo": 1.0}}),
    bad_robot("damping as a list", "airframe.yaml: joint_damping: Input should be a valid number",
              airframe={"joint_damping": [1.0, 2.0]}),
    bad_robot("infinite lag", "airframe.yaml: motor_time_constant: Input should be a finite number",
              airframe={"motor_time_constant": float("inf")}),
    bad_robot("nan yaw moment", "airframe.yaml: yaw_moment_coefficient", airframe={"yaw_moment_coefficient": NAN}),
    bad_robot("negative rotor disc", "airframe.yaml: collision.rotor_radius",
              airframe={"collision": {"rotor_radius": -0.1}}),
    bad_robot("flat base box", "airframe.yaml: collision.base_half_size: every entry must be positive",
              airframe={"collision": {"base_half_size": [0.06, 0.0, 0.03]}}),
    bad_robot("unknown collision shape", "airframe.yaml: collision.skids", airframe={"collision": {"skids": 0.1}}),
    bad_robot("nan rotor position", "airframe.yaml: rotors.0.position.1: Input should be a finite number",
              airframe={"rotors": [{"position": [0.2, NAN, 0.0], "spin": "ccw"}] * 4}),
    bad_robot("airframe not UTF-8", "airframe.yaml: cannot be read as UTF-8", raw=b"\n# \xff\xfe\n"),
    bad_robot("nan mass", "robot.urdf: link 'link2'/mass: attribute 'value' must be a finite number",
              urdf=('<mass value="0.15"/>', '<mass value="nan"/>')),
    bad_robot("infinite inertia", "robot.urdf: link 'link2'/inertia: attribute 'izz' must be a finite number",
              urdf=('izz="3.0e-05"', 'izz="inf"')),
    bad_robot("origin not numbers", "robot.urdf: ", urdf=('<origin xyz="0 0 -0.15" rpy="0 0 0"/>',
                                                         '<origin xyz="0 zero -0.15" rpy="0 0 0"/>')),
    bad_robot("two parents", "robot.urdf: link 'link2' is the child of two joints ('extra' and 'shoulder')",
              urdf=('<link name="link1">', SECOND_PARENT)),
    bad_robot("kinematic loop", "robot.urdf: link 'link2' is the child of two joints ('shoulder' and 'loop')",
              urdf=('<link name="end_effector"/>', LOOP)),
    bad_robot("unattached link", "robot.urdf: ", urdf=('<link name="end_effector"/>',
                                                      '<link name="end_effector"/><link name="link3"/>')),
    bad_robot("negative velocity limit", "robot.urdf: ", urdf=('effort="5" velocity="10"', 'effort="5" velocity="-10"')),
    bad_robot("implausible origin", "robot.urdf: ", urdf=('<origin xyz="0 0 -0.15" rpy="0 0 0"/>',
                                                         '<origin xyz="0 0 -1e300" rpy="0 0 0"/>')),
    bad_robot("mass MuJoCo cannot simulate", "airframe.yaml: MuJoCo cannot simulate this robot",
              urdf=('<mass value="0.08"/>', '<mass value="1e-300"/>')),
    bad_robot("no actuated joint", "airframe.yaml: urdf: robot.urdf has no revolute or continuous joint",
              urdf=('type="revolute"', 'type="fixed"'), every=True, text=(HOME, "home_posture: []")),
    Case("missing airframe", ("model", "check", "{tmp}/nothing.yaml"), "{tmp}/nothing.yaml: file not found"),
    Case("zero states", ("model", "check", "--states", "0"), "aeroarm model check: argument --states"),
    Case("negative states", ("model", "check", "--states", "-5"), "aeroarm model check: argument --states"),
    Case("states not a number", ("model", "check", "--states", "many"), "aeroarm model check: argument --states"),
    Case("states without bound", ("model", "check", "--states", "100000000"), "aeroarm model check: argument --states"),
    Case("negative seed", ("model", "check", "--seed", "-5"), "aeroarm model check: argument --seed"),
    Case("no subcommand", ("model",), "aeroarm model: the following arguments are required"),
]


@cases(CASES)
def test_model_check_refuses(case: Case, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                             monkeypatch: pytest.MonkeyPatch) -> None:
    line = check_case(case, tmp_path, None, capsys, monkeypatch)
    assert "Traceback" not in line
