"""Whole-body control: outer-loop tasks, QP limits, inverse dynamics and allocation."""
