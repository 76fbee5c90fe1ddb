"""A real headless Chromium loads exported pages from disk: the robot shows, poses differ, nothing is fetched.

Skips (with the reason) only when no Chromium is installed and this is not CI;
under CI (env CI=true) a missing Chromium fails: ``tools/system-deps.sh``
installs it.
"""

import json
import os
import re
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from labkit.robots import desktop_arm
from labkit.viz import Viewer
from labkit.viz.browser import dump_dom, find_chromium, screenshot

cv2 = pytest.importorskip("cv2")
pytest.importorskip("meshcat")

SIZE = (800, 600)
CAMERA = ((0.36, 0.30, 0.30), (0.08, 0.0, 0.16))  # frames the 0.47 m arm: a few pixels under meshcat's default


@pytest.fixture(scope="module")
def chromium():
    exe = find_chromium()
    if exe is None:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail("CI=true but no Chromium on PATH: run tools/system-deps.sh (apt-get install chromium)")
        pytest.skip("no Chromium installed (apt-get install chromium, or tools/system-deps.sh); "
                    "the browser test needs a real headless browser")
    return exe


def _page(tmp_path, name, q=None):
    v = Viewer(live=False, title=name)
    if q is not None:
        v.show(desktop_arm(), q)
    v.look_at(*CAMERA)
    return v.save_html(str(tmp_path / f"{name}.html"))


def _changed(a, b, tol=40):
    return int((np.abs(a.astype(int) - b.astype(int)).max(axis=2) > tol).sum())


def test_screenshot_shows_the_robot_and_its_pose(chromium, tmp_path, record_property):
    arm = desktop_arm()
    qa = np.radians([0, 20, 60, 10])
    qb = np.radians([70, 60, 10, 20])
    pages = [_page(tmp_path, "empty"), _page(tmp_path, "pose_a", qa), _page(tmp_path, "pose_b", qb)]
    with ThreadPoolExecutor(3) as pool:
        shots = list(pool.map(lambda p: screenshot(p, p[:-5] + ".png", size=SIZE, budget_ms=3000), pages))
    empty, a, b = (cv2.imread(s) for s in shots)
    assert empty.shape == a.shape == (SIZE[1], SIZE[0], 3)
    robot_a, robot_b, a_vs_b = _changed(empty, a), _changed(empty, b), _changed(a, b)
    record_property("robot_pixels_pose_a", robot_a)
    record_property("robot_pixels_pose_b", robot_b)
    record_property("pixels_differing_a_b", a_vs_b)
    print(f"\nscreenshot {SIZE[0]}x{SIZE[1]}: robot pixels pose A {robot_a}, pose B {robot_b}, A vs B {a_vs_b}")
    total = SIZE[0] * SIZE[1]
    assert robot_a > 0.02 * total and robot_b > 0.02 * total, "the robot is (nearly) invisible"
    assert a_vs_b > 0.01 * total, "two different poses gave (nearly) the same image"
    assert arm.n == 4


def test_page_fetches_nothing_from_the_network(chromium, tmp_path):
    """The page itself lists every resource it loaded (Resource Timing); only data: URLs are allowed."""
    path = _page(tmp_path, "probe", desktop_arm().qr)
    page = open(path, encoding="utf-8").read()
    probe = ("<script>window.addEventListener('load', function () { setTimeout(function () {"
             "var e = document.createElement('pre'); e.id = 'labkit-resources';"
             "e.textContent = JSON.stringify(performance.getEntriesByType('resource').map(function (r) {"
             " return r.name; })); document.body.appendChild(e); }, 500); });</script>")
    with open(path, "w", encoding="utf-8") as f:
        f.write(page.replace("</body>", probe + "</body>"))
    dom = dump_dom(path, budget_ms=2000)
    m = re.search(r'<pre id="labkit-resources">(.*?)</pre>', dom, re.S)
    assert m, "the page did not finish loading in Chromium"
    fetched = [u for u in json.loads(m.group(1).replace("&quot;", '"')) if not u.startswith("data:")]
    assert fetched == []
    assert "window.labkit_ready" in page
