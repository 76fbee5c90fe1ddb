"""Outlier detectors checked off their data (issue 26): beside scikit-learn's detectors, computed here, on
scikit-learn's digits (a shipped autoencoder, no training) and on rendered parts; the latent distance against an
independent Mahalanobis distance; the thresholds' sampling spread against a simulation.

The full comparison (10 digits, every detector, F1 and rejection rates) is ``benchmarks/learn.py --detectors``.
"""

import warnings

import numpy as np
import pytest

pytest.importorskip("sklearn")
from sklearn.covariance import LedoitWolf  # noqa: E402
from sklearn.decomposition import PCA  # noqa: E402
from sklearn.ensemble import IsolationForest  # noqa: E402
from sklearn.metrics import roc_auc_score  # noqa: E402
from sklearn.svm import OneClassSVM  # noqa: E402

from labkit import learn as L  # noqa: E402
from labkit.errors import InputError  # noqa: E402


def _sklearn_baselines(train, test, y):
    """AUCs of scikit-learn's detectors on the flattened pixels, computed without labkit."""
    A, B = train.reshape(len(train), -1), test.reshape(len(test), -1)
    out = {"IsolationForest": roc_auc_score(y, -IsolationForest(random_state=0).fit(A).score_samples(B)),
           "OneClassSVM": roc_auc_score(y, -OneClassSVM(nu=0.1, gamma="scale").fit(A).score_samples(B))}
    for v in (0.9, 0.99):
        p = PCA(v, svd_solver="full").fit(A)
        out[f"PCA {v}"] = roc_auc_score(y, ((B - p.inverse_transform(p.transform(B))) ** 2).sum(axis=1))
    return out


def test_threshold_rejection_is_the_quantiles_sampling_distribution():
    rng = np.random.default_rng(0)
    for n, q in ((36, 0.975), (244, 0.975), (50, 0.9), (6, 1.0)):
        u = rng.uniform(size=(20000, n))          # any continuous score: only the ranks matter
        rejected = 1 - np.quantile(u, q, axis=1)  # the good population above the threshold
        m, s = L.threshold_rejection(n, q)
        assert m == pytest.approx(rejected.mean(), abs=0.003), f"n={n}, q={q}: mean {m:.4f}, simulated {rejected.mean():.4f}"
        assert s == pytest.approx(rejected.std(), rel=0.08), f"n={n}, q={q}: sd {s:.4f}, simulated {rejected.std():.4f}"
    for bad in ((0, 0.975), (10, 0.0), (10, 1.5)):
        with pytest.raises(InputError, match="n must be at least 1 and quantile in"):
            L.threshold_rejection(*bad)


def test_a_small_validation_set_warns_and_reports_its_spread():
    rng = np.random.default_rng(2)
    Z = rng.normal(size=(400, 4))
    with pytest.warns(UserWarning, match=r"36 validation scores rejects 5.1 \+- 3.6 %.*at least 200"):
        det = L.LatentDistanceDetector().fit(Z, Z_val=Z[:36])
    assert det.n_val_ == 36 and (det.rejection_, det.rejection_sd_) == L.threshold_rejection(36)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        L.LatentDistanceDetector().fit(Z, Z_val=Z[:200])         # 200 x 2.5 % = 5 above: no warning
        L.LatentDistanceDetector(quantile=0.9).fit(Z, Z_val=Z[:50])


def test_latent_distance_is_the_ledoit_wolf_mahalanobis_distance():
    rng = np.random.default_rng(3)
    t = rng.normal(size=(300, 1))
    Z = np.hstack([t, t + 0.1 * rng.normal(size=(300, 1)), rng.normal(size=(300, 3))])   # two correlated dims
    det = L.LatentDistanceDetector().fit(Z)
    X = rng.normal(size=(50, 5))
    oracle = LedoitWolf().fit(Z).mahalanobis(X)                 # squared distances
    assert np.allclose(det.score_samples(X) ** 2 * Z.shape[1], oracle), "not the Ledoit-Wolf Mahalanobis distance"
    # the fix: a part off the training diagonal, each coordinate ordinary. The per-dimension scaled distance
    # (labkit's first version, computed here) cannot tell it from a good part; the covariance can.
    good = np.hstack([(s := rng.normal(size=(200, 1))), s + 0.1 * rng.normal(size=(200, 1)), rng.normal(size=(200, 3))])
    bad = good.copy()
    bad[:, 1] = -bad[:, 0]
    y = np.r_[np.zeros(200), np.ones(200)]
    both = np.vstack([good, bad])
    per_dim = np.sqrt((((both - Z.mean(0)) / Z.std(0)) ** 2).mean(axis=1))
    auc_new, auc_old = roc_auc_score(y, -det.score_samples(both)), roc_auc_score(y, per_dim)
    assert auc_new > 0.85 and auc_old < 0.6, f"Mahalanobis AUC {auc_new:.3f}, per-dimension {auc_old:.3f}"
    with pytest.raises(InputError, match="at least 2 training vectors"):
        L.LatentDistanceDetector().fit(Z[:1])
    with pytest.raises(InputError, match="has 4 features; the detector was fitted on 5"):
        det.score_samples(X[:, :4])


def test_baselines_are_scikit_learns_detectors():
    train, val, test, y = L.digits_task(7)
    test, y = test[::4], y[::4]
    auc = L.compare_detectors({k: d.fit(train, X_val=val) for k, d in L.baseline_detectors(quantile=0.9).items()},
                              test, y)
    oracle = _sklearn_baselines(train, test, y)
    for ours, theirs in (("IsolationForest", "IsolationForest"), ("OneClassSVM", "OneClassSVM"),
                         ("PCA reconstruction (90 %)", "PCA 0.9"), ("PCA reconstruction (99 %)", "PCA 0.99")):
        assert auc[ours]["auc"] == pytest.approx(oracle[theirs], abs=1e-9), f"{ours}: {auc[ours]} vs {oracle[theirs]}"


def test_digits_task_is_one_digit_against_the_other_nine():
    from sklearn.datasets import load_digits

    train, val, _, y = L.digits_task(4, seed=1)
    t = load_digits().target
    assert len(train) + len(val) + int((y == 0).sum()) == int((t == 4).sum()) and int(y.sum()) == int((t != 4).sum())
    assert train.shape[1:] == (1, 28, 28) and train.dtype == np.float32 and 0 <= train.min() and train.max() <= 1
    for bad in (10, -1, 2.5):
        with pytest.raises(InputError, match="digit must be an integer 0..9"):
            L.digits_task(bad)
    with pytest.raises(InputError, match="fractions must be two positive numbers"):
        L.digits_task(1, fractions=(0.6, 0.4))


@pytest.fixture(scope="module")
def digits3():
    """The shipped autoencoder of digit 3 (benchmarks/learn.py --detectors trains the same for every digit)."""
    pytest.importorskip("torch")
    ae = L.load_model(L.SHIPPED_DIGITS_AUTOENCODER)
    train, val, test, y = L.digits_task(3)
    assert ae.info_["data"]["train_fingerprint"] == L.data_fingerprint(train), "trained on other images"
    keep = np.r_[np.flatnonzero(y == 0), np.flatnonzero(y == 1)[::4]]      # every 4th anomaly: 400, quicker
    return ae, train, val, test[keep], y[keep]


def test_on_digits_the_latent_distance_matches_scikit_learns_best(digits3):
    ae, train, val, test, y = digits3
    best = max(_sklearn_baselines(train, test, y).values())
    Z = ae.transform
    lat = L.LatentDistanceDetector().fit(Z(train), Z_val=Z(val))
    auc = {"latent": roc_auc_score(y, -lat.score_samples(Z(test)))}
    with warnings.catch_warnings():                 # 45 validation digits: too few for a stable threshold
        warnings.simplefilter("ignore", UserWarning)
        for r in ("local", "mean"):
            auc[r] = roc_auc_score(y, -L.ReconstructionDetector(ae, reduce=r).fit(val).score_samples(test))
        auc["default"] = roc_auc_score(y, -L.AutoencoderDetector(ae).fit(train, X_val=val).score_samples(test))
    msg = f"digit 3: labkit {auc}, best scikit-learn baseline {best:.3f}"
    assert auc["latent"] >= best - 0.01, msg          # another object: the latent distance
    assert auc["local"] < auc["mean"] < best, msg     # the window, best on the parts, is the weakest here
    assert auc["default"] >= best - 0.05 and auc["default"] > auc["mean"], msg


def test_the_tsne_rule_rejects_a_large_share_of_normal_digits(digits3):
    ae, _, _, test, y = digits3
    pick = np.r_[np.flatnonzero(y == 0), np.flatnonzero(y == 1)[::2]]
    rule = L.TSNERadiusRule(seed=0, max_iter=300).fit(ae.transform(test[pick]), good=y[pick] == 0)
    rejected = rule.labels_[y[pick] == 0].mean()
    assert 0.3 < rejected < 0.7, f"{rejected:.0%} of the normal digits beyond r_lim"


def test_on_the_parts_the_default_beats_every_baseline():
    pytest.importorskip("torch")
    train = L.make_parts_dataset(60, 0, rotations=None, seed=21, progress_bar=False).images
    val = L.make_parts_dataset(60, 0, rotations=None, seed=22, progress_bar=False).images
    test = L.make_parts_dataset(30, 30, rotations=None, seed=23, progress_bar=False)
    ae = L.pretrained_autoencoder()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        det = L.AutoencoderDetector(ae).fit(train, X_val=val)
        Ztr, Zva, Zte = ae.transform(train), ae.transform(val), ae.transform(test.images)
        lat = L.LatentDistanceDetector().fit(Ztr, Z_val=Zva)
    gray = L.flat_gray
    base = _sklearn_baselines(gray(train), gray(test.images), test.labels)
    auc = roc_auc_score(test.labels, -det.score_samples(test.images))
    assert auc > max(base.values()) + 0.05, f"AutoencoderDetector AUC {auc:.3f}, scikit-learn {base}"
    assert det.scores_of(test.images).shape == (60, 2)
    sd = Ztr.std(0) + 1e-3 * Ztr.std(0).max()
    old = np.sqrt((((Zte - Ztr.mean(0)) / sd) ** 2).mean(axis=1))
    new, was = roc_auc_score(test.labels, -lat.score_samples(Zte)), roc_auc_score(test.labels, old)
    assert new > was + 0.05 and new > 0.65, f"latent distance AUC {new:.3f}, per-dimension version {was:.3f}"


def test_autoencoder_detector_bad_input():
    class Fake:
        def transform(self, X):
            return np.asarray(X, float).reshape(len(X), -1)

        def reconstruction_error(self, X, reduce="mean"):
            return np.abs(np.asarray(X, float).reshape(len(X), -1)).sum(axis=1) + 1

    X = np.random.default_rng(0).normal(size=(300, 3))
    for scores in ((), ("local", "bogus"), ("mean", "mean")):
        with pytest.raises(InputError, match="scores must be distinct names out of"):
            L.AutoencoderDetector(Fake(), scores=scores).fit(X)
    with pytest.raises(InputError, match="AutoencoderDetector is not fitted"):
        L.AutoencoderDetector(Fake()).predict(X)
    det = L.AutoencoderDetector(Fake(), quantile=0.9, scores=("mean", "latent")).fit(X[:200], X_val=X[200:])
    s = det.scores_of(X[200:])
    assert np.allclose(s.mean(axis=0), 0, atol=1e-9) and np.allclose(s.std(axis=0), 1), "not standardised on X_val"
    assert np.mean(det.is_defective(X[200:])) == pytest.approx(0.1, abs=0.011)
