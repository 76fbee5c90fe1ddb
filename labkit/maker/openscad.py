"""Running OpenSCAD headless: the one place labkit's CAD modules call the ``openscad`` program.

Both robots' printed parts are OpenSCAD sources that ``include <params.scad>``, a file written
from the robot's model (:mod:`labkit.maker.cad` for the parallel SCARA,
:mod:`labkit.maker.cad_arm` for the desktop arm). Exporting copies the source into a
temporary folder beside the ``params.scad`` of the asked dimensions and runs
``openscad -o PART.stl -D part="PART" SOURCE`` once per part, a few at a time; nothing is
written next to the shipped sources. ``openscad`` is Debian's package (tools/system-deps.sh);
the env ``OPENSCAD`` names another executable.
"""

import os
import shutil
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from labkit.errors import HardwareError, InputError

__all__ = ["export_stl", "find_openscad", "params_text", "render_png"]

_MISSING = "openscad not found: install it (Debian: apt install openscad; tools/system-deps.sh)"


def _fmt(v):
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, str):
        return '"' + v + '"'
    s = f"{float(v):.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def params_text(params, head, notes=None):
    """The text of a ``params.scad``: ``head`` as comments, then one ``name = value;`` per parameter.

    Numbers are written with at most 4 decimals (0.1 um), a zero of either sign as ``0``, lists
    as OpenSCAD vectors, strings quoted.

    Parameters
    ----------
    params : dict of str to float, str or list
        The dimensions, mm and degrees, in the order to write them.
    head : list of str
        Lines of the header comment (``// `` is put in front of each non-empty one).
    notes : dict of str to str, optional
        A comment to write after some parameters' lines.

    Returns
    -------
    str
        The file's text, ending in a newline.

    Examples
    --------
    >>> from labkit.maker.openscad import params_text
    >>> print(params_text({"l1": 75.0, "home": [-1e-17, 29.3], "mount": "planetary"}, ["generated"],
    ...                   {"l1": "mm"}), end="")
    // generated
    l1 = 75;  // mm
    home = [0, 29.3];
    mount = "planetary";
    """
    notes = notes or {}
    lines = [f"// {h}" if h else "" for h in head] + [""]
    lines += [f"{k} = {_fmt(v)};" + (f"  // {notes[k]}" if k in notes else "") for k, v in params.items()]
    return "\n".join(lines) + "\n"


def find_openscad():
    """Path of the ``openscad`` executable (env ``OPENSCAD`` first), or None.

    Returns
    -------
    str or None
        The executable, or None when it is not installed (``OPENSCAD`` naming a missing program
        gives None too).

    Examples
    --------
    >>> from labkit.maker.openscad import find_openscad
    >>> find_openscad()            # doctest: +SKIP
    '/usr/bin/openscad'
    >>> exe = find_openscad()
    >>> exe is None or "openscad" in exe      # None where openscad is not installed
    True
    """
    exe = os.environ.get("OPENSCAD")
    if exe:
        return exe if shutil.which(exe) else None
    return shutil.which("openscad")


def _run(exe, args, cwd, timeout):
    try:
        res = subprocess.run([exe, *args], check=False, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise HardwareError(f"openscad {' '.join(args)} took more than {timeout} s") from None
    if res.returncode != 0 or "ERROR" in res.stderr or "WARNING: Ignoring unknown" in res.stderr:
        raise HardwareError(f"openscad {' '.join(args)} failed (exit {res.returncode}):\n{res.stderr[-2000:]}")
    return res


def _stage(source, params_text, tmp):
    """Copy ``source`` into ``tmp`` beside a ``params.scad`` holding ``params_text``."""
    source = Path(source)
    if not source.is_file():
        raise HardwareError(f"labkit ships no {source}")
    shutil.copy(source, tmp / source.name)
    (tmp / "params.scad").write_text(params_text, encoding="utf-8")
    return tmp / source.name


def export_stl(source, params_text, parts, out_dir, allowed=None, openscad=None, jobs=2, timeout=300, first=()):
    """Export one STL per part of the OpenSCAD file ``source`` into ``out_dir``; {name: path}.

    Parameters
    ----------
    source : str or Path
        The OpenSCAD file; it must ``include <params.scad>`` and pick its part by the variable
        ``part``.
    params_text : str
        The text of ``params.scad`` to export with (the dimensions, mm).
    parts : str or list of str
        Part names, each passed as ``-D part="NAME"``.
    out_dir : str or Path
        Folder for the STL files (made when missing).
    allowed : sequence of str, optional
        The part names ``source`` knows; an unknown name raises before openscad runs.
    openscad : str, optional
        The openscad executable; default :func:`find_openscad`.
    jobs : int
        openscad processes run at once.
    timeout : float
        Seconds each export may take.
    first : sequence of str
        Parts to start first (the slow ones), so the pool ends sooner.

    Returns
    -------
    dict of str to Path
        The STL file of each part, in the order asked.

    Raises
    ------
    InputError
        For a part name not in ``allowed`` (the message lists the allowed ones).
    HardwareError
        When openscad is missing or fails (its error output is in the message).

    Examples
    --------
    >>> from labkit.maker.openscad import export_stl
    >>> from labkit.maker import cad
    >>> export_stl(cad.cad_dir() / "scara.scad", cad.params_scad(), "tcp_marker", "stl")   # doctest: +SKIP
    {'tcp_marker': PosixPath('.../stl/tcp_marker.stl')}
    >>> export_stl("scara.scad", "", ["wheel"], "stl", allowed=["tcp_marker", "base"])
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: unknown part(s) wheel; allowed: tcp_marker, base
    """
    parts = [parts] if isinstance(parts, str) else list(parts)
    if allowed is not None:
        bad = [n for n in parts if n not in allowed]
        if bad:
            raise InputError(f"unknown part(s) {', '.join(map(str, bad))}; allowed: {', '.join(allowed)}")
    exe = openscad or find_openscad()
    if not exe:
        raise HardwareError(_MISSING)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="labkit-cad-") as tmp:
        scad = _stage(source, params_text, Path(tmp))

        def one(name):
            stl = (out / f"{name}.stl").resolve()
            _run(exe, ["-o", str(stl), "-D", f'part="{name}"', str(scad)], tmp, timeout)
            return name, stl

        with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as pool:
            done = dict(pool.map(one, sorted(parts, key=lambda n: n not in first)))
        return {n: done[n] for n in parts}


def render_png(source, params_text, png, openscad=None, imgsize=(1400, 1000), camera="250,320,230,0,30,60",
               timeout=300):
    """Render the ``part="assembly"`` view of ``source`` to ``png``; returns the path.

    ``camera`` is openscad's ``--camera`` (translate x,y,z, rotate x,y,z, distance or eye x,y,z,
    centre x,y,z). Without a display (CI) it runs under ``xvfb-run`` when available.

    Parameters
    ----------
    source : str or Path
        The OpenSCAD file (see :func:`export_stl`).
    params_text : str
        The text of ``params.scad`` to render with.
    png : str or Path
        The image to write (folders are made).
    openscad : str, optional
        The openscad executable; default :func:`find_openscad`.
    imgsize : (int, int)
        Image width and height, pixels.
    camera : str
        openscad's ``--camera`` argument.
    timeout : float
        Seconds the render may take.

    Returns
    -------
    pathlib.Path
        The absolute path of the PNG.

    Raises
    ------
    HardwareError
        When openscad is missing or fails.

    Examples
    --------
    >>> from labkit.maker.openscad import render_png
    >>> from labkit.maker import cad
    >>> render_png(cad.cad_dir() / "scara.scad", cad.params_scad(), "assembly.png")   # doctest: +SKIP
    PosixPath('.../assembly.png')
    """
    exe = openscad or find_openscad()
    if not exe:
        raise HardwareError(_MISSING)
    png = Path(png).resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    w, h = (int(v) for v in imgsize)
    with tempfile.TemporaryDirectory(prefix="labkit-cad-") as tmp:
        scad = _stage(source, params_text, Path(tmp))
        args = ["-o", str(png), f"--imgsize={w},{h}", f"--camera={camera}", "--viewall", "--autocenter",
                "--colorscheme=Tomorrow", "-D", 'part="assembly"', str(scad)]
        if not os.environ.get("DISPLAY") and shutil.which("xvfb-run"):
            args, exe = ["-a", exe, *args], shutil.which("xvfb-run")
        _run(exe, args, tmp, timeout)
    return png


class PrintedRobot:
    """A robot's printed parts: one OpenSCAD source and the ``params.scad`` its model's numbers give.

    :mod:`labkit.maker.cad` (the parallel SCARA) and :mod:`labkit.maker.cad_arm` (the desktop arm)
    each make one; their ``params_scad``, ``write_params``, ``bom_markdown``, ``export_parts`` and
    ``render_preview`` are its methods, each taking the robot's default dimensions when ``params``
    is None.

    Parameters
    ----------
    folder : callable
        ``folder()`` is the folder of the sources (a source checkout's or the wheel's).
    source : str
        The OpenSCAD file in that folder (see :func:`export_stl`).
    parts : dict of str to int
        The printed parts and how many of each to print.
    params : callable
        ``params()`` gives the default dimensions, mm and degrees.
    head : list of str
        The header comment of ``params.scad`` (:func:`params_text`).
    notes : dict of str to str
        Comments after some parameters' lines.
    bill : callable
        ``bill(params)`` gives the bought parts as (qty, part, where) rows.
    first : sequence of str
        Parts to export first (the slow ones).
    camera : str
        openscad's ``--camera`` for the assembly preview.

    Examples
    --------
    >>> from labkit.maker.cad import SCARA
    >>> SCARA.source, list(SCARA.parts)[:2]
    ('scara.scad', ['proximal_left', 'proximal_right'])
    """

    def __init__(self, folder, source, parts, params, head, notes, bill, first=(), camera="250,320,230,0,30,60"):
        self.folder, self.source, self.parts, self.params = folder, source, parts, params
        self.head, self.notes, self.bill, self.first, self.camera = head, notes, bill, tuple(first), camera

    def _p(self, params):
        return self.params() if params is None else params

    def params_scad(self, params=None):
        """The text of ``params.scad``: the header, then one ``name = value;`` line per parameter.

        Examples
        --------
        >>> from labkit.maker.cad import params_scad
        >>> print(params_scad().splitlines()[6])
        l1 = 75;  // proximal arms, motor axis to elbow, centre to centre
        """
        return params_text(self._p(params), self.head, self.notes)

    def write_params(self, path=None, params=None):
        """Write ``params.scad`` to ``path`` (default: beside the source); returns the path.

        Examples
        --------
        >>> from labkit.maker.cad import scara_params, write_params
        >>> path = write_params("params.scad", scara_params(magnet_d=20))
        >>> [line for line in path.read_text().splitlines() if line.startswith("magnet_d")]
        ['magnet_d = 20;']
        """
        path = Path(path) if path is not None else self.folder() / "params.scad"
        path.write_text(self.params_scad(params), encoding="utf-8")
        return path

    def bom_markdown(self, params=None):
        """The bought parts as a ``| qty | part | where |`` markdown table (``labkit cad ROBOT --bom``).

        Examples
        --------
        >>> from labkit.maker.cad_arm import bom_markdown
        >>> print(bom_markdown().splitlines()[4])
        | 12 | M4 x 10 countersunk (DIN 7991) | gearmotor faces to deck, cheek and plate |
        """
        rows = ["| qty | part | where |", "|---|---|---|"]
        rows += [f"| {q} | {what} | {where} |" for q, what, where in self.bill(self._p(params))]
        return "\n".join(rows)

    def export_parts(self, out_dir, parts=None, params=None, openscad=None, jobs=2, timeout=300):
        """Export the STL files of ``parts`` (default all) into ``out_dir``; {name: path}.

        ``openscad``, ``jobs`` and ``timeout`` are :func:`export_stl`'s; an unknown part raises
        :class:`~labkit.errors.InputError` naming the parts, openscad missing or failing
        :class:`~labkit.errors.HardwareError`.

        Examples
        --------
        >>> from labkit.maker.cad import export_parts
        >>> export_parts("stl", "tcp_marker")          # doctest: +SKIP
        {'tcp_marker': PosixPath('.../stl/tcp_marker.stl')}
        >>> export_parts("stl", "gripper")
        Traceback (most recent call last):
        ...
        labkit.errors.InputError: unknown part(s) gripper; allowed: proximal_left, proximal_right, distal_arm, base, tcp_holder, tcp_marker, camera_mount, board_locator, homing_jig
        """
        return export_stl(self.folder() / self.source, self.params_scad(params),
                          list(self.parts) if parts is None else parts, out_dir, allowed=list(self.parts),
                          openscad=openscad, jobs=jobs, timeout=timeout, first=self.first)

    def render_preview(self, png, params=None, openscad=None, imgsize=(1400, 1000), camera=None, timeout=300):
        """Render the assembly in its home pose to ``png`` (:func:`render_png`); returns the path.

        ``camera`` defaults to the robot's own view.

        Examples
        --------
        >>> from labkit.maker.cad_arm import render_preview
        >>> render_preview("arm.png", imgsize=(700, 500))     # doctest: +SKIP
        PosixPath('.../arm.png')
        """
        return render_png(self.folder() / self.source, self.params_scad(params), png, openscad=openscad,
                          imgsize=imgsize, camera=camera or self.camera, timeout=timeout)
