"""What a 3-D view leaves in a notebook (its own scene and a PNG, no URL) and where its live server listens."""

import base64
import html
import json
import os
import re
import urllib.error
import urllib.request

import cv2
import numpy as np
import pytest

from labkit.errors import InputError
from labkit.robots import desktop_arm, panda
from labkit.viz import RecordingBackend, Viewer
from labkit.viz.framing import scene_points
from labkit.viz.notebook import display_viewer, output_bundle

TOL = 40   # a pixel differs when a channel differs by more than this (as in the browser tests)


def _png(data):
    img = cv2.imdecode(np.frombuffer(base64.b64decode(data["image/png"]), np.uint8), cv2.IMREAD_COLOR)
    assert img is not None, "image/png is not a PNG"
    return img


def _differs(a, b):
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2) > TOL


def _srcdoc(h):
    m = re.search(r'<iframe class="labkit-static" srcdoc="([^"]*)"', h)
    assert m, "no embedded static scene (iframe srcdoc)"
    return html.unescape(m.group(1))


def _commands(page):
    """The scene commands a static page decodes, as dicts (msgpack)."""
    import umsgpack

    m = re.search(r"var labkit_commands = (\[.*?\]);", page, re.S)
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(m.group(1))]


def _same_scene(page, scene):
    """The page draws exactly ``scene``'s objects, with its transforms and its animated paths."""
    cmds = _commands(page)
    assert {c["path"] for c in cmds if c["type"] == "set_object"} == set(scene.objects)
    shown = {c["path"]: np.reshape(c["matrix"], (4, 4)).T for c in cmds if c["type"] == "set_transform"}
    for path, T in scene.transforms.items():
        np.testing.assert_allclose(shown[path], T, atol=1e-9)
    anim = [c for c in cmds if c["type"] == "set_animation"]
    assert {a["path"] for c in anim for a in c["animations"]} == set(scene.tracks)


def _project(P, position, target, size, vfov_deg=75.0):
    """Pixel coordinates (M, 2) of world points through a pinhole at ``position`` looking at ``target``, z up."""
    w, h = size
    f = np.subtract(target, position)
    f = f / np.linalg.norm(f)
    r = np.cross(f, [0, 0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    d = P - position
    x, y, z = d @ r, d @ u, d @ f
    k = (h / 2) / np.tan(np.radians(vfov_deg / 2))
    return np.column_stack([w / 2 + k * x / z, h / 2 - k * y / z])


def _arm_view(**kw):
    arm = desktop_arm()
    q = np.linspace(arm.qr, arm.qr + [1.2, 0.3, -0.4, 0.0], 25)
    return Viewer(live=False, height=300, **kw).animate(arm, q, dt=0.1, trace=True)


def test_saved_output_is_the_scene_itself_with_a_png_of_it():
    v = _arm_view()
    data, meta = output_bundle(v.frame())
    h = data["text/html"]
    outside = h.split("srcdoc=")[0] + h.split("</iframe>", 1)[1]
    assert not re.search(r"https?://[\w\[]", outside), "the output outside the embedded page names a URL"
    page = _srcdoc(h)
    _same_scene(page, v.scene)  # its own scene: every object, transform and animated node
    assert 'id="labkit-play"' in page  # the animation's play bar
    # the PNG: the size of the view, and the same PNG inlined in the HTML (what is left without iframes)
    img = _png(data)
    assert img.shape[:2] == (300, 480) and meta["image/png"] == {"width": 480, "height": 300}
    untrusted = re.sub(r"<iframe.*?</iframe>|<script.*?</script>", "", h, flags=re.S)
    assert f'src="data:image/png;base64,{data["image/png"]}"' in untrusted
    assert "labkit Viewer" not in data["text/plain"] and "objects" in data["text/plain"]


def test_the_png_shows_the_robot_where_the_camera_sees_it():
    v = _arm_view().frame()
    img = _png(output_bundle(v)[0])
    empty = _png(output_bundle(Viewer(live=False, height=300))[0])
    mask = _differs(img, empty)
    assert mask.mean() > 0.02, f"the PNG differs from an empty scene's on {mask.mean():.1%} of its pixels"
    # every differing pixel lies where an independent pinhole projection puts the scene's points
    position, target = v.scene.camera
    uv = _project(scene_points(v.scene), position, target, (480, 300))
    lo, hi = uv.min(axis=0) - 12, uv.max(axis=0) + 12
    ys, xs = np.nonzero(mask[30:])  # below the title
    ys = ys + 30
    inside = (xs >= lo[0]) & (xs <= hi[0]) & (ys >= lo[1]) & (ys <= hi[1])
    # the world axes (0.5 m from the origin) may reach out of the robot's box; nothing else may
    assert inside.mean() > 0.9, f"only {inside.mean():.0%} of the drawn pixels lie where the scene projects"
    other = _png(output_bundle(Viewer(live=False, height=300).show(panda()))[0])
    assert _differs(img, other).mean() > 0.02, "the desktop arm's PNG looks like the Panda's"


def test_default_camera_frames_every_object_over_the_animation():
    for v in (_arm_view(), Viewer(live=False, height=300).show(panda(), panda().qr, frames=True)):
        position, target = v.frame().scene.camera
        P = scene_points(v.scene)
        uv = _project(P, position, target, (480, 300))
        assert (uv >= -1).all() and (uv[:, 0] <= 481).all() and (uv[:, 1] <= 301).all(), \
            f"part of the scene is outside the view: pixels {uv.min(axis=0)} .. {uv.max(axis=0)}"
        span = (uv.max(axis=0) - uv.min(axis=0)) / [480, 300]
        assert span.max() > 0.6, f"the scene fills only {span} of the view: the camera is too far"
    # a camera placed by hand is kept
    v = _arm_view().look_at((1.0, -1.0, 0.6), (0.1, 0.0, 0.1))
    np.testing.assert_allclose(v.frame().scene.camera[0], (1.0, -1.0, 0.6))


def test_an_output_stays_under_one_megabyte():
    """A large scene: the Panda's 60-frame animation with its trace, on a table textured with a camera frame."""
    from labkit import vision as V

    robot = panda()
    q = np.linspace(robot.qr, robot.qr + 0.4, 60)
    frame = V.worktable(4, seed=12).render(V.scara_camera(), seed=0)[0]   # 640x480, noisy as a webcam's
    v = Viewer(live=False, height=440).animate(robot, q, trace=True)
    v.table(size=(0.6, 0.4), image=frame[..., ::-1], center=(0.4, 0.0))
    data, _ = output_bundle(v.frame())
    size = len(data["text/html"].encode()) + len(data["image/png"])
    assert size <= 1_000_000, f"HTML + PNG of one 3-D output: {size / 1e6:.2f} MB (target 1 MB)"


class _Events:
    """IPython's EventManager, reduced to what display_viewer uses."""

    def __init__(self):
        self.callbacks = {"post_run_cell": []}

    def register(self, name, fn):
        self.callbacks[name].append(fn)

    def unregister(self, name, fn):
        self.callbacks[name].remove(fn)

    def trigger(self, name):
        for fn in list(self.callbacks[name]):
            fn(None)


def _live():
    pytest.importorskip("meshcat")
    pytest.importorskip("zmq")
    return Viewer(live=True, height=300)


def test_a_live_view_is_registered_once_and_saved_without_its_url(monkeypatch):
    import IPython
    import IPython.display

    shell = type("Shell", (), {"events": _Events()})()
    sent = []
    monkeypatch.setattr(IPython, "get_ipython", lambda: shell)
    monkeypatch.setattr(IPython.display, "display",
                        lambda data, metadata=None, raw=False, display_id=None: sent.append(("display", data, display_id)))
    monkeypatch.setattr(IPython.display, "update_display",
                        lambda data, metadata=None, raw=False, display_id=None: sent.append(("update", data, display_id)))
    with _live() as v:
        arm = desktop_arm()
        v.show(arm, arm.qr)
        did = display_viewer(v)
        token, port = v._live.token, v._live.port
        (kind, first, first_id), = sent
        assert kind == "display" and first_id == did
        assert token in first["text/html"] and f"port: {port}" in first["text/html"]
        v.show(arm, arm.qz)  # the cell goes on moving the robot
        shell.events.trigger("post_run_cell")
        assert shell.events.callbacks["post_run_cell"] == []  # once
        kind, saved, saved_id = sent[-1]
        assert kind == "update" and saved_id == did
        for part in saved.values():
            assert token not in part and not re.search(r"https?://[\w\[]", part) and f"port: {port}" not in part
        # what is saved is the scene as the cell left it
        _same_scene(_srcdoc(saved["text/html"]), v.scene)
        tool = v.scene.transforms["/labkit/desktop_arm/tool"]
        np.testing.assert_allclose(tool, arm.fkine(arm.qz), atol=1e-9)


# -- where the live server listens --------------------------------------------------------------
def _listening(pid):
    """(address, port) of every TCP socket process ``pid`` listens on, from /proc/net/tcp{,6}."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[8:-1])
    out = []
    for name, width in (("tcp", 8), ("tcp6", 32)):
        with open(f"/proc/net/{name}") as f:
            rows = f.read().splitlines()[1:]
        for row in rows:
            cols = row.split()
            if cols[3] != "0A" or cols[9] not in inodes:  # 0A: LISTEN
                continue
            hexaddr, hexport = cols[1].split(":")
            raw = bytes.fromhex(hexaddr)
            if width == 8:
                addr = ".".join(str(b) for b in raw[::-1])
            else:
                words = [raw[i:i + 4][::-1] for i in range(0, 16, 4)]
                addr = ":".join(b"".join(words).hex()[i:i + 4] for i in range(0, 32, 4))
            out.append((addr, int(hexport, 16)))
    return out


@pytest.mark.skipif(not os.path.exists("/proc/net/tcp"), reason="reads Linux's /proc/net/tcp")
def test_the_live_server_listens_on_loopback_only_and_answers_only_its_token(monkeypatch):
    monkeypatch.delenv("LABKIT_VIEWER_HOST", raising=False)
    with _live() as a, _live() as b:
        for v in (a, b):
            sockets = _listening(v.server_pid)
            assert {p for _, p in sockets} >= {v._live.port}, sockets
            assert all(addr == "127.0.0.1" for addr, _ in sockets), \
                f"the meshcat server {v.server_pid} listens beyond 127.0.0.1: {sockets}"
        assert a._live.port != b._live.port and a._live.token != b._live.token
        with urllib.request.urlopen(a.url + "ping", timeout=5) as r:
            assert json.loads(r.read()) == {"labkit": True} and r.headers["Access-Control-Allow-Origin"] == "*"
        # another kernel's token, meshcat's own page, the bare root: nothing
        for url in (f"http://127.0.0.1:{a._live.port}/{b._live.token}/ping", f"http://127.0.0.1:{a._live.port}/static/",
                    f"http://127.0.0.1:{a._live.port}/"):
            with pytest.raises(urllib.error.HTTPError) as err:
                urllib.request.urlopen(url, timeout=5)
            assert err.value.code == 404, url
        with urllib.request.urlopen(a.url, timeout=5) as r:
            page = r.read().decode()
        assert "viewer.connect(" in page and 'id="labkit-play"' in page  # the live page replays


@pytest.mark.skipif(not os.path.exists("/proc/net/tcp"), reason="reads Linux's /proc/net/tcp")
def test_labkit_viewer_host_opens_the_web_server_only(monkeypatch):
    monkeypatch.setenv("LABKIT_VIEWER_HOST", "0.0.0.0")
    with _live() as v:
        sockets = {p: addr for addr, p in _listening(v.server_pid)}
        assert sockets.pop(v._live.port) == "0.0.0.0"           # the page, for a laptop's browser
        assert set(sockets.values()) == {"127.0.0.1"}, sockets  # ZeroMQ: the kernel on this machine only
    monkeypatch.setenv("LABKIT_VIEWER_HOST", "pi.local")
    with pytest.raises(InputError, match="LABKIT_VIEWER_HOST must be an IP address"):
        Viewer(live=True)


def test_an_empty_recording_has_no_points():
    assert scene_points(RecordingBackend()).shape == (0, 3)
