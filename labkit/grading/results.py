"""Grade tables: atomic JSON/CSV writing, rerun cache, shards and merging.

The JSON file is the source of truth (it holds per-question reasons and the
content hash used to skip unchanged submissions on a rerun); the CSV is a
view of it, one row per student sorted by student id, so the CSV of merged
shards is byte-for-byte the CSV of one unsharded run.
"""

import csv
import io
import json
import os
import tempfile

from labkit.errors import GradingError

__all__ = ["FORMAT_VERSION", "atomic_write", "output_paths", "new_table", "load_table", "save_table",
           "csv_safe", "table_csv", "read_spreadsheet", "shard", "parse_shard", "merge_tables"]

FORMAT_VERSION = 1


def atomic_write(path, data):
    """Write ``data`` (bytes or str) to ``path`` so that it is never seen half written.

    The data goes to a temporary file in the same folder, is flushed to disk,
    then replaces ``path`` with :func:`os.replace` (atomic on POSIX and
    Windows). If anything fails, ``path`` keeps its old content and the
    temporary file is removed.

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder is created if needed.
    data : bytes or str
        The new content (a ``str`` is written as UTF-8).

    Examples
    --------
    >>> import os
    >>> from pathlib import Path
    >>> from labkit.grading import atomic_write
    >>> atomic_write("grades/grades.csv", "student,score\\nalice,3\\n")
    >>> atomic_write("grades/grades.csv", b"student,score\\nalice,4\\n")
    >>> print(Path("grades/grades.csv").read_text(encoding="utf-8"), end="")
    student,score
    alice,4
    >>> os.listdir("grades")   # no temporary file left behind
    ['grades.csv']
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def output_paths(out):
    """``(csv_path, json_path)`` for ``--out``: the other file sits next to it, same stem."""
    root, ext = os.path.splitext(os.fspath(out))
    if ext.lower() == ".json":
        return root + ".csv", out
    if ext.lower() not in (".csv", ""):
        raise GradingError(f"--out {out}: use a .csv or .json name (both files are written, side by side)")
    return root + ".csv", root + ".json"


def new_table(lab):
    """An empty table for ``lab`` (a :class:`labkit.grading.lab.Lab`)."""
    return {
        "format": "labkit-grades",
        "version": FORMAT_VERSION,
        "lab": lab.name,
        "solution": lab.path,
        "solution_sha256": lab.sha256,
        "questions": [q.as_dict() for q in lab.questions],
        "submissions": {},
    }


def load_table(path, lab=None):
    """Read a grade table; ``None`` only if ``path`` does not exist.

    The caller decides what to do with a table made from another version of
    the solution (compare ``table["solution_sha256"]`` with ``lab.sha256``).

    Raises
    ------
    GradingError
        If the file is not a labkit grade table, or ``lab`` is given and the
        table holds the grades of another lab (writing over it would lose them).
    """
    try:
        with open(path, encoding="utf-8") as f:
            table = json.load(f)
    except FileNotFoundError:
        return None
    except (OSError, ValueError, RecursionError) as exc:
        raise GradingError(f"{path}: not a labkit grade table ({exc})") from None
    if not isinstance(table, dict) or table.get("format") != "labkit-grades":
        raise GradingError(f"{path}: not a labkit grade table (no \"format\": \"labkit-grades\")")
    if lab is not None and table.get("lab") != lab.name:
        raise GradingError(f"{path} holds the grades of lab {table.get('lab')!r}, not {lab.name!r}; "
                           "choose another --out (grading into it would overwrite them)")
    return table


def save_table(table, csv_path, json_path):
    """Write the JSON and CSV of ``table``, each atomically (JSON first)."""
    atomic_write(json_path, json.dumps(table, indent=1, sort_keys=True) + "\n")
    atomic_write(csv_path, table_csv(table))


def _num(x):
    return f"{float(x):g}"


def csv_safe(text):
    """``text`` with a leading ``'`` if a spreadsheet would read it as a formula.

    OWASP's rule for CSV injection: a field that starts with ``=``, ``+``,
    ``-``, ``@``, a tab or a carriage return is prefixed with a single quote,
    so ``=HYPERLINK(...)`` in a student id shows as text. Numbers are not
    passed through this (``-1`` stays a number).
    """
    text = str(text)
    return "'" + text if text[:1] in ("=", "+", "-", "@", "\t", "\r") else text


def table_csv(table):
    """The CSV text: ``student,status,score,max_score,manual_max,needs_manual,<grade_id>...``.

    One column per graded cell, in notebook order. Manually graded questions
    show 0 until graded by a person; ``needs_manual`` lists them. Text fields
    go through :func:`csv_safe`, and a carriage return in one is written as
    ``\\r`` (the csv module would leave it unquoted and break the row).
    """
    text = lambda t: csv_safe(t).replace("\r", "\\r")
    gids = [q["grade_id"] for q in table["questions"]]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["student", "status", "score", "max_score", "manual_max", "needs_manual"] + gids)
    for sid in sorted(table["submissions"]):
        rec = table["submissions"][sid]
        qs = rec.get("questions", {})
        w.writerow([text(sid), text(rec["status"]), _num(rec["score"]), _num(rec["max_score"]),
                    _num(rec["manual_max"]), text(";".join(rec.get("needs_manual", [])))]
                   + [_num(qs[g]["score"]) if g in qs else "" for g in gids])
    return buf.getvalue()


def read_spreadsheet(path, max_bytes, label=None):
    """The rows of a CSV file a person saved from a spreadsheet: ``list`` of ``list`` of ``str``.

    UTF-8 with or without a byte-order mark; the separator (comma, semicolon
    or tab) is the one the first line uses most. ``label`` (e.g. ``"roster
    x.csv"``) is how messages name the file (default: its path).

    Raises
    ------
    GradingError
        If the file cannot be read, is larger than ``max_bytes``, is not UTF-8
        text, or is not CSV.
    """
    path = os.fspath(path)
    label = label or path
    try:
        with open(path, "rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as exc:
        raise GradingError(f"{label}: cannot read: {exc.strerror}") from None
    if len(data) > max_bytes:
        raise GradingError(f"{label}: larger than {max_bytes // 2**20} MB; not a grading sheet")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise GradingError(f"{label}: not UTF-8 text (byte {exc.start}); save it as 'CSV UTF-8'") from None
    first = text.split("\n", 1)[0]
    delim = max((",", ";", "\t"), key=first.count)
    try:
        return list(csv.reader(io.StringIO(text, newline=""), delimiter=delim))
    except csv.Error as exc:
        raise GradingError(f"{label}: not a CSV file ({exc})") from None


def parse_shard(text):
    """``"K/N"`` -> ``(K, N)`` with 1 <= K <= N."""
    try:
        k, n = (int(x) for x in str(text).split("/"))
    except ValueError:
        raise GradingError(f"--shard {text!r}: use K/N, e.g. 1/4 (the first of four slices)") from None
    if not 1 <= k <= n:
        raise GradingError(f"--shard {text!r}: K must be between 1 and N")
    return k, n


def shard(paths, k, n):
    """The ``k``-th (1-based) of ``n`` slices: sort paths, keep those with ``i % n == k - 1``.

    Round-robin over the sorted list, so slices differ in size by at most one
    and every path lands in exactly one slice whatever ``n`` is.
    """
    return [p for i, p in enumerate(sorted(paths)) if i % n == k - 1]


def merge_tables(paths):
    """Join grade tables (shards) of the same lab into one table.

    What ``labkit grade merge`` runs on the JSON files that ``labkit grade
    --shard K/N`` wrote, one per slice of the class.

    Parameters
    ----------
    paths : list of str or path-like
        The grade tables (``.json``), in order; the first one gives the
        merged table its lab, solution and questions.

    Returns
    -------
    table : dict
        One grade table holding every student of every shard (a student in
        two shards with the same submission appears once).

    Raises
    ------
    GradingError
        If ``paths`` is empty, a file is missing or not a grade table, the
        tables were made from different solutions, or one student has
        different submissions in two tables.

    Examples
    --------
    >>> import json
    >>> from labkit.grading import merge_tables
    >>> def write_shard(name, students, solution_sha256="5f2c"):
    ...     table = {"format": "labkit-grades", "version": 1, "lab": "lab01", "questions": [],
    ...              "solution": "solutions/lab01.ipynb", "solution_sha256": solution_sha256,
    ...              "submissions": {s: {"student": s, "sha256": s + "-sha", "score": 2.0} for s in students}}
    ...     with open(name, "w") as f:
    ...         json.dump(table, f)
    >>> write_shard("grades-1.json", ["alice", "carol"])
    >>> write_shard("grades-2.json", ["bob"])
    >>> merged = merge_tables(["grades-1.json", "grades-2.json"])
    >>> merged["lab"], sorted(merged["submissions"])
    ('lab01', ['alice', 'bob', 'carol'])
    >>> write_shard("grades-3.json", ["dave"], solution_sha256="9e1d")
    >>> merge_tables(["grades-1.json", "grades-3.json"])
    Traceback (most recent call last):
    ...
    labkit.errors.GradingError: grades-3.json was graded against another solution than grades-1.json (...)...
    """
    if not paths:
        raise GradingError("nothing to merge (give the .json files the shards wrote)")
    merged = None
    origin = {}
    for path in paths:
        table = load_table(path)
        if table is None:
            raise GradingError(f"{path}: no such file")
        if merged is None:
            merged = dict(table, submissions={})
        elif table["solution_sha256"] != merged["solution_sha256"]:
            raise GradingError(f"{path} was graded against another solution than {paths[0]} "
                               f"({table['solution']} vs {merged['solution']}); merge only shards of one run")
        for sid, rec in table["submissions"].items():
            old = merged["submissions"].get(sid)
            if old is not None and old.get("sha256") != rec.get("sha256"):
                raise GradingError(f"student {sid!r} appears in {origin[sid]} and {path} with different submissions")
            merged["submissions"][sid] = rec
            origin[sid] = path
    return merged
