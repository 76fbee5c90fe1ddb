"""``labkit cad ROBOT``: a robot's printable parts (STL through openscad), their bought parts, their parameters.

One command for both robots: ``parallel_scara`` (:mod:`labkit.maker.cad`) and ``desktop_arm``
(:mod:`labkit.maker.cad_arm`). ``--list`` names the printed parts and how many of each,
``--bom`` prints the bought parts as a markdown table, ``--params`` rewrites the committed
``params.scad`` from the model, and otherwise every part (or ``--parts``) is exported as STL into
``--out`` (``--png`` adds a preview of the assembly).
"""

import argparse
import importlib
from pathlib import Path

from labkit.errors import InputError

__all__ = ["ROBOTS", "add_parser", "run"]

#: robot name -> the module that draws its parts
ROBOTS = {"parallel_scara": "labkit.maker.cad", "desktop_arm": "labkit.maker.cad_arm"}


def add_parser(sub):
    """Add ``labkit cad ROBOT ...`` to the ``labkit`` command's subparsers ``sub``."""
    c = sub.add_parser("cad", help="a robot's printable parts: STL files (openscad), --list, --bom, --png",
                       description="Export a robot's printed parts; `labkit cad ROBOT --help` lists the options.")
    c.add_argument("robot", choices=list(ROBOTS), help="which robot's parts")
    c.add_argument("args", nargs=argparse.REMAINDER, help="--out DIR, --parts NAME ..., --list, --bom, --png, --params")
    c.set_defaults(func=lambda a: run(a.robot, a.args))


def _parser(robot, parts):
    ap = argparse.ArgumentParser(prog=f"labkit cad {robot}", description=f"The printed parts of the {robot}.")
    ap.add_argument("--out", default=f"build/{robot}", help=f"folder for the STL files (default: build/{robot})")
    ap.add_argument("--parts", nargs="*", default=None, help=f"subset of: {' '.join(parts)}")
    ap.add_argument("--png", action="store_true", help="also render OUT/assembly.png")
    ap.add_argument("--params", action="store_true", help="only (re)write the committed cad/params.scad")
    ap.add_argument("--bom", action="store_true", help="only print the bought parts as a markdown table")
    ap.add_argument("--list", action="store_true", help="only list the printed parts and how many of each")
    if robot == "desktop_arm":
        ap.add_argument("--mount", default="planetary", choices=["planetary", "nema17"],
                        help="the motor face the brackets are drilled for (default: planetary)")
    return ap


def run(robot, argv=None):
    """Run ``labkit cad ROBOT`` with the options ``argv``; returns the exit status.

    Parameters
    ----------
    robot : {"parallel_scara", "desktop_arm"}
        Whose parts (a key of :data:`ROBOTS`).
    argv : list of str, optional
        ``--out DIR``, ``--parts NAME ...``, ``--png``, ``--params``, ``--bom``, ``--list`` and, for the
        desktop arm, ``--mount {planetary,nema17}``.

    Returns
    -------
    int
        0; errors raise (openscad missing or failing: :class:`labkit.errors.HardwareError`).

    Raises
    ------
    InputError
        For an unknown robot (the message lists the robots) or part.

    Examples
    --------
    >>> from labkit.maker.cad_cli import run
    >>> run("desktop_arm", ["--list"])
    base             x1
    turret           x1
    ...
    pivot_spacer     x2
    0
    >>> run("scara", ["--list"])
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: no printed parts for 'scara'; allowed: parallel_scara, desktop_arm
    """
    if robot not in ROBOTS:
        raise InputError(f"no printed parts for {robot!r}; allowed: {', '.join(ROBOTS)}")
    mod = importlib.import_module(ROBOTS[robot])   # lazy: the CAD modules read the camera model (labkit.vision)
    a = _parser(robot, mod.PARTS).parse_args(argv)
    if a.list:
        for name, n in mod.PARTS.items():
            print(f"{name:16s} x{n}")
        return 0
    params = mod.arm_params(mount=a.mount) if robot == "desktop_arm" else mod.scara_params()
    if a.params:
        print(mod.write_params(params=params))
        return 0
    if a.bom:
        print(mod.bom_markdown(params))
        return 0
    for name, path in mod.export_parts(a.out, a.parts, params).items():
        print(f"{name:16s} x{mod.PARTS[name]}  {path}")
    if a.png:
        print(mod.render_preview(Path(a.out) / "assembly.png", params))
    return 0
