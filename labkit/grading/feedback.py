"""Per-student feedback files (``labkit grade --feedback DIR``).

One self-contained HTML page per student: each question's points, its status
and, for a failed check, the error it raised (``AssertionError: <message>``).
Only the error line is shown, never the traceback: a traceback would print
the hidden tests' source.
"""

import html
import os

from labkit.grading.results import atomic_write

__all__ = ["feedback_html", "feedback_name", "write_feedback"]

_STYLE = ("body{font-family:sans-serif;max-width:50em;margin:2em auto}"
          "table{border-collapse:collapse;width:100%}td,th{border:1px solid #ccc;padding:.3em .6em;text-align:left}"
          ".passed{background:#e6f4ea}.failed{background:#fce8e6}.partial{background:#fef7e0}"
          ".manual{background:#e8f0fe}")


def _pts(x):
    return f"{float(x):g}"


def feedback_html(rec, lab_name):
    """The HTML text of one student's feedback (``rec``: a grade-table record)."""
    e = html.escape
    rows = []
    for gid, q in rec["questions"].items():
        css = {"passed": "passed", "partial": "partial", "needs manual grading": "manual"}.get(q["status"], "failed")
        rows.append(f'<tr class="{css}"><td>{e(gid)}</td><td>{_pts(q["score"])} / {_pts(q["max"])}</td>'
                    f'<td>{e(q["status"])}</td><td>{e(q.get("message", ""))}</td></tr>')
    notes = "".join(f"<li>{e(n)}</li>" for n in rec.get("notes", []))
    if rec.get("integrity"):
        notes = f"<li><b>{e(rec['integrity'])}</b></li>" + notes if rec["integrity"] not in str(rec.get("notes")) \
            else notes
    manual = ""
    if rec.get("needs_manual"):
        manual = (f"<p>{len(rec['needs_manual'])} answer(s) will be graded by a person "
                  f"(up to {_pts(rec['manual_max'])} points in all); they count 0 until then.</p>")
    return (f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>{e(lab_name)}: {e(rec["student"])}</title>'
            f"<style>{_STYLE}</style></head><body>\n"
            f"<h1>{e(lab_name)}: feedback for {e(rec['student'])}</h1>\n"
            f"<p><b>Score: {_pts(rec['score'])} / {_pts(rec['max_score'])}</b> ({e(rec['status'])})</p>\n{manual}\n"
            "<table><tr><th>question</th><th>points</th><th>status</th><th>message</th></tr>\n"
            + "\n".join(rows) + "\n</table>\n"
            + (f"<h2>Notes</h2><ul>{notes}</ul>\n" if notes else "")
            + "</body></html>\n")


def feedback_name(student):
    """The file name of a student's page: the id, with anything a file name cannot hold as ``_``."""
    name = "".join(c if c.isprintable() and c not in '/\\:' else "_" for c in str(student))[:200]
    return (name if name.strip(". ") else "_" + name) + ".html"


def write_feedback(rec, folder, lab_name):
    """Write ``<folder>/<student>.html``; returns its path."""
    path = os.path.join(folder, feedback_name(rec["student"]))
    atomic_write(path, feedback_html(rec, lab_name))
    return path
