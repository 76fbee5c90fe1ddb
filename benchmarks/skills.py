"""Skill acquisition ([DesktopArm] §4): keyword accuracy, motion recognition, fusion (Table 8), latency.

    .venv/bin/python benchmarks/skills.py [--quick] [--seed 0] [--trials 3000]

Measures, on this machine:

1. keyword accuracy of the pocketsphinx spotter (grammar mode; kws and lm
   modes for comparison) on espeak-ng speech: every primitive's phrases, six
   voices, three speaking rates, clean and with white noise at 20 dB SNR. A
   keyword counts when the right primitive is found overlapping its sentence;
   false alarms are counted separately;
1b. free instructions with fillers and pronouns ("Okay, take the glass rod.
   Stir it. Place the test tube back."), two sets reported apart: the tuning
   set (``labkit/skills/data/free_sentences.txt``, 48 sentences, on which the
   free mode's settings were chosen) and the held-out set
   (``free_sentences_heldout.txt``, 51, used for no choice). Each sentence is
   spoken in three of fifteen voice x rate pairs (five voices, 130/160/190
   words/min), clean and at 20 dB SNR, and decoded by every recogniser:
   keyword recall (in-order matches, LCS, over all keywords) and exact
   sequences, with the fixed phrases and with the instruction rules
   (labkit.skills.commands) reading the same transcript; free mode per voice;
   free mode with ``open_vocabulary`` (free+open) and with the US dictionary
   alone (free-us, no British variants; ``--modes``) beside it, and the free modes on twelve
   off-task remarks ("Wait a moment, please."): utterances heard as commands;
2. motion recognition accuracy on held-out synthetic clips: appearance
   stream, motion stream and fused (training and test clips from different
   seeds);
3. the simulated Table 8 experiment (video 76-89 %, audio 80-93 % correct);
4. the same with the real recognisers on synthetic demonstrations of the
   twelve tasks (video + espeak speech);
5. per-primitive recognition latency (paper, Raspberry Pi 4: about 0.59 s
   video, 0.82 s speech).
"""

import argparse
import os
import platform
import sys
import time


sys.path.insert(0, os.path.join(os.path.dirname(__file__), os.pardir))

import numpy as np  # noqa: E402

from labkit.skills import PRIMITIVES, TASKS, KeywordSpotter, TwoStreamRecognizer, espeak_available  # noqa: E402
from labkit.skills.audio import to_model_rate  # noqa: E402
from labkit.skills.commands import command_sequence, load_free_sentences, timed_command_hits  # noqa: E402
from labkit.skills.experiment import run_real, simulate_table8  # noqa: E402
from labkit.skills.keywords import SPOKEN_PHRASES  # noqa: E402
from labkit.skills.matching import lcs_length  # noqa: E402
from labkit.skills.speech import hits_from_words  # noqa: E402
from labkit.skills.tts import RATES, VOICES, add_noise, say_sequence, synthesise  # noqa: E402
from labkit.skills.video import make_dataset  # noqa: E402


def score_hits(truth, hits, slack=0.2):
    """(correct, false alarms): truth keywords found (same primitive, overlapping in time)."""
    used, ok = set(), 0
    for k in truth:
        m = [i for i, h in enumerate(hits) if i not in used and h.primitive == k.primitive
             and h.start < k.end + slack and h.end > k.start - slack]
        if m:
            used.add(m[0])
            ok += 1
    return ok, len(hits) - len(used)


def keyword_benchmark(mode, voices, rates, snrs, seed):
    sp = KeywordSpotter(mode=mode)
    ok = n = fa = 0
    per_voice = {}
    t_total, n_calls = 0.0, 0
    prims = list(PRIMITIVES)
    for vi, v in enumerate(voices):
        vo = vn = 0
        for r in rates:
            for si, snr in enumerate(snrs):
                for phrase in range(max(len(p) for p in SPOKEN_PHRASES.values())):
                    x, sr, truth = say_sequence(prims, v, r, snr_db=snr, seed=seed + 1000 * vi + 10 * r + si,
                                                phrase=phrase)
                    t = time.perf_counter()
                    hits = sp.recognise(x, sr)
                    t_total += time.perf_counter() - t
                    n_calls += len(truth)
                    k, f = score_hits(truth, hits)
                    ok, n, fa, vo, vn = ok + k, n + len(truth), fa + f, vo + k, vn + len(truth)
        per_voice[v] = vo / vn
    return ok / n, fa, n, per_voice, t_total / max(n_calls, 1)


FREE_VOICES = ("en-us", "en-us+klatt", "en-gb-x-rp", "en-us+f2", "en+m1")
FREE_RATES = (130, 160, 190)


def free_clips(sentences, per_sentence, snrs, seed):
    """``[(truth, voice, rate, snr, int16 16 kHz audio, j), ...]``: each sentence in ``per_sentence`` voice x rate
    pairs (j-th of them; spread over the grid so every pair is used), with 0.4 s of silence either side."""
    grid = [(v, r) for v in FREE_VOICES for r in FREE_RATES]
    step = max(1, len(grid) // per_sentence)
    out = []
    for i, (truth, text) in enumerate(sentences):
        for j in range(per_sentence):
            v, r = grid[(i + j * step) % len(grid)]
            x, sr = synthesise(text, v, r)
            pad = np.zeros(int(0.4 * sr), np.int16)
            x = to_model_rate(np.concatenate([pad, x, pad]), sr)
            for snr in snrs:
                y = add_noise(x, snr, seed=seed + 100 * i + j) if snr is not None else x
                out.append((truth, v, r, snr, y, j))
    return out


#: the free-mode recognisers measure 1b can run: the default, with the open vocabulary, and with the US dictionary
#: alone (without the RP variants)
FREE_VARIANTS = {"free": {"mode": "free"}, "free+open": {"mode": "free", "open_vocabulary": True},
                 "free-us": {"mode": "free", "rp_pronunciations": False}}


def free_benchmark(mode, clips):
    """{(snr, reader, voice or "all"): [recall hits, exact, extra, n_keywords, n_sentences]}, decode time per clip."""
    sp = KeywordSpotter(**FREE_VARIANTS[mode]) if mode in FREE_VARIANTS else KeywordSpotter(mode=mode)
    sp.decoder()
    acc, t_total = {}, 0.0
    for truth, voice, _, snr, x, _ in clips:
        t = time.perf_counter()
        words = sp.transcribe(x, 16000)
        t_total += time.perf_counter() - t
        for reader, got in (("phrases", hits_from_words(words)), ("rules", timed_command_hits(words))):
            seq = [h.primitive for h in got]
            m = lcs_length(truth, seq)
            for v in ("all", voice):
                a = acc.setdefault((snr, reader, v), [0, 0, 0, 0, 0])
                a[0] += m
                a[1] += tuple(seq) == tuple(truth)
                a[2] += len(seq) - m
                a[3] += len(truth)
                a[4] += 1
    return acc, t_total / max(1, len(clips))


#: off-task speech around the robot, naming no primitive (written with the open vocabulary, before any run on them)
OFF_TASK = ("Could you tell me what time it is?", "Alright, I think we are done for today.", "Wait a moment, please.",
            "Did anyone see where I left my notebook?", "The results look good so far.",
            "Let me check the camera first.", "Hmm, that was not what I expected.", "Is the robot still connected?",
            "We should write this down in the report.", "Thank you, that will be all.",
            "Can somebody open the window?", "I will be back in five minutes.")

#: the free-sentence sets: name, load_free_sentences(held_out=...), offset of the noise seeds
FREE_SETS = (("tuning", False, 0), ("held-out", True, 5000))


def _cell(a):
    ok, ex, extra, n, m = a
    return f"{100 * ok / n:.1f} % / {100 * ex / m:.1f} %", f"({extra} extra)"


def _passes(acc, v="all"):
    return all(acc[snr, "rules", v][0] >= 0.90 * acc[snr, "rules", v][3]
               and acc[snr, "rules", v][1] >= 0.75 * acc[snr, "rules", v][4] for snr in (None, 20))


def free_rows(q, seed, modes=("free", "free+open", "grammar", "kws", "lm")):
    """Table rows of measure 1b (free instructions, every recogniser, tuning and held-out set)."""
    if not espeak_available():
        return [("free sentences", "skipped: espeak-ng not installed", ">= 90 % / >= 75 %", "-")]
    rows = []
    for set_name, held_out, offset in FREE_SETS:
        sentences = load_free_sentences(held_out)
        n_text = sum(len(t) for t, _ in sentences)
        text_ok = sum(lcs_length(t, command_sequence(s)) for t, s in sentences)
        text_ex = sum(tuple(command_sequence(s)) == t for t, s in sentences)
        rows.append((f"free sentences ({set_name}, {len(sentences)}), rules on the written text",
                     f"{100 * text_ok / n_text:.1f} % / {100 * text_ex / len(sentences):.0f} %", "", ""))
        if q:
            sentences = sentences[::4]
        clips = free_clips(sentences, 1 if q else 3, (None, 20), seed + offset)
        print(f"  free instructions ({set_name}): {len(sentences)} sentences, {len(clips)} clips "
              f"({', '.join(FREE_VOICES)}; {'/'.join(map(str, FREE_RATES))} wpm; clean and 20 dB)")
        for mode in modes:
            # the general model decodes about 8x slower: one voice x rate pair per sentence, not three
            acc, t_clip = free_benchmark(mode, [c for c in clips if mode != "lm" or c[5] == 0])
            for reader in ("rules", "phrases"):
                if mode.startswith("free") and reader == "phrases":
                    continue
                (c0, x0), (c20, x20) = _cell(acc[None, reader, "all"]), _cell(acc[20, reader, "all"])
                label = (f"free sentences ({set_name}), {mode} + "
                         f"{'instruction rules' if reader == 'rules' else 'fixed phrases'}")
                if mode == "lm" and not q:
                    label += " (1 pair a sentence)"
                target, verdict = "", ""
                if mode.startswith("free"):
                    target = ">= 90 % / >= 75 %"
                    verdict = "(quick: few clips)" if q else "pass" if _passes(acc) else "FAIL"
                rows.append((label, f"clean {c0} {x0}, 20 dB {c20} {x20}", target, verdict))
            if mode == "free":
                for v in [v for v in FREE_VOICES if (None, "rules", v) in acc]:
                    (c0, _), (c20, _) = _cell(acc[None, "rules", v]), _cell(acc[20, "rules", v])
                    rows.append((f"  {v}", f"clean {c0}, 20 dB {c20}", "", ""))
            print(f"  {set_name}, {mode}: {1000 * t_clip:.0f} ms per clip")
    clips = free_clips([((), t) for t in (OFF_TASK[::4] if q else OFF_TASK)], 1 if q else 3, (None, 20), seed + 9000)
    for mode in [m for m in modes if m.startswith("free")]:
        acc, _ = free_benchmark(mode, clips)
        cells = []
        for snr in (None, 20):
            a = acc[snr, "rules", "all"]
            cells.append(f"{'clean' if snr is None else '20 dB'} {a[4] - a[1]} of {a[4]} ({a[2]} keywords)")
        rows.append((f"off-task chatter ({len(clips) // 2} clips), {mode}: utterances heard as commands",
                     ", ".join(cells), "", ""))
    rows.append(("  (free sentences: keyword recall / exact sequences, extra keywords; per voice: free mode)",
                 "", "", ""))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer clips, voices and trials (a smoke run)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--trials", type=int, default=3000)
    ap.add_argument("--free", action="store_true", help="only measure 1b, free instructions")
    ap.add_argument("--modes", default="free,free+open,grammar,kws,lm",
                    help="the recognisers measure 1b runs (comma-separated; free+open: free mode with open_vocabulary; "
                    "free-us: free mode with the US dictionary alone, no RP variants)")
    args = ap.parse_args()
    q = args.quick
    rows = []
    print(f"machine: {platform.machine()} {platform.processor() or ''} ({os.cpu_count()} cores), "
          f"Python {platform.python_version()}")
    if args.free:
        return print_table(free_rows(q, args.seed, args.modes.split(",")))

    # 1. keywords
    if espeak_available():
        voices = VOICES[:2] if q else VOICES
        rates = RATES[1:2] if q else RATES
        snrs = (None,) if q else (None, 20)
        acc, fa, n, per_voice, lat_s = keyword_benchmark("grammar", voices, rates, snrs, args.seed)
        rows.append(("keyword accuracy, espeak-ng (grammar)", f"{100 * acc:.1f} % of {n}, {fa} false alarms",
                     ">= 95 %", "pass" if acc >= 0.95 else "FAIL"))
        print("  per voice:", ", ".join(f"{v} {100 * a:.0f} %" for v, a in per_voice.items()))
        if not q:
            for mode in ("kws", "lm"):
                a2, fa2, n2, _, _ = keyword_benchmark(mode, voices[:2], rates[1:2], (None,), args.seed)
                rows.append((f"  for comparison: {mode} mode", f"{100 * a2:.1f} % of {n2}, {fa2} false alarms",
                             "", ""))
    else:
        lat_s = None
        rows.append(("keyword accuracy, espeak-ng", "skipped: espeak-ng not installed", ">= 95 %", "-"))

    # 1b. free instructions, every recogniser
    rows += free_rows(q, args.seed, args.modes.split(","))

    # 2. motion recognition on held-out clips
    ntr, nte = (12, 6) if q else (40, 20)
    t = time.perf_counter()
    Xtr, ytr = make_dataset(ntr, seed=args.seed + 1)
    Xte, yte = make_dataset(nte, seed=args.seed + 2)
    rec = TwoStreamRecognizer(seed=args.seed)
    Ftr = rec.transform(Xtr)
    rec.fit(None, ytr, features=Ftr)
    t0 = time.perf_counter()
    Fte = rec.transform(Xte)
    pred = rec.predict(None, "fused", features=Fte)
    lat_v = (time.perf_counter() - t0) / len(Xte)
    accs = {s: rec.score(None, yte, s, features=Fte) for s in ("appearance", "motion", "fused")}
    print(f"  video: {ntr * 10} training / {nte * 10} held-out clips, 64x64 at 10 fps, "
          f"{time.perf_counter() - t:.1f} s including generation")
    for s in ("appearance", "motion"):
        rows.append((f"motion recognition, {s} stream", f"{100 * accs[s]:.1f} %", "", ""))
    rows.append(("motion recognition, fused streams", f"{100 * accs['fused']:.1f} %", ">= 92 %",
                 "(quick: too few clips)" if q else "pass" if accs["fused"] >= 0.92 else "FAIL"))
    assert len(pred) == len(yte)

    # 3. simulated Table 8
    trials = 300 if q else args.trials
    r = simulate_table8(trials, seed=args.seed)
    for c in ("video", "audio", "fusion"):
        rows.append((f"simulated Table 8 ({trials} trials), {c}",
                     f"group {100 * r.group[c]:.1f} %, primitives {100 * r.primitive[c]:.1f} %",
                     "fusion > both" if c == "fusion" else "", ""))
    ok8 = r.group["fusion"] > max(r.group["video"], r.group["audio"])
    rows[-1] = rows[-1][:3] + ("pass" if ok8 else "FAIL",)
    print(f"  fusion rules used: {r.rules}")

    # 4. real recognisers on the twelve tasks
    if espeak_available():
        tasks = list(TASKS) * (1 if q else 3)
        rr, _ = run_real(tasks, rec, KeywordSpotter(), seed=args.seed)
        for c in ("video", "audio", "fusion"):
            rows.append((f"real recognisers ({len(tasks)} demos), {c}",
                         f"group {100 * rr.group[c]:.1f} %, primitives {100 * rr.primitive[c]:.1f} %", "", ""))

    # 5. latency
    rows.append(("latency per primitive, video (features + SVMs)", f"{1000 * lat_v:.1f} ms",
                 "paper: ~590 ms on a Pi 4", ""))
    if lat_s is not None:
        rows.append(("latency per primitive, speech (VAD + decode)", f"{1000 * lat_s:.1f} ms",
                     "paper: ~820 ms on a Pi 4", ""))

    return print_table(rows)


def print_table(rows):
    """Print the rows (measure, result, target, ok); 0 when none failed, else 1."""
    w = max(len(a) for a, *_ in rows)
    w2 = max(len(b) for _, b, *_ in rows)
    print(f"\n{'measure':{w}s}  {'result':{w2}s}  {'target':22s}  ok")
    for a, b, c, d in rows:
        print(f"{a:{w}s}  {b:{w2}s}  {c:22s}  {d}")
    return 0 if all(d != "FAIL" for *_, d in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
