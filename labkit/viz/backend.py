"""The small interface every drawing goes through, and the recording backend.

A backend receives five kinds of calls, all with meshcat-style paths
(``"/labkit/desktop_arm/frame1"``; a node's transform is relative to its
parent path, as in meshcat):

- ``set_object(path, geometry, material)`` -- geometry and material from
  :mod:`labkit.viz.shapes`;
- ``set_transform(path, T)`` -- ``T`` a 4x4 homogeneous matrix (metres);
- ``set_property(path, key, value)`` -- e.g. ``visible``, or a camera position;
- ``delete(path)`` -- removes the node and everything below it;
- ``set_animation(tracks, play, loop)`` -- ``tracks`` maps a path to
  ``(times, T)``: times (F,) in seconds and transforms (F, 4, 4);
- ``set_camera(position, target)`` -- the view camera at ``position`` looking
  at ``target`` (world, metres). meshcat's orbit controls always look at the
  world origin, so the meshcat lowering shifts what is drawn (``/labkit``,
  ``/Grid``, ``/Axes``) by ``-target`` on screen; the recorded scene keeps
  world coordinates.

:class:`RecordingBackend` keeps the scene as data (no server, no meshcat), so
tests can ask which objects exist and where they are, per animation frame; the
static HTML export is built from a recording.
"""

import numpy as np

from labkit._checks import as_pose
from labkit.errors import InputError

__all__ = ["Backend", "RecordingBackend", "norm_path"]


def norm_path(path):
    """``path`` as ``"/a/b"``: leading slash, no empty parts, no trailing slash.

    Parameters
    ----------
    path : str
        A scene path such as ``"labkit//robot/"``.

    Returns
    -------
    str
        The normalised path (``"/"`` for the root).

    Raises
    ------
    InputError
        If ``path`` is not a string.

    Examples
    --------
    >>> from labkit.viz.backend import norm_path
    >>> norm_path("labkit//desktop_arm/")
    '/labkit/desktop_arm'
    """
    if not isinstance(path, str):
        raise InputError(f"a scene path must be a string like '/labkit/robot'; got {path!r}")
    parts = [p for p in path.split("/") if p]
    return "/" + "/".join(parts)


def _under(path, prefix):
    return prefix == "/" or path == prefix or path.startswith(prefix + "/")


class Backend:
    """Base class: the calls a viewer backend implements (all no-ops here).

    Subclasses override the calls they need; the arguments are described in
    the module docstring. :class:`RecordingBackend` records them, the meshcat
    backend (:mod:`labkit.viz.meshcat_backend`) sends them to a server.

    Examples
    --------
    A backend that only logs transforms:

    >>> import numpy as np
    >>> from labkit.viz import Backend
    >>> class Log(Backend):
    ...     def set_transform(self, path, T):
    ...         print(path, np.round(T[:3, 3], 3))
    >>> log = Log()
    >>> log.set_transform("/labkit/target", np.eye(4))
    /labkit/target [0. 0. 0.]
    >>> log.delete("/labkit")            # not overridden: a no-op
    """

    def set_object(self, path, geometry, material):
        """Put ``geometry`` drawn with ``material`` at node ``path``."""

    def set_transform(self, path, T):
        """Set node ``path``'s 4x4 transform relative to its parent."""

    def set_property(self, path, key, value):
        """Set a property (``visible``, ``position``...) of node ``path``."""

    def delete(self, path):
        """Remove node ``path`` and its children."""

    def set_animation(self, tracks, play=True, loop=False):
        """Replace the animation: ``tracks`` {path: (times (F,), T (F, 4, 4))}."""

    def set_camera(self, position, target):
        """Put the view camera at ``position`` looking at ``target`` (3,) each, metres."""

    def close(self):
        """Release resources (servers, sockets)."""


class RecordingBackend(Backend):
    """Keeps the scene as inspectable data; every call is also appended to ``commands``.

    Attributes
    ----------
    objects : dict path -> (geometry, material)
    transforms : dict path -> (4, 4) ndarray, relative to the parent path
    properties : dict path -> dict key -> value
    tracks : dict path -> (times (F,), T (F, 4, 4)); the current animation
    camera : (position (3,), target (3,)) or None
    commands : list of tuples, every call in order (name, path, ...)

    Examples
    --------
    A cube 0.1 m to the side of its parent node, which is lifted by an animation:

    >>> import numpy as np
    >>> from labkit.viz import RecordingBackend, shapes
    >>> rec = RecordingBackend()
    >>> rec.set_object("/labkit/cube", shapes.box((0.05, 0.05, 0.05)), shapes.material("target"))
    >>> T = np.eye(4); T[:3, 3] = (0.0, 0.1, 0.0)
    >>> rec.set_transform("/labkit/cube", T)
    >>> rec.paths(), rec.geometry("/labkit/cube")
    (['/labkit/cube'], {'kind': 'box', 'size': (0.05, 0.05, 0.05)})
    >>> lift = np.tile(np.eye(4), (3, 1, 1)); lift[:, 2, 3] = [0.0, 0.1, 0.2]
    >>> rec.set_animation({"/labkit": ([0.0, 0.5, 1.0], lift)})
    >>> rec.n_frames, rec.frames("/labkit/cube")[:, :3, 3]      # world positions, metres
    (3, array([[0. , 0.1, 0. ],
           [0. , 0.1, 0.1],
           [0. , 0.1, 0.2]]))
    >>> [c[0] for c in rec.commands]
    ['set_object', 'set_transform', 'set_animation']
    """

    def __init__(self):
        self.objects = {}
        self.transforms = {}
        self.properties = {}
        self.tracks = {}
        self.play = True
        self.loop = False
        self.camera = None
        self.commands = []

    # -- the backend calls --------------------------------------------------
    def set_object(self, path, geometry, material):
        """Store ``(geometry, material)`` (dicts of :mod:`labkit.viz.shapes`) at node ``path``."""
        path = norm_path(path)
        self.objects[path] = (geometry, material)
        self.commands.append(("set_object", path, geometry, material))

    def set_transform(self, path, T):
        """Store node ``path``'s (4, 4) transform relative to its parent (metres).

        Raises
        ------
        InputError
            If ``T`` is not a 4x4 homogeneous transform.
        """
        path = norm_path(path)
        self.transforms[path] = as_pose(T, "T")
        self.commands.append(("set_transform", path, self.transforms[path]))

    def set_property(self, path, key, value):
        """Store ``properties[path][key] = value`` (e.g. ``("/Grid", "visible", False)``)."""
        path = norm_path(path)
        self.properties.setdefault(path, {})[key] = value
        self.commands.append(("set_property", path, key, value))

    def delete(self, path):
        """Forget node ``path`` and everything below it: objects, transforms, properties and tracks."""
        path = norm_path(path)
        for store in (self.objects, self.transforms, self.properties, self.tracks):
            for p in [p for p in store if _under(p, path)]:
                del store[p]
        self.commands.append(("delete", path))

    def set_animation(self, tracks, play=True, loop=False):
        """Replace the animation with ``tracks`` {path: (times (F,) s, T (F, 4, 4))}.

        Parameters
        ----------
        tracks : dict
            Node path -> times in seconds, strictly increasing, and the node's
            transforms relative to its parent at those times.
        play : bool
            Start playing when the page opens.
        loop : bool
            Repeat the animation.

        Raises
        ------
        InputError
            If a track's transforms are not (F, 4, 4) or its times do not increase strictly.
        """
        clean = {}
        for path, (times, T) in tracks.items():
            times = np.asarray(times, dtype=float).reshape(-1)
            T = np.asarray(T, dtype=float)
            if T.shape != (len(times), 4, 4):
                raise InputError(f"animation track {path}: transforms must be (F, 4, 4) for F = {len(times)} "
                                 f"times; got {T.shape}")
            if len(times) > 1 and np.any(np.diff(times) <= 0):
                raise InputError(f"animation track {path}: times must increase strictly")
            clean[norm_path(path)] = (times, T)
        self.tracks = clean
        self.play, self.loop = bool(play), bool(loop)
        self.commands.append(("set_animation", clean, self.play, self.loop))

    def set_camera(self, position, target):
        """Store the camera as ``(position (3,), target (3,))``, world metres."""
        self.camera = (np.asarray(position, dtype=float).copy(), np.asarray(target, dtype=float).copy())
        self.commands.append(("set_camera",) + self.camera)

    # -- inspection -----------------------------------------------------------
    def paths(self, prefix="/"):
        """Sorted paths of the nodes holding an object, under ``prefix``."""
        prefix = norm_path(prefix)
        return sorted(p for p in self.objects if _under(p, prefix))

    def geometry(self, path):
        """The geometry dict at ``path`` (KeyError if none)."""
        return self.objects[norm_path(path)][0]

    def transform(self, path):
        """Transform of ``path`` relative to its parent (identity if never set), (4, 4)."""
        return self.transforms.get(norm_path(path), np.eye(4)).copy()

    @property
    def n_frames(self):
        """Number of frames of the longest animation track (0 without an animation)."""
        return max((len(t) for t, _ in self.tracks.values()), default=0)

    def _local(self, path, frame):
        if frame is not None and path in self.tracks:
            times, T = self.tracks[path]
            return T[min(frame, len(times) - 1)]
        return self.transforms.get(path, np.eye(4))

    def world_transform(self, path, frame=None):
        """World pose of node ``path``, (4, 4): the product of its ancestors' transforms.

        With ``frame`` (an animation frame index), animated nodes take their
        transform at that frame (the last one for shorter tracks).
        """
        path = norm_path(path)
        parts = [p for p in path.split("/") if p]
        T = np.eye(4)
        for k in range(1, len(parts) + 1):
            T = T @ self._local("/" + "/".join(parts[:k]), frame)
        return T

    def frames(self, path):
        """World poses of ``path`` over the whole animation, (F, 4, 4)."""
        return np.stack([self.world_transform(path, k) for k in range(max(self.n_frames, 1))])

    def state_commands(self):
        """The scene as a minimal command list (objects, properties, transforms, animation) for replay."""
        out = []
        for path, (g, m) in self.objects.items():
            out.append(("set_object", path, g, m))
        for path, props in self.properties.items():
            for key, value in props.items():
                out.append(("set_property", path, key, value))
        for path, T in self.transforms.items():
            out.append(("set_transform", path, T))
        if self.camera is not None:
            out.append(("set_camera",) + self.camera)
        if self.tracks:
            out.append(("set_animation", self.tracks, self.play, self.loop))
        return out
