"""Screenshots of exported pages with a real headless Chromium (for tests and docs).

Uses the flags that work on a closed network: no sandbox (containers run as
root), no GPU (software WebGL through SwiftShader), no background networking,
component updates, sync or first-run pages, a fresh profile per run, and a
virtual-time budget so the page has rendered before the shot is taken.
"""

import os
import shutil
import signal
import subprocess
import tempfile

from labkit.errors import LabkitError

__all__ = ["CHROMIUM_FLAGS", "dump_dom", "find_chromedriver", "find_chromium", "screenshot", "webdriver_args"]

CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--no-first-run", "--disable-sync", "--disable-quic",
    "--disable-default-apps", "--disable-extensions", "--mute-audio", "--hide-scrollbars",
    "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
)


def find_chromium():
    """Path of a Chromium/Chrome executable, or None (``LABKIT_CHROMIUM`` overrides the search)."""
    env = os.environ.get("LABKIT_CHROMIUM")
    if env:
        return env if os.path.exists(env) else None
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def find_chromedriver():
    """Path of a chromedriver for :func:`find_chromium`'s browser, or None (``LABKIT_CHROMEDRIVER`` overrides).

    Debian's ``chromium-driver`` package installs ``/usr/bin/chromedriver``, the same
    version as its ``chromium``; a driver of another version refuses to start the browser.
    """
    env = os.environ.get("LABKIT_CHROMEDRIVER")
    if env:
        return env if os.path.exists(env) else None
    path = shutil.which("chromedriver")
    if path:
        return path
    for path in ("/usr/lib/chromium/chromedriver", "/usr/lib/chromium-browser/chromedriver"):
        if os.path.exists(path):
            return path
    return None


def webdriver_args(profile_dir, size=(1280, 1000)):
    """Command-line arguments for Chromium driven by selenium/chromedriver: :data:`CHROMIUM_FLAGS`
    in the new headless mode, the fresh profile ``profile_dir`` and a ``size`` (width, height) window."""
    flags = ["--headless=new" if f == "--headless" else f for f in CHROMIUM_FLAGS]
    return flags + [f"--user-data-dir={profile_dir}", f"--window-size={int(size[0])},{int(size[1])}"]


def dump_dom(html_path, budget_ms=3000, timeout=60):
    """Load ``html_path`` in headless Chromium and return the DOM (str) after ``budget_ms`` of virtual time."""
    exe = find_chromium()
    if exe is None:
        raise LabkitError("no Chromium found (Debian: apt-get install chromium; or set LABKIT_CHROMIUM)")
    with tempfile.TemporaryDirectory(prefix="labkit-chromium-") as profile:
        args = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={int(budget_ms)}",
                "--dump-dom", "file://" + os.path.abspath(html_path)]
        out, err, rc = _run(args, timeout)
    if rc != 0:
        raise LabkitError(f"chromium failed (exit {rc}): {err[-2000:]}")
    return out


def _run(args, timeout):
    proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        _kill_group(proc)
        raise LabkitError(f"chromium did not finish within {timeout} s") from exc
    _kill_group(proc)  # renderer/GPU helpers of this run, if any outlived the browser
    return out, err, proc.returncode


def screenshot(html_path, png_path, size=(800, 600), budget_ms=5000, timeout=60):
    """Load ``html_path`` from disk in headless Chromium and write a PNG screenshot to ``png_path``.

    Parameters
    ----------
    size : (int, int)
        Window width and height, pixels.
    budget_ms : int
        Virtual time the page gets before the shot (scripts, WebGL rendering).

    Returns
    -------
    str
        ``png_path``.
    """
    exe = find_chromium()
    if exe is None:
        raise LabkitError("no Chromium found (Debian: apt-get install chromium; or set LABKIT_CHROMIUM)")
    with tempfile.TemporaryDirectory(prefix="labkit-chromium-") as profile:
        args = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}", f"--virtual-time-budget={int(budget_ms)}",
                f"--screenshot={os.path.abspath(png_path)}"]
        args.append("file://" + os.path.abspath(html_path))
        _, err, rc = _run(args, timeout)
    if rc != 0 or not os.path.exists(png_path):
        raise LabkitError(f"chromium failed (exit {rc}): {err[-2000:]}")
    return png_path


def _kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        proc.communicate(timeout=5)
    except (subprocess.TimeoutExpired, ValueError):
        pass
