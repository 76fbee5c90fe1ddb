"""labkit's live 3-D server: meshcat's ZeroMQ/websocket bridge on one host, behind a token.

Run by :mod:`labkit.viz.meshcat_backend` as ``python -m labkit.viz.server``,
one process per live viewer (so one per kernel at least), each on its own
port. It is meshcat-python's own ``ZMQWebSocketBridge`` (the scene tree, the
websocket protocol, the ZeroMQ commands), with three changes:

- **where it listens**: meshcat 0.3's bridge binds ZeroMQ to 127.0.0.1 but its
  web server to every interface (``0.0.0.0:7000``: anyone on a classroom
  network could open a student's viewer). Here the web server binds
  ``LABKIT_VIEWER_HOST`` (default ``127.0.0.1``); ZeroMQ, which only the
  kernel on this machine talks to, always binds 127.0.0.1.
- **a token**: every page and the websocket live under ``/<token>/``, a random
  secret the kernel hands over in the environment (``LABKIT_VIEWER_TOKEN``,
  which other users cannot read), so a page of one kernel can never be
  answered by another kernel's server on a reused port. Anything else is a 404;
  meshcat's own ``/static/`` page is not served.
- **the page**: ``/<token>/`` is labkit's live page (meshcat's viewer with a
  play / pause / reset bar and a time slider that replay the animation at any
  time, :func:`labkit.viz.html.live_page`), ``/<token>/ws`` its websocket,
  ``/<token>/ping`` answers ``{"labkit": true}`` to a notebook output checking,
  before it shows the live view, that this is its own kernel's server.

Opening the viewer up (the robot's Pi over Wi-Fi, the browser on a laptop):
start Jupyter with ``LABKIT_VIEWER_HOST=0.0.0.0`` in its environment (the
kernel inherits it); see the README's *For students*.
"""

import ipaddress
import json
import os
import sys

from labkit.errors import InputError
from labkit.viz.html import live_page

__all__ = ["HOST_ENV", "TOKEN_ENV", "viewer_host", "main"]

HOST_ENV = "LABKIT_VIEWER_HOST"
TOKEN_ENV = "LABKIT_VIEWER_TOKEN"
DEFAULT_HOST = "127.0.0.1"


def viewer_host(host=None):
    """The address the live viewer's web server binds: ``host``, else ``LABKIT_VIEWER_HOST``, else 127.0.0.1.

    Parameters
    ----------
    host : str, optional
        An IP address of this machine: ``127.0.0.1`` (this machine only),
        ``0.0.0.0`` or ``::`` (every interface) or one interface's address.

    Returns
    -------
    str
        The address, normalised (``"localhost"`` becomes ``127.0.0.1``).

    Raises
    ------
    InputError
        If the address is not an IP address (a host name binds whatever it resolves to).

    Examples
    --------
    >>> from labkit.viz.server import viewer_host
    >>> viewer_host("0.0.0.0"), viewer_host("localhost")
    ('0.0.0.0', '127.0.0.1')
    >>> viewer_host()                       # nothing set: this machine only
    '127.0.0.1'
    """
    raw = host if host is not None else (os.environ.get(HOST_ENV, "").strip() or DEFAULT_HOST)
    if raw == "localhost":
        return DEFAULT_HOST
    try:
        return str(ipaddress.ip_address(raw))
    except ValueError:
        where = "host" if host is not None else HOST_ENV
        raise InputError(f"{where} must be an IP address to bind the 3-D viewer's server to: 127.0.0.1 "
                         f"(this machine only, the default), 0.0.0.0 (every network interface) or one "
                         f"interface's address; got {raw!r}") from None


def _url_host(host):
    if host in ("0.0.0.0", "::"):
        import socket  # lazy: only for the URL printed when the server is opened up

        host = socket.gethostname()
    return f"[{host}]" if ":" in host else host


def _bridge_class():
    import tornado.web  # lazy: tornado (meshcat's, viz extra)
    from meshcat.servers.zmqserver import WebSocketHandler, ZMQWebSocketBridge  # lazy: meshcat (viz extra)

    class Page(tornado.web.RequestHandler):
        def initialize(self, page):
            self.page = page

        def get(self):
            self.set_header("Cache-Control", "no-store")
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.write(self.page)

    class Ping(tornado.web.RequestHandler):
        def get(self):
            # read by the notebook page (another origin) to know its own kernel's server answers
            self.set_header("Access-Control-Allow-Origin", "*")
            self.set_header("Cache-Control", "no-store")
            self.write(json.dumps({"labkit": True}))

    class App(tornado.web.Application):
        web_host = DEFAULT_HOST

        def listen(self, port, address=None, **kwargs):
            return super().listen(port, address=self.web_host, **kwargs)

    class Bridge(ZMQWebSocketBridge):
        token = ""
        web_host = DEFAULT_HOST
        page = ""

        def make_app(self):
            t = self.token
            app = App([(rf"/{t}/", Page, {"page": self.page}), (rf"/{t}/ws", WebSocketHandler, {"bridge": self}),
                       (rf"/{t}/ping", Ping)])
            app.web_host = self.web_host
            return app

    return Bridge


def main(argv=None):
    """Start the server; print ``zmq_url=...`` and ``web_url=...`` lines, then serve until killed.

    Parameters
    ----------
    argv : list of str, optional
        Unused (the token and the host come from the environment).

    Returns
    -------
    int
        Exit status (2 without a token).

    Examples
    --------
    Without the token in its environment the server refuses to start:

    >>> import os
    >>> from labkit.viz.server import TOKEN_ENV, main
    >>> TOKEN_ENV in os.environ, main()
    (False, 2)
    """
    token = os.environ.get(TOKEN_ENV, "")
    if len(token) < 16 or not token.isalnum():
        print(f"{TOKEN_ENV} must hold the server's token (16+ letters and digits)", file=sys.stderr)
        return 2
    Bridge = _bridge_class()
    Bridge.token, Bridge.web_host, Bridge.page = token, viewer_host(), live_page()
    bridge = Bridge(host=DEFAULT_HOST)  # ZeroMQ on loopback: only this machine's kernel sends commands
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url=http://{_url_host(Bridge.web_host)}:{bridge.fileserver_port}/{token}/", flush=True)
    bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
