"""The live viewer starts its own meshcat server, never waits for a browser, and close() ends it (by PID);
a notebook page shows it only where its cell ran, and only once its server answered with its token."""

import functools
import http.server
import os
import re
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import pytest

from labkit.robots import desktop_arm

pytest.importorskip("meshcat")
pytest.importorskip("zmq")

from labkit.viz import Viewer  # noqa: E402
from labkit.viz.browser import CHROMIUM_FLAGS, find_chromium  # noqa: E402
from labkit.viz.notebook import output_bundle  # noqa: E402


def _server_children():
    """PIDs of meshcat servers whose parent is this test process."""
    out = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ")
            with open(f"/proc/{pid}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        if b"labkit.viz.server" in cmd and ppid == os.getpid():
            out.append(int(pid))
    return out


def _gone(pid):
    return not os.path.exists(f"/proc/{pid}")


def test_live_viewer_streams_and_close_stops_the_server():
    arm = desktop_arm()
    t0 = time.monotonic()
    v = Viewer(live=True)
    pid = v.server_pid
    try:
        assert v.mode == "live" and v.url == f"http://127.0.0.1:{v._live.port}/{v._live.token}/"
        assert pid in _server_children()
        v.show(arm, arm.qr)
        v.animate(arm, arm.random_q(5, seed=0), dt=0.1)
        # the output first sent registers the live server (port and token) in the page; the saved one does not
        first, saved = output_bundle(v, live=v._live)[0]["text/html"], v._repr_mimebundle_()[0]["text/html"]
        assert f'token: "{v._live.token}"' in first and v._live.token not in saved
        assert 'class="labkit-static" srcdoc=' in saved
        assert v.widget_html().startswith(f'<iframe src="{v.url}"')  # the pendant's widget view
        assert time.monotonic() - t0 < 30  # nothing waited for a browser
        # the recording mirrors the live scene, so the page can still be saved
        np.testing.assert_allclose(v.scene.world_transform("/labkit/desktop_arm/tool"), arm.fkine(arm.random_q(5, seed=0)[0]))
    finally:
        v.close()
    assert _gone(pid), f"meshcat server {pid} still running after close()"
    v.close()  # idempotent
    assert "srcdoc" in v.widget_html() and v.url not in v.widget_html()  # static only


def test_context_manager_and_env_static(monkeypatch):
    with Viewer(live=True) as v:
        pid = v.server_pid
    assert _gone(pid)
    monkeypatch.setenv("LABKIT_VIEWER", "static")
    assert Viewer().server_pid is None


def test_no_server_left_behind():
    assert _server_children() == []


# -- the notebook output in a real browser: live only in the page where it ran, else the saved scene ----
def _iframes(dom):
    """{'static': shown?, 'live': shown?} of the viewer outputs in a dumped DOM (any output shown counts)."""
    shown = {}
    for cls, style in re.findall(r'<iframe class="labkit-(static|live)"[^>]*?style="([^"]*)"', dom):
        shown[cls] = shown.get(cls, False) or "display: none" not in style
    return shown


def _chromium_dom(url, budget_ms=4000, host_rules=None):
    exe = find_chromium()
    with tempfile.TemporaryDirectory(prefix="labkit-chromium-") as profile:
        args = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}"]
        if host_rules:
            args.append(f"--host-resolver-rules={host_rules}")
        r = subprocess.run(args + ["--dump-dom", url], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


@pytest.fixture
def served(tmp_path):
    """An HTTP server on 127.0.0.1 serving tmp_path, as Jupyter serves the notebook page."""
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(tmp_path))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield tmp_path, httpd.server_address[1]
    httpd.shutdown()
    httpd.server_close()


def _page(folder, name, *bundles):
    (folder / name).write_text("<html><body>" + "".join(b["text/html"] for b in bundles) + "</body></html>",
                               encoding="utf-8")
    return name


def test_notebook_output_goes_live_only_in_its_own_page_and_server(served):
    if find_chromium() is None:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail("CI=true but no Chromium on PATH: run tools/system-deps.sh")
        pytest.skip("no Chromium installed (apt-get install chromium)")
    folder, port = served
    arm = desktop_arm()
    with Viewer(live=True) as v, Viewer(live=True) as other:
        v.show(arm, arm.qr)
        first, saved = output_bundle(v, live=v._live)[0], output_bundle(v)[0]
        # the page where the cell ran: the output first sent, then (cell finished) the saved one replacing it
        ran = _page(folder, "ran.html", first, saved)
        assert _iframes(_chromium_dom(f"http://127.0.0.1:{port}/{ran}")) == {"static": False, "live": True}
        # the saved notebook opened in another page, even while this kernel's server runs: its saved scene
        reopened = _page(folder, "reopened.html", saved)
        assert _iframes(_chromium_dom(f"http://127.0.0.1:{port}/{reopened}")) == {"static": True, "live": False}
        # a page told of another server on that port (another kernel's, a reused port): the token does not answer
        forged = dict(first, **{"text/html": first["text/html"].replace(v._live.token, other._live.token)})
        wrong = _page(folder, "wrong.html", forged)
        assert _iframes(_chromium_dom(f"http://127.0.0.1:{port}/{wrong}")) == {"static": True, "live": False}
        # JupyterLab on the robot's Pi, browser on a laptop: 127.0.0.1 would be the laptop: the saved scene stays
        remote = _chromium_dom(f"http://robot-pi.test:{port}/{ran}", host_rules="MAP robot-pi.test 127.0.0.1")
        assert _iframes(remote) == {"static": True, "live": False}
    # kernel stopped: no server answers, the saved scene stays
    assert _iframes(_chromium_dom(f"http://127.0.0.1:{port}/{ran}")) == {"static": True, "live": False}


def test_a_killed_kernel_takes_its_server_with_it(tmp_path):
    """Jupyter kills a kernel on restart or shutdown: no close(), no finaliser; the server must go too."""
    code = ("import sys, time\nfrom labkit.viz import Viewer\nv = Viewer(live=True)\n"
            "print(v.server_pid, flush=True)\ntime.sleep(120)\n")
    kernel = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        pid = int(kernel.stdout.readline())
        assert not _gone(pid)
    finally:
        kernel.kill()
        kernel.wait()
    deadline = time.monotonic() + 10
    while not _gone(pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    if not _gone(pid):
        os.kill(pid, 9)
        pytest.fail(f"meshcat server {pid} outlived its killed kernel")
