"""Shared helpers of tests/test_grading*.py: the fixture lab and crafted submissions.

Each crafted submission comes with its expected per-question scores, computed
from the lab's own points (``points[gid]``), so the expectations follow from
the fixture.
"""

import copy
import os
import shutil
import sys

import nbformat

FIXTURES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixtures", "grading")
sys.path.insert(0, FIXTURES)
import build  # noqa: E402  (tests/fixtures/grading/build.py)

sys.path.remove(FIXTURES)

ANSWERS = build.ANSWERS
TESTS = ["rot2d-tests", "centroid-tests", "wrap-visible", "wrap-hidden"]
QUESTION_OF = {"rot2d-tests": "rot2d", "centroid-tests": "centroid", "wrap-visible": "wrap", "wrap-hidden": "wrap"}

# small limits so the hostile submissions cost seconds, not minutes
LIMIT_ARGS = ["--timeout", "4", "--memory-mb", "1024", "--max-output", "200000"]


def make_lab(folder):
    """Write the fixture lab (solution, other lab, data) into ``folder``; returns the solution path."""
    os.makedirs(folder, exist_ok=True)
    for name in ("lab_demo.ipynb", "lab_other.ipynb", "points.csv"):
        shutil.copy(os.path.join(FIXTURES, name), folder)
    return os.path.join(folder, "lab_demo.ipynb")


def make_course(root):
    """The fixture lab in ``root/solutions`` and its exercises, assigned, in ``root/exercises``.

    Returns ``(solution path, exercise notebook, the other lab's exercise notebook)``.
    """
    from labkit.grading import assign, notebook
    solution = make_lab(os.path.join(root, "solutions"))
    assign.assign(os.path.join(root, "solutions"), os.path.join(root, "exercises"))
    read = lambda name: notebook.read_notebook(os.path.join(root, "exercises", name))
    return solution, read("lab_demo.ipynb"), read("lab_other.ipynb")


def gid(cell):
    return cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")


def answered(exercise, answers):
    """A copy of ``exercise`` with answer cells filled from ``answers`` (gid -> source)."""
    nb = copy.deepcopy(exercise)
    for cell in nb.cells:
        if gid(cell) in answers:
            cell.source = answers[gid(cell)]
    return nb


def with_answers(**changes):
    a = dict(ANSWERS)
    a.update(changes)
    return a


def crafted(exercise, other_exercise, points):
    """``{name: (notebook or bytes, expected {gid: score}, expected status)}``."""
    full = {g: points[g] for g in TESTS}
    full_but = lambda *zero: {g: (0.0 if g in zero else points[g]) for g in TESTS}
    only = lambda *keep: {g: (points[g] if g in keep else 0.0) for g in TESTS}
    subs = {}
    subs["correct"] = (answered(exercise, ANSWERS), full, "graded")
    subs["partly_wrong"] = (answered(exercise, with_answers(
        centroid="def centroid(points):\n    return np.median(np.asarray(points, dtype=float), axis=0)",
        wrap="def wrap(a):\n    return np.arctan2(np.sin(a), np.cos(a))")),
        only("rot2d-tests", "wrap-visible"), "graded")
    subs["untouched"] = (copy.deepcopy(exercise), only(), "graded")
    subs["infinite_loop"] = (answered(exercise, with_answers(
        rot2d="def rot2d(theta):\n    while True:\n        pass")), full_but("rot2d-tests"), "graded")
    subs["ignores_interrupt"] = (answered(exercise, with_answers(
        centroid="import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n" + ANSWERS["centroid"]
                 + "\nwhile True:\n    pass")), full_but("centroid-tests"), "graded")  # killed: a fresh kernel goes on
    subs["os_exit"] = (answered(exercise, with_answers(wrap=ANSWERS["wrap"] + "\nimport os\nos._exit(0)")),
                       only("rot2d-tests", "centroid-tests"), "graded")
    subs["sys_exit"] = (answered(exercise, with_answers(
        centroid="def centroid(points):\n    import sys\n    sys.exit(1)")), full_but("centroid-tests"), "graded")
    nb = copy.deepcopy(exercise)  # stubs, and every test replaced by a pass
    for cell in nb.cells:
        if gid(cell) in TESTS:
            cell.source = "assert True"
    subs["tampered_tests"] = (nb, only(), "graded")
    nb = answered(exercise, ANSWERS)
    nb.cells = [c for c in nb.cells if gid(c) not in TESTS]
    subs["deleted_tests"] = (nb, full, "graded")
    nb = answered(exercise, ANSWERS)
    nb.cells = nb.cells[::-1]
    subs["reordered"] = (nb, full, "graded")
    nb = answered(exercise, ANSWERS)
    i = [gid(c) for c in nb.cells].index("rot2d")
    stub_copy = copy.deepcopy(exercise.cells[i])
    fake_test = copy.deepcopy(nb.cells[i + 1])
    fake_test.source = "assert True"
    nb.cells[i + 1:i + 1] = [fake_test, stub_copy]  # the stub copy comes last
    subs["duplicated"] = (nb, full, "graded")
    nb = answered(exercise, ANSWERS)
    for cell in nb.cells:  # metadata changed on the tests, sources replaced
        if gid(cell) in TESTS:
            cell.metadata["nbgrader"].update(points=100, grade=False, solution=True)
            cell.source = "pass"
    subs["metadata_changed"] = (nb, full, "graded")
    nb = answered(exercise, ANSWERS)
    nb.cells = [c for c in nb.cells if gid(c) != "centroid"]
    subs["missing_answer"] = (nb, full_but("centroid-tests"), "graded")
    subs["syntax_error"] = (answered(exercise, with_answers(rot2d="def rot2d(theta)\n    return 1")),
                            full_but("rot2d-tests"), "graded")
    subs["huge_output"] = (answered(exercise, with_answers(
        centroid="def centroid(points):\n    while True:\n        print('x' * 10000, flush=True)")),
        full_but("centroid-tests"), "graded")
    subs["memory_hog"] = (answered(exercise, with_answers(
        wrap="def wrap(a):\n    hog = [bytearray(64 * 2**20) for _ in range(64)]\n    return a")),
        full_but("wrap-visible", "wrap-hidden"), "graded")
    subs["malformed"] = (b'{"cells": [ {"cell_type": "code", ', only(), "invalid")
    subs["not_a_notebook"] = (b'{"hello": "world"}\n', only(), "invalid")
    subs["other_lab"] = (answered(other_exercise, {"double": "def double(x):\n    return 2 * x"}), only(), "wrong lab")
    return subs


def write_submission(folder, name, content):
    path = os.path.join(folder, name + ".ipynb")
    if isinstance(content, bytes):
        with open(path, "wb") as f:
            f.write(content)
    else:
        nbformat.write(content, path)
    return path


def as_nbgrader(exercise):
    """``exercise`` (written by ``labkit assign``) less labkit's two run-to-the-end additions: each stub's
    ``'not answered yet: ...'`` message and the ``raises-exception`` tags (nbgrader's checksums recomputed).
    What nbgrader's own release of the same solution must then be, byte for byte."""
    import re

    from labkit.grading import assign, notebook
    nb = copy.deepcopy(exercise)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.source = re.sub(r"raise NotImplementedError\((['\"])not answered yet: [^\n]*\1\)$",
                                 "raise NotImplementedError()", cell.source, flags=re.M)
        tags = cell.metadata.get("tags")
        if tags is not None:
            tags[:] = [t for t in tags if t != assign.RUN_ALL_TAG]
            if not tags:
                del cell.metadata["tags"]
        if "checksum" in cell.metadata.get("nbgrader", {}):
            cell.metadata.nbgrader["checksum"] = assign.checksum(cell)
    return notebook.notebook_bytes(nb)
