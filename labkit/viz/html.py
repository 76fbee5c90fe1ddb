"""Self-contained static HTML from a recorded scene: meshcat's viewer JS and the scene inlined.

The page needs no server and no network: meshcat's bundled viewer
(``meshcat/viewer/dist/main.min.js``, shipped inside the meshcat wheel) is
inlined in a ``<script>`` element, and each scene command is inlined as
base64 msgpack and decoded synchronously (no ``fetch`` of ``data:`` URLs as in
meshcat's own ``static_html``, so commands apply in order). Textures are
``data:`` URLs. Animations get a small play / pause / reset bar with a time
slider.
"""

import base64
import gzip
import html as _html
import shlex
import sys
import importlib.util
import json
import os
import re

from labkit.errors import LabkitError
from labkit.viz._lower import lower_commands, pack

__all__ = ["scene_html", "live_page", "viewer_js_path", "network_references", "html_export_problem"]


def html_export_problem():
    """Why this Python cannot write the offline 3-D pages, with the command that fixes it; None if it can.

    The pages (:func:`scene_html`, ``Viewer.save_html``, ``labkit demo``'s ``robots.html`` and
    ``sorting.html``) need meshcat, from labkit's ``viz`` extra; a Raspberry Pi installed with the
    ``pi`` extra alone has none. The command installs the extra into this interpreter's environment
    (pip takes labkit itself as installed, from a wheel or a clone, and adds the extra's packages).

    Returns
    -------
    str or None
        A sentence naming the missing module and the ``pip install`` command, or None.

    Examples
    --------
    >>> from labkit.viz import html_export_problem
    >>> problem = html_export_problem()
    >>> problem is None or "labkit-robotics[viz]" in problem     # None here: the viz extra is installed
    True
    """
    try:
        import meshcat.geometry  # noqa: F401  lazy: the viz extra, whose absence this reports
    except ImportError as exc:
        return (f"the offline 3-D pages need labkit's viz extra ({(exc.name or 'meshcat').split('.')[0]} is not installed here): "
                f'{shlex.quote(sys.executable)} -m pip install "labkit-robotics[viz]"')
    return None


def viewer_js_path():
    """Path of meshcat's bundled viewer JavaScript (found without importing meshcat)."""
    spec = importlib.util.find_spec("meshcat")
    if spec is None or not spec.submodule_search_locations:
        raise LabkitError("the static viewer needs meshcat's bundled JavaScript: pip install 'labkit-robotics[viz]'")
    path = os.path.join(list(spec.submodule_search_locations)[0], "viewer", "dist", "main.min.js")
    if not os.path.exists(path):
        raise LabkitError(f"meshcat is installed but its viewer bundle is missing: {path}")
    return path


_STYLE = """
body { margin: 0; font-family: sans-serif; }
#meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }
#labkit-bar { position: absolute; left: 8px; bottom: 8px; background: rgba(255,255,255,0.85);
  border-radius: 6px; padding: 4px 8px; font-size: 13px; display: flex; gap: 6px; align-items: center; }
#labkit-bar button { font-size: 13px; }
#labkit-title { position: absolute; left: 8px; top: 6px; color: white; font-size: 14px;
  text-shadow: 0 0 3px black; }
"""

_BAR = """
<div id="labkit-bar">
  <button id="labkit-play" title="play">&#9654; play</button>
  <button id="labkit-pause" title="pause">&#10074;&#10074; pause</button>
  <button id="labkit-reset" title="back to the start">&#8634; reset</button>
  <input id="labkit-time" type="range" min="0" max="{duration}" step="0.01" value="0" style="width: 220px">
  <span id="labkit-clock">0.00 s / {duration:.2f} s</span>
</div>
"""

_BAR_JS = """
(function () {
  // the play bar: it replays the animation at any time, also one that arrives later (the live page)
  var an = viewer.animator, bar = document.getElementById("labkit-bar"),
      slider = document.getElementById("labkit-time"), clock = document.getElementById("labkit-clock");
  function total() {
    return an.actions.reduce(function (m, a) { return Math.max(m, a._clip.duration); }, 0);
  }
  document.getElementById("labkit-play").onclick = function () {
    if (an.actions.every(function (a) { return a.time >= a._clip.duration; })) an.reset();
    an.actions.forEach(function (a) { a.paused = false; });
    an.play();
  };
  document.getElementById("labkit-pause").onclick = function () { an.pause(); };
  document.getElementById("labkit-reset").onclick = function () { an.pause(); an.reset(); };
  slider.oninput = function () { an.pause(); an.seek(parseFloat(slider.value)); };
  function tick() {
    var T = total(), t = an.actions.reduce(function (m, a) { return Math.max(m, a.time); }, 0);
    bar.style.display = T > 0 ? "flex" : "none";
    slider.max = T;
    if (document.activeElement !== slider) slider.value = t;
    clock.textContent = t.toFixed(2) + " s / " + T.toFixed(2) + " s";
    requestAnimationFrame(tick);
  }
  tick();
})();
"""


def _commands_b64(commands):
    return [base64.b64encode(pack(d)).decode("ascii") for c in commands for d in lower_commands(c)]


_GZ_CACHE = {}


def _viewer_js_gz_b64():
    """meshcat's viewer bundle gzipped and base64-encoded (~0.3 MB instead of 0.85 MB), cached."""
    path = viewer_js_path()
    key = (path, os.path.getmtime(path))
    if key not in _GZ_CACHE:
        with open(path, "rb") as f:
            _GZ_CACHE.clear()
            _GZ_CACHE[key] = base64.b64encode(gzip.compress(f.read(), 9, mtime=0)).decode("ascii")
    return _GZ_CACHE[key]


def scene_html(recording, title="labkit viewer", controls=True, compress=False):
    """One HTML page (str) showing ``recording``'s scene and animation, fully offline.

    Parameters
    ----------
    recording : RecordingBackend
        The scene; its current state (not its history) is exported.
    title : str
        Shown as the page title and in the top-left corner.
    controls : bool
        Add the play bar when the scene has an animation.
    compress : bool
        Inline the viewer bundle gzipped (unpacked by the browser's ``DecompressionStream``:
        Chrome 80, Firefox 113, Safari 16.4 and later), for views embedded in notebooks, where
        every view carries its own copy. Pages written to disk keep the plain bundle.

    Returns
    -------
    str
        The page: meshcat's viewer bundle and the scene inlined (about 0.9 MB,
        0.35 MB compressed), no network reference.

    Raises
    ------
    LabkitError
        If meshcat (extra ``viz``), whose bundled viewer JavaScript the page inlines, is not installed.

    Examples
    --------
    >>> from labkit.viz import RecordingBackend, network_references, scene_html, shapes
    >>> rec = RecordingBackend()
    >>> rec.set_object("/labkit/ball", shapes.sphere(0.02), shapes.material("target"))
    >>> page = scene_html(rec, title="one ball")
    >>> page.startswith("<!DOCTYPE html>"), "<title>one ball</title>" in page
    (True, True)
    >>> network_references(page)                 # opens offline
    []
    >>> with open("ball.html", "w", encoding="utf-8") as f:
    ...     _ = f.write(page)
    """
    cmds = _commands_b64(recording.state_commands())
    duration = max((float(t[-1]) for t, _ in recording.tracks.values()), default=0.0)
    has_bar = controls and bool(recording.tracks)
    bar = _BAR.format(duration=duration) if has_bar else ""
    bar_js = _BAR_JS if has_bar else ""
    safe_title = _html.escape(title)
    if compress:
        load = f"""<script>
var labkit_viewer_gz = "{_viewer_js_gz_b64()}";
(async function () {{
  var stream = new Blob([labkit_bytes(labkit_viewer_gz)]).stream().pipeThrough(new DecompressionStream("gzip"));
  (0, eval)(await new Response(stream).text());
  labkit_start();
}})();
</script>"""
    else:
        with open(viewer_js_path(), encoding="utf-8") as f:
            load = f"<script>\n{f.read()}\n</script>\n<script>labkit_start();</script>"
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{safe_title}</title><style>{_STYLE}</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="labkit-title">{safe_title}</div>
{bar}
<script>
function labkit_bytes(s) {{
  var b = atob(s), u = new Uint8Array(b.length);
  for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
  return u;
}}
var labkit_commands = {json.dumps(cmds)};
function labkit_start() {{
  window.viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  labkit_commands.forEach(function (c) {{ viewer.handle_command_bytearray(labkit_bytes(c)); }});
{bar_js}
  window.labkit_ready = true;
}}
</script>
{load}
</body>
</html>
"""


def live_page(title="labkit viewer · live"):
    """The live viewer's page (served by :mod:`labkit.viz.server`): meshcat's viewer fed by the websocket.

    The scene comes from the server (every command the kernel sent, and the
    whole scene again on every connection); the play bar replays the
    animation whenever it is pressed, also after the cell that made it has
    finished, and hides while there is no animation. The websocket is
    ``ws://<this page's host and path>ws``, so the page's own URL (with its
    token) says where to connect.

    Parameters
    ----------
    title : str
        Page title, also shown in the top-left corner.

    Returns
    -------
    str
        The page, meshcat's viewer bundle inlined (no network reference but its own server).

    Raises
    ------
    LabkitError
        If meshcat (extra ``viz``) is not installed.

    Examples
    --------
    >>> from labkit.viz.html import live_page
    >>> page = live_page()
    >>> "viewer.connect(" in page, 'id="labkit-play"' in page
    (True, True)
    """
    with open(viewer_js_path(), encoding="utf-8") as f:
        js = f.read()
    safe_title = _html.escape(title)
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{safe_title}</title><style>{_STYLE}</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="labkit-title">{safe_title}</div>
{_BAR.format(duration=0.0)}
<script>
{js}
</script>
<script>
window.viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
viewer.connect((location.protocol === "https:" ? "wss://" : "ws://") + location.host
               + location.pathname.replace(/\\/?$/, "/") + "ws");
{_BAR_JS}
window.labkit_ready = true;
</script>
</body>
</html>
"""


# what would make a browser fetch something: an attribute or CSS url pointing off the page
_FETCH_PATTERNS = [
    re.compile(r"""<(script|img|iframe|link|source|video|audio|embed)\b[^>]*\b(src|href)\s*=\s*(?!["']?(?:data:|#))["']?""",
               re.I),
    re.compile(r"""url\(\s*["']?\s*(https?:)?//""", re.I),
    re.compile(r"""@import\b""", re.I),
    re.compile(r"""\bimport\s*\(\s*["'](https?:)?//""", re.I),
]
# XML namespace identifiers are names, never fetched (three.js creates elements in the XHTML namespace)
_NAMESPACES = ("http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg", "http://www.w3.org/1999/xlink")


def network_references(page):
    """Everything in an HTML page that could make a browser reach the network; [] when offline-safe.

    Checks (a) elements that load a resource (``<script src>``, ``<link href>``,
    ``<img src>``... other than ``data:`` URLs), CSS ``url(//...)`` and
    ``@import``, dynamic ``import("http...")``; (b) every ``http://`` or
    ``https://`` literal anywhere, including inside the inlined viewer bundle,
    except XML namespace names (which browsers never fetch).

    Parameters
    ----------
    page : str
        The HTML text.

    Returns
    -------
    list of str
        Each offending fragment as found, in the order of the checks above.

    Examples
    --------
    >>> from labkit.viz import network_references
    >>> network_references('<img src="https://example.org/logo.png">')
    ['<img src="', 'https://example.org/logo.png']
    >>> network_references('<svg xmlns="http://www.w3.org/2000/svg"></svg>')   # a namespace name
    []
    >>> network_references('<img src="data:image/png;base64,AAAA">')   # inline data loads nothing
    []
    """
    found = []
    for pat in _FETCH_PATTERNS:
        found += [m.group(0) for m in pat.finditer(page)]
    for m in re.finditer(r"https?://[^\s\"'<>()]*", page):
        if not m.group(0).startswith(_NAMESPACES):
            found.append(m.group(0))
    return found
