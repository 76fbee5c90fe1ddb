"""A lab as the grader reads it (:class:`Lab`), the notebook that runs for a submission, its score.

A submission is never run as the student left it. The notebook that runs is
built from the *solution* (:func:`build_graded`):

- the solution's cells, in the solution's order, with the solution's
  metadata;
- every answer cell (``solution=True``) takes its source from the student's
  cell with the same ``grade_id``; a missing one keeps the exercise stub (so
  its tests fail) and the reason is recorded; if the student duplicated it,
  the last copy that differs from the stub is used;
- every other cell, test cells with their hidden tests included, comes from
  the solution, whatever the student did to it (edited, deleted, moved,
  duplicated, metadata changed); cells the student added are dropped, so no
  code outside the answer cells runs.

nbgrader's ``OverwriteCells`` instead keeps the student's notebook and
overwrites the source of its locked cells; a deleted test cell is then not
graded at all unless ``add_missing_cells`` is on. Rebuilding from the solution
is simpler and leaves nothing to the student but the answers.

Scoring follows nbgrader's ``utils.determine_grade``:

- a test cell scores its points if it runs without an error; if its last
  output is an ``execute_result`` that reads as a number in ``[0, points]``
  that number is the (partial) score;
- answer cells with points (``grade`` and ``solution``) and task cells are
  graded by a person: 0 here, and listed as "needs manual grading" unless the
  answer is still the untouched stub (then 0 with no manual grading, as
  nbgrader does when the checksum is unchanged). Their entries record the
  hash of the answer (``answer_sha256``); a regrade keeps each hand grade
  whose answer is unchanged and names each one it drops
  (:mod:`labkit.grading.handgrades`).

One difference: nbgrader also gives 0 to a test cell that wrote to stderr
(a warning, say); labkit only looks at errors.
"""

import copy
import hashlib
import os
from dataclasses import dataclass

from labkit.errors import NotebookError
from labkit.grading import autotest
from labkit.grading import core
from labkit.grading import notebook as nbk
from labkit.grading.assign import exercise_cell, exercise_cells
from labkit.grading.core import BEGIN_HIDDEN, END_HIDDEN, region_texts
from labkit.grading.handgrades import answer_sha256
from labkit.grading.rules import check_lab
from labkit.grading.scopes import plan as checker_plan

__all__ = ["Question", "Lab", "build_graded", "score_notebook"]


@dataclass
class Question:
    """A graded cell of the lab: ``kind`` is ``"auto"`` (a test) or ``"manual"``."""

    grade_id: str
    kind: str
    points: float
    cell: int
    answer: str = None  # grade_id of the answer cell this test follows

    def as_dict(self):
        return {"grade_id": self.grade_id, "kind": self.kind, "points": self.points, "answer": self.answer}


class Lab:
    """A solution notebook, ready to grade against.

    Parameters
    ----------
    path : str or path-like
        The solution notebook (``solutions/labNN_topic.ipynb``); its folder
        holds the lab's data files, copied for every kernel.

    Attributes
    ----------
    name : str
        The file's stem.
    questions : list of Question
        One per graded cell, in notebook order.
    max_score, manual_max : float
        All the points, and those a person grades.
    stubs : dict of str to str
        The exercise source of each answer cell, by grade_id.
    sha256 : str
        Of the file.

    Raises
    ------
    NotebookError
        If the file cannot be read, or has a format problem (the message
        lists every one, as :func:`labkit.grading.rules.check_lab`; labkit's
        own authoring rules only warn), or the solution fails where an
        ``### AUTOTEST`` value is computed (such a lab runs its solution once
        here, :func:`labkit.grading.autotest.instantiate`).

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
    >>> from labkit.grading import Lab, write_notebook
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6", metadata=ng("double-test", grade=True, points=2)),
    ...     new_markdown_cell("Why is doubling linear?", metadata=ng("why-prompt", locked=True)),
    ...     new_markdown_cell("Because ...", metadata=ng("why", grade=True, solution=True, points=1))]
    >>> write_notebook(nb, "lab01.ipynb")
    >>> lab = Lab("lab01.ipynb")
    >>> lab.name, lab.max_score, lab.manual_max
    ('lab01', 3.0, 1.0)
    >>> [(q.grade_id, q.kind, q.points, q.answer) for q in lab.questions]
    [('double-test', 'auto', 2.0, 'double'), ('why', 'manual', 1.0, None)]
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        self.name = os.path.splitext(os.path.basename(self.path))[0]
        self.data_dir = os.path.dirname(os.path.abspath(self.path))
        try:
            with open(self.path, "rb") as f:
                self.sha256 = hashlib.sha256(f.read()).hexdigest()
        except OSError as exc:
            raise NotebookError(f"{self.path}: cannot read the solution: {exc.strerror}") from None
        self.nb = nbk.read_notebook(self.path)
        check_lab(self.nb, self.path, "grade")  # format problems stop here; authoring rules only warn
        # AUTOTEST directives become the checks assign wrote (hidden ones too), from a run of the solution
        self.autotests = None
        if autotest.needs_instantiating(self.nb):
            self.nb = autotest.instantiate(self.nb, self.path)
            self.autotests = hashlib.sha256("\0".join(c.source for c in self.nb.cells if core.is_test(c)).encode()
                                            ).hexdigest()
        self.stubs = {}   # answer grade_id -> exercise source
        self.bare_stubs = {}  # answer grade_id -> nbgrader's stub (its own release, labkit assign --as-nbgrader)
        self.exercise_sources = {}  # grade_id -> exercise source, every nbgrader cell
        self.questions = []
        answer = None
        student = exercise_cells(self.nb)  # as assign writes them (stubs naming their question)
        for i, cell in enumerate(self.nb.cells):
            gid = core.grade_id(cell)
            if not gid:
                continue
            self.exercise_sources[gid] = student[i].source
            if core.is_solution(cell):
                self.stubs[gid] = self.exercise_sources[gid]
                self.bare_stubs[gid] = exercise_cell(cell).source
                answer = gid
            if core.is_grade(cell) or core.is_task(cell):
                manual = core.is_solution(cell) or core.is_task(cell) or cell.cell_type != "code"
                self.questions.append(Question(gid, "manual" if manual else "auto", core.points(cell), i,
                                               None if core.is_solution(cell) else answer))
        self.max_score = sum(q.points for q in self.questions)
        self.manual_max = sum(q.points for q in self.questions if q.kind == "manual")
        # tests run in a checker kernel unless the lab asks for the old single-kernel mode
        self.checked = (self.nb.metadata.get("labkit", {}) or {}).get("checker", True) is not False
        self.plan = checker_plan(self.nb.cells, _kind) if self.checked else None
        self.hidden_lines = sorted({line.strip() for cell in self.nb.cells if core.is_test(cell)
                                    for text in region_texts(cell.source, BEGIN_HIDDEN, END_HIDDEN)
                                    for line in text.split("\n") if len(line.strip()) >= 6},
                                   key=len, reverse=True)

    def redact(self, text):
        """``text`` with every line of the hidden tests' source replaced by ``[hidden test]``.

        An answer can raise an error that quotes its caller (``inspect.stack()``,
        ``traceback.format_stack()``); the feedback and grade table show messages,
        never hidden-test code.
        """
        for line in self.hidden_lines:
            if line in text:
                text = text.replace(line, "[hidden test]")
        return text


def _kind(cell):
    """What a solution cell is to the checker: ``"answer"``, ``"test"`` or ``"lab"``."""
    if core.is_solution(cell):
        return "answer"
    if core.is_test(cell):
        # a test that hands live objects to an answer (a robot it then inspects) runs beside it
        return "student-test" if (cell.metadata.get("labkit", {}) or {}).get("checker") is False else "test"
    return "lab"


def build_graded(lab, student_nb):
    """The notebook to run for a submission, and notes on what was restored.

    The solution's cells in the solution's order; only the answer cells take
    the student's source (see the module docstring).

    Parameters
    ----------
    lab : Lab
        The solution.
    student_nb : nbformat.NotebookNode
        The submission (as :func:`labkit.grading.submissions.parse_submission` returns it).

    Returns
    -------
    nb : NotebookNode or None
        ``None`` if the submission has no grade_id in common with the lab.
    notes : list of str
        What was restored or chosen (deleted, changed or duplicated cells),
        one sentence each, for the grade table and the feedback.
    missing : set of str
        Answer cells absent from the submission.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> from labkit.grading import build_graded, Lab, make_exercise, write_notebook
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6\\n### BEGIN HIDDEN TESTS\\nassert double(-1) == -2\\n"
    ...                   "### END HIDDEN TESTS", metadata=ng("double-test", grade=True, points=2))]
    >>> write_notebook(nb, "lab01.ipynb")
    >>> lab = Lab("lab01.ipynb")
    >>> student = make_exercise(nb)
    >>> student.cells[0].source = "def double(x):\\n    return x + x"
    >>> del student.cells[1]                     # the student deleted the test cell
    >>> graded, notes, missing = build_graded(lab, student)
    >>> print(graded.cells[0].source)
    def double(x):
        return x + x
    >>> print(graded.cells[1].source)            # restored, hidden tests included
    assert double(3) == 6
    ### BEGIN HIDDEN TESTS
    assert double(-1) == -2
    ### END HIDDEN TESTS
    >>> notes, missing
    (["cell 'double-test' was deleted from the submission; it was restored"], set())
    """
    by_id = {}
    for cell in student_nb.cells:
        gid = core.grade_id(cell)
        if isinstance(gid, str):
            by_id.setdefault(gid, []).append(cell)
    if not set(by_id) & set(lab.exercise_sources):
        return None, [], set()
    nb = copy.deepcopy(lab.nb)
    notes, missing = [], set()
    for cell in nb.cells:
        gid = core.grade_id(cell)
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        if not gid:
            continue
        theirs = by_id.get(gid, [])
        if core.is_solution(cell):
            if not theirs:
                cell.source = lab.stubs[gid]
                missing.add(gid)
                notes.append(f"answer cell {gid!r} is missing from the submission; the empty stub was graded")
                continue
            answered = [c for c in theirs if c.source not in (lab.stubs[gid], lab.bare_stubs[gid])]
            cell.source = (answered or theirs)[-1].source
            if cell.source == lab.bare_stubs[gid]:  # untouched, from nbgrader's release of the lab
                cell.source = lab.stubs[gid]
            if len(theirs) > 1:
                notes.append(f"answer cell {gid!r} appears {len(theirs)} times; the last answered copy was graded")
        elif core.is_test(cell) or core.is_locked(cell):
            if not theirs:
                notes.append(f"cell {gid!r} was deleted from the submission; it was restored")
            elif any(c.source != lab.exercise_sources[gid] for c in theirs):
                notes.append(f"cell {gid!r} was changed in the submission; the original was used")
            elif len(theirs) > 1:
                notes.append(f"cell {gid!r} appears {len(theirs)} times; it was run once")
    return nb, notes, missing


def _partial(outputs, max_points):
    """nbgrader's ``get_partial_grade``: a numeric ``execute_result`` in [0, max] is the score."""
    for out in outputs:
        if out.get("output_type") == "execute_result":
            text = out.get("data", {}).get("text/plain", "")
            if isinstance(text, list):
                if len(text) != 1:
                    return max_points
                text = text[0]
            try:
                value = float(text)
            except (TypeError, ValueError):
                return max_points
            return min(value, max_points) if value >= 0 else max_points
    return max_points


def score_notebook(lab, nb, cell_results, missing=()):
    """Per-question scores of the notebook that ran.

    Parameters
    ----------
    lab : Lab
        The solution.
    nb : nbformat.NotebookNode
        The notebook that ran (from :func:`build_graded`).
    cell_results : dict
        ``{cell index: CellResult}``, as :func:`labkit.grading.runner.run_graded` returns.
    missing : collection of str, optional
        Answer cells absent from the submission (from :func:`build_graded`);
        their tests' messages say so.

    Returns
    -------
    scores : dict
        ``{grade_id: {"score": float, "max": float, "status": str, "message": str}}``,
        one entry per question of the lab; ``status`` is ``passed``, ``partial``, ``failed``,
        ``needs manual grading`` or ``unanswered``. A test scores its points if its cell ran
        without an error, or the number it displayed (nbgrader's partial credit); a manually
        graded answer scores 0 until a person grades it.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
    >>> from labkit.grading import build_graded, Lab, make_exercise, score_notebook, write_notebook
    >>> from labkit.grading.execute import CellResult
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [
    ...     new_code_cell("def double(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION",
    ...                   metadata=ng("double", solution=True)),
    ...     new_code_cell("assert double(3) == 6", metadata=ng("double-test", grade=True, points=2)),
    ...     new_markdown_cell("Why is doubling linear?", metadata=ng("why-prompt", locked=True)),
    ...     new_markdown_cell("Because ...", metadata=ng("why", grade=True, solution=True, points=1))]
    >>> write_notebook(nb, "lab01.ipynb")
    >>> lab = Lab("lab01.ipynb")
    >>> graded, notes, missing = build_graded(lab, make_exercise(nb))
    >>> ran = {0: CellResult(0, "error", ename="NotImplementedError"),
    ...        1: CellResult(1, "error", ename="NameError", evalue="name 'double' is not defined",
    ...                      message="NameError: name 'double' is not defined")}
    >>> for gid, entry in score_notebook(lab, graded, ran, missing).items():
    ...     print(gid, entry["score"], "of", entry["max"], entry["status"], "-", entry["message"])
    double-test 0.0 of 2.0 failed - NameError: name 'double' is not defined
    why 0.0 of 1.0 unanswered - the answer is still the stub
    >>> ran[1] = CellResult(1, "ok")
    >>> score_notebook(lab, graded, ran)["double-test"]["status"]
    'passed'
    """
    scores = {}
    answer_cells = {core.grade_id(c): i for i, c in enumerate(nb.cells) if core.is_solution(c)}
    for q in lab.questions:
        cell = nb.cells[q.cell]
        entry = {"score": 0.0, "max": q.points, "status": "failed", "message": ""}
        if q.kind == "manual":
            if q.grade_id in missing or (q.grade_id in lab.stubs and cell.source == lab.stubs[q.grade_id]):
                entry.update(status="unanswered", message="the answer is still the stub")
            else:
                entry.update(status="needs manual grading", message=f"graded by a person (up to {q.points:g} points)")
            entry["answer_sha256"] = answer_sha256(nb, q.grade_id)  # what a hand grade of it is tied to
        else:
            r = cell_results.get(q.cell)
            if r is not None and r.ok:
                got = _partial(r.outputs, q.points)
                entry.update(score=got, status="passed" if got == q.points else "partial")
            else:
                msg = r.message if r is not None else "not run"
                if r is not None and r.status == "error" and not r.evalue:
                    msg = {"AssertionError": "AssertionError (a check failed; it has no message)",
                           "NotImplementedError": "NotImplementedError (is the answer still the stub?)"}.get(
                        r.ename, r.ename)
                if q.answer in missing:
                    msg += f" (answer cell {q.answer!r} is missing from the submission)"
                elif q.answer in answer_cells:
                    a = cell_results.get(answer_cells[q.answer])
                    if a is not None and a.status in ("timeout", "dead", "output-limit"):
                        msg += f" (answer cell {q.answer!r}: {a.message})"
                entry["message"] = msg
        scores[q.grade_id] = entry
    return scores
