"""The live viewer starts its own meshcat server, never waits for a browser, and close() ends it (by PID)."""

import os
import time

import numpy as np
import pytest

from labkit.robots import desktop_arm

pytest.importorskip("meshcat")
pytest.importorskip("zmq")

from labkit.viz import Viewer  # noqa: E402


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
        if b"meshcat.servers.zmqserver" in cmd and ppid == os.getpid():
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
        assert v.mode == "live" and v.url.startswith("http://127.0.0.1:")
        assert pid in _server_children()
        v.show(arm, arm.qr)
        v.animate(arm, arm.random_q(5, seed=0), dt=0.1)
        assert '<iframe src="http://127.0.0.1:' in v._repr_html_()
        assert time.monotonic() - t0 < 30  # nothing waited for a browser
        # the recording mirrors the live scene, so the page can still be saved
        np.testing.assert_allclose(v.scene.world_transform("/labkit/desktop_arm/tool"), arm.fkine(arm.random_q(5, seed=0)[0]))
    finally:
        v.close()
    assert _gone(pid), f"meshcat server {pid} still running after close()"
    v.close()  # idempotent
    assert "srcdoc" in v._repr_html_()  # falls back to the static view


def test_context_manager_and_env_static(monkeypatch):
    with Viewer(live=True) as v:
        pid = v.server_pid
    assert _gone(pid)
    monkeypatch.setenv("LABKIT_VIEWER", "static")
    assert Viewer().server_pid is None


def test_no_server_left_behind():
    assert _server_children() == []
