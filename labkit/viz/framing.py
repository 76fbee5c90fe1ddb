"""Where a recorded scene's objects are, and a camera that frames all of them.

The viewer's default camera looks at the centre of the bounding box of every
visible object, over every frame of the animation (the robot's links as they
move, its traced path, markers, tables), from a fixed direction (in front,
to the right and above, as the hand-placed cameras of the tutorials), at the
distance where all of it fits the view. The sizes are meshcat's camera's:
a 75 degree vertical field of view (three.js ``PerspectiveCamera(75, ...)``).
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["VIEW_DIRECTION", "VFOV_DEG", "visible", "scene_points", "frame_camera"]

#: from the target towards the camera (normalised where used)
VIEW_DIRECTION = (0.75, 0.6, 0.35)
#: meshcat's camera: vertical field of view, degrees
VFOV_DEG = 75.0
_MAX_FRAMES = 24      # animation frames sampled for the bounds
_MAX_POINTS = 256     # vertices kept per point set or line


def visible(recording, path):
    """False when node ``path`` or one of its ancestors has its ``visible`` property set False.

    Parameters
    ----------
    recording : RecordingBackend
        The scene.
    path : str
        A node path such as ``"/labkit/forces/force/head"``.

    Returns
    -------
    bool

    Examples
    --------
    >>> from labkit.viz import RecordingBackend
    >>> from labkit.viz.framing import visible
    >>> rec = RecordingBackend()
    >>> rec.set_property("/labkit/forces", "visible", False)
    >>> visible(rec, "/labkit/forces/force/head"), visible(rec, "/labkit/robot")
    (False, True)
    """
    parts = [p for p in path.split("/") if p]
    for k in range(1, len(parts) + 1):
        if recording.properties.get("/" + "/".join(parts[:k]), {}).get("visible", True) is False:
            return False
    return True


def local_points(geometry):
    """Points (K, 3) of ``geometry`` in its own frame whose bounding box is the object's (metres).

    Parameters
    ----------
    geometry : dict
        A geometry of :mod:`labkit.viz.shapes`.

    Returns
    -------
    ndarray, shape (K, 3)

    Raises
    ------
    InputError
        If the geometry kind is unknown.

    Examples
    --------
    >>> from labkit.viz import shapes
    >>> from labkit.viz.framing import local_points
    >>> local_points(shapes.box((0.2, 0.1, 0.05))).max(axis=0)
    array([0.1  , 0.05 , 0.025])
    """
    kind = geometry["kind"]
    if kind == "box":
        s = np.asarray(geometry["size"], dtype=float) / 2
        return np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s
    if kind == "sphere":
        r = geometry["radius"]
        return np.vstack([np.eye(3) * r, -np.eye(3) * r])
    if kind == "cylinder":
        a = np.linspace(0, 2 * np.pi, 8, endpoint=False)
        h = geometry["length"] / 2
        ring = np.column_stack([np.cos(a), np.sin(a)])
        top = np.column_stack([ring * geometry["radius_top"], np.full(8, h)])
        bottom = np.column_stack([ring * geometry["radius_bottom"], np.full(8, -h)])
        return np.vstack([top, bottom])
    if kind == "image_plane":
        w, h = geometry["width"] / 2, geometry["height"] / 2
        return np.array([[-w, -h, 0], [w, -h, 0], [w, h, 0], [-w, h, 0]], dtype=float)
    if kind in ("points", "line", "segments"):
        P = np.asarray(geometry["xyz"], dtype=float)
        if len(P) > _MAX_POINTS:
            P = P[np.linspace(0, len(P) - 1, _MAX_POINTS).round().astype(int)]
        return P
    raise InputError(f"geometry kind must be box, sphere, cylinder, image_plane, points, line or segments; "
                     f"got {kind!r}")


def scene_points(recording, prefix="/labkit"):
    """World points (M, 3) spanning every visible object under ``prefix``, over the animation (metres).

    Parameters
    ----------
    recording : RecordingBackend
        The scene; animated nodes are sampled at up to 24 frames.
    prefix : str
        Only objects under this node count (default everything labkit draws).

    Returns
    -------
    ndarray, shape (M, 3)
        Empty (0, 3) for a scene with nothing visible.

    Examples
    --------
    A ball lifted 0.2 m by an animation spans both ends of its path:

    >>> import numpy as np
    >>> from labkit.viz import RecordingBackend, shapes
    >>> from labkit.viz.framing import scene_points
    >>> rec = RecordingBackend()
    >>> rec.set_object("/labkit/ball", shapes.sphere(0.01), shapes.material("target"))
    >>> lift = np.tile(np.eye(4), (3, 1, 1)); lift[:, 2, 3] = [0.0, 0.1, 0.2]
    >>> rec.set_animation({"/labkit/ball": ([0.0, 0.5, 1.0], lift)})
    >>> P = scene_points(rec)
    >>> np.round(P.min(axis=0), 3), np.round(P.max(axis=0), 3)
    (array([-0.01, -0.01, -0.01]), array([0.01, 0.01, 0.21]))
    """
    n = recording.n_frames
    frames = [None] if n == 0 else sorted(set(np.linspace(0, n - 1, min(n, _MAX_FRAMES)).round().astype(int)))
    out = []
    for path in recording.paths(prefix):
        if not visible(recording, path):
            continue
        P = local_points(recording.geometry(path))
        P = np.column_stack([P, np.ones(len(P))])
        for f in frames:
            out.append((recording.world_transform(path, f) @ P.T).T[:, :3])
    return np.vstack(out) if out else np.zeros((0, 3))


def frame_camera(points, direction=VIEW_DIRECTION, vfov_deg=VFOV_DEG, aspect=1.6, margin=1.3):
    """Camera ``(position, target)`` from which all ``points`` fit the view, looking at their box's centre.

    Parameters
    ----------
    points : array_like, shape (M, 3)
        World points to keep in view, metres (e.g. :func:`scene_points`).
    direction : array_like, shape (3,)
        From the target towards the camera (any length).
    vfov_deg : float
        Vertical field of view, degrees.
    aspect : float
        Width over height of the view the camera is framed for.
    margin : float
        Extra room around the points (1.3: 30 percent).

    Returns
    -------
    position, target : ndarray, shape (3,) each
        Metres.

    Raises
    ------
    InputError
        If there are no points, or they are not (M, 3) finite numbers.

    Examples
    --------
    A 1 m cube seen along the x axis fills the 75 degree view:

    >>> import numpy as np
    >>> from labkit.viz.framing import frame_camera
    >>> cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    >>> position, target = frame_camera(cube, direction=(1, 0, 0), aspect=1.0, margin=1.0)
    >>> target, np.round(position, 3)      # the near face's edges on the view's border: 0.5 + 0.5 / tan(37.5 deg)
    (array([0.5, 0.5, 0.5]), array([1.652, 0.5  , 0.5  ]))
    """
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) == 0 or not np.isfinite(P).all():
        raise InputError(f"frame_camera needs world points (M, 3), M >= 1, finite, metres; got shape {P.shape}")
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    target = (P.min(axis=0) + P.max(axis=0)) / 2
    forward = -d
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-9 else np.array([1.0, 0.0, 0.0])
    up = np.cross(right, forward)
    rel = P - target
    x, y, z = np.abs(rel @ right), np.abs(rel @ up), rel @ d
    tv = np.tan(np.radians(vfov_deg) / 2)
    th = tv * float(aspect)
    dist = float(np.max(np.maximum(z + margin * x / th, z + margin * y / tv)))
    dist = max(dist, float(np.max(z)) + 0.05, 0.05)
    return target + dist * d, target
