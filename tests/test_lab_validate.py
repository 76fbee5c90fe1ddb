"""``labkit validate``'s rules on crafted notebooks, the committed labs against them, and
the labs' shared test helpers (:mod:`labkit.grading.testing`).

- each rule fails a small lab built here (cell ids, grade_ids, outputs, kernelspec, markers,
  points on ungraded cells, and a manually graded answer whose question is not in a read-only
  cell before it: ``assign`` blanks the answer cell, so a prompt inside it never reaches students);
- every committed solution passes, and each manually graded question's prompt is in the
  student's exercise;
- no committed notebook has a positional cell id (``lab05-code-08``, ``1dce58e9``), and a cell's
  id is its grade_id;
- ``expect_raises`` behaves as the copy the labs used to paste, with clearer messages.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")

from labkit.cli import main  # noqa: E402
from labkit.grading import assign as asg  # noqa: E402
from labkit.grading import core  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.testing import expect_raises  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("lab*.ipynb"))
EXERCISES = sorted((ROOT / "exercises").glob("lab*.ipynb"))
TUTORIALS = sorted((ROOT / "notebooks").glob("*.ipynb"))
POSITIONAL = re.compile(r"^(lab|t)\d\d-(md|code)-\d+$|^[0-9a-f]{8}$|^cell-\d+$")
KERNELSPEC = {"name": "python3", "display_name": "Python 3", "language": "python"}
PROMPT_RULE = "the prompt of manually graded answer explain must be in a read-only cell before it"


def _ids(paths):
    return [f"{p.parent.name}/{p.name}" for p in paths]


# ----------------------------------------------------------------------- a crafted lab

def _meta(gid, grade=False, solution=False, locked=False, points=None):
    m = {"schema_version": 3, "grade": grade, "solution": solution, "locked": locked, "grade_id": gid,
         "task": False}
    if points is not None:
        m["points"] = points
    return {"nbgrader": m}


def _md(cid, source, **nb):
    return {"cell_type": "markdown", "id": cid, "metadata": _meta(cid, **nb) if nb else {}, "source": source}


def _code(cid, source, **nb):
    return {"cell_type": "code", "id": cid, "metadata": _meta(cid, **nb) if nb else {}, "source": source,
            "outputs": [], "execution_count": None}


ANSWER = "Because the rotation matrix is orthogonal: its inverse is its transpose."
PROMPT = "## Q2 (graded by hand)\n\nWhy is `rot2d(-a)` the inverse of `rot2d(a)`?"


def lab():
    """A small valid lab as a JSON dict: one autograded question, one manually graded."""
    return {"nbformat": 4, "nbformat_minor": 5, "metadata": {"kernelspec": dict(KERNELSPEC)}, "cells": [
        _md("demo-intro", "# Demo lab", locked=True),
        _code("demo-setup", "import numpy as np", locked=True),
        _md("demo-q1-rot2d", "## Q1\n\nWrite `rot2d(theta)`.", locked=True),
        _code("rot2d", "def rot2d(theta):\n    ### BEGIN SOLUTION\n    c, s = np.cos(theta), np.sin(theta)\n"
                       "    return np.array([[c, -s], [s, c]])\n    ### END SOLUTION", solution=True),
        _code("rot2d-tests", "assert rot2d(0).shape == (2, 2)\n### BEGIN HIDDEN TESTS\n"
                             "assert np.allclose(rot2d(0.3) @ rot2d(-0.3), np.eye(2))\n### END HIDDEN TESTS",
              grade=True, locked=True, points=2),
        _md("demo-q2-explain", PROMPT, locked=True),
        _md("explain", "### BEGIN SOLUTION\n" + ANSWER + "\n### END SOLUTION", grade=True, solution=True,
            points=2),
    ]}


def _cell(raw, cid):
    return next(c for c in raw["cells"] if c["id"] == cid)


def _index(raw, cid):
    return next(i for i, c in enumerate(raw["cells"]) if c["id"] == cid)


def _problems(tmp_path, raw, exercise=False):
    """Validate ``raw`` as a file (what ``labkit validate`` does): the JSON is written as it is."""
    path = tmp_path / "lab.ipynb"
    path.write_text(json.dumps(raw, indent=1), encoding="utf-8")
    return nbk.validate_paths([str(path)], exercise=exercise)


def _messages(problems):
    return "\n".join(str(p) for p in problems)


def _shown(index):
    """The number JupyterLab shows for the cell at 0-based ``index`` (its first cell is 1)."""
    return index + 1


def test_crafted_lab_is_valid_and_its_exercise_too(tmp_path):
    raw = lab()
    assert _problems(tmp_path, raw) == []
    nb = nbk.read_notebook(tmp_path / "lab.ipynb")
    ex = asg.make_exercise(nb)
    assert nbk.validate_notebook(ex, exercise=True) == []
    by_id = {c.id: c for c in ex.cells}
    assert by_id["explain"].source == asg.TEXT_STUB and by_id["demo-q2-explain"].source == PROMPT


def _prompt_inside_answer(raw):           # lab 04 before the fix: the question above the region
    del raw["cells"][_index(raw, "demo-q2-explain")]
    _cell(raw, "explain")["source"] = PROMPT + "\n\n### BEGIN SOLUTION\n" + ANSWER + "\n### END SOLUTION"


def _prompt_in_blanked_answer(raw):       # labs 05-07 before the fix: no region, the cell is replaced whole
    del raw["cells"][_index(raw, "demo-q2-explain")]
    _cell(raw, "explain")["source"] = PROMPT + "\n\n*Model answer:* " + ANSWER


def _text_outside_region_only(raw):       # a prompt cell exists, but the answer cell holds more question
    _cell(raw, "explain")["source"] = "Explain in two sentences.\n### BEGIN SOLUTION\n" + ANSWER + "\n### END SOLUTION"


def _after_another_answer(raw):
    i = _index(raw, "explain")
    raw["cells"].insert(i, _md("explain-more", "### BEGIN SOLUTION\nmore\n### END SOLUTION", solution=True))


def _after_empty_markdown(raw):
    raw["cells"].insert(_index(raw, "explain"), _md("spacer", "  \n"))


def _first_cell(raw):
    raw["cells"] = [_cell(raw, "explain")] + [c for c in raw["cells"] if c["id"] not in ("explain", "demo-q2-explain")]


def _heading_only_prompt(raw):            # the title of the question, without the question
    _cell(raw, "demo-q2-explain")["source"] = "## Q2 (graded by hand)\n\n### Why?\n"


@pytest.mark.parametrize("edit, detail", [
    (_prompt_inside_answer, (r"cell BEFORE before it is a code cell, not markdown; the answer cell holds text "
                             r"outside its solution region \('Why is `rot2d\(-a\)` the inverse")),
    (_prompt_in_blanked_answer, r"cell BEFORE before it is a code cell, not markdown$"),
    (_text_outside_region_only, r": the answer cell holds text outside its solution region \('Explain in two"),
    (_after_another_answer, r"cell BEFORE before it is an answer or test cell \(explain-more\), not read-only"),
    (_after_empty_markdown, r"cell BEFORE before it is empty"),
    (_first_cell, r"it is the first cell"),
    (_heading_only_prompt, r"cell BEFORE before it holds only a heading \('## Q2 \(graded by hand\)'\), not the question$"),
], ids=["prompt-inside-answer", "prompt-in-blanked-answer", "text-outside-region", "after-an-answer",
        "after-empty-markdown", "first-cell", "heading-only-prompt"])
def test_manual_answer_needs_its_prompt_in_a_read_only_cell_before_it(tmp_path, edit, detail):
    raw = lab()
    edit(raw)
    problems = _problems(tmp_path, raw)
    hits = [p for p in problems if PROMPT_RULE in p.message]
    assert len(hits) == 1, _messages(problems)
    assert hits[0].cell == _index(raw, "explain") and hits[0].grade_id == "explain"
    assert "(assign blanks the answer cell): " in hits[0].message
    before = _shown(_index(raw, "explain") - 1)        # the cell before the answer, numbered as JupyterLab does
    assert re.search(detail.replace("BEFORE", str(before)), hits[0].message), hits[0].message


@pytest.mark.parametrize("prompt_cell", [
    {"cell_type": "markdown", "id": "plain", "metadata": {}, "source": PROMPT},          # no nbgrader metadata
    _md("locked", PROMPT, locked=True),                                                   # read-only
    _md("unlocked", PROMPT, locked=False),                                                # nbgrader, not an answer
], ids=["plain", "locked", "nbgrader-unlocked"])
def test_a_prompt_cell_may_be_plain_or_read_only_and_headings_may_stay_in_the_answer(tmp_path, prompt_cell):
    raw = lab()
    raw["cells"][_index(raw, "demo-q2-explain")] = prompt_cell
    _cell(raw, "explain")["source"] = "### Your answer\n\n### BEGIN SOLUTION\n" + ANSWER + "\n### END SOLUTION\n"
    assert _problems(tmp_path, raw) == []


def test_a_manual_code_answer_keeps_its_scaffolding_but_needs_a_prompt(tmp_path):
    raw = lab()
    raw["cells"][_index(raw, "explain")] = _code(
        "explain", "def plot_it():\n    ### BEGIN SOLUTION\n    pass\n    ### END SOLUTION",
        grade=True, solution=True, points=2)
    assert _problems(tmp_path, raw) == []
    del raw["cells"][_index(raw, "demo-q2-explain")]
    assert PROMPT_RULE in _messages(_problems(tmp_path, raw))


def test_exercise_mode_checks_the_prompt_cell_too(tmp_path):
    raw = lab()
    _prompt_in_blanked_answer(raw)
    ex = asg.exercise_cell  # the student's version of each cell, as assign writes it
    raw["cells"] = [json.loads(json.dumps(ex(nbformat.from_dict(c)))) for c in raw["cells"]]
    problems = _problems(tmp_path, raw, exercise=True)
    assert any(PROMPT_RULE in p.message for p in problems), _messages(problems)


def test_a_prompt_with_a_heading_and_its_question_passes(tmp_path):
    raw = lab()
    _cell(raw, "demo-q2-explain")["source"] = "## Q2 (graded by hand)\n\n### Why?\n\nSay why `rot2d(-a)` undoes it."
    assert _problems(tmp_path, raw) == []
    _cell(raw, "demo-q2-explain")["source"] = "#hashtag-looking text is a question, not a heading"
    assert _problems(tmp_path, raw) == []


# ------------------------------------------------------------------- a test cell that lost its metadata

LOST = "assert np.allclose(rot2d(np.pi) @ [1, 0], [-1, 0]), 'rot2d(pi) turns x around'"


def _warnings(tmp_path, raw):
    found = []
    problems = _problems(tmp_path, raw)
    path = tmp_path / "lab.ipynb"
    assert _messages(nbk.validate_paths([str(path)], warnings_list=found)) == _messages(problems)
    return problems, found


@pytest.mark.parametrize("where", ["right-after-the-answer", "after-the-answers-tests"])
def test_a_test_cell_without_nbgrader_metadata_is_warned_about(tmp_path, capsys, where):
    raw = lab()
    at = _index(raw, "rot2d") + (1 if where == "right-after-the-answer" else 2)
    raw["cells"].insert(at, _code("lost", "%matplotlib inline\n" + LOST))   # metadata lost in JupyterLab
    problems, found = _warnings(tmp_path, raw)
    assert problems == [] and len(found) == 1, _messages(found)
    assert found[0].cell == at and "after answer cell 'rot2d' has no nbgrader metadata" in found[0].message
    assert "check mark" in found[0].message
    # nothing grades it: the lab's questions do not include it
    from labkit.grading.lab import Lab
    questions = [(q.grade_id, q.cell) for q in Lab(tmp_path / "lab.ipynb").questions]
    assert all(cell != at for _, cell in questions) and len(questions) == 2
    # labkit validate prints it as a warning and passes
    assert main(["validate", str(tmp_path / "lab.ipynb")]) == 0
    out = capsys.readouterr()
    assert f"labkit validate: warning: {tmp_path / 'lab.ipynb'}: cell {_shown(at)}: a code cell with an assert" \
        in out.err
    assert out.out.strip() == "ok (1 warning(s))"
    # and gives it the metadata of a test: no warning
    raw["cells"][at] = _code("lost", LOST, grade=True, locked=True, points=1)
    assert _warnings(tmp_path, raw) == ([], [])


@pytest.mark.parametrize("source, after", [
    ("print('assert is only a word here')  # assert x", "rot2d"),        # the word, no statement
    ("x = 1\nif x:\n    y = 2", "rot2d"),                              # no assert at all
    (LOST, "demo-q1-rot2d"),                                             # after a read-only prompt: not a test
    ("%time assert rot2d(0).shape == (2, 2)", "rot2d"),                  # a magic's argument, not Python code
    ("def f(:\n    assert True", "rot2d"),                              # does not parse: not a test either
], ids=["word-only", "no-assert", "after-markdown", "magic-argument", "syntax-error"])
def test_no_warning_where_no_test_was_meant(tmp_path, source, after):
    raw = lab()
    raw["cells"].insert(_index(raw, after) + 1, _code("plain", source))
    problems, found = _warnings(tmp_path, raw)
    assert problems == [] and found == [], _messages(problems + found)


def _dup_cell_id(raw):
    _cell(raw, "demo-q1-rot2d")["id"] = "demo-setup"


def _bad_cell_id(raw):
    _cell(raw, "demo-setup")["id"] = "set up!"


def _dup_grade_id(raw):
    _cell(raw, "demo-q1-rot2d")["metadata"]["nbgrader"]["grade_id"] = "demo-setup"


def _outputs(raw):
    _cell(raw, "rot2d-tests")["outputs"] = [{"output_type": "stream", "name": "stdout", "text": "hi"}]


def _exec_count(raw):
    _cell(raw, "rot2d-tests")["execution_count"] = 3


def _no_kernelspec(raw):
    del raw["metadata"]["kernelspec"]


def _unclosed(raw):
    c = _cell(raw, "rot2d")
    c["source"] = c["source"].replace("### END SOLUTION", "")


def _nested(raw):
    c = _cell(raw, "rot2d")
    c["source"] = c["source"].replace("    c, s", "    ### BEGIN SOLUTION\n    c, s")


def _stray_end(raw):
    _cell(raw, "rot2d-tests")["source"] += "\n### END HIDDEN TESTS"


def _points_on_answer(raw):
    _cell(raw, "rot2d")["metadata"]["nbgrader"]["points"] = 1


def _points_on_read_only(raw):
    _cell(raw, "demo-setup")["metadata"]["nbgrader"]["points"] = 0


@pytest.mark.parametrize("edit, target, pattern", [
    (_dup_cell_id, "demo-q1-rot2d", r"duplicate cell id 'demo-setup' \(also cell FIRST\)"),
    (_bad_cell_id, "demo-setup", r"cell id 'set up!' must be 1-64 letters, digits, '-' or '_'"),
    (_dup_grade_id, "demo-q1-rot2d", r"duplicate grade_id \(also cell FIRST\)"),
    (_outputs, "rot2d-tests", r"has committed outputs"),
    (_exec_count, "rot2d-tests", r"has an execution count"),
    (_no_kernelspec, None, r"no kernelspec in the notebook metadata"),
    (_unclosed, "rot2d", r"'BEGIN SOLUTION' on line 2 is never closed by 'END SOLUTION'"),
    (_nested, "rot2d", r"'BEGIN SOLUTION' on line 3 is nested inside the region opened on line 2"),
    (_stray_end, "rot2d-tests", r"'END HIDDEN TESTS' on line 5 has no matching 'BEGIN HIDDEN TESTS'"),
    (_points_on_answer, "rot2d", r"'points' on a cell that is not graded \(nbgrader 'grade' is false\)"),
    (_points_on_read_only, "demo-setup", r"'points' on a cell that is not graded"),
], ids=lambda v: v.__name__.strip("_") if callable(v) else None)
def test_validate_catches_each_rule(tmp_path, edit, target, pattern):
    raw = lab()
    index = _index(raw, target) if target else None
    pattern = pattern.replace("FIRST", str(_shown(_index(raw, "demo-setup"))))   # the id's first holder
    edit(raw)
    problems = _problems(tmp_path, raw)
    hits = [p for p in problems if re.search(pattern, p.message)]
    assert hits, _messages(problems)
    assert hits[0].cell == index
    assert main(["validate", str(tmp_path / "lab.ipynb")]) == 1


def test_validate_numbers_cells_from_1_as_jupyterlab_shows_them(tmp_path, capsys):
    """The first cell is cell 1 in every message; ``Problem.cell`` stays the 0-based index."""
    raw = lab()
    first = raw["cells"][0]
    first["metadata"]["nbgrader"].update(grade=True)          # a graded cell without points: the notebook's first
    _dup_grade_id(raw)
    problems = _problems(tmp_path, raw)
    by_message = {p.message: p for p in problems}
    p = by_message["graded cell without 'points'"]
    assert p.cell == 0 and str(p).endswith(": cell 1 (demo-intro): graded cell without 'points'"), str(p)
    dup = next(p for p in problems if p.message.startswith("duplicate grade_id"))
    assert dup.cell == _index(raw, "demo-q1-rot2d") and dup.message == "duplicate grade_id (also cell 2)"
    assert str(dup).endswith(f": cell {_shown(dup.cell)} (demo-setup): duplicate grade_id (also cell 2)")
    assert main(["validate", str(tmp_path / "lab.ipynb")]) == 1
    err = capsys.readouterr().err
    assert ": cell 1 (demo-intro): graded cell without 'points'" in err and ": cell 0" not in err, err


def test_read_notebook_keeps_the_files_cell_ids(tmp_path):
    """nbformat renames a duplicate id at random; labkit keeps the file's, so validate can name it."""
    raw = lab()
    _dup_cell_id(raw)
    path = tmp_path / "lab.ipynb"
    path.write_text(json.dumps(raw), encoding="utf-8")
    assert [c.id for c in nbk.read_notebook(path).cells] == [c["id"] for c in raw["cells"]]


# ------------------------------------------------------------------- the committed labs

@pytest.mark.parametrize("path", SOLUTIONS, ids=_ids(SOLUTIONS))
def test_committed_solution_validates(path):
    found = []
    assert nbk.validate_paths([str(path)], warnings_list=found) == [] and found == []


@pytest.mark.parametrize("path", EXERCISES, ids=_ids(EXERCISES))
def test_committed_exercise_validates(path):
    found = []
    assert nbk.validate_paths([str(path)], exercise=True, warnings_list=found) == [] and found == []


def _manual_answers(nb):
    return [i for i, c in enumerate(nb.cells) if core.is_manual(c)]


@pytest.mark.parametrize("path", SOLUTIONS, ids=_ids(SOLUTIONS))
def test_every_manual_question_reaches_the_student(path):
    """The prompt of each manually graded answer is in the exercise (generated now, and committed),
    in the read-only cell before the blanked answer; the question is more than a heading."""
    sol = nbk.read_notebook(path)
    answers = _manual_answers(sol)
    assert answers, "a lab has a manually graded reflection"
    made = asg.make_exercise(sol, str(path))
    committed = nbk.read_notebook(ROOT / "exercises" / path.name)
    for i in answers:
        prompt = sol.cells[i - 1].source
        question = [line for line in prompt.split("\n") if line.strip() and not line.lstrip().startswith("#")]
        assert question, f"cell {i - 1} holds only a heading; the question itself must be there"
        for ex in (made, committed):
            assert ex.cells[i - 1].source == prompt
            assert ex.cells[i - 1].metadata.get("editable", True) is False or "nbgrader" not in ex.cells[i - 1].metadata
            assert ex.cells[i].source.strip() == asg.TEXT_STUB, "the answer cell is blanked for the student"
            assert any(line in ex.cells[i - 1].source for line in question)


def _committed():
    return SOLUTIONS + EXERCISES + TUTORIALS


@pytest.mark.parametrize("path", _committed(), ids=_ids(_committed()))
def test_no_positional_cell_ids_and_ids_equal_grade_ids(path):
    nb = nbformat.read(str(path), as_version=4)
    positional = [c.id for c in nb.cells if POSITIONAL.match(c.id)]
    assert not positional, f"positional cell ids (name them after what the cell holds): {positional}"
    ids = [c.id for c in nb.cells]
    assert len(ids) == len(set(ids))
    differ = [(c.id, core.grade_id(c)) for c in nb.cells if core.grade_id(c) not in (None, c.id)]
    assert not differ, f"cell id and grade_id differ: {differ}"


def test_the_labs_import_their_helpers_instead_of_pasting_them():
    for path in SOLUTIONS + TUTORIALS:
        nb = nbformat.read(str(path), as_version=4)
        text = "\n".join(c.source for c in nb.cells)
        assert "def expect_raises" not in text, path.name
        if "expect_raises(" in text:
            assert "from labkit.grading.testing import expect_raises" in nb.cells[1].source, path.name


# ------------------------------------------------------------ labkit.grading.testing

def _pasted_expect_raises(exc_type, fn, *args, **kwargs):
    """The copy the labs pasted before labkit.grading.testing (the reference behaviour)."""
    try:
        fn(*args, **kwargs)
    except exc_type as exc:
        return exc
    raise AssertionError(f"{getattr(fn, '__name__', fn)} should raise {exc_type.__name__} here")


class Boom(ValueError):
    pass


def boom(x=None, *, why="bad"):
    raise Boom(f"{why}: {x}")


def quiet(x=None):
    return x


class Arm:
    def move(self, x):
        return x


def test_expect_raises_returns_the_exception_like_the_pasted_copy():
    for impl in (expect_raises, _pasted_expect_raises):
        err = impl(ValueError, boom, 3, why="no")        # a subclass counts, as in ``except``
        assert isinstance(err, Boom) and str(err) == "no: 3"
    err = expect_raises((KeyError, Boom), boom)
    assert isinstance(err, Boom)


def test_expect_raises_fails_with_what_was_expected_and_what_happened():
    with pytest.raises(AssertionError, match=r"^quiet should raise ValueError here, but it returned 42$"):
        expect_raises(ValueError, quiet, 42)
    with pytest.raises(AssertionError, match=r"^quiet should raise ValueError here"):  # the pasted copy's words
        _pasted_expect_raises(ValueError, quiet, 42)
    with pytest.raises(AssertionError, match=r"should raise KeyError or IndexError here, but it returned None$"):
        expect_raises((KeyError, IndexError), quiet)
    with pytest.raises(AssertionError) as info:
        expect_raises(ValueError, quiet, "x\n" * 200)
    msg = str(info.value)
    assert "\n" not in msg and msg.endswith("...") and len(msg) < 160
    with pytest.raises(AssertionError, match=r"^Arm.move should raise TypeError here, but it returned 'fine'$"):
        expect_raises(TypeError, Arm().move, "fine")


def test_expect_raises_lets_other_errors_through_unchanged():
    for impl in (expect_raises, _pasted_expect_raises):
        with pytest.raises(Boom, match="bad: 1"):
            impl(KeyError, boom, 1)


def test_expect_raises_names_odd_callables_and_survives_a_broken_repr():
    import functools

    class Weird:
        def __repr__(self):
            raise RuntimeError("no repr")

    with pytest.raises(AssertionError, match=r"returned a Weird object$"):
        expect_raises(ValueError, lambda: Weird())
    with pytest.raises(AssertionError, match=r"^functools.partial\(<function quiet"):
        expect_raises(ValueError, functools.partial(quiet, 1))


def test_expect_raises_refuses_a_non_exception_type():
    with pytest.raises(TypeError, match="needs an exception class or a tuple of them, not 'ValueError'"):
        expect_raises("ValueError", quiet)
    with pytest.raises(TypeError, match="not \\(\\)"):
        expect_raises((), quiet)


def test_testing_module_is_light():
    code = ("import json, sys, labkit.grading.testing\n"
            "print(json.dumps([m for m in ('nbformat', 'nbclient', 'torch', 'matplotlib') if m in sys.modules]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == []
