"""Live backend: labkit's own meshcat server process, commands sent over ZeroMQ.

meshcat-python's ``Visualizer`` starts ``python -m meshcat.servers.zmqserver``
as a subprocess (``start_new_session=True``, URLs read from its stdout) but has
no working ``close()`` (``ViewerWindow`` has no ``close`` method), its
``wait()``/``get_image()`` block until a browser connects, and its web server
listens on every interface. This backend starts meshcat's bridge through
:mod:`labkit.viz.server` (bound to 127.0.0.1 unless ``LABKIT_VIEWER_HOST``
says otherwise, every page behind a random token of this viewer's own),
reads the two URL lines with a timeout, never asks the server to wait for a
browser, sends each command with a receive timeout, and :meth:`close` ends
the server by PID (SIGTERM to its process group, then SIGKILL if needed) and
reaps it.
"""

import ctypes
import os
import secrets
import selectors
import signal
import subprocess
import sys
import threading
import time

from labkit.errors import LabkitError
from labkit.viz._lower import lower_commands, pack
from labkit.viz.backend import Backend
from labkit.viz.server import HOST_ENV, TOKEN_ENV, viewer_host

__all__ = ["MeshcatBackend", "start_server"]


def _read_line(proc, deadline):
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    buf = b""
    try:
        while not buf.endswith(b"\n"):
            left = deadline - time.monotonic()
            if left <= 0 or proc.poll() is not None:
                return None
            if sel.select(timeout=min(left, 0.2)):
                ch = os.read(proc.stdout.fileno(), 1)
                if not ch:
                    return None
                buf += ch
    finally:
        sel.close()
    return buf.decode("utf-8", "replace").strip()


def _drain(stream):
    try:
        for _ in iter(lambda: stream.read(4096), b""):
            pass
    except (OSError, ValueError):
        pass


def _die_with_parent():
    """In the server's child process, before exec: on Linux, get SIGTERM when the kernel dies.

    A kernel killed by Jupyter (restart, shutdown, a crash) runs no ``close()``
    and no finaliser; without this its server would stay, holding a port
    (7000, 7001, ...), for every kernel a student ever restarted.
    """
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


def start_server(timeout=20.0, host=None, token=None):
    """Start labkit's meshcat server (:mod:`labkit.viz.server`); returns ``(proc, zmq_url, web_url)``.

    ``host`` is where its web server listens (default ``LABKIT_VIEWER_HOST``, else
    127.0.0.1), ``token`` the secret every URL of it starts with (default a new random
    one); ``web_url`` is ``http://HOST:PORT/TOKEN/``. Raises :class:`LabkitError` (after
    killing the process) if the server does not report its URLs within ``timeout`` seconds,
    :class:`~labkit.errors.InputError` if ``host`` is not an IP address.
    """
    env = dict(os.environ)
    env[HOST_ENV] = viewer_host(host)
    env[TOKEN_ENV] = token or secrets.token_hex(16)
    cmd = [sys.executable, "-u", "-m", "labkit.viz.server"]
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, env=env,
                            stderr=subprocess.DEVNULL, start_new_session=True, preexec_fn=_die_with_parent)
    deadline = time.monotonic() + timeout
    urls = {}
    while len(urls) < 2:
        line = _read_line(proc, deadline)
        if line is None:
            stop_process(proc)
            raise LabkitError(f"meshcat server did not start within {timeout:.0f} s "
                              "(is meshcat installed? pip install 'labkit-robotics[viz]')")
        for key in ("zmq_url", "web_url"):
            if line.startswith(key + "="):
                urls[key] = line.split("=", 1)[1]
    threading.Thread(target=_drain, args=(proc.stdout,), daemon=True).start()
    return proc, urls["zmq_url"], urls["web_url"]


def stop_process(proc, timeout=5.0):
    """End ``proc`` and its process group (SIGTERM, then SIGKILL), and reap it."""
    if proc.poll() is None:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(proc.pid, sig)
            except (ProcessLookupError, PermissionError):
                try:
                    proc.send_signal(sig)
                except ProcessLookupError:
                    pass
            try:
                proc.wait(timeout=timeout)
                break
            except subprocess.TimeoutExpired:
                continue
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL is not ignorable
        pass
    if proc.stdout:
        try:
            proc.stdout.close()
        except OSError:
            pass


class MeshcatBackend(Backend):
    """Sends every call to a meshcat server this object started (and stops in :meth:`close`).

    Attributes
    ----------
    pid : int
        The server's process id.
    web_url : str
        Where a browser shows the live scene: ``http://HOST:PORT/TOKEN/``.
    host : str
        The address its web server listens on (127.0.0.1 unless opened up).
    port : int
        Its web server's port.
    token : str
        The secret every URL of this server starts with.
    """

    def __init__(self, timeout=20.0, recv_timeout_ms=5000, host=None):
        import zmq  # lazy: pyzmq (meshcat's, viz extra)

        self.host = viewer_host(host)
        self.token = secrets.token_hex(16)
        self._proc, self.zmq_url, self.web_url = start_server(timeout, self.host, self.token)
        self.port = int(self.web_url.rsplit(":", 1)[1].split("/", 1)[0])
        self.pid = self._proc.pid
        self._ctx = zmq.Context.instance()
        self._sock = None
        self._recv_timeout_ms = recv_timeout_ms
        self._connect()

    def _connect(self):
        import zmq  # lazy: pyzmq (meshcat's, viz extra)

        if self._sock is not None:
            self._sock.close(linger=0)
        self._sock = self._ctx.socket(zmq.REQ)
        self._sock.setsockopt(zmq.RCVTIMEO, self._recv_timeout_ms)
        self._sock.setsockopt(zmq.SNDTIMEO, self._recv_timeout_ms)
        self._sock.setsockopt(zmq.LINGER, 0)
        self._sock.connect(self.zmq_url)

    @property
    def running(self):
        """True while the server process is alive."""
        return self._proc is not None and self._proc.poll() is None

    def _send(self, cmd):
        import zmq  # lazy: pyzmq (meshcat's, viz extra)

        if not self.running:
            raise LabkitError("the meshcat server is not running (viewer closed?)")
        try:
            for lowered in lower_commands(cmd):
                self._sock.send_multipart([lowered["type"].encode(), lowered["path"].encode(), pack(lowered)])
                self._sock.recv()
        except zmq.Again as exc:
            self._connect()  # a REQ socket is stuck after a timeout; start over
            raise LabkitError("meshcat server did not answer within "
                              f"{self._recv_timeout_ms / 1000:.0f} s") from exc

    def set_object(self, path, geometry, material):
        self._send(("set_object", path, geometry, material))

    def set_transform(self, path, T):
        self._send(("set_transform", path, T))

    def set_property(self, path, key, value):
        self._send(("set_property", path, key, value))

    def delete(self, path):
        self._send(("delete", path))

    def set_animation(self, tracks, play=True, loop=False):
        self._send(("set_animation", tracks, play, loop))

    def set_camera(self, position, target):
        self._send(("set_camera", position, target))

    def close(self):
        """Close the socket and end the server process (idempotent)."""
        if self._sock is not None:
            self._sock.close(linger=0)
            self._sock = None
        if self._proc is not None:
            stop_process(self._proc)
