"""Static HTML export: viewer code and scene inlined, nothing fetched from the network; the CLI and the demo page."""

import base64
import re

import numpy as np
import pytest

from labkit import cli
from labkit.robots import ParallelScara, desktop_arm
from labkit.viz import Viewer, demo_html, network_references
from labkit.viz.html import viewer_js_path


def _commands(page):
    import umsgpack

    m = re.search(r"var labkit_commands = (\[.*?\]);", page, re.S)
    import json

    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(m.group(1))]


def test_static_html_inlines_viewer_and_scene(tmp_path):
    arm = desktop_arm()
    v = Viewer(live=False, title="arm <test>")
    v.show(arm, arm.qr)
    path = v.save_html(tmp_path / "arm.html")
    page = open(path, encoding="utf-8").read()
    with open(viewer_js_path(), encoding="utf-8") as f:
        js = f.read()
    assert js in page  # meshcat's viewer bundle, inlined verbatim
    assert "arm &lt;test&gt;" in page
    cmds = _commands(page)
    set_objects = {c["path"] for c in cmds if c["type"] == "set_object"}
    assert set_objects == set(v.scene.objects)
    tool = [c for c in cmds if c["type"] == "set_transform" and c["path"] == "/labkit/desktop_arm/tool"]
    np.testing.assert_allclose(np.reshape(tool[0]["matrix"], (4, 4)).T, arm.fkine(arm.qr), atol=1e-9)
    assert 'id="labkit-play"' not in page  # no play bar without an animation


def test_static_html_references_no_network_url(tmp_path):
    v = Viewer(live=False)
    v.animate(ParallelScara(), ParallelScara().ikine_geometric(ParallelScara().sample_workspace(5, seed=0)), dt=0.2)
    v.table(image=np.full((4, 4, 3), 200, np.uint8))
    page = v.html()
    assert network_references(page) == []
    # no element pulls a resource: every src/href is absent (the only URLs are data: textures)
    assert not re.search(r"<(script|link|img|iframe)[^>]*\s(src|href)=", page, re.I)
    # the URL-looking strings in meshcat's bundle are XML namespace names only
    assert set(re.findall(r"https?://[^\s\"'<>()]*", page)) <= {"http://www.w3.org/1999/xhtml"}
    assert "data:image/png;base64," in str(_commands(page))


@pytest.mark.parametrize("bad", [
    '<script src="https://cdn.example.org/three.js"></script>',
    '<link rel="stylesheet" href="//fonts.example.org/a.css">',
    '<img src="pic.png">',
    '<style>body { background: url(https://x.org/a.png) }</style>',
    '<script>import("https://esm.sh/three")</script>',
])
def test_network_references_catches_fetches(bad):
    assert network_references(f"<html><body>{bad}</body></html>")


@pytest.mark.parametrize("fine", ['<img src="data:image/png;base64,iVBORw0KGgo=">', "<img src='data:image/png;base64,AA'>",
                                  '<img src=data:image/gif;base64,R0lG>', '<a href="#top"></a><link href="#x">'])
def test_network_references_lets_inline_data_through(fine):
    """A quoted data: URL loads nothing (it was once reported as a fetch: the quote matched before the check)."""
    assert network_references(f"<html><body>{fine}</body></html>") == []


def test_animation_page_has_play_controls(tmp_path):
    arm = desktop_arm()
    v = Viewer(live=False).animate(arm, arm.random_q(10, seed=0), dt=0.1, loop=True)
    page = v.html()
    for token in ('id="labkit-play"', 'id="labkit-pause"', 'id="labkit-reset"', 'id="labkit-time"'):
        assert token in page
    anim = [c for c in _commands(page) if c["type"] == "set_animation"]
    assert len(anim) == 1 and anim[0]["options"]["repetitions"] == float("inf")
    clip = {a["path"]: a["clip"] for a in anim[0]["animations"]}["/labkit/desktop_arm/tool"]
    keys = clip["tracks"][0]["keys"]
    assert len(keys) == 10 and keys[-1]["time"] == pytest.approx(0.9)
    np.testing.assert_allclose(keys[3]["value"], arm.fkine(arm.random_q(10, seed=0)[3])[:3, 3], atol=1e-9)


def test_demo_html_animates_all_three_robots(tmp_path):
    path = demo_html(str(tmp_path / "demo.html"))
    page = open(path, encoding="utf-8").read()
    anim = [c for c in _commands(page) if c["type"] == "set_animation"][0]
    roots = {a["path"].split("/")[2] for a in anim["animations"]}
    assert roots == {"desktop_arm", "panda", "parallel_scara"}
    assert network_references(page) == []


def test_cli_view_writes_html(tmp_path, capsys):
    out = tmp_path / "scara.html"
    assert cli.main(["view", "scara", "--html", str(out), "--q", "120", "60"]) == 0
    assert out.exists() and "parallel SCARA" in capsys.readouterr().out
    assert cli.main(["view", "desktop-arm", "--html", str(tmp_path / "a.html"), "--animate"]) == 0
    assert cli.main(["view", "panda", "--html", str(tmp_path / "p.html"), "--q", "1", "2"]) == 2


def test_camera_is_recorded_in_world_and_shifted_on_screen():
    v = Viewer(live=False).show(desktop_arm())
    v.look_at((0.5, 0.4, 0.3), (0.1, 0.0, 0.15))
    pos, target = v.scene.camera
    np.testing.assert_allclose(target, (0.1, 0.0, 0.15))
    np.testing.assert_allclose(v.scene.world_transform("/labkit/desktop_arm/frame0"), np.eye(4))  # world untouched
    cmds = _commands(v.html())
    shift = [c for c in cmds if c["type"] == "set_transform" and c["path"] == "/labkit"]
    np.testing.assert_allclose(np.reshape(shift[-1]["matrix"], (4, 4)).T[:3, 3], (-0.1, 0.0, -0.15))
    cam = [c for c in cmds if c["type"] == "set_property" and c["path"] == "/Cameras/default/rotated/<object>"]
    np.testing.assert_allclose(cam[-1]["value"], (0.4, 0.15, -0.4))  # y-up camera frame: (x, z, -y)
