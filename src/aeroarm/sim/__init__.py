"""Scenarios, the closed-loop runner and metrics."""
