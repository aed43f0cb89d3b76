"""Every bad input a one-line error where it enters (exit 2, nothing written, no traceback); Ctrl-C and outputs
that cannot be written, through the real command."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aeroarm.robot.loader import robot_path

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`


def run_cli(*args: str, cwd: Path | None = None, prefix: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    return subprocess.run([*prefix, sys.executable, "-m", "aeroarm", *args], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def assert_one_line_error(result: subprocess.CompletedProcess, *expected: str) -> str:
    assert result.returncode == 2, (result.returncode, result.stderr)
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for text in expected:
        assert text in lines[0], lines[0]
    return lines[0]


@pytest.fixture()
def robot_copy(tmp_path: Path) -> Path:
    folder = tmp_path / "robot"
    shutil.copytree(robot_path(None).parent, folder)
    return folder


def edit_urdf(folder: Path, old: str, new: str) -> None:
    urdf = folder / "robot.urdf"
    text = urdf.read_text()
    assert old in text
    urdf.write_text(text.replace(old, new, 1))


def test_one_joint_arm_checks_and_flies(robot_copy: Path, tmp_path: Path) -> None:
    """A turret alone: the model agrees with the plant, and a run with the end effector held at home is ok."""
    urdf = robot_copy / "robot.urdf"
    text = urdf.read_text()
    for joint in ("shoulder", "elbow", "wrist_roll", "wrist_pitch"):
        text = text.replace(f'<joint name="{joint}" type="revolute">', f'<joint name="{joint}" type="fixed">')
    urdf.write_text(text)
    airframe = robot_copy / "airframe.yaml"
    airframe.write_text(airframe.read_text().replace("home_posture: [0.0, -0.6, -0.5, 0.0, -0.3]", "home_posture: [0.0]"))
    result = run_cli("model", "check", str(robot_copy), "--states", "5")
    assert result.returncode == 0, result.stderr
    result = run_cli("run", "s1-setpoint", "--set", f"robot={robot_copy}", "--set", "reference.end_effector.segments=[]",
                     "--set", "duration_s=1", "--out", str(tmp_path / "run"), "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.strip().splitlines()[-1])["status"] == "ok"


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("finished") / "run"
    result = run_cli("run", "s1-setpoint", "--set", "duration_s=0.5", "--out", str(out))
    assert result.returncode == 0, result.stderr
    return out


def test_export_of_a_truncated_or_foreign_log_is_one_line(finished_run: Path, tmp_path: Path) -> None:
    truncated = tmp_path / "truncated"
    truncated.mkdir()
    data = (finished_run / "log.h5").read_bytes()
    (truncated / "log.h5").write_bytes(data[: len(data) // 2])
    assert_one_line_error(run_cli("export", str(truncated), "--csv"), "log.h5", "not a readable aeroarm log")
    assert not (truncated / "csv").exists()
    text = tmp_path / "notes.h5"
    text.write_text("not HDF5 at all")
    assert_one_line_error(run_cli("export", str(text), "--csv"), "notes.h5", "not a readable aeroarm log")


def test_export_of_a_damaged_log_is_one_line(finished_run: Path, tmp_path: Path) -> None:
    import h5py

    for damage in ("short column", "extra group"):
        folder = tmp_path / damage.replace(" ", "_")
        folder.mkdir()
        shutil.copy(finished_run / "log.h5", folder / "log.h5")
        with h5py.File(folder / "log.h5", "a") as f:
            if damage == "short column":
                f["thrusts"].resize(10, axis=0)
            else:
                f.create_group("notes")
        result = run_cli("export", str(folder), "--csv")
        if damage == "extra group":  # not a column: left out
            assert result.returncode == 0, result.stderr
        else:
            assert_one_line_error(result, "column 'thrusts' has 10 rows", "a damaged log")
            assert not (folder / "csv").exists()


def test_export_out_must_be_a_new_folder_or_an_earlier_export(finished_run: Path, tmp_path: Path) -> None:
    existing = tmp_path / "table.csv"
    existing.write_text("precious")
    assert_one_line_error(run_cli("export", str(finished_run), "--csv", "--out", str(existing)),
                          "--out", "exists and is not a directory")
    assert existing.read_text() == "precious"
    out = tmp_path / "csv"
    for _ in range(2):  # an earlier export is replaced
        result = run_cli("export", str(finished_run), "--csv", "--out", str(out))
        assert result.returncode == 0, result.stderr
    assert "thrusts.csv" in json.loads((out / ".aeroarm.json").read_text())["entries"]
    assert_one_line_error(run_cli("export", str(finished_run), "--csv", "--out", str(finished_run)),
                          "is an aeroarm run output, which an export does not replace")
    assert (finished_run / "log.h5").is_file()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def _without_root_override() -> tuple[str, ...]:
    """A command prefix under which permission bits hold (root bypasses them unless its capability is dropped)."""
    if os.geteuid() != 0:
        return ()
    if shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv: a read-only folder cannot be made")
    return ("setpriv", "--inh-caps=-dac_override,-dac_read_search", "--bounding-set=-dac_override,-dac_read_search")


@pytest.mark.parametrize("command", [("run", "s2-tracking"), ("campaign", "robustness")])
def test_out_in_a_read_only_folder_fails_before_simulating(tmp_path: Path, command: tuple[str, ...]) -> None:
    prefix = _without_root_override()
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        started = time.perf_counter()
        result = run_cli(*command, "--out", str(locked / "out"), "--quiet", prefix=prefix)
        elapsed = time.perf_counter() - started
    finally:
        locked.chmod(0o755)
    assert_one_line_error(result, "--out", "cannot write in", "locked")
    assert elapsed < 30.0  # the 40 s scenario, the 400 runs' checks were not done first
    assert list(locked.iterdir()) == []


@pytest.mark.parametrize("locked", ["figures", "."])
def test_an_output_that_cannot_be_replaced_is_refused_before_simulating(finished_run: Path, tmp_path: Path,
                                                                        locked: str) -> None:
    """A read-only folder inside the earlier output (its files could not be deleted) or the folder holding it (it
    could not be moved aside): exit 2 before the run, the earlier output as it was, nothing left beside it."""
    prefix = _without_root_override()
    holder = tmp_path / "holder"
    out = holder / "run"
    shutil.copytree(finished_run, out)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    folder = holder if locked == "." else out / locked
    folder.chmod(0o555)
    try:
        result = run_cli("run", "s2-tracking", "--out", str(out), prefix=prefix)
    finally:
        folder.chmod(0o755)
    assert_one_line_error(result, f"--out {out}: an earlier output that cannot be replaced", "is not writable")
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert [p.name for p in holder.iterdir()] == ["run"]


def test_sigterm_is_one_line_exit_143_and_leaves_nothing(tmp_path: Path) -> None:
    process = subprocess.Popen([sys.executable, "-m", "aeroarm", "run", "s2-tracking", "--out", str(tmp_path / "run")],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120.0
    while not list(tmp_path.glob(".aeroarm-partial-new-run-*/log.h5")) and time.monotonic() < deadline:
        time.sleep(0.05)
    process.terminate()
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 143
    assert stderr.strip().splitlines() == ["aeroarm: terminated; nothing was written and earlier outputs are intact"]
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_is_one_line_exit_130_and_keeps_the_earlier_output(finished_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    shutil.copytree(finished_run, out)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    process = subprocess.Popen([sys.executable, "-m", "aeroarm", "run", "s2-tracking", "--out", str(out)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120.0
    while not list(tmp_path.glob(".aeroarm-partial-new-run-*/log.h5")) and time.monotonic() < deadline:  # simulating
        time.sleep(0.05)
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130
    assert stderr.strip().splitlines() == ["aeroarm: interrupted; nothing was written and earlier outputs are intact"]
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no staging folder left behind


BRANCH = ('<joint name="side" type="revolute"><parent link="base_link"/><child link="side_link"/>'
          '<origin xyz="-0.05 0 -0.03" rpy="0 0 0"/><axis xyz="0 1 0"/>'
          '<limit lower="-1" upper="1" effort="2" velocity="10"/></joint>'
          '<link name="side_link"><inertial><origin xyz="0 0 -0.03" rpy="0 0 0"/><mass value="0.05"/>'
          '<inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="1e-5"/></inertial></link>\n'
          '  <joint name="shoulder" type="revolute">')


def test_a_branched_arm_means_the_same_joints_in_plant_and_model(robot_copy: Path, tmp_path: Path) -> None:
    """A second actuated branch on the base, listed between the turret and the shoulder: MuJoCo numbers bodies
    depth first, so the description must too, or q would mean different joints in the plant and the model."""
    edit_urdf(robot_copy, '<joint name="shoulder" type="revolute">', BRANCH)
    airframe = robot_copy / "airframe.yaml"
    airframe.write_text(airframe.read_text().replace("home_posture: [0.0, -0.6, -0.5, 0.0, -0.3]",
                                                     "home_posture: [0.0, -0.6, -0.5, 0.0, -0.3, 0.2]"))
    result = run_cli("model", "check", str(robot_copy), "--states", "10")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "agreement: ok" in result.stdout
    result = run_cli("run", "s1-setpoint", "--set", f"robot={robot_copy}", "--set", "duration_s=2", "--out",
                     str(tmp_path / "run"), "--json")
    assert result.returncode == 0, result.stderr
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    assert metrics["status"] == "ok" and metrics["final_ee_error_m"] < 0.01


def test_ctrl_c_to_the_process_group_of_a_compare_is_one_line_and_leaves_nothing(tmp_path: Path) -> None:
    """Its Dask workers get the terminal's SIGINT too: one line, exit 130, no staging folder, no worker left."""
    process = subprocess.Popen([sys.executable, "-m", "aeroarm", "compare", "s2-tracking", "--out", str(tmp_path / "c"),
                                "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    deadline = time.monotonic() + 120.0
    while not list(tmp_path.glob(".aeroarm-partial-new-c-*")) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(3.0)  # the runs are on the workers
    os.killpg(process.pid, signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130
    assert stderr.strip().splitlines() == ["aeroarm: interrupted; nothing was written and earlier outputs are intact"]
    from test_campaign_results import _group_alive

    deadline = time.monotonic() + 10.0
    while _group_alive(process.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _group_alive(process.pid)  # no worker, no fork server outlived the command
    assert list(tmp_path.iterdir()) == []
