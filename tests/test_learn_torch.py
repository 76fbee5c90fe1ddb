"""labkit.learn with torch: determinism, no leakage, ONNX through OpenCV == torch, memory, the sorting job.

Small data and few epochs so the file runs in well under a minute on two cores.
"""

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("onnx")

from labkit import learn as L  # noqa: E402
from labkit.errors import InputError  # noqa: E402
from labkit.cells import run_sorting_demo  # noqa: E402


@pytest.fixture(scope="module")
def data():
    ds = L.make_parts_dataset(80, 80, defects=("spot", "scratch", "stain"), severity=(0.9, 1.0), seed=11)
    return L.split_dataset(ds, seed=0)


def _cnn(seed=0, epochs=8):
    # the paper's input (no per-image normalisation): on these fixed-camera data it learns in the 8 epochs this
    # file can afford; DefectCNN's default, normalised for other cameras, learns slower (tests/test_learn_camera.py)
    return L.DefectCNN(filters=(4, 8), max_epochs=epochs, patience=3, seed=seed, progress=False, normalise=None)


@pytest.fixture(scope="module")
def cnn(data):
    tr, va, _ = data
    return _cnn().fit(tr.images, tr.labels, validation_data=(va.images, va.labels))


@pytest.fixture(scope="module")
def ae(data):
    tr, va, _ = data
    g, v, _ = L.autoencoder_split(*data)
    return L.ConvAutoencoder(channels=(4, 8), max_epochs=3, seed=0, progress=False).fit(g.images, validation_data=v.images)


def test_cnn_learns_and_is_deterministic(data, cnn):
    tr, va, te = data
    acc = cnn.score(te.images, te.labels)
    assert acc > 0.75, acc
    again = _cnn().fit(tr.images, tr.labels, validation_data=(va.images, va.labels))
    assert np.array_equal(again.predict_proba(te.images), cnn.predict_proba(te.images))
    assert [h["train_loss"] for h in again.history_] == [h["train_loss"] for h in cnn.history_]
    other = _cnn(seed=1).fit(tr.images, tr.labels, validation_data=(va.images, va.labels))
    assert not np.array_equal(other.predict_proba(te.images), cnn.predict_proba(te.images))
    P = cnn.predict_proba(te.images)
    assert P.shape == (len(te), 2) and np.allclose(P.sum(1), 1, atol=1e-5)
    assert np.array_equal(cnn.predict(te.images), P.argmax(1)) and np.allclose(cnn.score_samples(te.images), P[:, 0])


def test_score_samples_is_higher_for_good_parts_in_every_model(data, cnn, tmp_path):
    """scikit-learn's sense everywhere: score_samples is higher for a good part, lower for a defective one,
    so a ROC curve of any model against "good" points the same way (defect probability: predict_proba[:, 1])."""
    roc_auc_score = pytest.importorskip("sklearn.metrics").roc_auc_score

    _, v, te = L.autoencoder_split(*data)
    good = te.labels == 0
    ae = L.pretrained_autoencoder()                  # the fixture's 3-epoch one is too weak to rank parts
    models = {"DefectCNN": cnn, "OnnxClassifier": L.OnnxClassifier(cnn.to_onnx(tmp_path / "cnn.onnx")),
              "ConvAutoencoder": ae, "ReconstructionDetector": L.ReconstructionDetector(ae, reduce="local").fit(v.images)}
    # one part, clean and with a fully developed spot: same pose, lighting and plating
    pair = np.stack([L.render_sample("disc", None, 0.0, seed=1), L.render_sample("disc", "spot", 1.0, seed=1)])
    for name, model in models.items():
        s_clean, s_spot = model.score_samples(pair)
        assert s_clean > s_spot, f"{name}: the clean part scores {s_clean:.4f}, the spotted one {s_spot:.4f}"
        auc = roc_auc_score(good, model.score_samples(te.images))
        assert auc > 0.5, f"{name}: ROC AUC {auc:.3f} of score_samples against 'good' (higher must mean good)"
    # the decision thresholds agree with the scores: defective below p(good) = 0.5, beyond the detector's threshold
    assert np.array_equal(cnn.predict(te.images), (cnn.score_samples(te.images) < 0.5).astype(int))
    det = models["ReconstructionDetector"]
    assert np.array_equal(det.predict(te.images), np.where(det.score_samples(te.images) < det.offset_, -1, 1))
    assert roc_auc_score(te.labels, cnn.predict_proba(te.images)[:, 1]) > 0.5   # the defect probability


def test_shuffled_labels_drop_to_chance(data, cnn):
    tr, va, te = data
    rng = np.random.default_rng(0)
    y = rng.permutation(tr.labels)
    fake = _cnn(epochs=4).fit(tr.images, y, validation_data=(va.images, rng.permutation(va.labels)))
    acc = fake.score(te.images, te.labels)
    assert abs(acc - 0.5) < 0.15, acc                      # no leakage: held-out parts, chance accuracy
    assert cnn.score(te.images, te.labels) > acc + 0.2


def test_cnn_bad_input(cnn, data):
    te = data[2]
    with pytest.raises(InputError, match="90x90"):
        cnn.predict(te.images[:, :64, :64])
    with pytest.raises(InputError, match="3 channel"):
        cnn.predict(te.images[..., :1])
    with pytest.raises(InputError):
        cnn.predict(np.zeros((0, 90, 90, 3), np.uint8))
    with pytest.raises(InputError):
        _cnn().fit(te.images, np.full(len(te), 2))
    with pytest.raises(InputError, match="not fitted"):
        _cnn().predict(te.images)


def test_onnx_through_opencv_equals_torch(cnn, data, tmp_path):
    te = data[2]
    path = cnn.to_onnx(tmp_path / "cnn.onnx")
    clf = L.OnnxClassifier(path)
    p_cv, p_torch = clf.predict_proba(te.images), cnn.predict_proba(te.images)
    assert np.abs(p_cv - p_torch).max() < 1e-4
    assert np.array_equal(clf.predict(te.images), cnn.predict(te.images))
    assert np.abs(clf.predict_proba(te.images[:1]) - p_torch[:1]).max() < 1e-4     # batch of one (the Pi's case)
    with pytest.raises(InputError):
        clf.predict(te.images[:, :80, :80])
    foot = L.inference_footprint(path, n_images=8)
    assert foot["torch_imported"] is False
    assert foot["peak_rss_mb"] < 150, foot



def test_a_third_model_exports_through_the_protocol_alone(tmp_path):
    """Any model with onnx_spec() exports (deploy.py knows nothing of it) and runs in OpenCV's dnn."""
    import json

    import cv2
    import onnx

    from labkit.learn.deploy import OnnxSpec

    rng = np.random.default_rng(5)
    W, b = rng.normal(size=(3, 2)).astype(np.float32), rng.normal(size=2).astype(np.float32)
    mean_image = rng.uniform(0, 255, (3, 6, 10)).astype(np.float32)

    class ColourScorer:                      # mean colour -> two scores, with a baked-in mean image
        def onnx_spec(self):
            class Net(torch.nn.Module):
                def __init__(self):
                    super().__init__()
                    self.register_buffer("mean", torch.from_numpy(mean_image[None].copy()))
                    self.head = torch.nn.Linear(3, 2)
                    with torch.no_grad():
                        self.head.weight.copy_(torch.from_numpy(W.T.copy()))
                        self.head.bias.copy_(torch.from_numpy(b))

                def forward(self, x):
                    centred = x - self.mean
                    return self.head(centred.mean(dim=(2, 3))), centred

            return OnnxSpec(Net(), (3, 6, 10), ["pixels"], ["scores", "centred"], "colour-scorer",
                            {"note": "test", "weights": W.tolist()})

    path = L.export_onnx(ColourScorer(), tmp_path / "scorer.onnx")
    onnx.checker.check_model(onnx.load(str(path)))
    meta = json.loads((tmp_path / "scorer.onnx.json").read_text())
    assert meta == {"kind": "colour-scorer", "input": [3, 6, 10], "note": "test", "weights": W.tolist(),
                    "inputs": ["pixels"], "outputs": ["scores", "centred"], "opset": 13}
    x = rng.uniform(0, 255, (4, 3, 6, 10)).astype(np.float32)
    net = cv2.dnn.readNetFromONNX(str(path))
    net.setInput(x)
    scores, centred = net.forward(["scores", "centred"])
    c = x - mean_image                                     # numpy, independently of torch
    assert np.abs(centred - c).max() < 1e-3
    assert np.abs(scores - (c.mean(axis=(2, 3)) @ W + b)).max() < 1e-3, "batch of 4 through OpenCV's dnn"
    net.setInput(x[:1])
    assert np.abs(net.forward("scores") - scores[:1]).max() < 1e-4, "the batch axis is dynamic"
    with pytest.raises(InputError, match="holds a colour-scorer, not a classifier"):
        L.load_onnx(path)


def test_autoencoder_shapes_and_onnx(ae, data, tmp_path):
    te = data[2]
    Z = ae.transform(te.images)
    assert Z.shape == (len(te), 4 * 7 * 7) and (Z >= 0).all()
    assert ae.latent_images(te.images[:3]).shape == (3, 4, 7, 7)
    R = ae.reconstruct(te.images[:3])
    assert R.shape == (3, 28, 28) and 0 <= R.min() and R.max() <= 1
    err = ae.reconstruction_error(te.images)
    assert err.shape == (len(te),) and np.allclose(ae.score_samples(te.images), -err)
    assert ae.history_[-1]["train_loss"] < ae.history_[0]["train_loss"]
    onx = L.OnnxAutoencoder(ae.to_onnx(tmp_path / "ae.onnx"))
    assert np.abs(onx.transform(te.images) - Z).max() < 1e-4
    assert np.abs(onx.reconstruction_error(te.images) - err).max() < 1e-4
    again = L.ConvAutoencoder(channels=(4, 8), max_epochs=3, seed=0, progress=False)
    g, v, _ = L.autoencoder_split(*data)
    assert np.array_equal(again.fit(g.images, validation_data=v.images).transform(te.images), Z)


def test_inductive_detectors(ae, data):
    g, v, te = L.autoencoder_split(*data)
    det = L.ReconstructionDetector(ae, quantile=0.95).fit(v.images)
    assert det.offset_ == pytest.approx(np.quantile(-ae.reconstruction_error(v.images), 0.05))
    pred = det.predict(te.images)
    assert pred.shape == (len(te),) and set(np.unique(pred)) <= {-1, 1}
    assert np.array_equal(det.is_defective(te.images), pred == -1)
    lat = L.LatentDistanceDetector().fit(ae.transform(g.images), Z_val=ae.transform(v.images))
    assert lat.predict(ae.transform(te.images[:1])).shape == (1,)       # one new part at a time


def test_sorting_demo_end_to_end(tmp_path):
    html = tmp_path / "replay.html"
    s = run_sorting_demo(seed=0, n_parts=6, html=html)
    assert s.found == s.parts_on_table == 6
    assert s.classified == s.placed == 6 and not s.errors
    assert s.table_empty_after
    assert s.in_right_box == s.correct >= 5
    text = s.table()
    assert "found 6" in text and "errors 0" in text
    pytest.importorskip("labkit.viz")
    assert html.exists() and html.stat().st_size > 1000


def test_augment_batch_gives_mirrored_shifted_copies_of_each_image():
    from labkit.learn.cnn import augment_batch

    x = torch.from_numpy(np.random.default_rng(3).uniform(0, 255, (16, 3, 12, 12)).astype(np.float32))
    out = augment_batch(x.clone(), torch.Generator().manual_seed(7), shift=2)
    again = augment_batch(x.clone(), torch.Generator().manual_seed(7), shift=2)
    assert out.shape == x.shape and torch.equal(out, again)               # seeded
    variants = {}
    for i in range(len(x)):
        a = x[i].numpy()
        found = set()
        for fw in (0, 1):
            for fh in (0, 1):
                m = a[:, :, ::-1] if fw else a
                m = m[:, ::-1] if fh else m
                for dy in range(-2, 3):
                    for dx in range(-2, 3):
                        if np.array_equal(np.roll(m, (dy, dx), axis=(1, 2)), out[i].numpy()):
                            found.add((dy, dx))
        assert found, f"image {i} is not a mirrored, shifted copy of its input"
        variants[i] = found
    shifts = set.intersection(*variants.values())
    assert shifts, "the whole batch shares one shift"
    flipped = [i for i in range(len(x)) if not torch.equal(torch.roll(out[i], tuple(-s for s in min(shifts)), (1, 2)), x[i])]
    assert 0 < len(flipped) < len(x)                                       # some mirrored, some not


# -- saved and shipped models -------------------------------------------------------------------
def test_save_and_load_give_the_same_network(cnn, ae, data, tmp_path):
    te = data[2]
    for model, name in ((cnn, "cnn.npz"), (ae, "ae.model")):       # any file name: numpy adds no ".npz"
        path = model.save(tmp_path / name, note="test")
        assert path.is_file() and path.name == name, f"save wrote {path}, expected {tmp_path / name}"
        back = L.load_model(path)
        assert type(back) is type(model), f"load_model gave a {type(back).__name__}, expected {type(model).__name__}"
        assert back.history_ == model.history_ and back.best_epoch_ == model.best_epoch_, \
            f"{name}: the training history did not survive save/load"
        assert back.info_ == {"note": "test"}, f"{name}: info_ is {back.info_}, expected the note saved with it"
        assert back.get_params() == {**model.get_params(), "progress": None}, f"{name}: parameters changed"
    assert np.array_equal(L.load_model(tmp_path / "cnn.npz").predict_proba(te.images), cnn.predict_proba(te.images)), \
        "a loaded CNN must predict exactly as the saved one"
    back = L.load_model(tmp_path / "ae.model")
    assert np.array_equal(back.transform(te.images), ae.transform(te.images)), "a loaded autoencoder's latents differ"
    assert np.array_equal(back.reconstruction_error(te.images), ae.reconstruction_error(te.images)), \
        "a loaded autoencoder's reconstruction errors differ"
    (tmp_path / "junk.npz").write_bytes(b"not a model")
    for bad in (tmp_path / "junk.npz", tmp_path / "missing.npz"):
        with pytest.raises(InputError):
            L.load_model(bad)
    with pytest.raises(InputError, match="not fitted"):
        L.DefectCNN().save(tmp_path / "unfitted.npz")


def test_the_shipped_autoencoder_is_its_recorded_training():
    """The shipped file holds what train_shipped_autoencoder trains: same data, and a 2-epoch rerun
    reproduces the first two epochs of its recorded history (the full retraining: python -m
    labkit.learn.pretrained --check)."""
    from labkit.learn.pretrained import SHIPPED_AUTOENCODER, autoencoder_data

    size = SHIPPED_AUTOENCODER.stat().st_size
    assert 50_000 < size < 400_000, f"the shipped autoencoder is {size / 1024:.0f} kB; keep it a few hundred kB at most"
    ae = L.pretrained_autoencoder()
    assert isinstance(ae, L.ConvAutoencoder) and ae.get_params()["channels"] == (16, 32), \
        f"expected ConvAutoencoder's defaults, got {ae.get_params()}"
    g, v, te = autoencoder_data()
    info = ae.info_["data"]
    assert info["train_fingerprint"] == L.data_fingerprint(g.images), \
        "the shipped autoencoder was not trained on tutorial 09's good training images (AUTOENCODER_DATA changed?)"
    assert info["val_fingerprint"] == L.data_fingerprint(v.images), "... nor validated on its good validation images"
    assert len(ae.history_) > 20 and ae.history_[ae.best_epoch_ - 1]["val_loss"] < 0.3, \
        f"a poorly trained shipped model: {len(ae.history_)} epochs, best {ae.history_[ae.best_epoch_ - 1]}"
    again = L.ConvAutoencoder(max_epochs=2, seed=0, progress=False).fit(g.images, validation_data=v.images)
    got = [h["train_loss"] for h in again.history_]
    want = [h["train_loss"] for h in ae.history_[:2]]
    assert np.allclose(got, want, rtol=1e-4), f"first two epochs' training MSE {got}, the shipped history says {want}"
    # a good part of the test split reconstructs better than a defective one, on average
    err = ae.reconstruction_error(te.images, reduce="local")
    assert err[te.labels == 1].mean() > 1.5 * err[te.labels == 0].mean(), "the shipped autoencoder does not separate"


def test_training_shows_a_progress_bar_with_the_loss(data, capsys):
    tr, va, _ = data
    _cnn(epochs=2).set_params(progress=True).fit(tr.images[:64], tr.labels[:64], validation_data=(va.images, va.labels))
    err = capsys.readouterr().err
    assert "CNN" in err and "2/2" in err and "loss=" in err and "val_loss=" in err, \
        f"expected a tqdm bar 'CNN ... 2/2 ... loss=..., val_loss=...' on stderr; got {err[-300:]!r}"
    _cnn(epochs=2).fit(tr.images[:64], tr.labels[:64])         # progress=False: nothing
    assert capsys.readouterr().err == "", "progress=False must print no bar"


def test_trainers_default_to_one_torch_thread():
    from labkit.learn._common import DEFAULT_THREADS

    assert DEFAULT_THREADS == 1, "one thread: two are many times slower on busy 2-core laptops"
    for est in (L.DefectCNN(), L.ConvAutoencoder()):
        assert est.threads == DEFAULT_THREADS, f"{est!r} uses {est.threads} threads by default"


def test_check_or_save_writes_the_model_then_compares_a_retraining_with_the_file(tmp_path, capsys):
    from labkit.learn.pretrained import check_or_save
    good = L.make_parts_dataset(2, 0, rotations=None, seed=0, progress_bar=False).images
    ae = L.ConvAutoencoder(channels=(2, 4), max_epochs=1, progress=False).fit(good)
    ae.info_ = {"data": {"train_fingerprint": L.data_fingerprint(good)}}
    path = tmp_path / "ae.npz"

    def latent(m):
        return m.transform(good)

    assert check_or_save(ae, path, False, latent, "latent") == 0
    assert L.load_model(path).info_ == ae.info_
    assert check_or_save(ae, path, True, latent, "latent") == 0
    assert "max |latent_retrained - latent_shipped| = 0.0e+00; same training images: True" in capsys.readouterr().out
    other = L.ConvAutoencoder(channels=(2, 4), max_epochs=1, seed=1, progress=False).fit(good)
    other.info_ = ae.info_
    assert check_or_save(other, path, True, latent, "latent") == 1             # other weights
    ae.info_ = {"data": {"train_fingerprint": L.data_fingerprint(good[:1])}}
    assert check_or_save(ae, path, True, latent, "latent") == 1                # other training images
    assert capsys.readouterr().out.splitlines()[-1].endswith("same training images: False")


def test_the_cosine_schedule_holds_its_floor_after_decay_epochs(data):
    """The rate peaks after the warm-up, falls monotonically to lr/100 at ``decay_epochs`` and stays there:
    the epochs after it are the plateau early stopping looks at."""
    from labkit.learn._train import _schedule

    rate = _schedule("cosine", 1e-2, 100, 0.05)
    r = np.array([rate(k) for k in range(160)])
    assert r[4] == pytest.approx(1e-2) and r[0] == pytest.approx(1e-2 / 5)
    assert np.all(np.diff(r[5:101]) < 0)
    assert r[99] > 1e-4 and np.all(r[100:] == pytest.approx(1e-4))
    X, y = data[0].images[:8], data[0].labels[:8]
    for bad in (0, 3, 1.5):
        with pytest.raises(InputError, match="decay_epochs"):
            L.DefectCNN(filters=(2, 4), max_epochs=2, schedule="cosine", decay_epochs=bad, progress=False).fit(X, y)
