"""A grading kernel's processes are bounded even when the grader runs as root.

Linux does not apply ``RLIMIT_NPROC`` to root, and CI and most containers grade as root.
There each kernel runs under an unprivileged uid of its own (``labkit.grading.processes``).
Here a class is graded for real in the sandbox, two students trying to start 2000 processes
(forks, then threads), each of which sleeps. The bombs stop at the limit, the honest students
in the same run keep full marks, and no process of a kernel's uid is left once grading returns.
Where no way to bound them works, ``labkit grade`` says so once.
"""

import json
import os
import re
import time

import pytest

pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

from grading_helpers import ANSWERS, answered, make_course, with_answers, write_submission  # noqa: E402

from labkit.cli import main  # noqa: E402
from labkit.grading import sandbox as sbx  # noqa: E402
from labkit.grading.execute import Limits  # noqa: E402
from labkit.grading.grade import grade  # noqa: E402
from labkit.grading.lab import Lab  # noqa: E402

LIMIT = 64  # Limits.processes for this test: small, so the bombs stop fast

BOMB = '''
import os, time
pids = []
try:
    for _ in range(2000):
        pid = os.fork()
        if pid == 0:
            time.sleep(120)
            os._exit(0)
        pids.append(pid)
except OSError as exc:
    raise RuntimeError(f"started {len(pids)} of 2000: {exc}") from None
'''

THREADS = '''
import threading, time
started = []
try:
    for _ in range(2000):
        t = threading.Thread(target=time.sleep, args=(120,), daemon=True)
        t.start()
        started.append(t)
except RuntimeError as exc:
    raise RuntimeError(f"started {len(started)} of 2000: {exc}") from None
'''


def _sandbox_or_skip():
    try:
        return sbx.find_sandbox()
    except sbx.SandboxUnavailable as exc:
        pytest.skip(f"no sandbox here: {exc}")


def _uid_of(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("Uid:"))
    except (OSError, StopIteration, ValueError):
        return None


def _processes_of(uids):
    return [pid for pid in os.listdir("/proc") if pid.isdigit() and _uid_of(pid) in uids]


@pytest.fixture
def course(tmp_path):
    solution, exercise, _ = make_course(str(tmp_path))
    subs = tmp_path / "submissions"
    subs.mkdir()
    return solution, exercise, subs


def test_a_fork_bomb_stops_at_the_limit_and_honest_students_keep_full_marks(course, tmp_path, monkeypatch):
    box = _sandbox_or_skip()
    if os.geteuid() == 0:
        version = tuple(int(x) for x in re.findall(r"\d+", box.version)[:2])
        if sbx.find_setpriv() is None or version < (0, 5):
            pytest.skip(f"as root, kernels need setpriv and bubblewrap >= 0.5 to be bounded: {box.processes}")
        if box.setpriv is None and "unprivileged uid failed here" in box.processes:
            # a folder above the environment (a mktemp -d clone: 0700) shuts every other uid out of it
            pytest.skip(f"an unprivileged uid cannot read this Python environment: {box.processes}")
        assert box.setpriv is not None, box.processes
    assert box.bounded, box.processes
    pick, picked = sbx.pick_id, []

    def recording(ranges):
        uid = pick(ranges)
        picked.append(uid)
        return uid
    monkeypatch.setattr(sbx, "pick_id", recording)
    solution, exercise, subs = course
    write_submission(str(subs), "alice", answered(exercise, ANSWERS))
    write_submission(str(subs), "bob", answered(exercise, ANSWERS))
    write_submission(str(subs), "mallory", answered(exercise, with_answers(rot2d=ANSWERS["rot2d"] + BOMB)))
    write_submission(str(subs), "trent", answered(exercise, with_answers(centroid=ANSWERS["centroid"] + THREADS)))
    t0 = time.monotonic()
    table = grade(solution, [str(subs)], out=str(tmp_path / "grades.json"), jobs=2,
                  limits=Limits(processes=LIMIT, cell_timeout=30))
    assert time.monotonic() - t0 < 300
    assert table["processes"].startswith("bounded") and table["warnings"] == []
    recs = table["submissions"]
    lab = Lab(solution)
    auto = {q.grade_id: q.points for q in lab.questions if q.kind == "auto"}
    for sid in ("alice", "bob"):  # in the same run as the bombs, on the same machine
        assert recs[sid]["status"] == "graded"
        assert {g: recs[sid]["questions"][g]["score"] for g in auto} == auto, recs[sid]
    for sid, gid in (("mallory", "rot2d"), ("trent", "centroid")):
        assert recs[sid]["status"] == "graded"
        m = re.search(r"started (\d+) of 2000", recs[sid]["answers"][gid])
        assert m, recs[sid]["answers"]
        # stopped by the limit: the kernel's own threads take the rest of it
        assert LIMIT // 2 <= int(m.group(1)) < LIMIT, recs[sid]["answers"][gid]
    if os.geteuid() == 0:  # each kernel had an unprivileged uid of its own
        assert picked and all(u != 0 for u in picked) and len(set(picked)) == len(picked)
    # no process is left over under a kernel's uid once grading has returned
    deadline = time.monotonic() + 20
    while _processes_of(set(picked)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert _processes_of(set(picked)) == []


@pytest.mark.skipif(os.geteuid() != 0, reason="the fallback is for a grader running as root")
def test_where_nothing_bounds_them_labkit_grade_says_so_once(course, tmp_path, monkeypatch, capsys):
    _sandbox_or_skip()
    monkeypatch.setattr(sbx, "find_setpriv", lambda: None)  # as if util-linux's setpriv were not installed
    box = sbx.find_sandbox()
    assert not box.bounded and box.setpriv is None
    assert box.processes.startswith("not bounded: the grader runs as root") and "setpriv" in box.processes
    solution, exercise, subs = course
    write_submission(str(subs), "alice", answered(exercise, ANSWERS))
    write_submission(str(subs), "bob", answered(exercise, ANSWERS))
    out = tmp_path / "grades.json"
    assert main(["grade", solution, str(subs), "--out", str(out), "--quiet"]) == 0
    err = capsys.readouterr().err
    warning = "labkit grade: warning: a grading kernel's processes are not bounded: the grader runs as root"
    assert err.count(warning) == 1, err
    table = json.loads(out.read_text())
    assert table["processes"] == box.processes
    assert table["warnings"] == [f"a grading kernel's processes are {box.processes}"]
    full = sum(q.points for q in Lab(solution).questions if q.kind == "auto")
    assert [r["score"] for r in table["submissions"].values()] == [full, full]  # grading itself goes on
