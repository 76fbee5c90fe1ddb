"""labkit.grading.submissions and the grade-table fixes, against hostile files (no kernels)."""

import contextlib
import copy
import csv
import io
import json
import os
import signal
import stat

import pytest

nbformat = pytest.importorskip("nbformat")

from grading_helpers import ANSWERS, answered, gid, make_lab  # noqa: E402

from labkit.errors import GradingError, NotebookError  # noqa: E402
from labkit.grading import results as res  # noqa: E402
from labkit.grading import submissions as subs  # noqa: E402
from labkit.grading.assign import assign  # noqa: E402

LAB = "lab_demo"


@contextlib.contextmanager
def deadline(seconds=10):
    """Fail (instead of hanging the suite) if the block blocks, e.g. on a FIFO."""
    def boom(signum, frame):
        raise TimeoutError(f"blocked for more than {seconds} s")
    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


@pytest.fixture
def lab(tmp_path):
    """``(solution path, honest submission bytes, exercise notebook)``."""
    sol = make_lab(str(tmp_path / "solutions"))
    assign(str(tmp_path / "solutions"), str(tmp_path / "exercises"))
    exercise = nbformat.read(str(tmp_path / "exercises" / "lab_demo.ipynb"), as_version=4)
    honest = nbformat.writes(answered(exercise, ANSWERS)).encode()
    return sol, honest, exercise


def put(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)
    return str(path)


def by_path(found, root):
    return {os.path.relpath(s.path, root): s for s in found}


# --------------------------------------------------------------- read_regular

def test_read_regular_reads_regular_files_up_to_the_limit(tmp_path):
    p = put(tmp_path / "a.ipynb", b"0123456789")
    assert subs.read_regular(p, 10) == b"0123456789"
    with pytest.raises(NotebookError, match=r"is 0\.0 MB; the limit is"):
        subs.read_regular(p, 9)


def test_read_regular_refuses_links_fifos_devices_and_huge_files(tmp_path, lab):
    sol = lab[0]
    os.symlink(sol, tmp_path / "link.ipynb")
    os.symlink("/dev/zero", tmp_path / "zero.ipynb")
    os.mkfifo(tmp_path / "fifo.ipynb")
    with open(tmp_path / "big.ipynb", "wb") as f:  # sparse: 21 MB on paper, nothing on disk
        f.truncate(21 * 2**20)
    with deadline():
        for name in ("link.ipynb", "zero.ipynb"):
            with pytest.raises(NotebookError, match="is a symbolic link; only regular files are graded"):
                subs.read_regular(str(tmp_path / name))
        with pytest.raises(NotebookError, match=r"fifo.ipynb: is a named pipe \(FIFO\); only regular files"):
            subs.read_regular(str(tmp_path / "fifo.ipynb"))
        with pytest.raises(NotebookError, match="is a device; only regular files"):
            subs.read_regular("/dev/zero")
        with pytest.raises(NotebookError, match=r"is 21\.0 MB; the limit is 20 MB \(--max-submission-mb\)"):
            subs.read_regular(str(tmp_path / "big.ipynb"))
        with pytest.raises(NotebookError, match="is a folder"):
            subs.read_regular(str(tmp_path))
        with pytest.raises(NotebookError, match="cannot read"):
            subs.read_regular(str(tmp_path / "missing.ipynb"))


def test_read_regular_open_flags_hold_when_the_file_is_swapped(tmp_path, monkeypatch):
    """If a FIFO or link replaces the file after the first look, the open itself refuses it."""
    regular = os.lstat(put(tmp_path / "plain", b"x"))
    os.mkfifo(tmp_path / "fifo.ipynb")
    os.symlink(tmp_path / "plain", tmp_path / "link.ipynb")
    monkeypatch.setattr(subs.os, "lstat", lambda p: regular)
    with deadline():  # without O_NONBLOCK this open would wait for a writer forever
        with pytest.raises(NotebookError, match=r"named pipe \(FIFO\)"):
            subs.read_regular(str(tmp_path / "fifo.ipynb"))
    with pytest.raises(NotebookError, match="is a symbolic link"):
        subs.read_regular(str(tmp_path / "link.ipynb"))


# -------------------------------------------------------------------- collect

def test_collect_refuses_hostile_files_and_keeps_the_honest_ones(tmp_path, lab):
    sol, honest, _ = lab
    root = tmp_path / "subs"
    put(root / "alice.ipynb", honest)
    put(root / "bob" / "lab_demo.ipynb", honest)
    put(root / "ivan.ipynb", b'{"cells": [{"cell_type": "code", "source": 42}], "nbformat": 4}')
    os.symlink(sol, root / "carol.ipynb")
    os.symlink("/dev/zero", root / "erin.ipynb")
    os.mkfifo(root / "dave.ipynb")
    with open(root / "frank.ipynb", "wb") as f:
        f.truncate(21 * 2**20)
    os.link(sol, root / "harry.ipynb")  # a hard link to the solution is the solution: skipped
    put(tmp_path / "elsewhere" / "lab_demo.ipynb", honest)
    os.symlink(tmp_path / "elsewhere", root / "gina")
    put(root / ".ipynb_checkpoints" / "alice-checkpoint.ipynb", honest)
    put(root / "bob" / ".ipynb_checkpoints" / "lab_demo-checkpoint.ipynb", honest)
    put(root / ".hidden" / "x.ipynb", honest)
    put(root / "__pycache__" / "y.ipynb", honest)
    put(root / "notes.txt", b"not a notebook")
    try:
        os.mknod(root / "kate.ipynb", stat.S_IFCHR | 0o600, os.makedev(1, 5))  # /dev/zero's numbers
        device = True
    except OSError:  # no CAP_MKNOD here
        device = False
    with deadline():
        found = subs.collect([str(root), sol], LAB, sol)
    assert [(s.student, s.path) for s in found] == sorted((s.student, s.path) for s in found)
    got = by_path(found, root)
    assert sorted(got) == sorted(["alice.ipynb", "bob/lab_demo.ipynb", "ivan.ipynb", "carol.ipynb", "erin.ipynb",
                                  "dave.ipynb", "frank.ipynb", "gina"] + ["kate.ipynb"] * device)
    assert {k: (s.student, s.data) for k, s in got.items() if s.problem is None} == {
        "alice.ipynb": ("alice", honest), "bob/lab_demo.ipynb": ("bob", honest),
        "ivan.ipynb": ("ivan", b'{"cells": [{"cell_type": "code", "source": 42}], "nbformat": 4}')}
    expect = {"carol.ipynb": "is a symbolic link; only regular files are graded",
              "erin.ipynb": "is a symbolic link; only regular files are graded",
              "dave.ipynb": "is a named pipe (FIFO); only regular files are graded",
              "frank.ipynb": "is 21.0 MB; the limit is 20 MB (--max-submission-mb)",
              "gina": "symbolic link to a folder; not followed"}
    if device:
        expect["kate.ipynb"] = "is a device; only regular files are graded"
    for rel, why in expect.items():
        s = got[rel]
        assert s.data is None and s.problem.startswith(str(root / rel)) and why in s.problem, (rel, s.problem)
        assert s.student == os.path.splitext(rel)[0]
    small = subs.collect([str(root / "alice.ipynb")], LAB, sol, max_bytes=100)
    assert "the limit is 9.53674e-05 MB" in small[0].problem or "the limit is" in small[0].problem
    assert small[0].student == "alice" and small[0].data is None


def test_id_rule_for_each_layout(tmp_path, lab):
    sol, honest, _ = lab
    root = tmp_path / "submitted"
    layout = ["alice.ipynb", "bob/lab_demo.ipynb", "carol/lab_demo/lab_demo.ipynb",  # nbgrader's layout
              "mallory/bob.ipynb", "dan/lab_demo.ipynb", "dan/scratch.ipynb", "dan/old/copy.ipynb",
              "eve/a.ipynb", "eve/b.ipynb", "fay/lab_demo.ipynb", "fay/lab_demo/lab_demo.ipynb",
              "zoe.ipynb", "zoe/lab_demo.ipynb", "x" * 201 + ".ipynb", "tab\there.ipynb"]
    for rel in layout:
        put(root / rel, honest)
    got = by_path(subs.collect([str(root)], LAB, sol), root)
    assert sorted(got) == sorted(layout)
    ok = {rel: s.student for rel, s in got.items() if s.problem is None}
    assert ok == {"alice.ipynb": "alice", "bob/lab_demo.ipynb": "bob", "carol/lab_demo/lab_demo.ipynb": "carol",
                  "mallory/bob.ipynb": "mallory", "dan/lab_demo.ipynb": "dan"}
    for rel in ("dan/scratch.ipynb", "dan/old/copy.ipynb"):
        assert f"{rel}: dan already has dan/lab_demo.ipynb" in got[rel].problem
        assert got[rel].student == f"dan [{rel}]" and got[rel].data is None
    for who, rels in (("eve", ["eve/a.ipynb", "eve/b.ipynb"]),
                      ("fay", ["fay/lab_demo.ipynb", "fay/lab_demo/lab_demo.ipynb"])):
        for rel in rels:
            p = got[rel].problem
            assert "ambiguous" in p and all(r in p for r in rels), p
            assert got[rel].student == f"{who} [{rel}]"
    zoe = [got["zoe.ipynb"], got["zoe/lab_demo.ipynb"]]
    for s in zoe:
        assert str(root / "zoe.ipynb") in s.problem and str(root / "zoe" / "lab_demo.ipynb") in s.problem
        assert "both give the student id 'zoe'" in s.problem
    assert [s.student for s in zoe] == ["zoe [zoe.ipynb]", "zoe [zoe/lab_demo.ipynb]"]
    assert "longer than 200 characters" in got["x" * 201 + ".ipynb"].problem
    assert "control character" in got["tab\there.ipynb"].problem
    assert got["tab\there.ipynb"].student == "tab\there"  # the only row with that key: kept as the best id
    assert len({s.student for s in got.values()}) == len(got)  # no row overwrites another


def test_other_labs_of_an_nbgrader_course_are_left_out_unrefused(tmp_path, lab):
    """nbgrader's submitted/<student>/<assignment>/ holds every notebook of every assignment."""
    _, honest, _ = lab
    source = tmp_path / "course" / "source" / "ps1"  # an nbgrader course: the solution in source/<assignment>/
    source.mkdir(parents=True)
    sol = put(source / "lab_demo.ipynb", honest)
    put(source / "lab_other.ipynb", honest)
    root = tmp_path / "course" / "submitted"
    layout = {"ann/ps1/lab_demo.ipynb": None,                                        # graded
              "ann/ps1/lab_other.ipynb": "left out",                                 # the assignment's other notebook
              "ann/ps2/lab_demo.ipynb": "left out", "ann/ps2/notes.ipynb": "left out",  # other assignments
              "ann/ps1/scratch.ipynb": "already has",                                # a stray copy: refused as before
              "bob/lab_demo.ipynb": None, "bob/lab_other.ipynb": "left out",         # labkit's layout
              "cy/ps2/lab_demo.ipynb": "left out"}                                   # cy handed in ps2 only
    for rel in layout:
        put(root / rel, honest)
    got = by_path(subs.collect([str(root)], LAB, sol), root)
    assert sorted(got) == sorted(rel for rel, what in layout.items() if what != "left out")
    for rel, what in layout.items():
        if what is None:
            assert got[rel].problem is None and got[rel].student == rel.split("/")[0], (rel, got[rel].problem)
        elif what == "already has":
            assert "ann already has ann/ps1/lab_demo.ipynb" in got[rel].problem, got[rel].problem


def test_outside_an_nbgrader_course_no_submission_changes_how_another_is_read(tmp_path, lab):
    sol, honest, _ = lab  # solutions/lab_demo.ipynb: labkit's layout, whatever the students' folders hold
    root = tmp_path / "submissions"
    bob = put(root / "bob" / "old" / "lab_demo.ipynb", honest)               # the only notebook, one level down
    put(root / "mallory" / os.path.basename(os.path.dirname(sol)) / "lab_demo.ipynb", honest)  # looks nbgrader's
    cy = put(root / "cy" / "lab_other.ipynb", honest)                        # only the other lab: graded (wrong lab)
    found = {s.student: (s.path, s.problem) for s in subs.collect([str(root)], LAB, sol)}
    assert found["bob"] == (bob, None) and found["cy"] == (cy, None) and found["mallory"][1] is None


def test_id_rule_for_given_files_and_several_roots(tmp_path, lab):
    sol, honest, _ = lab
    kim = put(tmp_path / "kim" / "lab_demo.ipynb", honest)
    lee = put(tmp_path / "lee.ipynb", honest)
    put(tmp_path / "one" / "lab_demo.ipynb", honest)  # ROOT/<lab>.ipynb takes ROOT's name
    found = subs.collect([kim, lee, str(tmp_path / "one")], LAB, sol)
    assert [(s.student, s.problem) for s in found] == [("kim", None), ("lee", None), ("one", None)]
    r1, r2 = tmp_path / "r1", tmp_path / "r2"
    a1, a2 = put(r1 / "alice.ipynb", honest), put(r2 / "alice" / "lab_demo.ipynb", honest)
    put(r2 / "bob.ipynb", honest)
    found = subs.collect([str(r1), str(r2), a1], LAB, sol)  # a1 twice: one submission
    assert [s.student for s in found] == ["alice [alice.ipynb]", "alice [alice/lab_demo.ipynb]", "bob"]
    assert all(a1 in s.problem and a2 in s.problem for s in found[:2])
    assert found[2].problem is None and found[2].data == honest


def test_collect_errors_and_solution_skipping(tmp_path, lab):
    sol = lab[0]
    (tmp_path / "empty").mkdir()
    with pytest.raises(NotebookError, match="no such file or folder"):
        subs.collect([str(tmp_path / "nope")], LAB, sol)
    with pytest.raises(NotebookError, match="no .ipynb files"):
        subs.collect([str(tmp_path / "empty")], LAB, sol)
    os.link(sol, tmp_path / "empty" / "copy.ipynb")
    with pytest.raises(NotebookError, match="only the solution itself"):
        subs.collect([sol, str(tmp_path / "empty" / "copy.ipynb")], LAB, sol)
    # the solutions folder itself: the solution skipped, the other lab graded (it is a wrong-lab case later)
    found = subs.collect([os.path.dirname(sol)], LAB, sol)
    assert [(s.student, os.path.basename(s.path), s.problem) for s in found] == [
        ("lab_other", "lab_other.ipynb", None)]
    os.unlink(tmp_path / "empty" / "copy.ipynb")
    os.symlink(tmp_path / "gone", tmp_path / "empty" / "dangling.ipynb")
    (s,) = subs.collect([str(tmp_path / "empty" / "dangling.ipynb")], LAB, sol)
    assert "is a symbolic link" in s.problem and s.student == "dangling"


# -------------------------------------------------------------------- parsing

def test_parse_round_trips_the_answers(lab, tmp_path):
    sol, honest, exercise = lab
    nb, notes = subs.parse_submission(honest, "alice.ipynb")
    assert notes == []
    assert [c.source for c in nb.cells] == [c.source for c in answered(exercise, ANSWERS).cells]
    assert [c.id for c in nb.cells] == [c.id for c in exercise.cells]
    assert {gid(c): c.source for c in nb.cells if gid(c) in ANSWERS} == ANSWERS
    nbformat.validate(nb)
    from labkit.grading.lab import build_graded, Lab
    graded, _, missing = build_graded(Lab(sol), nb)
    assert missing == set() and {gid(c): c.source for c in graded.cells if gid(c) in ANSWERS} == ANSWERS


def test_parse_drops_outputs_and_joins_list_sources(lab):
    _, _, exercise = lab
    nb = answered(exercise, ANSWERS)
    raw = json.loads(nbformat.writes(nb))
    raw["nbformat_minor"] = 4
    for c in raw["cells"]:
        del c["id"]
        assert isinstance(c["source"], list)  # nbformat writes multi-line sources as lists of lines
        if c["cell_type"] == "code":
            c["outputs"] = [{"output_type": "stream", "name": "stdout", "text": "fake full marks"}]
            c["execution_count"] = 7
        else:
            c["attachments"] = {"x.png": {"image/png": "AAAA"}}
    assert max(len(c["source"]) for c in raw["cells"]) > 2
    out, notes = subs.parse_submission(json.dumps(raw).encode(), "old.ipynb")
    assert notes == []
    assert [c.source for c in out.cells] == [c.source for c in nb.cells]
    assert [c.id for c in out.cells] == [f"cell-{i}" for i in range(len(nb.cells))]
    assert all(c.get("outputs", []) == [] and c.get("execution_count") is None and "attachments" not in c
               for c in out.cells)
    assert out == subs.parse_submission(json.dumps(raw).encode(), "old.ipynb")[0]  # stable


def _nb(*cells, **top):
    return json.dumps(dict({"cells": list(cells), "metadata": {}, "nbformat": 4, "nbformat_minor": 5}, **top)).encode()


def _code(source="x = 1", **kw):
    return dict({"cell_type": "code", "source": source, "metadata": {}, "outputs": [], "execution_count": None}, **kw)


def test_parse_repairs_what_it_can(lab):
    nbg = {"grade_id": "rot2d", "solution": True, "grade": False, "schema_version": 3}
    deep = {}
    inner = deep
    for _ in range(100):
        inner["k"] = {}
        inner = inner["k"]
    data = b"\xef\xbb\xbf" + _nb(
        _code(metadata="x", id="same"), _code(metadata={"nbgrader": "x", "keep": 1}, id="same"),
        _code(metadata={"nbgrader": nbg, "deep": deep}, id="bad id!"),
        _code(metadata={"nbgrader": nbg, "tags": 42}, id="cell-4"), _code(id="cell-3"),
        {"cell_type": "markdown", "source": ["a", "b"], "metadata": {}},
        metadata={"kernelspec": "python"})
    nb, notes = subs.parse_submission(data, "x.ipynb")
    text = "\n".join(notes)
    assert notes[0] == "UTF-8 byte-order mark removed"
    assert "cell 0: metadata was not an object; replaced by {}" in notes
    assert "cell 1: metadata.nbgrader was not an object; dropped" in notes
    assert "cells 1, 2: had an invalid or duplicate id" in text
    assert "cell 2: metadata was unsafe" in text and "cell 3: metadata broke nbformat's schema" in text
    assert "notebook metadata broke nbformat's schema" in text
    assert [c.metadata for c in nb.cells] == [{}, {"keep": 1}, {"nbgrader": nbg}, {"nbgrader": nbg}, {}, {}]
    assert [c.id for c in nb.cells] == ["same", "cell-1", "cell-2", "cell-4", "cell-3", "cell-5"]
    assert nb.cells[5].source == "ab" and nb.metadata == {}
    nbformat.validate(nb)


@pytest.mark.parametrize("data, pattern", [
    (_nb(_code(42)), r"x.ipynb: cell 0: source is 42 \(int\); a cell's source must be text"),
    (_nb(_code(), _code(), _code(None)), r"cell 2: source is None"),
    (_nb(_code(["a", 1])), r"cell 0: source is a list holding 1 \(int\)"),
    (_nb(_code({"a": 1})), r"source is \{'a': 1\} \(dict\)"),
    (_nb(_code("\ud800")), "not valid Unicode"),
    (_nb(_code(cell_type="widget")), r"cell_type is 'widget' \(str\); code, markdown or raw"),
    (_nb(_code(cell_type=3)), r"cell_type is 3 \(int\)"),
    (_nb(42), r"cell 0 is 42 \(int\); a cell must be an object"),
    (_nb(nbformat=3), "nbformat 3 .int. notebooks are not supported"),
    (_nb(nbformat="4"), "nbformat '4' .str. notebooks are not supported"),
    (b'{"cells": {}, "nbformat": 4}', "a list of 'cells' is needed"),
    (b"[]", "not a Jupyter notebook"),
    (b"\xff\xfe{}", "not UTF-8"),
    (b'{"cells": [', "malformed JSON"),
    (b"[" * 100000 + b"]" * 100000, "nested too deeply"),
    (b'{"cells": [], "nbformat": 4, "x": ' + b"9" * 5000 + b"}", "unreadable JSON"),
    (_nb(*[_code()] * (subs.MAX_CELLS + 1)), f"has {subs.MAX_CELLS + 1} cells"),
])
def test_parse_refuses_what_it_cannot_read(data, pattern):
    with pytest.raises(NotebookError, match=pattern):
        subs.parse_submission(data, "x.ipynb")


# ---------------------------------------------------------------- grade tables

def _table(lab="lab_demo"):
    rec = lambda sid, status, manual: {"student": sid, "sha256": sid, "status": status, "score": -1.0,
                                       "max_score": 2.0, "manual_max": 1.0, "needs_manual": manual,
                                       "questions": {"q1": {"score": -1.0, "max": 1.0, "status": "failed"}}}
    return {"format": "labkit-grades", "version": 1, "lab": lab, "solution": "s", "solution_sha256": "abc",
            "questions": [{"grade_id": "q1", "kind": "auto", "points": 1.0, "answer": None}],
            "submissions": {s: rec(s, st, m) for s, st, m in [
                ("=1+2", "graded", []), ("alice", "=cmd|' /C calc'!A0", ["-q2", "q3"]),
                ("@SUM(A1)", "+x", ["q2"]), ("\tTAB", "ok", []), ("\rCR", "ok", []),
                ('=HYPERLINK("http://x","y")', "graded", [])]}}


def test_csv_safe():
    assert [res.csv_safe(t) for t in ["", "alice", "a=b", "=1", "+1", "-1", "@a", "\tx", "\rx", "'x"]] == [
        "", "alice", "a=b", "'=1", "'+1", "'-1", "'@a", "'\tx", "'\rx", "'x"]


def test_table_csv_escapes_formulas_but_not_numbers():
    rows = list(csv.reader(io.StringIO(res.table_csv(_table()))))
    assert rows[0] == ["student", "status", "score", "max_score", "manual_max", "needs_manual", "q1"]
    by_id = {r[0]: r for r in rows[1:]}
    assert sorted(by_id) == sorted(["'=1+2", "alice", "'@SUM(A1)", "'\tTAB", "'\\rCR",
                                    "'=HYPERLINK(\"http://x\",\"y\")"])
    assert by_id["alice"][1] == "'=cmd|' /C calc'!A0" and by_id["alice"][5] == "'-q2;q3"
    assert by_id["'@SUM(A1)"][1:] == ["'+x", "-1", "2", "1", "q2", "-1"]
    assert by_id["'=1+2"][1:] == ["graded", "-1", "2", "1", "", "-1"]


def test_load_table_refuses_another_labs_grades(tmp_path):
    class Lab:
        name, sha256 = "lab_demo", "changed"
    assert res.load_table(str(tmp_path / "none.json"), Lab) is None
    p = tmp_path / "grades.json"
    p.write_text(json.dumps(_table()))
    table = res.load_table(str(p), Lab)  # another solution sha: returned, the caller decides
    assert table["solution_sha256"] == "abc" and sorted(table["submissions"]) == sorted(_table()["submissions"])
    p.write_text(json.dumps(_table("lab_other")))
    with pytest.raises(GradingError, match=r"'lab_other', not 'lab_demo'; choose another --out"):
        res.load_table(str(p), Lab)
    assert res.load_table(str(p))["lab"] == "lab_other"
    for bad in ("{", "[]", "[" * 100000):
        p.write_text(bad)
        with pytest.raises(GradingError, match="not a labkit grade table"):
            res.load_table(str(p), Lab)
    with pytest.raises(GradingError, match="not a labkit grade table"):
        res.load_table(str(tmp_path), Lab)


def test_exports():
    assert set(subs.__all__) >= {"MAX_BYTES", "Submission", "read_regular", "collect", "parse_submission"}
    assert subs.MAX_BYTES == 20 * 2**20 and "csv_safe" in res.__all__
    assert copy.copy(subs.Submission("a", "p", None, "why")).problem == "why"
