"""What a 3-D view leaves in a notebook: its own scene and a picture of it, never a server's URL.

A :class:`~labkit.viz.Viewer` shown in a notebook leaves one output bundle:

- ``text/html``: the scene as it was when the cell ran, self-contained
  (meshcat's viewer and the scene inlined in an ``<iframe srcdoc>``, with the
  play bar for an animation), over the same scene's PNG (an ``<img>`` with a
  ``data:`` URL). Where iframes are stripped (JupyterLab's untrusted
  notebooks, GitHub) the picture is what is left;
- ``image/png``: the PNG (:mod:`labkit.viz.snapshot`), for viewers that pick
  an image over HTML;
- ``text/plain``: a one-line description.

None of it names a server. A live viewer (``Viewer(live=True)``, the default
in a local Jupyter kernel) is shown in its place only in the browser page
where its cell ran: at display time the kernel sends, once, a bundle whose
script records the live server's port and token in that page's memory
(``window.labkit_live``), keyed by the viewer's random key; when the cell
has finished, the kernel replaces that output (``update_display``, the same
display id) by the bundle above, whose script looks its key up there. So the
saved notebook holds no URL and no token, a notebook opened later (another
page, another kernel's server on the same port) finds no entry and keeps its
own saved scene, and before showing the live view the script checks that the
server answers with this viewer's token (``/<token>/ping``). Nothing here
ever waits for a browser.
"""

import base64
import html as _html
import secrets

from labkit.viz.html import scene_html
from labkit.viz.snapshot import scene_png

__all__ = ["output_bundle", "png_size", "display_viewer"]

LOCAL_HOSTS = ("localhost", "127.0.0.1", "::1", "[::1]")
_STYLE = "position: absolute; left: 0; top: 0; width: 100%; height: {h}px; border: none"


def png_size(height):
    """The PNG's (width, height) in pixels for a view ``height`` pixels tall (the 3-D view's 1.6 aspect).

    Parameters
    ----------
    height : int
        The view's height, pixels.

    Returns
    -------
    (int, int)

    Examples
    --------
    >>> from labkit.viz.notebook import png_size
    >>> png_size(420)
    (672, 420)
    """
    return int(round(1.6 * height)), int(height)


def _attach_js(uid, key, live=None):
    register = ""
    if live is not None:
        register = (f'reg["{key}"] = {{port: {int(live.port)}, token: "{live.token}", '
                    f'open: {"false" if live.host in ("127.0.0.1", "::1") else "true"}}};')
    return f"""<script>
(function () {{
  var box = document.getElementById("{uid}"), reg = window.labkit_live = window.labkit_live || {{}};
  {register}
  var live = reg["{key}"];
  if (!box || !live || typeof fetch !== "function") return;   // no live viewer of this page's kernel
  var here = window.location.hostname;
  if (!live.open && {list(LOCAL_HOSTS)!r}.indexOf(here) < 0) return;  // it listens on the kernel's machine only
  var host = live.open ? here : "127.0.0.1";
  if (host.indexOf(":") >= 0 && host[0] !== "[") host = "[" + host + "]";
  var url = "http://" + host + ":" + live.port + "/" + live.token + "/";
  var ctl = typeof AbortController === "function" ? new AbortController() : null;
  if (ctl) setTimeout(function () {{ ctl.abort(); }}, 5000);
  fetch(url + "ping", {{cache: "no-store", signal: ctl ? ctl.signal : undefined}})
    .then(function (r) {{ return r.json(); }}).then(function (j) {{
      if (!j || j.labkit !== true) return;   // not this viewer's server (its token answers nothing else)
      var f = box.querySelector(".labkit-live");
      f.src = url; f.style.display = "block";
      box.querySelector(".labkit-static").style.display = "none";
      var where = document.getElementById("{uid}-where");
      if (where) where.textContent = "live view of this kernel's scene: drag to orbit; the play bar replays "
        + "an animation (the saved notebook keeps the scene as it was when the cell ran)";
    }}).catch(function () {{}});
}})();
</script>"""


def _drawn(viewer, w, h):
    """(PNG base64, page) of the viewer's scene, drawn once per state of the scene (a live view's
    output is built twice: when shown and when its cell has finished, mostly with nothing changed)."""
    key = (len(viewer.scene.commands), w, h, viewer.title)
    cached = getattr(viewer, "_drawn_cache", None)
    if cached is None or cached[0] != key:
        png = base64.b64encode(scene_png(viewer.scene, (w, h), title=viewer.title)).decode("ascii")
        cached = (key, png, scene_html(viewer.scene, title=viewer.title, compress=True))
        viewer._drawn_cache = cached
    return cached[1], cached[2]


def output_bundle(viewer, live=None):
    """The notebook output of ``viewer``: ``(data, metadata)`` for ``IPython.display.display(..., raw=True)``.

    Parameters
    ----------
    viewer : Viewer
        The view; its current scene is drawn (HTML and PNG).
    live : MeshcatBackend, optional
        A live server to register in the browser page (only in the bundle first
        sent; what is saved never carries it).

    Returns
    -------
    data : dict
        ``text/html``, ``image/png`` (base64) and ``text/plain``.
    metadata : dict
        The PNG's width and height.

    Examples
    --------
    >>> from labkit.robots import desktop_arm
    >>> from labkit.viz import Viewer
    >>> from labkit.viz.notebook import output_bundle
    >>> data, meta = output_bundle(Viewer(live=False, height=300).show(desktop_arm()))
    >>> sorted(data), meta["image/png"]
    (['image/png', 'text/html', 'text/plain'], {'width': 480, 'height': 300})
    >>> 'class="labkit-static" srcdoc=' in data["text/html"], "http" in data["text/html"].split("srcdoc")[0]
    (True, False)
    """
    h = int(viewer.height)
    w, _ = png_size(h)
    png, page = _drawn(viewer, w, h)
    uid = f"labkit-view-{secrets.token_hex(6)}"
    style = _STYLE.format(h=h)
    animated = bool(viewer.scene.tracks)
    alt = _html.escape(f"{viewer.title}: picture of the 3-D scene ({len(viewer.scene.objects)} objects)", quote=True)
    caption = ("3-D view, saved with the notebook: drag to orbit"
               + ("; the play bar replays the animation" if animated else ""))
    body = f"""<div class="labkit-viewer" id="{uid}" style="position: relative; width: 100%; min-height: {h}px">
<img class="labkit-png" src="data:image/png;base64,{png}" alt="{alt}" width="{w}" height="{h}" style="display: block; max-width: 100%; height: auto">
<iframe class="labkit-static" srcdoc="{_html.escape(page, quote=True)}" style="{style}"></iframe>
<iframe class="labkit-live" style="{style}; display: none"></iframe>
</div>
<div class="labkit-where" id="{uid}-where" style="font: 12px sans-serif; color: #666">{caption}</div>
{_attach_js(uid, viewer.key, live)}"""
    text = f"<labkit 3-D view {viewer.title!r}: {len(viewer.scene.objects)} objects" + \
           (f", {viewer.scene.n_frames}-frame animation>" if animated else ">")
    return ({"text/html": body, "image/png": png, "text/plain": text},
            {"image/png": {"width": w, "height": h}})


def display_viewer(viewer):
    """Show ``viewer`` in the notebook (its ``_ipython_display_``), live in this page where it can be.

    Without a running live server, or outside an IPython kernel with events,
    the saved bundle is displayed as it is. With one, the bundle that
    registers the live server is displayed under a new display id, and once
    the cell has finished (IPython's ``post_run_cell``) that output is replaced
    by the saved bundle of the scene as the cell left it.

    Parameters
    ----------
    viewer : Viewer
        The view.

    Returns
    -------
    str or None
        The display id when a live view was registered, else None.

    Examples
    --------
    Outside a notebook IPython prints the bundle; a static view registers nothing:

    >>> import contextlib, io
    >>> from labkit.viz import Viewer
    >>> from labkit.viz.notebook import display_viewer
    >>> out = io.StringIO()
    >>> with contextlib.redirect_stdout(out):
    ...     display_id = display_viewer(Viewer(live=False))
    >>> display_id is None, "image/png" in out.getvalue()
    (True, True)
    """
    from IPython import get_ipython  # lazy: IPython (notebooks only)
    from IPython.display import display, update_display  # lazy: IPython (notebooks only)

    live = viewer._live if viewer._live is not None and viewer._live.running else None
    shell = get_ipython()
    events = getattr(shell, "events", None)
    if live is None or events is None:
        data, meta = output_bundle(viewer)
        display(data, metadata=meta, raw=True)
        return None
    display_id = secrets.token_hex(8)
    data, meta = output_bundle(viewer, live=live)
    display(data, metadata=meta, raw=True, display_id=display_id)

    def settle(*_):
        events.unregister("post_run_cell", settle)
        saved, saved_meta = output_bundle(viewer)
        update_display(saved, metadata=saved_meta, raw=True, display_id=display_id)

    events.register("post_run_cell", settle)
    return display_id
