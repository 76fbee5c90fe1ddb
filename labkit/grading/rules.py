"""Which format problems stop ``labkit assign`` and ``labkit grade``, and which only warn.

:func:`~labkit.grading.notebook.validate_notebook` reports two kinds of
:class:`~labkit.grading.notebook.Problem`:

- *format problems* (``rule`` None): what nbgrader refuses too, or what
  labkit cannot grade (unbalanced markers, a graded cell without points,
  duplicate grade_ids, a hidden-test region outside a test cell ...). They
  stop ``labkit validate``, ``labkit assign`` and ``labkit grade`` alike.
- *authoring rules* (``rule`` set, :data:`AUTHORING_RULES`): labkit's own
  rules for labs written for labkit, such as the question of a manually
  graded answer in a read-only cell right before it. nbgrader's format
  allows what they forbid, so a course written for nbgrader (its own
  ``nbgrader/docs/source/user_guide/`` course and autograde fixtures, say)
  breaks them without being wrong. ``labkit validate`` refuses them;
  ``labkit assign`` and ``labkit grade`` warn once per rule and notebook
  (an :class:`~labkit.errors.AuthoringWarning` naming the rule and the
  cells) and go on.

One rule is both: a notebook without graded cells is assigned with a
warning (nbgrader releases a header notebook), but there is nothing to
grade against it, so ``labkit grade`` refuses it.
"""

import warnings

from labkit.errors import AuthoringWarning, NotebookError
from labkit.grading import core
from labkit.grading import notebook as nbk

__all__ = ["AUTHORING_RULES", "check_lab"]

#: labkit's authoring rules: name -> what the rule asks for (and why nbgrader's format lets it go)
AUTHORING_RULES = {
    "prompt-before-answer": "the question of a manually graded answer is in a read-only cell right before it, "
                            "since assign blanks the answer cell",
    "kernelspec": "the notebook metadata names a kernel, although labkit runs every notebook in its own Python",
    "grade-id-everywhere": "every cell with nbgrader metadata has a grade_id, where nbgrader needs one only on "
                           "graded, answer, read-only and task cells",
    "points-only-on-graded-cells": "only graded cells carry 'points', which nbgrader ignores elsewhere",
    "graded-cells": "a lab has at least one graded cell",
}

_FATAL_FOR = {"grade": {"graded-cells"}}  # authoring rules that still stop a command


def check_lab(nb, path, command):
    """Stop on ``nb``'s format problems; warn once for each authoring rule it breaks.

    What ``labkit assign`` (``command="assign"``) and ``labkit grade``
    (``command="grade"``) check before they use a solution notebook.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The solution notebook (outputs are tolerated: both commands clear them).
    path : str
        How messages name the notebook.
    command : {"assign", "grade"}
        The command that goes on; ``grade`` also refuses a notebook without graded cells.

    Returns
    -------
    broken : dict
        ``{rule: [Problem, ...]}`` of the authoring rules broken (each warned once).

    Raises
    ------
    NotebookError
        If ``nb`` has a format problem (the message lists every one).

    Warns
    -----
    AuthoringWarning
        Once per authoring rule broken: the rule's name, what it asks for,
        the cells that break it and the first problem in full.

    Examples
    --------
    nbgrader's own fixture notebooks put the question of a hand-graded
    answer anywhere; labkit's rule for its labs wants it right before:

    >>> import warnings
    >>> from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook
    >>> from labkit.grading.rules import check_lab
    >>> ng = lambda gid, **kw: {"nbgrader": {"schema_version": 3, "grade_id": gid, **kw}}
    >>> nb = new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    >>> nb.cells = [new_code_cell("a = 1", metadata=ng("set_a", solution=True)),
    ...             new_markdown_cell("An answer", metadata=ng("baz", grade=True, solution=True, points=2))]
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     broken = check_lab(nb, "p1.ipynb", "grade")
    >>> sorted(broken), len(caught)
    (['prompt-before-answer'], 1)
    >>> print(caught[0].message)
    p1.ipynb breaks labkit's authoring rule 'prompt-before-answer' (...) in cell 2 (baz): labkit validate refuses
    that in a lab written for labkit, but nbgrader's format allows it, so labkit grade goes on. First: the prompt
    of manually graded answer baz must be in a read-only cell before it (...): cell 1 before it is a code cell, ...
    >>> nb.cells[1].metadata.nbgrader["points"] = "two"
    >>> check_lab(nb, "p1.ipynb", "assign")
    Traceback (most recent call last):
    ...
    labkit.errors.NotebookError: p1.ipynb is not a valid lab notebook:
      p1.ipynb: cell 2 (baz): 'points' must be a number >= 0, not 'two'
    """
    if command not in ("assign", "grade"):
        raise ValueError(f"command {command!r}: use 'assign' or 'grade'")
    problems = nbk.validate_notebook(nb, path, outputs=False)
    fatal = [p for p in problems if p.rule is None or p.rule in _FATAL_FOR.get(command, ())]
    if fatal:
        raise NotebookError(f"{path} is not a valid lab notebook:\n  " + "\n  ".join(map(str, fatal)))
    broken = {}
    for p in problems:
        broken.setdefault(p.rule, []).append(p)
    for rule, found in broken.items():
        where = ", ".join(f"cell {core.cell_number(p.cell)}" + (f" ({p.grade_id})" if p.grade_id else "")
                          if p.cell is not None else "the notebook" for p in found)
        warnings.warn(AuthoringWarning(
            f"{path} breaks labkit's authoring rule {rule!r} ({AUTHORING_RULES[rule]}) in {where}: labkit "
            f"validate refuses that in a lab written for labkit, but nbgrader's format allows it, so labkit "
            f"{command} goes on. First: {found[0].message}"), stacklevel=2)
    return broken
