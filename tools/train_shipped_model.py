"""Train and export the demo classifier shipped in the package: ``labkit/learn/data/defect_cnn.onnx``.

    .venv/bin/python tools/train_shipped_model.py            # writes the model and its .json sidecar
    .venv/bin/python tools/train_shipped_model.py --check    # retrain in memory, compare with the file

The model is :func:`labkit.learn.train_demo_classifier` with ``params=SHIPPED_PARAMS``: Fig 16's
two convolution blocks with 8 and 16 filters and batch norm, then a third convolution (32
filters) and global max pooling instead of the dense layer, a cosine learning-rate schedule at
its floor from epoch 32 of at most 40 (early stopping: 8 epochs without a gain of 0.001 nats),
each image's log intensities standardised, then the mean image of its training set subtracted,
inside the network; on 1 torch thread, deterministic; the decision threshold chosen on the
validation split (at most ``FALSE_ALARM`` = 2.5 % of its good crops flagged) goes to the sidecar.

Data set (``labkit.learn.DEMO_DATA``): ``make_parts_dataset(N_PARTS, N_PARTS,
defects=("spot", "scratch", "stain"), severity=(0.15, 1.0), gloss=(0.3, 0.8),
style="worktable", camera=CAMERA_RANGES, seed=SEED + 1000)`` -- the vision renderer's own
defects, as the sorting demo's worktable draws them, each image through another camera
(gamma, gain, white balance, blur, noise, scale) -- x 4 rotations, grouped 80/20
train/validation split (``split_dataset(ds, (0.8, 0.2, 0.0), seed=SEED)``); early stopping on
the validation split. The sidecar carries ``tone_reference`` (good parts on the renderer's own
camera) for the sorting cell's camera calibration.

Parameters: SEED = 0, N_PARTS = 600, EPOCHS = 40 (patience 8, at least 30 epochs).

The run that made the shipped file (torch 2.13 CPU, 1 thread, a 2-core machine shared with four
other jobs; the same training in a scratch script, then exported): 39 epochs (best 31: stopped
before the cap), 910 s; threshold 0.675; then, on the written file:

    sorting demo, worktable seeds 0-4: 40/40 parts right
    shifted suite (DEMO_PARTS, 150 + 150 parts) at its threshold: F1 0.970-0.993 and false alarms
    0-2.7 % under every camera shift, ROC AUC 0.989-1.000; low severity F1 0.24 (AUC 0.72);
    held-out pitting F1 0.92
    (the file it replaced, 4 and 8 filters on 300 + 300 parts: F1 0.897-0.958, false alarms 0-0.7 %;
    the Fig 16 file before that: F1 0.855-0.966, false alarms 0-2.7 %)
    OpenCV against torch: max |dp| 6.9e-4 over the suite's 3300 crops (median 1.1e-5), no decision changed
    labkit/learn/data/defect_cnn.onnx: 122 kB

The run is deterministic on the same torch build, so ``--check`` reproduces the file's outputs.
The other shipped model, tutorial 09's autoencoder (``labkit/learn/data/autoencoder.npz``), is
made the same way by ``python -m labkit.learn.pretrained`` (``--check`` too).
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SEED, N_PARTS, EPOCHS = 0, 600, 40


def train():
    import torch

    from labkit import learn as L
    from labkit.learn.demo_classifier import SHIPPED_PARAMS, train_demo_classifier

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    cnn, (tr, va) = train_demo_classifier(SEED, n_parts=N_PARTS, epochs=EPOCHS, progress=False, return_data=True,
                                          params=SHIPPED_PARAMS)
    secs = time.perf_counter() - t0
    p = cnn.predict(va.images)
    P, R, F = L.precision_recall_f1(va.labels, p, pos_label=1)
    acc = float(np.mean(p == va.labels))
    lines = [f"train {len(tr)} / validation {len(va)} images, {len(cnn.history_)} epochs (best {cnn.best_epoch_}), "
             f"{secs:.0f} s on 1 thread",
             f"validation (defective positive): precision {P:.3f}, recall {R:.3f}, F1 {F:.3f}, accuracy {acc:.3f}"]
    return cnn, lines


def demo_check(path, seeds=range(5)):
    from labkit.cells.sorting import run_sorting_demo

    ok = tot = 0
    for s in seeds:
        r = run_sorting_demo(seed=s, model=path)
        ok, tot = ok + r.correct, tot + r.classified
    return f"sorting demo, worktable seeds {list(seeds)}: {ok}/{tot} parts classified correctly"


def write_threshold(path):
    """The sidecar's ``threshold`` from the model in ``path`` on the training's own validation split."""
    from labkit import learn as L
    from labkit.learn.demo_classifier import DEMO_DATA, FALSE_ALARM

    ds = L.make_parts_dataset(N_PARTS, N_PARTS, seed=SEED + 1000, progress_bar=False, **DEMO_DATA)
    _, va, _ = L.split_dataset(ds, (0.8, 0.2, 0.0), seed=SEED)
    p = L.OnnxClassifier(path).predict_proba(va.images)[:, 1]
    t = L.false_alarm_threshold(p[va.labels == 0], FALSE_ALARM)
    side = Path(str(path) + ".json")
    meta = json.loads(side.read_text())
    meta["threshold"] = t
    side.write_text(json.dumps(meta, indent=1))
    return (f"{side.name}: threshold {t:.4f} (at most {FALSE_ALARM:.1%} of the {int((va.labels == 0).sum())} good "
            f"validation crops above it; {np.mean(p[va.labels == 0] > t):.1%} are)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="retrain and compare with the shipped file")
    ap.add_argument("--out", default=str(ROOT / "labkit" / "learn" / "data" / "defect_cnn.onnx"))
    ap.add_argument("--threshold-only", action="store_true", help="no training: choose the file's decision "
                    "threshold on its validation split, as the training does, and write it to the sidecar")
    a = ap.parse_args(argv)
    if a.threshold_only:
        print(write_threshold(Path(a.out)))
        return 0
    cnn, lines = train()
    out = Path(a.out)
    if a.check:
        import tempfile

        from labkit.learn import OnnxClassifier
        from labkit.learn.data import make_parts_dataset
        with tempfile.TemporaryDirectory() as d:
            fresh = OnnxClassifier(cnn.to_onnx(Path(d) / "m.onnx"))
            X = make_parts_dataset(8, 8, seed=99, progress_bar=False).images
            diff = float(np.abs(fresh.predict_proba(X) - OnnxClassifier(out).predict_proba(X)).max())
        dt = abs(cnn.threshold_ - OnnxClassifier(out).threshold)
        print("\n".join(lines))
        print(f"max |p_retrained - p_shipped| = {diff:.1e}; |threshold_retrained - threshold_shipped| = {dt:.1e}")
        return 0 if diff < 1e-4 and dt < 1e-4 else 1
    out.parent.mkdir(parents=True, exist_ok=True)
    cnn.to_onnx(out)
    meta = json.loads(Path(str(out) + ".json").read_text())
    meta["made_by"] = f"tools/train_shipped_model.py (SEED={SEED}, N_PARTS={N_PARTS}, EPOCHS={EPOCHS})"
    Path(str(out) + ".json").write_text(json.dumps(meta, indent=1))
    lines.append(demo_check(out))
    lines.append(f"{out.relative_to(ROOT)}: {out.stat().st_size / 1024:.0f} kB")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
