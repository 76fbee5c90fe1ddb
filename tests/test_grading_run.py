"""labkit grade / check with real kernels: crafted submissions, reruns, shards, feedback."""

import csv
import json
import os

import pytest

pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

from grading_helpers import LIMIT_ARGS, TESTS, crafted, make_course, write_submission  # noqa: E402

from labkit.cli import main  # noqa: E402
from labkit.grading import grade as grd  # noqa: E402
from labkit.grading.execute import Limits  # noqa: E402


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    root = tmp_path_factory.mktemp("grading")
    solution, exercise, other = make_course(str(root))
    lab = grd.Lab(solution)
    points = {q.grade_id: q.points for q in lab.questions}
    subs = crafted(exercise, other, points)
    folder = root / "submissions"
    folder.mkdir()
    for name, (content, _, _) in subs.items():
        write_submission(str(folder), name, content)
    return root, solution, lab, subs, folder


@pytest.fixture(scope="module")
def graded(setup):
    root, solution, lab, subs, folder = setup
    out = root / "out" / "grades.csv"
    rc = main(["grade", solution, str(folder), "--out", str(out), "--jobs", "2", "--feedback",
               str(root / "feedback"), "--quiet"] + LIMIT_ARGS)
    table = json.loads((root / "out" / "grades.json").read_text())
    return rc, table, out


def test_exit_code_flags_unreadable_submissions(graded):
    rc, table, _ = graded
    assert rc == 1  # malformed, not-a-notebook and other-lab submissions are reported


@pytest.mark.parametrize("name", [
    "correct", "partly_wrong", "untouched", "infinite_loop", "ignores_interrupt", "os_exit", "sys_exit",
    "tampered_tests", "deleted_tests", "reordered", "duplicated", "metadata_changed", "missing_answer",
    "syntax_error", "huge_output", "memory_hog", "malformed", "not_a_notebook", "other_lab"])
def test_crafted_submission_scores(setup, graded, name):
    _, _, lab, subs, _ = setup
    _, table, _ = graded
    _, expected, status = subs[name]
    rec = table["submissions"][name]
    assert rec["status"] == status, rec["notes"]
    got = {g: rec["questions"][g]["score"] for g in TESTS}
    assert got == expected, {g: rec["questions"][g]["message"] for g in TESTS}
    assert rec["score"] == sum(expected.values())
    assert rec["max_score"] == lab.max_score and rec["manual_max"] == lab.manual_max
    for g in TESTS:  # every lost point says why
        if got[g] < lab.questions[[q.grade_id for q in lab.questions].index(g)].points:
            assert rec["questions"][g]["message"] or status != "graded"


def test_reasons_and_manual_grading(graded):
    _, table, _ = graded
    subs = table["submissions"]
    assert subs["correct"]["needs_manual"] == ["explain"]
    assert subs["correct"]["questions"]["explain"]["status"] == "needs manual grading"
    assert subs["untouched"]["needs_manual"] == []
    assert subs["untouched"]["questions"]["explain"]["status"] == "unanswered"
    q = lambda name, g: subs[name]["questions"][g]["message"]
    assert "centroid of points.csv" in q("partly_wrong", "centroid-tests")  # the hidden test's message
    assert "longer than" in q("infinite_loop", "rot2d-tests")
    assert "kernel" in q("ignores_interrupt", "centroid-tests")
    assert "died" in q("os_exit", "wrap-visible")
    assert "SystemExit" in q("sys_exit", "centroid-tests")
    assert "more than" in q("huge_output", "centroid-tests")
    assert "MemoryError" in q("memory_hog", "wrap-visible")
    assert "missing" in q("missing_answer", "centroid-tests")
    assert "malformed JSON" in subs["malformed"]["notes"][0]
    assert "not a submission of lab_demo" in subs["other_lab"]["notes"][0]
    assert any("changed" in n for n in subs["tampered_tests"]["notes"])
    assert any("deleted" in n for n in subs["deleted_tests"]["notes"])


def test_csv_matches_json(graded):
    _, table, out = graded
    rows = list(csv.DictReader(open(out)))
    assert [r["student"] for r in rows] == sorted(table["submissions"])
    for r in rows:
        rec = table["submissions"][r["student"]]
        assert float(r["score"]) == rec["score"] and float(r["max_score"]) == rec["max_score"]
        for g in TESTS + ["explain"]:
            assert float(r[g]) == rec["questions"][g]["score"]
    assert not [f for f in os.listdir(os.path.dirname(out)) if f.endswith(".tmp")]


def test_feedback_files(setup, graded):
    root, _, _, subs, _ = setup
    files = sorted(os.listdir(root / "feedback"))
    assert files == sorted(f"{n}.html" for n in subs)
    page = (root / "feedback" / "partly_wrong.html").read_text()
    assert "centroid of points.csv" in page and "wrap(pi) is -pi" in page
    assert "np.loadtxt" not in page  # no hidden-test source, only the error line
    rec = graded[1]["submissions"]["partly_wrong"]
    assert f"{rec['score']:g} / {rec['max_score']:g}" in page


def _two(setup, tmp_path, names):
    _, _, _, subs, _ = setup
    folder = tmp_path / "subs"
    folder.mkdir()
    for n in names:
        write_submission(str(folder), n, subs[n][0])
    return folder


def test_rerun_skips_unchanged_and_force_regrades(setup, tmp_path):
    _, solution, _, subs, _ = setup
    folder = _two(setup, tmp_path, ["correct", "untouched"])
    out = str(tmp_path / "g.csv")
    t1 = grd.grade(solution, [str(folder)], out=out)
    assert t1["run"] == {"graded": 2, "skipped": 0}
    t2 = grd.grade(solution, [str(folder)], out=out)
    assert t2["run"] == {"graded": 0, "skipped": 2}
    assert t2["submissions"] == t1["submissions"]
    write_submission(str(folder), "untouched", subs["correct"][0])  # the student resubmits
    t3 = grd.grade(solution, [str(folder)], out=out)
    assert t3["run"] == {"graded": 1, "skipped": 1}
    assert t3["submissions"]["untouched"]["score"] == t3["submissions"]["correct"]["score"] > 0
    t4 = grd.grade(solution, [str(folder)], out=out, force=True)
    assert t4["run"] == {"graded": 2, "skipped": 0}


def test_crash_mid_run_keeps_finished_grades(setup, tmp_path, monkeypatch):
    _, solution, _, _, _ = setup
    folder = _two(setup, tmp_path, ["correct", "partly_wrong", "untouched"])
    real = grd._grade_one
    calls = []

    async def flaky(lab, item, pool, limits, **kw):
        calls.append(item[0])
        if len(calls) == 2:
            raise RuntimeError("simulated crash")
        return await real(lab, item, pool, limits, **kw)
    monkeypatch.setattr(grd, "_grade_one", flaky)
    out = tmp_path / "g.csv"
    with pytest.raises(RuntimeError, match="simulated crash"):
        grd.grade(solution, [str(folder)], out=str(out), jobs=1)
    table = json.loads((tmp_path / "g.json").read_text())  # complete, valid JSON
    assert list(table["submissions"]) == [calls[0]]
    assert sorted(os.listdir(tmp_path)) == ["g.csv", "g.json", "subs"]
    monkeypatch.setattr(grd, "_grade_one", real)
    t = grd.grade(solution, [str(folder)], out=str(out), jobs=1)
    assert t["run"] == {"graded": 2, "skipped": 1}


def test_shards_merge_to_the_unsharded_table(setup, tmp_path):
    _, solution, _, _, _ = setup
    folder = _two(setup, tmp_path, ["correct", "partly_wrong", "untouched", "syntax_error", "malformed"])
    common = ["grade", solution, str(folder), "--quiet", "--jobs", "2"] + LIMIT_ARGS
    main(common + ["--out", str(tmp_path / "all.csv")])
    main(common + ["--out", str(tmp_path / "s1.csv"), "--shard", "1/2"])
    main(common + ["--out", str(tmp_path / "s2.csv"), "--shard", "2/2"])
    s1 = json.loads((tmp_path / "s1.json").read_text())["submissions"]
    s2 = json.loads((tmp_path / "s2.json").read_text())["submissions"]
    assert len(s1) == 3 and len(s2) == 2 and not set(s1) & set(s2)
    assert main(["grade", "merge", str(tmp_path / "s1.json"), str(tmp_path / "s2.json"),
                 "--out", str(tmp_path / "merged.csv")]) == 0
    assert (tmp_path / "merged.csv").read_text() == (tmp_path / "all.csv").read_text()


def test_check_for_students(setup, tmp_path, capsys):
    _, _, lab, subs, _ = setup
    good = write_submission(str(tmp_path), "mine", subs["correct"][0])
    assert main(["check", good] + LIMIT_ARGS) == 0
    out = capsys.readouterr().out
    assert "rot2d-tests" in out and "2 of 2" in out and "passed" in out
    assert "graded by a person" in out
    # visible tests only: the median passes the visible centroid check, arctan2 passes wrap-visible,
    # so this answer looks perfect until the hidden tests run
    sly = write_submission(str(tmp_path), "mine2", subs["partly_wrong"][0])
    assert main(["check", sly] + LIMIT_ARGS) == 0
    out = capsys.readouterr().out
    assert "failed" not in out and "hidden tests" in out
    stub = write_submission(str(tmp_path), "mine3", subs["untouched"][0])
    assert main(["check", stub] + LIMIT_ARGS) == 1
    out = capsys.readouterr().out
    # each test by its question as the student reads it ("## Q1: 2-D rotation"), its id beside it
    line = next(l for l in out.splitlines() if "[rot2d-tests]" in l)
    assert line.startswith("Q1 · 2-D rotation  [rot2d-tests]"), line
    assert "0 of 2" in line and "NotImplementedError: not answered yet: Q1 · 2-D rotation" in line
    line = next(l for l in out.splitlines() if "[wrap-hidden]" in l)
    assert line.startswith("Q3 · wrap angles") and "2 of 2" in line  # its visible part is only a comment


def test_pool_kernels_are_fresh(setup):
    import asyncio

    from labkit.grading.execute import KernelPool, run_cells
    from nbformat.v4 import new_code_cell, new_notebook

    async def go():
        pool = KernelPool(2, Limits(cell_timeout=10), needed=3)
        pids = []
        try:
            for _ in range(3):
                k = await pool.get()
                nb = new_notebook(cells=[new_code_cell("import os\nassert 'leak' not in globals()\nleak = 1\n"
                                                       "print(os.getpid(), os.getcwd())")])
                r = await run_cells(k, nb, Limits(cell_timeout=10))
                assert r[0].ok, r[0].message
                pids.append(nb.cells[0].outputs[0]["text"].split())
                await k.close()
        finally:
            await pool.close()
        return pids
    pids = asyncio.run(go())
    assert len({p for p, _ in pids}) == 3 and len({d for _, d in pids}) == 3


def _taken_port():
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(1)
    return s


@pytest.mark.parametrize("losses", [1, 3])
def test_kernel_start_that_loses_the_port_race_is_retried(monkeypatch, losses):
    """jupyter_client picks ports, frees them and the kernel binds them later: one can be taken in between."""
    import asyncio

    from labkit.errors import GradingError
    from labkit.grading import execute as ex

    busy = _taken_port()
    made = []

    class RacyManager(ex.AsyncKernelManager):
        def __init__(self, *a, **kw):
            super().__init__(*a, **kw)
            made.append(self)
            if len(made) <= losses:
                self.cache_ports = False                    # keep the port set here, not a fresh one
                self.shell_port = busy.getsockname()[1]    # as if another process took it meanwhile

    monkeypatch.setattr(ex, "AsyncKernelManager", RacyManager)

    async def go():
        k = await ex.Kernel(Limits(cell_timeout=10)).start()
        try:
            return await k.responsive(10)
        finally:
            await k.close()
    try:
        if losses < ex.PORT_RACE_ATTEMPTS:
            assert asyncio.run(go()) is True
            assert len(made) == losses + 1
        else:
            with pytest.raises(GradingError, match="ports were taken 3 times"):
                asyncio.run(go())
            assert len(made) == ex.PORT_RACE_ATTEMPTS
    finally:
        busy.close()
