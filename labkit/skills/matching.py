"""Matching a recognised primitive sequence to action groups ([DesktopArm] §4.1-4.2).

The paper gives each candidate action group a *coverage* and keeps the best
group and every other group above 50 %, without defining coverage. labkit
defines it as

    coverage(r, g) = LCS(r, g) / max(len(r), len(g))

with LCS the longest common subsequence: order matters (a task is a sequence),
a missed primitive and a spurious one both cost, a short group contained in a
long recognition (Table 5's task 12 ⊂ many) does not score 100 %, and coverage
is 1 exactly when the sequences are identical. Where recognition and group
have the same length (Table 7's tasks 1-4, 9, 12) it is the fraction of the
group recognised in order, as the paper's percentages read.
"""

from dataclasses import dataclass

import numpy as np

from labkit.errors import InputError
from labkit.skills.library import TASKS, check_sequence

__all__ = ["lcs_length", "coverage", "Match", "match_groups"]


def lcs_length(a, b):
    """Length of the longest common subsequence of ``a`` and ``b`` (order kept, gaps allowed).

    Parameters
    ----------
    a, b : sequence
        Comparable items (primitive numbers, characters, ...); either may be empty.

    Returns
    -------
    int
        0 when either is empty.

    Examples
    --------
    The textbook pair (Cormen et al.) has LCS ``"BCBA"``, length 4:

    >>> from labkit.skills import lcs_length
    >>> lcs_length("ABCBDAB", "BDCABA")
    4
    >>> lcs_length([1, 4, 2, 9], [1, 2, 9])   # task 1 with titration (4) missed
    3
    """
    a, b = list(a), list(b)
    if not a or not b:
        return 0
    prev = np.zeros(len(b) + 1, dtype=int)
    bb = np.array(b)
    for x in a:
        cur = np.zeros_like(prev)
        eq = bb == x
        for j in range(1, len(b) + 1):  # short sequences (<= ~20): plain dynamic programme
            cur[j] = prev[j - 1] + 1 if eq[j - 1] else max(prev[j], cur[j - 1])
        prev = cur
    return int(prev[-1])


def coverage(recognised, group):
    """Coverage in [0, 1] of ``group`` by the ``recognised`` sequence (the module docstring's formula).

    Parameters
    ----------
    recognised : sequence of int
        The recognised primitive numbers, in order.
    group : sequence of int
        An action group's primitive sequence (e.g. a value of :data:`~labkit.skills.TASKS`).

    Returns
    -------
    float
        0.0 when either is empty.

    Examples
    --------
    >>> from labkit.skills import TASKS, coverage
    >>> TASKS["task1"]
    (1, 4, 2, 9)
    >>> coverage([1, 4, 2, 9], TASKS["task1"])
    1.0
    >>> coverage([1, 4, 9], TASKS["task1"])   # one primitive missed: 3 of 4
    0.75
    >>> coverage([1, 4, 9, 2], TASKS["task1"])   # same primitives, wrong order
    0.75
    """
    r, g = tuple(recognised), tuple(group)
    if not r or not g:
        return 0.0
    return lcs_length(r, g) / max(len(r), len(g))


@dataclass(frozen=True)
class Match:
    """A candidate action group and its coverage.

    Parameters
    ----------
    group : str
        Name of the action group in the library (e.g. ``"task1"``).
    coverage : float
        Its :func:`coverage` by the recognised sequence.

    Examples
    --------
    >>> from labkit.skills import Match, match_groups
    >>> best = match_groups([1, 4, 2, 9])[0]
    >>> best
    Match(group='task1', coverage=1.0)
    >>> best == Match("task1", 1.0)
    True
    """

    group: str
    coverage: float


def match_groups(recognised, library=None, threshold=0.5):
    """Candidate groups for a recognised sequence, best first ([DesktopArm] §4.1).

    The best group (``ACT_G0``), then every other whose coverage exceeds ``threshold``; ties go to
    the library's order.

    Parameters
    ----------
    recognised : sequence of int
        The recognised primitive numbers (Table 4, 1-10), in order; InputError for any other number.
    library : dict of str to sequence of int, optional
        Action groups by name, not empty; Table 5's :data:`~labkit.skills.TASKS` by default.
    threshold : float, optional
        The paper's 50 %.

    Returns
    -------
    list of Match
        ``[ACT_G0, ACT_G1, ...]``; empty for an empty recognition.

    Examples
    --------
    Task 1 of Table 5 recognised with titration (4) missed:

    >>> from labkit.skills import match_groups
    >>> for m in match_groups([1, 2, 9]):
    ...     print(m.group, round(m.coverage, 3))
    task1 0.75
    task12 0.667
    """
    library = TASKS if library is None else library
    if not library:
        raise InputError("the action-group library is empty")
    r = check_sequence(recognised, "recognised")
    if not r:
        return []
    scored = [Match(name, coverage(r, seq)) for name, seq in library.items()]
    order = sorted(range(len(scored)), key=lambda i: (-scored[i].coverage, i))
    best = scored[order[0]]
    return [best] + [scored[i] for i in order[1:] if scored[i].coverage > threshold]
