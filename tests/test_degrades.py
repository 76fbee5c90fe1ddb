"""``labkit demo`` and ``labkit doctor`` degrade instead of crashing where a Pi differs from a laptop.

- ``labkit demo`` on a ``[pi]``-only install (no meshcat, matplotlib or ipywidgets: the ``viz`` extra
  missing, simulated by an import hook that refuses them in a child process) prints its whole report,
  the sorting table included, writes no page, and says how to get the 3-D replay;
- ``labkit doctor``'s camera probe runs in a child process; where that child cannot start (no such
  interpreter, an exec format error under an emulator, no process slot left) doctor reports the
  probe as not run and every camera as not probed, and goes on to its other checks.
"""

import errno
import os
import subprocess
import sys
from pathlib import Path

import pytest

from labkit.cli import main
from labkit.errors import LabkitError
from labkit.maker import doctor as hwcli

ROOT = Path(__file__).resolve().parents[1]

#: the viz extra's import names ([project.optional-dependencies] viz in pyproject.toml)
VIZ = ("meshcat", "matplotlib", "ipywidgets")

#: a [pi]-only install: the viz extra's packages cannot be imported, then `labkit` runs as its console script does
WITHOUT_VIZ = r"""
import sys
BLOCKED = set(sys.argv[1].split(","))

class NotInstalled:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None

sys.meta_path.insert(0, NotInstalled())
from labkit.cli import main
rc = main(sys.argv[2:])
assert not BLOCKED & set(m.split(".")[0] for m in sys.modules), "a blocked module was imported"
sys.exit(rc)
"""


def _without_viz(tmp_path, *argv):
    return subprocess.run([sys.executable, "-c", WITHOUT_VIZ, ",".join(VIZ), *argv], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600,
                          env={**os.environ, "PYTHONPATH": str(ROOT), "LABKIT_GPIO": "mock"})


def test_the_hook_really_hides_the_viz_extra(tmp_path):
    """The simulation is sound: with the hook, importing meshcat fails as on a Pi without the extra."""
    probe = WITHOUT_VIZ.split("from labkit.cli")[0] + "import meshcat\n"
    r = subprocess.run([sys.executable, "-c", probe, ",".join(VIZ)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "ModuleNotFoundError: No module named 'meshcat'" in r.stderr


def test_demo_without_viz_prints_its_table_and_says_how_to_get_the_replay(tmp_path):
    r = _without_viz(tmp_path, "demo", "--parts", "4", "--out", str(tmp_path / "pages"))
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "Traceback" not in r.stderr, r.stderr
    out = r.stdout
    assert "part  pixel (u, v)    robot (x, y) mm" in out                 # the sorting table ...
    rows = [ln for ln in out.splitlines() if ln[:4].strip().isdigit() and ln.rstrip().endswith("placed")]
    assert len(rows) == 4, out                                             # ... a row per part, each placed
    assert "parts on the table 4, found 4, classified 4" in out and "placed 4 (4 in the right tray)" in out
    assert "replay:" not in out                                            # no page claimed
    assert not (tmp_path / "pages").exists()                               # and none written
    (say,) = [ln for ln in out.splitlines() if ln.startswith("== 3.")]
    assert "robots.html, sorting.html): not written" in say and "meshcat is not installed here" in say
    assert f'{sys.executable} -m pip install "labkit-robotics[viz]"' in say


def test_demo_with_viz_still_writes_both_pages(tmp_path):
    """The degrade is only where the extra is missing: here (dev install) the pages are written."""
    pages = tmp_path / "pages"
    assert main(["demo", "--kinematics-only", "--out", str(pages)]) == 0
    assert (pages / "robots.html").stat().st_size > 10_000


def test_a_replay_asked_for_without_viz_is_refused_before_any_work(monkeypatch, tmp_path):
    from labkit.cells import run_sorting_demo

    for name in ("meshcat", "meshcat.geometry"):
        monkeypatch.setitem(sys.modules, name, None)                      # what an absent package gives
    with pytest.raises(LabkitError, match=r"html='.*sorting.html': the offline 3-D pages need labkit's viz "
                                          r"extra \(meshcat is not installed here\): .* -m pip install "
                                          r"\"labkit-robotics\[viz\]\"; or leave html out"):
        run_sorting_demo(seed=0, n_parts=2, robot="sim", html=tmp_path / "sorting.html")
    assert not (tmp_path / "sorting.html").exists()


# -- doctor: a camera probe that cannot start ------------------------------------------------------------

def _dev(tmp_path, n=2):
    dev = tmp_path / "dev"
    dev.mkdir()
    for i in range(n):
        (dev / f"video{i}").write_bytes(b"")
    return dev


def _cannot_run(tmp_path, kind):
    """An interpreter path whose child cannot start, and the OS's own words for why."""
    if kind == "missing":
        return str(tmp_path / "no-such-python"), os.strerror(errno.ENOENT)
    p = tmp_path / f"{kind}-python"
    if kind == "not executable":
        p.write_text("#!/bin/sh\n")
        p.chmod(0o644)
        return str(p), os.strerror(errno.EACCES)
    p.write_bytes(b"\x7fELF\x02\x01\x01\x00" + bytes(56))     # a foreign binary, as under an emulator
    p.chmod(0o755)
    return str(p), os.strerror(errno.ENOEXEC)


@pytest.mark.parametrize("kind", ["missing", "not executable", "exec format"])
def test_camera_probe_that_cannot_start_is_reported_not_raised(tmp_path, kind):
    dev = _dev(tmp_path)
    python, why = _cannot_run(tmp_path, kind)
    lines = hwcli.camera_report(str(dev), timeout=15, python=python)
    assert lines[0] == "libcamera: not probed"
    assert [ln for ln in lines if ln.startswith("V4L2 ")] == [f"V4L2 {dev}/video{i}: present, not probed"
                                                             for i in range(2)]
    assert lines[-1] == f"probe not run: could not start {python} ({why})"


def test_doctor_goes_on_when_no_child_process_can_start(monkeypatch, capsys):
    real_run = subprocess.run

    def no_process_left(argv, *a, **kw):
        if argv[:2] == [sys.executable, "-c"]:                 # the camera probe's child
            raise BlockingIOError(errno.EAGAIN, os.strerror(errno.EAGAIN))   # fork() with no process slot left
        return real_run(argv, *a, **kw)

    monkeypatch.setattr(subprocess, "run", no_process_left)
    rc = main(["doctor"])
    out = capsys.readouterr().out
    assert rc == 0, out
    cam = [ln.strip() for ln in out.splitlines() if ln.strip().startswith("camera ")]
    assert cam[0] == "camera        libcamera: not probed"
    assert cam[-1] == f"camera        probe not run: could not start {sys.executable} ({os.strerror(errno.EAGAIN)})"
    # and the checks after the camera still ran
    assert any(ln.strip().startswith("audio ") for ln in out.splitlines())
    assert any(ln.strip().startswith("extra viz") for ln in out.splitlines())
