"""The vision labs' tests can fail, and say why: each paper slip, implemented as printed, loses the
points with a message that points at the slip.

(tests/test_notebooks.py already executes every notebook and checks the nbgrader format.)

- lab05: eq 4 without the minus in front of s_c y_im (image rows run down, the table's y up);
- lab06: eq 5's Delta added to the command instead of subtracted;
- lab07: eqs 4.2-4.3 with the printed sign, (N1 - (n_min + n_max)) / 2.

Static checks on the six notebooks of labs 05-07 (tutorials and solutions): every ``assert`` carries
a message, every image shown has pixel axes, and the 3-D views show what the labs promise (lab 06:
the SCARA's pick-and-place under the camera; lab 07: the Panda cell's cameras, the localised parts and
the Panda moving). The saved outputs themselves (figure labels, an animated view) are read by
tests/test_student_path.py.
"""

import ast
import re
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
from test_notebooks import _errors, _execute, _read, _replace_solution  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = ["05_camera_calibration.ipynb", "06_detection_servoing.ipynb", "07_localisation.ipynb"]
LABS = ["lab05_calibration.ipynb", "lab06_detection.ipynb", "lab07_localisation.ipynb"]
NOTEBOOKS = [ROOT / "notebooks" / n for n in TUTORIALS] + [ROOT / "solutions" / n for n in LABS]

# lab -> (answer grade_id, wrong body, test grade_id that must fail, words its message must contain)
MUTATIONS = {
    "lab05_calibration.ipynb": ("px2xy", """
        # wrong: no sign flip for the image rows
        return np.stack([sc * uv[..., 0] - v_x, sc * uv[..., 1] + v_y + t_y], axis=-1)
    """, "test_px2xy", "image rows run down"),
    "lab06_detection.ipynb": ("corrected_angles", """
        # wrong: eq 5's Delta phi' added to the command
        dphi = -(np.asarray(model.ikine_geometric(np.asarray(target, float))) - np.asarray(model.ikine_geometric(np.asarray(observed, float))))
        return np.asarray(phi_cmd, float) + dphi
    """, "test_corrected_angles", "added to or subtracted"),
    "lab07_localisation.ipynb": ("fov_offset", """
        # wrong: eqs 4.2-4.3 as printed
        t = np.tan(theta / N)
        return np.array([d * (frame[0] - (b[0] + b[1])) / 2 * t, d * (frame[1] - (b[2] + b[3])) / 2 * t])
    """, "test_fov_offset", "printed eqs 4.2-4.3"),
}


@pytest.fixture(autouse=True)
def _headless(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


def _failure(path, answer_id, body, test_id):
    """Run the lab up to ``test_id`` with ``answer_id``'s solution replaced by ``body``; the test cell's error."""
    nb = _read(path)
    gid = [c.metadata.get("nbgrader", {}).get("grade_id") for c in nb.cells]
    a, t = gid.index(answer_id), gid.index(test_id)
    assert a < t, f"{answer_id} (cell {a}) must come before its test {test_id} (cell {t})"
    nb.cells[a].source = _replace_solution(nb.cells[a].source, body)
    nb.cells = nb.cells[: t + 1]
    _execute(nb, path, allow_errors=True)
    before = [i for i in range(t) if _errors(nb.cells[i])]
    assert not before, f"cells {before} failed before {test_id}: the mutation itself is broken"
    errs = _errors(nb.cells[t])
    assert errs, f"{test_id} passed although {answer_id} was replaced by the paper's slip"
    return errs[0]


@pytest.mark.parametrize("lab", sorted(MUTATIONS))
def test_the_paper_slip_loses_points_and_the_message_names_it(lab):
    answer_id, body, test_id, words = MUTATIONS[lab]
    err = _failure(ROOT / "solutions" / lab, answer_id, body, test_id)
    assert err["ename"] == "AssertionError", f"{test_id} failed with {err['ename']}, not a failed check"
    assert words in err["evalue"], \
        f"{test_id} failed with the message {err['evalue']!r}; a student needs it to mention {words!r}"


def test_labs_carry_10_to_20_points_and_cite_the_papers():
    for lab in LABS:
        nb = nbformat.read(ROOT / "solutions" / lab, as_version=4)
        pts = sum(c.metadata["nbgrader"].get("points", 0) for c in nb.cells
                  if c.metadata.get("nbgrader", {}).get("grade"))
        assert 10 <= pts <= 20, f"{lab} is worth {pts} points; a lab carries 10-20"
        text = " ".join(c.source for c in nb.cells)
        assert re.search(r"\[(DesktopArm|PandaHandover|ParallelScara)\]", text), f"{lab} cites no paper by its key"
        assert "Objectives" in text, f"{lab} states no learning objectives"


def _code_cells(path):
    for i, cell in enumerate(nbformat.read(path, as_version=4).cells):
        if cell.cell_type == "code":
            yield i, cell.source


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_every_assert_says_what_was_expected(path):
    bare = []
    for i, src in _code_cells(path):
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, ast.Assert) and node.msg is None:
                bare.append(f"cell {i} line {node.lineno}: {ast.get_source_segment(src, node)[:70]}")
    assert not bare, f"{path.name}: asserts without a message (expected, got, where to look):\n" + "\n".join(bare)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_every_image_has_pixel_axes(path):
    unlabelled = [i for i, src in _code_cells(path)
                  if "imshow(" in src and not ("u (pixels)" in src and "v (pixels)" in src)]
    assert not unlabelled, f"{path.name}: cells {unlabelled} show an image without 'u (pixels)' / 'v (pixels)' axes"
    hidden = [i for i, src in _code_cells(path) if re.search(r"axis\(\s*['\"]off['\"]\s*\)", src)]
    assert not hidden, f"{path.name}: cells {hidden} switch the axes off; a student reads pixel positions from them"


# notebook -> what its 3-D view must draw (calls on the Viewer, in the cell that ends with the view)
VIEWS = {
    "notebooks/06_detection_servoing.ipynb": ("table(", "image=", "camera_frustum(", "target(", "animate("),
    "solutions/lab06_detection.ipynb": ("table(", "image=", "camera_frustum(", "target(", "animate("),
    "notebooks/07_localisation.ipynb": ("camera_frustum(", "side_camera", "target(", "animate(robot"),
    "solutions/lab07_localisation.ipynb": ("camera_frustum(", "side_camera", "target(", "animate(robot"),
}


@pytest.mark.parametrize("name", sorted(VIEWS))
def test_the_lab_shows_its_robot_at_work_in_3d(name):
    cells = [src for _, src in _code_cells(ROOT / name) if "Viewer(" in src]
    assert cells, f"{name} has no 3-D view (labkit.viz.Viewer)"
    missing = [w for w in VIEWS[name] if not any(w in src for src in cells)]
    assert not missing, f"{name}: the 3-D view lacks {missing}"
    assert any(src.rstrip().endswith("\nview") for src in cells), f"{name}: no cell ends with the view to display it"
    if name.startswith("solutions/"):
        nb = nbformat.read(ROOT / name, as_version=4)
        for cell in nb.cells:
            if "Viewer(" in cell.source:
                m = cell.metadata.get("nbgrader", {})
                assert m.get("locked") and not m.get("grade") and not m.get("solution"), \
                    f"{name}: the 3-D demo must be a locked, ungraded cell; its nbgrader metadata is {m}"
                assert "try:" in cell.source, \
                    f"{name}: the 3-D demo calls the student's answer; it must survive an answer not written yet"
