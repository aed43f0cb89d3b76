"""`aeroarm campaign` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hostile import Case, cases, check_case, folder_with

SPEC = {"name": "short", "base": "s1-setpoint", "overrides": ["duration_s=0.3"], "runs": 2}


def spec(**changes) -> object:
    """A setup: ``tmp/spec.yaml``, a two-run campaign with ``changes`` (a value None removes the key)."""

    def setup(tmp: Path) -> None:
        fields = {key: value for key, value in {**SPEC, **changes}.items() if value is not None}
        (tmp / "spec.yaml").write_text(yaml.safe_dump(fields))

    return setup


def bad_spec(id: str, words: str, **changes) -> Case:
    return Case(id, ("campaign", "spec.yaml", "--quiet"), "spec.yaml: " + words, setup=spec(**changes))


CASES = [
    Case("no such spec", ("campaign", "nope.yaml"), "nope.yaml: no such campaign file"),
    Case("spec not a mapping", ("campaign", "notes.txt"), "notes.txt: expected a mapping",
         setup=lambda tmp: (tmp / "notes.txt").write_text("mine")),
    bad_spec("name climbs out", "name: expected a plain name", name="../../escape"),
    bad_spec("name is absolute", "name: expected a plain name", name="/tmp/escape"),
    bad_spec("name has a folder", "name: expected a plain name", name="a/b"),
    bad_spec("no name", "name: Field required", name=None),
    bad_spec("unknown key", "colour: unknown key", colour="red"),
    bad_spec("zero runs", "runs: Input should be greater than or equal to 1", runs=0),
    bad_spec("runs not an integer", "runs: ", runs=2.5),
    bad_spec("paired as text", "paired: Input should be a valid boolean", paired="yes"),
    bad_spec("bad distribution", "parameters.uncertainty.mass_scale.uniform: low (1.2) must be below high (0.8)",
             parameters={"uncertainty.mass_scale": {"uniform": [1.2, 0.8]}}),
    bad_spec("unknown distribution", "parameters.uncertainty.mass_scale: ",
             parameters={"uncertainty.mass_scale": {"gauss": [1, 0.1]}}),
    bad_spec("both grid and parameter", "(top level): uncertainty.mass_scale: both in the grid and in the parameters",
             grid={"uncertainty.mass_scale": [0.9]}, parameters={"uncertainty.mass_scale": {"uniform": [0.8, 1.2]}}),
    Case("a draw no scenario takes", ("campaign", "spec.yaml", "--quiet"), "campaign short, run 0: ",
         setup=spec(parameters={"uncertainty.mass": {"uniform": [0.8, 1.2]}})),
    Case("zero workers", ("campaign", "spec.yaml", "--workers", "0"), "aeroarm campaign: argument --workers",
         setup=spec()),
    Case("out is a run", ("campaign", "spec.yaml", "--out", "{run}", "--quiet"),
         "--out {run}: is an aeroarm run output", setup=spec()),
    Case("out is a user's folder", ("campaign", "spec.yaml", "--out", "mine", "--quiet"),
         "--out mine: exists and is not an aeroarm output", setup=lambda tmp: (spec()(tmp), folder_with("mine")(tmp))),
    Case("out is a file", ("campaign", "spec.yaml", "--out", "notes.txt", "--quiet"),
         "--out notes.txt: exists and is not a directory",
         setup=lambda tmp: (spec()(tmp), (tmp / "notes.txt").write_text("mine"))),
]


@cases(CASES)
def test_campaign_refuses(case: Case, tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str],
                          monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, short_run, capsys, monkeypatch)
