"""[ParallelScara]'s supervised defect classifier (§4, Fig 16), as an estimator.

Fig 16: two blocks of 3x3 convolution + ReLU + 2x2 max pooling, flatten, a dense layer with
softmax; Adam and categorical cross-entropy (the paper trained it in MATLAB; the filter
counts are not printed, labkit uses 8 and 16). Input: BGR 90x90 images zero-centred on the
training set ([ParallelScara] Fig 15) and scaled by 1/40 (about one over the pixels' standard
deviation, so Adam's step suits; the paper only zero-centres) -- the mean image is stored *in* the network (a constant
subtraction), so the trained model, and its ONNX export, take raw ``uint8`` crops.

torch is imported only when a network is built or trained. The ONNX export is
:func:`labkit.learn.deploy.export_onnx` through :meth:`DefectCNN.onnx_spec`.
"""

import time

import numpy as np

from labkit._checks import as_images, as_labels
from labkit._estimator import Estimator
from labkit.errors import InputError
from labkit.learn._common import DEFAULT_THREADS, require_torch, torch_seeded
from labkit.learn._store import save_model
from labkit.learn._train import predict_batches, train_loop
from labkit.learn.data import ZeroCentre
from labkit.learn.deploy import OnnxSpec, export_onnx
from labkit.learn.evaluation import false_alarm_threshold

__all__ = ["DefectCNN", "build_cnn", "augment_batch"]


def build_cnn(mean_image, filters=(8, 16), n_classes=2, scale=None, batchnorm=False, normalise=None, head="dense"):
    """The Fig 16 network as a ``torch.nn.Sequential``; input (N, 3, H, W) float32 0-255, output logits.

    Layers: Centre(mean, scale, normalise) -> Conv3x3(3, f1) -> ReLU -> MaxPool2 -> Conv3x3(f1, f2) -> ReLU
    -> MaxPool2 -> Flatten -> Linear(., n_classes). Softmax is applied by ``predict_proba`` and in
    the ONNX export (training uses cross-entropy on the logits, which includes it).
    ``head="max"`` replaces Flatten -> Linear by Conv3x3(f2, 2 f2) -> ReLU -> global max pooling ->
    Linear(2 f2, n_classes): the strongest response anywhere in the crop decides, so a defect
    counts wherever it lies (the dense layer of Fig 16 must learn every position separately).

    Parameters
    ----------
    mean_image : array_like, shape (H, W, 3)
        The training set's mean BGR image, 0-255 (:class:`~labkit.learn.ZeroCentre`), stored
        in the network as a buffer; it also fixes the input size H x W.
    filters : (int, int)
        Filters of the two convolution blocks (f1, f2).
    n_classes : int
        Outputs of the dense layer.
    scale : float, optional
        Factor after subtracting the mean; default 1/40 (about one over the pixels' standard
        deviation) for raw pixels, 1 for ``normalise="log"`` (already of unit spread).
    batchnorm : bool
        A ``BatchNorm2d`` after each convolution (not in the paper).
    normalise : {None, "log", "smooth log"}
        None: the paper's input, ``(x - mean) * scale``. "smooth log": "log" after a 5x5
        binomial blur (sigma 1 px) of each channel. "log": each image is first taken to
        log intensities ``log(1 + x)``, minus each channel's mean over the image, divided by
        the image's standard deviation, then the (normalised) training mean is subtracted and
        ``scale`` applied. A camera's gain and white balance add a constant to a channel's log
        intensities and its gamma multiplies them, so this input is the same under both (up to
        clipping and the +1); ``mean_image`` must then be the mean of normalised images
        (:func:`normalise_images`).
    head : {"dense", "max"}
        "dense": Fig 16's flatten and dense layer; "max": a third convolution and global max
        pooling (not in the paper; the shipped classifiers' choice, issue 26).

    Returns
    -------
    torch.nn.Sequential
        The untrained network (torch's default initialisation: seed torch first).

    Examples
    --------
    >>> import numpy as np
    >>> import torch
    >>> from labkit.learn import build_cnn
    >>> net = build_cnn(np.full((90, 90, 3), 128.0), filters=(8, 16))
    >>> net(torch.zeros(2, 3, 90, 90)).shape          # logits of good, defective
    torch.Size([2, 2])
    >>> net[-1]                                      # 16 maps of 22 x 22 after two poolings
    Linear(in_features=7744, out_features=2, bias=True)
    >>> build_cnn(np.full((90, 90, 3), 128.0), head="max")[-1]    # 32 maps, each's maximum
    Linear(in_features=32, out_features=2, bias=True)
    """
    torch = require_torch()
    nn = torch.nn
    mean = np.asarray(mean_image, np.float32)           # (H, W, 3) BGR
    h, w = mean.shape[:2]

    if normalise not in NORMALISATIONS:
        raise InputError(f"normalise must be one of {NORMALISATIONS}; got {normalise!r}")
    if head not in HEADS:
        raise InputError(f"head must be one of {HEADS}; got {head!r}")
    scale = (1.0 if normalise else 1 / 40) if scale is None else scale

    class Centre(nn.Module):
        def __init__(self):
            super().__init__()
            self.register_buffer("mean", torch.from_numpy(mean.transpose(2, 0, 1)[None].copy()))
            self.scale = float(scale)
            self.normalise = normalise

        def forward(self, x):
            if self.normalise:
                x = _log_standardise(torch, x, self.normalise == "smooth log")
            return (x - self.mean) * self.scale

    f1, f2 = (int(f) for f in filters)
    flat = f2 * (h // 2 // 2) * (w // 2 // 2)
    bn = (lambda c: [nn.BatchNorm2d(c)]) if batchnorm else (lambda c: [])
    body = [Centre(), nn.Conv2d(3, f1, 3, padding=1), *bn(f1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(f1, f2, 3, padding=1), *bn(f2), nn.ReLU(), nn.MaxPool2d(2)]
    if head == "max":
        return nn.Sequential(*body, nn.Conv2d(f2, 2 * f2, 3, padding=1), *bn(2 * f2), nn.ReLU(),
                             nn.AdaptiveMaxPool2d(1), nn.Flatten(), nn.Linear(2 * f2, n_classes))
    return nn.Sequential(*body, nn.Flatten(), nn.Linear(flat, n_classes))


#: the input normalisations of :func:`build_cnn`
NORMALISATIONS = (None, "log", "smooth log")
#: the classifier heads of :func:`build_cnn`
HEADS = ("dense", "max")
#: the 5-tap binomial kernel of "smooth log" (a Gaussian of sigma 1 px)
_BINOMIAL = np.array([1.0, 4.0, 6.0, 4.0, 1.0], np.float32) / 16


def _log_standardise(torch, x, smooth=False):
    """(N, 3, H, W) 0-255 -> log(1 + x), minus each channel's image mean, over the image's standard deviation.

    ``smooth`` first blurs each channel with a 5x5 binomial kernel (sigma 1 px), so sensor noise
    and focus matter less."""
    if smooth:
        k = torch.from_numpy(np.outer(_BINOMIAL, _BINOMIAL)[None, None].repeat(3, axis=0).copy())
        x = torch.nn.functional.conv2d(torch.nn.functional.pad(x, (2, 2, 2, 2), mode="replicate"), k, groups=3)
    x = torch.log1p(x)
    x = x - x.mean(dim=(2, 3), keepdim=True)
    return x / torch.sqrt((x * x).mean(dim=(1, 2, 3), keepdim=True) + 1e-4)


def normalise_images(X, batch_size=256, smooth=False):
    """``build_cnn(..., normalise="log")``'s per-image input normalisation, as numpy (N, H, W, 3) float32.

    Parameters
    ----------
    X : array_like, shape (N, H, W, 3)
        BGR crops, 0-255.
    batch_size : int
        Images per torch call.

    Returns
    -------
    ndarray, float32, shape (N, H, W, 3)
        Log intensities, each channel centred on its image mean, over the image's standard deviation.

    Examples
    --------
    Gain and gamma leave the normalised image (nearly) as it was:

    >>> import numpy as np
    >>> from labkit.learn import apply_camera, make_parts_dataset
    >>> from labkit.learn.cnn import normalise_images
    >>> X = make_parts_dataset(2, 0, rotations=None, seed=0).images
    >>> a, b = normalise_images(X), normalise_images(apply_camera(X, gamma=1.4, gain=0.8))
    >>> bool(np.abs(a - b).mean() < 0.1 * np.abs(a).mean())
    True
    """
    torch = require_torch()
    X = as_images(X, "X", channels=3)
    out = np.empty(X.shape, np.float32)
    with torch.no_grad():
        for i in range(0, len(X), batch_size):
            t = torch.from_numpy(_nchw(X[i:i + batch_size]))
            out[i:i + batch_size] = _log_standardise(torch, t, smooth).numpy().transpose(0, 2, 3, 1)
    return out


def augment_batch(x, gen, shift=4):
    """Random symmetries of a (N, C, H, W) training batch: mirrors and a small translation.

    Each image is mirrored left-right and/or top-bottom with probability 1/2 each (a mirrored
    part is still a plausible part with the same label; with [ParallelScara]'s four rotations this
    gives all eight symmetries of the square), then the whole batch is shifted by up to
    ``shift`` pixels in each direction (``torch.roll``: the crops have a margin of background,
    so only background wraps round). The dense layer of Fig 16 sees each position separately;
    without the shifts it learns a defect only where the training parts happened to show one.

    Parameters
    ----------
    x : torch.Tensor, shape (N, C, H, W)
        The batch.
    gen : torch.Generator
        Draws the mirrors and the shift (seeded: same generator state, same batch).
    shift : int
        Largest translation in pixels along each axis; 0 mirrors only.

    Returns
    -------
    torch.Tensor, shape (N, C, H, W)
        The augmented batch (a new tensor).

    Examples
    --------
    >>> import torch
    >>> from labkit.learn.cnn import augment_batch
    >>> x = torch.arange(2 * 1 * 4 * 4, dtype=torch.float32).reshape(2, 1, 4, 4)
    >>> a = augment_batch(x, torch.Generator().manual_seed(7), shift=1)
    >>> b = augment_batch(x, torch.Generator().manual_seed(7), shift=1)
    >>> a.shape, bool(torch.equal(a, b))                 # seeded
    (torch.Size([2, 1, 4, 4]), True)
    >>> bool(torch.equal(a.flatten(1).sort().values, x.flatten(1).sort().values))   # pixels moved, none changed
    True
    """
    import torch  # lazy: the optional extra "ml": labkit.learn imports without it

    n = x.shape[0]
    fw = torch.rand(n, generator=gen) < 0.5
    fh = torch.rand(n, generator=gen) < 0.5
    x = torch.where(fw[:, None, None, None], x.flip(3), x)
    x = torch.where(fh[:, None, None, None], x.flip(2), x)
    if shift:
        dy, dx = (int(v) for v in torch.randint(-shift, shift + 1, (2,), generator=gen))
        x = torch.roll(x, (dy, dx), dims=(2, 3))
    return x


def _nchw(X):
    return np.ascontiguousarray(X.astype(np.float32).transpose(0, 3, 1, 2))


def capped_params(params, max_epochs):
    """:class:`DefectCNN` keyword arguments ``params`` for a training of at most ``max_epochs`` epochs.

    ``max_epochs`` is set; ``decay_epochs`` and ``min_epochs``, where later, are brought down to it,
    so a shortened training (a quick look, a tutorial's short run) still reaches the schedule's
    floor at its end instead of being refused.

    Examples
    --------
    >>> from labkit.learn.cnn import capped_params
    >>> capped_params({"decay_epochs": 32, "min_epochs": 30, "head": "max"}, 10)
    {'decay_epochs': 10, 'min_epochs': 10, 'head': 'max', 'max_epochs': 10}
    """
    out = dict(params)
    for key in ("decay_epochs", "min_epochs"):
        if out.get(key) is not None:
            out[key] = min(out[key], int(max_epochs))
    out["max_epochs"] = int(max_epochs)
    return out


class DefectCNN(Estimator):
    """Good/defective classifier of [ParallelScara] Fig 16 with scikit-learn's estimator shape.

    Parameters
    ----------
    filters : (int, int)
        Filters of the two convolution blocks.
    lr : float
        Adam's learning rate.
    batch_size : int
        Images per mini-batch.
    max_epochs : int
        Most passes over the training set.
    patience : int
        Early stopping: epochs without a better validation loss before training stops (the best
        epoch's weights are kept); only with ``fit(..., validation_data=)``.
    min_delta : float
        Early stopping: a validation loss counts as better only if it is lower than the best so far
        by more than this (nats per image; Keras's ``EarlyStopping(min_delta=)``), so creeping
        gains at the smallest learning rates do not keep a converged run going.
    min_epochs : int
        Early stopping waits at least this many epochs: under random cameras the validation loss
        can sit at chance for the first epochs (one of five seeds stopped there with patience 8 alone).
    normalise : {"log", "smooth log", None}
        The input's normalisation (:func:`build_cnn`): "log" (default) standardises each
        image's log intensities, so a camera's gain, white balance and gamma do not change what
        the network sees (issue 26: with the paper's plain zero-centring, None, a brighter
        camera sent every good part to the defective tray); None is [ParallelScara]'s input.
    batchnorm : bool
        A ``BatchNorm2d`` after each convolution (:func:`build_cnn`; not in the paper).
    head : {"dense", "max"}
        Fig 16's flatten and dense layer, or a third convolution and global max pooling
        (:func:`build_cnn`; the shipped classifiers use "max" with ``batchnorm``).
    augment : bool
        Random mirrors and shifts of each training batch (:func:`augment_batch`).
        The defaults (lr 2e-3, batch 32, 40 epochs, patience 8, augment) were chosen on validation
        splits only -- of the default data set and of a second rendering (``seed=1``) kept for
        calibration: on the latter, validation F1 (good positive) 0.957 / 0.964 for training seeds
        0 / 1 with mirrors only, 0.980 / 0.982 with mirrors and shifts.
    seed : int
        Seeds initial weights and batch order; same seed, same data -> same predictions.
    threads : int
        torch intra-op threads during fit/predict (default 1, :data:`labkit.learn._common.DEFAULT_THREADS`:
        two are up to 2x faster on idle cores and many times slower on busy ones).
    progress : bool or None
        ``tqdm.auto`` bar over the epochs with the latest training and validation loss; None
        shows it on a TTY / in a notebook only.
    schedule : {None, "cosine"}
        Adam's learning rate: None constant; "cosine" a short warm-up, then half a cosine down to
        ``lr / 100`` at ``decay_epochs`` (``labkit.learn._train.train_loop``).
    decay_epochs : int, optional
        With ``schedule="cosine"``: the epoch at which the rate reaches ``lr / 100`` (default
        ``max_epochs``); the epochs after it run at that rate until early stopping ends them, so
        a run that has converged stops before ``max_epochs``.
    false_alarm : float or None
        With ``validation_data``: :meth:`predict`'s threshold is chosen so that at most this
        fraction of the validation split's good images is called defective
        (:func:`~labkit.learn.false_alarm_threshold`); None: 0.5. ``predict_proba`` is not changed.

    Attributes
    ----------
    net_ : torch.nn.Sequential
        The trained network (:func:`build_cnn`), eval mode; set by :meth:`fit`.
    history_ : list of dict
        Per epoch: ``epoch``, ``train_loss``, ``val_loss`` (cross-entropy, nats per image), ``seconds``.
    best_epoch_ : int
        The epoch whose weights were kept.
    fit_seconds_ : float
        Wall time of the training.
    classes_ : ndarray
        ``array([0, 1])``: good, defective.
    input_shape_ : (int, int, int)
        (H, W, 3) of the training images.
    tone_reference_ : ndarray, shape (3, 14), optional
        Set by whoever trains the model (labkit's trainers do): :func:`~labkit.learn.tone_quantiles`
        of good parts on the training's own (unshifted) camera; saved with the model and written
        to the ONNX sidecar, so that :class:`~labkit.learn.ToneCalibration` can match a new
        camera to it.

    threshold_ : float
        :meth:`predict` calls a part defective where its defect probability exceeds this: 0.5, or
        chosen on the validation split (``false_alarm``); saved with the model and written to the
        ONNX sidecar.

    Notes
    -----
    ``score_samples`` follows scikit-learn's convention, as every labkit model does: higher =
    more normal (the probability of "good"); the defect probability is ``predict_proba(X)[:, 1]``.

    Examples
    --------
    A trivial training (8 images, 2 epochs) to show the interface; lab 08 trains the real one.

    >>> import numpy as np
    >>> from labkit.learn import DefectCNN, make_parts_dataset
    >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)           # 90x90 BGR crops, labels 0/1
    >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, seed=0, progress=False).fit(ds.images, ds.labels)
    >>> cnn                                             # the parameters that differ from the defaults
    DefectCNN(filters=(2, 4), max_epochs=2, progress=False)
    >>> P = cnn.predict_proba(ds.images)                 # columns good, defective
    >>> P.shape, bool(np.allclose(P.sum(axis=1), 1))
    ((8, 2), True)
    >>> again = DefectCNN(filters=(2, 4), max_epochs=2, seed=0, progress=False).fit(ds.images, ds.labels)
    >>> bool(np.array_equal(again.predict_proba(ds.images), P))   # same seed, same data: same network
    True
    """

    def __init__(self, filters=(8, 16), lr=2e-3, batch_size=32, max_epochs=60, patience=8, min_epochs=15, seed=0,
                 threads=DEFAULT_THREADS,
                 progress=None, augment=True, normalise="log", batchnorm=False, schedule=None, false_alarm=None,
                 head="dense", decay_epochs=None, min_delta=1e-4):
        self.filters = filters
        self.min_delta = min_delta
        self.decay_epochs = decay_epochs
        self.head = head
        self.schedule = schedule
        self.false_alarm = false_alarm
        self.batchnorm = batchnorm
        self.normalise = normalise
        self.augment = augment
        self.lr = lr
        self.batch_size = batch_size
        self.max_epochs = max_epochs
        self.patience = patience
        self.min_epochs = min_epochs
        self.seed = seed
        self.threads = threads
        self.progress = progress

    def fit(self, X, y, validation_data=None):
        """Train on BGR images ``X`` (N, H, W, 3) uint8 with labels ``y`` (0 good, 1 defective).

        The mean image of ``X`` goes into the network (zero-centring, [ParallelScara] Fig 15);
        Adam on the cross-entropy, mini-batches in a seeded order, optional mirrors and shifts
        (``augment``).

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            Training crops, BGR 0-255 ([ParallelScara]: 90x90).
        y : array_like of int, shape (N,)
            0 (good) or 1 (defective) per image.
        validation_data : (X_val, y_val), optional
            Validation crops and labels of the same size: turns on early stopping (the paper's
            validation split); the best epoch's weights are kept.

        Returns
        -------
        DefectCNN
            self, fitted (``net_``, ``history_``, ``best_epoch_``, ...).

        Raises
        ------
        InputError
            If ``X`` is not a batch of 3-channel images, ``y`` has another length or a label
            other than 0 and 1, or the validation images differ in size.

        Examples
        --------
        >>> from labkit.learn import DefectCNN, make_parts_dataset, split_dataset
        >>> train, val, _ = split_dataset(make_parts_dataset(5, 5, seed=0), seed=0)
        >>> cnn = DefectCNN(filters=(2, 4), max_epochs=3, progress=False)
        >>> cnn = cnn.fit(train.images, train.labels, validation_data=(val.images, val.labels))
        >>> [sorted(h) for h in cnn.history_][0], 1 <= cnn.best_epoch_ <= 3
        (['epoch', 'seconds', 'train_loss', 'val_loss'], True)
        """
        X = as_images(X, "X", channels=3)
        y = as_labels(y, len(X), "y")
        val = None
        if self.false_alarm is not None and validation_data is None:
            raise InputError(f"false_alarm={self.false_alarm!r} chooses the threshold on validation data: pass "
                             "fit(X, y, validation_data=(X_val, y_val)), or false_alarm=None for 0.5")
        if validation_data is not None:
            Xv, yv = validation_data
            Xv = as_images(Xv, "X_val", size=X.shape[1:3], channels=3)
            val = (_nchw(Xv), as_labels(yv, len(Xv), "y_val"))
        t0 = time.perf_counter()
        with torch_seeded(self.seed, self.threads) as torch:
            mean = ZeroCentre().fit(normalise_images(X, smooth=self.normalise == "smooth log") if self.normalise
                                    else X).mean_
            self.net_ = build_cnn(mean, self.filters, normalise=self.normalise, batchnorm=self.batchnorm,
                                  head=self.head)
            loss = torch.nn.CrossEntropyLoss()
            self.history_, self.best_epoch_ = train_loop(
                self.net_, loss, _nchw(X), y, val, self.lr, self.batch_size, self.max_epochs, self.patience,
                self.seed, self.progress, "CNN", augment=augment_batch if self.augment else None,
                min_epochs=self.min_epochs, schedule=self.schedule, decay_epochs=self.decay_epochs,
                min_delta=self.min_delta)
        self.fit_seconds_ = time.perf_counter() - t0
        self.classes_ = np.array([0, 1])
        self.input_shape_ = tuple(X.shape[1:])
        self.threshold_ = 0.5
        if self.false_alarm is not None:
            p_good = self.predict_proba(Xv[val[1] == 0])[:, 1]
            self.threshold_ = false_alarm_threshold(p_good, self.false_alarm)
        return self

    def predict_proba(self, X):
        """Class probabilities (softmax of the dense layer), columns good, defective.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR crops of the training images' size.

        Returns
        -------
        ndarray, float32, shape (N, 2)
            Rows sum to 1; ``[:, 1]`` is the defect probability, ``[:, 0]`` :meth:`score_samples`.

        Raises
        ------
        InputError
            If not fitted, or ``X`` has another size or channel count.

        Examples
        --------
        >>> from labkit.learn import DefectCNN, make_parts_dataset
        >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
        >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
        >>> p_defect = cnn.predict_proba(ds.images)[:, 1]
        >>> p_defect.shape, bool(((0 <= p_defect) & (p_defect <= 1)).all())
        ((8,), True)
        """
        self._check_fitted()
        X = as_images(X, "X", size=self.input_shape_[:2], channels=3)
        with torch_seeded(self.seed, self.threads) as torch:
            return predict_batches(lambda t: torch.softmax(self.net_(t), dim=1), _nchw(X))

    def predict(self, X):
        """Predicted labels: 0 good, 1 defective (the defect probability above :attr:`threshold_`).

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR crops of the training images' size.

        Returns
        -------
        ndarray, int64, shape (N,)
            1 where ``predict_proba(X)[:, 1]`` exceeds ``threshold_`` (0.5 unless ``false_alarm``
            chose it on the validation split: then the more probable class is not always the answer).

        Examples
        --------
        >>> from labkit.learn import DefectCNN, make_parts_dataset
        >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
        >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
        >>> cnn.threshold_, bool((cnn.predict(ds.images) == (cnn.score_samples(ds.images) < 0.5)).all())
        (0.5, True)
        """
        return (self.predict_proba(X)[:, 1] > getattr(self, "threshold_", 0.5)).astype(np.int64)

    def score_samples(self, X):
        """Normality score: the probability of 'good' (scikit-learn's convention: higher = more normal).

        The same sense as :meth:`ConvAutoencoder.score_samples <labkit.learn.ConvAutoencoder.score_samples>`
        and the outlier detectors' (lower = more abnormal), so ROC curves of all of them against
        "good" point the same way. The defect probability is ``predict_proba(X)[:, 1]``.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR crops of the training images' size.

        Returns
        -------
        ndarray, float32, shape (N,)
            ``predict_proba(X)[:, 0]``, in [0, 1].

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import DefectCNN, make_parts_dataset
        >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
        >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
        >>> s = cnn.score_samples(ds.images)
        >>> bool(np.allclose(s, 1 - cnn.predict_proba(ds.images)[:, 1]))
        True
        """
        return self.predict_proba(X)[:, 0]

    def score(self, X, y):
        """Accuracy on (X, y): the fraction of images whose label :meth:`predict` gets right.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            BGR crops.
        y : array_like of int, shape (N,)
            True labels, 0 good, 1 defective.

        Returns
        -------
        float
            Accuracy in [0, 1].

        Examples
        --------
        >>> from labkit.learn import DefectCNN, make_parts_dataset
        >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
        >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
        >>> cnn.score(ds.images, ds.labels) == float((cnn.predict(ds.images) == ds.labels).mean())
        True
        """
        return float(np.mean(self.predict(X) == as_labels(y, len(X))))

    def _save_meta(self):
        """What :func:`labkit.learn.load_model` needs beyond the weights and parameters."""
        meta = {"kind": "DefectCNN", "input_shape": list(self.input_shape_),
                "threshold": float(getattr(self, "threshold_", 0.5))}
        if getattr(self, "tone_reference_", None) is not None:
            meta["tone_reference"] = np.round(np.asarray(self.tone_reference_, float), 2).tolist()
        return meta

    def save(self, path, **info):
        """:func:`~labkit.learn.save_model` of this network; ``info`` comes back as ``info_``.

        Examples
        --------
        >>> import numpy as np
        >>> from labkit.learn import DefectCNN, load_model, make_parts_dataset
        >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
        >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
        >>> back = load_model(cnn.save("cnn.npz", note="lab 08"))
        >>> back.info_, bool(np.array_equal(back.predict_proba(ds.images), cnn.predict_proba(ds.images)))
        ({'note': 'lab 08'}, True)
        """
        return save_model(self, path, **info)

    def onnx_spec(self):
        """How :func:`~labkit.learn.deploy.export_onnx` exports this model (an :class:`~labkit.learn.deploy.OnnxSpec`).

        The network with a softmax after it (the export outputs probabilities, like :meth:`predict_proba`),
        input "images" (N, 3, H, W) float32 BGR 0-255 -- the training set's mean image is inside
        the network --, output "probabilities" (N, 2); the sidecar names the classes and holds ``threshold_``.

        Returns
        -------
        OnnxSpec
            Module, input shape (3, H, W), names, kind "classifier", metadata ``{"classes": [...]}``.

        Raises
        ------
        InputError
            If the model is not fitted.
        """
        self._check_fitted()
        torch = require_torch()
        h, w, c = self.input_shape_

        class WithSoftmax(torch.nn.Module):
            def __init__(self, net):
                super().__init__()
                self.net = net

            def forward(self, x):
                return torch.softmax(self.net(x), dim=1)

        meta = {"classes": ["good", "defective"], "threshold": float(getattr(self, "threshold_", 0.5))}
        if getattr(self, "tone_reference_", None) is not None:
            meta["tone_reference"] = np.round(np.asarray(self.tone_reference_, float), 2).tolist()
        return OnnxSpec(WithSoftmax(self.net_).eval(), (c, h, w), ("images",), ("probabilities",), "classifier", meta)

    def to_onnx(self, path):
        """Export to ONNX (input "images" (N, 3, H, W) float32 BGR 0-255, output "probabilities" (N, 2)).

        :func:`~labkit.learn.export_onnx` of this model; run the file with
        :class:`~labkit.learn.OnnxClassifier` (OpenCV, no torch), e.g. on the Pi.

        Parameters
        ----------
        path : str or path
            The ``.onnx`` file to write; the sidecar goes to ``path + ".json"``.

        Returns
        -------
        pathlib.Path
            ``path``.

        Examples
        --------
        >>> from labkit.learn import DefectCNN, load_onnx, make_parts_dataset
        >>> ds = make_parts_dataset(4, 4, rotations=None, seed=0)
        >>> cnn = DefectCNN(filters=(2, 4), max_epochs=2, progress=False).fit(ds.images, ds.labels)
        >>> load_onnx(cnn.to_onnx("cnn.onnx"))
        OnnxClassifier('cnn.onnx', input=(3, 90, 90))
        """
        return export_onnx(self, path)
