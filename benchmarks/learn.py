"""[ParallelScara]'s learning results, reproduced on rendered parts, beside the paper's numbers.

    python benchmarks/learn.py                 # 3 training seeds, the full protocol (a few minutes)
    python benchmarks/learn.py --seeds 0 --fast
    python benchmarks/learn.py --seeds 0 --pretrained   # seed 0's autoencoder: the shipped one (no AE training)
    python benchmarks/learn.py --detectors --ae-seeds 0 1 2 --json labkit/learn/data/detector_benchmark.json
        # every outlier detector beside scikit-learn's on the parts and on scikit-learn's digits (an hour on 2 cores)
    python benchmarks/learn.py --shifts        # issue 26: shifted suite + convergence, 5 seeds (tens of minutes)
    python benchmarks/learn.py --heights       # the sorting cell with its camera at other heights (a minute)

Protocol ([ParallelScara] §4): 307 good + 307 defective parts x 4 rotations = 2456 images, grouped
60/20/20 split (1480/488/488; the paper's 1476/490/490 is an image-level split that leaks
rotations), CNN of Fig 16 with early stopping on the validation split, autoencoder of Fig 18
on the good training / validation parts (740/244), tested on the 488 test images. For the
autoencoder: the t-SNE radius rule as the paper applies it (t-SNE of the test latents,
centre and r_lim from the known good test points), a labelled variant with centre and r_lim
from all test points, the same rule with the centre from labelled *training* parts (no test
labels), and three inductive detectors (latent distance, mean and local reconstruction error)
with the threshold at the 97.5 % quantile of the validation scores. P/R/F1 with "good" as the positive class
(the only reading under which the paper's P = 1.00 is possible for the radius rule) and with
"defective" positive. Torch runs on labkit's default of one thread (``--threads 2`` is faster on
idle cores, much slower on busy ones: see ``labkit.learn._common.DEFAULT_THREADS``). t-SNE takes
the exact gradient for these few hundred points (``TSNERadiusRule(method="auto")``).
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PAPER = {"CNN": (0.98, 0.97, 0.97), "AE t-SNE rule": (1.00, 0.96, 0.98)}


def _prf(y, p, pos):
    from labkit.learn import precision_recall_f1
    return precision_recall_f1(y, p, pos_label=pos)


def run(seeds, fast=False, threads=None, pretrained=False):
    from labkit import learn as L
    from labkit.learn._common import DEFAULT_THREADS

    threads = DEFAULT_THREADS if threads is None else int(threads)
    n = 80 if fast else 307
    ds = L.make_parts_dataset(n, n, seed=0, progress_bar=False)
    tr, va, te = L.split_dataset(ds, seed=0)
    g, v, _ = L.autoencoder_split(tr, va, te)
    print(f"data: {ds}; split {len(tr)}/{len(va)}/{len(te)}; autoencoder {len(g)}/{len(v)}/{len(te)}")
    rows = {}
    times = {"CNN": [], "AE": []}
    infer = {}

    def add(name, y, p):
        rows.setdefault(name, []).append((_prf(y, p, 0), _prf(y, p, 1)))

    for seed in seeds:
        cnn = L.DefectCNN(seed=seed, progress=False, threads=threads, **({"max_epochs": 8} if fast else {}))
        cnn.fit(tr.images, tr.labels, validation_data=(va.images, va.labels))
        times["CNN"].append(cnn.fit_seconds_)
        add("CNN", te.labels, cnn.predict(te.images))
        if pretrained and seed == 0 and not fast:
            # the shipped autoencoder is ConvAutoencoder(seed=0) trained on exactly these good parts
            ae = L.pretrained_autoencoder()
            if ae.info_["data"]["train_fingerprint"] != L.data_fingerprint(g.images):
                raise SystemExit("the shipped autoencoder was trained on other images; run without --pretrained")
        else:
            ae = L.ConvAutoencoder(seed=seed, progress=False, threads=threads, **({"max_epochs": 8} if fast else {}))
            ae.fit(g.images, validation_data=v.images)
            times["AE"].append(ae.fit_seconds_)
        Zte, Ztr, Zva = ae.transform(te.images), ae.transform(g.images), ae.transform(v.images)
        rule = L.TSNERadiusRule(seed=seed).fit(Zte, good=te.labels == 0)
        add("AE t-SNE rule", te.labels, rule.labels_)
        add("AE t-SNE rule, variant: r_lim of all pts", te.labels,
            L.radius_rule(rule.embedding_, te.labels == 0, reference="all")[0])
        rule2 = L.TSNERadiusRule(seed=seed).fit(Zte, known_good=Ztr)
        add("AE t-SNE rule, train centre", te.labels, rule2.labels_)
        add("AE latent distance (inductive)", te.labels,
            L.LatentDistanceDetector().fit(Ztr, Z_val=Zva).is_defective(Zte).astype(int))
        add("AE reconstruction error (inductive)", te.labels,
            L.ReconstructionDetector(ae).fit(v.images).is_defective(te.images).astype(int))
        add("AE local recon. error 3x3 (inductive)", te.labels,
            L.ReconstructionDetector(ae, reduce="local").fit(v.images).is_defective(te.images).astype(int))
        if seed == seeds[0]:
            infer = _inference(cnn, te.images)
    return rows, times, infer


def _inference(cnn, X):
    from labkit.learn import OnnxClassifier, inference_footprint

    with tempfile.TemporaryDirectory() as d:
        path = cnn.to_onnx(Path(d) / "cnn.onnx")
        clf = OnnxClassifier(path)
        one = X[:1]
        cnn.predict_proba(one)
        clf.predict_proba(one)
        reps = 100
        t0 = time.perf_counter()
        for _ in range(reps):
            cnn.predict_proba(one)
        t_torch = (time.perf_counter() - t0) / reps
        t0 = time.perf_counter()
        for _ in range(reps):
            clf.predict_proba(one)
        t_cv = (time.perf_counter() - t0) / reps
        diff = float(np.abs(clf.predict_proba(X) - cnn.predict_proba(X)).max())
        foot = inference_footprint(path, n_images=32)
        size_kb = os.path.getsize(path) / 1024
    return {"torch_ms": 1e3 * t_torch, "opencv_ms": 1e3 * t_cv, "max_diff": diff, "peak_mb": foot["peak_rss_mb"],
            "torch_imported": foot["torch_imported"], "onnx_kb": size_kb}


def _fmt(vals):
    a = np.asarray(vals)
    return f"{a.mean():.3f} ± {a.std():.3f}" if len(a) > 1 else f"{a.mean():.3f}"


def report(rows, times, infer, seeds, threads=None):
    from labkit.learn._common import DEFAULT_THREADS

    threads = DEFAULT_THREADS if threads is None else int(threads)
    print(f"\n[ParallelScara] §4 on rendered parts, {len(seeds)} training seed(s) {list(seeds)}: mean ± std over seeds\n")
    head = f"{'method':<42} {'positive':<10} {'precision':>15} {'recall':>15} {'F1':>15}   paper P/R/F1"
    print(head)
    print("-" * len(head))
    for name, res in rows.items():
        for k, pos in enumerate(("good", "defective")):
            P, R, F = zip(*[r[k] for r in res])
            paper = PAPER.get(name)
            ptxt = "/".join(f"{x:.2f}" for x in paper) if paper else ""
            print(f"{name if k == 0 else '':<42} {pos:<10} {_fmt(P):>15} {_fmt(R):>15} {_fmt(F):>15}   {ptxt if k == 0 else ''}")
    ae_time = _fmt(times["AE"]) if times["AE"] else "- (shipped)"
    print(f"\ntraining time on {threads} thread(s) (s):  CNN " + _fmt(times["CNN"]) + " (target < 60),  autoencoder "
          + ae_time + " (target < 60)")
    print("\nAE t-SNE rule: [ParallelScara]'s rule as stated (r_lim = mean distance of the good test points to their centre);"
          "\n  by construction it rejects every good point beyond the mean distance. t-SNE fills a cluster about evenly;"
          "\n  for points spread evenly in a ball of radius R the mean distance is 3R/4 and a fraction (3/4)^3 = 0.42"
          "\n  lies inside it, so good-class recall stays near 0.42 whatever the autoencoder learns; the paper's 0.96"
          "\n  cannot come from this rule read literally."
          "\nvariant (labelled, not the paper's wording): centre and r_lim from all test points (k-means, k = 1, on the"
          "\n  whole embedding); defective points *around* the good cluster would raise r_lim so that most good points"
          "\n  fall inside, but here they lie among the good ones in the t-SNE picture, and it does no better."
          "\ninductive detectors: threshold = 97.5 % quantile of the good validation parts' scores; usable on one new part.")
    if infer:
        print(f"inference, one 90x90 crop:  torch {infer['torch_ms']:.2f} ms,  ONNX via OpenCV dnn "
              f"{infer['opencv_ms']:.2f} ms;  max |p_cv - p_torch| {infer['max_diff']:.1e} (target < 1e-4)")
        print(f"inference process (OpenCV only): peak RSS {infer['peak_mb']:.0f} MB (target < 150), torch imported: "
              f"{infer['torch_imported']}; model {infer['onnx_kb']:.0f} kB")


def camera_shifts(seeds=(0, 1, 2, 3, 4), threads=None, json_out=None, paper_recipe=False, cnn_only=False,
                  seeds_from=None):
    """Issue 26: the shifted suite for the lab CNN (every seed), the shipped models and the global-statistics
    baseline; training time, epochs and best epoch per seed (convergence: training stopped before the cap).
    ``seeds_from``: per-seed results written by an earlier ``--json`` run (the seeds are not trained again)."""
    from labkit import learn as L

    threads = 1 if threads is None else int(threads)
    t0 = time.perf_counter()
    suite = L.shifted_suite()
    tr, va, te = L.lab_cnn_data()
    print(f"shifted suite (seed {L.SUITE_SEED}): {len(suite)} sets of {len(suite['none'])} crops, rendered with the "
          f"lab CNN's data {len(tr)}/{len(va)}/{len(te)} in {time.perf_counter() - t0:.0f} s")
    base = L.GlobalStatsClassifier().fit(tr.images, tr.labels)
    results, demo_results, per_seed = {}, {}, []
    if seeds_from:
        import json
        per_seed = [r for path in seeds_from for r in json.loads(Path(path).read_text())]
        for r in per_seed:
            results[f"CNN seed {r['seed']}"] = [dict(shift=k, **v) for k, v in r["shifts"].items()]
        seeds = [r["seed"] for r in per_seed]
        print(f"  {len(per_seed)} seeds' results read from {', '.join(seeds_from)}")
    for seed in () if seeds_from else seeds:
        cnn, _ = L.train_lab_cnn(seed, progress=False, threads=threads, splits=(tr, va, te))
        rows = L.evaluate_shifts(cnn, suite)
        pred = cnn.predict(te.images)
        f1, lo, hi = L.bootstrap_interval(te.labels, pred, te.groups, n_boot=1000, seed=seed)
        vl = [h["val_loss"] for h in cnn.history_]
        per_seed.append({"seed": seed, "seconds": round(cnn.fit_seconds_, 1), "epochs": len(cnn.history_),
                         "best_epoch": cnn.best_epoch_, "max_epochs": cnn.max_epochs,
                         "best_val_loss": round(min(vl), 4), "val_loss_5_before_best": round(
                             vl[max(0, cnn.best_epoch_ - 6)], 4), "threshold": round(float(cnn.threshold_), 4),
                         "test_f1": round(f1, 4), "test_f1_ci95": [round(lo, 4), round(hi, 4)],
                         "shifts": {r["shift"]: {"f1": round(r["f1"], 4), "false_alarm": round(r["false_alarm"], 4),
                                                 "auc": round(r["auc"], 4)} for r in rows}})
        results[f"CNN seed {seed}"] = rows
        print(f"  seed {seed}: {per_seed[-1]['epochs']} epochs (best {cnn.best_epoch_}, cap {cnn.max_epochs}), "
              f"{cnn.fit_seconds_:.0f} s; test F1 {f1:.3f} [{lo:.3f}, {hi:.3f}]", flush=True)
        if json_out:     # after every seed: a long run that is cut off keeps what it measured
            import json
            Path(json_out).write_text(json.dumps(per_seed, indent=1))
    if cnn_only:
        return per_seed
    demo_suite = L.shifted_suite(data=L.DEMO_PARTS)
    shipped = {"lab CNN (shipped)": L.evaluate_shifts(L.pretrained_cnn(), suite) if L.SHIPPED_CNN.is_file() else None,
               "global stats": L.evaluate_shifts(base, suite)}
    if paper_recipe:
        old = L.make_parts_dataset(307, 307, seed=0, progress_bar=False)
        otr, ova, _ = L.split_dataset(old, seed=0)
        paper = L.DefectCNN(normalise=None, seed=0, progress=False, threads=threads).fit(
            otr.images, otr.labels, validation_data=(ova.images, ova.labels))
        shipped["before: paper input, no camera"] = L.evaluate_shifts(paper, suite)
    demo_tr = L.make_parts_dataset(300, 300, seed=1000, progress_bar=False, **L.DEMO_DATA)
    demo_results["sorting classifier (ONNX)"] = L.evaluate_shifts(L.OnnxClassifier(L.SHIPPED_MODEL), demo_suite)
    demo_results["global stats"] = L.evaluate_shifts(L.GlobalStatsClassifier().fit(demo_tr.images, demo_tr.labels),
                                                     demo_suite)
    names = list(suite)
    print(f"\nlab CNN over {len(seeds)} seeds, mean ± sd (F1, false alarms), beside the shipped one and the baseline")
    head = f"{'set':<22} {'CNN F1':>13} {'false alarms':>15}" + "".join(f" {k[:24]:>26}" for k in shipped if shipped[k])
    print(head)
    for k, name in enumerate(names):
        f = np.array([results[s][k]["f1"] for s in results])
        fa = 100 * np.array([results[s][k]["false_alarm"] for s in results])
        extra = "".join(f"  {shipped[m][k]['f1']:.3f} / {100 * shipped[m][k]['false_alarm']:5.1f} %".rjust(26)
                        for m in shipped if shipped[m])
        print(f"{name:<22} {f.mean():.3f} ± {f.std():.3f} {fa.mean():6.1f} ± {fa.std():4.1f} %{extra}")
    gap = [np.mean([results[s][k]["f1"] for s in results]) - shipped["global stats"][k]["f1"]
           for k in range(len(names)) if not names[k].startswith(("held", "low"))]
    print(f"F1 above the global-statistics baseline under the camera shifts: smallest {min(gap):+.3f}, "
          f"mean {np.mean(gap):+.3f} (target >= +0.05); on the faint defects the baseline's F1 is that of "
          "flagging most good parts (see its false alarms)")
    print("\nthe sorting cell's classifier (shifted suite of the worktable's parts, DEMO_PARTS)")
    print(L.format_shifts(demo_results))
    print("\nconvergence (cosine schedule down to lr/100 at decay_epochs, then held; early stopping on the validation "
          "loss, a gain under min_delta counting as none; converged = stopped by early stopping before the cap: "
          "patience epochs at the floor rate without a gain)")
    for r in per_seed:
        ok = r["best_epoch"] < r["epochs"] < r["max_epochs"]
        print(f"  seed {r['seed']}: {r['seconds']:6.1f} s, {r['epochs']:3d} epochs, best {r['best_epoch']:3d} "
              f"(cap {r['max_epochs']}), validation loss {r['val_loss_5_before_best']:.4f} 5 epochs before the best, "
              f"lowest {r['best_val_loss']:.4f}; threshold {r['threshold']:.3f}: "
              f"{'converged' if ok else 'NOT converged'}")
    if json_out:
        print(f"per-seed results written to {json_out} (python -m labkit.learn.lab_cnn --seeds-from {json_out} "
              "stores them with the shipped model)")
    return per_seed


def detector_scores(ae, train, val, test, y, quantile=0.975, seed=0, tsne_max=None):
    """Issue 26: every outlier detector labkit offers and the scikit-learn baselines on one task ->
    name -> {auc, f1, recall, rejection} (F1 at the detector's validation threshold, equal prevalence).
    The t-SNE rule embeds the test set itself (transductive); ``tsne_max`` caps the anomalies it embeds."""
    import warnings

    from labkit import learn as L

    rows = {}

    def add(name, det, X):
        rows[name] = L.detector_metrics(-det.score_samples(X), y, det.is_defective(X).astype(np.int64))

    with warnings.catch_warnings():       # the digits' 45 validation images warn (too few); the table shows it
        warnings.simplefilter("ignore", UserWarning)
        d = L.AutoencoderDetector(ae, quantile).fit(train, X_val=val)
        add("AutoencoderDetector (default)", d, test)
        for r in ("local", "mean"):
            d = L.ReconstructionDetector(ae, quantile, r).fit(val)
            add(f"reconstruction error, {r}", d, test)
        Ztr, Zva, Zte = ae.transform(train), ae.transform(val), ae.transform(test)
        d = L.LatentDistanceDetector(quantile).fit(Ztr, Z_val=Zva)
        add("latent distance (Ledoit-Wolf)", d, Zte)
        sub = np.arange(len(y))
        if tsne_max is not None and (y == 1).sum() > tsne_max:
            bad = np.random.default_rng(seed).choice(np.flatnonzero(y == 1), tsne_max, replace=False)
            sub = np.r_[np.flatnonzero(y == 0), np.sort(bad)]
        rule = L.TSNERadiusRule(seed=seed).fit(Zte[sub], good=y[sub] == 0)
        rows["t-SNE radius rule (paper, transductive)"] = L.detector_metrics(-rule.score_samples(Zte[sub]), y[sub],
                                                                             rule.labels_)
        for name, b in L.baseline_detectors(quantile, seed).items():
            b.fit(train, X_val=val)
            add(f"baseline: {name}", b, test)
    return rows


def outlier_detectors(digits=tuple(range(10)), ae_seeds=(0,), fast=False, threads=None, json_out=None):
    """Issue 26, "detectors checked off their data": the detectors' table on the parts (the shipped autoencoder for
    seed 0, trained again for other seeds) and on scikit-learn's digits (an autoencoder trained per digit)."""
    from labkit import learn as L
    from labkit.learn.pretrained import autoencoder_data

    threads = 1 if threads is None else int(threads)
    kw = {"max_epochs": 8} if fast else {}
    g, v, te = autoencoder_data()
    parts, digs = [], []
    for s in ae_seeds:
        if s == 0 and not fast:
            ae = L.pretrained_autoencoder()   # ConvAutoencoder(seed=0) trained on exactly these good parts
        else:
            ae = L.ConvAutoencoder(seed=s, progress=False, threads=threads, **kw).fit(g.images, validation_data=v.images)
        parts.append(detector_scores(ae, g.images, v.images, te.images, te.labels, seed=s))
        _dump_detectors(json_out, ae_seeds, parts, digits, digs)
        print(f"  parts, autoencoder seed {s}: AutoencoderDetector AUC "
              f"{parts[-1]['AutoencoderDetector (default)']['auc']:.3f}", flush=True)
    for c in digits:
        train, val, test, y = L.digits_task(c)
        t0 = time.perf_counter()
        ae = L.ConvAutoencoder(seed=0, progress=False, threads=threads, **kw).fit(train, validation_data=val)
        digs.append(detector_scores(ae, train, val, test, y, tsne_max=400))
        _dump_detectors(json_out, ae_seeds, parts, digits, digs)
        print(f"  digit {c}: autoencoder {len(ae.history_)} epochs, {time.perf_counter() - t0:.0f} s; "
              f"AutoencoderDetector AUC {digs[-1]['AutoencoderDetector (default)']['auc']:.3f}", flush=True)
    report_detectors(parts, digs, ae_seeds, digits, len(v), len(L.digits_task(0)[1]) if digits else 0)
    return parts, digs


def _dump_detectors(json_out, ae_seeds, parts, digits, digs):
    """Write what is done so far (a long run keeps its finished seeds and digits)."""
    if json_out:
        import json
        Path(json_out).write_text(json.dumps({
            "made_by": "python benchmarks/learn.py --detectors --ae-seeds " + " ".join(map(str, ae_seeds)),
            "parts": {"ae_seeds": list(ae_seeds)[:len(parts)], "rows": parts},
            "digits": {"digits": list(digits)[:len(digs)], "rows": digs}}, indent=1))


def report_detectors(parts, digits, ae_seeds, digit_list, n_val_parts, n_val_digit):
    """The detectors' table: AUC, F1 at the chosen threshold and the normal-rejection rate, parts and digits."""
    from labkit.learn import threshold_rejection

    def cell(rows, name, key):
        a = np.array([r[name][key] for r in rows]) * (100 if key == "rejection" else 1)
        fmt = "{:.1f}" if key == "rejection" else "{:.3f}"
        return (fmt.format(a.mean()) + (" ± " + fmt.format(a.std()) if len(a) > 1 else "")), a.mean()

    names = list((parts or digits)[0])
    print(f"\noutlier detectors: parts (autoencoder seeds {list(ae_seeds)}; {n_val_parts} good validation images), "
          f"scikit-learn's digits (one digit normal, the other nine anomalies, digits {list(digit_list)}; "
          f"{n_val_digit} normal validation images): mean ± sd; F1 at the validation threshold (97.5 % quantile, "
          "equal prevalence), rejected = normal test samples flagged (%)")
    head = f"{'detector':<42} {'parts AUC':>15} {'F1':>15} {'rejected %':>12} {'digits AUC':>15} {'F1':>15} {'rejected %':>12}"
    print(head)
    print("-" * len(head))
    best = {}
    for name in names:
        out = f"{name:<42}"
        for rows, key in ((parts, "parts"), (digits, "digits")):
            if not rows:
                out += f" {'-':>15} {'-':>15} {'-':>12}"
                continue
            (auc, m), (f1, _), (rej, _) = (cell(rows, name, k) for k in ("auc", "f1", "rejection"))
            out += f" {auc:>15} {f1:>15} {rej:>12}"
            best.setdefault(key, {})[name] = m
        print(out)
    default = "AutoencoderDetector (default)"
    for key, b in best.items():
        base = max((k for k in b if k.startswith("baseline")), key=b.get)
        print(f"{key}: labkit's default AUC {b[default]:.3f}, best baseline {base[10:]} {b[base]:.3f} "
              f"(default {b[default] - b[base]:+.3f}); best labkit detector {max((k for k in b if not k.startswith('baseline')), key=b.get)}")
    for n in (n_val_parts, n_val_digit) if digits else (n_val_parts,):
        m, s = threshold_rejection(n)
        print(f"a threshold at the 97.5 % quantile of {n} validation scores rejects {100 * m:.1f} ± {100 * s:.1f} % "
              "of normal samples (labkit.learn.threshold_rejection)")
    print("t-SNE radius rule: embeds the test set itself (digits: the normal test images and 400 anomalies); it "
          "rejects every normal point beyond their mean distance by construction: a picture, not a detector")


def camera_heights(heights=(0.175, 0.1928, 0.2323, 0.27), tables=12, n_parts=8):
    """The sorting cell with its camera mounted at other heights: crops resampled to the classifier's 0.241 mm/px
    (what the cell does) beside the same frames cropped raw (``resample=False``: 90 frame pixels), the shipped
    ONNX classifier."""
    from labkit.cells import run_sorting_demo
    print(f"sorting cell, camera at other heights: {tables} tables x {n_parts} parts (half defective), shipped "
          "classifier at its sidecar threshold")
    print(f"{'lens height':>12} {'scale':>6} {'found':>7} {'resampled: right':>17} {'good flagged':>13} "
          f"{'raw crops: right':>17} {'good flagged':>13}")
    for h in heights:
        cells = []
        for resample in (True, False):
            found = right = fa = n = 0
            for seed in range(tables):
                out = run_sorting_demo(seed=seed, robot="sim", camera_height=h, n_parts=n_parts, resample=resample)
                found, right, n = found + out.found, right + out.correct, n + out.parts_on_table
                fa += sum(r["label"] == "defective" and r["truth"] == "good" for r in out.rows)
            cells.append(f"{right:10d}/{found:<6d} {fa:13d}")
        print(f"{h * 1e3:9.1f} mm {0.1928 / h:5.2f}x {found:3d}/{n:3d} {cells[0]} {cells[1]}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--fast", action="store_true", help="80 + 80 parts and few epochs (smoke run)")
    p.add_argument("--threads", type=int, default=None, help="torch threads (default: labkit's, 1)")
    p.add_argument("--pretrained", action="store_true",
                   help="for seed 0 use the shipped autoencoder (the same training, done once) instead of training")
    p.add_argument("--shifts", action="store_true", help="issue 26: the shifted suite and convergence, lab CNN seeds "
                   "0-4 (or --seeds), the shipped models and the global-statistics baseline")
    p.add_argument("--json", metavar="PATH", help="with --shifts: write the per-seed results here")
    p.add_argument("--seeds-from", metavar="JSON", nargs="+", help="with --shifts: the seeds' results from earlier "
                   "--cnn-only --json runs instead of training them again")
    p.add_argument("--paper-recipe", action="store_true", help="with --shifts: also the paper's input and data (seed 0)")
    p.add_argument("--cnn-only", action="store_true", help="with --shifts: train and score the seeds only (to run "
                   "seeds side by side, each with its own --json)")
    p.add_argument("--detectors", action="store_true", help="issue 26: every outlier detector beside scikit-learn's "
                   "baselines on the parts and on scikit-learn's digits (--digits, --ae-seeds; --json writes them)")
    p.add_argument("--digits", type=int, nargs="*", default=list(range(10)), help="with --detectors: the normal digits")
    p.add_argument("--ae-seeds", type=int, nargs="+", default=[0], help="with --detectors: autoencoder seeds on the "
                   "parts (0 is the shipped one; others train for minutes)")
    p.add_argument("--heights", action="store_true", help="the sorting cell with its camera at other heights: crops "
                   "resampled to the training scale beside raw crops (a minute)")
    a = p.parse_args(argv)
    if a.heights:
        camera_heights()
        return 0
    if a.detectors:
        outlier_detectors(tuple(a.digits), tuple(a.ae_seeds), a.fast, a.threads, a.json)
        return 0
    if a.shifts:
        camera_shifts(a.seeds if "--seeds" in (argv or sys.argv) else (0, 1, 2, 3, 4), a.threads, a.json,
                      a.paper_recipe, a.cnn_only, a.seeds_from)
        return 0
    rows, times, infer = run(a.seeds, a.fast, a.threads, a.pretrained)
    report(rows, times, infer, a.seeds, a.threads)
    return 0


if __name__ == "__main__":
    sys.exit(main())
