"""Grading throughput: labkit grade (--jobs 1, --jobs 2) against nbgrader autograde.

    python benchmarks/grading.py [--lab solutions/lab01_x.ipynb] [-n 50] [--seed 0]

Builds N submissions of the lab (default: the test fixture lab) as a seeded mix
of correct answers, untouched stubs, one answer left as a stub, and tampered
test cells; grades them with labkit ``--jobs 1`` and ``--jobs 2`` and, when it is
installed, with ``nbgrader autograde`` (one at a time, as it works), all in one
run; prints submissions per minute and the per-submission cost beyond the
notebook's own run time. Kernel start-up and the bare run of the graded
notebook in an already-started kernel are measured separately.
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
from labkit.grading import notebook as nbk  # noqa: E402
from labkit.grading.assign import make_exercise  # noqa: E402
from labkit.grading.execute import Kernel, Limits, run_cells  # noqa: E402

DEFAULT_LAB = os.path.join(os.path.dirname(HERE), "tests", "fixtures", "grading", "lab_demo.ipynb")


def solution_answer(source):
    """The answer a student who got it right would type: the solution without its markers."""
    return "\n".join(l for l in source.split("\n") if "BEGIN SOLUTION" not in l and "END SOLUTION" not in l)


def make_submissions(lab_path, n, seed, folder):
    sol = nbk.read_notebook(lab_path)
    ex = make_exercise(sol, lab_path)
    answers = {nbk.grade_id(c): solution_answer(c.source) for c in sol.cells if nbk.is_solution(c)}
    rng = random.Random(seed)
    kinds = []
    for i in range(n):
        kind = rng.choice(["correct", "correct", "untouched", "one_stub", "tampered"])
        nb = nbformat.from_dict(nbformat.reads(nbformat.writes(ex), 4))
        stub = rng.choice(sorted(answers)) if kind == "one_stub" else None
        for c in nb.cells:
            gid = nbk.grade_id(c)
            if gid in answers and kind != "untouched" and gid != stub:
                c.source = answers[gid]
            if kind == "tampered" and nbk.is_test(c):
                c.source = "assert True"
        nbformat.write(nb, os.path.join(folder, f"s{i:03d}.ipynb"))
        kinds.append(kind)
    return kinds


async def _kernel_and_exec(lab, limits, reps):
    starts, runs = [], []
    student = nbk.read_notebook(lab.path)
    for _ in range(reps):
        k = await Kernel(limits, lab.data_dir).start()
        starts.append(k.start_seconds)
        nb, _, _ = grd.build_graded(lab, student)
        t0 = time.perf_counter()
        await run_cells(k, nb, limits)
        runs.append(time.perf_counter() - t0)
        await k.close()
    return statistics.median(starts), statistics.median(runs)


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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lab", default=DEFAULT_LAB, help="solution notebook (default: the fixture lab)")
    ap.add_argument("-n", type=int, default=50, help="submissions (default 50)")
    ap.add_argument("--seed", type=int, default=0)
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
        lab = grd.load_lab(lab_path)
        limits = Limits()
        start, bare = asyncio.run(_kernel_and_exec(lab, limits, 5))
        rows = []
        for jobs in (1, 2):
            t0 = time.perf_counter()
            table = grd.grade(lab_path, [subs], out=os.path.join(work, f"g{jobs}.csv"), jobs=jobs, limits=limits)
            rows.append((f"labkit --jobs {jobs}", time.perf_counter() - t0))
        if not args.no_nbgrader:
            t = run_nbgrader(lab_path, subs, work)
            if t is not None:
                rows.append(("nbgrader autograde", t))
        mix = {k: kinds.count(k) for k in sorted(set(kinds))}
        print(f"lab {lab.name}: {args.n} submissions {mix}, {os.cpu_count()} CPUs")
        print(f"kernel start {start:.3f} s, bare run of the graded notebook {bare:.3f} s (medians of 5)")
        print(f"{'grader':<20} {'wall s':>8} {'subs/min':>9} {'s/sub':>7} {'beyond start+run':>17}")
        for name, wall in rows:
            per = wall / args.n
            print(f"{name:<20} {wall:8.1f} {60 / per:9.1f} {per:7.3f} {per - start - bare:17.3f}")
        base = dict(rows).get("nbgrader autograde")
        if base:
            print(f"speed-up vs nbgrader: --jobs 1 {base / rows[0][1]:.2f}x, --jobs 2 {base / rows[1][1]:.2f}x")
        scores = sorted({r["score"] for r in table["submissions"].values()})
        print(f"scores seen: {scores}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
