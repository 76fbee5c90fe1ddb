"""Gradebook export (``labkit grade export grades.json --format canvas|moodle --out gradebook.csv``).

One CSV for the learning platform's grade import, beside labkit's own
grades.csv: one row per student, one column per lab (give several grade
tables to export several labs side by side), the cell the lab's total
``score`` from the table (auto-graded points plus points merged with
``labkit grade manual-merge``). Numbers are written plainly (``7.5``);
text cells go through :func:`labkit.grading.results.csv_safe`.

labkit knows students only by their id (the submission's file or folder
name). That id goes into one identifier column, by default:

- Canvas: ``SIS Login ID`` (the student's login);
- Moodle: ``ID number``;

``--id-column`` picks another (Canvas: ``ID``, ``SIS User ID`` or
``SIS Login ID``; Moodle: ``ID number``, ``Username`` or ``Email address``).
An optional roster (``--roster roster.csv``) fills the other columns.

Canvas (Grades > Import)
------------------------
``Student, ID, SIS User ID, SIS Login ID, Section, <assignment>...``, then
a ``Points Possible`` row (``Points Possible,,,,,<max score>...``), then one
row per student. This is the shape of Canvas's own gradebook export, which
its importer reads back: it finds a student by ``ID`` (Canvas's user id),
else ``SIS User ID``, else ``SIS Login ID``, else by name; an assignment
column named ``<name> (<canvas assignment id>)`` updates that assignment, a
column named as an existing assignment's title updates it, any other name
creates a new assignment whose points are taken from the Points Possible
row. The column is named after the lab unless ``--assignment`` is given
(``--assignment "Lab 1 (12345)"`` to hit an existing assignment by id).

Moodle (Grades > Import > CSV file)
-----------------------------------
``First name, Last name, ID number, Username, Email address, <grade item>...``.
On import, map "Identify user by" from the identifier column to the same
user field (``ID number`` -> idnumber, ``Username`` -> username, ``Email
address`` -> email address) and each lab column to its grade item (or a new
one).

Roster
------
A CSV (UTF-8; comma, semicolon or tab) with a header row; column names are
matched without regard to case, spaces or underscores:

``student`` (required: the labkit student id), ``name``, ``first_name``,
``last_name``, ``email``, ``login`` (Canvas SIS Login ID, Moodle username),
``sis_id`` (alias ``id_number``; Canvas SIS User ID, Moodle ID number),
``canvas_id`` (Canvas's numeric user ID), ``section``.

A roster value wins over the labkit id in its column; the id fills the
identifier column only where the roster leaves it empty. Canvas's
``Student`` is ``name`` (else ``last_name, first_name``, else the id); Moodle's
``First name``/``Last name`` are ``first_name``/``last_name`` (else ``name``
and an empty last name).

Which rows
----------
Every graded submission. Submissions that could not be graded (refused,
invalid, wrong lab: their row key may not be a real id) are left out unless
``include_ungraded``; they are listed in the warnings, and so are students
whose answers still wait for grading by hand (their total lacks those
points) and students missing from the roster.
"""

import csv
import io
import os

from labkit.errors import GradingError
from labkit.grading import results as res

__all__ = ["FORMATS", "ID_COLUMNS", "CANVAS_COLUMNS", "MOODLE_COLUMNS", "read_roster", "export_rows",
           "export_csv", "export_gradebook"]

FORMATS = ("canvas", "moodle")
CANVAS_COLUMNS = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
MOODLE_COLUMNS = ["First name", "Last name", "ID number", "Username", "Email address"]
ID_COLUMNS = {"canvas": ("SIS Login ID", "ID", "SIS User ID"), "moodle": ("ID number", "Username", "Email address")}
_ROSTER_ALIASES = {"student": "student", "name": "name", "fullname": "name", "firstname": "first_name",
                   "lastname": "last_name",
                   "email": "email", "emailaddress": "email", "login": "login", "username": "login",
                   "sislogin": "login", "sisloginid": "login", "sisid": "sis_id", "sisuserid": "sis_id",
                   "idnumber": "sis_id", "canvasid": "canvas_id", "canvasuserid": "canvas_id", "section": "section"}


def _num(x):
    return f"{float(x):.12g}"


def _read_csv(path, what):
    path = os.fspath(path)
    return res.read_spreadsheet(path, 64 * 2**20, label=f"{what} {path}")


def read_roster(path):
    """``{student id: {"name", "first_name", "last_name", "email", "login", "sis_id", "canvas_id", "section"}}``.

    Raises
    ------
    GradingError
        If the file is unreadable, has no ``student`` column, or names one
        student twice.
    """
    rows = _read_csv(path, "--roster")
    if not rows:
        raise GradingError(f"--roster {path}: empty (a header row with a 'student' column is needed)")
    keys = [_ROSTER_ALIASES.get("".join(c for c in h.lower() if c.isalnum())) for h in rows[0]]
    if "student" not in keys:
        raise GradingError(f"--roster {path}: no 'student' column in its first row ({', '.join(rows[0][:8])}); "
                           "it holds the labkit student id (the submission's file or folder name)")
    roster, where = {}, {}
    for n, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        info = {}
        for k, v in zip(keys, row):
            if k and v.strip() and k not in info:
                info[k] = v.strip()
        sid = info.pop("student", "")
        if not sid:
            raise GradingError(f"--roster {path}: row {n} has no student id")
        if sid in roster:
            raise GradingError(f"--roster {path}: student {sid!r} is on rows {where[sid]} and {n}")
        roster[sid], where[sid] = info, n
    return roster


def export_rows(tables, fmt, roster=None, assignments=None, id_column=None, include_ungraded=False):
    """The export as a list of rows (lists of str), and warnings.

    ``tables``: grade tables (dicts), one column each; ``assignments``: the
    column names (default: each table's lab name).
    """
    if fmt not in FORMATS:
        raise GradingError(f"--format {fmt!r}: use one of {', '.join(FORMATS)}")
    id_column = id_column or ID_COLUMNS[fmt][0]
    if id_column not in ID_COLUMNS[fmt]:
        raise GradingError(f"--id-column {id_column!r}: for {fmt}, use one of {', '.join(ID_COLUMNS[fmt])}")
    names = list(assignments or [])
    if len(names) > len(tables):
        raise GradingError(f"{len(names)} --assignment names for {len(tables)} grade table(s)")
    names += [t["lab"] for t in tables[len(names):]]
    if len(set(names)) != len(names):
        raise GradingError(f"two columns would be named alike ({', '.join(names)}); give --assignment for each")
    warnings, scores = [], {}
    for t, name in zip(tables, names):
        left_out, pending = [], []
        for sid, rec in t["submissions"].items():
            if rec.get("status") != "graded" and not include_ungraded:
                left_out.append(sid)
                continue
            if rec.get("needs_manual"):
                pending.append(sid)
            scores.setdefault(sid, {})[name] = rec["score"]
        if left_out:
            warnings.append(f"{name}: left out {len(left_out)} submission(s) that could not be graded "
                            f"({', '.join(sorted(left_out)[:10])}{' ...' if len(left_out) > 10 else ''}); "
                            "--include-ungraded exports them with their score (0)")
        if pending:
            warnings.append(f"{name}: {len(pending)} student(s) still have answers to grade by hand "
                            f"({', '.join(sorted(pending)[:10])}{' ...' if len(pending) > 10 else ''}); "
                            "their totals lack those points (labkit grade manual / manual-merge)")
    roster = roster or {}
    if roster:
        missing = sorted(s for s in scores if s not in roster)
        if missing:
            warnings.append(f"{len(missing)} student(s) are not in the roster ({', '.join(missing[:10])}"
                            f"{' ...' if len(missing) > 10 else ''}); only their id is exported")
    s = res.csv_safe
    out = []
    if fmt == "canvas":
        out.append(CANVAS_COLUMNS + [s(n) for n in names])
        out.append(["Points Possible", "", "", "", ""]
                   + [_num(sum(q["points"] for q in t.get("questions", []))) for t in tables])
    else:
        out.append(MOODLE_COLUMNS + [s(n) for n in names])
    for sid in sorted(scores):
        r = roster.get(sid, {})
        if fmt == "canvas":
            last_first = ", ".join(x for x in (r.get("last_name"), r.get("first_name")) if x)
            cols = {"Student": r.get("name") or last_first or sid, "ID": r.get("canvas_id", ""),
                    "SIS User ID": r.get("sis_id", ""), "SIS Login ID": r.get("login", ""),
                    "Section": r.get("section", "")}
            order = CANVAS_COLUMNS
        else:
            first, last = r.get("first_name"), r.get("last_name")
            if not first and not last:
                first, last = r.get("name", ""), ""
            cols = {"First name": first or "", "Last name": last or "", "ID number": r.get("sis_id", ""),
                    "Username": r.get("login", ""), "Email address": r.get("email", "")}
            order = MOODLE_COLUMNS
        if not cols[id_column]:
            cols[id_column] = sid
        out.append([s(cols[c]) if cols[c] else "" for c in order]
                   + [_num(scores[sid][n]) if n in scores[sid] else "" for n in names])
    return out, warnings


def export_csv(tables, fmt, **kw):
    """The export's CSV text, its warnings and its number of students (see :func:`export_rows`)."""
    rows, warnings = export_rows(tables, fmt, **kw)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerows(rows)
    return buf.getvalue(), warnings, len(rows) - (2 if fmt == "canvas" else 1)


def export_gradebook(table_paths, fmt, out, roster=None, assignments=None, id_column=None, include_ungraded=False):
    """Write the ``fmt`` gradebook CSV of the grade tables ``table_paths`` to ``out``; the API of
    ``labkit grade export``.

    Returns ``{"path", "students", "warnings"}``.
    """
    if isinstance(table_paths, (str, os.PathLike)):
        table_paths = [table_paths]
    tables = []
    for p in table_paths:
        csv_path, json_path = res.output_paths(p)
        if os.path.abspath(out) in (os.path.abspath(csv_path), os.path.abspath(json_path)):
            raise GradingError(f"--out {out} would overwrite the grade table; choose another name")
        t = res.load_table(json_path)
        if t is None:
            raise GradingError(f"{json_path}: no such grade table (labkit grade ... --out writes it)")
        tables.append(t)
    text, warnings, n = export_csv(tables, fmt, roster=read_roster(roster) if roster else None,
                                   assignments=assignments, id_column=id_column, include_ungraded=include_ungraded)
    res.atomic_write(out, text)
    return {"path": os.fspath(out), "students": n, "warnings": warnings}
