"""Errors that reach the user as one line and a non-zero exit code."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported lazily: the CLI's own imports stay light so that an early Ctrl-C is handled
    from pydantic import ValidationError


class InputError(ValueError):
    """Bad user input (file, field or value). The CLI prints it as one line and exits with code 2."""


class SimulationError(RuntimeError):
    """A simulation that went wrong (NaN, blow-up, solver failure). The CLI exits with code 1."""


def describe_validation_error(source: str, error: ValidationError) -> str:
    """One line naming ``source`` (a file or section) and the first offending field of a pydantic error."""
    first = error.errors()[0]
    field = ".".join(str(part) for part in first["loc"]) or "(top level)"
    message = first["msg"].removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        message = "unknown key"
    extra = f" (and {error.error_count() - 1} more)" if error.error_count() > 1 else ""
    return f"{source}: {field}: {message}{extra}"
