"""Lab 12 (teaching by showing and telling): a plausible wrong answer must lose points.
(Execution, committed-without-outputs and the nbgrader format of every notebook are checked by
tests/test_notebooks.py; exercises/ in sync by tests/test_courseware.py.)"""

from pathlib import Path

import pytest

pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("sklearn")
import nbformat  # noqa: E402
from test_notebooks import _read, assert_wrong_answer_fails  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
LAB = ROOT / "solutions" / "lab12_skills.ipynb"

# (answer grade_id, wrong body, test grade_id that must fail)
MUTATIONS = [
    ("extract", """
        # wrong: phrases taken in dictionary order, not longest first
        taken = []
        for n, ps in phrases.items():
            for ph in ps:
                for m in re.finditer(r"\\b" + r"\\s+".join(map(re.escape, ph.split())) + r"\\b", text, re.I):
                    if all(m.end() <= s or m.start() >= e for s, e, _ in taken):
                        taken.append((m.start(), m.end(), n))
        return [n for s, e, n in sorted(taken)]
    """, "test_extract"),
    ("lcs", """
        # wrong: the primitives both share, as a set intersection (order ignored)
        return len(set(a) & set(b))
    """, "test_lcs"),
    ("coverage", """
        # wrong: normalised by the group's length only (a short group inside a long recognition scores 100 %)
        return lcs(r, g) / len(g) if len(r) and len(g) else 0.0
    """, "test_coverage"),
    ("fuse_eq5", """
        # wrong: only looks for AG0 among the video candidates, never for VG0 among the audio ones
        VG0, AG0 = video[0], audio[0]
        if VG0.group == AG0.group:
            return VG0.group
        s = [AG0.coverage * v.coverage for v in video[1:] if v.group == AG0.group]
        return AG0.group if s else None
    """, "test_fuse_eq5"),
    ("teach_and_replay", """
        # wrong: trusts the video channel alone
        group = skills.match_groups(video_seq)[0].group
        cells.replay(group, robot)
        return group
    """, "test_teach_and_replay"),
]


@pytest.mark.parametrize("answer_id, body, test_id", MUTATIONS, ids=[m[2] for m in MUTATIONS])
def test_a_wrong_answer_loses_points(answer_id, body, test_id):
    assert_wrong_answer_fails(LAB, answer_id, body, test_id, failures=("AssertionError", "InputError"))


def test_the_visible_lcs_check_alone_catches_an_unordered_lcs(tmp_path):
    """The student sees this failure before submitting: the lab with its hidden tests cut out still fails."""
    nb = _read(LAB)
    for c in nb.cells:
        if "### BEGIN HIDDEN TESTS" in c.source:
            c.source = c.source[:c.source.index("### BEGIN HIDDEN TESTS")].rstrip("\n")
    visible = tmp_path / LAB.name
    nbformat.write(nb, str(visible))
    answer, body, test = next(m for m in MUTATIONS if m[0] == "lcs")
    assert_wrong_answer_fails(visible, answer, body, test)


def test_points_and_questions():
    nb = _read(LAB)
    meta = [c.metadata["nbgrader"] for c in nb.cells if "nbgrader" in c.metadata]
    total = sum(m.get("points", 0) for m in meta if m["grade"])
    assert total == 15, f"lab 12 is worth {total} points, expected 15 (13 autograded + 2 for the reflection)"
    text = "\n".join(c.source for c in nb.cells)
    for q in ("71.4", "similarity of 100 %", "without defining", "Table 2"):
        assert q in text, f"lab 12 no longer asks about {q!r} (the paper's slips are questions, ../shared/LABS.md)"
