"""Run All on a fresh exercise reaches its last cell, and says which question each unwritten answer is.

``labkit assign`` makes each stub raise ``NotImplementedError('not answered yet: Q2 · The geometric IK')``
and tags every cell that may raise before the student answers with Jupyter's ``raises-exception``.
JupyterLab 4 sends such a cell with ``stop_on_error: false`` (its ``OutputArea.execute``), so the
kernel does not drop the cells queued behind it; nbclient with ``allow_errors=False`` stops at the
first error of an untagged cell and goes on past a tagged one. So nbclient run that way is the
student's Run All: it must reach the last cell of every committed exercise, every error on the way
must be an unwritten answer's (or a name one binds), and every figure of a cell that does not use an
answer is drawn because the cell ran without an error. The grader still scores an untouched exercise 0
(tests/test_courseware.py).
"""

import ast
import math
import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
from nbclient import NotebookClient  # noqa: E402

from labkit.cli import main  # noqa: E402
from labkit.grading import assign as asg  # noqa: E402
from labkit.grading import core  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXERCISES = sorted((ROOT / "exercises").glob("lab*.ipynb"))
TAG = "raises-exception"  # Jupyter's name, written out here rather than taken from labkit


def _label(heading):
    """What a student reads as the question's name, from a ``## `` heading: ``Q3 · The slip in eq 11``."""
    text = re.sub(r"\s*\([^()]*points?[^()]*\)", "", heading).strip()
    m = re.match(r"(?:Q\s*)?(\d+)\s*(?:[.:·]\s*|\s+)(.*)", text)
    return f"Q{m.group(1)} · {m.group(2).strip(' ·')}" if m else text


def _questions(nb):
    """For each cell, the label of the last level-2 heading above it (labkit's labs put questions at ##)."""
    out, last = [], None
    for cell in nb.cells:
        if cell.cell_type == "markdown" and not core.is_solution(cell):
            for line in cell.source.split("\n"):
                if line.startswith("## "):
                    last = _label(line[3:])
        out.append(last)
    return out


def _run(path):
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=180, kernel_name="python3", allow_errors=False,
                            resources={"metadata": {"path": str(path.parent)}})
    try:
        client.execute()
        return nb, None
    except Exception as exc:  # noqa: BLE001  reported by the test, with the cell that stopped the run
        return nb, exc


@pytest.fixture(scope="module")
def ran(monkeypatch_module):
    with ThreadPoolExecutor(2) as pool:  # two kernels: the CI runner's two cores
        return dict(zip(EXERCISES, pool.map(_run, EXERCISES)))


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    mp.setenv("MPLBACKEND", "Agg")
    yield mp
    mp.undo()


def test_there_are_exercises():
    assert len(EXERCISES) >= 12


@pytest.mark.parametrize("path", EXERCISES, ids=[p.stem for p in EXERCISES])
def test_run_all_reaches_the_last_cell_of_a_fresh_exercise(ran, path):
    nb, stopped = ran[path]
    assert stopped is None, f"Run All stopped in {path.name}: {str(stopped)[-1500:]}"
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.execution_count is not None for c in code), "a code cell was never run"
    questions = _questions(nb)
    answers = {core.grade_id(c): questions[i] for i, c in enumerate(nb.cells)
               if core.is_solution(c) and c.cell_type == "code"}
    bound = set()  # what the solution's top-level answers assign or define
    for cell in nbformat.read(ROOT / "solutions" / path.name, as_version=4).cells:
        if core.is_solution(cell) and cell.cell_type == "code":
            for stmt in ast.parse(cell.source).body:
                bound |= {n.id for n in ast.walk(stmt) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
                bound |= {stmt.name} if isinstance(stmt, (ast.FunctionDef, ast.ClassDef)) else set()
    said = set()
    for i, cell in enumerate(code):
        for out in cell.outputs:
            if out.output_type != "error":
                continue
            assert TAG in cell.metadata.get("tags", []), f"an untagged cell raised {out.ename}"
            if out.ename == "NotImplementedError":
                m = re.fullmatch(r"not answered yet: (.+)", out.evalue)
                assert m, f"a stub's error does not say which question it waits for: {out.evalue!r}"
                assert m.group(1) in answers.values(), (m.group(1), sorted(set(answers.values())))
                said.add(m.group(1))
            else:  # a test reading a variable that an unwritten top-level answer never bound
                assert out.ename == "NameError", f"{out.ename}: {out.evalue}"
                name = re.search(r"name '(\w+)' is not defined", out.evalue).group(1)
                assert name in bound, f"{name} is bound by no answer cell"
    # every question with a code answer says so somewhere on the way
    # every question named is one the lab asks; a test that catches the stub's error itself (lab08's Q7
    # checks its bootstrap inside a try) names none
    assert said and said <= set(answers.values()), said - set(answers.values())


@pytest.mark.parametrize("path", EXERCISES, ids=[p.stem for p in EXERCISES])
def test_only_cells_that_can_wait_on_an_answer_are_tagged(path):
    """A cell that uses no answer keeps Jupyter's stop-on-error: setup cells and demos stop Run All."""
    nb = nbformat.read(path, as_version=4)
    tagged = [i for i, c in enumerate(nb.cells) if TAG in c.metadata.get("tags", [])]
    for i, c in enumerate(nb.cells):
        if c.cell_type == "code" and (core.is_solution(c) or core.is_test(c)):
            assert i in tagged, f"cell {i} ({core.grade_id(c)}) is an answer or a test but is not tagged"
    first_answer = next(i for i, c in enumerate(nb.cells) if core.is_solution(c))
    assert not [i for i in tagged if i < first_answer], "a cell before the first answer is tagged"
    assert any(c.cell_type == "code" and i not in tagged for i, c in enumerate(nb.cells))


def _fixture_lab(tmp_path):
    cell = nbformat.v4.new_code_cell
    md = nbformat.v4.new_markdown_cell
    ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, "locked": False,  # noqa: E731
                                         "solution": False, "grade": False, **kw}}
    nb = nbformat.v4.new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"},
                                            "language_info": {"name": "python"}})
    nb.cells = [
        md("# Lab 90", metadata=ng("intro", locked=True)),
        cell("import math", metadata=ng("setup", locked=True)),
        md("## 1. Halving (2 points)\n\nWrite `half(x)`.", metadata=ng("q1", locked=True)),
        cell("def half(x):\n    ### BEGIN SOLUTION\n    return x / 2\n    ### END SOLUTION",
             metadata=ng("half", solution=True)),
        cell("assert half(4) == 2, 'half(4) should be 2'", metadata=ng("half-test", grade=True, points=2)),
        cell("h = half(10)", metadata=ng("uses-half", locked=True)),
        cell("print('h is', h)", metadata=ng("uses-h", locked=True)),
        cell("h = 3.0\nprint(math.sqrt(h))", metadata=ng("rebinds-h", locked=True)),
        cell("print('later', h)", metadata=ng("reads-new-h", locked=True)),
        md("## Q2 · A number (1 point)", metadata=ng("q2", locked=True)),
        cell("### BEGIN SOLUTION\nanswer = 42\n### END SOLUTION", metadata=ng("number", solution=True)),
        cell("assert answer == 42", metadata=ng("number-test", grade=True, points=1)),
        cell("print('the end')", metadata=ng("end", locked=True)),
    ]
    src = tmp_path / "solutions"
    src.mkdir()
    nbformat.write(nb, src / "lab90.ipynb")
    return src


def test_assign_tags_what_reads_an_answer_and_names_each_question(tmp_path):
    src = _fixture_lab(tmp_path)
    assert main(["assign", str(src), str(tmp_path / "ex")]) == 0
    ex = nbformat.read(tmp_path / "ex" / "lab90.ipynb", as_version=4)
    by = {core.grade_id(c): c for c in ex.cells}
    tagged = {g for g, c in by.items() if TAG in c.metadata.get("tags", [])}
    # answers and tests; a lab cell reading half, and the one reading the h it binds; not the cell that binds
    # h anew, nor the one after it, nor the setup
    assert tagged == {"half", "half-test", "uses-half", "uses-h", "number", "number-test"}
    assert by["half"].source.endswith("raise NotImplementedError('not answered yet: Q1 · Halving')")
    assert by["number"].source == "# YOUR CODE HERE\nraise NotImplementedError('not answered yet: Q2 · A number')"
    for c in ex.cells:  # nbgrader's checksums are of what the student gets
        if "checksum" in c.metadata.get("nbgrader", {}):
            assert c.metadata.nbgrader.checksum == asg.checksum(c)
    nb, stopped = _run(tmp_path / "ex" / "lab90.ipynb")
    assert stopped is None, stopped
    assert nb.cells[-1].outputs[0].text == "the end\n"
    assert nb.cells[7].outputs[0].text == f"{math.sqrt(3.0)}\n" and nb.cells[8].outputs[0].text == "later 3.0\n"
    # nbgrader's release: Run All stops at the first test
    assert main(["assign", "--as-nbgrader", str(src), str(tmp_path / "plain")]) == 0
    plain = nbformat.read(tmp_path / "plain" / "lab90.ipynb", as_version=4)
    assert not any(TAG in c.metadata.get("tags", []) for c in plain.cells)
    assert {core.grade_id(c): c for c in plain.cells}["half"].source.endswith("raise NotImplementedError()")
    nb, stopped = _run(tmp_path / "plain" / "lab90.ipynb")
    assert stopped is not None and "NotImplementedError" in str(stopped)
    assert nb.cells[-1].execution_count is None


def test_check_names_each_test_by_its_question(tmp_path, capsys):
    src = _fixture_lab(tmp_path)
    asg.assign(str(src), str(tmp_path / "ex"))
    assert main(["check", str(tmp_path / "ex" / "lab90.ipynb"), "--timeout", "20"]) == 1
    out = capsys.readouterr().out
    lines = out.splitlines()
    half = next(line for line in lines if "[half-test]" in line)
    assert half.startswith("Q1 · Halving  [half-test]") and "0 of 2" in half, out
    assert "not answered yet: Q1 · Halving" in half
    number = next(line for line in lines if "[number-test]" in line)
    assert number.startswith("Q2 · A number  [number-test]") and "0 of 1" in number, out
    assert "\x1b[" not in out  # not a terminal: no ANSI dimming
    # the lab's cells that used the unwritten answer are named by their question too
    assert "(uses-half, in Q1 · Halving) uses an answer of yours that is not written yet" in out, out
