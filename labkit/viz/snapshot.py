"""A PNG of a recorded scene, drawn with OpenCV from the same geometry meshcat shows.

The picture a notebook keeps beside the 3-D view, for every place that shows
no 3-D view: an untrusted notebook (JupyterLab strips its iframes), GitHub,
nbviewer, a grader's HTML export. It needs nothing but numpy and OpenCV (no
browser, no GPU, no display), so it is drawn the same way on a laptop, in CI
and on a Raspberry Pi.

The camera is the scene's (``set_camera``) with meshcat's optics (75 degree
vertical field of view, perspective); the background and the world axes are
meshcat's defaults (meshcat's ground grid, which labkit's camera shift turns
edge-on, is left out). Surfaces (boxes, spheres,
cylinders, cones) are tessellated, lit by one light from the camera's side
plus ambient light, and drawn back to front (painter's algorithm) with lines,
point sets and textured planes (their image warped into place) in the same
depth order. The still scene is drawn: an animated robot at its first frame.
"""

import cv2
import numpy as np

from labkit.errors import InputError
from labkit.viz.framing import VFOV_DEG, frame_camera, scene_points, visible

__all__ = ["scene_png", "render_scene"]

_TOP, _BOTTOM = np.array([135, 206, 250]) / 255, np.array([25, 25, 112]) / 255   # meshcat's background
_NEAR = 0.01
_SEG = 18          # cylinder segments
_LAT, _LON = 7, 14  # sphere bands


def _box_faces(size):
    a, b, c = (np.asarray(size, dtype=float) / 2)
    v = np.array([[x, y, z] for x in (-a, a) for y in (-b, b) for z in (-c, c)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return [v[list(q)] for q in quads]


def _cylinder_faces(length, r_top, r_bottom):
    a = np.linspace(0, 2 * np.pi, _SEG + 1)
    h = length / 2
    top = np.column_stack([r_top * np.cos(a), r_top * np.sin(a), np.full(len(a), h)])
    bot = np.column_stack([r_bottom * np.cos(a), r_bottom * np.sin(a), np.full(len(a), -h)])
    faces = [np.array([bot[k], bot[k + 1], top[k + 1], top[k]]) for k in range(_SEG)]
    if r_top > 0:
        faces.append(top[:-1])
    faces.append(bot[:-1][::-1])
    return faces


def _sphere_faces(r):
    th = np.linspace(0, np.pi, _LAT + 1)
    ph = np.linspace(0, 2 * np.pi, _LON + 1)
    P = r * np.stack([np.outer(np.sin(th), np.cos(ph)), np.outer(np.sin(th), np.sin(ph)),
                      np.outer(np.cos(th), np.ones_like(ph))], axis=-1)
    return [np.array([P[i, j], P[i + 1, j], P[i + 1, j + 1], P[i, j + 1]]) for i in range(_LAT) for j in range(_LON)]


def _faces(geometry):
    kind = geometry["kind"]
    if kind == "box":
        return _box_faces(geometry["size"])
    if kind == "cylinder":
        return _cylinder_faces(geometry["length"], geometry["radius_top"], geometry["radius_bottom"])
    if kind == "sphere":
        return _sphere_faces(geometry["radius"])
    return None


class _Camera:
    def __init__(self, position, target, size):
        self.p = np.asarray(position, dtype=float)
        f = np.asarray(target, dtype=float) - self.p
        self.f = f / np.linalg.norm(f)
        r = np.cross(self.f, [0.0, 0.0, 1.0])
        self.r = r / np.linalg.norm(r) if np.linalg.norm(r) > 1e-9 else np.array([1.0, 0.0, 0.0])
        self.u = np.cross(self.r, self.f)
        self.w, self.h = size
        self.focal = (self.h / 2) / np.tan(np.radians(VFOV_DEG) / 2)
        self.light = -self.f + 0.6 * self.u
        self.light /= np.linalg.norm(self.light)

    def cam(self, X):
        d = np.asarray(X, dtype=float) - self.p
        return np.column_stack([d @ self.r, d @ self.u, d @ self.f])

    def pix(self, C):
        return np.column_stack([self.w / 2 + self.focal * C[:, 0] / C[:, 2], self.h / 2 - self.focal * C[:, 1] / C[:, 2]])


def _clip(a, b):
    """The part of segment a-b (camera coordinates) in front of the near plane, or None."""
    if a[2] < _NEAR and b[2] < _NEAR:
        return None
    if a[2] < _NEAR or b[2] < _NEAR:
        t = (_NEAR - a[2]) / (b[2] - a[2])
        m = a + t * (b - a)
        return (m, b) if a[2] < _NEAR else (a, m)
    return a, b


def _bgr(rgb):
    return tuple(int(round(255 * min(max(c, 0.0), 1.0))) for c in rgb[::-1])


def _background(w, h):
    t = np.linspace(0, 1, h)[:, None]
    rows = (1 - t) * _TOP + t * _BOTTOM
    img = np.repeat((rows[:, None, ::-1] * 255).round().astype(np.uint8), w, axis=1)
    return np.ascontiguousarray(img)


def _prims(recording, cam):
    """Everything to draw as (depth, kind, payload), in any order."""
    out = []
    for path in recording.paths("/"):
        if not visible(recording, path):
            continue
        geometry, mat = recording.objects[path]
        T = recording.world_transform(path)
        color, opacity = np.asarray(mat["color"], dtype=float), mat.get("opacity", 1.0)
        faces = _faces(geometry)
        if faces is not None:
            lit = mat.get("kind", "phong") != "basic"
            for F in faces:
                W = F @ T[:3, :3].T + T[:3, 3]
                C = cam.cam(W)
                if (C[:, 2] < _NEAR).any():
                    continue
                n = np.cross(W[1] - W[0], W[2] - W[0])
                if np.linalg.norm(n) < 1e-15 and len(W) > 3:
                    n = np.cross(W[2] - W[0], W[3] - W[0])
                nn = np.linalg.norm(n)
                shade = 0.45 + 0.55 * abs(float(n @ cam.light) / nn) if (lit and nn > 0) else 1.0
                out.append((C[:, 2].mean(), "poly", (cam.pix(C), color * shade, opacity)))
            continue
        kind = geometry["kind"]
        if kind in ("line", "segments"):
            W = geometry["xyz"] @ T[:3, :3].T + T[:3, 3]
            C = cam.cam(W)
            cols = geometry.get("colors")
            pairs = zip(range(0, len(W) - 1), range(1, len(W))) if kind == "line" else \
                zip(range(0, len(W), 2), range(1, len(W), 2))
            for i, j in pairs:
                seg = _clip(C[i], C[j])
                if seg is not None:
                    c = color if cols is None else np.asarray(cols[i], dtype=float)
                    out.append(((seg[0][2] + seg[1][2]) / 2, "line", (cam.pix(np.array(seg)), c, 2)))
        elif kind == "points":
            W = geometry["xyz"] @ T[:3, :3].T + T[:3, 3]
            C = cam.cam(W)
            cols = geometry.get("colors")
            for k in np.flatnonzero(C[:, 2] > _NEAR):
                c = color if cols is None else np.asarray(cols[k], dtype=float)
                r = max(1, min(6, int(round(0.5 * geometry["size"] * cam.focal / C[k, 2]))))
                out.append((C[k, 2], "point", (cam.pix(C[k:k + 1])[0], c, r)))
        elif kind == "image_plane":
            w, h = geometry["width"] / 2, geometry["height"] / 2
            W = np.array([[-w, h, 0], [w, h, 0], [w, -h, 0], [-w, -h, 0]]) @ T[:3, :3].T + T[:3, 3]
            C = cam.cam(W)
            if (C[:, 2] > _NEAR).all():
                out.append((C[:, 2].mean(), "image", (cam.pix(C), geometry["png"])))
    return out


def _axes(recording, cam, img):
    if visible(recording, "/Axes"):
        for axis, c in ((0, (1, 0, 0)), (1, (0, 0.8, 0)), (2, (0, 0, 1))):
            e = np.zeros(3)
            e[axis] = 0.5
            seg = _clip(*cam.cam(np.array([np.zeros(3), e])))
            if seg is not None:
                _line(img, cam.pix(np.array(seg)), c, 1)


_SHIFT = 4   # sub-pixel bits for OpenCV's drawing


def _fixed(P):
    P = np.clip(P, -1e5, 1e5)
    return np.round(P * (1 << _SHIFT)).astype(np.int32)


def _line(img, P, color, width):
    cv2.line(img, tuple(_fixed(P[0])), tuple(_fixed(P[1])), _bgr(color), width, cv2.LINE_AA, _SHIFT)


def _draw(img, prim):
    _, kind, data = prim
    if kind == "poly":
        P, color, opacity = data
        if opacity >= 0.999:
            cv2.fillConvexPoly(img, _fixed(P), _bgr(color), cv2.LINE_AA, _SHIFT)
            return
        layer = img.copy()
        cv2.fillConvexPoly(layer, _fixed(P), _bgr(color), cv2.LINE_AA, _SHIFT)
        cv2.addWeighted(layer, opacity, img, 1 - opacity, 0, dst=img)
    elif kind == "line":
        P, color, width = data
        _line(img, P, color, width)
    elif kind == "point":
        p, color, r = data
        cv2.circle(img, tuple(_fixed(p)), r << _SHIFT, _bgr(color), -1, cv2.LINE_AA, _SHIFT)
    elif kind == "image":
        P, png = data
        tex = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
        if tex is None:
            return
        th, tw = tex.shape[:2]
        src = np.float32([[0, 0], [tw, 0], [tw, th], [0, th]])
        H = cv2.getPerspectiveTransform(src, np.float32(P))
        h, w = img.shape[:2]
        warped = cv2.warpPerspective(tex, H, (w, h), flags=cv2.INTER_AREA)
        mask = cv2.warpPerspective(np.full((th, tw), 255, np.uint8), H, (w, h))
        img[mask > 127] = warped[mask > 127]


def render_scene(recording, size=(672, 420), camera=None, title=None):
    """The scene as an image (H, W, 3) uint8, BGR (OpenCV's order).

    Parameters
    ----------
    recording : RecordingBackend
        The scene (its still state: animated nodes at their set transforms).
    size : (int, int)
        Width and height, pixels.
    camera : (position, target), optional
        Each (3,) in metres; default the scene's camera, else one framing every object.
    title : str, optional
        Written in the top-left corner, as the 3-D page does.

    Returns
    -------
    ndarray, shape (H, W, 3), uint8

    Raises
    ------
    InputError
        If ``size`` is not two positive pixel counts.

    Examples
    --------
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz import Viewer
    >>> from labkit.viz.snapshot import render_scene
    >>> img = render_scene(Viewer(live=False).show(desktop_arm()).scene, size=(320, 200))
    >>> img.shape, img.dtype
    ((200, 320, 3), dtype('uint8'))
    """
    w, h = (int(v) for v in size)
    if w <= 0 or h <= 0:
        raise InputError(f"size must be (width, height) in pixels, both > 0; got {size!r}")
    if camera is None:
        camera = recording.camera
    if camera is None:
        P = scene_points(recording)
        camera = frame_camera(P, aspect=w / h) if len(P) else ((3.0, 0.0, 1.0), (0.0, 0.0, 0.0))
    cam = _Camera(camera[0], camera[1], (w, h))
    img = _background(w, h)
    _axes(recording, cam, img)
    for prim in sorted(_prims(recording, cam), key=lambda p: -p[0]):
        _draw(img, prim)
    if title:
        cv2.putText(img, str(title), (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(img, str(title), (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return img


def scene_png(recording, size=(672, 420), camera=None, title=None):
    """:func:`render_scene` encoded as PNG bytes (the ``image/png`` of a notebook's 3-D output).

    Parameters
    ----------
    recording : RecordingBackend
        The scene.
    size : (int, int)
        Width and height, pixels.
    camera : (position, target), optional
        As for :func:`render_scene`.
    title : str, optional
        Written in the top-left corner.

    Returns
    -------
    bytes
        A PNG file.

    Examples
    --------
    >>> from labkit.robots import ParallelScara
    >>> from labkit.viz import Viewer
    >>> from labkit.viz.snapshot import scene_png
    >>> png = scene_png(Viewer(live=False).show(ParallelScara()).scene, title="SCARA")
    >>> png[:8] == b"\\x89PNG\\r\\n\\x1a\\n", len(png) < 200_000
    (True, True)
    """
    ok, buf = cv2.imencode(".png", render_scene(recording, size, camera, title), [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 image
        raise InputError("OpenCV could not encode the scene as PNG")
    return buf.tobytes()
