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

__all__ = ["simulate_channel", "simulate_table8", "Table8Result", "score_trial", "run_real"]


def simulate_channel(sequence, accuracy, rng, miss_share=0.5):
    """A noisy recognition of ``sequence``: each primitive kept, missed or confused (seeded by ``rng``)."""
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
    """Accuracies of video, audio and fusion over the trials (fractions in [0, 1])."""

    trials: int
    group: dict            # channel -> group accuracy
    primitive: dict        # channel -> primitive accuracy (LCS / true length)
    rules: dict = field(default_factory=dict)  # fusion rule -> how often it decided

    def table(self):
        """The result as a small text table."""
        rows = ["channel   group acc.   primitive acc."]
        for c in ("video", "audio", "fusion"):
            rows.append(f"{c:8s}  {100 * self.group[c]:9.1f} %  {100 * self.primitive[c]:12.1f} %")
        return "\n".join(rows)


def score_trial(truth, video_seq, audio_seq, library=None):
    """``(group_correct, primitive_acc, fusion_result)`` of one trial, per channel (video, audio, fusion)."""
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
    """Seeded simulation of Table 8 (see the module docstring). Returns :class:`Table8Result`."""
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

    Returns ``(Table8Result, rows)`` with a row per demonstration: task, the
    recognised video and audio sequences and the fused group.
    """
    from labkit.skills.recognition import Segmenter
    from labkit.skills.tts import RATES, VOICES, say_sequence
    from labkit.skills.video import make_demonstration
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
