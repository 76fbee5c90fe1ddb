"""The learning labs' tests can fail: a plausible wrong answer loses the points of its visible test.

(tests/test_notebooks.py already executes every notebook and checks the nbgrader format.)

- lab08: ``zero_centre`` that centres the images on their *own* mean instead of the training
  set's (a test-set leak that leaves the training images exactly centred);
- lab09: the radius rule with the centre of *all* embedded points (the labelled variant, not
  the paper's k-means on the known-good points).
"""

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
pytest.importorskip("torch")
from test_notebooks import assert_wrong_answer_fails  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

# lab file -> (answer grade_id, wrong body, test grade_id that must fail, failures that count, where it points)
MUTATIONS = {
    "lab08_cnn.ipynb": ("zero_centre", """
        # wrong: the mean of the images being centred, not of the training images (a test-set leak)
        images = np.asarray(images, dtype=np.float64)
        return images - images.mean(axis=0)
    """, "test_zero_centre", ("AssertionError",), "not the mean of `images`"),
    "lab09_autoencoder.ipynb": ("radius_rule", """
        # wrong: the centre and r_lim of every point, not of the known-good ones
        centre = E.mean(axis=0)
        r_lim = np.linalg.norm(E - centre, axis=1).mean()
        labels = (np.linalg.norm(E - centre, axis=1) > r_lim).astype(int)
        return labels, centre, float(r_lim)
    """, "test_radius_rule", ("AssertionError",), "the mean of the good points only"),
}


# lab 09's evaluation questions: plausible slips, each told which quantity is wrong
LAB09_SLIPS = {
    "reject quantile": ("validation_threshold", """
        # wrong: the reject quantile, not 1 - reject
        return float(np.quantile(np.asarray(val_scores, dtype=float), reject))
    """, "test_validation_threshold", ("AssertionError",), "you took the `reject` quantile"),
    "images resampled": ("part_bootstrap", """
        # wrong: every image its own draw, so a part's four rotations count as four tests
        rng = np.random.default_rng(seed)
        f1 = [L.precision_recall_f1(y_true[i], y_pred[i], 1)[2]
              for i in (rng.integers(len(y_true), size=len(y_true)) for _ in range(n_boot))]
        return tuple(float(x) for x in np.quantile(f1, [0.025, 0.975]))
    """, "test_part_bootstrap", ("AssertionError",), "draw parts (np.unique(groups))"),
    "good parts counted": ("recall_by_kind", """
        # wrong: the good images ('') kept as a kind of their own
        return {str(k): float(np.mean(y_pred[kinds == k] == 1)) for k in np.unique(kinds)}
    """, "test_recall_by_kind", ("AssertionError",), "recall is over the defective images only"),
}


@pytest.mark.parametrize("slip", sorted(LAB09_SLIPS))
def test_lab09_slips_are_told_what_is_wrong(slip):
    assert_wrong_answer_fails(ROOT / "solutions" / "lab09_autoencoder.ipynb", *LAB09_SLIPS[slip])


@pytest.fixture(autouse=True)
def _headless(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


@pytest.mark.parametrize("lab", sorted(MUTATIONS))
def test_a_wrong_answer_loses_points(lab):
    assert_wrong_answer_fails(ROOT / "solutions" / lab, *MUTATIONS[lab])


def test_every_assert_of_the_learning_labs_says_what_went_wrong():
    """Visible and hidden asserts carry a message (expected, got, where to look): no bare ``assert x``."""
    import ast

    for lab in MUTATIONS:
        nb = nbformat.read(ROOT / "solutions" / lab, as_version=4)
        for cell in nb.cells:
            meta = cell.metadata.get("nbgrader", {})
            if cell.cell_type != "code" or not (meta.get("grade") and not meta.get("solution")):
                continue
            src = "\n".join(line for line in cell.source.splitlines() if not line.startswith(("%", "!")))
            bare = [n.lineno for n in ast.walk(ast.parse(src)) if isinstance(n, ast.Assert) and n.msg is None]
            assert not bare, f"{lab} {meta['grade_id']}: assert without a message on line(s) {bare}"
