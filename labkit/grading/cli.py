"""``labkit validate | assign | labs | grade | check``: the grading commands.

Registered by :mod:`labkit.cli` through :func:`add_parser`. Heavy imports
(nbformat, nbclient) happen inside the commands, so ``labkit --help`` stays
fast and works without the ``grading`` extra.
"""

import functools
import os
import sys
import warnings

from labkit.errors import AuthoringWarning, GradingError
from labkit.grading import results as res
from labkit.grading.gradebook import CANVAS_COLUMNS, ID_COLUMNS, MOODLE_COLUMNS, export_gradebook
from labkit.grading.handgrades import describe_drop
from labkit.grading.labs import copy_labs
from labkit.grading.manual import merge_sheet, write_sheet
from labkit.grading.results import parse_shard

__all__ = ["add_parser"]


def _need_extra():
    try:
        # lazy: the grading extra (nbclient, nbformat), whose absence this reports
        import nbclient  # noqa: F401
        import nbformat  # noqa: F401
    except ImportError as exc:
        raise GradingError(f"this command needs the grading extra ({exc.name} is missing): "
                           "pip install 'labkit-robotics[grading]'") from None


def _limits(args):
    # lazy: labkit.grading.execute imports nbclient (grading extra)
    from labkit.grading.execute import Limits
    return Limits(cell_timeout=args.timeout, notebook_timeout=args.notebook_timeout,
                  memory_mb=args.memory_mb, output_bytes=args.max_output)


def _say_warnings(command):
    """Print the :class:`~labkit.errors.AuthoringWarning` s that ``command`` raises as its own warnings, once each."""
    def wrap(func):
        @functools.wraps(func)
        def run(args):
            seen, show = set(), warnings.showwarning

            def say(message, category, *rest, **kw):
                if not issubclass(category, AuthoringWarning):
                    return show(message, category, *rest, **kw)
                if str(message) not in seen:
                    seen.add(str(message))
                    print(f"{command}: warning: {message}", file=sys.stderr)

            with warnings.catch_warnings():
                warnings.simplefilter("always", AuthoringWarning)
                warnings.showwarning = say
                return func(args)
        return run
    return wrap


def cmd_validate(args):
    """``labkit validate``: check a lab notebook's format and print what is wrong; returns the exit status."""
    _need_extra()
    from labkit.grading.notebook import validate_paths  # lazy: labkit.grading.notebook imports nbformat (grading extra)
    found = []  # warnings: printed, but the notebooks still pass
    problems = validate_paths(args.paths, exercise=args.exercise, warnings_list=found)
    for w in found:
        print(f"labkit validate: warning: {w}", file=sys.stderr)
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"{len(problems)} problem(s)" + (f", {len(found)} warning(s)" if found else ""), file=sys.stderr)
        return 1
    print("ok" + (f" ({len(found)} warning(s))" if found else ""))
    return 0


@_say_warnings("labkit assign")
def cmd_assign(args):
    """``labkit assign``: write the exercises from the solutions (or ``--check`` that they are up to date)."""
    _need_extra()
    # lazy: labkit.grading.assign imports nbformat (grading extra)
    from labkit.grading.assign import assign, check_assign
    if args.check:
        drift = check_assign(args.solutions, args.exercises, run_all=not args.as_nbgrader)
        for line in drift:
            print(line, file=sys.stderr)
        if drift:
            print(f"{args.exercises} is out of date with {args.solutions}: run "
                  f"'labkit assign {args.solutions} {args.exercises}'"
                  + (" --prune" if any(d.startswith("stale") for d in drift) else ""), file=sys.stderr)
            return 1
        print(f"{args.exercises} is up to date")
        return 0
    written = assign(args.solutions, args.exercises, prune=args.prune, run_all=not args.as_nbgrader)
    for path in written:
        print(f"wrote {path}")
    if not written:
        print(f"{args.exercises} is up to date")
    return 0


def cmd_labs(args):
    """``labkit labs``: copy the tutorials and exercises that ship with labkit into a folder."""
    copied, kept = copy_labs(args.dest, overwrite=args.force)
    for path in kept:
        print(f"kept {path} (exists; --force overwrites)")
    print(f"copied {len(copied)} file(s) into {args.dest}")
    return 0


def _merge(args):
    if not args.out:
        raise GradingError("labkit grade merge A.json B.json ... --out grades.csv: --out is needed")
    table = res.merge_tables(args.submissions)
    csv_path, json_path = res.output_paths(args.out)
    res.save_table(table, csv_path, json_path)
    print(f"merged {len(args.submissions)} table(s), {len(table['submissions'])} student(s) -> {csv_path}, {json_path}")
    return 0


def _split_ipynb(paths):
    return [p for p in paths if p.lower().endswith(".ipynb")], [p for p in paths if not p.lower().endswith(".ipynb")]


def _manual(args):
    usage = "labkit grade manual SOLUTION.ipynb grades.json --out manual.html (or manual.csv)"
    sol, tables = _split_ipynb(args.submissions)
    if len(sol) != 1 or len(tables) != 1:
        raise GradingError(f"{usage}: give the solution notebook and one grade table")
    if not args.out:
        raise GradingError(f"{usage}: --out is needed")
    info = write_sheet(sol[0], tables[0], args.out, max_bytes=int(args.max_submission_mb * 2**20))
    for problem in info["problems"]:
        print(f"labkit grade manual: warning: {problem}", file=sys.stderr)
    print(f"wrote {info['path']}: {info['answers']} answer(s) to grade by hand in {info['questions']} question(s)")
    return 0


def _manual_merge(args):
    usage = "labkit grade manual-merge grades.json manual.csv [SOLUTION.ipynb] [--feedback DIR]"
    sol, rest = _split_ipynb(args.submissions)
    if len(rest) != 2 or len(sol) > 1:
        raise GradingError(f"{usage}: give the grade table, then the filled sheet")
    info = merge_sheet(rest[0], rest[1], solution=sol[0] if sol else None, feedback=args.feedback)
    for warning in info["warnings"]:
        print(f"labkit grade manual-merge: warning: {warning}", file=sys.stderr)
    print(f"merged {info['merged']} answer(s) of {len(info['students'])} student(s) ({info['changed']} changed, "
          f"{info['blank']} left blank) -> {info['csv']}, {info['json']}"
          + (f"; rewrote {len(info['feedback'])} feedback page(s)" if args.feedback else ""))
    return 0


def _export(args):
    usage = "labkit grade export grades.json ... --format canvas|moodle --out gradebook.csv"
    if not args.format or not args.out:
        raise GradingError(f"{usage}: --format and --out are needed")
    info = export_gradebook(args.submissions, args.format, args.out, roster=args.roster,
                            assignments=args.assignment, id_column=args.id_column,
                            include_ungraded=args.include_ungraded)
    for warning in info["warnings"]:
        print(f"labkit grade export: warning: {warning}", file=sys.stderr)
    print(f"wrote {info['path']}: {info['students']} student(s), {args.format} format")
    return 0


_EXPORT_ONLY = ("format", "roster", "assignment", "id_column", "include_ungraded")


@_say_warnings("labkit grade")
def cmd_grade(args):
    """``labkit grade``: grade a folder of submissions against a solution (or export a gradebook)."""
    if args.solution == "export":
        return _export(args)
    given = [o for o in _EXPORT_ONLY if getattr(args, o, None)]
    if given:
        raise GradingError(f"--{given[0].replace('_', '-')} is an option of 'labkit grade export'")
    _need_extra()
    if args.solution == "merge":
        return _merge(args)
    if args.solution == "manual":
        return _manual(args)
    if args.solution == "manual-merge":
        return _manual_merge(args)
    # lazy: labkit.grading.grade imports nbclient (grading extra)
    from labkit.grading.grade import Interrupted, grade
    shard = parse_shard(args.shard) if args.shard else None
    if args.jobs < 1:
        raise GradingError(f"--jobs {args.jobs}: use 1 or more")
    if args.max_submission_mb <= 0:
        raise GradingError(f"--max-submission-mb {args.max_submission_mb}: use a size above 0")
    try:
        table = grade(args.solution, args.submissions, out=args.out, jobs=args.jobs, shard=shard,
                      force=args.force, limits=_limits(args), feedback=args.feedback, progress=not args.quiet,
                      sandbox=not args.no_sandbox, max_bytes=int(args.max_submission_mb * 2**20),
                      checker=not args.no_checker)
    except Interrupted as exc:
        print(f"labkit grade: {exc}", file=sys.stderr)
        return 130
    if args.no_sandbox:
        print("labkit grade: warning: graded WITHOUT the sandbox (--no-sandbox): submissions could read the "
              "solution and change files; grades.json records it", file=sys.stderr)
    bad = 0
    for sid in sorted(table["submissions"]):
        rec = table["submissions"][sid]
        if rec.get("integrity"):
            print(f"labkit grade: {sid}: {rec['integrity']}", file=sys.stderr)
        if rec["status"] != "graded":
            bad += 1
            print(f"labkit grade: warning: {rec['notes'][0]} (scored 0)", file=sys.stderr)
        elif not args.quiet:
            manual = f", {len(rec['needs_manual'])} to grade by hand" if rec["needs_manual"] else ""
            print(f"{sid}: {rec['score']:g} / {rec['max_score']:g}{manual}")
    for warning in table.get("warnings", []):
        print(f"labkit grade: warning: {warning}", file=sys.stderr)
    hand = table.get("hand_grades", {"kept": 0, "dropped": []})
    for drop in hand["dropped"]:
        print(f"labkit grade: warning: {describe_drop(drop)}; it waits for a person again "
              "(labkit grade manual ... --out manual.csv)", file=sys.stderr)
    run = table["run"]
    print(f"graded {run['graded']}, skipped {run['skipped']} unchanged"
          + (f"; kept {hand['kept']} hand grade(s) whose answers are unchanged" if hand["kept"] else "")
          + (f"; dropped {len(hand['dropped'])} hand grade(s)" if hand["dropped"] else "")
          + (f" -> {args.out}" if args.out else ""), file=sys.stderr)
    return 1 if bad else 0


def cmd_check(args):
    """``labkit check``: run a student's visible tests on their notebook and say what passed."""
    _need_extra()
    # lazy: labkit.grading.check imports nbclient (grading extra)
    from labkit.grading.check import check_notebook, format_check
    rows = check_notebook(args.notebook, _limits(args))
    # the test ids dimmed on a terminal (https://no-color.org: NO_COLOR turns that off)
    print(format_check(rows, args.notebook, dim=sys.stdout.isatty() and not os.environ.get("NO_COLOR")))
    return 0 if all(r["status"] in ("passed", "manual", "answer") for r in rows) else 1


def _limit_options(p):
    g = p.add_argument_group("limits")
    g.add_argument("--timeout", type=float, default=30.0, help="seconds per cell (default 30)")
    g.add_argument("--notebook-timeout", type=float, default=600.0, help="seconds per notebook (default 600)")
    g.add_argument("--memory-mb", type=int, default=6144,
                   help="address-space limit of the kernel in MiB, 0 for none (default 6144: torch labs need ~4 GiB)")
    g.add_argument("--max-output", type=int, default=1_000_000,
                   help="characters of output one cell may print (default 1000000)")


def add_parser(sub):
    """Register the grading subcommands on argparse's ``subparsers``."""
    p = sub.add_parser("validate", help="check lab notebooks against the nbgrader format",
                       description="Check lab notebooks: unique grade_ids, points on graded cells, balanced "
                                   "markers, no outputs, a kernelspec. Exit 1 on any problem.")
    p.add_argument("paths", nargs="+", metavar="PATH", help="notebooks or folders")
    p.add_argument("--exercise", action="store_true", help="student notebooks: no solution or hidden-test markers")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("assign", help="write the student notebooks from the solutions",
                       description="Write EXERCISES_DIR from SOLUTIONS_DIR as nbgrader's generate_assignment does: "
                                   "solutions replaced by stubs, hidden tests removed, outputs cleared. "
                                   "Other files are copied. So that Run All reaches the end of a fresh exercise, "
                                   "each stub raises NotImplementedError('not answered yet: Q2 · <its heading>') "
                                   "and the cells that may raise carry Jupyter's raises-exception tag "
                                   "(--as-nbgrader leaves both out).")
    p.add_argument("solutions", metavar="SOLUTIONS_DIR")
    p.add_argument("exercises", metavar="EXERCISES_DIR")
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 naming the files that differ")
    p.add_argument("--prune", action="store_true", help="delete files in EXERCISES_DIR that have no source")
    p.add_argument("--as-nbgrader", action="store_true",
                   help="write exactly what nbgrader generate_assignment releases: its bare stubs, no "
                        "raises-exception tags (Run All then stops at the first unanswered question)")
    p.set_defaults(func=cmd_assign)

    p = sub.add_parser("labs", help="copy the tutorials and exercises into a folder",
                       description="Copy labkit's tutorial notebooks and lab exercises into DIR.")
    p.add_argument("dest", metavar="DIR")
    p.add_argument("--force", action="store_true", help="overwrite files that exist")
    p.set_defaults(func=cmd_labs)

    p = sub.add_parser("grade", help="autograde submissions (or: grade merge | manual | manual-merge | export)",
                       description="Grade submissions against a solution notebook: tests (hidden ones too) are "
                                   "restored from the solution, every submission runs in a fresh kernel. "
                                   "'labkit grade merge A.json B.json ... --out grades.csv' joins shards. "
                                   "'labkit grade manual SOLUTION.ipynb grades.json --out manual.html' (or .csv) "
                                   "gathers the answers to grade by hand into one sheet; 'labkit grade "
                                   "manual-merge grades.json manual.csv [SOLUTION.ipynb] [--feedback DIR]' merges "
                                   "the filled sheet back. 'labkit grade export grades.json --format "
                                   "canvas|moodle --out gradebook.csv' writes a gradebook import file.")
    p.add_argument("solution", metavar="SOLUTION.ipynb")
    p.add_argument("submissions", nargs="+", metavar="SUBMISSION", help="notebooks or folders of them")
    p.add_argument("--out", help="grades.csv (grades.json is written next to it); with manual: the sheet "
                                 "(.html or .csv); with export: the gradebook CSV")
    p.add_argument("--jobs", type=int, default=1, help="kernels running at once (default 1)")
    p.add_argument("--shard", metavar="K/N", help="grade only the K-th of N slices (round-robin over sorted paths)")
    p.add_argument("--force", action="store_true", help="regrade submissions already graded unchanged")
    p.add_argument("--feedback", metavar="DIR", help="write one HTML feedback file per student (with manual-merge: "
                                                      "rewrite the pages of the students merged)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no per-student lines")
    p.add_argument("--no-sandbox", action="store_true",
                   help="run kernels without the bubblewrap sandbox (only for submissions you trust; "
                        "grades.json records it)")
    p.add_argument("--no-checker", action="store_true",
                   help="run the test cells in the student's kernel, as nbgrader does, instead of in a checker "
                        "kernel of their own (a lab can ask for it in its metadata: \"labkit\": {\"checker\": false})")
    p.add_argument("--max-submission-mb", type=float, default=20.0,
                   help="largest submission file read, MiB (default 20); bigger ones are refused")
    g = p.add_argument_group(
        "gradebook export (labkit grade export grades.json ... --format F --out gradebook.csv)",
        description=(f"The columns it writes. canvas (Grades > Import): {', '.join(CANVAS_COLUMNS)}, then one column "
                     "per grade table (the lab's name, or --assignment), and a 'Points Possible' row (each lab's "
                     f"maximum) before the students' rows. moodle (Grades > Import > CSV file): "
                     f"{', '.join(MOODLE_COLUMNS)}, then one column per grade table. A lab's cell is the student's "
                     "total score (autograded plus hand-graded points). The labkit student id goes into "
                     f"--id-column (canvas: {', '.join(ID_COLUMNS['canvas'])}; moodle: "
                     f"{', '.join(ID_COLUMNS['moodle'])}; the first is the default); --roster fills the others."))
    g.add_argument("--format", choices=("canvas", "moodle"), help="the learning platform's import format")
    g.add_argument("--roster", metavar="ROSTER.csv",
                   help="student id -> name, email, login, sis_id, canvas_id, section (a CSV with a header row)")
    g.add_argument("--assignment", action="append", metavar="NAME",
                   help="column name of the next grade table (default: the lab's name); Canvas: 'Name (id)' "
                        "updates that assignment")
    g.add_argument("--id-column", metavar="COLUMN",
                   help="the column that gets the labkit student id (default: canvas 'SIS Login ID', "
                        "moodle 'ID number')")
    g.add_argument("--include-ungraded", action="store_true",
                   help="also export submissions that could not be graded (with their score, 0)")
    _limit_options(p)
    p.set_defaults(func=cmd_grade)

    p = sub.add_parser("check", help="run a notebook's visible tests (for students)",
                       description="Run your notebook in a fresh kernel and show the points its visible tests "
                                   "give. Hidden tests, run at grading time, may give fewer.")
    p.add_argument("notebook", metavar="NOTEBOOK")
    _limit_options(p)
    p.set_defaults(func=cmd_check)
