"""How long each lab takes a student: every tutorial and every solution, default settings.

    .venv/bin/python benchmarks/labs.py [--only 08,09] [--solutions-only | --tutorials-only]
    .venv/bin/python benchmarks/labs.py --install [--torch torch==2.13.0 --no-torch-index]

``--install`` measures README.md's student install instead: its download, the venv it leaves and
its time, against 1.5 GiB and 180 s (``benchmarks/student_install.py`` says how).

Copies the labs as a student gets them (``labkit labs`` into an empty temporary
folder; the instructor's solutions beside the exercises), then runs each
notebook top to bottom, one at a time, in its own fresh ``python3`` kernel
(nbclient), with every ``LABKIT_*`` and ``MPLBACKEND`` variable removed from
the environment: the settings a student has. Per notebook it prints the wall
time (kernel start included), its slowest cell and, for a solution, its
slowest *locked* cell (the lab's own cells and test cells: the ones
``labkit check`` runs under its 30 s per-cell limit), against the targets of
120 s a notebook and 10 s a locked cell, and says which notebooks miss them.
It also gives the size of each saved 3-D view (the output's HTML, its scene
and meshcat's viewer inlined, plus its PNG, as the notebook file holds them):
how many a notebook has, the largest and their total, against 1 MB a view
(issue 24). Exit status 1 when a notebook fails or misses a target.

The peer for "how long a lab takes" is the lab itself on this machine: the
table is the measurement; the targets come from issue 15 (two hours of
student work must not include tens of minutes of waiting, and ``check`` must
never come near its limit).
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

import student_install  # benchmarks/student_install.py, beside this script

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_TARGET_S = 120.0
VIEW_TARGET_MB = 1.0       # one saved 3-D output: HTML + PNG
LOCKED_TARGET_S = 10.0


def _locked(cell):
    m = cell.metadata.get("nbgrader", {})
    return bool(m.get("locked")) and cell.cell_type == "code"


def view_sizes(nb):
    """Bytes (HTML + PNG, as saved) of each 3-D output of an executed notebook, in cell order."""
    sizes = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            html = data.get("text/html", "")
            html = "".join(html) if isinstance(html, list) else html
            if 'class="labkit-viewer"' in html:
                sizes.append(len(html.encode("utf-8")) + len(data.get("image/png", "")))
    return sizes


def run_notebook(path):
    """Run ``path`` in its folder; returns (wall_s, [(cell index, seconds, locked)], error or None, notebook)."""
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=1200, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    cells, error = [], None
    t0 = time.monotonic()
    with client.setup_kernel():
        for i, cell in enumerate(nb.cells):
            if cell.cell_type != "code":
                continue
            t = time.monotonic()
            try:
                client.execute_cell(cell, i)
            except CellExecutionError as exc:
                error = f"cell {i}: {str(exc).strip().splitlines()[-1][:200]}"
                break
            finally:
                cells.append((i, time.monotonic() - t, _locked(cell)))
    return time.monotonic() - t0, cells, error, nb


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default="", help="comma-separated lab numbers, e.g. 08,09")
    ap.add_argument("--install", action="store_true",
                    help="measure README.md's student install instead (download, venv, time: student_install.py)")
    student_install.add_options(ap)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--solutions-only", action="store_true")
    g.add_argument("--tutorials-only", action="store_true")
    args = ap.parse_args(argv)
    if args.install:
        m = student_install.measure(args.torch, not args.no_torch_index)
        return student_install.report(m, args.torch, not args.no_torch_index)
    only = {s.strip().zfill(2) for s in args.only.split(",") if s.strip()}

    for k in [k for k in os.environ if k.startswith("LABKIT_") or k == "MPLBACKEND"]:
        del os.environ[k]  # kernels inherit this environment: a student's defaults
    work = Path(tempfile.mkdtemp(prefix="labkit-bench-labs-"))
    try:
        subprocess.run([sys.executable, "-m", "labkit", "labs", str(work)], check=True, capture_output=True)
        for sol in sorted((ROOT / "solutions").glob("lab*.ipynb")):
            shutil.copy(sol, work / "exercises" / f"{sol.stem}.solution.ipynb")
        todo = []
        if not args.solutions_only:
            todo += [("tutorial", p) for p in sorted((work / "notebooks").glob("*.ipynb"))]
        if not args.tutorials_only:
            todo += [("solution", p) for p in sorted((work / "exercises").glob("*.solution.ipynb"))]
        if only:
            todo = [(k, p) for k, p in todo if p.name.lstrip("lab")[:2] in only]
        print(f"labkit labs, default settings, one notebook at a time, {os.cpu_count()} cores; "
              f"targets: notebook <= {NOTEBOOK_TARGET_S:.0f} s, locked cell <= {LOCKED_TARGET_S:.0f} s, "
              f"3-D view (HTML + PNG) <= {VIEW_TARGET_MB:.0f} MB")
        head = (f"{'kind':<9} {'notebook':<36} {'wall s':>7} {'slowest cell':>15} {'slowest locked':>15} "
                f"{'3-D views: n, max, total MB':>28}  verdict")
        print(head)
        print("-" * len(head))
        missed = []
        for kind, path in todo:
            wall, cells, error, nb = run_notebook(path)
            views = view_sizes(nb)
            slow = max(cells, key=lambda c: c[1], default=(None, 0.0, False))
            locked = max((c for c in cells if c[2]), key=lambda c: c[1], default=None)
            name = path.name.replace(".solution", "")
            problems = []
            if error:
                problems.append(f"FAILED {error}")
            if wall > NOTEBOOK_TARGET_S:
                problems.append(f"over {NOTEBOOK_TARGET_S:.0f} s")
            if kind == "solution" and locked and locked[1] > LOCKED_TARGET_S:
                problems.append(f"locked cell {locked[0]} over {LOCKED_TARGET_S:.0f} s")
            if views and max(views) > VIEW_TARGET_MB * 1e6:
                problems.append(f"a 3-D view over {VIEW_TARGET_MB:.0f} MB")
            verdict = "; ".join(problems) or "ok"
            if problems:
                missed.append(f"{kind} {name}: {verdict}")
            lk = f"#{locked[0]} {locked[1]:6.1f}" if (kind == "solution" and locked) else "-"
            vw = f"{len(views)}, {max(views) / 1e6:.2f}, {sum(views) / 1e6:.2f}" if views else "-"
            print(f"{kind:<9} {name:<36} {wall:7.1f} {f'#{slow[0]} {slow[1]:6.1f}':>15} {lk:>15} {vw:>28}  {verdict}",
                  flush=True)
        print(f"\n{len(todo) - len(missed)} of {len(todo)} notebooks meet the targets")
        for m in missed:
            print("  missed:", m)
        return 1 if missed else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
