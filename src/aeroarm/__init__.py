"""aeroarm: constraint-aware whole-body QP control of underactuated aerial manipulators."""

__version__ = "0.1.0"
