"""The robot configs, action files and URDFs that ship with labkit, found by name.

The repository's ``hardware/`` folder is the single source of truth; the wheel
ships it as package data in ``labkit/hardware/data/`` (pyproject's
``force-include``). :func:`hardware_dir` gives that folder in an installed
wheel and the repository's ``hardware/`` in a source checkout, so
``load_robot("desktop_arm")`` works from any working folder.
"""

import os
from importlib import resources
from pathlib import Path

from labkit.errors import ConfigError

__all__ = ["data_path", "hardware_dir", "is_robot_name", "robot_config", "robot_names"]


def hardware_dir():
    """Folder of the shipped robot configs (``*.toml``), action XML and ``urdf/``.

    ``labkit/hardware/data`` of an installed wheel, else ``hardware/`` of the
    source checkout the package was imported from.
    """
    shipped = resources.files("labkit.hardware").joinpath("data")
    if shipped.is_dir():
        return Path(os.fspath(shipped))
    return Path(__file__).resolve().parents[2] / "hardware"


def data_path(*parts):
    """Path of a shipped file, e.g. ``data_path("urdf", "desktop_arm.urdf")`` or
    ``data_path("desktop_arm", "actions.xml")``; ConfigError when it is missing."""
    p = hardware_dir().joinpath(*parts)
    if not p.exists():
        raise ConfigError(f"labkit ships no {'/'.join(parts)!r} (looked in {hardware_dir()})")
    return p


def robot_names():
    """Names of the shipped robot configs, sorted (``["desktop_arm", "parallel_scara"]``)."""
    d = hardware_dir()
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


def is_robot_name(value):
    """True when ``value`` reads as a config name ("desktop_arm"), not a path to a file."""
    if not isinstance(value, str) or not value or os.path.isfile(value):
        return False
    return not ("/" in value or os.sep in value or value.endswith(".toml") or value.startswith("."))


def robot_config(name):
    """Path of the shipped config ``name`` ("desktop_arm", "parallel_scara").

    Raises
    ------
    ConfigError
        For an unknown name; the message lists the names available.
    """
    p = hardware_dir() / f"{name}.toml"
    if is_robot_name(name) and p.is_file():
        return p
    raise ConfigError(f"no robot config {name!r}; available: {robot_names()} (or give a path to a .toml)")
