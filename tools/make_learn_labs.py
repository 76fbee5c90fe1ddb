"""Write the learning tutorials and graded labs (notebooks/0[89]_*, solutions/lab0[89]_*).

Usage::

    python tools/make_learn_labs.py            # (re)write the four notebooks in place
    python tools/make_learn_labs.py --check    # exit 1 if a committed notebook differs

Uses the cell builder of ``tools/make_labs.py`` (same nbgrader v3 metadata, same ids scheme).
Training inside the notebooks is shortened by ``LABKIT_FAST=1`` (fewer parts and epochs); the
checks stay the same.
"""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("make_labs", ROOT / "tools" / "make_labs.py")
_ml = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ml)
Builder, join, RAISES_HELPER, _dumps = _ml.Builder, _ml.join, _ml.RAISES_HELPER, _ml._dumps

SEED = "`002_4a2ea1cc99514bbb.txt`"


# ---------------------------------------------------------------------------------------------
# 08 supervised defect classification: tutorial
# ---------------------------------------------------------------------------------------------
def tutorial_08():
    b = Builder("t08", graded=False)
    b.md(rf'''
    # 08 — Supervised defect classification: the CNN of seed 002

    **What you will learn**

    - how seed 002 ({SEED}, §4 "Data preparation") builds its data set: 307 good + 307 defective
      galvanised parts, 90×90 px colour crops, each rotated by 90°, 180° and 270° (2456 images),
      split 60/20/20 (1476/490/490) and zero-centred on the training set (Fig 15);
    - why the four rotations of one part must stay in the same split, and why the paper's sizes
      then cannot hold exactly;
    - the network of Fig 16 (two blocks of 3×3 convolution + ReLU + 2×2 max pooling, flatten, a
      dense softmax layer), trained with Adam on the cross-entropy, early-stopped on the
      validation split;
    - precision, recall, F1 and the confusion matrix (Fig 17; the paper: 0.98 / 0.97 / 0.97);
    - deploying the trained network to the robot's Pi: ONNX, run by OpenCV's `dnn` — no torch.

    **The robot.** Seed 002's small parallel SCARA: a camera above the table, an electromagnet,
    two trays. The graded lab is `solutions/lab08_cnn.ipynb`. Training is shortened when the
    environment variable `LABKIT_FAST=1` is set (the automatic tests do that).
    ''')
    b.code(r'''
    %matplotlib inline
    import time
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit import learn as L
    from labkit.learn._common import fast_mode

    FAST = fast_mode()
    N_PARTS = 80 if FAST else 307          # parts per class (the paper: 307)
    EPOCHS = 6 if FAST else 25
    ''')
    b.md(r'''
    ## 1. The parts

    The parts are rendered, not photographed: zinc-plated washers and brackets on the grey table,
    with varied size, pose, exposure, highlight direction and gloss. A defective part carries one
    of five defects — a dull (matte) patch where the plating lost its gloss, powdery white rust,
    dark corrosion spots, scratches down to the steel, a brownish stain — at a *severity* between 0.6 and 1
    (0 would be the clean part). Row by row: severity 0.6, 0.8, 1.0.
    ''')
    b.code(r'''
    fig, ax = plt.subplots(3, 6, figsize=(10, 5.2))
    for r, sev in enumerate((0.6, 0.8, 1.0)):
        for c, d in enumerate((None,) + L.DEFECT_KINDS):
            img = L.render_sample("disc" if c % 2 == 0 else "bracket", d, sev if d else 0.0, seed=20 + c)
            ax[r, c].imshow(img[:, :, ::-1]); ax[r, c].axis("off")
            if r == 0:
                ax[r, c].set_title(d or "good", fontsize=9)
    plt.tight_layout()
    ''')
    b.md(r'''
    ## 2. Augmentation and the split

    Every part is also rotated by 90°, 180° and 270° (`np.rot90`: exact, no interpolation).
    Seed 002 then splits the 2456 *images* 60/20/20 with 50 % defective in each subset. But the
    four rotations of a part are nearly the same picture: if one rotation is in the training set
    and another in the test set, the network is tested on a part it has already seen — the test
    score then measures memory, not generalisation (*leakage*).

    labkit splits by **part** (`groups`). The paper's sizes cannot hold then: the test set has
    490 / 2 = 245 images per class, and 245 is not a multiple of 4. The grouped split gives
    185/61/61 parts per class = 1480/488/488 images.
    ''')
    b.code(r'''
    ds = L.make_parts_dataset(N_PARTS, N_PARTS, seed=0)
    train, val, test = L.split_dataset(ds, seed=0)                 # grouped: no leakage
    print(ds)
    for name, s in (("train", train), ("val", val), ("test", test)):
        print(f"{name:5s} {len(s):5d} images, {s.labels.mean():.0%} defective, {len(np.unique(s.groups))} parts")
    tr_img, va_img, te_img = L.split_dataset(ds, grouped=False, seed=0)   # the paper's image-level split
    shared = np.isin(te_img.groups, tr_img.groups).mean()
    print(f"image-level split: sizes {len(tr_img)}/{len(va_img)}/{len(te_img)}; "
          f"{shared:.0%} of its test images show a part that is also in its training set")
    ''')
    b.md(r'''
    ## 3. Zero-centring (Fig 15)

    The mean image of the training set is subtracted from every image. What is left shows how a
    part differs from the average part: the background almost vanishes.
    ''')
    b.code(r'''
    zc = L.ZeroCentre().fit(train.images)
    Z = zc.transform(train.images[:4])
    fig, ax = plt.subplots(2, 5, figsize=(10, 4))
    ax[0, 0].imshow(zc.mean_[:, :, ::-1].astype(np.uint8)); ax[0, 0].set_title("mean image")
    ax[1, 0].axis("off")
    for i in range(4):
        ax[0, i + 1].imshow(train.images[i][:, :, ::-1]); ax[0, i + 1].set_title(train.defects[i] or "good")
        z = Z[i].transpose(1, 2, 0)
        ax[1, i + 1].imshow(np.clip(z / (2 * np.abs(z).max()) + 0.5, 0, 1)[:, :, ::-1])
    for a in ax.ravel():
        a.set_xticks([]); a.set_yticks([])
    plt.tight_layout()
    ''')
    b.md(r'''
    ## 4. The network of Fig 16 and its training

    `DefectCNN` is the network of Fig 16 with scikit-learn's estimator shape: `fit(X, y,
    validation_data=...)`, `predict`, `predict_proba`. The mean image is stored inside the network,
    so it takes raw crops. Training stops when the validation loss has not improved for a few
    epochs and keeps the best weights (early stopping); the seed fixes the result.

    Every training batch is also mirrored at random and shifted by up to 4 pixels
    (`augment=True`, the default; the paper used only the four rotations). Fig 16 ends in a dense
    layer with one weight per position of the last feature map: why would such a network need
    shifted copies of its training parts? Train once with `augment=False` and compare the test F1.
    ''')
    b.code(r'''
    cnn = L.DefectCNN(max_epochs=EPOCHS, seed=0, progress=False)
    cnn.fit(train.images, train.labels, validation_data=(val.images, val.labels))
    print(cnn, f"best epoch {cnn.best_epoch_}, {cnn.fit_seconds_:.1f} s")
    print(cnn.net_)
    L.plot_training(cnn.history_, title="CNN: cross-entropy");
    ''')
    b.md(r'''
    ## 5. Precision, recall, F1 and the confusion matrix (Fig 17)

    With one class called *positive*: precision = TP / (TP + FP) ("of the parts I called
    defective, how many are?"), recall = TP / (TP + FN) ("of the defective parts, how many did I
    catch?"), F1 = 2PR / (P + R). For a sorting line a missed defect (FN) is what gets the whole
    batch returned by the client (seed 002 §4), so recall on "defective" matters most.
    ''')
    b.code(r'''
    pred = cnn.predict(test.images)
    for pos, name in ((1, "defective"), (0, "good")):
        p, r, f = L.precision_recall_f1(test.labels, pred, pos_label=pos)
        print(f"positive = {name:9s}: precision {p:.3f}, recall {r:.3f}, F1 {f:.3f}   (paper 0.98 / 0.97 / 0.97)")
    C = L.confusion_matrix(test.labels, pred)
    L.plot_confusion_matrix(C, title="CNN on the test split");
    wrong = pred != test.labels
    kinds, counts = np.unique(test.defects[wrong], return_counts=True)
    print("errors by defect kind ('' = good part called defective):", dict(zip(kinds.tolist(), counts.tolist())))
    ''')
    b.md(r'''
    ## 6. Deployment: ONNX and OpenCV's dnn

    The Pi Zero 2W has 512 MB and no torch. The trained network is exported to ONNX and run by
    OpenCV's `dnn` module, which the vision code already uses; the two give the same
    probabilities to about 1e-6.
    ''')
    b.code(r'''
    import tempfile, pathlib
    tmp = pathlib.Path(tempfile.mkdtemp())
    clf = L.OnnxClassifier(cnn.to_onnx(tmp / "cnn.onnx"))
    print("max |OpenCV - torch| =", np.abs(clf.predict_proba(test.images) - cnn.predict_proba(test.images)).max())
    for name, f in (("torch", cnn.predict_proba), ("OpenCV dnn", clf.predict_proba)):
        t0 = time.perf_counter()
        for i in range(50):
            f(test.images[i:i + 1])
        print(f"{name:10s}: {1e3 * (time.perf_counter() - t0) / 50:.2f} ms per crop")
    ''')
    b.md(r'''
    ## 7. From the camera to the classifier

    Seed 002 collected its crops with the detector of Fig A.5 and trimming. `capture_crops` does
    exactly that on a camera frame (here the synthetic worktable); `save_crops` and
    `load_image_folder` turn such crops into a data set of your own camera's pictures
    (`good/`, `defective/`).
    ''')
    b.code(r'''
    from labkit.vision import worktable, scara_camera
    scene = worktable(6, 0.5, seed=2)
    cam = scara_camera()
    frame, truth = scene.render(cam, seed=0)
    crops, blobs = L.capture_crops(frame, mask=scene.work_mask(cam))
    p = clf.predict_proba(crops)[:, 1]
    fig, ax = plt.subplots(1, len(crops), figsize=(2 * len(crops), 2.3))
    for a, c, q in zip(ax, crops, p):
        a.imshow(c[:, :, ::-1]); a.axis("off"); a.set_title(f"p(defect) {q:.2f}", fontsize=9)
    ''')
    b.md(r'''
    `labkit demo` runs the whole job: camera → detection → crops → classification → the SCARA (on
    the mock GPIO) sorts good and defective parts into two trays (`labkit.learn.run_sorting_demo`).
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# lab 08
# ---------------------------------------------------------------------------------------------
def lab_08():
    b = Builder("lab08", graded=True)
    b.md(rf'''
    # Lab 08 — Supervised defect classification

    **Learning objectives.** After this lab you can

    1. split an augmented data set by part so no part is on both sides (seed 002 {SEED}, §4);
    2. zero-centre images on the training set (Fig 15);
    3. build the CNN of Fig 16 in PyTorch;
    4. compute precision, recall, F1 and the confusion matrix by hand, and check them against
       scikit-learn (Fig 17);
    5. measure how much an image-level split leaks.

    **Robot.** Seed 002's parallel SCARA sorting galvanised parts.

    **How this lab is graded.** 14 points. Write code between the marked lines, then run the test
    cell under it. Visible checks catch typos and shapes; more run at grading. Later questions use
    labkit's reference implementation as input. Read `notebooks/08_defect_classification.ipynb` first.

    | question | points |
    |---|---|
    | 1 grouped split | 2 |
    | 2 zero-centring | 1 |
    | 3 the Fig 16 network | 3 |
    | 4 precision, recall, F1 | 3 |
    | 5 confusion matrix | 2 |
    | 6 leakage of an image-level split | 1 |
    | 7 reflection | 2 |
    ''')
    b.code(join(r'''
    import numpy as np
    import torch
    from sklearn import metrics as skm

    from labkit import learn as L
    from labkit.learn._common import fast_mode

    FAST = fast_mode()
    torch.set_num_threads(2)
    ds = L.make_parts_dataset(40 if FAST else 120, 40 if FAST else 120, seed=0)
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. A grouped, stratified split (2 points)

    `groups[i]` is the part that image `i` shows (its four rotations share it); `labels[i]` is 0
    (good) or 1 (defective). Write `grouped_split(groups, labels, fractions, seed)` returning three
    index arrays (train, val, test) such that

    - every part's images are in exactly one subset;
    - per class, validation and test get `floor(f * n_parts)` parts and training the rest
      (seed 002: 60/20/20);
    - the parts are chosen at random with `np.random.default_rng(seed)`.
    ''')
    b.answer("grouped_split", r'''
    def grouped_split(groups, labels, fractions=(0.6, 0.2, 0.2), seed=0):
        """(train_idx, val_idx, test_idx): a stratified split by part."""
        groups, labels = np.asarray(groups), np.asarray(labels)
        ### BEGIN SOLUTION
        rng = np.random.default_rng(seed)
        out = [[], [], []]
        for c in (0, 1):
            parts = rng.permutation(np.unique(groups[labels == c]))
            nv = int(np.floor(fractions[1] * len(parts) + 1e-9))
            nt = int(np.floor(fractions[2] * len(parts) + 1e-9))
            for k, chosen in enumerate((parts[nv + nt:], parts[:nv], parts[nv:nv + nt])):
                out[k].append(np.flatnonzero(np.isin(groups, chosen)))
        return tuple(np.sort(np.concatenate(o)) for o in out)
        ### END SOLUTION
    ''')
    b.test("test_grouped_split", 2, r'''
    tr_i, va_i, te_i = grouped_split(ds.groups, ds.labels, seed=0)
    assert len(tr_i) + len(va_i) + len(te_i) == len(ds), "every image must be in one subset"
    assert not set(ds.groups[tr_i]) & set(ds.groups[te_i]), "a part is in both training and test"
    assert ds.labels[te_i].mean() == 0.5, "the test set must be 50 % defective"
    ''', r'''
    for n_good, n_bad, seed in ((307, 307, 3), (50, 31, 8), (11, 9, 1)):
        labels = np.repeat(np.r_[np.zeros(n_good, int), np.ones(n_bad, int)], 4)
        groups = np.repeat(np.arange(n_good + n_bad), 4)
        parts = [grouped_split(groups, labels, (0.6, 0.2, 0.2), seed=seed)]
        sets = [set(groups[p]) for p in parts[0]]
        assert not (sets[0] & sets[1] or sets[0] & sets[2] or sets[1] & sets[2])
        for c, n in ((0, n_good), (1, n_bad)):
            per = [len(np.unique(groups[p][labels[p] == c])) for p in parts[0]]
            assert per[1] == int(np.floor(0.2 * n + 1e-9)) and per[2] == per[1] and sum(per) == n, per
        assert sum(len(p) for p in parts[0]) == len(labels)
        if n_good == 307:
            assert [len(p) for p in parts[0]] == [1480, 488, 488]
    a = grouped_split(ds.groups, ds.labels, seed=1)[2]
    assert not np.array_equal(a, grouped_split(ds.groups, ds.labels, seed=2)[2]), "use the seed"
    ''')
    b.md(r'''
    ## 2. Zero-centring (1 point)

    Seed 002 Fig 15: subtract the training set's mean image (per pixel and channel). Write
    `zero_centre(train_images, images)` returning float images of the same shape as `images`.
    ''')
    b.answer("zero_centre", r'''
    def zero_centre(train_images, images):
        ### BEGIN SOLUTION
        mean = np.asarray(train_images, dtype=np.float64).mean(axis=0)
        return np.asarray(images, dtype=np.float64) - mean
        ### END SOLUTION
    ''')
    b.test("test_zero_centre", 1, r'''
    tr, va, te = L.split_dataset(ds, seed=0)
    Zt = zero_centre(tr.images, tr.images)
    assert Zt.shape == tr.images.shape
    assert np.allclose(Zt.mean(axis=0), 0, atol=1e-6), "the training images must average to zero"
    ''', r'''
    ref = L.ZeroCentre().fit(tr.images).transform(te.images).transpose(0, 2, 3, 1)
    assert np.allclose(zero_centre(tr.images, te.images), ref, atol=1e-3)
    rng = np.random.default_rng(5)
    A, B = rng.integers(0, 256, (7, 4, 5, 3)).astype(np.uint8), rng.integers(0, 256, (3, 4, 5, 3)).astype(np.uint8)
    assert np.allclose(zero_centre(A, B), B.astype(float) - A.astype(float).mean(0))
    ''')
    b.md(r'''
    ## 3. The network of Fig 16 (3 points)

    Seed 002: "two convolutional 2D layers with 3×3 kernel and rectified linear unit activation
    function followed by max pooling layers with pool size 2×2. In the end, the output after
    pooling is flattened and returned after the dense layer with softmax activation."

    Write `fig16(f1, f2, size=90)` returning a `torch.nn.Sequential` that maps a batch
    (N, 3, size, size) to (N, 2) **logits** (leave the softmax to the loss / to `predict`):
    Conv2d(3, f1, 3, padding=1), ReLU, MaxPool2d(2), Conv2d(f1, f2, 3, padding=1), ReLU,
    MaxPool2d(2), Flatten, Linear(?, 2). Work out the `?`.
    ''')
    b.answer("fig16", r'''
    def fig16(f1=8, f2=16, size=90):
        nn = torch.nn
        ### BEGIN SOLUTION
        side = size // 2 // 2
        return nn.Sequential(nn.Conv2d(3, f1, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
                             nn.Conv2d(f1, f2, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
                             nn.Flatten(), nn.Linear(f2 * side * side, 2))
        ### END SOLUTION
    ''')
    b.test("test_fig16", 3, r'''
    net = fig16(8, 16)
    out = net(torch.zeros(5, 3, 90, 90))
    assert tuple(out.shape) == (5, 2), f"output shape {tuple(out.shape)}, expected (5, 2)"
    convs = [m for m in net.modules() if isinstance(m, torch.nn.Conv2d)]
    assert len(convs) == 2 and all(c.kernel_size == (3, 3) for c in convs), "two 3x3 convolutions"
    ''', r'''
    pools = [m for m in net.modules() if isinstance(m, torch.nn.MaxPool2d)]
    assert len(pools) == 2 and all(p.kernel_size in (2, (2, 2)) for p in pools)
    assert sum(isinstance(m, torch.nn.ReLU) for m in net.modules()) == 2
    lin = [m for m in net.modules() if isinstance(m, torch.nn.Linear)]
    assert len(lin) == 1 and lin[0].in_features == 16 * 22 * 22 and lin[0].out_features == 2
    for f1, f2, s in ((4, 6, 64), (3, 5, 28), (2, 2, 90)):
        assert tuple(fig16(f1, f2, s)(torch.zeros(2, 3, s, s)).shape) == (2, 2)
    ref = L.build_cnn(np.zeros((90, 90, 3), np.float32), (8, 16))
    n_ref = sum(p.numel() for p in ref.parameters())
    assert sum(p.numel() for p in net.parameters()) == n_ref, "same parameter count as labkit's Fig 16"
    ''')
    b.md(r'''
    labkit's `DefectCNN` is this network with the training loop (Adam, cross-entropy, early
    stopping). From here on the lab uses it, trained on this lab's smaller data set.
    ''')
    b.code(r'''
    tr, va, te = L.split_dataset(ds, seed=0)
    # no batch augmentation here: this cell only needs predictions to score, and must stay well
    # inside the grader's 30 s cell limit when several submissions are graded at once
    cnn = L.DefectCNN(max_epochs=6 if FAST else 15, augment=False, seed=0, progress=False)
    cnn.fit(tr.images, tr.labels, validation_data=(va.images, va.labels))
    y_pred = cnn.predict(te.images)
    y_true = te.labels
    print(cnn, f"test accuracy {np.mean(y_pred == y_true):.3f}")
    ''')
    b.md(r'''
    ## 4. Precision, recall and F1 by hand (3 points)

    Write `prf(y_true, y_pred, pos_label)` returning `(precision, recall, f1)` for the class
    `pos_label`; where a denominator is zero return 0.0 for that value (scikit-learn's
    `zero_division=0`). Use only numpy.
    ''')
    b.answer("prf", r'''
    def prf(y_true, y_pred, pos_label=1):
        y_true, y_pred = np.asarray(y_true), np.asarray(y_pred)
        ### BEGIN SOLUTION
        tp = np.sum((y_pred == pos_label) & (y_true == pos_label))
        fp = np.sum((y_pred == pos_label) & (y_true != pos_label))
        fn = np.sum((y_pred != pos_label) & (y_true == pos_label))
        p = tp / (tp + fp) if tp + fp else 0.0
        r = tp / (tp + fn) if tp + fn else 0.0
        f = 2 * p * r / (p + r) if p + r else 0.0
        return float(p), float(r), float(f)
        ### END SOLUTION
    ''')
    b.test("test_prf", 3, r'''
    t, p = np.array([1, 1, 1, 0, 0, 1]), np.array([1, 0, 1, 1, 0, 1])
    assert np.allclose(prf(t, p, 1), (0.75, 0.75, 0.75))
    assert np.allclose(prf(y_true, y_pred, 1), (skm.precision_score(y_true, y_pred), skm.recall_score(y_true, y_pred),
                                                skm.f1_score(y_true, y_pred)))
    ''', r'''
    rng = np.random.default_rng(802)
    for n in (1, 3, 10, 100, 490):
        t, p = rng.integers(0, 2, n), rng.integers(0, 2, n)
        for pos in (0, 1):
            ref = (skm.precision_score(t, p, pos_label=pos, zero_division=0),
                   skm.recall_score(t, p, pos_label=pos, zero_division=0),
                   skm.f1_score(t, p, pos_label=pos, zero_division=0))
            assert np.allclose(prf(t, p, pos), ref), (t, p, pos)
            assert np.allclose(prf(t, p, pos), L.precision_recall_f1(t, p, pos))
    assert np.allclose(prf([0, 0], [0, 0], 1), (0, 0, 0))       # no positives at all
    assert np.allclose(prf([1, 1], [0, 0], 1), (0, 0, 0))
    ''')
    b.md(r'''
    ## 5. The confusion matrix (2 points)

    Write `confusion(y_true, y_pred)`: a 2×2 integer array with `C[i, j]` = number of parts of
    true class `i` predicted as class `j` (scikit-learn's layout; rows = truth).
    ''')
    b.answer("confusion", r'''
    def confusion(y_true, y_pred):
        ### BEGIN SOLUTION
        y_true, y_pred = np.asarray(y_true), np.asarray(y_pred)
        C = np.zeros((2, 2), dtype=int)
        for i in range(2):
            for j in range(2):
                C[i, j] = np.sum((y_true == i) & (y_pred == j))
        return C
        ### END SOLUTION
    ''')
    b.test("test_confusion", 2, r'''
    C = confusion(y_true, y_pred)
    assert C.shape == (2, 2) and C.sum() == len(y_true)
    assert np.array_equal(confusion([0, 0, 1], [0, 1, 1]), [[1, 1], [0, 1]]), "rows are the true class"
    ''', r'''
    rng = np.random.default_rng(805)
    for n in (1, 7, 100):
        t, p = rng.integers(0, 2, n), rng.integers(0, 2, n)
        assert np.array_equal(confusion(t, p), skm.confusion_matrix(t, p, labels=[0, 1]))
    assert np.array_equal(confusion(y_true, y_pred), L.confusion_matrix(y_true, y_pred))
    assert np.array_equal(confusion([1, 1], [1, 1]), [[0, 0], [0, 2]])
    ''')
    b.md(r'''
    ## 6. How much does an image-level split leak? (1 point)

    Write `leak_fraction(train_groups, test_groups)`: the fraction of *test images* whose part
    (group) also has an image in the training set. For labkit's grouped split it is 0; compute it
    for the paper's image-level split below.
    ''')
    b.answer("leak_fraction", r'''
    def leak_fraction(train_groups, test_groups):
        ### BEGIN SOLUTION
        return float(np.isin(np.asarray(test_groups), np.asarray(train_groups)).mean())
        ### END SOLUTION
    ''')
    b.test("test_leak_fraction", 1, r'''
    tr_img, _, te_img = L.split_dataset(ds, grouped=False, seed=0)
    f = leak_fraction(tr_img.groups, te_img.groups)
    print(f"{f:.0%} of the image-level test set shows parts seen in training")
    assert 0.5 < f <= 1.0
    assert leak_fraction(tr.groups, te.groups) == 0.0
    ''', r'''
    assert leak_fraction([1, 2, 3], [3, 4, 5, 3]) == 0.5
    assert leak_fraction([0], [1, 1]) == 0.0 and leak_fraction([7, 1], [1]) == 1.0
    ''')
    b.md(r'''
    ## 7. Reflection (2 points)

    The paper reports P/R/F1 = 0.98/0.97/0.97 on 490 test images from an image-level split.
    (a) How could that split inflate the numbers, and which of your results above supports this?
    (b) On a sorting line, which error costs more, a false "good" or a false "defective" — and
    which metric would you therefore report first?
    ''')
    b.written("reflection", 2, r'''
    *Model answer.* (a) With an image-level split about three quarters or more of the test images
    show a part whose other rotations were trained on (question 6), so the network can recognise
    the part — its plating texture, its exact outline — instead of judging the defect; the test
    score then overstates how well a *new* part is classified. The grouped split is the honest
    protocol. (b) A defective part passed as good reaches the client, who may return the whole
    batch (seed 002 §4), while a good part called defective only costs one part: report recall on
    the defective class first (and tune the decision threshold for it), then precision.
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# 09 unsupervised anomaly detection: tutorial
# ---------------------------------------------------------------------------------------------
def tutorial_09():
    b = Builder("t09", graded=False)
    b.md(rf'''
    # 09 — Unsupervised anomaly detection: autoencoder, latent space, t-SNE

    **What you will learn**

    - seed 002's unsupervised protocol ({SEED}, §4 "Unsupervised classification of parts"):
      train only on good parts (738 training / 245 validation images), test on 490 images of which
      half are defective; 28×28 greyscale normalised input;
    - the convolutional autoencoder of Fig 18 (five convolutions with ReLU and two max-pools; five
      transposed convolutions), its loss (Fig 19), reconstructions (Fig 20) and latent images (Fig 21);
    - the paper's outlier rule: t-SNE of the latent vectors to 3-D, one cluster of good points,
      r_lim = mean distance of the good points to its centre (Figs 22–24);
    - why that rule cannot classify a new part (t-SNE is *transductive*), and an inductive detector
      with its threshold set on the validation parts only;
    - which class must be "positive" for the paper's P = 1.00, R = 0.96.

    **The robot.** Seed 002's parallel SCARA and its camera. The graded lab is
    `solutions/lab09_autoencoder.ipynb`. `LABKIT_FAST=1` shortens training.
    ''')
    b.code(r'''
    %matplotlib inline
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit import learn as L
    from labkit.learn._common import fast_mode

    FAST = fast_mode()
    N_PARTS = 60 if FAST else 307
    ds = L.make_parts_dataset(N_PARTS, N_PARTS, seed=0)
    train, val, test = L.split_dataset(ds, seed=0)
    good_train, good_val, test = L.autoencoder_split(train, val, test)
    print(f"autoencoder: {len(good_train)} good training, {len(good_val)} good validation, "
          f"{len(test)} test images ({test.labels.mean():.0%} defective)")
    ''')
    b.md(r'''
    ## 1. The input: 28×28 greyscale

    "To decrease the training time ... images were resized to 28×28 px, transformed into greyscale
    and normalized." A lot of the defect disappears at this size: spots become a pixel or two, a
    yellowish stain becomes a slightly darker grey.
    ''')
    b.code(r'''
    pick = np.linspace(0, len(test) - 1, 8).astype(int)
    G = L.to_gray(test.images[pick])
    fig, ax = plt.subplots(2, 8, figsize=(11, 3))
    for i, k in enumerate(pick):
        ax[0, i].imshow(test.images[k][:, :, ::-1]); ax[1, i].imshow(G[i, 0], cmap="gray", vmin=0, vmax=1)
        ax[0, i].set_title(test.defects[k] or "good", fontsize=8)
    for a in ax.ravel():
        a.axis("off")
    ''')
    b.md(r'''
    ## 2. The autoencoder of Fig 18, trained on good parts

    The encoder squeezes 28×28 = 784 pixels into a latent image of 4 channels of 7×7 (196 numbers);
    the decoder rebuilds the image from it. The loss is the mean squared error on standardised
    pixels, so the paper's converged value of about 0.15 would mean 85 % of the pixel variance is
    reconstructed.
    ''')
    b.code(r'''
    ae = L.ConvAutoencoder(max_epochs=8 if FAST else 100, seed=0, progress=False)
    ae.fit(good_train.images, validation_data=good_val.images)
    print(ae, f"{ae.fit_seconds_:.1f} s, final validation MSE {ae.history_[ae.best_epoch_ - 1]['val_loss']:.3f}")
    L.plot_training(ae.history_, title="autoencoder: MSE (Fig 19)")
    L.plot_reconstructions(ae.prepare(good_train.images[:8]), ae.reconstruct(good_train.images[:8]));
    ''')
    b.md(r'''
    ## 3. Latent images (Fig 21)

    Seed 002 reads the bright latent pixels as the part's gloss, fewer on defective parts. Compare
    the two rows.
    ''')
    b.code(r'''
    Zimg = ae.latent_images(test.images)
    good_i, bad_i = np.flatnonzero(test.labels == 0)[:6], np.flatnonzero(test.labels == 1)[:6]
    L.plot_latent_images(Zimg[good_i], Zimg[bad_i]);
    print("mean latent activation: good %.3f, defective %.3f" % (Zimg[test.labels == 0].mean(), Zimg[test.labels == 1].mean()))
    ''')
    b.md(r'''
    ## 4. The paper's rule: t-SNE and one cluster

    t-SNE places the 490 (here 488) test latent vectors in 3-D so that neighbours stay neighbours.
    The good points are taken as one cluster (k-means with k = 1: the centre is their mean), r_lim
    is the mean distance of the good points to the centre, and a point farther than r_lim is an
    outlier. Note what the rule needs: *which test points are good* — the paper computes the centre
    from the blue points.
    ''')
    b.code(r'''
    Z = ae.transform(test.images)
    rule = L.TSNERadiusRule(seed=0).fit(Z, good=test.labels == 0)
    E = rule.embedding_
    fig = plt.figure(figsize=(5, 4)); ax = fig.add_subplot(projection="3d")
    for c, col, name in ((0, "tab:blue", "good"), (1, "tab:red", "defective")):
        m = test.labels == c
        ax.scatter(*E[m].T, s=4, c=col, label=name)
    ax.legend(); ax.set_title(f"t-SNE of the latent space, r_lim = {rule.r_lim_:.2f}")
    for pos, name in ((0, "good"), (1, "defective")):
        p, r, f = L.precision_recall_f1(test.labels, rule.labels_, pos_label=pos)
        print(f"positive = {name:9s}: P {p:.3f}  R {r:.3f}  F1 {f:.3f}   (paper 1.00 / 0.96 / 0.98)")
    print("good points beyond r_lim:", rule.labels_[test.labels == 0].mean().round(3))
    ''')
    b.md(r'''
    **Which class is positive?** r_lim is the *mean* distance of the good points, so unless they all
    lie at the same distance some of them lie beyond it and are called defective. With "defective"
    positive, those are false positives and precision is below 1 — the paper's P = 1.00 is only
    possible with **"good" as the positive class**: then P = 1.00 says no defective part fell
    inside r_lim, R = 0.96 that 4 % of the good parts fell outside it. For that, the good
    distances must be skewed (a few far out pull the mean up). t-SNE tends to fill a cluster
    evenly, though, and for points spread evenly in a ball of radius R the mean distance is 3R/4,
    with only (3/4)³ ≈ 42 % of the points inside it. Compare that with the fraction printed above:
    what does it tell you about the paper's 0.96?

    ## 5. Why the rule cannot sort a new part

    t-SNE has no function from latent space to the picture: it optimises the positions of a fixed
    set of points. A new part means a new embedding of *all* the points — below, one extra point
    changes where the others end up. The robot sees one part at a time, so the rule is a
    visualisation, not a detector.
    ''')
    b.code(r'''
    again = L.TSNERadiusRule(seed=0).fit(np.vstack([Z, Z[:1] * 1.05]), good=np.r_[test.labels == 0, True])
    moved = np.linalg.norm(again.embedding_[:len(Z)] - E, axis=1)
    print(f"one extra point moves the old points by {np.median(moved):.2f} (median), r_lim was {rule.r_lim_:.2f}")
    try:
        rule.predict(Z[:1])
    except Exception as exc:
        print(type(exc).__name__, ":", str(exc)[:120], "...")
    ''')
    b.md(r'''
    ## 6. Inductive detectors

    Both fit on the training parts and pick their threshold on the validation parts only (the
    97.5 % quantile of their scores: about 2.5 % of good parts will be rejected), then score any new
    part alone: the distance of its latent vector to the training mean (per dimension scaled), its
    mean reconstruction error, or the largest reconstruction error of a 3×3 neighbourhood (a
    defect is local: averaged over the whole image it drowns in the small errors everywhere else).
    ''')
    b.code(r'''
    lat = L.LatentDistanceDetector().fit(ae.transform(good_train.images), Z_val=ae.transform(good_val.images))
    rec = L.ReconstructionDetector(ae).fit(good_val.images)
    loc = L.ReconstructionDetector(ae, reduce="local").fit(good_val.images)
    for name, pred in (("latent distance", lat.predict(Z)), ("reconstruction error", rec.predict(test.images)),
                       ("local recon. error", loc.predict(test.images))):
        p, r, f = L.precision_recall_f1(test.labels, pred, pos_label=1)
        print(f"{name:21s}: defective P {p:.3f} R {r:.3f} F1 {f:.3f}")
    missed = (test.labels == 1) & (loc.predict(test.images) == 0)
    print("defects the local error misses, by kind:", dict(zip(*np.unique(test.defects[missed], return_counts=True))))
    fig, ax = plt.subplots(figsize=(5, 3))
    s = rec.anomaly_score(test.images)
    ax.hist([s[test.labels == 0], s[test.labels == 1]], bins=30, label=["good", "defective"], stacked=False)
    ax.axvline(rec.threshold_, color="k", ls="--", label="threshold (validation)"); ax.legend()
    ax.set_xlabel("reconstruction error");
    ''')
    b.md(r'''
    The unsupervised detectors see far less than the CNN of lab 08: 28×28 grey pixels, no example
    of a defect. Defects that change the *brightness* locally — spots, scratches, white rust, the
    dull patch — stand out in the local error; most of the misses are the brownish stain, a change
    of *colour*. Look at its greyscale image in section 1: which step of the pipeline loses it, and
    what would you change? The latent distance hardly works at all: why might a vector that must
    rebuild the whole image (part, pose, light) be a poor measure of the state of its plating? The
    benchmark (`benchmarks/learn.py`) prints all of these beside the paper's numbers.
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# lab 09
# ---------------------------------------------------------------------------------------------
def lab_09():
    b = Builder("lab09", graded=True)
    b.md(rf'''
    # Lab 09 — Unsupervised anomaly detection

    **Learning objectives.** After this lab you can

    1. prepare seed 002's autoencoder input ({SEED}, §4: 28×28 greyscale, normalised);
    2. build the convolutional autoencoder of Fig 18;
    3. implement the one-cluster radius rule of Figs 23–24;
    4. explain which class must be positive for the paper's P = 1.00;
    5. choose an inductive detector's threshold on validation data only.

    **Robot.** Seed 002's parallel SCARA sorting galvanised parts.

    **How this lab is graded.** 13 points. Later questions use labkit's reference implementation
    as input. Read `notebooks/09_anomaly_detection.ipynb` first.

    | question | points |
    |---|---|
    | 1 28×28 greyscale input | 1 |
    | 2 the Fig 18 autoencoder | 3 |
    | 3 the radius rule | 3 |
    | 4 the positive class | 1 + 1 |
    | 5 a validation threshold | 2 |
    | 6 reflection | 2 |
    ''')
    b.code(join(r'''
    import numpy as np
    import torch

    from labkit import learn as L
    from labkit.learn._common import fast_mode

    FAST = fast_mode()
    torch.set_num_threads(2)
    ds = L.make_parts_dataset(40 if FAST else 100, 40 if FAST else 100, seed=1)
    good_train, good_val, test = L.autoencoder_split(*L.split_dataset(ds, seed=0))
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. The input (1 point)

    Write `gray28(images)`: BGR `uint8` images (N, H, W, 3) → float32 (N, 1, 28, 28) in [0, 1]:
    `cv2.cvtColor(..., cv2.COLOR_BGR2GRAY)`, `cv2.resize(..., (28, 28), interpolation=cv2.INTER_AREA)`,
    divide by 255.
    ''')
    b.answer("gray28", r'''
    import cv2

    def gray28(images):
        ### BEGIN SOLUTION
        out = np.empty((len(images), 1, 28, 28), np.float32)
        for i, img in enumerate(images):
            g = cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_BGR2GRAY)
            out[i, 0] = cv2.resize(g, (28, 28), interpolation=cv2.INTER_AREA) / 255.0
        return out
        ### END SOLUTION
    ''')
    b.test("test_gray28", 1, r'''
    G = gray28(test.images[:5])
    assert G.shape == (5, 1, 28, 28) and G.dtype == np.float32
    assert 0 <= G.min() and G.max() <= 1
    ''', r'''
    assert np.allclose(gray28(test.images), L.to_gray(test.images), atol=1e-6)
    assert np.allclose(gray28(good_train.images[:3]), L.to_gray(good_train.images[:3]), atol=1e-6)
    ''')
    b.md(r'''
    ## 2. The autoencoder of Fig 18 (3 points)

    "The encoder consists of five convolutional 2D layers with a rectified linear unit activation
    function and two max pooling layers. The decoder is constructed from five up-sampling
    transposed convolutional layers."

    Write `fig18(c1=8, c2=16, latent=4)` returning `(encoder, decoder)`, two `torch.nn.Sequential`:

    - encoder: (N, 1, 28, 28) → (N, latent, 7, 7) with exactly five `Conv2d` (3×3, padding 1), a
      `ReLU` after each, and two `MaxPool2d(2)`;
    - decoder: (N, latent, 7, 7) → (N, 1, 28, 28) with exactly five `ConvTranspose2d`; use
      `kernel_size=4, stride=2, padding=1` for the two that double the size and
      `kernel_size=3, padding=1` for the others; ReLU between them, none at the end.
    ''')
    b.answer("fig18", r'''
    def fig18(c1=8, c2=16, latent=4):
        nn = torch.nn
        ### BEGIN SOLUTION
        enc = nn.Sequential(
            nn.Conv2d(1, c1, 3, padding=1), nn.ReLU(), nn.Conv2d(c1, c1, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(c1, c2, 3, padding=1), nn.ReLU(), nn.Conv2d(c2, c2, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(c2, latent, 3, padding=1), nn.ReLU())
        dec = nn.Sequential(
            nn.ConvTranspose2d(latent, c2, 3, padding=1), nn.ReLU(),
            nn.ConvTranspose2d(c2, c2, 4, stride=2, padding=1), nn.ReLU(),
            nn.ConvTranspose2d(c2, c1, 3, padding=1), nn.ReLU(),
            nn.ConvTranspose2d(c1, c1, 4, stride=2, padding=1), nn.ReLU(),
            nn.ConvTranspose2d(c1, 1, 3, padding=1))
        return enc, dec
        ### END SOLUTION
    ''')
    b.test("test_fig18", 3, r'''
    enc, dec = fig18()
    z = enc(torch.zeros(3, 1, 28, 28))
    assert tuple(z.shape) == (3, 4, 7, 7), f"latent shape {tuple(z.shape)}"
    assert tuple(dec(z).shape) == (3, 1, 28, 28)
    count = lambda net, t: sum(isinstance(m, t) for m in net.modules())
    assert count(enc, torch.nn.Conv2d) == 5 and count(enc, torch.nn.MaxPool2d) == 2
    ''', r'''
    assert count(dec, torch.nn.ConvTranspose2d) == 5 and count(dec, torch.nn.Conv2d) == 0
    assert count(enc, torch.nn.ReLU) == 5
    assert not isinstance(list(dec.modules())[-1], torch.nn.ReLU), "no ReLU on the output"
    for c1, c2, lat in ((4, 6, 2), (3, 3, 1)):
        e, d = fig18(c1, c2, lat)
        zz = e(torch.zeros(2, 1, 28, 28))
        assert tuple(zz.shape) == (2, lat, 7, 7) and tuple(d(zz).shape) == (2, 1, 28, 28)
    ref, ref_enc = L.build_autoencoder((8, 16), 4)
    n = lambda net: sum(p.numel() for p in net.parameters())
    assert n(enc) == n(ref_enc) and n(enc) + n(dec) == n(ref)
    ''')
    b.md(r'''
    From here on the lab uses labkit's `ConvAutoencoder` (this network plus the training loop),
    trained on the good parts only.
    ''')
    b.code(r'''
    ae = L.ConvAutoencoder(max_epochs=6 if FAST else 20, seed=0, progress=False)
    ae.fit(good_train.images, validation_data=good_val.images)
    Z_test = ae.transform(test.images)
    E = L.TSNERadiusRule(seed=0).fit(Z_test, good=test.labels == 0).embedding_   # 3-D t-SNE of the test latents
    print(ae, E.shape)
    ''')
    b.md(r'''
    ## 3. The radius rule (3 points)

    Seed 002: "We assume that only blue points are known, which forms one cluster (k = 1). Then we
    calculate the average of these points which corresponds to the cluster center. Next, we
    calculate the distance of each blue point to the cluster centre and average them, which gives
    us the limiting distance (r_lim = 17.58). The point is considered an outlier if its distance to
    the cluster centre is greater than r_lim."

    Write `radius_rule(E, good)` for an embedding `E` (n, d) and a boolean mask `good` (the known
    good points) returning `(labels, centre, r_lim)`: labels 1 (outlier) or 0, for every row of `E`.
    ''')
    b.answer("radius_rule", r'''
    def radius_rule(E, good):
        E, good = np.asarray(E, dtype=float), np.asarray(good, dtype=bool)
        ### BEGIN SOLUTION
        centre = E[good].mean(axis=0)
        r_lim = np.linalg.norm(E[good] - centre, axis=1).mean()
        labels = (np.linalg.norm(E - centre, axis=1) > r_lim).astype(int)
        return labels, centre, float(r_lim)
        ### END SOLUTION
    ''')
    b.test("test_radius_rule", 3, r'''
    labels, centre, r_lim = radius_rule(E, test.labels == 0)
    assert labels.shape == (len(E),) and centre.shape == (3,)
    ref = L.radius_rule(E, test.labels == 0)
    assert np.allclose(centre, ref[1]) and np.isclose(r_lim, ref[2])
    ''', r'''
    assert np.array_equal(labels, ref[0])
    rng = np.random.default_rng(903)
    for d in (2, 3, 5):
        X = rng.normal(0, 1, (60, d)); g = rng.uniform(size=60) < 0.6
        ours, theirs = radius_rule(X, g), L.radius_rule(X, g)
        assert np.array_equal(ours[0], theirs[0]) and np.allclose(ours[1], theirs[1]) and np.isclose(ours[2], theirs[2])
    lab, c, r = radius_rule([[0, 0], [2, 0], [10, 0]], [True, True, False])
    assert np.allclose(c, [1, 0]) and np.isclose(r, 1.0) and lab.tolist() == [0, 0, 1]
    ''')
    b.md(r'''
    ## 4. Which class is positive? (1 + 1 points)

    (a) Write `fraction_beyond_mean(d)`: the fraction of distances in `d` that are strictly greater
    than their mean. (b) Set `POSITIVE` to the class name (`"good"` or `"defective"`) under which the
    paper's precision of 1.00 for the radius rule is possible at all. Think about (a) applied to the
    good points' distances.
    ''')
    b.answer("fraction_beyond_mean", r'''
    def fraction_beyond_mean(d):
        ### BEGIN SOLUTION
        d = np.asarray(d, dtype=float)
        return float(np.mean(d > d.mean()))
        ### END SOLUTION
    ''')
    b.test("test_fraction_beyond_mean", 1, r'''
    assert np.isclose(fraction_beyond_mean([1, 1, 1, 5]), 0.25)
    d_good = np.linalg.norm(E[test.labels == 0] - E[test.labels == 0].mean(0), axis=1)
    print(f"{fraction_beyond_mean(d_good):.0%} of the good test points lie beyond r_lim")
    ''', r'''
    rng = np.random.default_rng(904)
    for _ in range(5):
        d = rng.exponential(size=50)
        assert np.isclose(fraction_beyond_mean(d), np.mean(d > d.mean()))
    assert fraction_beyond_mean([2, 2, 2]) == 0.0
    ''')
    b.answer("positive", r'''
    # "good" or "defective"
    ### BEGIN SOLUTION
    POSITIVE = "good"
    ### END SOLUTION
    ''')
    b.test("test_positive", 1, r'''
    assert POSITIVE in ("good", "defective")
    ''', r'''
    assert POSITIVE == "good"
    ''')
    b.md(r'''
    ## 5. An inductive detector's threshold (2 points)

    The robot must judge one part at a time, so it needs a score that can be computed for a new
    part alone (here: the reconstruction error) and a threshold fixed *before* the test. Write
    `validation_threshold(val_scores, reject=0.025)`: the threshold above which a fraction
    `reject` of the (good) validation scores lie, i.e. their `1 - reject` quantile (`np.quantile`).
    ''')
    b.answer("validation_threshold", r'''
    def validation_threshold(val_scores, reject=0.025):
        ### BEGIN SOLUTION
        return float(np.quantile(np.asarray(val_scores, dtype=float), 1 - reject))
        ### END SOLUTION
    ''')
    b.test("test_validation_threshold", 2, r'''
    s_val = ae.reconstruction_error(good_val.images)
    thr = validation_threshold(s_val)
    assert np.isclose(np.mean(s_val > thr), 0.025, atol=0.02)
    pred = (ae.reconstruction_error(test.images) > thr).astype(int)
    print("defective P/R/F1:", np.round(L.precision_recall_f1(test.labels, pred, 1), 3))
    ''', r'''
    det = L.ReconstructionDetector(ae, quantile=0.975).fit(good_val.images)
    assert np.isclose(thr, det.threshold_)
    rng = np.random.default_rng(905)
    x = rng.normal(size=1000)
    for r in (0.01, 0.1, 0.5):
        assert np.isclose(validation_threshold(x, r), np.quantile(x, 1 - r))
    ''')
    b.md(r'''
    ## 6. Reflection (2 points)

    Seed 002 evaluates the radius rule on a t-SNE embedding of the test set, with the centre taken
    from the test set's good points. Explain in a few sentences why this number does not tell you how
    the robot would sort tomorrow's parts, and what you would report instead.
    ''')
    b.written("reflection", 2, r'''
    *Model answer.* t-SNE is transductive: it embeds a fixed set of points and has no mapping for a
    new one, so the rule can only be applied by re-embedding everything, and the picture (and r_lim)
    changes every time. Worse, the cluster centre and r_lim come from knowing which *test* points are
    good — labels a sorting robot never has. The number is therefore a description of this test set,
    not a prediction. Report instead an inductive detector (latent distance or reconstruction error)
    fitted on training parts, its threshold chosen on validation parts only, evaluated once on
    held-out parts (grouped by part), with precision and recall for the defective class.
    ''')
    return b


LABS = {
    "notebooks/08_defect_classification.ipynb": tutorial_08,
    "solutions/lab08_cnn.ipynb": lab_08,
    "notebooks/09_anomaly_detection.ipynb": tutorial_09,
    "solutions/lab09_autoencoder.ipynb": lab_09,
}


def main(argv):
    return _ml.write_or_check(LABS, argv, "make_learn_labs.py")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
