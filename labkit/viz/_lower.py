"""Lower labkit's neutral scene data to meshcat commands (three.js JSON), packed with msgpack.

Used by both the live meshcat backend (sent over ZeroMQ to meshcat's server)
and the static HTML export (inlined in the page). meshcat-python is imported
here, inside the functions, so ``import labkit.viz`` stays light.
"""

import base64
import warnings

import cv2
import numpy as np

from labkit.errors import InputError

__all__ = ["lower_command", "lower_commands", "pack", "js_quaternion"]

CAMERA_OBJECT = "/Cameras/default/rotated/<object>"
#: top-level nodes shifted by -target so meshcat's orbit controls (which look at the origin) look at target
SHIFTED = ("/labkit", "/Grid", "/Axes")

# three.js cylinders run along y; labkit's run along z: rotate y onto z (Rx(+90 deg))
_Y_TO_Z = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)


def _hex(rgb):
    r, g, b = (int(round(255 * c)) for c in rgb)
    return (r << 16) | (g << 8) | b


def _material(mg, mat, texture=None):
    kind = mat.get("kind", "phong")
    color = _hex(mat["color"])
    opacity = mat.get("opacity", 1.0)
    if kind == "points":
        return mg.PointsMaterial(size=mat.get("size", 0.004), color=color)
    if kind == "line":
        return mg.LineBasicMaterial(color=color, opacity=opacity, linewidth=mat.get("linewidth", 2.0),
                                    vertexColors=mat.get("vertex_colors", False))
    cls = mg.MeshBasicMaterial if kind == "basic" else mg.MeshPhongMaterial
    return cls(color=color, opacity=opacity, map=texture)


def _f32cols(a):
    return np.ascontiguousarray(np.asarray(a, dtype=np.float32).T)


def _meshcat_geometry():
    with warnings.catch_warnings():  # meshcat's package import pulls in its server module (pyzmq deprecations)
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.geometry as mg  # lazy: meshcat (viz extra)
    return mg


def _object(geometry, mat):
    """A lowered meshcat object (three.js JSON dict) for neutral geometry + material."""
    mg = _meshcat_geometry()

    kind = geometry["kind"]
    if kind == "box":
        return mg.Mesh(mg.Box(list(geometry["size"])), _material(mg, mat)).lower()
    if kind == "sphere":
        return mg.Mesh(mg.Sphere(geometry["radius"]), _material(mg, mat)).lower()
    if kind == "cylinder":
        cyl = mg.Cylinder(geometry["length"], radiusTop=geometry["radius_top"],
                          radiusBottom=geometry["radius_bottom"])
        data = mg.Mesh(cyl, _material(mg, mat)).lower()
        data["object"]["matrix"] = list(_Y_TO_Z.T.flatten())  # three.js reads column-major
        return data
    if kind == "image_plane":
        tex = mg.ImageTexture(_texture_image(mg, geometry["png"]))
        m = dict(mat, kind="basic", color=(1.0, 1.0, 1.0))
        return mg.Mesh(mg.Box([geometry["width"], geometry["height"], 1e-4]), _material(mg, m, tex)).lower()
    if kind == "points":
        xyz = geometry["xyz"]
        colors = geometry["colors"]
        if colors is None:
            colors = np.tile(mat["color"], (len(xyz), 1))
        pm = dict(mat, kind="points", size=geometry["size"])
        return mg.Points(mg.PointsGeometry(_f32cols(xyz), _f32cols(colors)), _material(mg, pm)).lower()
    if kind in ("line", "segments"):
        colors = geometry.get("colors")
        g = mg.PointsGeometry(_f32cols(geometry["xyz"]), None if colors is None else _f32cols(colors))
        lm = dict(mat, kind="line", vertex_colors=colors is not None)
        cls = mg.Line if kind == "line" else mg.LineSegments
        return cls(g, _material(mg, lm)).lower()
    raise InputError(f"geometry kind must be box, sphere, cylinder, image_plane, points, line or segments; "
                     f"got {kind!r}")


def _texture_image(mg, png):
    """The texture as meshcat lowers images, as JPEG (quality 90) where that is smaller than the PNG.

    A table textured with a camera frame is a photograph: its PNG is several times the JPEG,
    and every saved 3-D output carries it (base64 in msgpack in base64). Images with an alpha
    channel, or that JPEG does not shrink, stay PNG.
    """
    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
    if img is not None and (img.ndim == 2 or img.shape[2] == 3):
        ok, jpg = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 90])
        if ok and len(jpg) < 0.8 * len(png):
            class Jpeg(mg.Image):
                def lower(self, object_data):
                    return {"uuid": self.uuid, "url": "data:image/jpeg;base64," + base64.b64encode(jpg).decode("ascii")}
            return Jpeg()
    return mg.PngImage(png)


def js_quaternion(T):
    """Rotation part of ``T`` (..., 4, 4) as three.js quaternions (x, y, z, w), shape (..., 4)."""
    from scipy.spatial.transform import Rotation  # lazy: scipy.spatial (0.5 s, 40 MB)

    R = np.asarray(T)[..., :3, :3]
    return Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat().reshape(R.shape[:-2] + (4,))


def _continuous(q):
    """Flip signs so consecutive quaternions (F, 4) lie in the same hemisphere (smooth slerp)."""
    q = q.copy()
    for k in range(1, len(q)):
        if np.dot(q[k], q[k - 1]) < 0:
            q[k] = -q[k]
    return q


def _animation(tracks, play, loop):
    anims = []
    for path, (times, T) in tracks.items():
        pos = np.asarray(T)[:, :3, 3]
        quat = _continuous(js_quaternion(T))
        t = [float(v) for v in times]
        anims.append({
            "path": path,
            "clip": {
                "fps": 1.0, "name": "default",
                "tracks": [
                    {"name": ".position", "type": "vector3",
                     "keys": [{"time": ti, "value": [float(v) for v in p]} for ti, p in zip(t, pos)]},
                    {"name": ".quaternion", "type": "quaternion",
                     "keys": [{"time": ti, "value": [float(v) for v in q]} for ti, q in zip(t, quat)]},
                ],
            },
        })
    return {"type": "set_animation", "animations": anims, "path": "",
            "options": {"play": bool(play), "repetitions": float("inf") if loop else 1}}


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def lower_command(cmd):
    """One recorded command tuple -> meshcat command dict (see :mod:`labkit.viz.backend`)."""
    name, *args = cmd
    if name == "set_object":
        path, geometry, mat = args
        return {"type": "set_object", "path": path, "object": _object(geometry, mat)}
    if name == "set_transform":
        path, T = args
        return {"type": "set_transform", "path": path,
                "matrix": [float(v) for v in np.asarray(T, dtype=float).T.flatten()]}
    if name == "set_property":
        path, key, value = args
        return {"type": "set_property", "path": path, "property": key, "value": _plain(value)}
    if name == "delete":
        return {"type": "delete", "path": args[0]}
    if name == "set_animation":
        return _animation(*args)
    raise InputError(f"command name (cmd[0]) must be set_object, set_transform, set_property, delete or set_animation; "
                     f"got {name!r}")


def _camera(position, target):
    rel = np.asarray(position, dtype=float) - np.asarray(target, dtype=float)
    shift = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0] + [float(-v) for v in target] + [1]  # column-major Tr(-target)
    out = [{"type": "set_transform", "path": p, "matrix": shift} for p in SHIFTED]
    # the camera sits in meshcat's y-up "rotated" frame: world (x, y, z) -> local (x, z, -y)
    out.append({"type": "set_property", "path": CAMERA_OBJECT, "property": "position",
                "value": [float(rel[0]), float(rel[2]), float(-rel[1])]})
    return out


def lower_commands(cmd):
    """One recorded command tuple -> list of meshcat command dicts (``set_camera`` becomes several)."""
    if cmd[0] == "set_camera":
        return _camera(cmd[1], cmd[2])
    return [lower_command(cmd)]


def pack(cmd_dict):
    """msgpack bytes of a lowered command (what meshcat's viewer decodes).

    An animation's keyframes go as 32-bit floats (7 significant digits: 0.1 micrometre on a
    metre, far below a pixel): they are most of a saved 3-D view (579 frames of tutorial 06's
    SCARA were 0.4 MB as 64-bit floats). Everything else keeps 64-bit floats.
    """
    import umsgpack  # lazy: umsgpack (meshcat's, viz extra)

    single = cmd_dict.get("type") == "set_animation"
    return umsgpack.packb(cmd_dict, force_float_precision="single" if single else "double")
