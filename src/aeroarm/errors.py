"""Errors that reach the user as one line and a non-zero exit code."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported lazily: the CLI's own imports stay light so that an early Ctrl-C is handled
    from pydantic import ValidationError


UNKNOWN_TYPE = "unknown_type"
"""The pydantic error type of a ``type`` that names no branch of a section (see the controller's)."""


OPTIONS = {"--set": "override", "--out": "out", "--scheduler": "scheduler"}
"""The command-line option an input comes by, and what the Python API calls it."""


class InputError(ValueError):
    """Bad user input (file, field or value). The CLI prints it as one line and exits with code 2.

    ``option``: the command-line option the input came by (``--set``, ``--out``, ``--scheduler``), whose value
    starts ``message``; the error then names it in the words of its caller: the API's ("override duration_s=-1:
    ...", its ``str``) or the command line's ("--set duration_s=-1: ...", :meth:`cli`)."""

    def __init__(self, message: str, option: str | None = None) -> None:
        self.message, self.option = message, option
        super().__init__(message if option is None else f"{OPTIONS[option]} {message}")

    def cli(self) -> str:
        """The error in the command line's words."""
        return self.message if self.option is None else f"{self.option} {self.message}"


class SimulationError(RuntimeError):
    """A simulation that went wrong (NaN, blow-up, solver failure). The CLI exits with code 1."""


def _is_field(part: str) -> bool:
    """A location step that names a field, an index or a mapping key, not one of pydantic's own names for the
    branch of a union it tried (``function-after[_bounded(), float]``, ``tuple[...]``, ``type=NAME``)."""
    return not (part.startswith("type=") or "[" in part)


def _first(error: ValidationError) -> dict:
    """The first error of a pydantic error; for a field of several types (a union), the branch that got deepest
    into the value (``{elbow: inf}`` for ``number | {joint: number}``: the mapping's entry, not "not a number")."""
    errors = error.errors()
    field = _field(errors[0])
    same = [e for e in errors if _field(e) == field or _field(e).startswith(f"{field}.")]
    return max(same, key=lambda e: len(e["loc"]))


def _field(detail: dict) -> str:
    return ".".join(str(part) for part in detail["loc"] if _is_field(str(part))) or "(top level)"


def validation_field(error: ValidationError) -> str:
    """The dotted name of the first offending field of a pydantic error (``reference.base.segments.1.target``)."""
    return _field(_first(error))


def describe_validation_error(source: str, error: ValidationError) -> str:
    """One line naming ``source`` (a file or section) and the first offending field of a pydantic error
    (:func:`validation_message`)."""
    return f"{source}: {validation_message(error)}"


def validation_message(error: ValidationError) -> str:
    """``FIELD: what is wrong`` of a pydantic error's first offending field. A ``type=NAME`` step in the location
    (the branch of a section chosen by its ``type``, such as the controller's) is left out of the field's name and
    said in the message; so are pydantic's names for a union's branches."""
    first = _first(error)
    loc = [str(part) for part in first["loc"]]
    chosen = [part.removeprefix("type=") for part in loc if part.startswith("type=")]
    field = _field(first)
    message = first["msg"].removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        message = f"unknown key (type {chosen[-1]} does not take it)" if chosen else "unknown key"
    if first["type"] == UNKNOWN_TYPE:  # a section whose type selects its fields
        given = first["input"].get("type") if isinstance(first["input"], dict) else None
        field, message = f"{field}.type", f"unknown type {given!r} ({message})"
    extra = f" (and {error.error_count() - 1} more)" if error.error_count() > 1 else ""
    return f"{field}: {message}{extra}"
