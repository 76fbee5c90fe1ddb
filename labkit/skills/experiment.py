"""The shape of [DesktopArm]'s Table 8: audio-visual fusion against each channel alone.

The paper teaches 28 demonstrations of four tasks and counts, per channel,
the primitives recognised correctly (video 76-89 %, audio 80-93 %, fusion
5-7 points better). :func:`simulate_table8` repeats the experiment over many
seeded trials with simulated recognisers: each channel gets a correct-rate
drawn from the paper's range and, for every primitive actually performed,
either reports it (with that probability), misses it, or confuses it with
another primitive (``miss_share`` of the errors are misses). Each channel's
sequence is matched to the library (:func:`~labkit.skills.match_groups`), the
two candidate lists are fused (:func:`~labkit.skills.fuse`, eqs 5-7), and the
result is scored two ways:

* **group accuracy**: the fraction of trials whose chosen action group is the
  task performed (a channel alone chooses its best match ``VG0``/``AG0``);
* **primitive accuracy** (Table 8's measure): LCS of the output and the true
  sequence over the true length, where a channel's output is its recognised
  sequence and fusion's output is the fused group's sequence.

:func:`run_real` does the same with the real recognisers: synthetic video
segmented and classified by :class:`~labkit.skills.recognition.Segmenter`,
espeak-ng speech spotted by :class:`~labkit.skills.speech.KeywordSpotter`.
"""

from dataclasses import dataclass, field

import numpy as np

from labkit.errors import InputError
from labkit.skills.fusion import fuse
from labkit.skills.library import PRIMITIVES, TASKS
from labkit.skills.matching import lcs_length, match_groups
from labkit.skills.recognition import Segmenter
from labkit.skills.tts import RATES, VOICES, say_sequence
from labkit.skills.video import make_demonstration

__all__ = ["simulate_channel", "simulate_table8", "Table8Result", "score_trial", "run_real"]


def simulate_channel(sequence, accuracy, rng, miss_share=0.5):
    """A noisy recognition of ``sequence``: each primitive kept, missed or confused.

    Parameters
    ----------
    sequence : sequence of int
        The primitives actually performed (Table 4 numbers).
    accuracy : float
        Probability in [0, 1] that a primitive is reported correctly.
    rng : numpy.random.Generator
        Source of randomness; it is advanced.
    miss_share : float, optional
        Share of the errors that are misses (dropped); the rest are confusions with another
        primitive drawn uniformly.

    Returns
    -------
    list of int
        The recognised sequence (shorter than ``sequence`` by the misses).

    Examples
    --------
    Task 2 of Table 5 seen by a 60 % recogniser: one of 8 and 4 is missed, the other
    confused with 10 (a perfect one gives the sequence back):

    >>> import numpy as np
    >>> from labkit.skills import simulate_channel
    >>> simulate_channel([1, 7, 8, 4, 9], 0.6, np.random.default_rng(2))
    [1, 7, 10, 9]
    >>> simulate_channel([1, 7, 8, 4, 9], 1.0, np.random.default_rng(2))
    [1, 7, 8, 4, 9]
    """
    if not 0 <= accuracy <= 1:
        raise InputError(f"accuracy must be in [0, 1]; got {accuracy}")
    out = []
    others = {p: [q for q in PRIMITIVES if q != p] for p in PRIMITIVES}
    for p in sequence:
        if rng.random() < accuracy:
            out.append(p)
        elif rng.random() >= miss_share:
            out.append(int(rng.choice(others[p])))
    return out


@dataclass
class Table8Result:
    """Accuracies of video, audio and fusion over the trials, fractions in [0, 1].

    Parameters
    ----------
    trials : int
        Number of demonstrations.
    group : dict of str to float
        ``"video"``, ``"audio"``, ``"fusion"`` -> fraction of trials whose chosen action group is
        the task performed.
    primitive : dict of str to float
        The same channels -> mean LCS(output, truth) / len(truth) (Table 8's measure).
    rules : dict of str to int, optional
        Fusion rule (``"agree"``, ``"eq5"``, ``"eq6-7"``, ...) -> how many trials it decided.

    Examples
    --------
    >>> from labkit.skills import simulate_table8
    >>> res = simulate_table8(trials=100, seed=0, tasks=["task1", "task2", "task3", "task4"])
    >>> res.trials, sum(res.rules.values())
    (100, 100)
    >>> res.primitive["fusion"] > max(res.primitive["video"], res.primitive["audio"])
    True
    """

    trials: int
    group: dict            # channel -> group accuracy
    primitive: dict        # channel -> primitive accuracy (LCS / true length)
    rules: dict = field(default_factory=dict)  # fusion rule -> how often it decided

    def table(self):
        """A text table: per channel, group and primitive accuracy in %.

        Examples
        --------
        >>> from labkit.skills import Table8Result
        >>> res = Table8Result(10, {"video": 0.8, "audio": 0.9, "fusion": 1.0},
        ...                    {"video": 0.76, "audio": 0.85, "fusion": 0.95})
        >>> print(res.table())
        channel   group acc.   primitive acc.
        video          80.0 %          76.0 %
        audio          90.0 %          85.0 %
        fusion        100.0 %          95.0 %
        """
        rows = ["channel   group acc.   primitive acc."]
        for c in ("video", "audio", "fusion"):
            rows.append(f"{c:8s}  {100 * self.group[c]:9.1f} %  {100 * self.primitive[c]:12.1f} %")
        return "\n".join(rows)


def score_trial(truth, video_seq, audio_seq, library=None):
    """``(group_correct, primitive_acc, fusion_result)`` of one trial, per channel (video, audio, fusion).

    Parameters
    ----------
    truth : str
        Name of the task performed, a key of ``library`` (KeyError otherwise).
    video_seq, audio_seq : sequence of int
        The primitive sequences the video and the audio channel recognised.
    library : dict of str to sequence of int, optional
        Action groups by name; Table 5's :data:`~labkit.skills.TASKS` by default.

    Returns
    -------
    group_correct : dict of str to bool
        ``"video"``, ``"audio"``, ``"fusion"`` -> whether that channel's chosen group is ``truth``.
    primitive_acc : dict of str to float
        The same channels -> LCS(output, true sequence) / its length.
    fusion_result : FusionResult
        What :func:`~labkit.skills.fuse` decided.

    Examples
    --------
    Task 1 (1, 4, 2, 9): video misses the shake, audio hears a spurious stir;
    fusion still picks task 1 and so scores every primitive:

    >>> from labkit.skills import score_trial
    >>> group, prim, fused = score_trial("task1", [1, 4, 9], [1, 4, 2, 3, 9])
    >>> group
    {'video': True, 'audio': True, 'fusion': True}
    >>> prim
    {'video': 0.75, 'audio': 1.0, 'fusion': 1.0}
    >>> fused.group, fused.rule
    ('task1', 'agree')
    """
    library = TASKS if library is None else library
    true_seq = library[truth]
    mv, ma = match_groups(video_seq, library), match_groups(audio_seq, library)
    f = fuse(mv, ma, library, video_seq=video_seq, audio_seq=audio_seq)
    n = len(true_seq)
    group = {"video": bool(mv) and mv[0].group == truth, "audio": bool(ma) and ma[0].group == truth,
             "fusion": f.group == truth}
    prim = {"video": lcs_length(video_seq, true_seq) / n, "audio": lcs_length(audio_seq, true_seq) / n,
            "fusion": lcs_length(library[f.group], true_seq) / n if f.group else 0.0}
    return group, prim, f


def simulate_table8(trials=2000, seed=0, video=(0.76, 0.89), audio=(0.80, 0.93), miss_share=0.5, tasks=None,
                    library=None):
    """Seeded simulation of Table 8 (the module docstring's).

    Parameters
    ----------
    trials : int, optional
        Number of simulated demonstrations.
    seed : int, optional
        Seeds the task drawn per trial, the channels' accuracies and their errors.
    video, audio : (float, float), optional
        Range of each channel's correct-rate, drawn uniformly per trial ([DesktopArm]
        Table 8: video 76-89 %, audio 80-93 %).
    miss_share : float, optional
        As for :func:`simulate_channel`.
    tasks : sequence of str, optional
        The tasks to draw from (default: every task of ``library``; none is an InputError).
    library : dict of str to sequence of int, optional
        Action groups by name; Table 5's :data:`~labkit.skills.TASKS` by default.

    Returns
    -------
    Table8Result

    Examples
    --------
    The four tasks the paper demonstrates; fusion beats both channels, as in Table 8:

    >>> from labkit.skills import simulate_table8
    >>> res = simulate_table8(trials=200, seed=0, tasks=["task1", "task2", "task3", "task4"])
    >>> print(res.table())
    channel   group acc.   primitive acc.
    video          93.5 %          83.7 %
    audio          93.0 %          84.8 %
    fusion         97.5 %          99.1 %
    """
    library = TASKS if library is None else library
    names = list(library) if tasks is None else list(tasks)
    if not names:
        raise InputError("no tasks to simulate")
    rng = np.random.default_rng(seed)
    g = {c: 0 for c in ("video", "audio", "fusion")}
    p = {c: 0.0 for c in g}
    rules = {}
    for _ in range(int(trials)):
        truth = names[int(rng.integers(len(names)))]
        av, aa = rng.uniform(*video), rng.uniform(*audio)
        rv = simulate_channel(library[truth], av, rng, miss_share)
        ra = simulate_channel(library[truth], aa, rng, miss_share)
        gr, pr, f = score_trial(truth, rv, ra, library)
        for c in g:
            g[c] += gr[c]
            p[c] += pr[c]
        rules[f.rule] = rules.get(f.rule, 0) + 1
    n = max(int(trials), 1)
    return Table8Result(int(trials), {c: v / n for c, v in g.items()}, {c: v / n for c, v in p.items()}, rules)


def run_real(tasks, recognizer, spotter, seed=0, voices=None, rates=None, snr_db=(None, 20), size=64):
    """Table 8 with the real recognisers: one synthetic demonstration per task (video + espeak speech).

    Parameters
    ----------
    tasks : sequence of str
        Task names of Table 5 (keys of :data:`~labkit.skills.TASKS`), one demonstration each.
    recognizer : TwoStreamRecognizer
        A fitted video recognizer (segmented by :class:`~labkit.skills.Segmenter`).
    spotter : KeywordSpotter
        The speech keyword spotter.
    seed : int, optional
        Seeds every demonstration's video and speech.
    voices, rates, snr_db : sequence, optional
        The espeak-ng voices, speaking rates (words per minute) and speech SNRs (dB, None: clean),
        each used in turn (default :data:`~labkit.skills.tts.VOICES`, :data:`~labkit.skills.tts.RATES`).
    size : int, optional
        Video frame size in pixels.

    Returns
    -------
    result : Table8Result
    rows : list of dict
        Per demonstration: ``task``, the recognised ``video`` and ``audio`` sequences, the
        ``fused`` group and its ``rule``.
    """
    voices, rates = voices or VOICES, rates or RATES
    rng = np.random.default_rng(seed)
    g = {c: 0 for c in ("video", "audio", "fusion")}
    p = {c: 0.0 for c in g}
    rows, rules = [], {}
    seg = Segmenter(recognizer)
    for k, truth in enumerate(tasks):
        seq = TASKS[truth]
        demo = make_demonstration(seq, seed=int(rng.integers(2 ** 31)), size=size)
        rv = [s.primitive for s in seg.segment(demo.frames)]
        noise = snr_db[k % len(snr_db)]
        audio, sr, _ = say_sequence(seq, voices[k % len(voices)], rates[k % len(rates)], snr_db=noise,
                                    seed=int(rng.integers(2 ** 31)))
        ra = spotter.sequence(audio, sr)
        gr, pr, f = score_trial(truth, rv, ra)
        for c in g:
            g[c] += gr[c]
            p[c] += pr[c]
        rules[f.rule] = rules.get(f.rule, 0) + 1
        rows.append(dict(task=truth, video=rv, audio=ra, fused=f.group, rule=f.rule))
    n = max(len(tasks), 1)
    return Table8Result(len(tasks), {c: v / n for c, v in g.items()}, {c: v / n for c, v in p.items()}, rules), rows
