"""Manual grading without a server: one sheet for the class, filled in, merged back.

nbgrader's formgrader shows each manually graded answer in a web app; here
the same round trip needs no server:

1. ``labkit grade manual SOLUTION.ipynb grades.json --out manual.html``
   (or ``--out manual.csv``) gathers every answer waiting for a person into
   one file (:func:`write_sheet`). Per question, in notebook order: its
   title (the nearest markdown heading above it in the solution, with its
   points: ``"Q4 (graded by hand) · 2 points"``), the model answer (the
   solution cell's solution region) and mark scheme once, then each
   student's answer, read again from the submission file the grade table
   recorded (``rec["path"]``, only a regular file: see
   :mod:`labkit.grading.questions`), beside a points field and a comment.
2. The instructor fills it in. The HTML page is self-contained (no network,
   a Content-Security-Policy that allows only its own inline script); its
   "Download filled CSV" button writes the CSV below, with the points and
   comments typed in. What is typed is also kept in the browser's
   localStorage, so closing the tab loses nothing. The CSV can as well be
   filled in a spreadsheet.
3. ``labkit grade manual-merge grades.json manual.csv`` (:func:`merge_sheet`)
   writes the points into the table: each such question gets status
   ``"graded by hand"``, score = the points, ``comment`` = the comment; the
   record's ``score`` and ``needs_manual`` are recomputed. grades.json and
   grades.csv are rewritten atomically (:func:`labkit.grading.results.save_table`).
   With ``--feedback DIR`` the feedback pages of those students are written
   again.

The sheet (CSV) columns
-----------------------
``student, grade_id, max_points, points, comment, answer, question, lab``

- one row per (student, question) waiting for a person, or already graded
  by hand (its points and comment filled in, so a sheet made after a merge
  shows what was merged);
- before each question's rows, one *model-answer row*: ``student`` empty,
  ``answer`` = the model answer, ``comment`` = the mark scheme (if any);
  merging skips it;
- ``points``: a number in ``[0, max_points]`` (a decimal comma is read as a
  point); an empty cell leaves that answer as it is (so a sheet can be
  merged half done);
- ``answer``, ``question`` and ``lab`` are for reading; only ``student``,
  ``grade_id`` and ``points`` are required to merge, ``comment``,
  ``max_points`` and ``lab`` are checked when present;
- text cells go through :func:`labkit.grading.results.csv_safe` (a leading
  ``'`` before ``= + - @``); merging reads them back without it;
- UTF-8 (a byte-order mark is fine), comma, semicolon or tab separated.

Merging is all or nothing: every row is checked first, and any problem
(a points value that is not a number in ``[0, max]``, an unknown student or
grade_id, a question that is not graded by hand, a student whose answer is
not waiting for a person, a sheet of another lab or another version of it)
refuses the whole file, naming each bad row by its spreadsheet row number;
the table is then left byte for byte as it was. Merging the same file again
changes nothing.

A merged grade is tied to the answer it graded: the entry keeps the
``answer_sha256`` recorded when the submission was graded. A rerun of
``labkit grade`` (``--force`` too, and a changed submission too) keeps every
hand grade whose answer is unchanged and names each one it drops because
the answer changed (:mod:`labkit.grading.handgrades`); only those wait for a
person again. The merge warns when an answer in the sheet differs from the
file now.
"""

import base64
import copy
import csv
import functools
import hashlib
import html
import io
import json
import math
import os
import re
from importlib import resources

from labkit.errors import GradingError, NotebookError
from labkit.grading import core
from labkit.grading import results as res
from labkit.grading.feedback import write_feedback
from labkit.grading.handgrades import GRADED_BY_HAND, PENDING, recount
from labkit.grading.questions import clean_text, mark_scheme, model_answer, question_titles, student_answers

__all__ = ["SHEET_COLUMNS", "PENDING", "GRADED_BY_HAND", "build_sheet", "sheet_csv", "sheet_html", "write_sheet",
           "read_sheet", "apply_sheet", "merge_sheet", "format_points"]

SHEET_COLUMNS = ["student", "grade_id", "max_points", "points", "comment", "answer", "question", "lab"]
ANSWER_CHARS = 100_000   # of one answer, on the sheet
MAX_SHEET_BYTES = 256 * 2**20
_NOTE = "[labkit: "


def format_points(x):
    """A number as the sheet and the exports write it: ``2``, ``1.5``, ``0.333333333333``."""
    return f"{float(x):.12g}"


# ----------------------------------------------------------------------- sheet

def _table_paths(path):
    csv_path, json_path = res.output_paths(path)
    return csv_path, json_path


def _load(table_path, lab=None):
    _, json_path = _table_paths(table_path)
    table = res.load_table(json_path, lab)
    if table is None:
        raise GradingError(f"{json_path}: no such grade table (labkit grade ... --out writes it)")
    return table


def build_sheet(lab, table, max_bytes=None):
    """The answers waiting for a person, by question: a dict (see the module docstring).

    Returns ``{"lab", "solution_sha256", "questions": [{"grade_id", "title",
    "points", "task", "model_answer", "mark_scheme", "rows": [{"student",
    "answer", "points", "comment"}]}], "problems": [str]}``; ``points`` of a
    row is ``None`` until graded by hand. ``problems`` names the submissions
    whose file could not be read (their rows say so in ``answer``).
    """
    titles = question_titles(lab)
    manual = [q for q in lab.questions if q.kind == "manual"]
    subs = table["submissions"]
    read, problems = {}, []
    for sid in sorted(subs):
        rec = subs[sid]
        if rec.get("status") != "graded":
            continue
        want = [q.grade_id for q in manual
                if rec.get("questions", {}).get(q.grade_id, {}).get("status") in (PENDING, GRADED_BY_HAND)]
        if not want:
            continue
        try:
            read[sid] = (want, student_answers(rec["path"], want, lab.stubs, max_bytes), None)
        except NotebookError as exc:
            read[sid] = (want, {}, str(exc))
            problems.append(f"{sid}: {exc}")
    questions = []
    for q in manual:
        cell = lab.nb.cells[q.cell]
        task = core.is_task(cell)
        rows = []
        for sid, (want, answers, problem) in read.items():
            if q.grade_id not in want:
                continue
            entry = subs[sid]["questions"][q.grade_id]
            if problem:
                text = f"{_NOTE}the answer cannot be shown: {problem}]"
            elif task:
                text = f"{_NOTE}a task: grade it from the whole notebook, {subs[sid]['path']}]"
            elif answers.get(q.grade_id) is None:
                text = f"{_NOTE}{subs[sid]['path']} has no cell {q.grade_id!r} now (changed since it was graded?)]"
            else:
                text = answers[q.grade_id]
            done = entry.get("status") == GRADED_BY_HAND
            rows.append({"student": sid, "answer": clean_text(text, ANSWER_CHARS),
                         "points": float(entry["score"]) if done else None,
                         "comment": clean_text(entry.get("comment", "")) if done else ""})
        questions.append({"grade_id": q.grade_id, "title": titles[q.grade_id]["title"], "points": q.points,
                          "task": task, "model_answer": clean_text(model_answer(cell)),
                          "mark_scheme": clean_text(mark_scheme(cell)), "rows": rows})
    return {"lab": lab.name, "solution_sha256": lab.sha256, "questions": questions, "problems": problems}


def _csv_rows(sheet):
    s = res.csv_safe
    yield SHEET_COLUMNS
    for q in sheet["questions"]:
        mx = format_points(q["points"])
        yield ["", s(q["grade_id"]), mx, "", s(q["mark_scheme"]), s(q["model_answer"]), s(q["title"]),
               s(sheet["lab"])]
        for r in q["rows"]:
            yield [s(r["student"]), s(q["grade_id"]), mx, "" if r["points"] is None else format_points(r["points"]),
                   s(r["comment"]), s(r["answer"]), s(q["title"]), s(sheet["lab"])]


def sheet_csv(sheet):
    """The CSV text of a sheet (columns: :data:`SHEET_COLUMNS`)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for row in _csv_rows(sheet):
        w.writerow(row)
    return buf.getvalue()


@functools.lru_cache(maxsize=None)
def _asset(name):
    """The page's style sheet or script (``manual.css``, ``manual.js``), shipped beside this module."""
    return resources.files("labkit.grading").joinpath(name).read_text(encoding="utf-8").strip("\n")


def _sheet_key(sheet):
    """A digest of what the page shows: entries kept in the browser apply only to the same page."""
    data = json.dumps(sheet, sort_keys=True, ensure_ascii=True).encode()
    return hashlib.sha256(data).hexdigest()[:32]


def sheet_html(sheet, table="grades.json", csv_name="manual.csv"):
    """The self-contained HTML page of a sheet (inputs, a CSV download button, no network).

    ``table`` (the grade table's path, as given to ``labkit grade manual``)
    and ``csv_name`` (the name the download button saves the filled CSV as)
    make the page's ``labkit grade manual-merge`` command the one to run.
    """
    e = lambda t: html.escape(str(t), quote=True)
    total = sum(len(q["rows"]) for q in sheet["questions"])
    parts = []
    for q in sheet["questions"]:
        mx = format_points(q["points"])
        scheme = (f'<p><b>Mark scheme</b></p><pre class="scheme">\n{e(q["mark_scheme"])}</pre>'
                  if q["mark_scheme"] else "")
        what = "Task" if q["task"] else "Model answer"
        rows = []
        for r in q["rows"]:
            value = "" if r["points"] is None else format_points(r["points"])
            rows.append(
                f'<tr class="row" data-student="{e(r["student"])}" data-gid="{e(q["grade_id"])}">'
                f'<td class="who">{e(r["student"])}</td><td><pre class="answer">\n{e(r["answer"])}</pre></td>'
                f'<td class="pts"><input class="points" type="number" min="0" max="{mx}" step="any" '
                f'value="{e(value)}" aria-label="points of {e(r["student"])} (0 to {mx})"> / {mx}</td>'
                f'<td class="com"><textarea class="comment" aria-label="comment for {e(r["student"])}">\n'
                f'{e(r["comment"])}</textarea></td></tr>')
        body = ("<table><tr><th>student</th><th>answer</th><th>points</th><th>comment (optional)</th></tr>\n"
                + "\n".join(rows) + "\n</table>") if rows else '<p class="note">No answer waits for grading.</p>'
        parts.append(
            f'<section class="q" data-gid="{e(q["grade_id"])}" data-max="{mx}" data-title="{e(q["title"])}">\n'
            f'<h2>{e(q["title"])} <small>{e(q["grade_id"])} · {len(q["rows"])} answer(s)</small></h2>\n'
            f'<div class="model"><p><b>{what}</b></p><pre class="model">\n{e(q["model_answer"])}</pre>{scheme}</div>\n'
            f"{body}\n</section>")
    problems = "".join(f"<li>{e(p)}</li>" for p in sheet["problems"])
    script_hash = base64.b64encode(hashlib.sha256(_asset("manual.js").encode("utf-8")).digest()).decode()
    csp = f"default-src 'none'; style-src 'unsafe-inline'; script-src 'sha256-{script_hash}'"
    lab = e(sheet["lab"])
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">\n'
        f'<meta http-equiv="Content-Security-Policy" content="{csp}">\n'
        f'<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{lab}: grading by hand</title>\n<style>{_asset('manual.css')}</style></head><body>\n"
        f"<h1>{lab}: answers to grade by hand</h1>\n"
        '<p class="note">Give each answer its points (empty: not graded yet) and, if you like, a comment the '
        f"student will read. Then press <b>Download filled CSV</b> (your browser saves it as {e(csv_name)}) and "
        f"merge it: <code>labkit grade manual-merge {e(table)} {e(csv_name)}</code>. What you type "
        "is kept in this browser until you clear it. This page holds students' work: keep it private.</p>\n"
        + (f'<p class="note">Some submissions could not be read:</p><ul>{problems}</ul>\n' if problems else "")
        + f'<form id="sheet" data-lab="{lab}" data-key="{_sheet_key(sheet)}" data-table="{e(table)}" '
        f'data-csv="{e(csv_name)}" autocomplete="off">\n'
        '<div id="bar"><button type="button" id="download">Download filled CSV</button> '
        '<button type="button" id="forget">Clear entries kept in this browser</button> '
        f'<span id="count">{total} answer(s)</span><span id="status"></span></div>\n'
        + "\n".join(parts)
        + f"\n</form>\n<script>{_asset('manual.js')}</script>\n</body></html>\n")


def write_sheet(solution, table_path, out, max_bytes=None):
    """Write the sheet of ``table_path`` (grades.json or .csv) to ``out`` (``.html`` or ``.csv``).

    Returns ``{"path", "questions", "answers", "problems"}``.

    Raises
    ------
    GradingError
        If the table is not of this lab or of this version of the solution,
        or ``out`` is neither .html nor .csv.
    """
    # lazy: labkit.grading.lab imports nbclient through autotest (grading extra)
    from labkit.grading.lab import Lab
    ext = os.path.splitext(os.fspath(out))[1].lower()
    if ext not in (".html", ".htm", ".csv"):
        raise GradingError(f"--out {out}: use a .html (a page to fill in) or .csv (a spreadsheet) name")
    lab = Lab(solution)
    table = _load(table_path, lab)
    if table.get("solution_sha256") != lab.sha256:
        raise GradingError(f"{table_path} was graded with another version of {lab.path}; grade again "
                           "(labkit grade ... --force) before grading by hand")
    sheet = build_sheet(lab, table, max_bytes)
    if table_path and os.path.abspath(out) in [os.path.abspath(p) for p in _table_paths(table_path)]:
        raise GradingError(f"--out {out} would overwrite the grade table; choose another name")
    csv_name = os.path.splitext(os.path.basename(os.fspath(out)))[0] + ".csv"   # manual.html saves manual.csv
    res.atomic_write(out, sheet_csv(sheet) if ext == ".csv" else sheet_html(sheet, os.fspath(table_path), csv_name))
    return {"path": os.fspath(out), "questions": len(sheet["questions"]),
            "answers": sum(len(q["rows"]) for q in sheet["questions"]), "problems": sheet["problems"]}


# ----------------------------------------------------------------------- merge

def _unsafe(text):
    """Undo :func:`labkit.grading.results.csv_safe`."""
    return text[1:] if text[:1] == "'" and text[1:2] in ("=", "+", "-", "@", "\t", "\r") else text


def _lookup(raw, names):
    """``raw`` as a key of ``names``: as written, else without csv_safe's quote; ``None`` if neither."""
    for cand in (raw, raw.strip(), _unsafe(raw), _unsafe(raw.strip())):
        if cand in names:
            return cand
    return None


def read_sheet(path):
    """The rows of a filled sheet: a list of ``(row_number, {column: text})``.

    ``row_number`` is the row as a spreadsheet numbers it (the header is row
    1). Blank rows are skipped. Column names are matched without regard to
    case or surrounding spaces.

    Raises
    ------
    GradingError
        If the file is missing, not UTF-8 text, not CSV, or lacks the
        ``student``, ``grade_id`` or ``points`` column.
    """
    path = os.fspath(path)
    table = res.read_spreadsheet(path, MAX_SHEET_BYTES)
    if not table:
        raise GradingError(f"{path}: empty; a sheet from 'labkit grade manual' is needed")
    header = [h.strip().lower() for h in table[0]]
    missing = [c for c in ("student", "grade_id", "points") if c not in header]
    if missing:
        raise GradingError(f"{path}: no column {', '.join(missing)} in its first row ({', '.join(table[0][:8])}); "
                           f"the sheet's columns are {', '.join(SHEET_COLUMNS)}")
    rows = []
    for n, row in enumerate(table[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        rows.append((n, {h: (row[i] if i < len(row) else "") for i, h in enumerate(header) if h}))
    return rows


_NUMBER = re.compile(r"[+-]?(?:\d+(?:[.,]\d*)?|[.,]\d+)")


def _number(text):
    text = text.strip()
    if not _NUMBER.fullmatch(text):
        return None
    value = float(text.replace(",", "."))
    return value if math.isfinite(value) else None


def _same_text(a, b):
    norm = lambda t: " ".join(clean_text(t).split())[:30000]
    return norm(a) == norm(b)


def apply_sheet(table, rows, sheet_name="the sheet", table_name="the grade table", lab=None):
    """Merge the rows of :func:`read_sheet` into a copy of ``table``; ``table`` is not changed.

    Returns ``(new_table, info)`` with ``info = {"merged", "changed",
    "blank", "students", "warnings"}``: rows merged, entries whose points or
    comment changed, rows left blank, students with a merged row, and
    warnings (an answer in the sheet that differs from the submission file
    now; read only when ``lab`` is given).

    Raises
    ------
    GradingError
        Naming every bad row; nothing is merged.
    """
    lab_name = table.get("lab")
    qinfo = {q["grade_id"]: q for q in table.get("questions", [])}
    labs = {n: _unsafe(r.get("lab", "").strip()) for n, r in rows if r.get("lab", "").strip()}
    foreign = {n: name for n, name in labs.items() if name != lab_name}
    if foreign and len(foreign) == len(labs):
        raise GradingError(f"{sheet_name} is a sheet of lab {', '.join(sorted(set(map(repr, foreign.values()))))}, "
                           f"but {table_name} holds the grades of {lab_name!r}; nothing was merged")
    subs = table["submissions"]
    errors, seen, blank = [], {}, 0
    for n, r in rows:
        if n in foreign:
            errors.append(f"row {n}: a row of lab {foreign[n]!r}, but {table_name} holds the grades of {lab_name!r}")
            continue
        sid_raw, gid_raw = r.get("student", ""), r.get("grade_id", "")
        pts_raw = r.get("points", "").strip()
        if not sid_raw.strip():
            if pts_raw:
                errors.append(f"row {n} ({gid_raw!r}): points {pts_raw!r} but no student")
            continue  # a model-answer row
        where = f"row {n} (student {sid_raw!r}, {gid_raw!r})"
        sid, gid = _lookup(sid_raw, subs), _lookup(gid_raw, qinfo)
        if sid is None:
            errors.append(f"{where}: no student {sid_raw!r} in {table_name}")
            continue
        if gid is None:
            errors.append(f"{where}: {gid_raw!r} is not a question of {lab_name} "
                          f"(its questions: {', '.join(qinfo)})")
            continue
        if qinfo[gid].get("kind") != "manual":
            errors.append(f"{where}: {gid!r} is scored by its tests, not by hand")
            continue
        rec = subs[sid]
        entry = rec.get("questions", {}).get(gid)
        if rec.get("status") != "graded" or entry is None:
            errors.append(f"{where}: this submission was not graded ({rec.get('status')}); there is no answer to grade")
            continue
        if entry.get("status") not in (PENDING, GRADED_BY_HAND):
            why = " (it is still the untouched stub)" if entry.get("status") == "unanswered" else ""
            errors.append(f"{where}: the answer is {entry.get('status')!r}, not waiting for a person{why}")
            continue
        max_raw = r.get("max_points", "").strip()
        if max_raw:
            mx = _number(max_raw)
            if mx is None or abs(mx - float(entry["max"])) > 1e-9:
                errors.append(f"{where}: max_points {max_raw!r}, but the question is worth "
                              f"{format_points(entry['max'])} in {table_name} (a sheet of another version of the lab?)")
                continue
        if not pts_raw:
            blank += 1
            continue
        pts = _number(pts_raw)
        if pts is None:
            errors.append(f"{where}: points {pts_raw!r} is not a number")
            continue
        if not 0 <= pts <= float(entry["max"]):
            errors.append(f"{where}: points {pts_raw} is not between 0 and {format_points(entry['max'])}")
            continue
        comment = _unsafe(clean_text(r.get("comment", ""))).strip()
        if (sid, gid) in seen:
            first, p0, c0, _ = seen[(sid, gid)]
            if (p0, c0) != (pts, comment):
                errors.append(f"{where}: row {first} gives this answer other points or another comment")
            continue
        seen[(sid, gid)] = (n, pts, comment, _unsafe(r.get("answer", "")))
    if errors:
        shown = errors[:25] + ([f"... and {len(errors) - 25} more"] if len(errors) > 25 else [])
        raise GradingError(f"{sheet_name}: nothing was merged ({table_name} is unchanged); "
                           f"{len(errors)} problem(s):\n  " + "\n  ".join(shown))
    new = copy.deepcopy(table)
    changed, students, warnings = 0, set(), []
    for (sid, gid), (_, pts, comment, _) in seen.items():
        entry = new["submissions"][sid]["questions"][gid]
        before = (entry.get("status"), float(entry.get("score", 0)), entry.get("comment", ""))
        entry.update(score=pts, status=GRADED_BY_HAND, message=comment or GRADED_BY_HAND, comment=comment)
        changed += before != (GRADED_BY_HAND, pts, comment)
        students.add(sid)
    order = [q["grade_id"] for q in table.get("questions", [])]
    for sid in students:  # questions in notebook order (the JSON file keeps them sorted by name)
        rec = new["submissions"][sid]
        qs = rec["questions"]
        rec["questions"] = {**{g: qs[g] for g in order if g in qs}, **{g: e for g, e in qs.items() if g not in order}}
        recount(rec)
    if lab is not None:
        warnings = _answer_drift(lab, new, seen)
    return new, {"merged": len(seen), "changed": changed, "blank": blank, "students": sorted(students),
                 "warnings": warnings}


def _answer_drift(lab, table, seen):
    """Warnings for merged rows whose sheet answer differs from the submission file now."""
    warnings, by_student = [], {}
    for (sid, gid), (n, _, _, answer) in seen.items():
        if answer.strip() and not answer.startswith(_NOTE):
            by_student.setdefault(sid, []).append((n, gid, answer))
    for sid, items in sorted(by_student.items()):
        try:
            now = student_answers(table["submissions"][sid]["path"], [g for _, g, _ in items], lab.stubs)
        except NotebookError as exc:
            warnings.append(f"{sid}: cannot read the submission to compare the answers ({exc})")
            continue
        for n, gid, answer in items:
            if now.get(gid) is not None and not _same_text(answer, now[gid]):
                warnings.append(f"row {n} (student {sid!r}, {gid!r}): the answer on the sheet differs from "
                                f"{table['submissions'][sid]['path']} now (handed in again?); merged anyway: "
                                "check it")
    return warnings


def _lab_for(table, solution):
    """The Lab for titles and answers: ``solution``, else the table's own solution path if unchanged."""
    # lazy: labkit.grading.lab imports nbclient through autotest (grading extra)
    from labkit.grading.lab import Lab
    if solution:
        lab = Lab(solution)
        if lab.name != table.get("lab"):
            raise GradingError(f"{solution} is lab {lab.name!r}; the table holds the grades of {table.get('lab')!r}")
        return lab, None
    path = table.get("solution")
    if path and os.path.isfile(path):
        try:
            lab = Lab(path)
        except (GradingError, NotebookError) as exc:
            return None, f"cannot read the solution {path} ({exc}); titles fall back to grade_ids"
        if lab.sha256 == table.get("solution_sha256"):
            return lab, None
        return None, f"{path} changed since grading; titles fall back to grade_ids (give the solution notebook)"
    return None, (f"the solution {path!r} is not found from here; titles fall back to grade_ids "
                  "(give the solution notebook: labkit grade manual-merge grades.json sheet.csv SOLUTION.ipynb)")


def merge_sheet(table_path, sheet_path, solution=None, feedback=None):
    """Merge a filled sheet into the grade table at ``table_path`` (grades.json or .csv); the API of
    ``labkit grade manual-merge``.

    ``solution`` (optional, else the table's recorded solution path if it is
    unchanged) is used to compare answers and, with ``feedback`` (a folder),
    to title the feedback pages written again for the students merged.

    Returns the ``info`` of :func:`apply_sheet` plus ``"json"``, ``"csv"``
    and ``"feedback"`` (the pages written).

    Raises
    ------
    GradingError
        If the sheet has a bad row (the table is then unchanged), or the
        table or sheet cannot be read.
    """
    csv_path, json_path = _table_paths(table_path)
    if os.path.abspath(sheet_path) in (os.path.abspath(csv_path), os.path.abspath(json_path)):
        raise GradingError(f"{sheet_path} is the grade table itself; give the filled sheet from 'labkit grade manual'")
    table = _load(json_path)
    rows = read_sheet(sheet_path)
    lab, why = _lab_for(table, solution)
    new, info = apply_sheet(table, rows, os.fspath(sheet_path), json_path, lab=lab)
    if why and feedback:
        info["warnings"].insert(0, why)
    res.save_table(new, csv_path, json_path)
    written = []
    if feedback:
        for sid in info["students"]:
            written.append(write_feedback(new["submissions"][sid], feedback, new["lab"], lab=lab))
    info.update(json=json_path, csv=csv_path, feedback=written)
    return info
