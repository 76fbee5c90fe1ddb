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
        The folder (it exists in an installed wheel and in a checkout).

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
    """Path of a shipped file, e.g. ``data_path("urdf", "desktop_arm.urdf")`` or
    ``data_path("desktop_arm", "actions.xml")``.

    Parameters
    ----------
    *parts : str
        Path components below :func:`hardware_dir`.

    Returns
    -------
    pathlib.Path
        The file's path (it exists).

    Raises
    ------
    ConfigError
        If labkit ships no such file (the message names the folder looked in).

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
    """Names of the shipped robot configs, sorted (``["desktop_arm", "parallel_scara"]``).

    Returns
    -------
    list of str
        The stems of the ``*.toml`` files in :func:`hardware_dir` (empty when it is missing);
        each is a name :func:`~labkit.hardware.load_robot` accepts.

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

    Parameters
    ----------
    value : object
        What a caller passed as a robot (a name, a path, anything).

    Returns
    -------
    bool
        False for a non-string, an existing file, or a string with a path separator, a
        ``.toml`` ending or a leading dot.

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
    """Path of the shipped config ``name`` ("desktop_arm", "parallel_scara").

    Parameters
    ----------
    name : str
        One of :func:`robot_names`.

    Returns
    -------
    pathlib.Path
        The config's ``.toml`` file, for :func:`~labkit.hardware.load_config`.

    Raises
    ------
    ConfigError
        For an unknown name; the message lists the names available.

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
