"""aeroarm: constraint-aware whole-body QP control of underactuated aerial manipulators."""

__version__ = "0.1.0"

__all__ = ["Result", "load_scenario", "simulate"]


def __getattr__(name: str) -> object:
    """The API (:mod:`aeroarm.api`), imported when first used: ``import aeroarm`` itself stays light."""
    if name in __all__:
        from aeroarm import api

        return getattr(api, name)
    raise AttributeError(f"module 'aeroarm' has no attribute {name!r}")
