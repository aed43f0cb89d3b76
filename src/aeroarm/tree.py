"""YAML trees (nested dicts and lists): parsing, merging profiles and parents, dotted overrides."""

from __future__ import annotations

import re
from typing import Any

import yaml

from aeroarm.errors import InputError


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading ``1e-6`` as a number (YAML 1.2) rather than the string YAML 1.1 makes it."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?|[0-9][0-9_]*[eE][-+]?[0-9]+|\.[0-9_]+(?:[eE][-+]?[0-9]+)?)$"
               r"|^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$"),
    list("-+0123456789."),
)


def parse_yaml(text: str) -> Any:
    """The tree of a YAML document (safe: plain data only); ``1e-6`` is a float. Raises ``yaml.YAMLError``."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader is a SafeLoader


def deep_merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``override`` on top of ``base``: mappings merge key by key, anything else (lists too) replaces."""
    merged = dict(base)
    for key, value in override.items():
        merged[key] = deep_merge(base[key], value) if isinstance(value, dict) and isinstance(base.get(key), dict) else value
    return merged


def set_dotted(tree: dict[str, Any], dotted: str, value: Any) -> None:
    """Set ``a.b.0.c = value`` in a YAML tree (integers index lists; missing sections are created)."""
    keys = dotted.split(".")
    node: Any = tree
    for depth, key in enumerate(keys):
        last = depth == len(keys) - 1
        if isinstance(node, list):
            if not (key.isdigit() and int(key) < len(node)):
                raise InputError(f"{dotted}: '{key}' is not an index of a list of {len(node)}", option="--set")
            key = int(key)
        elif not isinstance(node, dict):
            raise InputError(f"{dotted}: '{keys[depth - 1]}' is not a section", option="--set")
        if last:
            node[key] = value
        elif isinstance(node, dict):
            if key not in node and keys[depth + 1].isdigit():
                raise InputError(f"{dotted}: '{key}' is not a list in the scenario file (a default is not "
                                 f"indexed); set it whole, e.g. {'.'.join(keys[:depth + 1])}=[...]", option="--set")
            node = node.setdefault(key, {})
        else:
            node = node[key]
