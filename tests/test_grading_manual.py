"""Grading by hand without a server, feedback that reads like the lab, gradebook export.

The fixture lab's manual question is ``explain`` (markdown, 2 points, under
"## Q4 (graded by hand)"). Three submissions are graded for real (kernels,
no sandbox): alice answers everything, bob gets two checks wrong and writes a
hostile reflection, carol leaves the reflection as the stub.
"""

import csv
import html
import io
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

from grading_helpers import ANSWERS, answered, make_course, with_answers, write_submission  # noqa: E402

from labkit.cli import main  # noqa: E402
from labkit.errors import GradingError  # noqa: E402
from labkit.grading import gradebook as gb  # noqa: E402
from labkit.grading import manual as man  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.feedback import feedback_html, write_feedback  # noqa: E402
from labkit.grading.grade import grade  # noqa: E402
from labkit.grading.lab import Lab  # noqa: E402
from labkit.grading.questions import question_titles, title_for  # noqa: E402

BOB_TEXT = "=HYPERLINK(\"http://x\") <b>transpose</b> & </pre><script>alert(1)</script>\nit undoes the turn"
MODEL = ANSWERS["explain"]
TITLE = "Q4 (graded by hand) · 2 points"
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("manual")
    solution, exercise, _ = make_course(str(root))
    subs = root / "submissions"
    subs.mkdir()
    write_submission(str(subs), "alice", answered(exercise, ANSWERS))
    write_submission(str(subs), "bob", answered(exercise, with_answers(
        centroid="def centroid(points):\n    return np.median(np.asarray(points, dtype=float), axis=0)",
        wrap="def wrap(a):\n    return np.arctan2(np.sin(a), np.cos(a))", explain=BOB_TEXT)))
    write_submission(str(subs), "carol", answered(exercise, {"rot2d": ANSWERS["rot2d"]}))
    out = root / "out" / "grades.json"
    table = grade(solution, [str(subs)], out=str(out), sandbox=False, feedback=str(root / "feedback"))
    return dict(root=root, solution=solution, out=out, table=table, lab=Lab(solution))


@pytest.fixture
def work(graded, tmp_path):
    """A private copy of the grade table (and the solution path) for tests that merge."""
    shutil.copytree(graded["out"].parent, tmp_path / "out")
    return dict(graded, out=tmp_path / "out" / "grades.json", csv=tmp_path / "out" / "grades.csv", tmp=tmp_path)


def _auto(rec):
    return sum(e["score"] for g, e in rec["questions"].items() if g != "explain")


def _sheet(work, ext="csv"):
    path = work["tmp"] / f"manual.{ext}"
    assert main(["grade", "manual", work["solution"], str(work["out"]), "--out", str(path)]) == 0
    return path


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _write_rows(path, rows, fields=man.SHEET_COLUMNS):
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return path


def _fill(path, points, comments=None):
    rows = _rows(path)
    for r in rows:
        if r["student"] in points:
            r["points"] = points[r["student"]]
            r["comment"] = (comments or {}).get(r["student"], "")
    return _write_rows(path, rows)


def _bytes(work):
    return work["out"].read_bytes(), work["csv"].read_bytes()


# ------------------------------------------------------------------ titles

def test_titles_come_from_the_solution_headings(graded):
    titles = question_titles(graded["lab"])
    assert titles["wrap-hidden"]["title"] == "Q3 (2 points) · wrap angles"
    assert titles["wrap-visible"]["title"] == "Q3 (1 point) · wrap angles"
    assert titles["rot2d-tests"]["title"] == "Q1 (2 points) · 2-D rotation"
    assert titles["explain"]["title"] == TITLE
    assert title_for(None, 1, "x-tests") == "x-tests · 1 point"
    assert title_for("Exercise 3 — forward kinematics", 4) == "Exercise 3 (4 points) · forward kinematics"
    # a heading that states its points already keeps them once (the feedback said "· 2 points" again)
    assert title_for("Q1 (2 points) · double", 2) == "Q1 (2 points) · double"
    assert title_for("2. The standard-DH link transform (2 + 1 points)", 2) == \
        "2. The standard-DH link transform (2 + 1 points)"


@pytest.mark.parametrize("solution", sorted((ROOT / "solutions").glob("lab*.ipynb")), ids=lambda p: p.stem)
def test_no_title_of_a_course_lab_says_its_points_twice(solution):
    for gid, t in question_titles(Lab(solution)).items():
        assert len(re.findall(r"\d\s*points?\b", t["title"])) <= 1, (gid, t["title"])    # "2 points", once


# ------------------------------------------------------------------ the sheet

def test_grading_marks_the_reflections_for_a_person(graded):
    subs = graded["table"]["submissions"]
    assert subs["alice"]["needs_manual"] == ["explain"] and subs["bob"]["needs_manual"] == ["explain"]
    assert subs["carol"]["questions"]["explain"]["status"] == "unanswered"


def test_csv_sheet_holds_the_answers_the_model_answer_and_the_title(work):
    rows = _rows(_sheet(work))
    assert list(rows[0]) == man.SHEET_COLUMNS
    model, *students = rows
    assert model["student"] == "" and model["answer"] == MODEL and model["grade_id"] == "explain"
    assert [r["student"] for r in students] == ["alice", "bob"]  # carol's stub waits for nobody
    by = {r["student"]: r for r in students}
    assert by["alice"]["answer"] == MODEL
    assert by["bob"]["answer"] == "'" + BOB_TEXT  # formula-looking text is escaped
    assert all(r["question"] == TITLE and r["lab"] == "lab_demo" and r["max_points"] == "2" and r["points"] == ""
               for r in rows)


def test_html_sheet_is_a_self_contained_form(work):
    page = _sheet(work, "html").read_text(encoding="utf-8")
    assert TITLE in page and MODEL in page and "alice" in page
    assert html.escape(BOB_TEXT) in page  # the student's text, escaped
    assert "<script>alert(1)" not in page and "<b>transpose" not in page
    assert re.search(r'<input class="points" type="number" min="0" max="2"', page)
    assert 'id="download"' in page and "Content-Security-Policy" in page
    assert "http://" not in page.replace(html.escape(BOB_TEXT), "")  # loads nothing


def test_sheet_needs_the_same_lab_and_version(work, tmp_path, capsys):
    other = tmp_path / "other.ipynb"
    shutil.copy(os.path.join(os.path.dirname(work["solution"]), "lab_other.ipynb"), other)
    assert main(["grade", "manual", str(other), str(work["out"]), "--out", str(tmp_path / "m.csv")]) == 2
    assert "lab_demo" in capsys.readouterr().err
    changed = tmp_path / "lab_demo.ipynb"
    nb = nbk.read_notebook(work["solution"])
    nb.cells[0].source += "\n\nA new sentence."
    nbk.write_notebook(nb, str(changed))
    assert main(["grade", "manual", str(changed), str(work["out"]), "--out", str(tmp_path / "m.csv")]) == 2
    assert "another version" in capsys.readouterr().err
    assert main(["grade", "manual", work["solution"], str(work["out"]), "--out", str(work["out"])]) == 2


def test_unreadable_submission_is_named_on_the_sheet(work, tmp_path):
    table = json.loads(work["out"].read_text())
    os.symlink(table["submissions"]["alice"]["path"], tmp_path / "link.ipynb")
    table["submissions"]["alice"]["path"] = str(tmp_path / "link.ipynb")
    work["out"].write_text(json.dumps(table))
    by = {r["student"]: r for r in _rows(_sheet(work))}
    assert "symbolic link" in by["alice"]["answer"] and by["bob"]["answer"] == "'" + BOB_TEXT


# ------------------------------------------------------------------ merging

def test_round_trip_scores_statuses_feedback_and_idempotence(work, capsys):
    sheet = _fill(_sheet(work), {"alice": "2", "bob": "1,5"}, {"bob": "=close: say why it is orthogonal"})
    before = json.loads(work["out"].read_text())
    fb = work["tmp"] / "feedback"
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet), "--feedback", str(fb)]) == 0
    assert "merged 2 answer(s) of 2 student(s) (2 changed" in capsys.readouterr().out
    table = json.loads(work["out"].read_text())
    for sid, pts in (("alice", 2.0), ("bob", 1.5)):
        rec, old = table["submissions"][sid], before["submissions"][sid]
        e = rec["questions"]["explain"]
        assert e["status"] == "graded by hand" and e["score"] == pts
        assert rec["score"] == _auto(old) + pts == old["score"] + pts
        assert rec["needs_manual"] == [] and rec["sha256"] == old["sha256"]
    assert table["submissions"]["bob"]["questions"]["explain"]["comment"] == "=close: say why it is orthogonal"
    assert table["submissions"]["carol"] == before["submissions"]["carol"]
    rows = {r["student"]: r for r in csv.DictReader(open(work["csv"]))}
    for sid in ("alice", "bob", "carol"):
        rec = table["submissions"][sid]
        assert float(rows[sid]["score"]) == rec["score"] and float(rows[sid]["explain"]) == \
            rec["questions"]["explain"]["score"] and rows[sid]["needs_manual"] == ""
    # merging the same file again changes nothing
    first = _bytes(work)
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet)]) == 0
    assert _bytes(work) == first
    assert "0 changed" in capsys.readouterr().out
    # the feedback reads like the lab
    page = (fb / "bob.html").read_text(encoding="utf-8")
    assert "Q3 (2 points) · wrap angles" in page and TITLE in page and 'class="gid">wrap-hidden' in page
    assert html.escape(BOB_TEXT) in page and "<script>" not in page
    assert "1.5 / 2" in page and "=close: say why it is orthogonal" in page and "graded by hand" in page
    assert f"{table['submissions']['bob']['score']:g} / 8" in page
    assert sorted(os.listdir(fb)) == ["alice.html", "bob.html"]
    assert re.findall(r'class="gid">([^<]+)', page) == [q.grade_id for q in work["lab"].questions]  # lab order
    # a sheet made after the merge shows the merged points
    again = {r["student"]: r for r in _rows(_sheet(work))}
    assert again["bob"]["points"] == "1.5" and again["bob"]["comment"] == "'=close: say why it is orthogonal"


def test_merge_cli_takes_the_solution_and_checks_its_arguments(work, tmp_path, capsys):
    sheet = _fill(_sheet(work), {"alice": "1"})
    other = os.path.join(os.path.dirname(work["solution"]), "lab_other.ipynb")
    before = _bytes(work)
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet), other]) == 2
    assert "lab 'lab_other'" in capsys.readouterr().err and _bytes(work) == before
    assert main(["grade", "manual-merge", str(work["out"])]) == 2
    assert "give the grade table, then the filled sheet" in capsys.readouterr().err
    assert main(["grade", "manual-merge", str(work["out"]), str(work["csv"])]) == 2
    assert "grade table itself" in capsys.readouterr().err and _bytes(work) == before
    assert main(["grade", "manual", work["solution"], str(work["out"])]) == 2
    assert "--out is needed" in capsys.readouterr().err
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet), work["solution"], "--feedback",
                 str(tmp_path / "fb")]) == 0
    assert "Q4 (graded by hand) · 2 points" in (tmp_path / "fb" / "alice.html").read_text(encoding="utf-8")


def test_blank_points_leave_the_answer_waiting(work):
    sheet = _fill(_sheet(work), {"alice": "0.5"})
    info = man.merge_sheet(str(work["out"]), str(sheet))
    assert info["merged"] == 1 and info["blank"] == 1 and info["students"] == ["alice"]
    table = json.loads(work["out"].read_text())
    assert table["submissions"]["bob"]["needs_manual"] == ["explain"]
    assert table["submissions"]["alice"]["questions"]["explain"]["score"] == 0.5


def _bad_rows(case):
    row = {"student": "alice", "grade_id": "explain", "max_points": "2", "points": "1", "comment": "",
           "answer": "", "question": "", "lab": "lab_demo"}
    ok = dict(row, student="bob", points="2")
    edit = {
        "not_a_number": dict(points="two"),
        "too_many": dict(points="3"),
        "negative": dict(points="-1"),
        "nan": dict(points="nan"),
        "infinite": dict(points="inf"),
        "unknown_student": dict(student="mallory"),
        "unknown_grade_id": dict(grade_id="essay"),
        "auto_question": dict(grade_id="rot2d-tests", max_points=""),
        "unanswered": dict(student="carol"),
        "other_lab": dict(lab="lab_other"),
        "other_version": dict(max_points="3"),
    }
    if case == "conflict":
        return [ok, row, dict(row, points="2")]
    if case == "points_without_student":
        return [ok, dict(row, student="")]
    return [ok, dict(row, **edit[case])]


@pytest.mark.parametrize("case, words", [
    ("not_a_number", "'two' is not a number"), ("too_many", "not between 0 and 2"),
    ("negative", "not between 0 and 2"), ("nan", "not a number"), ("infinite", "not a number"),
    ("unknown_student", "no student 'mallory'"), ("unknown_grade_id", "not a question of lab_demo"),
    ("auto_question", "scored by its tests"), ("unanswered", "untouched stub"),
    ("other_lab", "a row of lab 'lab_other'"), ("other_version", "another version"),
    ("conflict", "row 3 gives this answer other points"), ("points_without_student", "no student"),
])
def test_each_refusal_leaves_the_table_byte_identical(work, case, words, capsys):
    sheet = _write_rows(work["tmp"] / "bad.csv", _bad_rows(case))
    before = _bytes(work)
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet)]) == 2
    err = capsys.readouterr().err
    assert words in err and "nothing was merged" in err, err
    assert re.search(r"row \d", err), err
    assert _bytes(work) == before
    assert not [f for f in os.listdir(work["out"].parent) if f.endswith(".tmp")]


def test_a_sheet_of_another_lab_is_refused_whole(work, capsys):
    rows = [r for r in _rows(_sheet(work))]
    for r in rows:
        r["lab"], r["points"] = "lab_other", "1" if r["student"] else ""
    before = _bytes(work)
    assert main(["grade", "manual-merge", str(work["out"]), str(_write_rows(work["tmp"] / "o.csv", rows))]) == 2
    assert "is a sheet of lab 'lab_other'" in capsys.readouterr().err
    assert _bytes(work) == before


def test_sheet_from_a_spreadsheet_semicolons_bom_and_few_columns(work):
    path = work["tmp"] / "excel.csv"
    path.write_bytes("\ufeffStudent;Grade_ID;Points\r\nalice;explain;1,5\r\n;;\r\nbob;explain;2\r\n".encode())
    info = man.merge_sheet(str(work["out"]), str(path))
    assert info["merged"] == 2
    table = json.loads(work["out"].read_text())
    assert table["submissions"]["alice"]["questions"]["explain"]["score"] == 1.5
    bad = work["tmp"] / "nocol.csv"
    bad.write_text("who,grade_id,points\nalice,explain,1\n")
    with pytest.raises(GradingError, match="no column student"):
        man.read_sheet(str(bad))


def test_merge_warns_when_an_answer_changed_since_the_sheet(work):
    sheet = _rows(_sheet(work))
    for r in sheet:
        if r["student"] == "alice":
            r["points"], r["answer"] = "2", "an older answer"
    path = _write_rows(work["tmp"] / "old.csv", sheet)
    info = man.merge_sheet(str(work["out"]), str(path), solution=work["solution"])
    assert any("differs" in w and "alice" in w for w in info["warnings"]), info["warnings"]



# ------------------------------------------------------------------ a regrade keeps the hand grades

def _table_agrees_with_its_csv(work):
    """The JSON and the CSV say the same, and each record's totals follow from its questions."""
    table = json.loads(work["out"].read_text())
    rows = {r["student"]: r for r in csv.DictReader(open(work["csv"], newline=""))}
    assert set(rows) == set(table["submissions"])
    for sid, rec in table["submissions"].items():
        qs = rec["questions"]
        assert rec["score"] == pytest.approx(sum(e["score"] for e in qs.values()))
        assert rec["needs_manual"] == [g for g, e in qs.items() if e["status"] == "needs manual grading"]
        assert float(rows[sid]["score"]) == pytest.approx(rec["score"])
        assert rows[sid]["needs_manual"] == ";".join(rec["needs_manual"])
        assert all(float(rows[sid][g]) == pytest.approx(e["score"]) for g, e in qs.items())
    return table


def test_answer_hash_is_of_the_answer_read_back_from_the_file(graded):
    import hashlib

    from labkit.grading.questions import student_answers
    for sid in ("alice", "bob"):
        rec = graded["table"]["submissions"][sid]
        text = student_answers(rec["path"], ["explain"], graded["lab"].stubs)["explain"]
        assert rec["questions"]["explain"]["answer_sha256"] == hashlib.sha256(text.encode()).hexdigest()
    assert graded["table"]["submissions"]["alice"]["questions"]["explain"]["answer_sha256"] != \
        graded["table"]["submissions"]["bob"]["questions"]["explain"]["answer_sha256"]


def test_force_after_a_merge_keeps_every_hand_grade(work, capsys):
    sheet = _fill(_sheet(work), {"alice": "2", "bob": "1.5"}, {"bob": "say why it is orthogonal"})
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet)]) == 0
    merged = json.loads(work["out"].read_text())
    capsys.readouterr()
    assert main(["grade", work["solution"], str(work["root"] / "submissions"), "--out", str(work["out"]),
                 "--force", "--no-sandbox", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "graded 3, skipped 0 unchanged; kept 2 hand grade(s) whose answers are unchanged" in err
    assert "dropped" not in err
    table = _table_agrees_with_its_csv(work)
    for sid in ("alice", "bob"):
        before, rec = merged["submissions"][sid], table["submissions"][sid]
        assert rec["questions"]["explain"] == before["questions"]["explain"]
        assert rec["score"] == before["score"] and rec["needs_manual"] == []
    assert table["submissions"]["bob"]["questions"]["explain"]["comment"] == "say why it is orthogonal"
    assert table["hand_grades"] == {"kept": 2, "dropped": []}
    # a sheet made now still shows the merged points
    again = {r["student"]: r for r in _rows(_sheet(work))}
    assert again["alice"]["points"] == "2" and again["bob"]["points"] == "1.5"


def test_a_changed_answer_drops_only_its_own_hand_grade_and_names_it(work, capsys):
    sheet = _fill(_sheet(work), {"alice": "2", "bob": "1.5"})
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet)]) == 0
    merged = json.loads(work["out"].read_text())
    subs = work["tmp"] / "submissions"
    shutil.copytree(work["root"] / "submissions", subs)
    # alice changes another answer (rot2d, rewritten the same way round); bob rewrites his reflection
    for sid, gid, text in (("alice", "rot2d", ANSWERS["rot2d"].replace("theta", "angle")),
                           ("bob", "explain", "Its columns are orthonormal, so R(-a) R(a) = I.")):
        nb = nbk.read_notebook(str(subs / f"{sid}.ipynb"))
        [cell] = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade_id") == gid]
        assert cell.source != text
        cell.source = text
        nbk.write_notebook(nb, str(subs / f"{sid}.ipynb"))
    capsys.readouterr()
    assert main(["grade", work["solution"], str(subs), "--out", str(work["out"]), "--no-sandbox", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "graded 2, skipped 1 unchanged; kept 1 hand grade(s) whose answers are unchanged; " \
           "dropped 1 hand grade(s)" in err
    assert "bob: the hand grade of 'explain' (1.5 of 2 points) was dropped: the answer changed since it was " \
           "graded" in err and "alice: the hand grade" not in err
    table = _table_agrees_with_its_csv(work)
    alice, bob = table["submissions"]["alice"], table["submissions"]["bob"]
    assert alice["questions"]["explain"] == merged["submissions"]["alice"]["questions"]["explain"]
    assert alice["score"] == _auto(alice) + 2 and alice["needs_manual"] == []
    assert _auto(alice) == _auto(merged["submissions"]["alice"])  # the rewritten rot2d still passes
    assert bob["questions"]["explain"]["status"] == "needs manual grading" and bob["needs_manual"] == ["explain"]
    assert bob["score"] == _auto(bob) == _auto(merged["submissions"]["bob"])
    assert any("'explain' (1.5 of 2 points) was dropped: the answer changed" in n for n in bob["notes"])
    assert table["hand_grades"]["kept"] == 1
    assert [(d["student"], d["grade_id"], d["points"]) for d in table["hand_grades"]["dropped"]] == \
        [("bob", "explain", 1.5)]
    # the new sheet asks for bob's new answer again and shows alice's kept points
    again = {r["student"]: r for r in _rows(_sheet(work))}
    assert again["bob"]["points"] == "" and "orthonormal" in again["bob"]["answer"]
    assert again["alice"]["points"] == "2"


def test_a_new_version_of_the_solution_keeps_the_hand_grades_of_the_answers_regraded(work, capsys):
    sheet = _fill(_sheet(work), {"alice": "2", "bob": "1.5"})
    assert main(["grade", "manual-merge", str(work["out"]), str(sheet)]) == 0
    merged = json.loads(work["out"].read_text())
    sol_dir = work["tmp"] / "solutions"
    shutil.copytree(os.path.dirname(work["solution"]), sol_dir)
    nb = nbk.read_notebook(str(sol_dir / "lab_demo.ipynb"))
    nb.cells[0].source += "\n\nA sentence added after the lab was handed out."
    nbk.write_notebook(nb, str(sol_dir / "lab_demo.ipynb"))
    capsys.readouterr()
    alice = str(work["root"] / "submissions" / "alice.ipynb")
    assert main(["grade", str(sol_dir / "lab_demo.ipynb"), alice, "--out", str(work["out"]), "--force",
                 "--no-sandbox", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "kept 1 hand grade(s)" in err and "bob: the hand grade of 'explain' (1.5 of 2 points) was dropped: " \
           "its row was dropped with the table of the earlier version" in err
    table = _table_agrees_with_its_csv(work)
    assert list(table["submissions"]) == ["alice"]
    assert table["submissions"]["alice"]["questions"]["explain"] == \
        merged["submissions"]["alice"]["questions"]["explain"]


def test_keep_hand_grades_drops_each_grade_it_cannot_vouch_for(graded):
    from labkit.grading.handgrades import keep_hand_grades
    base = graded["table"]["submissions"]["alice"]
    old = json.loads(json.dumps(base))
    old["questions"]["explain"].update(status="graded by hand", score=1.0, comment="ok")

    def regrade(change):
        new = json.loads(json.dumps(base))
        change(new)
        kept, dropped = keep_hand_grades(old, new)
        return kept, [d["why"] for d in dropped], new

    kept, why, new = regrade(lambda r: None)
    assert kept == ["explain"] and why == [] and new["score"] == _auto(base) + 1.0
    cases = {
        "stub": (lambda r: r["questions"]["explain"].update(status="unanswered"), "untouched stub"),
        "refused": (lambda r: r.update(status="refused"), "could not be graded this time (refused)"),
        "points": (lambda r: r["questions"]["explain"].update(max=3.0), "worth 3 points now, 2 before"),
        "gone": (lambda r: r["questions"].pop("explain"), "no longer a question"),
        "auto": (lambda r: r["questions"]["explain"].update(status="passed", score=2.0), "no longer graded by hand"),
    }
    for name, (change, words) in cases.items():
        kept, why, new = regrade(change)
        assert kept == [] and len(why) == 1 and words in why[0], (name, why)
        assert new["score"] == sum(e["score"] for e in new["questions"].values())
        assert any(words in n for n in new["notes"]), name
    del old["questions"]["explain"]["answer_sha256"]  # a table from before answers were hashed
    kept, why, _ = regrade(lambda r: None)
    assert kept == [] and "records no hash" in why[0]

# ------------------------------------------------------------------ feedback

def test_feedback_written_while_grading_keeps_working(graded):
    page = (graded["root"] / "feedback" / "bob.html").read_text(encoding="utf-8")
    assert "centroid-tests" in page and "Content-Security-Policy" in page  # titles need the lab (see below)


def test_feedback_with_the_lab_titles_rows_and_shows_the_reflection(graded, tmp_path):
    rec = graded["table"]["submissions"]["bob"]
    path = write_feedback(rec, str(tmp_path), "lab_demo", lab=graded["lab"])
    page = open(path, encoding="utf-8").read()
    assert "Q1 (2 points) · 2-D rotation" in page and "Q2 (1 point) · centroid" in page
    assert html.escape(BOB_TEXT) in page and "your answer" in page
    assert "centroid of points.csv" in page and "np.loadtxt" not in page
    plain = feedback_html(rec, "lab_demo")  # no lab: grade_ids, as before
    assert "wrap-hidden" in plain and "Q3" not in plain


# ------------------------------------------------------------------ export

def _merged(work):
    sheet = _fill(_sheet(work), {"alice": "2", "bob": "1"})
    man.merge_sheet(str(work["out"]), str(sheet))
    return json.loads(work["out"].read_text())


def _parse(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def test_canvas_export(work, capsys):
    table = _merged(work)
    out = work["tmp"] / "canvas.csv"
    assert main(["grade", "export", str(work["out"]), "--format", "canvas", "--out", str(out)]) == 0
    rows = _parse(out)
    assert rows[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "lab_demo"]
    assert rows[1] == ["Points Possible", "", "", "", "", "8"]
    body = {r[3]: r for r in rows[2:]}
    assert sorted(body) == ["alice", "bob", "carol"]
    for sid, r in body.items():
        assert r[0] == sid and float(r[5]) == table["submissions"][sid]["score"]
    assert float(body["alice"][5]) == 8


def test_canvas_export_with_a_roster(work, tmp_path, capsys):
    table = _merged(work)
    roster = tmp_path / "roster.csv"
    roster.write_text("Student,Name,Email,Login,SIS_ID,Canvas ID,Section\n"
                      "alice,\"Liddell, Alice\",alice@uni.edu,aliddell,1001,501,A\n"
                      "bob,=cmd|calc,bob@uni.edu,,1002,,B\n")
    out = tmp_path / "canvas.csv"
    assert main(["grade", "export", str(work["out"]), "--format", "canvas", "--out", str(out), "--roster",
                 str(roster), "--assignment", "Lab 1 (12345)"]) == 0
    assert "carol" in capsys.readouterr().err  # not in the roster
    rows = _parse(out)
    assert rows[0][-1] == "Lab 1 (12345)"
    body = {r[0]: r for r in rows[2:]}
    assert body["Liddell, Alice"][:5] == ["Liddell, Alice", "501", "1001", "aliddell", "A"]
    assert body["'=cmd|calc"][:5] == ["'=cmd|calc", "", "1002", "bob", "B"]  # id fills the empty login
    assert body["carol"][3] == "carol"
    assert sum(float(r[5]) for r in rows[2:]) == sum(r["score"] for r in table["submissions"].values())


def test_moodle_export(work, tmp_path):
    table = _merged(work)
    roster = tmp_path / "roster.csv"
    roster.write_text("student;first_name;last_name;email\nalice;Alice;Liddell;alice@uni.edu\n")
    out = tmp_path / "moodle.csv"
    info = gb.export_gradebook(str(work["out"]), "moodle", str(out), roster=str(roster))
    rows = _parse(out)
    assert rows[0] == ["First name", "Last name", "ID number", "Username", "Email address", "lab_demo"]
    body = {r[2]: r for r in rows[1:]}
    assert body["alice"] == ["Alice", "Liddell", "alice", "", "alice@uni.edu", "8"]
    assert {k: float(v[5]) for k, v in body.items()} == {s: r["score"] for s, r in table["submissions"].items()}
    assert info["students"] == 3
    out2 = tmp_path / "moodle2.csv"
    gb.export_gradebook(str(work["out"]), "moodle", str(out2), roster=str(roster), id_column="Email address")
    assert {r[4] for r in _parse(out2)[1:]} == {"alice@uni.edu", "bob", "carol"}


def test_export_leaves_out_ungraded_and_warns_about_pending(graded, tmp_path):
    table = json.loads(graded["out"].read_text())
    table["submissions"]["zed [zed/x.ipynb]"] = dict(table["submissions"]["carol"], status="refused", score=0.0,
                                                     student="zed [zed/x.ipynb]")
    text, warnings, n = gb.export_csv([table], "canvas")
    assert "zed" not in text and n == 3
    assert any("could not be graded" in w for w in warnings)
    assert any("grade by hand" in w and "alice" in w for w in warnings)
    text, _, n = gb.export_csv([table], "canvas", include_ungraded=True)
    assert "zed [zed/x.ipynb]" in text and n == 4
    with pytest.raises(GradingError, match="id-column"):
        gb.export_csv([table], "canvas", id_column="Email address")
    two, _, _ = gb.export_csv([table, dict(table, lab="lab_b")], "moodle")
    assert next(csv.reader(io.StringIO(two)))[-2:] == ["lab_demo", "lab_b"]


def test_export_options_are_refused_when_grading(graded, capsys):
    assert main(["grade", graded["solution"], str(graded["root"] / "submissions"), "--format", "canvas"]) == 2
    assert "labkit grade export" in capsys.readouterr().err


# ------------------------------------------------------------------ the page's script, in a real browser

def _browser():
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.skipif(_browser() is None, reason="no headless Chromium here")
def test_page_script_downloads_the_same_csv_as_the_sheet(work, tmp_path):
    page = _sheet(work, "html").read_text(encoding="utf-8")
    browser = [_browser(), "--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp_path / 'profile'}",
               "--dump-dom"]

    def dom(text, name):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        r = subprocess.run(browser + [path.as_uri()], capture_output=True, text=True, timeout=90)
        return r.stdout

    # the page's own script runs under its Content-Security-Policy
    assert "0 of 2 answers have points" in dom(page, "manual.html")
    # fill it in as a person would, then ask the script for the CSV it would download
    fill = ("<script>(function(){var r=document.querySelectorAll('tr.row');"
            "r[0].querySelector('input').value='2';r[1].querySelector('input').value='1.5';"
            "r[1].querySelector('textarea').value='=close, \"nearly\"\\nsay why';"
            "var p=document.createElement('pre');p.id='csvout';p.textContent=window.labkitSheetCSV();"
            "document.body.appendChild(p);}());</script>")
    test_page = re.sub(r'<meta http-equiv="Content-Security-Policy"[^>]*>', "", page).replace(
        "</body>", fill + "</body>")
    out = dom(test_page, "filled.html")
    got = html.unescape(re.search(r'<pre id="csvout">(.*?)</pre>', out, re.S).group(1))
    lab = Lab(work["solution"])
    sheet = man.build_sheet(lab, json.loads(work["out"].read_text()))
    rows = sheet["questions"][0]["rows"]
    rows[0].update(points=2.0)
    rows[1].update(points=1.5, comment="=close, \"nearly\"\nsay why")
    assert got == man.sheet_csv(sheet)
    # and that CSV merges
    path = tmp_path / "downloaded.csv"
    path.write_text(got, encoding="utf-8")
    info = man.merge_sheet(str(work["out"]), str(path))
    assert info["merged"] == 2
    table = json.loads(work["out"].read_text())
    assert table["submissions"]["bob"]["questions"]["explain"]["comment"] == "=close, \"nearly\"\nsay why"
