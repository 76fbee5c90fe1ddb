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
    """Length of the longest common subsequence of sequences ``a`` and ``b``."""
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
    """Coverage in [0, 1] of ``group`` by the ``recognised`` sequence (see module docstring)."""
    r, g = tuple(recognised), tuple(group)
    if not r or not g:
        return 0.0
    return lcs_length(r, g) / max(len(r), len(g))


@dataclass(frozen=True)
class Match:
    """A candidate action group and its coverage."""

    group: str
    coverage: float


def match_groups(recognised, library=None, threshold=0.5):
    """Candidate groups for a recognised sequence, best first ([DesktopArm] §4.1).

    Returns the best group (``ACT_G0``) and every other group whose coverage
    exceeds ``threshold``; ties are broken by the library's order. An empty
    recognition returns an empty list.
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
