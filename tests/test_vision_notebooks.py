"""The vision labs' tests can fail: each paper slip, implemented as printed, loses the points.

(tests/test_notebooks.py already executes every notebook and checks the nbgrader format.)

- lab05: eq 4 without the minus in front of s_c y_im (image rows run down, the table's y up);
- lab06: eq 5's Delta added to the command instead of subtracted;
- lab07: eqs 4.2-4.3 with the printed sign, (N1 - (n_min + n_max)) / 2.
"""

import re
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
from test_notebooks import assert_wrong_answer_fails  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

MUTATIONS = {
    "lab05_calibration.ipynb": ("px2xy", """
        # wrong: no sign flip for the image rows
        return np.stack([sc * uv[..., 0] - v_x, sc * uv[..., 1] + v_y + t_y], axis=-1)
    """, "test_px2xy"),
    "lab06_detection.ipynb": ("corrected_angles", """
        # wrong: eq 5's Delta phi' added to the command
        dphi = -(np.asarray(model.ikine(np.asarray(target, float))) - np.asarray(model.ikine(np.asarray(observed, float))))
        return np.asarray(phi_cmd, float) + dphi
    """, "test_corrected_angles"),
    "lab07_localisation.ipynb": ("fov_offset", """
        # wrong: eqs 4.2-4.3 as printed
        t = np.tan(theta / N)
        return np.array([d * (frame[0] - (b[0] + b[1])) / 2 * t, d * (frame[1] - (b[2] + b[3])) / 2 * t])
    """, "test_fov_offset"),
}


@pytest.fixture(autouse=True)
def _headless(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


@pytest.mark.parametrize("lab", sorted(MUTATIONS))
def test_the_paper_slip_loses_points(lab):
    assert_wrong_answer_fails(ROOT / "solutions" / lab, *MUTATIONS[lab])


def test_labs_carry_10_to_20_points_and_cite_the_papers():
    for lab in MUTATIONS:
        nb = nbformat.read(ROOT / "solutions" / lab, as_version=4)
        pts = sum(c.metadata["nbgrader"].get("points", 0) for c in nb.cells
                  if c.metadata.get("nbgrader", {}).get("grade"))
        assert 10 <= pts <= 20
        text = " ".join(c.source for c in nb.cells)
        assert re.search(r"\[(DesktopArm|PandaHandover|ParallelScara)\]", text) and "Objectives" in text
