"""Every command of the CLI has its own hostile-input cases: a new command cannot be added without them."""

from __future__ import annotations

import argparse
import importlib

from aeroarm.cli import build_parser

MIN_CASES = 4


def commands(parser: argparse.ArgumentParser, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every leaf command of ``parser`` as its words (``("model", "check")``)."""
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found += commands(sub, (*prefix, name))
    return found or [prefix]


def test_every_command_has_a_hostile_input_file_with_cases() -> None:
    leaves = commands(build_parser())
    assert ("run",) in leaves and ("model", "check") in leaves
    for words in leaves:
        module = importlib.import_module(f"test_hostile_{'_'.join(words).replace('-', '_')}")
        listed = module.CASES
        assert len(listed) >= MIN_CASES, words
        assert all(case.argv[0] == words[0] for case in listed), words  # each case runs its command
