"""How a run ended: one of four statuses, each with the exit code the command gives (README "Run status")."""

from __future__ import annotations

from enum import StrEnum


class RunStatus(StrEnum):
    """A run's status; the value is what ``metrics.json``, the log and a campaign's rows hold."""

    OK = "ok"
    """The vehicle did what was asked, to the end, within its limits."""
    LOST = "lost"
    """Tracking lost: an error above its ``health`` threshold for ``health.lost_after_s``, or at the end."""
    DIVERGED = "diverged"
    """The physics went wrong: an unstable or non-finite state, a tilt, position or rate beyond physical."""
    FAILED = "failed"
    """The controller could not produce a command, or the run ended outside its limits (a campaign: it raised)."""

    @property
    def exit_code(self) -> int:
        """0 for ``ok``, 1 otherwise."""
        return 0 if self is RunStatus.OK else 1
