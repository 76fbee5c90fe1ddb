"""The vision labs' tests can fail: each paper slip, implemented as printed, loses the points.

(tests/test_notebooks.py already executes every notebook and checks the nbgrader format.)

- lab05: eq 4 without the minus in front of s_c y_im (image rows run down, the table's y up);
- lab06: eq 5's Delta added to the command instead of subtracted;
- lab07: eqs 4.2-4.3 with the printed sign, (N1 - (n_min + n_max)) / 2.
"""

import textwrap
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
from nbclient import NotebookClient  # noqa: E402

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


def _replace_solution(src, body):
    lines = src.split("\n")
    b = next(i for i, line in enumerate(lines) if "### BEGIN SOLUTION" in line)
    e = next(i for i, line in enumerate(lines) if "### END SOLUTION" in line)
    indent = lines[b][: len(lines[b]) - len(lines[b].lstrip())]
    new = textwrap.indent(textwrap.dedent(body).strip("\n"), indent).split("\n")
    return "\n".join(lines[:b] + new + lines[e + 1:])


@pytest.fixture(autouse=True)
def _headless(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


@pytest.mark.parametrize("lab", sorted(MUTATIONS))
def test_the_paper_slip_loses_points(lab):
    path = ROOT / "solutions" / lab
    answer_id, body, test_id = MUTATIONS[lab]
    nb = nbformat.read(path, as_version=4)
    gid = [c.metadata.get("nbgrader", {}).get("grade_id") for c in nb.cells]
    a, t = gid.index(answer_id), gid.index(test_id)
    nb.cells[a].source = _replace_solution(nb.cells[a].source, body)
    nb.cells = nb.cells[: t + 1]
    NotebookClient(nb, timeout=120, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    errs = lambda c: [o for o in c.get("outputs", []) if o.get("output_type") == "error"]  # noqa: E731
    assert not [i for i in range(a + 1) if errs(nb.cells[i])], "the mutation broke a cell before the test"
    e = errs(nb.cells[t])
    assert e and e[0]["ename"] == "AssertionError", f"{test_id} did not fail on the slip"


def test_labs_carry_10_to_20_points_and_cite_the_papers():
    for lab in MUTATIONS:
        nb = nbformat.read(ROOT / "solutions" / lab, as_version=4)
        pts = sum(c.metadata["nbgrader"].get("points", 0) for c in nb.cells
                  if c.metadata.get("nbgrader", {}).get("grade"))
        assert 10 <= pts <= 20
        text = " ".join(c.source for c in nb.cells)
        assert "seed 00" in text and "Objectives" in text
