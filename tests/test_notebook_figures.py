"""Figures reach the student: no notebook switches matplotlib to a backend that draws nothing in
Jupyter (``matplotlib.use("Agg")`` hid five figures, among them the plot lab 11's reflection asks
about). The tests run headless through the MPLBACKEND environment variable instead."""

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted((ROOT / "solutions").glob("*.ipynb")) \
    + sorted((ROOT / "exercises").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_no_notebook_forces_a_backend_that_hides_figures(path):
    cells = json.loads(path.read_text())["cells"]
    for i, cell in enumerate(cells):
        src = "".join(cell["source"])
        assert "matplotlib.use(" not in src and "plt.switch_backend(" not in src, f"cell {i} sets the backend"
