"""``labkit.viz.Viewer``: robots, markers, paths and animations in a meshcat 3-D view.

Every drawing call goes through the small backend interface of
:mod:`labkit.viz.backend`. A viewer always records the scene
(``viewer.scene``, a :class:`RecordingBackend`, from which ``save_html`` and
the static notebook view are built) and, in live mode, also sends each call to
a meshcat server it started itself (``close()`` stops that server).

Live or static
--------------
``Viewer(live=None)`` decides: the argument wins, then the environment
variable ``LABKIT_VIEWER`` (``live`` or ``static``); otherwise the view is
static under CI (``CI`` set), JupyterHub (``JUPYTERHUB_*`` set) and Colab,
where a browser cannot reach a server on the kernel's machine, and outside a
notebook; live inside a local Jupyter kernel. Static views are self-contained
HTML (viewer JavaScript inlined, no network), shown inline as an iframe.

In a notebook the output is the view's own scene as the cell left it,
self-contained, and a PNG of it (:mod:`labkit.viz.notebook`), never the URL
of a server: the saved notebook, its nbconvert HTML, an untrusted copy,
GitHub and nbviewer show it with no kernel. A live server (its own port, a
random token, bound to 127.0.0.1 unless ``LABKIT_VIEWER_HOST`` opens it up:
:mod:`labkit.viz.server`) replaces the saved scene only in the browser page
where the cell ran, and only once it has answered with its token. Nothing
here ever waits for a browser.

Unless :meth:`Viewer.look_at` placed it, the camera frames every object the
view holds over its whole animation, from their bounding box
(:mod:`labkit.viz.framing`).
"""

import html as _html
import os
import secrets
import sys

import cv2
import numpy as np

from labkit._checks import positive
from labkit.errors import InputError
from labkit.viz import shapes
from labkit.viz.backend import RecordingBackend, norm_path
from labkit.viz.framing import frame_camera, scene_points
from labkit.viz.html import scene_html
from labkit.viz.meshcat_backend import MeshcatBackend
from labkit.viz.notebook import display_viewer, output_bundle, png_size
from labkit.viz.visuals import _rot_z_to, segment, visual_for

__all__ = ["Viewer", "viewer_mode"]

ROOT = "/labkit"


def _in_notebook():
    ip = sys.modules.get("IPython")
    if ip is None:
        return False
    shell = ip.get_ipython() if hasattr(ip, "get_ipython") else None
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


def viewer_mode(live=None):
    """'live' or 'static', by the module docstring's rules; ``live`` True or False decides, None asks the environment.

    Parameters
    ----------
    live : bool or None
        The caller's choice.

    Returns
    -------
    str

    Examples
    --------
    >>> from labkit.viz import viewer_mode
    >>> viewer_mode(False), viewer_mode(True), viewer_mode()      # the last: a script or a doctest
    ('static', 'live', 'static')
    """
    if live is not None:
        return "live" if live else "static"
    env = os.environ.get("LABKIT_VIEWER", "").strip().lower()
    if env in ("live", "static"):
        return env
    if env:
        raise InputError(f"LABKIT_VIEWER must be 'live' or 'static'; got {env!r}")
    if os.environ.get("CI", "").lower() not in ("", "0", "false"):
        return "static"
    if any(k.startswith("JUPYTERHUB_") for k in os.environ):
        return "static"
    if "google.colab" in sys.modules or "COLAB_RELEASE_TAG" in os.environ:
        return "static"
    return "live" if _in_notebook() else "static"


def _pose(p_or_T, name):
    a = np.asarray(p_or_T, dtype=float)
    if a.shape == (4, 4):
        return a
    if a.shape in ((3,), (2,)):
        T = np.eye(4)
        T[: len(a), 3] = a
        return T
    raise InputError(f"{name} must be a position (3,) in metres or a 4x4 pose; got shape {a.shape}")


def _png_bytes(image):
    if isinstance(image, (bytes, bytearray)):
        return bytes(image)

    img = np.asarray(image)
    if img.dtype != np.uint8:
        img = np.clip(np.asarray(img, dtype=float) * (255 if img.max() <= 1 else 1), 0, 255).astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 3:
        img = img[:, :, ::-1]  # RGB in, OpenCV writes BGR
    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise InputError(f"could not encode an image of shape {img.shape} as PNG")
    return buf.tobytes()


class Viewer:
    """A 3-D scene of robots, markers, point sets, paths and animations (metres; the module docstring's modes).

    Drawing methods return the viewer, so calls chain and a notebook cell ending in one displays the
    view; ``name`` is a node under ``/labkit/...`` (the same name updates that node), ``color`` a
    colour name of :mod:`labkit.viz.shapes`, ``frame`` a parent node (default ``/labkit``, the world).

    Parameters
    ----------
    live : bool or None
        Start a meshcat server and stream to it, static HTML only, or decide (:func:`viewer_mode`).
    title : str
        Title of exported pages.
    height : int
        Height of the inline notebook view, px.

    Examples
    --------
    The desktop arm at a target found by its geometric IK, saved as an offline page:

    >>> import numpy as np
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz import Viewer
    >>> arm = desktop_arm()
    >>> viewer = Viewer(live=False)               # static: no server, the scene is recorded
    >>> viewer.show(arm, arm.ikine_geometric([0.25, 0.05, 0.20])).target([0.25, 0.05, 0.20])
    <labkit Viewer (static), 13 objects>
    >>> np.round(viewer.scene.world_transform("/labkit/desktop_arm/tool")[:3, 3], 3)   # metres
    array([0.25, 0.05, 0.2 ])
    >>> viewer.save_html("arm.html")
    'arm.html'
    """

    def __init__(self, live=None, title="labkit viewer", height=420):
        self.mode = viewer_mode(live)
        self.title = title
        self.height = int(height)
        self.scene = RecordingBackend()
        self._live = None
        if self.mode == "live":
            self._live = MeshcatBackend()
        self.key = secrets.token_hex(8)   # names this view's live server in the browser page, never saved
        self._visuals = {}
        self._tracks = {}
        self._loop = False
        self._camera_set = False
        self._framed = None

    # -- plumbing -------------------------------------------------------------
    @property
    def backends(self):
        """The backends every call goes to: the recording, plus the live server when there is one."""
        return [self.scene] + ([self._live] if self._live is not None else [])

    @property
    def url(self):
        """The live server's web URL ``http://127.0.0.1:PORT/TOKEN/`` (its token included), or None when static."""
        return self._live.web_url if self._live is not None else None

    @property
    def server_pid(self):
        """The live server's process id, or None."""
        return self._live.pid if self._live is not None else None

    def set_object(self, path, geometry, material=None, T=None):
        """Low level: draw ``geometry`` (from :mod:`labkit.viz.shapes`) at ``path``."""
        material = material or shapes.material()
        for b in self.backends:
            b.set_object(path, geometry, material)
        if T is not None:
            self.set_transform(path, T)
        return self

    def set_transform(self, path, T):
        """Low level: node ``path``'s 4x4 transform relative to its parent path (metres)."""
        for b in self.backends:
            b.set_transform(path, T)
        return self

    def set_property(self, path, key, value):
        """Low level: a node property, e.g. ``('/Grid', 'visible', False)``."""
        for b in self.backends:
            b.set_property(path, key, value)
        return self

    def delete(self, path=ROOT):
        """Remove a node and everything below it (default: everything labkit drew)."""
        path = norm_path(path)
        for b in self.backends:
            b.delete(path)
        self._visuals = {k: v for k, v in self._visuals.items() if not (k + "/").startswith(path + "/")}
        self._tracks = {k: v for k, v in self._tracks.items() if not (k + "/").startswith(path + "/")}
        return self

    # -- camera ---------------------------------------------------------------
    def look_at(self, position, target=(0.0, 0.0, 0.0)):
        """Put the view camera at ``position`` (3,) m looking at ``target`` (3,) m; orbiting turns about the target.

        A camera placed here is kept when robots are drawn later.

        Examples
        --------
        >>> from labkit.viz import Viewer
        >>> Viewer(live=False).look_at((0.8, -0.6, 0.5), (0.2, 0.0, 0.1)).scene.camera
        (array([ 0.8, -0.6,  0.5]), array([0.2, 0. , 0.1]))
        """
        p, c = np.asarray(position, dtype=float), np.asarray(target, dtype=float)
        if p.shape != (3,) or c.shape != (3,) or np.allclose(p, c):
            raise InputError("look_at needs two different 3-D points (camera position, target), metres")
        for b in self.backends:
            b.set_camera(p, c)
        self._camera_set = True
        return self

    def frame(self):
        """Point the camera at everything the view holds over its whole animation (unless :meth:`look_at` placed it).

        Called before every output, so rarely needed by hand; recomputed only when objects or the
        animation changed, not when a robot just moves (a teach pendant's view stays put).

        Examples
        --------
        A tall robot and its path in view: the camera looks at the centre of their bounding box.

        >>> import numpy as np
        >>> from labkit.robots import desktop_arm
        >>> from labkit.viz import Viewer
        >>> from labkit.viz.framing import scene_points
        >>> arm = desktop_arm()
        >>> v = Viewer(live=False).animate(arm, np.linspace(arm.qr, arm.qr + [1.5, 0, 0, 0], 30), trace=True)
        >>> position, target = v.frame().scene.camera
        >>> P = scene_points(v.scene)
        >>> bool(np.allclose(target, (P.min(axis=0) + P.max(axis=0)) / 2))
        True
        """
        if self._camera_set:
            return self
        sig = (tuple(sorted(self.scene.objects)), tuple(sorted(self.scene.properties.items(), key=str)),
               self.scene.n_frames, tuple(sorted(self.scene.tracks)))
        if sig == self._framed:
            return self
        P = scene_points(self.scene)
        if len(P):
            w, h = png_size(self.height)
            position, target = frame_camera(P, aspect=w / h)
            for b in self.backends:
                b.set_camera(position, target)
        self._framed = sig
        return self

    # -- robots ---------------------------------------------------------------
    def _robot(self, robot, name, base, frames):
        vis = visual_for(robot, frames=frames) if frames else visual_for(robot)
        name = name or vis.name
        root = f"{ROOT}/{name}"
        if root not in self._visuals:
            for path, geom, mat, T in vis.objects():
                self.set_object(f"{root}/{path}", geom, mat, T)
            self._visuals[root] = vis
        vis = self._visuals[root]
        base = np.eye(4) if base is None else _pose(base, "base")
        self.set_transform(root, base)
        return root, vis

    def show(self, robot, q=None, name=None, base=None, frames=False):
        """Draw ``robot`` (any registered model or Chain) at joint values ``q`` (n,) rad, default its ``qr``.

        ``base`` (3,) or (4, 4) m is where its base stands; ``frames`` draws every link frame as a triad
        (when the robot is first drawn); two names, two robots.

        Examples
        --------
        Two desktop arms side by side, the second with its base moved:

        >>> import numpy as np
        >>> from labkit.robots import desktop_arm
        >>> from labkit.viz import Viewer
        >>> arm = desktop_arm()
        >>> base = np.eye(4); base[:3, 3] = (0.0, 0.5, 0.0)
        >>> v = Viewer(live=False).show(arm, name="left").show(arm, [0.5, 0.8, 1.0, -0.23], name="right", base=base)
        >>> p = v.scene.world_transform("/labkit/right/tool")[:3, 3]
        >>> bool(np.allclose(p, arm.fkine([0.5, 0.8, 1.0, -0.23])[:3, 3] + [0.0, 0.5, 0.0]))
        True
        """
        root, vis = self._robot(robot, name, base, frames)
        if q is None:
            q = robot.qr
        qa, single = vis.q_batch(q)
        if not single:
            raise InputError(f"show takes one configuration, shape ({vis.n},); use animate for a trajectory")
        for path, T in vis.poses(qa).items():
            self.set_transform(f"{root}/{path}", T[0])
        return self

    def animate(self, robot, q_traj, dt=0.05, name=None, base=None, loop=False, trace=False, play=True):
        """Animate ``robot`` through ``q_traj`` (N, n) rad, one configuration every ``dt`` s (``name``, ``base`` as
        :meth:`show`).

        Several calls (different robots) share one timeline. The still view shows the first
        configuration; the saved page plays the animation (``play``, ``loop``) with play/pause/reset and
        a time slider. ``trace=True`` also draws the tool path.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.robots import desktop_arm
        >>> from labkit.viz import Viewer
        >>> arm = desktop_arm()
        >>> q = np.linspace(arm.qr, arm.qr + [0.5, 0.0, 0.0, 0.0], 20)   # base turns 0.5 rad
        >>> v = Viewer(live=False).animate(arm, q, dt=0.05, trace=True)
        >>> v.scene.n_frames, v.scene.paths("/labkit/desktop_arm/paths")
        (20, ['/labkit/desktop_arm/paths/desktop_arm_trace'])
        >>> tool = v.scene.frames("/labkit/desktop_arm/tool")[:, :3, 3]     # (20, 3), metres
        >>> bool(np.allclose(tool, arm.fkine(q)[:, :3, 3])), "labkit-play" in v.html()
        (True, True)
        """
        root, vis = self._robot(robot, name, base, False)
        qa, _ = vis.q_batch(q_traj)
        dt = positive(dt, "dt", "s")
        times = dt * np.arange(len(qa))
        poses = vis.poses(qa)
        for path, T in poses.items():
            self.set_transform(f"{root}/{path}", T[0])
            if len(qa) > 1:
                self._tracks[f"{root}/{path}"] = (times, T)
        if trace:
            self.polyline(vis.tool_positions(qa), name=f"{name or vis.name}_trace", frame=root)
        self._loop = self._loop or loop
        for b in self.backends:
            b.set_animation(self._tracks, play=play, loop=self._loop)
        return self

    # -- markers, points, paths, vision, forces -----------------------------
    def animate_node(self, path, times, poses, play=True, loop=False):
        """Animate any node (an object, a marker, a force arrow) on the robots' timeline; the still view shows the
        first pose.

        ``times`` (F,) s increase strictly and are interpolated between; ``poses`` are (F, 4, 4) relative to
        the node's parent, or positions (F, 3) m (the node keeps its orientation); ``play``, ``loop`` as
        :meth:`animate`. Later :meth:`animate` calls keep the track.

        Examples
        --------
        >>> from labkit import rounded
        >>> from labkit.viz import Viewer
        >>> v = Viewer(live=False).target([0.25, 0.05, 0.15], name="fruit")
        >>> path = [[0.25, 0.05, 0.15], [0.25, 0.0, 0.15], [0.25, -0.05, 0.15]]
        >>> v = v.animate_node("/labkit/markers/fruit", [0.0, 0.5, 1.0], path)
        >>> rounded(v.scene.frames("/labkit/markers/fruit")[:, 1, 3], 3)   # y over the frames
        array([ 0.05,  0.  , -0.05])
        """
        path = norm_path(path)
        t = np.asarray(times, dtype=float).reshape(-1)
        P = np.asarray(poses, dtype=float)
        if P.shape == (len(t), 3):
            R = self.scene.transforms.get(path, np.eye(4))[:3, :3]
            T = np.tile(np.eye(4), (len(t), 1, 1))
            T[:, :3, :3], T[:, :3, 3] = R, P
        elif P.shape == (len(t), 4, 4):
            T = P
        else:
            raise InputError(f"animate_node({path!r}): poses must be (F, 4, 4) or positions (F, 3) for F = {len(t)} "
                             f"times; got shape {P.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(T))):
            raise InputError(f"animate_node({path!r}): times and poses must be finite (no NaN)")
        if len(t) > 1 and np.any(np.diff(t) <= 0):
            raise InputError(f"animate_node({path!r}): times must increase strictly")
        self.set_transform(path, T[0])
        if len(t) > 1:
            self._tracks[path] = (t, T)
        self._loop = self._loop or loop
        for b in self.backends:
            b.set_animation(self._tracks, play=play, loop=self._loop)
        return self

    def target(self, pose, name="target", radius=0.008, color="target", frame=ROOT):
        """A target marker of ``radius`` m at a position (3,) m, or a pose (4, 4) that adds a triad, relative to
        ``frame``.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.viz import Viewer
        >>> T = np.eye(4); T[:3, 3] = (0.3, 0.0, 0.1)
        >>> Viewer(live=False).target(T, name="grasp").scene.paths("/labkit/markers")
        ['/labkit/markers/grasp/ball', '/labkit/markers/grasp/triad']
        """
        T = _pose(pose, "target pose")
        path = f"{norm_path(frame)}/markers/{name}"
        self.set_object(f"{path}/ball", shapes.sphere(radius), shapes.material(color, opacity=0.8))
        if np.asarray(pose).shape == (4, 4):
            self.set_object(f"{path}/triad", shapes.triad(4 * radius), shapes.material(kind="line"))
        return self.set_transform(path, T)

    def points(self, xyz, name="points", color="target", colors=None, size=0.004, frame=ROOT):
        """A point set (e.g. a sampled workspace) ``xyz`` (N, 3) or (N, 2) (z = 0) m, ``size`` m, ``colors`` (N, 3)
        RGB 0..1 or one ``color``.

        Examples
        --------
        >>> from labkit.robots import desktop_arm
        >>> from labkit.viz import Viewer
        >>> P = desktop_arm().sample_workspace(500, seed=0)        # (500, 3) gripper positions, m
        >>> Viewer(live=False).points(P, name="workspace").scene.geometry("/labkit/points/workspace")["xyz"].shape
        (500, 3)
        """
        P = np.asarray(xyz, dtype=float)
        if P.ndim == 2 and P.shape[1] == 2:
            P = np.column_stack([P, np.zeros(len(P))])
        geom = shapes.points(P, colors=colors, size=size)
        return self.set_object(f"{norm_path(frame)}/points/{name}", geom, shapes.material(color, kind="points"))

    def polyline(self, xyz, name="path", color="path", frame=ROOT):
        """A polyline (e.g. a trajectory) through ``xyz`` (N, 3) or (N, 2) (z = 0) m.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.viz import Viewer
        >>> s = np.linspace(0, 2 * np.pi, 50)
        >>> circle = np.column_stack([0.3 + 0.04 * np.cos(s), 0.04 * np.sin(s)])   # (50, 2): z = 0
        >>> Viewer(live=False).polyline(circle, name="circle").scene.paths()
        ['/labkit/paths/circle']
        """
        P = np.asarray(xyz, dtype=float)
        if P.ndim == 2 and P.shape[1] == 2:
            P = np.column_stack([P, np.zeros(len(P))])
        return self.set_object(f"{norm_path(frame)}/paths/{name}", shapes.line(P), shapes.material(color, kind="line"))

    def table(self, size=(0.4, 0.3), image=None, center=(0.0, 0.1), z=0.0, name="table"):
        """A table plane ``size`` (x, y) m centred on ``center`` at height ``z``, optionally textured with ``image``.

        ``image`` is RGB (H, W, 3) uint8 or floats 0..1, or PNG bytes; its top row lies towards +y, its
        first column towards -x.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.viz import Viewer
        >>> img = np.zeros((30, 40, 3), np.uint8); img[:10] = 255      # white strip at the +y edge
        >>> Viewer(live=False).table(size=(0.4, 0.3), image=img).scene.geometry("/labkit/scene/table")["kind"]
        'image_plane'
        """
        w, h = (float(v) for v in size)
        path = f"{ROOT}/scene/{name}"
        if image is None:
            self.set_object(path, shapes.box((w, h, 0.002)), shapes.material("table"))
            T = _pose((center[0], center[1], z - 0.001), "center")
        else:
            self.set_object(path, shapes.image_plane(w, h, _png_bytes(image)), shapes.material("table"))
            T = _pose((center[0], center[1], z), "center")
        return self.set_transform(path, T)

    def camera_frustum(self, T_world_cam, fov_deg=(60.0, 45.0), depth=0.1, name="camera", K=None,
                       image_size=None):
        """A pinhole camera drawn as a frustum at ``T_world_cam`` (4, 4) m (z forward, OpenCV's convention).

        Either ``fov_deg`` (horizontal, vertical) or the intrinsics ``K`` (3, 3) px with ``image_size``
        (width, height) px set the opening; ``depth`` is the drawn length along the optical axis, m.

        Examples
        --------
        A camera 0.5 m above the table looking straight down:

        >>> import numpy as np
        >>> from labkit.viz import Viewer
        >>> T = np.eye(4); T[:3, :3] = np.diag([1.0, -1.0, -1.0]); T[:3, 3] = (0.2, 0.0, 0.5)
        >>> K = np.array([[600.0, 0, 320], [0, 600.0, 240], [0, 0, 1]])
        >>> Viewer(live=False).camera_frustum(T, K=K, image_size=(640, 480), depth=0.2).scene.paths("/labkit/scene")
        ['/labkit/scene/camera/body', '/labkit/scene/camera/frustum']
        """
        if K is not None:
            if image_size is None:
                raise InputError("camera_frustum with K also needs image_size=(width, height) in pixels")
            K = np.asarray(K, dtype=float)
            wpx, hpx = image_size
            x0, x1 = -K[0, 2] / K[0, 0], (wpx - K[0, 2]) / K[0, 0]
            y0, y1 = -K[1, 2] / K[1, 1], (hpx - K[1, 2]) / K[1, 1]
        else:
            tx, ty = (np.tan(np.radians(float(a)) / 2) for a in fov_deg)
            x0, x1, y0, y1 = -tx, tx, -ty, ty
        c = np.array([[x0, y0, 1], [x1, y0, 1], [x1, y1, 1], [x0, y1, 1]]) * depth
        o = np.zeros(3)
        segs = [o, c[0], o, c[1], o, c[2], o, c[3], c[0], c[1], c[1], c[2], c[2], c[3], c[3], c[0]]
        path = f"{ROOT}/scene/{name}"
        self.set_object(f"{path}/frustum", shapes.segments(np.array(segs)), shapes.material("camera", kind="line"))
        self.set_object(f"{path}/body", shapes.box((0.3 * depth, 0.2 * depth, 0.15 * depth)),
                        shapes.material("camera"), _pose((0, 0, -0.075 * depth), "body"))
        return self.set_transform(path, _pose(T_world_cam, "T_world_cam"))

    def force(self, origin, f, name="force", scale=0.01, color="force"):
        """An arrow for force ``f`` (3,) N at ``origin`` (3,) m, ``scale`` m per newton; a (near) zero force hides it.

        Examples
        --------
        2 N downwards at 2 cm per newton: a 40 mm arrow whose head ends 40 mm below the origin.

        >>> from labkit import rounded
        >>> from labkit.viz import Viewer
        >>> v = Viewer(live=False).force((0.3, 0.0, 0.1), (0.0, 0.0, -2.0), scale=0.02)
        >>> rounded(v.scene.world_transform("/labkit/forces/force/head")[:3, 3], 3)   # head centre, m
        array([0.3  , 0.   , 0.066])
        """
        o, f = np.asarray(origin, dtype=float), np.asarray(f, dtype=float)
        if o.shape != (3,) or f.shape != (3,):
            raise InputError("force needs origin (3,) in metres and f (3,) in newtons")
        path = f"{ROOT}/forces/{name}"
        L = float(np.linalg.norm(f)) * scale
        if L < 1e-6:
            return self.set_property(path, "visible", False)

        head = min(0.3 * L, 0.02)
        shaft = segment((0, 0, 0), (0, 0, L - head), min(0.004, 0.1 * L))
        mat = shapes.material(color)
        if shaft:
            self.set_object(f"{path}/shaft", shaft[0], mat, shaft[1])
        self.set_object(f"{path}/head", shapes.cone(head, 2.2 * min(0.004, 0.1 * L)), mat,
                        _pose((0, 0, L - head / 2), "head"))
        T = np.eye(4)
        T[:3, :3] = _rot_z_to(f / np.linalg.norm(f))
        T[:3, 3] = o
        self.set_property(path, "visible", True)
        return self.set_transform(path, T)

    # -- output -----------------------------------------------------------------
    def html(self, title=None):
        """The scene and its animation as one self-contained HTML page (:func:`labkit.viz.html.scene_html`)."""
        return scene_html(self.frame().scene, title=title or self.title)

    def save_html(self, path, title=None):
        """Write :meth:`html` to ``path`` (UTF-8, overwritten); returns the path. It opens offline in any browser.

        Examples
        --------
        >>> from labkit.robots import ParallelScara
        >>> from labkit.viz import Viewer, network_references
        >>> path = Viewer(live=False).show(ParallelScara()).save_html("scara.html", title="SCARA at home")
        >>> page = open(path, encoding="utf-8").read()
        >>> "<title>SCARA at home</title>" in page, network_references(page)
        (True, [])
        """
        page = self.html(title)
        with open(path, "w", encoding="utf-8") as f:
            f.write(page)
        return path

    def widget_html(self):
        """One ``<iframe>`` for an ipywidgets ``HTML`` view (a teach pendant's; no scripts run there).

        The live viewer's page (its URL carries its token) while a server runs, else the static scene.
        """
        style = f"width: 100%; height: {self.height}px; border: none"
        self.frame()
        if self._live is not None and self._live.running:
            return f'<iframe src="{self.url}" style="{style}"></iframe>'
        page = scene_html(self.scene, title=self.title, compress=True)
        return f'<iframe class="labkit-static" srcdoc="{_html.escape(page, quote=True)}" style="{style}"></iframe>'

    def _repr_mimebundle_(self, include=None, exclude=None):
        """The notebook output (:func:`labkit.viz.notebook.output_bundle`): the scene's own HTML and PNG, no URL."""
        return output_bundle(self.frame())

    def _ipython_display_(self):
        """Show the view; a live one in this browser page only, saved as its own scene (:mod:`labkit.viz.notebook`)."""
        display_viewer(self.frame())

    def close(self):
        """Stop the live server, if any (the recorded scene stays available)."""
        if self._live is not None:
            self._live.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - never raise from a finaliser
            pass

    def __repr__(self):
        return f"<labkit Viewer ({self.mode}), {len(self.scene.objects)} objects>"
