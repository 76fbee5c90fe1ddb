"""Grading throughput: labkit grade, sandboxed and not, checker on and off, --jobs 1 and 2, against nbgrader.

    .venv/bin/python benchmarks/grading.py [--lab solutions/lab01_x.ipynb] [-n 50] [--seed 0]
                                           [--repeat 2] [--no-nbgrader]

Builds N submissions of the lab (default: the test fixture lab, 50 submissions)
as a seeded mix of correct answers, untouched stubs, one answer left as a stub,
and tampered test cells, and grades the same submissions, all in one run, with

- labkit ``--jobs 1`` in the bubblewrap sandbox with the checker (the
  default: tests in a kernel of their own, :mod:`labkit.grading.checker`),
  sandboxed with ``--no-checker`` (tests in the student's kernel), and with
  ``--no-sandbox``, then the same three at ``--jobs 2``
  (:func:`labkit.grading.grade.grade` with ``sandbox=`` and ``checker=``);
- ``nbgrader autograde`` (one submission at a time, as it works), when it is
  installed next to this interpreter and ``--no-nbgrader`` is not given.

Every configuration runs ``--repeat`` times (default 2), the rounds
interleaved (each round runs every configuration once, in the order above) so
that a slow spell of the machine hits all of them alike; the table reports the
**best** (shortest) wall time of each configuration. Every labkit run writes
to a fresh output folder, and each nbgrader run to a fresh course, so no cache
ever skips a submission (the script checks that every run graded all N).

It prints, first, two separate measurements (medians of 5, the two kinds taking
turns after one discarded warm-up of each): kernel start-up, unsandboxed
(``Kernel(limits, data_dir).start()``) and sandboxed
(``Kernel(limits, data_dir, sandbox=find_sandbox()).start()``), and the bare run
of the graded notebook in an already-started kernel of each kind (no integrity
guard). Then one table, a row per configuration: best wall time, submissions
per minute and seconds per submission (both from the best wall time), what a
submission cost beyond kernel start + bare run of its kind (negative when the
kernel pool's start-ahead hides the start-up behind the previous submission),
the medians over the records of the per-submission ``timing`` that the grade
table keeps (``kernel_start``, ``cells``, ``total``; from the best run, labkit
rows only), and every run's wall time, so the spread is in sight. Below it:
the sandbox's cost in throughput at each ``--jobs`` (``1 - sandboxed /
unsandboxed`` submissions per minute, from the best runs; negative: the
sandbox was faster; target at most 15 %), the checker's cost the same way
(sandboxed, with and without it; target at most 25 %) and labkit sandboxed ``--jobs 2``
against nbgrader as a throughput ratio (target at least 3x), each with a line
saying whether its target was met; last, the scores seen and whether every
labkit run gave every student the same score. With the defaults it takes
about 7 minutes on a 2-core machine.

Without bubblewrap (or where it cannot create its namespaces) the sandboxed
rows say so, with the reason, and the script measures the rest.
"""

import argparse
import asyncio
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import nbformat  # noqa: E402

from labkit.grading import grade as grd  # noqa: E402
from labkit.grading import core  # noqa: E402
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.assign import make_exercise  # noqa: E402
from labkit.grading.execute import Kernel, Limits, run_cells  # noqa: E402
from labkit.grading.sandbox import SandboxUnavailable, find_sandbox  # noqa: E402

DEFAULT_LAB = os.path.join(os.path.dirname(HERE), "tests", "fixtures", "grading", "lab_demo.ipynb")


def solution_answer(source):
    """The answer a student who got it right would type: the solution without its markers."""
    return "\n".join(l for l in source.split("\n") if "BEGIN SOLUTION" not in l and "END SOLUTION" not in l)


def make_submissions(lab_path, n, seed, folder):
    sol = nbk.read_notebook(lab_path)
    ex = make_exercise(sol, lab_path)
    answers = {core.grade_id(c): solution_answer(c.source) for c in sol.cells if core.is_solution(c)}
    rng = random.Random(seed)
    kinds = []
    for i in range(n):
        kind = rng.choice(["correct", "correct", "untouched", "one_stub", "tampered"])
        nb = nbformat.from_dict(nbformat.reads(nbformat.writes(ex), 4))
        stub = rng.choice(sorted(answers)) if kind == "one_stub" else None
        for c in nb.cells:
            gid = core.grade_id(c)
            if gid in answers and kind != "untouched" and gid != stub:
                c.source = answers[gid]
            if kind == "tampered" and core.is_test(c):
                c.source = "assert True"
        nbformat.write(nb, os.path.join(folder, f"s{i:03d}.ipynb"))
        kinds.append(kind)
    return kinds


async def _kernel_and_exec(lab, limits, reps, sandboxes):
    """Kernel start-up and the bare run of the graded notebook in a started kernel, per kind.

    ``sandboxes`` maps a name to a Sandbox (or None: unsandboxed). The kinds take turns, after
    one discarded warm-up of each, so that both see the machine alike. Returns
    ``{name: (median start, median run)}``.
    """
    times = {name: ([], []) for name in sandboxes}
    student = nbk.read_notebook(lab.path)
    for rep in range(reps + 1):
        for name, sandbox in sandboxes.items():
            k = await Kernel(limits, lab.data_dir, sandbox=sandbox).start()
            try:
                nb, _, _ = grd.build_graded(lab, student)
                t0 = time.perf_counter()
                await run_cells(k, nb, limits)
                if rep:
                    times[name][0].append(k.start_seconds)
                    times[name][1].append(time.perf_counter() - t0)
            finally:
                await k.close()
    return {name: (statistics.median(st), statistics.median(run)) for name, (st, run) in times.items()}


def run_nbgrader(lab_path, subs, work):
    exe = os.path.join(os.path.dirname(sys.executable), "nbgrader")
    if not os.path.exists(exe):
        return None
    course = os.path.join(work, "course")
    name = os.path.splitext(os.path.basename(lab_path))[0]
    src = os.path.join(course, "source", "ps1")
    os.makedirs(src)
    shutil.copy(lab_path, src)
    with open(os.path.join(course, "nbgrader_config.py"), "w") as f:
        f.write(f"c = get_config()\nc.CourseDirectory.root = {course!r}\nc.CourseDirectory.course_id = 'bench'\n"
                f"c.CourseDirectory.db_url = 'sqlite:///{course}/gradebook.db'\n")
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    subprocess.run([exe, "generate_assignment", "ps1"], cwd=course, env=env, check=True, capture_output=True)
    for f in sorted(os.listdir(subs)):
        d = os.path.join(course, "submitted", os.path.splitext(f)[0], "ps1")
        os.makedirs(d)
        shutil.copy(os.path.join(subs, f), os.path.join(d, name + ".ipynb"))
    t0 = time.perf_counter()
    subprocess.run([exe, "autograde", "ps1", "--create"], cwd=course, env=env, check=True, capture_output=True)
    return time.perf_counter() - t0


CONFIGS = [  # (row name, jobs, sandbox, checker)
    ("labkit -j1 sandboxed", 1, True, True),
    ("labkit -j1 sandboxed no-checker", 1, True, False),
    ("labkit -j1 no-sandbox", 1, False, True),
    ("labkit -j2 sandboxed", 2, True, True),
    ("labkit -j2 sandboxed no-checker", 2, True, False),
    ("labkit -j2 no-sandbox", 2, False, True),
]
NBGRADER = "nbgrader autograde"
SANDBOX_COST_TARGET = 0.15  # at most 15 % fewer submissions per minute in the sandbox
NBGRADER_RATIO_TARGET = 3.0  # labkit sandboxed --jobs 2 at least 3x nbgrader's throughput
CHECKER_COST_TARGET = 0.25  # at most 25 % fewer submissions per minute with the tests in a checker kernel


def _median_timing(table, key):
    vals = [r["timing"][key] for r in table["submissions"].values() if r.get("timing")]
    return statistics.median(vals) if vals else float("nan")


def _met(ok):
    return "met" if ok else "NOT met"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lab", default=DEFAULT_LAB, help="solution notebook (default: the fixture lab)")
    ap.add_argument("-n", type=int, default=50, help="submissions (default 50)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=2, help="runs of each configuration; the best counts (default 2)")
    ap.add_argument("--no-nbgrader", action="store_true")
    args = ap.parse_args(argv)
    work = tempfile.mkdtemp(prefix="labkit-bench-")
    try:
        lab_dir = os.path.join(work, "lab")
        os.makedirs(lab_dir)
        src_dir = os.path.dirname(os.path.abspath(args.lab))
        for f in os.listdir(src_dir):  # the lab and its data files
            p = os.path.join(src_dir, f)
            if os.path.isfile(p) and (not f.endswith(".ipynb") or p == os.path.abspath(args.lab)):
                shutil.copy(p, lab_dir)
        lab_path = os.path.join(lab_dir, os.path.basename(args.lab))
        subs = os.path.join(work, "subs")
        os.makedirs(subs)
        kinds = make_submissions(lab_path, args.n, args.seed, subs)
        lab = grd.Lab(lab_path)
        limits = Limits()
        try:
            box = find_sandbox(hide=[lab_path, subs])
            no_box = None
        except SandboxUnavailable as exc:
            box, no_box = None, str(exc)
        kernel_kinds = {"plain": None} if box is None else {"plain": None, "sandboxed": box}
        medians = asyncio.run(_kernel_and_exec(lab, limits, 5, kernel_kinds))
        start, bare = medians["plain"]
        sb_start, sb_bare = medians.get("sandboxed", (None, None))
        nbgrader = not args.no_nbgrader and os.path.exists(os.path.join(os.path.dirname(sys.executable), "nbgrader"))

        walls = {name: [] for name, _, _, _ in CONFIGS}  # row -> wall seconds of each run
        walls[NBGRADER] = []
        tables, unavailable = {}, {}
        for rnd in range(max(1, args.repeat)):
            for name, jobs, sandbox, checker in CONFIGS:
                if sandbox and (no_box or name in unavailable):
                    unavailable.setdefault(name, no_box or unavailable.get(name))
                    continue
                out = os.path.join(work, "out", f"{name.replace(' ', '_')}-r{rnd}", "grades.csv")
                os.makedirs(os.path.dirname(out))
                t0 = time.perf_counter()
                try:
                    table = grd.grade(lab_path, [subs], out=out, jobs=jobs, limits=limits, sandbox=sandbox,
                                      checker=checker)
                except SandboxUnavailable as exc:
                    unavailable[name] = str(exc)
                    continue
                wall = time.perf_counter() - t0
                if table["run"] != {"graded": args.n, "skipped": 0}:
                    raise SystemExit(f"{name}: expected {args.n} graded and none skipped, got {table['run']}")
                if (box is not None and table["sandbox"] == box.name) != sandbox:
                    raise SystemExit(f"{name}: the grade table says sandbox {table['sandbox']!r}")
                walls[name].append(wall)
                if name not in tables or wall <= min(walls[name]):
                    tables[name] = table
            if nbgrader:
                t = run_nbgrader(lab_path, subs, os.path.join(work, f"nbgrader-r{rnd}"))
                if t is not None:
                    walls[NBGRADER].append(t)

        best = {name: min(w) for name, w in walls.items() if w}
        mix = {k: kinds.count(k) for k in sorted(set(kinds))}
        print(f"lab {lab.name}: {args.n} submissions {mix}, {os.cpu_count()} CPUs; "
              f"best of {max(1, args.repeat)} run(s) per configuration")
        print(f"sandbox: {box.name if box is not None else 'unavailable: ' + no_box}")
        print(f"kernel start: unsandboxed {start:.3f} s, "
              + (f"sandboxed {sb_start:.3f} s" if sb_start is not None else "sandboxed n/a")
              + " (medians of 5, taking turns)")
        print(f"bare run of the graded notebook: unsandboxed {bare:.3f} s, "
              + (f"sandboxed {sb_bare:.3f} s" if sb_bare is not None else "sandboxed n/a")
              + " (medians of 5, taking turns)")
        print()
        head = (f"{'grader':<32} {'wall s':>7} {'subs/min':>9} {'s/sub':>7} {'beyond start+run':>17}  "
                f"{'record medians: start':>21} {'cells':>6} {'total':>6}  runs (wall s)")
        print(head)
        print("-" * len(head))
        for name in [c[0] for c in CONFIGS] + [NBGRADER]:
            if name in unavailable:
                print(f"{name:<32} not measured: sandbox unavailable"
                      + ("" if unavailable[name] == no_box else f" ({unavailable[name]})"))
                continue
            if name not in best:
                if name == NBGRADER:
                    print(f"{name:<32} not measured ({'--no-nbgrader' if args.no_nbgrader else 'not installed'})")
                continue
            wall = best[name]
            per = wall / args.n
            sandboxed = " sandboxed" in name
            overhead = per - (sb_start + sb_bare if sandboxed else start + bare)
            line = f"{name:<32} {wall:7.1f} {60 / per:9.1f} {per:7.3f} {overhead:17.3f}"
            if name in tables:
                t = tables[name]
                line += (f"  {_median_timing(t, 'kernel_start'):21.3f} {_median_timing(t, 'cells'):6.3f} "
                         f"{_median_timing(t, 'total'):6.3f}")
            else:
                line += " " * 37
            line += "  " + " ".join(f"{w:.1f}" for w in walls[name])
            print(line)
        print()
        costs = (("sandbox", "no-sandbox", "", SANDBOX_COST_TARGET),
                 ("checker", "sandboxed no-checker", " (sandboxed)", CHECKER_COST_TARGET))
        for what, without, where, target in costs:
            for jobs in (1, 2):
                on, off = best.get(f"labkit -j{jobs} sandboxed"), best.get(f"labkit -j{jobs} {without}")
                if on and off:
                    cost = 1 - off / on  # 1 - (subs/min with it) / (subs/min without it), from the wall times
                    print(f"{what} cost at --jobs {jobs}{where}: {100 * cost:.1f} % throughput "
                          f"(target <= {100 * target:.0f} %: {_met(cost <= target)})")
                else:
                    print(f"{what} cost at --jobs {jobs}: not measured (sandbox unavailable)")
        sb2, nbg = best.get("labkit -j2 sandboxed"), best.get(NBGRADER)
        if sb2 and nbg:
            ratio = nbg / sb2
            print(f"labkit sandboxed --jobs 2 (checker on) vs nbgrader: {ratio:.2f}x throughput "
                  f"(target >= {NBGRADER_RATIO_TARGET:g}x: {_met(ratio >= NBGRADER_RATIO_TARGET)})")
        else:
            why = "sandbox unavailable" if not sb2 else "nbgrader not measured"
            print(f"labkit sandboxed --jobs 2 vs nbgrader: not measured ({why})")
        scores = {name: {sid: r["score"] for sid, r in t["submissions"].items()} for name, t in tables.items()}
        first = next(iter(scores.values()))
        same = all(s == first for s in scores.values())
        print(f"scores seen: {sorted(set(first.values()))}; every labkit run gave every student the same score: "
              f"{'yes' if same else 'NO'}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
