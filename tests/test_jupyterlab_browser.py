"""JupyterLab in a real headless Chromium runs tutorial 01 and shows its 3-D views.

This is what a student does: start ``jupyter lab``, open
``notebooks/01_frames_and_dh.ipynb`` and click Run All. The test starts the
venv's JupyterLab on 127.0.0.1 (random free port, a token, a temporary root
folder holding a copy of the tutorial) and drives Debian's Chromium through
selenium and chromedriver. It runs every cell of the notebook, waits for the
cells that build a ``labkit.viz.Viewer``, screenshots each view inside
JupyterLab and compares it with a screenshot of an empty scene taken the same
way (the method of tests/test_viz_browser.py). It does this for both viewer modes,
set through ``LABKIT_VIEWER`` in the server's environment (the kernel inherits it):

- ``static`` (what CI, JupyterHub and Colab get): the scene is a self-contained
  page embedded as ``<iframe srcdoc=...>``;
- ``live`` (a local Jupyter kernel): the kernel starts a meshcat server, and
  since this browser runs on the kernel's machine it can reach it, so the live
  view (``<iframe src="http://127.0.0.1:PORT/TOKEN/">``) must be the one shown.

In live mode the test then does what broke a student's saved notebooks (issue
24): a second notebook (the SCARA, animated) runs in its own live kernel
beside the first; its live view must replay (the play bar) after its cell has
finished; both are saved (no URL, no token, a PNG in every 3-D output), the
page is reloaded with both kernels still running, and each notebook reopened
must show its own robot: each view differs from an empty scene, is closer to
its own screenshot taken while it ran than to the other notebook's. An
untrusted copy (JupyterLab strips its iframes) must show the view's PNG.

Needs chromium and chromium-driver (tools/system-deps.sh installs both) and
selenium and jupyterlab (the ``dev`` extra). Under CI (env ``CI=true``) a
missing one fails the test; elsewhere the test skips with the reason. Every
wait is bounded and says what it waited for; the browser, the Jupyter server,
its kernels and any meshcat server a kernel started are always stopped.
"""

import base64
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from labkit.viz import Viewer
from labkit.viz.browser import find_chromedriver, find_chromium, webdriver_args
from labkit.viz.snapshot import scene_png

cv2 = pytest.importorskip("cv2")

REPO = Path(__file__).resolve().parents[1]
TUTORIAL = REPO / "notebooks" / "01_frames_and_dh.ipynb"
OTHER = "other_robot.ipynb"        # the second notebook of the live case: one animated SCARA
UNTRUSTED = "untrusted_copy.ipynb"  # tutorial 01 as saved, changed by hand: its signature no longer matches
OTHER_CELL = """import numpy as np
from labkit.robots import ParallelScara
from labkit.viz import Viewer

s = ParallelScara()
t = np.linspace(0, 2 * np.pi, 40)
view = Viewer(height=360)
view.animate(s, s.ikine_geometric(np.column_stack([0.03 * np.cos(t), 0.11 + 0.03 * np.sin(t)])), dt=0.1, trace=True)
view"""
MODES = ("static", "live")  # LABKIT_VIEWER of each server (its kernel inherits it)
WINDOW = (1280, 1000)      # browser window, pixels
SERVER_START_S = 45        # jupyter lab answering /api/status
NOTEBOOK_READY_S = 45      # JupyterLab loaded, the notebook open, its kernel idle
RUN_S = 60                 # Run All until every 3-D cell has its output
VIEW_S = 15                # the right iframe shown, then its canvas drawn
SHUTDOWN_S = 10            # kernel, meshcat servers and server gone
NO_CANVAS = ("canvas False means three.js made no WebGL canvas: Chromium needs software WebGL "
             "(--use-angle=swiftshader --enable-unsafe-swiftshader, labkit.viz.browser.CHROMIUM_FLAGS)")
TOL = 40                   # a pixel "differs" when a channel differs by more than this
MIN_FRACTION = 0.02        # share of a view's pixels that must differ from the empty scene (the robot)...
MAX_FRACTION = 0.5         # ...and that may: a blank, black or error page differs almost everywhere


def _ci():
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _missing(reason):
    if _ci():
        pytest.fail(f"CI=true but {reason}")
    pytest.skip(reason)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(what, probe, timeout, interval=0.25):
    """Call ``probe()`` until it returns something truthy (returned), at most ``timeout`` seconds.

    ``probe`` may return ``(False, state)`` to say how far things got; the failure message
    quotes the last state."""
    deadline = time.monotonic() + timeout
    state = None
    while True:
        got = probe()
        if isinstance(got, tuple) and len(got) == 2 and got[0] is False:
            state = got[1]
        elif got:
            return got
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout:.0f} s waiting for {what}; last state: {state!r}")
        time.sleep(interval)


# -- processes -------------------------------------------------------------------------------------
def _proc_table():
    """{pid: (ppid, cmdline)} of every process we may read."""
    out = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode("utf-8", "replace").strip()
        except (OSError, ValueError, IndexError):
            continue
        out[int(pid)] = (ppid, cmd)
    return out


def _descendants(root):
    """{pid: cmdline} of every process below ``root`` (kernels, the meshcat servers they started)."""
    table = _proc_table()
    found, todo = {}, [root]
    while todo:
        parent = todo.pop()
        for pid, (ppid, cmd) in table.items():
            if ppid == parent and pid not in found:
                found[pid] = cmd
                todo.append(pid)
    return found


def _alive(pid, cmd):
    """True while ``pid`` runs and is still the process we recorded (not a reused pid)."""
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            now = f.read().replace(b"\0", b" ").decode("utf-8", "replace").strip()
        with open(f"/proc/{pid}/stat") as f:
            zombie = f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return False
    return now == cmd and not zombie


def _end(pid, cmd, timeout=5.0):
    """SIGTERM, then SIGKILL, to ``pid`` (and its group when it leads one); only while it is ``cmd``."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        if not _alive(pid, cmd):
            return
        try:
            if os.getpgid(pid) == pid:
                os.killpg(pid, sig)
            else:
                os.kill(pid, sig)
        except (ProcessLookupError, PermissionError):
            return
        deadline = time.monotonic() + timeout
        while _alive(pid, cmd) and time.monotonic() < deadline:
            time.sleep(0.1)


class JupyterLab:
    """``jupyter lab`` on 127.0.0.1 with a token, a temporary root folder and settings, no browser."""

    def __init__(self, workdir, mode):
        self.mode = mode
        self.workdir = workdir
        self.root = workdir / "root"
        self.root.mkdir()
        shutil.copy(TUTORIAL, self.root / TUTORIAL.name)
        other = {"cells": [{"cell_type": "code", "id": "other-scara", "metadata": {}, "execution_count": None,
                            "outputs": [], "source": OTHER_CELL}],
                 "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
                 "nbformat": 4, "nbformat_minor": 5}
        (self.root / OTHER).write_text(json.dumps(other), encoding="utf-8")
        self.port = _free_port()
        self.token = secrets.token_hex(16)
        self.base = f"http://127.0.0.1:{self.port}"
        settings = workdir / "settings"
        # every cell in the DOM (no windowing: the views below the fold exist to be found), and no
        # "get Jupyter news?" toast over the views (nothing is fetched anyway)
        for rel, value in (("@jupyterlab/notebook-extension/tracker", {"windowingMode": "none"}),
                           ("@jupyterlab/apputils-extension/notification",
                            {"fetchNews": "false", "checkForUpdates": False, "doNotDisturbMode": True})):
            path = settings / f"{rel}.jupyterlab-settings"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(value))
        # no build check: it runs node and npm for a message no one reads here
        labconfig = workdir / "config" / "labconfig"
        labconfig.mkdir(parents=True)
        (labconfig / "page_config.json").write_text(json.dumps({"buildCheck": False, "buildAvailable": False}))
        self.log_path = workdir / "jupyter-lab.log"
        env = dict(os.environ, LABKIT_VIEWER=mode, JUPYTER_CONFIG_DIR=str(workdir / "config"),
                   JUPYTER_RUNTIME_DIR=str(workdir / "runtime"))
        # nbgrader's server extensions take seconds to import and play no part in showing a view
        off = {f"nbgrader.server_extensions.{n}": False
               for n in ("assignment_list", "course_list", "formgrader", "validate_assignment")}
        self.cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip=127.0.0.1",
                    f"--port={self.port}", "--port-retries=0", f"--IdentityProvider.token={self.token}",
                    f"--ServerApp.root_dir={self.root}", f"--LabApp.user_settings_dir={settings}",
                    f"--LabApp.workspaces_dir={workdir / 'workspaces'}",
                    "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
                    "--LabApp.news_url=None", "--LabApp.expose_app_in_browser=True",
                    "--LanguageServerManager.autodetect=False",  # jupyter_lsp: no node/npm scan at start
                    f"--ServerApp.jpserver_extensions={json.dumps(off).replace('false', 'False')}"]
        with open(self.log_path, "w") as log:  # the server writes to its own copy of the descriptor
            self.proc = subprocess.Popen(self.cmd, cwd=self.root, env=env, stdin=subprocess.DEVNULL,
                                         stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.seen = {}  # descendants (kernels, meshcat servers) seen while running: stopped in stop()

    def log_tail(self, n=3000):
        try:
            return self.log_path.read_text(errors="replace")[-n:]
        except OSError:
            return ""

    def api(self, method, path, timeout=5):
        req = urllib.request.Request(f"{self.base}/api/{path}", method=method,
                                     headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(req, timeout=timeout) as r:
            body = r.read()
        return json.loads(body) if body else None

    def wait_ready(self):
        def probe():
            if self.proc.poll() is not None:
                pytest.fail(f"jupyter lab exited with {self.proc.returncode} before answering; "
                            f"its log ({self.log_path}) ends:\n{self.log_tail()}")
            try:
                return self.api("GET", "status", timeout=2) is not None
            except (OSError, urllib.error.URLError) as exc:
                return False, f"{type(exc).__name__}: {exc}"
        _wait(f"jupyter lab to answer on {self.base} (log: {self.log_path})", probe, SERVER_START_S)

    def start_kernel(self, name):
        """Start the notebook's kernel (a session, as opening it in JupyterLab does) while the page loads."""
        body = json.dumps({"path": name, "name": name, "type": "notebook", "kernel": {"name": "python3"}})
        req = urllib.request.Request(f"{self.base}/api/sessions", data=body.encode(), method="POST",
                                     headers={"Authorization": f"token {self.token}",
                                              "Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=SERVER_START_S) as r:
            return json.loads(r.read())

    def url(self, path):
        return f"{self.base}/{path}?token={self.token}"

    def remember_children(self):
        self.seen.update(_descendants(self.proc.pid))
        return self.seen

    def stop(self):
        """Shut the kernels down, stop the server, then end anything it left (by recorded pid)."""
        if self.proc.poll() is None:
            self.remember_children()
            try:
                for k in self.api("GET", "kernels"):
                    self.api("DELETE", f"kernels/{k['id']}", timeout=SHUTDOWN_S)
            except (OSError, urllib.error.URLError, ValueError):
                pass
            self.remember_children()
        for sig in (signal.SIGTERM, signal.SIGKILL):  # on SIGTERM jupyter shuts its kernels down itself
            if self.proc.poll() is not None:
                break
            try:
                os.killpg(self.proc.pid, sig)  # its own session (start_new_session): pgid == pid
            except (ProcessLookupError, PermissionError):
                self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=SHUTDOWN_S)
            except subprocess.TimeoutExpired:
                continue
        for pid, cmd in self.seen.items():
            _end(pid, cmd)


# -- fixtures --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tools():
    """(chromium, chromedriver) paths, once selenium and jupyterlab are known to be there too."""
    for module, why in (("selenium", ("selenium is not installed (pip install -e '.[dev]'); the JupyterLab "
                                     "test drives Chromium with it")),
                        ("jupyterlab", "jupyterlab is not installed (it comes with nbgrader in the dev extra)")):
        try:
            __import__(module)
        except ImportError:
            _missing(why)
    chromium, chromedriver = find_chromium(), find_chromedriver()
    if chromium is None:
        _missing("no Chromium installed (Debian: apt-get install chromium, or tools/system-deps.sh)")
    if chromedriver is None:
        _missing("no chromedriver installed (Debian: apt-get install chromium-driver, or tools/system-deps.sh)")
    return chromium, chromedriver


@pytest.fixture(scope="module")
def driver(tools, tmp_path_factory):
    from selenium import webdriver
    from selenium.common.exceptions import WebDriverException
    from selenium.webdriver.chrome.service import Service

    chromium, chromedriver = tools
    work = tmp_path_factory.mktemp("chromium")
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for arg in webdriver_args(work / "profile", WINDOW):
        opts.add_argument(arg)
    service = Service(executable_path=chromedriver, log_output=str(work / "chromedriver.log"))
    try:
        drv = webdriver.Chrome(service=service, options=opts)
    except WebDriverException as exc:
        pytest.fail(f"{chromedriver} could not start {chromium}: {exc.msg}\n(the two must be the same "
                    f"version: Debian's chromium and chromium-driver; log: {work / 'chromedriver.log'})")
    try:
        drv.command_executor.client_config.timeout = 60  # no call to chromedriver may hang the test
        drv.set_page_load_timeout(30)
        drv.set_script_timeout(10)
        yield drv
    finally:
        drv.quit()  # ends Chromium and chromedriver


@pytest.fixture(scope="module")
def labs(tools, tmp_path_factory):
    """One JupyterLab server per viewer mode, all started at once (each test waits for its own)."""
    servers = {}
    try:
        for mode in MODES:
            servers[mode] = JupyterLab(tmp_path_factory.mktemp(f"jupyterlab-{mode}"), mode)
        yield servers
    finally:
        with ThreadPoolExecutor(len(MODES)) as pool:
            list(pool.map(lambda server: server.stop(), servers.values()))


# -- the page --------------------------------------------------------------------------------------
_FIND_NOTEBOOK = """
const name = arguments[0], app = window.jupyterapp;
if (!app || !app.shell) return [null, 'JupyterLab has not started (no window.jupyterapp)'];
const w = Array.from(app.shell.widgets('main')).find(w => w.context && w.context.path === name);
if (!w) return [null, 'the notebook is not open yet'];
if (!w.context.isReady || !w.content) return [null, 'the notebook is loading'];
const k = w.sessionContext && w.sessionContext.session && w.sessionContext.session.kernel;
if (!k) return [null, 'no kernel yet'];
if (k.status !== 'idle') return [null, 'kernel ' + k.status];
return [w.id, 'ready'];
"""

_RUN_ALL = """
const app = window.jupyterapp, w = Array.from(app.shell.widgets('main')).find(w => w.id === arguments[0]);
app.shell.activateById(w.id);
app.commands.execute('notebook:run-all-cells');  // not awaited: progress is polled from Python
return true;
"""

_PROGRESS = """
const app = window.jupyterapp, w = Array.from(app.shell.widgets('main')).find(w => w.id === arguments[0]);
const want = arguments[1], sel = arguments[2] || 'iframe', cells = w.content.widgets,
      out = {done: [], errors: [], nodes: {}};
for (let i = 0; i < cells.length; i++) {
  const m = cells[i].model;
  if (m.type !== 'code') continue;
  for (let j = 0; j < m.outputs.length; j++) {
    const o = m.outputs.get(j).toJSON();
    if (o.output_type === 'error') out.errors.push('cell ' + i + ' (' + m.id + '): ' + o.ename + ': ' + o.evalue);
  }
  if (want.includes(m.id)) {
    out.nodes[m.id] = cells[i].node;
    if (m.executionCount !== null && cells[i].node.querySelector('.jp-OutputArea-output ' + sel)) out.done.push(m.id);
  }
}
out.kernel = w.sessionContext.session.kernel.status;
return out;
"""


_SAVE = """
const done = arguments[arguments.length - 1], app = window.jupyterapp;
const w = Array.from(app.shell.widgets('main')).find(w => w.id === arguments[0]);
w.context.save().then(() => done('saved'), e => done('save failed: ' + e));
"""

_OPEN = "window.jupyterapp.commands.execute('docmanager:open', {path: arguments[0]}); return true;"


def _viewer_cells():
    """Ids of the tutorial's code cells that build a 3-D view (a Viewer)."""
    nb = json.loads(TUTORIAL.read_text(encoding="utf-8"))  # not nbformat.read: its validation takes seconds
    ids = [c["id"] for c in nb["cells"] if c["cell_type"] == "code" and "Viewer(" in "".join(c["source"])]
    assert ids, f"{TUTORIAL} has no code cell that builds a labkit.viz.Viewer: this test needs one"
    return ids


def _png(element):
    return cv2.imdecode(np.frombuffer(element.screenshot_as_png, np.uint8), cv2.IMREAD_COLOR)


def _changed(a, b, tol=TOL):
    h, w = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])
    return int((np.abs(a[:h, :w].astype(int) - b[:h, :w].astype(int)).max(axis=2) > tol).sum())


def _frame_state(driver, iframe):
    """What the page inside ``iframe`` has got to: a canvas, labkit's ready flag (static pages)."""
    try:
        driver.switch_to.frame(iframe)
        return driver.execute_script(
            "return {canvas: !!document.querySelector('canvas'), ready: window.labkit_ready === true,"
            " url: String(location.href).slice(0, 60)}")
    finally:
        driver.switch_to.default_content()


def _shown_iframe(driver, node, mode):
    """The iframe a student sees in a 3-D cell's output (a static and a live one may both be there)."""
    from selenium.webdriver.common.by import By

    def probe():
        frames = node.find_elements(By.CSS_SELECTOR, ".jp-OutputArea-output iframe")
        shown = [f for f in frames if f.is_displayed()]
        kinds = [("live " + f.get_attribute("src")) if (f.get_attribute("src") or "").startswith("http")
                 else "static srcdoc" for f in shown]
        for f, kind in zip(shown, kinds):
            if (mode == "live") == kind.startswith("live"):
                return f, kind, len(frames)
        return False, f"{len(frames)} iframe(s), shown: {kinds or 'none'}"
    expect = ("the live view, an iframe src=http://127.0.0.1:PORT/TOKEN/ (in the page where the cell ran, a "
              "browser on the kernel's machine reaches its server; see labkit/viz/notebook.py)" if mode == "live"
              else "the static view, an iframe srcdoc=... (see labkit/viz/notebook.py and labkit/viz/html.py)")
    return _wait(f"the 3-D cell's output to show {expect}", probe, VIEW_S)


_EMPTY = {}


def _empty_scene(driver, size):
    """Screenshot of an empty static scene in an iframe of ``size`` (w, h), in a tab of its own."""
    from selenium.webdriver.common.by import By

    if size in _EMPTY:
        return _EMPTY[size]
    main = driver.current_window_handle
    driver.switch_to.new_window("tab")
    try:
        driver.execute_script(
            "document.body.style.margin = '0'; const f = document.createElement('iframe');"
            "f.style.cssText = 'border: none; width: ' + arguments[1] + 'px; height: ' + arguments[2] + 'px';"
            "f.srcdoc = arguments[0]; document.body.appendChild(f);",
            Viewer(live=False).html(), size[0], size[1])
        frame = driver.find_element(By.TAG_NAME, "iframe")
        _wait(f"the empty scene to render (window.labkit_ready); {NO_CANVAS}",
              lambda: _frame_state(driver, frame)["ready"] or (False, _frame_state(driver, frame)), VIEW_S)
        time.sleep(0.5)  # a few animation frames after the scene is set
        _EMPTY[size] = _png(frame)
    finally:
        driver.close()
        driver.switch_to.window(main)
    return _EMPTY[size]


def _drawn_view(driver, iframe, kind, empty, cid):
    """Screenshots of ``iframe`` until the robot shows: ``(image, pixels differing from the empty scene)``."""
    h, w = empty.shape[:2]
    need = int(MIN_FRACTION * w * h)
    last = {}

    def drawn():
        state = _frame_state(driver, iframe)
        if not state["canvas"] or (kind.startswith("static") and not state["ready"]):
            return False, state
        last["png"] = _png(iframe)
        last["changed"] = _changed(empty, last["png"])
        return last["changed"] >= need or (False, dict(state, changed_pixels=last["changed"], needed=need))
    _wait(f"cell {cid}'s {kind} view to draw the robot: at least {need} of {w}x{h} pixels differing from "
          f"an empty scene by more than {TOL} (an empty or undrawn canvas differs on none); {NO_CANVAS}",
          drawn, VIEW_S)
    return last["png"], last["changed"]


# -- the test --------------------------------------------------------------------------------------
def _open(lab, driver, name, fresh_page=False):
    """Open notebook ``name`` (in a new page load, or beside what is open) and wait for its idle kernel."""
    if fresh_page:
        driver.get(lab.url(f"lab/tree/{name}"))
    else:
        driver.execute_script(_OPEN, name)

    def notebook_ready():
        from selenium.common.exceptions import TimeoutException

        try:
            wid, state = driver.execute_script(_FIND_NOTEBOOK, name)
        except TimeoutException:  # the page is still busy loading JupyterLab (a loaded machine)
            return False, "the page did not answer a script within its timeout (still loading)"
        return wid or (False, state)
    return _wait(f"JupyterLab to open {name} with an idle kernel (server log: {lab.log_path})",
                 notebook_ready, NOTEBOOK_READY_S)


def _outputs(lab, driver, wid, name, want, run, selector="iframe"):
    """The DOM nodes of the cells ``want`` once each shows an output holding ``selector`` (after Run All if ``run``)."""
    if run:
        driver.execute_script(_RUN_ALL, wid)

    def ran():
        p = driver.execute_script(_PROGRESS, wid, want, selector)
        assert not p["errors"], (f"Run All of {name} (LABKIT_VIEWER={lab.mode}) raised:\n"
                                 + "\n".join(p["errors"]) + "\nrun the notebook locally to see the traceback")
        if set(p["done"]) == set(want):
            return p
        return False, f"3-D cells with output {p['done']} of {want}, kernel {p['kernel']}"
    return _wait(f"{name}: every 3-D cell {want} to show an output with an {selector}", ran, RUN_S)["nodes"]


def _look(lab, driver, nodes, want, shown, tag, record_property):
    """Screenshot every 3-D view of ``nodes``, each checked against an empty scene; ``shown``: 'live'/'static'."""
    shots = {}
    for cid in want:
        node = nodes[cid]
        iframe, kind, n_frames = _shown_iframe(driver, node, shown)
        html = node.get_attribute("innerHTML")
        assert "srcdoc" in html, (f"cell {cid}'s output (LABKIT_VIEWER={lab.mode}) embeds no static scene "
                                  f"(iframe srcdoc): a saved or exported notebook would show nothing; "
                                  f"see labkit/viz/notebook.py")
        driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", iframe)
        size = (iframe.size["width"], iframe.size["height"])
        assert size[0] > 200 and size[1] > 200, f"cell {cid}'s 3-D view is {size} pixels: expected a sizeable view"
        empty = _empty_scene(driver, size)
        png, changed = _drawn_view(driver, iframe, kind, empty, cid)
        cv2.imwrite(str(lab.workdir / f"{tag}-{cid}.png"), png)
        assert changed <= MAX_FRACTION * size[0] * size[1], (
            f"cell {cid}'s {kind} view differs from an empty scene on {changed} of {size[0]}x{size[1]} "
            f"pixels, nearly all: expected the robot on the scene's background, got a blank or foreign page "
            f"(no WebGL? an error page?)")
        shots[cid] = png
        record_property(f"{tag}_{cid}_robot_pixels", changed)
        print(f"\n[{tag}] {cid}: {kind}, {n_frames} iframe(s) in the output, {size[0]}x{size[1]}, "
              f"{changed} pixels differ from the empty scene")
    return shots


def _run_and_look(lab, driver, want, times, t0, record_property):
    """Open the notebook, Run All, and check every 3-D view in it; returns (notebook widget id, screenshots)."""
    wid = _open(lab, driver, TUTORIAL.name, fresh_page=True)
    times["open"] = time.monotonic() - t0
    nodes = _outputs(lab, driver, wid, TUTORIAL.name, want, run=True)
    lab.remember_children()
    times["run"] = time.monotonic() - t0
    shots = _look(lab, driver, nodes, want, lab.mode, lab.mode, record_property)
    if len(want) > 1:
        a, b = shots[want[0]], shots[want[1]]
        diff = _changed(a, b)
        record_property(f"{lab.mode}_pixels_differing_between_views", diff)
        assert diff > MIN_FRACTION * a.shape[0] * a.shape[1] / 2, (
            f"cells {want[0]} and {want[1]} show different robots but their views differ on only {diff} "
            f"pixels: is every view showing the same (or no) scene?")
    times["views"] = time.monotonic() - t0
    return wid, shots


def _save(driver, wid, name):
    got = driver.execute_async_script(_SAVE, wid)
    assert got == "saved", f"JupyterLab could not save {name}: {got}"


def _saved_views(path):
    """{cell id: 3-D output bundle} of a saved notebook, each checked to carry its scene, a PNG and no server."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    views = {}
    for c in nb["cells"]:
        for o in c.get("outputs", []):
            html = "".join(o.get("data", {}).get("text/html", ""))
            if 'class="labkit-viewer"' not in html:
                continue
            head, tail = html.split("srcdoc=", 1)[0], html.rsplit("</iframe>", 1)[-1]
            assert 'class="labkit-static" srcdoc=' in html, f"{path.name} cell {c['id']}: no embedded scene"
            assert "http://127.0.0.1:" not in head + tail and 'token: "' not in html and "port: " not in html, \
                f"{path.name} cell {c['id']}: the saved 3-D output names a live server"
            assert o["data"].get("image/png"), f"{path.name} cell {c['id']}: the 3-D output carries no image/png"
            views[c["id"]] = o["data"]
    return views


_PLAY_AND_WATCH = """
const done = arguments[arguments.length - 1], an = viewer.animator, seen = [], t0 = performance.now();
const time = () => an.actions.reduce((m, a) => Math.max(m, a.time), 0);
document.getElementById('labkit-reset').click();
document.getElementById('labkit-play').click();
(function watch() {
  seen.push(time());
  if (performance.now() - t0 < 1500) requestAnimationFrame(watch); else done(seen);
})();
"""


def _replays(driver, iframe, cid):
    """The live view's play bar replays the animation after the cell has finished; its slider moves the robot."""
    from selenium.webdriver.common.by import By

    state = "return {bar: getComputedStyle(document.getElementById('labkit-bar')).display, " \
            "T: viewer.animator.actions.reduce((m, a) => Math.max(m, a._clip.duration), 0)}"
    seek = "const s = document.getElementById('labkit-time'); s.value = arguments[0]; s.oninput();"
    driver.switch_to.frame(iframe)
    try:
        def bar():
            st = driver.execute_script(state)
            return st if st["bar"] != "none" and st["T"] > 0 else (False, st)
        total = _wait(f"cell {cid}'s live view to show its play bar with the animation", bar, VIEW_S)["T"]
        seen = driver.execute_async_script(_PLAY_AND_WATCH)
        pane = driver.find_element(By.ID, "meshcat-pane")
        driver.execute_script(seek, 0.0)
        time.sleep(0.3)
        a = _png(pane)
        driver.execute_script(seek, total / 2)
        time.sleep(0.3)
        b = _png(pane)
    finally:
        driver.switch_to.default_content()
    assert seen and seen[0] < 0.25 * total and max(seen) > 0.25 * total, (
        f"cell {cid}'s live view did not replay on reset and play: animation times seen over 1.5 s: "
        f"{[round(t, 2) for t in seen[::10]]} (of {total:.2f} s)")
    moved = _changed(a, b)
    assert moved > 200, (f"cell {cid}'s live view: the robot did not move between the slider at 0 s and at "
                         f"{total / 2:.2f} s ({moved} pixels changed)")
    return moved


def _closer_to_own(tag, shot, own, other):
    mine, theirs = _changed(shot, own), _changed(shot, other)
    assert mine < theirs, (f"{tag}: the reopened view differs from its own notebook's view on {mine} pixels and "
                           f"from the other notebook's on {theirs}: it does not show its own robot")
    return mine, theirs


def _two_notebooks(lab, driver, wid, want, shots, record_property):
    """The live case of issue 24: two live kernels, both saved, each reopened showing its own robot."""
    _save(driver, wid, TUTORIAL.name)
    other = _open(lab, driver, OTHER)
    nodes = _outputs(lab, driver, other, OTHER, ["other-scara"], run=True)
    other_shot = _look(lab, driver, nodes, ["other-scara"], "live", "live-other", record_property)["other-scara"]
    iframe, _, _ = _shown_iframe(driver, nodes["other-scara"], "live")
    record_property("live_replay_pixels_moved", _replays(driver, iframe, "other-scara"))
    _save(driver, other, OTHER)
    lab.remember_children()
    kernels = lab.api("GET", "kernels")
    assert len(kernels) == 2, f"expected two live kernels (each notebook's), the server lists {kernels}"
    # the files as saved: each view its own scene and PNG, no server
    mine, theirs = _saved_views(lab.root / TUTORIAL.name), _saved_views(lab.root / OTHER)
    assert set(mine) == set(want) and set(theirs) == {"other-scara"}
    nb = json.loads((lab.root / TUTORIAL.name).read_text(encoding="utf-8"))
    nb["metadata"]["edited_by_hand"] = True  # its signature no longer matches: JupyterLab does not trust it
    (lab.root / UNTRUSTED).write_text(json.dumps(nb), encoding="utf-8")
    # a new page (as a student reopening the notebooks), both kernels still running
    wid = _open(lab, driver, TUTORIAL.name, fresh_page=True)
    nodes = _outputs(lab, driver, wid, TUTORIAL.name, want, run=False)
    again = _look(lab, driver, nodes, want, "static", "reopened", record_property)
    for cid in want:
        record_property(f"reopened_{cid}_pixels_vs_own_vs_other", _closer_to_own(cid, again[cid], shots[cid], other_shot))
    other = _open(lab, driver, OTHER)
    nodes = _outputs(lab, driver, other, OTHER, ["other-scara"], run=False)
    back = _look(lab, driver, nodes, ["other-scara"], "static", "reopened-other", record_property)["other-scara"]
    for cid in want:
        record_property(f"reopened_other_pixels_vs_own_vs_{cid}", _closer_to_own(OTHER, back, other_shot, shots[cid]))
    # the untrusted copy: no iframe survives; the view's own PNG is what shows
    untrusted = _open(lab, driver, UNTRUSTED)
    nodes = _outputs(lab, driver, untrusted, UNTRUSTED, want, run=False, selector="img")
    for cid in want:
        from selenium.webdriver.common.by import By

        node = nodes[cid]
        assert not node.find_elements(By.CSS_SELECTOR, ".jp-OutputArea-output iframe"), \
            f"{UNTRUSTED} cell {cid}: an untrusted notebook kept an iframe"
        img = node.find_element(By.CSS_SELECTOR, ".jp-OutputArea-output img")
        driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", img)
        _wait(f"{UNTRUSTED} cell {cid}: its picture to load", lambda img=img: driver.execute_script(
            "return arguments[0].complete && arguments[0].naturalWidth > 0", img), VIEW_S)
        shot = _png(img)
        cv2.imwrite(str(lab.workdir / f"untrusted-{cid}.png"), shot)
        own = cv2.imdecode(np.frombuffer(base64.b64decode(mine[cid]["image/png"]), np.uint8), cv2.IMREAD_COLOR)
        own = cv2.resize(own, (shot.shape[1], shot.shape[0]), interpolation=cv2.INTER_AREA)
        blank = cv2.imdecode(np.frombuffer(scene_png(Viewer(live=False).scene, (own.shape[1], own.shape[0]),
                                                     title="labkit viewer"), np.uint8), cv2.IMREAD_COLOR)
        n = shot.shape[0] * shot.shape[1]
        same, robot = _changed(shot, own), _changed(shot, blank)
        record_property(f"untrusted_{cid}_pixels_vs_own_png_vs_empty", (same, robot))
        print(f"[untrusted] {cid}: {shot.shape[1]}x{shot.shape[0]} picture, {same} pixels differ from its own PNG, "
              f"{robot} from an empty scene's")
        assert same < 0.01 * n and robot > MIN_FRACTION * n, (
            f"{UNTRUSTED} cell {cid}: the picture shown differs from the view's own PNG on {same} of {n} pixels "
            f"and from an empty scene's on {robot}: expected the robot's PNG (labkit/viz/notebook.py)")


def _shut_kernels_down(lab, record_property):
    # shut the kernels down as a student's "Shut Down Kernel" does; the meshcat servers they started go with them
    kernels = lab.api("GET", "kernels")
    assert kernels, "expected the notebooks' kernels, the server lists none"
    children = dict(lab.remember_children())
    kernel_pids = [p for p, c in children.items() if "ipykernel" in c]
    assert kernel_pids, f"found no kernel process under the jupyter server (pid {lab.proc.pid}): {children}"
    for k in kernels:
        lab.api("DELETE", f"kernels/{k['id']}", timeout=SHUTDOWN_S)
    _wait(f"the kernel processes {kernel_pids} to exit after DELETE /api/kernels/...",
          lambda: not any(_alive(p, children[p]) for p in kernel_pids)
          or (False, {p: c[:80] for p, c in children.items() if _alive(p, c)}), SHUTDOWN_S)
    left = {p: c for p, c in children.items() if "labkit.viz.server" in c and _alive(p, c)}
    record_property(f"{lab.mode}_meshcat_servers_left", len(left))
    if left:
        print(f"[{lab.mode}] meshcat servers still running after the kernels shut down: {left} (ended by the fixture)")


@pytest.mark.parametrize("mode", MODES)
def test_tutorial_01_runs_and_shows_its_3d_views_in_jupyterlab(mode, labs, driver, record_property):
    if mode == "live":
        pytest.importorskip("meshcat")
        pytest.importorskip("zmq")
    t0 = time.monotonic()
    times = {}
    want = _viewer_cells()
    lab = labs[mode]
    lab.wait_ready()
    times["server"] = time.monotonic() - t0
    lab.start_kernel(TUTORIAL.name)  # the kernel boots while JupyterLab loads, and the notebook joins it
    try:
        wid, shots = _run_and_look(lab, driver, want, times, t0, record_property)
        if mode == "live":
            _two_notebooks(lab, driver, wid, want, shots, record_property)
            times["two notebooks"] = time.monotonic() - t0
    except BaseException:
        page = lab.workdir / "page.png"
        try:
            driver.switch_to.default_content()
            driver.save_screenshot(str(page))
            print(f"\n[{mode}] the page at the failure: {page}; server log: {lab.log_path}")
        except Exception as exc:  # noqa: BLE001 - the failure itself is what matters
            print(f"\n[{mode}] no screenshot of the page at the failure: {exc}")
        raise
    _shut_kernels_down(lab, record_property)
    times["total"] = time.monotonic() - t0
    record_property(f"{lab.mode}_seconds", round(times["total"], 1))
    print(f"[{lab.mode}] seconds from start: " + ", ".join(f"{k} {v:.1f}" for k, v in times.items()))
