"""Backend-neutral descriptions of what the viewer draws: geometry plus material.

Every drawing call of :class:`labkit.viz.Viewer` goes through a backend as
plain data built here (dicts of floats, lists and numpy arrays), so the
recording backend can be inspected in tests and the meshcat backend can lower
the same data to three.js JSON. Conventions:

- lengths in metres, colours as ``(r, g, b)`` floats in ``[0, 1]``;
- a cylinder's axis is its local **z** axis (three.js uses y; the meshcat
  lowering rotates it), centred on the origin;
- boxes, spheres and cylinders are centred on their node's origin.
"""

import numpy as np

from labkit._checks import positive
from labkit.errors import InputError

__all__ = [
    "material", "box", "cylinder", "sphere", "cone", "points", "line", "segments",
    "triad", "image_plane", "COLORS",
]

#: colours used by the robot visuals, (r, g, b) in [0, 1]
COLORS = {
    "base": (0.25, 0.27, 0.30),
    "link": (0.95, 0.55, 0.10),
    "link_alt": (0.20, 0.45, 0.85),
    "joint": (0.15, 0.15, 0.15),
    "tool": (0.60, 0.62, 0.66),
    "magnet": (0.70, 0.10, 0.10),
    "target": (0.10, 0.80, 0.25),
    "path": (0.95, 0.85, 0.10),
    "force": (0.85, 0.10, 0.75),
    "table": (0.85, 0.82, 0.75),
    "camera": (0.10, 0.10, 0.10),
}


def _rgb(color):
    if isinstance(color, str):
        if color not in COLORS:
            raise InputError(f"unknown colour name {color!r}; known: {sorted(COLORS)}")
        color = COLORS[color]
    c = np.asarray(color, dtype=float).reshape(-1)
    if c.shape != (3,) or not np.all((c >= 0) & (c <= 1)):
        raise InputError(f"colour must be (r, g, b) with values in [0, 1] or a name; got {color!r}")
    return tuple(float(v) for v in c)


def material(color="link", opacity=1.0, kind="phong", **extra):
    """A surface material: ``kind`` 'phong' (lit), 'basic' (unlit), 'line' or 'points'."""
    if kind not in ("phong", "basic", "line", "points"):
        raise InputError(f"material kind must be phong, basic, line or points; got {kind!r}")
    if not 0 < opacity <= 1:
        raise InputError(f"opacity must be in (0, 1]; got {opacity!r}")
    return {"kind": kind, "color": _rgb(color), "opacity": float(opacity), **extra}


def box(size):
    """Box with edge lengths ``size`` = (x, y, z), metres, centred on the origin."""
    s = np.asarray(size, dtype=float).reshape(-1)
    if s.shape != (3,):
        raise InputError(f"box size must be (x, y, z) in metres; got {size!r}")
    return {"kind": "box", "size": tuple(positive(v, "box size", "m") for v in s)}


def cylinder(length, radius):
    """Cylinder along local z, ``length`` and ``radius`` in metres, centred on the origin."""
    return {"kind": "cylinder", "length": positive(length, "length", "m"),
            "radius_top": positive(radius, "radius", "m"), "radius_bottom": float(radius)}


def cone(length, radius):
    """Cone along local z (apex at +length/2), metres, centred on the origin."""
    return {"kind": "cylinder", "length": positive(length, "length", "m"),
            "radius_top": 0.0, "radius_bottom": positive(radius, "radius", "m")}


def sphere(radius):
    """Sphere of ``radius`` metres."""
    return {"kind": "sphere", "radius": positive(radius, "radius", "m")}


def _xyz(p, name):
    a = np.asarray(p, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or len(a) == 0:
        raise InputError(f"{name} must have shape (N, 3) with N >= 1, metres; got shape {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"{name} holds NaN or inf; all coordinates must be finite")
    return a


def points(xyz, colors=None, size=0.004):
    """Point cloud: ``xyz`` (N, 3) metres, ``colors`` (N, 3) in [0, 1] or None, point ``size`` metres."""
    P = _xyz(xyz, "points")
    C = None
    if colors is not None:
        C = np.asarray(colors, dtype=float)
        if C.shape != P.shape:
            raise InputError(f"colors must have the shape of xyz {P.shape}; got {C.shape}")
    return {"kind": "points", "xyz": P, "colors": C, "size": positive(size, "size", "m")}


def line(xyz):
    """Polyline through the points ``xyz`` (N, 3), metres."""
    return {"kind": "line", "xyz": _xyz(xyz, "polyline")}


def segments(xyz, colors=None):
    """Separate line segments: rows 0-1, 2-3, ... of ``xyz`` (2M, 3); optional per-vertex ``colors``."""
    P = _xyz(xyz, "segments")
    if len(P) % 2:
        raise InputError(f"segments need an even number of points (pairs); got {len(P)}")
    C = None if colors is None else np.asarray(colors, dtype=float).reshape(P.shape)
    return {"kind": "segments", "xyz": P, "colors": C}


def triad(scale=0.05):
    """Frame axes x, y, z as red, green, blue segments of length ``scale`` metres."""
    s = positive(scale, "scale", "m")
    xyz = np.array([[0, 0, 0], [s, 0, 0], [0, 0, 0], [0, s, 0], [0, 0, 0], [0, 0, s]], dtype=float)
    col = np.array([[1, 0, 0], [1, 0, 0], [0, 0.8, 0], [0, 0.8, 0], [0, 0, 1], [0, 0, 1]], dtype=float)
    return segments(xyz, col)


def image_plane(width, height, png):
    """Flat rectangle ``width`` x ``height`` metres in the local x-y plane, textured with PNG bytes."""
    if not isinstance(png, (bytes, bytearray)) or not bytes(png[:8]) == b"\x89PNG\r\n\x1a\n":
        raise InputError("image_plane needs the bytes of a PNG file (use cv2.imencode('.png', img)[1].tobytes())")
    return {"kind": "image_plane", "width": positive(width, "width", "m"),
            "height": positive(height, "height", "m"), "png": bytes(png)}
