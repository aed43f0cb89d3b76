"""The protocol every QP limit follows: named rows, equality (A nu_dot = b) or inequality (G nu_dot <= h)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from aeroarm.conventions import Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs

class Limit(Protocol):
    """``name`` labels its rows (log columns ``active_NAME``, the QP's row names); ``equality`` says which kind
    its rows are; a ``relaxable`` limit is dropped when the QP with it is infeasible (the first fallback)."""

    name: str
    equality: bool
    relaxable: bool

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        """(A, b) with A nu_dot = b, or (G, h) with G nu_dot <= h."""
