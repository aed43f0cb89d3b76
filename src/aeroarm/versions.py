"""The versions of aeroarm and of the libraries that decide its numbers, as installed (read from the package
metadata: nothing is imported)."""

from __future__ import annotations

from importlib import metadata

PACKAGES = ("aeroarm", "numpy", "scipy", "mujoco", "pin", "daqp", "quadprog")


def package_versions() -> dict[str, str | None]:
    """Installed version of each of :data:`PACKAGES` (None when one is not installed)."""
    versions: dict[str, str | None] = {}
    for package in PACKAGES:
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = None
    return versions


def version_line() -> str:
    """``aeroarm X (numpy Y, ...)``: what ``aeroarm --version`` prints and a bug report needs."""
    versions = package_versions()
    libraries = ", ".join(f"{name} {versions[name]}" for name in PACKAGES[1:] if versions[name] is not None)
    return f"aeroarm {versions['aeroarm']} ({libraries})"
