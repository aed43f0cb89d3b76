"""aeroarm inside another program: importing it changes nothing of the caller's (matplotlib backend, MuJoCo's
warning printer, signal handlers), validating a scenario imports no physics engine, model or solver, and the
constants it shares cannot be changed in place."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest


def run_python(code: str) -> str:
    result = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


def test_validating_a_scenario_imports_no_engine_model_or_solver() -> None:
    loaded = run_python("""
        import sys
        from aeroarm.sim.scenario import load_scenario
        load_scenario("s9-hex-rotor-loss")
        load_scenario("s5-wind", ["controller.type=geometric"])
        print(sorted(m for m in ("daqp", "pinocchio", "mujoco", "quadprog", "scipy") if m in sys.modules))
    """)
    assert loaded == "[]"


def test_figures_leave_the_callers_backend_alone() -> None:
    backend = run_python("""
        import matplotlib
        matplotlib.use("svg")
        import aeroarm.cli, aeroarm.io.figures, aeroarm.experiments.campaign_summary
        print(matplotlib.get_backend())
    """)
    assert backend == "svg"


def test_a_run_gives_mujocos_warning_printer_back(tmp_path) -> None:
    import mujoco

    import aeroarm

    def printer(message: str) -> None:  # the caller's own
        pass

    mujoco.set_mju_user_warning(printer)
    try:
        result = aeroarm.simulate(aeroarm.load_scenario("s1-setpoint", ["duration_s=0.1"]))
        assert result.status == "ok"
        assert mujoco.get_mju_user_warning() is printer
    finally:
        mujoco.set_mju_user_warning(None)


def test_the_cli_called_in_process_gives_the_callers_signal_handlers_back(tmp_path) -> None:
    from aeroarm.cli import main

    before = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    assert main(["run", "s1-setpoint", "--set", "duration_s=0.1", "--out", str(tmp_path / "run"), "--quiet"]) == 0
    assert main(["run", "s1-setpoint", "--set", "duration_s=-1", "--out", str(tmp_path / "bad")]) == 2
    assert {sig: signal.getsignal(sig) for sig in before} == before


def test_shared_constants_are_read_only(robot) -> None:
    from aeroarm.conventions import E1, E3

    for constant in (E1, E3, robot.airframe.home_posture, robot.joints[1].axis, robot.airframe.rotors[0].position):
        with pytest.raises(ValueError, match="read-only"):
            constant[0] = 7.0
    assert np.array_equal(E3, [0.0, 0.0, 1.0])


def test_api_errors_name_the_field_in_the_apis_words_and_the_cli_in_its_own(tmp_path, capsys) -> None:
    import aeroarm
    from aeroarm.cli import main
    from aeroarm.errors import InputError

    with pytest.raises(InputError) as error:
        aeroarm.simulate("s2-tracking", ["reference.base.segments.1.target=[0, 0, 1e12]"])
    assert str(error.value).startswith("override reference.base.segments.1.target=[0, 0, 1e12]: "
                                       "reference.base.segments.1.target.2: ")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.tex").write_text("mine")
    with pytest.raises(InputError) as error:
        aeroarm.simulate("s1-setpoint", ["duration_s=0.1"], out=tmp_path / "mine")
    assert str(error.value).startswith(f"out {tmp_path / 'mine'}: exists and is not an aeroarm output")
    assert "--" not in str(error.value)
    assert main(["run", "s2-tracking", "--set", "reference.base.segments.1.target=[0, 0, 1e12]"]) == 2
    assert capsys.readouterr().err.startswith("aeroarm: error: --set reference.base.segments.1.target=")
