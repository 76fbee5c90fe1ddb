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

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> from labkit.hardware import hardware_dir
    >>> sorted(p.name for p in hardware_dir().glob("*.toml"))
    ['desktop_arm.toml', 'parallel_scara.toml']
    """
    shipped = resources.files("labkit.hardware").joinpath("data")
    if shipped.is_dir():
        return Path(os.fspath(shipped))
    return Path(__file__).resolve().parents[2] / "hardware"


def data_path(*parts):
    """Path of a shipped file, ``parts`` below :func:`hardware_dir`; ConfigError if labkit ships none.

    Parameters
    ----------
    *parts : str
        Path components, e.g. ``"urdf", "desktop_arm.urdf"`` or ``"desktop_arm", "actions.xml"``.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> from labkit.hardware import data_path
    >>> data_path("urdf", "desktop_arm.urdf").name
    'desktop_arm.urdf'
    >>> data_path("urdf", "robot.urdf")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: labkit ships no 'urdf/robot.urdf' (looked in ...)
    """
    p = hardware_dir().joinpath(*parts)
    if not p.exists():
        raise ConfigError(f"labkit ships no {'/'.join(parts)!r} (looked in {hardware_dir()})")
    return p


def robot_names():
    """Names of the shipped robot configs, sorted: what :func:`~labkit.hardware.load_robot` accepts.

    The stems of the ``*.toml`` files in :func:`hardware_dir` (empty when it is missing).

    Returns
    -------
    list of str

    Examples
    --------
    >>> from labkit.hardware import robot_names
    >>> robot_names()
    ['desktop_arm', 'parallel_scara']
    """
    d = hardware_dir()
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


def is_robot_name(value):
    """True when ``value`` reads as a config name ("desktop_arm"), not a path to a file.

    False for a non-string, an existing file, or a string with a path separator, a ``.toml`` ending
    or a leading dot.

    Examples
    --------
    >>> from labkit.hardware.configs import is_robot_name
    >>> is_robot_name("desktop_arm"), is_robot_name("my_arm.toml"), is_robot_name("robots/arm")
    (True, False, False)
    """
    if not isinstance(value, str) or not value or os.path.isfile(value):
        return False
    return not ("/" in value or os.sep in value or value.endswith(".toml") or value.startswith("."))


def robot_config(name):
    """Path of the shipped config ``name`` (one of :func:`robot_names`), for :func:`load_config`.

    Parameters
    ----------
    name : str
        "desktop_arm" or "parallel_scara".

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> from labkit.hardware import robot_config
    >>> robot_config("parallel_scara").name
    'parallel_scara.toml'
    >>> robot_config("scara")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: no robot config 'scara'; available: ['desktop_arm', 'parallel_scara'] (or give a path to a .toml)
    """
    p = hardware_dir() / f"{name}.toml"
    if is_robot_name(name) and p.is_file():
        return p
    raise ConfigError(f"no robot config {name!r}; available: {robot_names()} (or give a path to a .toml)")
