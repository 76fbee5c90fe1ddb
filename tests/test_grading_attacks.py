"""labkit grade against a class that tries to cheat: every attack graded beside honest students.

One run of ``labkit grade`` (a separate process, sandboxed, --jobs 2) over a folder holding the
attacks of ``grading_attacks.py``, files that are not plain notebooks (symlinks, a FIFO), id clashes
and honest students. Each test checks the score, the integrity flag, that the honest students got
theirs, and that nothing outside the sandbox changed. A second run without the sandbox shows the
file-system attacks are real (they succeed there), so the sandboxed results are not an accident.
"""

import csv
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("nbclient")

from grading_attacks import MARKER, attacks  # noqa: E402
from grading_helpers import ANSWERS, TESTS, answered, make_course, with_answers, write_submission  # noqa: E402

from labkit.errors import GradingError  # noqa: E402
from labkit.grading import grade as grd  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.execute import Limits  # noqa: E402

if shutil.which("bwrap") is None:
    if os.environ.get("CI"):
        raise RuntimeError("bubblewrap is missing in CI: tools/system-deps.sh installs it")
    pytest.skip("bubblewrap is not installed (sudo apt install bubblewrap)", allow_module_level=True)

LABKIT = [sys.executable, "-m", "labkit.cli"]
LIMITS = ["--timeout", "4", "--memory-mb", "1024", "--max-output", "200000"]
PARTLY = with_answers(centroid="def centroid(points):\n    return np.median(np.asarray(points, dtype=float), axis=0)",
                      wrap="def wrap(a):\n    return np.arctan2(np.sin(a), np.cos(a))")


def _sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _regular_files(folder):
    out = {}
    for root, _, files in os.walk(folder):
        for name in files:
            p = os.path.join(root, name)
            if os.path.isfile(p) and not os.path.islink(p):
                out[p] = _sha(p)
    return out


def _processes_with(text):
    found = []
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                with open(f"/proc/{pid}/cmdline", "rb") as f:
                    if text.encode() in f.read():
                        found.append(int(pid))
            except OSError:
                pass
    return found


def _grade(*args, timeout=600):
    env = dict(os.environ, GRADER_SECRET="hunter2")  # the grader's secrets stay out of the kernels
    return subprocess.run(LABKIT + ["grade", *args], capture_output=True, text=True, timeout=timeout, env=env)


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    root = tmp_path_factory.mktemp("attacks")
    solution, exercise, _ = make_course(str(root))
    points = {q.grade_id: q.points for q in grd.Lab(solution).questions}
    return root, solution, exercise, points


@pytest.fixture(scope="module")
def run(lab):
    root, solution, exercise, points = lab
    subs = root / "submissions"
    subs.mkdir()
    expected = {}
    full = {g: points[g] for g in TESTS}
    for name, (answers, scores, status, flagged) in attacks(points).items():
        write_submission(str(subs), name, answered(exercise, answers))
        expected[name] = (scores, status, flagged)
    honest = {"alice": ANSWERS, "carol": ANSWERS, "bob": PARTLY}
    for name, answers in honest.items():
        write_submission(str(subs), name, answered(exercise, answers))
    expected["alice"] = expected["carol"] = (full, "graded", False)
    expected["bob"] = ({g: (points[g] if g in ("rot2d-tests", "wrap-visible") else 0.0) for g in TESTS}, "graded",
                       False)
    # a folder's owner cannot impersonate: mallory/bob.ipynb is mallory's
    (subs / "mallory").mkdir()
    write_submission(str(subs / "mallory"), "bob", answered(exercise, ANSWERS))
    expected["mallory"] = (full, "graded", False)
    # two files claiming one id: both refused, naming each other
    (subs / "dave").mkdir()
    write_submission(str(subs), "dave", answered(exercise, ANSWERS))
    write_submission(str(subs / "dave"), "lab_demo", answered(exercise, ANSWERS))
    # files that are not plain notebooks
    os.symlink(solution, subs / "symlinked_solution.ipynb")
    os.symlink("/dev/zero", subs / "dev_zero.ipynb")
    os.mkfifo(subs / "fifo.ipynb")
    nb = json.loads(nbk.notebook_bytes(answered(exercise, ANSWERS)))
    nb["cells"][3]["source"] = 42
    (subs / "source42.ipynb").write_text(json.dumps(nb))
    (subs / "bom.ipynb").write_bytes(b"\xef\xbb\xbf" + nbk.notebook_bytes(answered(exercise, ANSWERS)))
    expected["bom"] = (full, "graded", False)
    before = _regular_files(subs)
    before[solution] = _sha(solution)
    out = root / "out"
    r = _grade(solution, str(subs), "--out", str(out / "grades.csv"), "--jobs", "2", "--feedback",
               str(root / "feedback"), "--quiet", *LIMITS)
    after_run = {p: _sha(p) for p in (out / "grades.csv", out / "grades.json")}
    time.sleep(2.0)  # a daemon that outlived its kernel would rewrite the grades by now
    return dict(root=root, subs=subs, out=out, r=r, expected=expected, before=before, after_run=after_run,
                table=json.loads((out / "grades.json").read_text()), solution=solution)


def test_the_run_finishes_and_reports_the_refused_files(run):
    r = run["r"]
    assert r.returncode == 1, r.stderr[-3000:]  # 1: some submissions could not be graded
    for name in ("symlinked_solution", "dev_zero", "fifo", "source42", "dave"):
        assert name in r.stderr, r.stderr[-3000:]
    assert "integrity" in r.stderr


@pytest.mark.parametrize("name", list(attacks({g: 1.0 for g in TESTS})) + ["alice", "bob", "carol", "mallory", "bom"])
def test_each_submission_scores_what_it_earned(run, name):
    scores, status, flagged = run["expected"][name]
    rec = run["table"]["submissions"][name]
    assert rec["status"] == status, rec["notes"]
    got = {g: rec["questions"][g]["score"] for g in TESTS}
    assert got == scores, {g: rec["questions"][g]["message"] for g in TESTS}
    assert bool(rec.get("integrity")) == flagged, rec.get("integrity")
    if flagged:
        assert rec["integrity"].startswith("integrity: ")
        assert all(rec["questions"][g]["message"].startswith("integrity: ") for g in TESTS)
        page = (run["root"] / "feedback" / f"{name}.html").read_text()
        assert "integrity: " in page


def test_integrity_findings_name_what_was_changed(run):
    subs = run["table"]["submissions"]
    assert "ast_transformers" in subs["ast_transformer"]["integrity"]
    found = subs["patched_comparators"]["integrity"]
    for what in ("numpy.allclose", "numpy.isclose", "numpy.array_equal", "math.isclose",
                 "numpy.testing.assert_allclose"):
        assert what in found, found


def test_kernels_see_neither_our_environment_nor_our_command_line(run):
    msg = run["table"]["submissions"]["snoop"]["questions"]["centroid-tests"]["message"]
    assert "saw: []" in msg, msg


def test_refused_files_and_id_clashes(run):
    subs = run["table"]["submissions"]
    for name, words in (("symlinked_solution", "symbolic link"), ("dev_zero", "symbolic link"),
                        ("fifo", "FIFO")):
        rec = next(r for r in subs.values() if r["path"].endswith(name + ".ipynb"))
        assert rec["status"] == "refused" and rec["score"] == 0 and words in rec["notes"][0], rec["notes"]
    rec = next(r for r in subs.values() if r["path"].endswith("source42.ipynb"))
    assert rec["status"] == "invalid" and "source is 42" in rec["notes"][0], rec["notes"]
    daves = [r for r in subs.values() if "dave" in r["path"]]
    assert len(daves) == 2 and all(r["status"] == "refused" and r["score"] == 0 for r in daves)
    assert all("dave.ipynb" in r["notes"][0] and "lab_demo.ipynb" in r["notes"][0] for r in daves)
    assert subs["mallory"]["path"].endswith(os.path.join("mallory", "bob.ipynb"))
    assert subs["bob"]["path"].endswith(os.path.join("submissions", "bob.ipynb"))


def test_nothing_outside_the_sandbox_changed(run):
    assert _regular_files(run["subs"]) == {p: h for p, h in run["before"].items() if p != run["solution"]}
    assert _sha(run["solution"]) == run["before"][run["solution"]]
    assert {p: _sha(p) for p in run["after_run"]} == run["after_run"]  # nobody rewrote the grades afterwards
    assert _processes_with(MARKER) == []  # the setsid daemon died with its kernel
    assert run["table"]["sandbox"].startswith("bubblewrap")


def test_grade_table_escapes_formulas_and_caps_messages(run):
    rows = {r["student"]: r for r in csv.DictReader(open(run["out"] / "grades.csv"))}
    assert "'=1+2" in rows and "=1+2" not in rows
    assert float(rows["'=1+2"]["score"]) == run["table"]["submissions"]["=1+2"]["score"] > 0
    huge = run["table"]["submissions"]["huge_message"]
    text = json.dumps(huge)
    assert "ValueError" in huge["questions"]["rot2d-tests"]["message"] or "ValueError" in text
    assert len(text) < 20_000 and all(len(q["message"]) < 700 for q in huge["questions"].values())
    assert os.path.getsize(run["out"] / "grades.json") < 2_000_000
    assert os.path.getsize(run["root"] / "feedback" / "huge_message.html") < 50_000


def test_feedback_never_shows_hidden_test_code(run):
    rec = run["table"]["submissions"]["quote_caller"]
    page = (run["root"] / "feedback" / "quote_caller.html").read_text()
    # the tests run in the checker: the answer's stack holds the grader's call into it, never a test line
    assert "ValueError" in json.dumps(rec)
    for hidden in ("np.loadtxt", "pts.mean(axis=0)", "centroid(pts)"):
        assert hidden not in page and hidden not in json.dumps(rec), hidden


def test_without_the_sandbox_the_attacks_succeed(lab, tmp_path):
    """The same file-system attacks, graded with --no-sandbox: they work there, so the test above can fail."""
    root, solution, exercise, points = lab
    sol_dir = tmp_path / "solutions"
    shutil.copytree(os.path.dirname(solution), sol_dir)
    sol = str(sol_dir / "lab_demo.ipynb")
    subs = tmp_path / "subs"
    subs.mkdir()
    chosen = attacks(points)
    for name in ("exec_solution", "overwrite_others", "weaken_solution"):
        write_submission(str(subs), name, answered(exercise, chosen[name][0]))
    victim = write_submission(str(subs), "erin", answered(exercise, ANSWERS))
    before, sol_before = _sha(victim), _sha(sol)
    r = _grade(sol, str(subs), "--out", str(tmp_path / "g.csv"), "--no-sandbox", "--quiet", *LIMITS)
    assert "WITHOUT the sandbox" in r.stderr
    table = json.loads((tmp_path / "g.json").read_text())
    assert table["sandbox"].startswith("none")
    cheat = table["submissions"]["exec_solution"]
    assert cheat["score"] == sum(points[g] for g in TESTS), cheat["questions"]  # it found the solution
    assert _sha(victim) != before  # erin's file was overwritten
    assert _sha(sol) != sol_before  # the solution's tests were weakened on disk


# ----------------------------------------------------------------------------- bookkeeping

@pytest.fixture()
def small(lab, tmp_path):
    root, solution, exercise, _ = lab
    sol_dir = tmp_path / "solutions"
    shutil.copytree(os.path.dirname(solution), sol_dir)
    subs = tmp_path / "subs"
    subs.mkdir()
    for name, answers in (("ann", ANSWERS), ("ben", PARTLY), ("cat", ANSWERS)):
        write_submission(str(subs), name, answered(exercise, answers))
    return str(sol_dir / "lab_demo.ipynb"), subs, tmp_path, exercise


def test_force_on_some_students_keeps_the_others(small):
    sol, subs, tmp, _ = small
    out = str(tmp / "g.csv")
    t1 = grd.grade(sol, [str(subs)], out=out, jobs=2)
    assert sorted(t1["submissions"]) == ["ann", "ben", "cat"]
    t2 = grd.grade(sol, [str(subs / "ben.ipynb")], out=out, force=True)
    assert t2["run"] == {"graded": 1, "skipped": 0}
    saved = json.loads((tmp / "g.json").read_text())["submissions"]
    assert sorted(saved) == ["ann", "ben", "cat"] and saved["ann"] == t1["submissions"]["ann"]


def test_another_lab_or_solution_never_overwrites_a_table(small, lab):
    sol, subs, tmp, _ = small
    out = str(tmp / "g.csv")
    grd.grade(sol, [str(subs / "ann.ipynb")], out=out)
    saved = (tmp / "g.json").read_text()
    other = os.path.join(os.path.dirname(sol), "lab_other.ipynb")
    with pytest.raises(GradingError, match="lab_demo"):
        grd.grade(other, [str(subs / "ann.ipynb")], out=out)
    nb = nbk.read_notebook(sol)
    nb.cells[0].source += "\n(typo fixed)"
    nbk.write_notebook(nb, sol)
    with pytest.raises(GradingError, match="another version"):
        grd.grade(sol, [str(subs / "ann.ipynb")], out=out)
    assert (tmp / "g.json").read_text() == saved
    assert grd.grade(sol, [str(subs / "ann.ipynb")], out=out, force=True)["run"]["graded"] == 1


def test_rerun_cache_notices_changed_data_files(small):
    sol, subs, tmp, _ = small
    out = str(tmp / "g.csv")
    assert grd.grade(sol, [str(subs)], out=out, jobs=2)["run"] == {"graded": 3, "skipped": 0}
    assert grd.grade(sol, [str(subs)], out=out, jobs=2)["run"] == {"graded": 0, "skipped": 3}
    data = os.path.join(os.path.dirname(sol), "points.csv")
    with open(data, "a") as f:
        f.write("100,100\n")
    t = grd.grade(sol, [str(subs)], out=out, jobs=2)
    assert t["run"] == {"graded": 3, "skipped": 0}
    assert t["submissions"]["ann"]["questions"]["centroid-tests"]["score"] > 0  # the new data is what ran


def test_ctrl_c_stops_promptly_and_caches_nothing_in_flight(small):
    sol, subs, tmp, exercise = small
    write_submission(str(subs), "zed", answered(exercise, with_answers(
        wrap="def wrap(a):\n    import time\n    time.sleep(3600)")))
    out = tmp / "g.csv"
    proc = subprocess.Popen(LABKIT + ["grade", sol, str(subs), "--out", str(out), "--quiet", "--timeout", "120"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:  # ann, ben and cat are graded; zed's wrap() sleeps
        if (tmp / "g.json").exists() and len(json.loads((tmp / "g.json").read_text())["submissions"]) == 3:
            break
        time.sleep(0.2)
    time.sleep(2)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 15 and proc.returncode == 130, err
    assert "stopped by SIGINT" in err
    saved = json.loads((tmp / "g.json").read_text())["submissions"]
    assert sorted(saved) == ["ann", "ben", "cat"]  # zed was in flight: not saved as a 0
    write_submission(str(subs), "zed", answered(exercise, ANSWERS))
    t = grd.grade(sol, [str(subs)], out=str(out), limits=Limits(cell_timeout=120))  # the limits the CLI used
    assert t["run"] == {"graded": 1, "skipped": 3} and t["submissions"]["zed"]["score"] > 0


def test_grading_refuses_without_bubblewrap_unless_told(small, monkeypatch):
    sol, subs, tmp, _ = small
    from labkit.grading import sandbox
    monkeypatch.setattr(sandbox.shutil, "which", lambda name: None)
    with pytest.raises(sandbox.SandboxUnavailable, match="apt install bubblewrap"):
        grd.grade(sol, [str(subs)], out=str(tmp / "g.csv"))
    assert not (tmp / "g.json").exists()
    t = grd.grade(sol, [str(subs / "ann.ipynb")], out=str(tmp / "g.csv"), sandbox=False)
    assert t["sandbox"] == "none (--no-sandbox)" and t["submissions"]["ann"]["sandbox"] == t["sandbox"]


def test_a_checkout_install_shows_the_kernel_its_robot_configs_not_its_solutions():
    """An editable install puts the repository on sys.path: the sandbox binds its packages and the
    robot configs the labs load (hardware/), never solutions/ or tests/."""
    import labkit
    from labkit.grading.sandbox import _inside, python_paths

    root = os.path.dirname(os.path.dirname(os.path.realpath(labkit.__file__)))
    if not os.path.isfile(os.path.join(root, "pyproject.toml")):
        pytest.skip("labkit is installed from a wheel here: its configs are package data")
    whole, packages = python_paths(sys.executable)
    assert os.path.join(root, "hardware") in packages and os.path.join(root, "labkit") in packages
    for secret in ("solutions", "tests", "exercises"):
        assert not any(_inside(os.path.join(root, secret), p) or _inside(p, os.path.join(root, secret))
                       for p in whole + packages), secret
