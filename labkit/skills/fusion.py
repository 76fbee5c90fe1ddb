"""Audio-visual fusion of action-group candidates ([DesktopArm] §4.3, eqs 5-7).

Each channel (video, audio) gives its candidates as a list of
:class:`~labkit.skills.matching.Match`, best first: ``VG0, VG1, ...`` and
``AG0, AG1, ...`` (the best and every group above 50 % coverage).

1. **Agreement**: if ``VG0`` and ``AG0`` name the same group, it is the answer.
2. **Eq 5, exact cross matches**: for every ``VGx`` (x >= 1) that is the same
   group as ``AG0`` score ``AG0 x VGx``; for every ``AGy`` (y >= 1) the same as
   ``VG0`` score ``VG0 x AGy`` (coverages multiplied, the two channels weighted
   equally); ``FG`` is the group with the largest score.
3. **Eqs 6-7, similarity search** when no such pair exists:
   ``FQ(x, y) = AGx x VGy x Fit(AGx, VGy)`` over all pairs, where Fit is the
   coverage between the two groups' primitive sequences; of the best pair,
   ``FFG`` is the group with the larger coverage in its own channel (the one
   "closest to the original primitive sequence"), ties going to the group
   whose coverage averaged over both recognised sequences is larger.

The paper leaves "similarity 100 %" undefined for two *different* group
names; labkit reads it as: the same group (identical primitive sequence).
"""

from dataclasses import dataclass, field

from labkit.errors import InputError
from labkit.skills.library import TASKS
from labkit.skills.matching import Match, coverage

__all__ = ["FusionResult", "fuse"]


@dataclass(frozen=True)
class FusionResult:
    """The fused action group, the rule that chose it and its score.

    Parameters
    ----------
    group : str or None
        The chosen action group; None when neither channel has a candidate.
    rule : str
        What decided: ``"agree"`` (step 1), ``"eq5"``, ``"eq6-7"``, ``"single"`` (only one channel
        had candidates) or ``"none"``.
    score : float
        The deciding rule's score of ``group`` (a product of coverages, in [0, 1]).
    candidates : dict, optional
        Every score the deciding rule computed: group -> score, or for ``"eq6-7"``
        ``"audio_group|video_group"`` -> FQ of that pair.

    Examples
    --------
    >>> from labkit.skills import Match, fuse
    >>> res = fuse([Match("task1", 0.75)], [Match("task1", 0.8)])
    >>> res.group, res.rule, round(res.score, 3)
    ('task1', 'agree', 0.6)
    """

    group: str | None
    rule: str                # "agree", "eq5", "eq6-7", or "none"
    score: float
    candidates: dict = field(default_factory=dict)  # group -> score of the deciding rule


def _check(cands, name):
    if any(not isinstance(c, Match) for c in cands):
        raise InputError(f"{name} candidates must be labkit.skills.Match objects (group, coverage)")
    return list(cands)


def fuse(video, audio, library=None, video_seq=None, audio_seq=None):
    """Fuse the two channels' candidate lists into one action group (the module docstring's eqs 5-7).

    Parameters
    ----------
    video, audio : list of Match
        Each channel's candidates, best first (as from :func:`match_groups`).
    library : dict name -> primitive sequence, optional
        For Fit in eqs 6-7, holding every candidate's group (Table 5's tasks by default).
    video_seq, audio_seq : sequence of int, optional
        The recognised primitive sequences, used only to break a tie in eq 7.

    Returns
    -------
    FusionResult

    Raises
    ------
    InputError
        If a candidate is not a :class:`~labkit.skills.Match`, or eqs 6-7 need a group that is not
        in ``library``.

    Examples
    --------
    Video's second candidate is audio's best: eq 5 scores it 0.9 x 0.7.

    >>> from labkit.skills import Match, fuse
    >>> video = [Match("task3", 0.8), Match("task4", 0.7)]
    >>> audio = [Match("task4", 0.9), Match("task1", 0.6)]
    >>> res = fuse(video, audio)
    >>> res.group, res.rule, round(res.score, 3)
    ('task4', 'eq5', 0.63)

    No cross match: eq 6 weighs the pair by Fit(task9, task1) = LCS 3 / 5 = 0.6, and
    eq 7 keeps the group with the larger coverage in its own channel (audio's 0.8).

    >>> res = fuse([Match("task1", 0.75)], [Match("task9", 0.8)])
    >>> res.group, res.rule, round(res.score, 3)
    ('task9', 'eq6-7', 0.36)
    """
    library = TASKS if library is None else library
    video, audio = _check(video, "video"), _check(audio, "audio")
    if not video and not audio:
        return FusionResult(None, "none", 0.0)
    if not video or not audio:  # one channel heard nothing: take the other's best
        best = (video or audio)[0]
        return FusionResult(best.group, "single", best.coverage, {best.group: best.coverage})
    VG0, AG0 = video[0], audio[0]
    if VG0.group == AG0.group:
        return FusionResult(VG0.group, "agree", VG0.coverage * AG0.coverage,
                            {VG0.group: VG0.coverage * AG0.coverage})
    scores = {}
    for VGx in video[1:]:
        if VGx.group == AG0.group:
            scores[AG0.group] = max(scores.get(AG0.group, 0.0), AG0.coverage * VGx.coverage)
    for AGy in audio[1:]:
        if AGy.group == VG0.group:
            scores[VG0.group] = max(scores.get(VG0.group, 0.0), VG0.coverage * AGy.coverage)
    if scores:
        best = max(scores, key=lambda g: (scores[g], g == AG0.group))
        return FusionResult(best, "eq5", scores[best], scores)
    for m in video + audio:
        if m.group not in library:
            raise InputError(f"group {m.group!r} is not in the action-group library")
    best_pair, best_fq = None, -1.0
    pair_scores = {}
    for AGx in audio:
        for VGy in video:
            fq = AGx.coverage * VGy.coverage * coverage(library[AGx.group], library[VGy.group])  # eq 6
            pair_scores[(AGx.group, VGy.group)] = fq
            if fq > best_fq:
                best_pair, best_fq = (AGx, VGy), fq
    AGx, VGy = best_pair
    if AGx.coverage != VGy.coverage:
        chosen = AGx if AGx.coverage > VGy.coverage else VGy
    else:
        def both(m):
            seqs = [s for s in (video_seq, audio_seq) if s is not None]
            return sum(coverage(s, library[m.group]) for s in seqs) / max(len(seqs), 1)
        chosen = AGx if both(AGx) >= both(VGy) else VGy
    return FusionResult(chosen.group, "eq6-7", best_fq,
                        {f"{a}|{v}": s for (a, v), s in pair_scores.items()})
