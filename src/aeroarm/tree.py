"""Edits of parsed YAML trees (nested dicts and lists): merging profiles and parents, dotted overrides."""

from __future__ import annotations

from typing import Any

from aeroarm.errors import InputError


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
                raise InputError(f"--set {dotted}: '{key}' is not an index of a list of {len(node)}")
            key = int(key)
        elif not isinstance(node, dict):
            raise InputError(f"--set {dotted}: '{keys[depth - 1]}' is not a section")
        if last:
            node[key] = value
        else:
            if isinstance(node, dict):
                node = node.setdefault(key, {})
            else:
                node = node[key]
