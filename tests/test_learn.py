"""labkit.learn without torch: data, splits, metrics vs scikit-learn, folders, crops, outlier rules, bad input."""

import subprocess
import sys

import numpy as np
import pytest

from labkit.errors import InputError
from labkit import learn as L


# -- import discipline -----------------------------------------------------------------------
def test_import_labkit_learn_does_not_import_torch():
    code = "import sys, labkit.learn; print('torch' in sys.modules, 'matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]



def test_deploy_imports_neither_model_module():
    """export_onnx is generic (issue 17): labkit.learn.deploy, the Pi's side, loads no model class and no torch."""
    code = ("import sys, labkit.learn.deploy, labkit.learn as L; L.OnnxClassifier; "
            "print(sorted(m for m in ('labkit.learn.cnn', 'labkit.learn.autoencoder', 'torch') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["[]"], f"importing labkit.learn.deploy also imported {r.stdout.strip()}"
    # ... while the models use it, and the package still gives every public name
    code = ("import sys, labkit.learn as L; L.DefectCNN; "
            "print('labkit.learn.deploy' in sys.modules, all(hasattr(L, n) for n in L.__all__))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert r.returncode == 0 and r.stdout.split() == ["True", "True"], (r.stdout, r.stderr[-2000:])
    with pytest.raises(AttributeError, match="no attribute 'DefectCNNN'"):
        _ = L.DefectCNNN


def test_export_onnx_says_what_a_model_must_provide(tmp_path):
    from labkit.learn.deploy import OnnxSpec

    class Spec:                              # a model returning this spec, before torch is involved at all
        def __init__(self, **kw):
            self.kw = {"module": None, "input_shape": (3, 8, 8), "inputs": ("x",), "outputs": ("y",),
                       "kind": "scorer", **kw}

        def onnx_spec(self):
            return OnnxSpec(**self.kw)

    with pytest.raises(InputError, match="onnx_spec.*got a list"):
        L.export_onnx([1, 2], tmp_path / "m.onnx")
    with pytest.raises(InputError, match="must return a labkit.learn.deploy.OnnxSpec; got dict"):
        L.export_onnx(type("M", (), {"onnx_spec": lambda self: {}})(), tmp_path / "m.onnx")
    for kw, msg in [({"input_shape": (1, 0, 8)}, "input_shape must be positive ints"),
                    ({"input_shape": (3, 8.0, 8)}, "input_shape must be positive ints"),
                    ({"inputs": ()}, "inputs must be a non-empty list"),
                    ({"outputs": ("y", "y")}, "outputs must be a non-empty list of distinct"),
                    ({"inputs": ("a", "b")}, "traces one input"),
                    ({"outputs": ("x",)}, "share the name"),
                    ({"kind": ""}, "kind must be a non-empty string"),
                    ({"metadata": {"opset": 9}}, r"may not set \['opset'\]"),
                    ({"metadata": {"mean": np.zeros(3)}}, "metadata must be JSON-able"),
                    ({}, "module must be a torch.nn.Module; got NoneType")]:
        with pytest.raises(InputError, match=msg):
            L.export_onnx(Spec(**kw), tmp_path / "m.onnx")
    assert not (tmp_path / "m.onnx").exists() and not (tmp_path / "m.onnx.json").exists()


# -- data -------------------------------------------------------------------------------------
def test_render_sample_is_seeded_and_severity_zero_is_the_clean_part():
    a = L.render_sample("disc", "matte", 0.8, seed=3)
    assert a.shape == (90, 90, 3) and a.dtype == np.uint8
    assert np.array_equal(a, L.render_sample("disc", "matte", 0.8, seed=3))
    clean = L.render_sample("disc", None, 0.0, seed=3)
    assert np.array_equal(L.render_sample("disc", "matte", 0.0, seed=3), clean)
    for kind in L.DEFECT_KINDS:   # every defect changes the part, more at higher severity
        d1 = np.abs(L.render_sample("bracket", kind, 0.3, seed=5).astype(int) - L.render_sample("bracket", None, 0, seed=5))
        d2 = np.abs(L.render_sample("bracket", kind, 1.0, seed=5).astype(int) - L.render_sample("bracket", None, 0, seed=5))
        assert 0 < d1.sum() < d2.sum(), kind


@pytest.mark.parametrize("kw", [dict(kind="gear"), dict(defect="rust"), dict(severity=1.5), dict(size_px=4)])
def test_render_sample_bad_arguments(kw):
    with pytest.raises(InputError):
        L.render_sample(**kw)


def test_dataset_rotations_share_a_group_and_are_exact_quarter_turns():
    ds = L.make_parts_dataset(3, 2, seed=1)
    assert len(ds) == 20 and ds.images.shape == (20, 90, 90, 3)
    assert (np.bincount(ds.labels) == [12, 8]).all()
    for g in np.unique(ds.groups):
        idx = np.flatnonzero(ds.groups == g)
        assert sorted(ds.rotations[idx]) == [0, 1, 2, 3] and len(set(ds.labels[idx])) == 1
        base = ds.images[idx[ds.rotations[idx] == 0][0]]
        for i in idx:
            assert np.array_equal(ds.images[i], np.rot90(base, ds.rotations[i]))
    again = L.make_parts_dataset(3, 2, seed=1)
    assert np.array_equal(again.images, ds.images)
    assert not np.array_equal(L.make_parts_dataset(3, 2, seed=2).images, ds.images)


def _fake(n_per_class=307, k=4):
    """A data set with seed 002's structure but 1x1 images (splits only look at labels and groups)."""
    n = 2 * n_per_class
    labels = np.repeat(np.r_[np.zeros(n_per_class, int), np.ones(n_per_class, int)], k)
    groups = np.repeat(np.arange(n), k)
    return L.PartsDataset(np.zeros((n * k, 1, 1, 3), np.uint8), labels, groups, np.tile(np.arange(k), n),
                          np.where(labels == 1, "spot", ""), labels.astype(float))


def test_paper_split_sizes_and_class_balance():
    ds = _fake()
    assert len(ds) == L.PAPER_COUNTS["images"] == 2456
    tr, va, te = L.split_dataset(ds, grouped=False, seed=0)       # the paper's image-level split
    assert (len(tr), len(va), len(te)) == L.PAPER_COUNTS["split"] == (1476, 490, 490)
    for s in (tr, va, te):
        assert s.labels.mean() == 0.5
    assert set(tr.groups) & set(te.groups), "an image-level split leaks rotations of one part"
    tr, va, te = L.split_dataset(ds, seed=0)                      # labkit's default: grouped
    assert (len(tr), len(va), len(te)) == (1480, 488, 488)
    for s in (tr, va, te):
        assert s.labels.mean() == 0.5
    assert not (set(tr.groups) & set(va.groups) or set(tr.groups) & set(te.groups) or set(va.groups) & set(te.groups))
    assert len(tr) + len(va) + len(te) == len(ds)
    g, v, t = L.autoencoder_split(tr, va, te)
    assert (len(g), len(v), len(t)) == (740, 244, 488) and g.labels.sum() == v.labels.sum() == 0


def test_split_is_seeded_and_checks_fractions():
    ds = _fake(20)
    a = L.split_dataset(ds, seed=4)[2].groups
    assert np.array_equal(a, L.split_dataset(ds, seed=4)[2].groups)
    assert not np.array_equal(a, L.split_dataset(ds, seed=5)[2].groups)
    with pytest.raises(InputError):
        L.split_dataset(ds, (0.5, 0.2, 0.2))


def test_zero_centring_uses_the_training_mean():
    rng = np.random.default_rng(0)
    X = rng.integers(0, 256, (10, 6, 6, 3), dtype=np.uint8)
    zc = L.ZeroCentre().fit(X)
    Z = zc.transform(X)
    assert Z.shape == (10, 3, 6, 6) and np.allclose(Z.mean(axis=0), 0, atol=1e-4)
    assert np.allclose(zc.transform(X[:1])[0], (X[0].astype(float) - X.mean(0)).transpose(2, 0, 1), atol=1e-4)
    with pytest.raises(InputError):
        zc.transform(X[:, :5])                        # wrong size
    with pytest.raises(InputError):
        L.ZeroCentre().transform(X)                   # not fitted


def test_to_gray_is_28x28_in_unit_range():
    G = L.to_gray(L.make_parts_dataset(1, 1, rotations=None, seed=0).images)
    assert G.shape == (2, 1, 28, 28) and G.dtype == np.float32 and 0 <= G.min() and G.max() <= 1


# -- metrics = scikit-learn ---------------------------------------------------------------------
def test_metrics_equal_sklearn():
    skm = pytest.importorskip("sklearn.metrics")
    rng = np.random.default_rng(7)
    cases = [rng.integers(0, 2, (2, n)) for n in (1, 2, 5, 50, 490)]
    cases += [np.array([[0, 0, 0], [0, 0, 0]]), np.array([[1, 1, 0], [0, 0, 0]]), np.array([[0, 0], [1, 1]])]
    for t, p in cases:
        for pos in (0, 1):
            ours = L.precision_recall_f1(t, p, pos_label=pos)
            ref = (skm.precision_score(t, p, pos_label=pos, zero_division=0),
                   skm.recall_score(t, p, pos_label=pos, zero_division=0),
                   skm.f1_score(t, p, pos_label=pos, zero_division=0))
            assert np.allclose(ours, ref), (t, p, pos)
        assert np.array_equal(L.confusion_matrix(t, p), skm.confusion_matrix(t, p, labels=[0, 1]))
    rep = L.classification_report(*cases[3])
    assert rep["accuracy"] == skm.accuracy_score(*cases[3])


def test_metrics_bad_input():
    with pytest.raises(InputError):
        L.precision_recall_f1([0, 1], [0])
    with pytest.raises(InputError):
        L.confusion_matrix([], [])


def test_confusion_matrix_plot():
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    ax = L.plot_confusion_matrix(np.array([[240, 5], [8, 237]]))
    assert len(ax.texts) == 4
    with pytest.raises(InputError):
        L.plot_confusion_matrix(np.zeros((3, 2)))


# -- image folders ------------------------------------------------------------------------------
def _write(folder, images):
    import cv2
    folder.mkdir(parents=True, exist_ok=True)
    for i, im in enumerate(images):
        assert cv2.imwrite(str(folder / f"{i:03d}.png"), im)


def test_image_folder_round_trip(tmp_path):
    ds = L.make_parts_dataset(2, 2, rotations=None, seed=0)
    L.save_crops(ds.images[ds.labels == 0], tmp_path / "good")
    L.save_crops(ds.images[ds.labels == 1], tmp_path / "defective")
    back = L.load_image_folder(tmp_path)
    assert np.array_equal(back.images, ds.images) and np.array_equal(back.labels, ds.labels)
    aug = L.rotate_augment(back)
    assert len(aug) == 16 and len(np.unique(aug.groups)) == 4


def test_image_folder_errors(tmp_path):
    ok = np.full((90, 90, 3), 128, np.uint8)
    with pytest.raises(InputError, match="does not exist"):
        L.load_image_folder(tmp_path / "nowhere")
    _write(tmp_path / "good", [ok])
    with pytest.raises(InputError, match="class folder .*defective.* is missing"):
        L.load_image_folder(tmp_path)
    (tmp_path / "defective").mkdir()
    with pytest.raises(InputError, match="holds no images"):
        L.load_image_folder(tmp_path)
    _write(tmp_path / "defective", [np.zeros((64, 90, 3), np.uint8)])
    with pytest.raises(InputError, match="90x64 px; expected 90x90"):
        L.load_image_folder(tmp_path)
    assert len(L.load_image_folder(tmp_path, resize=True)) == 2
    _write(tmp_path / "defective", [np.zeros((90, 90), np.uint8)])
    with pytest.raises(InputError, match="1 channel"):
        L.load_image_folder(tmp_path)
    _write(tmp_path / "defective", [np.zeros((90, 90, 4), np.uint8)])
    with pytest.raises(InputError, match="4 channel"):
        L.load_image_folder(tmp_path)
    (tmp_path / "defective" / "000.png").write_bytes(b"not a png")
    with pytest.raises(InputError, match="could not be read"):
        L.load_image_folder(tmp_path)


def test_capture_crops_cuts_every_detected_part():
    from labkit.vision import scara_camera, worktable
    scene = worktable(5, 0.4, seed=3)
    cam = scara_camera()
    img, truth = scene.render(cam, seed=0)
    crops, blobs = L.capture_crops(img, mask=scene.work_mask(cam))
    assert crops.shape == (5, 90, 90, 3) and len(blobs) == 5
    for c, b in zip(crops, blobs):   # the part sits in the middle of its crop: bright centre ring, table corners
        assert c[:8, :8].mean() < 90 and c[30:60, 30:60].max() > 150
    edge = L.capture_crops(img, blobs=[type(blobs[0])((2.0, 3.0), 10, (0, 0, 4, 4), np.zeros((1, 2), int), 0.0)])[0]
    assert edge.shape == (1, 90, 90, 3)
    with pytest.raises(InputError):
        L.capture_crops(np.zeros((10, 10), np.uint8))


# -- outlier rules -----------------------------------------------------------------------------
def test_radius_rule_is_seed_002s():
    E = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0], [10, 0, 0], [0.5, 0, 0]])
    good = np.array([True, True, True, False, False])
    labels, c, r, d = L.radius_rule(E, good)
    assert np.allclose(c, [2 / 3, 1 / 3, 0])
    assert r == pytest.approx(np.mean(np.linalg.norm(E[:3] - c, axis=1)))
    assert labels.tolist() == (d > r).astype(int).tolist() and labels[3] == 1
    # with "good" as the positive class some good point is always beyond the mean distance
    assert labels[good].any()


def test_tsne_rule_is_transductive():
    pytest.importorskip("sklearn")
    rng = np.random.default_rng(0)
    Z = np.vstack([rng.normal(0, 1, (40, 8)), rng.normal(6, 1, (10, 8))])
    good = np.r_[np.ones(40, bool), np.zeros(10, bool)]
    rule = L.TSNERadiusRule(perplexity=10, seed=0).fit(Z, good=good)
    assert rule.embedding_.shape == (50, 3) and rule.predict(Z).shape == (50,)
    far = rule.labels_[~good].mean()
    assert far >= 0.8, f"only {far:.0%} of the 10 far points lie beyond r_lim; expected at least 8 of them"
    with pytest.raises(InputError, match="transductive"):
        rule.predict(Z[:5])
    with pytest.raises(InputError):
        L.TSNERadiusRule().fit(Z)                    # neither good= nor known_good=
    with pytest.raises(InputError, match="identical"):  # a collapsed encoder, not a silent NaN embedding
        L.TSNERadiusRule().fit(np.zeros((20, 4)), good=np.ones(20, bool))
    rule2 = L.TSNERadiusRule(perplexity=10, seed=0).fit(Z[35:], known_good=Z[:35])
    assert rule2.labels_.shape == (15,) and set(np.unique(rule2.labels_)) <= {0, 1}
    assert rule2.known_embedding_.shape == (35, 3)
    assert rule2.r_lim_ == pytest.approx(np.linalg.norm(rule2.known_embedding_ - rule2.centre_, axis=1).mean())


def test_latent_distance_detector_threshold_from_validation_only():
    rng = np.random.default_rng(1)
    Ztr, Zval = rng.normal(0, 1, (200, 5)), rng.normal(0, 1, (100, 5))
    det = L.LatentDistanceDetector(quantile=0.9).fit(Ztr, Z_val=Zval)
    assert det.offset_ == pytest.approx(np.quantile(det.score_samples(Zval), 0.1))
    assert det.is_defective(Zval).mean() == pytest.approx(0.1, abs=0.011)
    assert (det.predict(rng.normal(5, 1, (20, 5))) == -1).all()
    with pytest.raises(InputError):
        det.predict(np.zeros((3, 4)))


def test_outlier_scores_are_higher_for_inliers():
    """score_samples in scikit-learn's sense (higher = more normal), as the CNN's and the autoencoder's:
    a far point ranks below a good one, ROC AUC against "good" above 0.5, and predict agrees with it."""
    pytest.importorskip("sklearn")
    from sklearn.metrics import roc_auc_score

    rng = np.random.default_rng(0)
    Z = np.vstack([rng.normal(0, 1, (40, 8)), rng.normal(6, 1, (10, 8))])
    good = np.r_[np.ones(40, bool), np.zeros(10, bool)]
    lat = L.LatentDistanceDetector(quantile=0.9).fit(rng.normal(0, 1, (200, 8)), Z_val=rng.normal(0, 1, (100, 8)))
    s = lat.score_samples(np.vstack([np.zeros(8), np.full(8, 6.0)]))
    assert s[0] > s[1], f"LatentDistanceDetector: the centre scores {s[0]:.3f}, a far point {s[1]:.3f}"
    assert np.array_equal(lat.predict(Z), np.where(lat.score_samples(Z) < lat.offset_, -1, 1))
    rule = L.TSNERadiusRule(perplexity=10, seed=0).fit(Z, good=good)
    for name, score in (("LatentDistanceDetector", lat.score_samples(Z)), ("TSNERadiusRule", rule.score_samples(Z))):
        auc = roc_auc_score(good, score)
        assert auc > 0.5, f"{name}: ROC AUC {auc:.3f} of score_samples against 'good' (higher must mean good)"
        assert score[~good].mean() < score[good].mean(), f"{name}: far points score higher than good ones on average"
    assert np.array_equal(rule.labels_, (rule.score_samples(Z) < -rule.r_lim_).astype(int))
    assert np.array_equal(rule.labels_, rule.is_defective(Z)) and np.array_equal(rule.predict(Z), 1 - 2 * rule.labels_)


def test_every_calibrated_defect_survives_28x28_greyscale():
    import cv2

    def g28(img):
        return cv2.resize(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY), (28, 28), interpolation=cv2.INTER_AREA).astype(float)

    for kind in L.DEFECT_KINDS:
        for s in range(6):
            k = ("disc", "bracket")[s % 2]
            diff = np.abs(g28(L.render_sample(k, kind, 0.6, seed=s)) - g28(L.render_sample(k, None, 0, seed=s)))
            assert diff.max() > 12 and (diff > 6).sum() >= 3, (kind, s, diff.max(), (diff > 6).sum())
    with pytest.raises(InputError):
        L.render_sample(style="photo")


def test_sorting_demo_uses_the_shipped_model_without_torch():
    from labkit.learn.demo_classifier import SHIPPED_MODEL

    assert SHIPPED_MODEL.is_file() and 10_000 < SHIPPED_MODEL.stat().st_size < 1_000_000
    code = ("import sys\n"
            "class NoTorch:\n"                                     # torch unimportable in this process
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name.split('.')[0] == 'torch': raise ModuleNotFoundError('no torch here')\n"
            "sys.meta_path.insert(0, NoTorch())\n"
            "from labkit.cells import run_sorting_demo\n"
            "s = run_sorting_demo(seed=0, n_parts=6)\n"
            "print(s.classified, s.correct, 'torch' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out[0] == "6" and int(out[1]) >= 5 and out[2] == "False"


@pytest.mark.parametrize("env, asked, got", [(None, 2, 2), ("1", 2, 1), ("4", 2, 2), ("", 3, 3), ("x", 2, 2)])
def test_torch_threads_respect_omp_num_threads(monkeypatch, env, asked, got):
    from labkit.learn._common import torch_threads

    if env is None:
        monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    else:
        monkeypatch.setenv("OMP_NUM_THREADS", env)
    assert torch_threads(asked) == got


def test_tsne_rule_takes_the_exact_gradient_for_small_sets(monkeypatch):
    pytest.importorskip("sklearn")
    import sklearn.manifold

    seen = []
    real = sklearn.manifold.TSNE

    def spy(*a, **k):
        seen.append(k["method"])
        return real(*a, **k)

    monkeypatch.setattr(sklearn.manifold, "TSNE", spy)
    Z = np.random.default_rng(2).normal(size=(30, 6))
    L.TSNERadiusRule(perplexity=5, max_iter=250).fit(Z, good=np.ones(30, bool))
    L.TSNERadiusRule(perplexity=5, max_iter=250, method="barnes_hut").fit(Z, good=np.ones(30, bool))
    assert seen == ["exact", "barnes_hut"], f"t-SNE methods used: {seen}, expected exact (auto, 30 points), barnes_hut"
    with pytest.raises(InputError, match="method"):
        L.TSNERadiusRule(method="fast").fit(Z, good=np.ones(30, bool))


def test_image_plots_label_their_pixel_axes():
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(0)
    fig = L.plot_reconstructions(rng.uniform(size=(4, 1, 28, 28)), rng.uniform(size=(4, 28, 28)), n=4)
    labels = [(a.get_xlabel(), a.get_ylabel()) for a in fig.axes]
    assert labels[0] == ("", "v (pixels)") and labels[-1] == ("u (pixels)", ""), \
        f"expected v on the left column and u under the bottom row; got {labels}"
    fig = L.plot_latent_images(rng.uniform(size=(3, 4, 7, 7)), rng.uniform(size=(3, 4, 7, 7)), n=3)
    assert fig.axes[-1].get_xlabel() == "u (latent px)", fig.axes[-1].get_xlabel()
    for d in (2, 3):
        ax = L.plot_embedding(rng.normal(size=(20, d)), rng.integers(0, 2, 20), centre=np.zeros(d))
        names = [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if d == 3 else [])
        assert names == [f"t-SNE {i + 1} (no unit)" for i in range(d)], f"{d}-D embedding axes: {names}"
    with pytest.raises(InputError):
        L.plot_embedding(np.zeros((5, 4)), np.zeros(5))
    ax = L.plot_training([{"epoch": 1, "train_loss": 1.0, "val_loss": 1.2}], ylabel="MSE")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("epoch", "MSE"), (ax.get_xlabel(), ax.get_ylabel())
    plt.close("all")


def test_every_learner_has_scikit_learns_estimator_shape():
    """scikit-learn's ``clone`` (its own check that ``get_params`` returns exactly what ``__init__`` stored)
    copies every labkit learner; ``set_params`` refuses a name that is no parameter; the repr names what differs."""
    pytest.importorskip("sklearn")
    from sklearn.base import clone
    from sklearn.ensemble import IsolationForest

    from labkit.motion import DMP
    from labkit.skills import StreamSVM, TwoStreamRecognizer

    learners = [L.DefectCNN(max_epochs=3), L.ConvAutoencoder(seed=2), L.PCAReconstruction(0.9), L.ZeroCentre(),
                L.LatentDistanceDetector(0.9), L.GlobalStatsClassifier(C=2.0), L.TSNERadiusRule(perplexity=5),
                L.BaselineDetector(IsolationForest(random_state=0)), L.ToneCalibration(np.ones((3, 14))),
                StreamSVM("motion"), TwoStreamRecognizer(), DMP(2, n_basis=10)]
    for est in learners:
        copy = clone(est)
        assert type(copy) is type(est) and copy is not est
        assert copy.get_params().keys() == est.get_params().keys()
        with pytest.raises(InputError, match="has no parameter 'bogus'; allowed: "):
            est.set_params(bogus=1)
    assert repr(L.DefectCNN(max_epochs=3)) == "DefectCNN(max_epochs=3)" and repr(L.ZeroCentre()) == "ZeroCentre()"
    with pytest.raises(InputError, match=r"this PCAReconstruction is not fitted yet; call fit first"):
        L.PCAReconstruction()._check_fitted()


def test_outlier_detectors_keep_scikit_learns_contract():
    """As IsolationForest: predict is -1 exactly where decision_function = score_samples - offset_ is negative;
    is_defective is the labs' reading of it; the threshold rejects about 1 - quantile of the validation set."""
    pytest.importorskip("sklearn")
    from sklearn.ensemble import IsolationForest

    rng = np.random.default_rng(4)
    X, Xval, Xnew = rng.normal(0, 1, (300, 4)), rng.normal(0, 1, (400, 4)), rng.normal(0, 2, (200, 4))
    iso = IsolationForest(random_state=0).fit(X)
    assert np.array_equal(iso.predict(Xnew), np.where(iso.decision_function(Xnew) < 0, -1, 1))   # the oracle's rule
    for det in (L.LatentDistanceDetector(0.9).fit(X, Z_val=Xval),):
        d = det.decision_function(Xnew)
        assert np.allclose(d, det.score_samples(Xnew) - det.offset_)
        assert np.array_equal(det.predict(Xnew), np.where(d < 0, -1, 1))
        assert np.array_equal(det.is_defective(Xnew), det.predict(Xnew) == -1)
        assert det.is_defective(Xval).mean() == pytest.approx(0.1, abs=0.005)
