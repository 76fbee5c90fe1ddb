"""What a real camera changes in a crop, and how a sorting cell undoes what it can.

A Pi camera in another room, at another height or with another exposure does not give the
renderer's crops: the tone curve (gamma), the exposure and analogue gain, the white balance,
the focus (blur), the sensor noise and the scale (mm per pixel) all move. :func:`apply_camera`
applies the photometric part to a batch of crops (numpy in, numpy out); the scale is a
rendering parameter (:func:`labkit.learn.render_sample`'s ``camera["zoom"]``).
:data:`CAMERA_RANGES` is the randomisation the classifiers are trained under
(:func:`labkit.learn.make_parts_dataset`'s ``camera=``); :data:`SHIFTS` the fixed shifts of the
shifted test suite (:func:`labkit.learn.shifted_suite`). Rotations need no camera term: every
part already lies at a uniformly random angle, in four quarter turns and mirrored.

:class:`ToneCalibration` is the sorting cell's normalisation: from a handful of crops of parts
the operator marks as good on the actual camera it fits the tone curve that maps their pixel
quantiles onto those of the classifier's training parts, and applies it before the classifier,
so the classifier's ``predict_proba`` keeps its meaning (the probabilities are never rescaled).
"""

import cv2
import numpy as np

from labkit._checks import as_images
from labkit._estimator import Estimator
from labkit.errors import CalibrationError, InputError

__all__ = ["CAMERA_RANGES", "SHIFTS", "apply_camera", "draw_camera", "tone_quantiles", "ToneCalibration"]

#: randomisation of the training crops: each entry a (lo, hi) range drawn uniformly per image
#: (``zoom`` per part, log-uniform); wider than every shift of :data:`SHIFTS`
CAMERA_RANGES = {"gamma": (0.6, 1.6), "gain": (0.75, 1.3), "white_balance": (0.92, 1.08), "blur": (0.0, 1.3),
                 "noise": (0.0, 12.0), "zoom": (0.8, 1.25)}

#: the fixed camera shifts of the shifted test suite (issue 26's table): name -> camera settings
SHIFTS = {"none": {}, "gamma 0.7": {"gamma": 0.7}, "gamma 1.4": {"gamma": 1.4}, "gain 0.8": {"gain": 0.8},
          "gain 1.2": {"gain": 1.2}, "blur 1 px": {"blur": 1.0}, "noise 10/255": {"noise": 10.0},
          "scale 0.83": {"zoom": 0.83}, "scale 1.2": {"zoom": 1.2}}

_KEYS = ("gamma", "gain", "white_balance", "blur", "noise", "zoom")


def _per_image(value, n, name, lo, hi):
    a = np.asarray(value, float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,) or not np.isfinite(a).all() or (a < lo).any() or (a > hi).any():
        raise InputError(f"{name} must be a number in [{lo}, {hi}] or one per image ({n}); got {value!r}")
    return a


def apply_camera(images, gamma=1.0, gain=1.0, white_balance=(1.0, 1.0, 1.0), blur=0.0, noise=0.0, seed=None):
    """The crops as another camera would give them: blur, gain and white balance, gamma, noise.

    In the order light takes: the optics blur (Gaussian, ``blur`` px), the exposure and gain
    scale each channel (``gain * white_balance``), the tone curve maps ``v -> 255 (v/255)^gamma``
    (gamma < 1 brightens), the sensor adds Gaussian noise (``noise`` grey levels, independent per
    pixel and channel), and the result is rounded and clipped to 0-255.

    Parameters
    ----------
    images : array_like, uint8, shape (N, H, W, 3)
        BGR crops.
    gamma, gain, blur, noise : float or array_like, shape (N,)
        One value for all images or one per image: gamma in [0.2, 5], gain in [0.1, 10],
        blur (Gaussian sigma, px) in [0, 10], noise (standard deviation, grey levels of 255) in [0, 100].
    white_balance : array_like, shape (3,) or (N, 3)
        Factors on B, G, R (in [0.5, 2]).
    seed : int, optional
        Seeds the noise.

    Returns
    -------
    ndarray, uint8, shape (N, H, W, 3)
        The shifted crops (a new array; the identity settings return an equal copy).

    Raises
    ------
    InputError
        If ``images`` is not a batch of BGR images or a setting lies outside its range.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import apply_camera
    >>> X = np.full((1, 4, 4, 3), 64, np.uint8)
    >>> int(apply_camera(X, gamma=0.5)[0, 0, 0, 0]), int(apply_camera(X, gain=1.5)[0, 0, 0, 0])   # 255 (64/255)^0.5
    (128, 96)
    >>> bool(np.array_equal(apply_camera(X), X))
    True
    """
    X = as_images(images, "images", channels=3)
    n = len(X)
    g = _per_image(gamma, n, "gamma", 0.2, 5.0)
    k = _per_image(gain, n, "gain", 0.1, 10.0)
    b = _per_image(blur, n, "blur", 0.0, 10.0)
    s = _per_image(noise, n, "noise", 0.0, 100.0)
    wb = np.asarray(white_balance, float)
    wb = np.broadcast_to(wb, (n, 3)) if wb.shape in ((3,), (n, 3)) else None
    if wb is None or not np.isfinite(wb).all() or (wb < 0.5).any() or (wb > 2.0).any():
        raise InputError(f"white_balance must be three factors (B, G, R) in [0.5, 2], or one triple per image; "
                         f"got {white_balance!r}")
    out = X.astype(np.float32)
    for i in np.flatnonzero(b > 0):
        out[i] = cv2.GaussianBlur(out[i], (0, 0), float(b[i]))
    out *= (k[:, None] * wb).astype(np.float32)[:, None, None, :]
    np.clip(out, 0, 255, out=out)
    if (g != 1).any():
        out = 255.0 * np.power(out / 255.0, g.astype(np.float32)[:, None, None, None])
    if (s > 0).any():
        rng = np.random.default_rng(seed)
        out += rng.standard_normal(out.shape, dtype=np.float32) * s.astype(np.float32)[:, None, None, None]
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def draw_camera(camera, rng, n=None):
    """Camera settings from a spec whose entries are values (fixed) or (lo, hi) ranges (drawn).

    ``gamma`` and ``zoom`` are drawn log-uniformly (0.6-1.6 is as far below 1 as above),
    the others uniformly; a ``white_balance`` range draws each channel's factor separately.

    Parameters
    ----------
    camera : dict
        Keys among ``gamma``, ``gain``, ``white_balance``, ``blur``, ``noise``, ``zoom``
        (e.g. :data:`CAMERA_RANGES` or an entry of :data:`SHIFTS`); missing keys are left out.
    rng : numpy.random.Generator
        The draws' source.
    n : int, optional
        Draw ``n`` settings (arrays of length n, white balance (n, 3)); None: one.

    Returns
    -------
    dict
        The same keys with the drawn values.

    Raises
    ------
    InputError
        For an unknown key or a range that is not (lo, hi) with lo <= hi.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.learn import CAMERA_RANGES, draw_camera
    >>> c = draw_camera(CAMERA_RANGES, np.random.default_rng(0))
    >>> sorted(c), 0.6 <= c["gamma"] <= 1.6
    (['blur', 'gain', 'gamma', 'noise', 'white_balance', 'zoom'], True)
    >>> draw_camera({"gamma": 0.7}, np.random.default_rng(0))
    {'gamma': 0.7}
    """
    if not isinstance(camera, dict) or set(camera) - set(_KEYS):
        raise InputError(f"camera must be a dict with keys among {_KEYS}; got {camera!r}")
    out = {}
    shape = () if n is None else (int(n),)
    for key in _KEYS:
        if key not in camera:
            continue
        v = camera[key]
        if np.shape(v) == ((3,) if key == "white_balance" else ()):        # a fixed setting
            out[key] = np.broadcast_to(np.asarray(v, float), shape + np.shape(v)).copy() if n is not None else v
            continue
        if np.shape(v) != (2,) or not float(v[0]) <= float(v[1]):
            raise InputError(f"camera[{key!r}] must be a value or a range (lo, hi) with lo <= hi; got {v!r}")
        lo, hi = float(v[0]), float(v[1])
        size = shape + ((3,) if key == "white_balance" else ())
        if key in ("gamma", "zoom"):
            d = np.exp(rng.uniform(np.log(lo), np.log(hi), size))
        else:
            d = rng.uniform(lo, hi, size)
        out[key] = float(d) if np.ndim(d) == 0 else d
    return out


#: the quantiles :func:`tone_quantiles` measures (percent): the table and the plating both
_Q = np.array([2, 5, 10, 20, 30, 40, 50, 60, 70, 80, 85, 90, 95, 98], float)


def tone_quantiles(images):
    """Per-channel pixel quantiles of a batch of crops: what :class:`ToneCalibration` matches.

    Parameters
    ----------
    images : array_like, uint8, shape (N, H, W, 3)
        BGR crops (good parts: the table and the plating both lie in them).

    Returns
    -------
    ndarray, float, shape (3, 14)
        The 2, 5, 10, 20, ..., 90, 95, 98 % quantiles of each channel (B, G, R), grey levels.

    Examples
    --------
    >>> from labkit.learn import make_parts_dataset, tone_quantiles
    >>> q = tone_quantiles(make_parts_dataset(4, 0, rotations=None, seed=0).images)
    >>> q.shape, bool((q[:, 1:] >= q[:, :-1]).all())       # rising: quantiles
    ((3, 14), True)
    """
    X = as_images(images, "images", channels=3)
    return np.percentile(X.reshape(-1, 3), _Q, axis=0).T


class ToneCalibration(Estimator):
    """Undo a camera's tone curve, exposure and white balance from parts marked good on it.

    The camera is modelled as :func:`apply_camera`'s gain, white balance and gamma:
    ``v = 255 (k_c u / 255)^gamma`` for the value ``u`` the training camera would have given.
    :meth:`fit` takes crops of good parts on the actual camera and finds the inverse map
    ``u = 255 a_c (v / 255)^b`` (one exponent ``b``, one factor ``a_c`` per channel) that puts
    their pixel quantiles on the ``reference`` quantiles of the training's good parts: a
    least-squares line in log-log coordinates through the matched quantiles. :meth:`transform`
    applies it. Blur and noise are not undone (the classifiers are trained to tolerate them).

    Parameters
    ----------
    reference : array_like, shape (3, 14)
        :func:`tone_quantiles` of good training crops (an ONNX classifier's sidecar carries them).
    max_correction : float
        Largest correction accepted, as a factor on the exponent and on each gain (2: the camera
        may be up to twice as bright or dark as the training's, gamma 0.5-2).

    Attributes
    ----------
    exponent_ : float
        ``b`` (1: no tone change); set by :meth:`fit`.
    gains_ : ndarray, shape (3,)
        ``a_c`` for B, G, R.
    residual_ : float
        RMS misfit of the matched quantiles after the correction, grey levels.
    n_parts_ : int
        Crops it was fitted on.

    Examples
    --------
    A camera twice as bright in gamma (0.7) and with 20 % more gain; five good parts undo it.

    >>> import numpy as np
    >>> from labkit.learn import ToneCalibration, apply_camera, make_parts_dataset, tone_quantiles
    >>> good = make_parts_dataset(20, 0, rotations=None, seed=0).images
    >>> cal = ToneCalibration(tone_quantiles(good[:15]))
    >>> cal = cal.fit(apply_camera(good[15:], gamma=0.7, gain=1.2))
    >>> round(cal.exponent_, 1)                    # about 1 / 0.7
    1.4
    >>> shifted = apply_camera(good[:3], gamma=0.7, gain=1.2)
    >>> err = np.abs(cal.transform(shifted).astype(float) - good[:3]).mean()
    >>> bool(err < 4), bool(np.abs(shifted.astype(float) - good[:3]).mean() > 20)
    (True, True)
    """

    _fit_call = "fit(good_crops_on_this_camera)"

    def __init__(self, reference, max_correction=2.0):
        ref = np.asarray(reference, float)
        if ref.shape != (3, len(_Q)) or not np.isfinite(ref).all():
            raise InputError(f"reference must be tone_quantiles(good_training_crops), shape (3, {len(_Q)}); "
                             f"got shape {ref.shape}")
        self.reference = ref
        self.max_correction = float(max_correction)

    def __repr__(self):
        if not hasattr(self, "exponent_"):
            return "ToneCalibration(not fitted)"
        g = ", ".join(f"{v:.2f}" for v in self.gains_)
        return (f"ToneCalibration(exponent {self.exponent_:.2f}, gains B/G/R {g}; {self.n_parts_} good parts, "
                f"residual {self.residual_:.1f} grey levels)")

    def fit(self, X, y=None):
        """Fit the correction from crops of parts the operator marked good on the camera.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            Good parts' crops on the actual camera (a handful: 5 are enough, more average better).
        y : None
            Ignored (scikit-learn's signature).

        Returns
        -------
        ToneCalibration
            self, fitted.

        Raises
        ------
        CalibrationError
            If the fit needs a larger correction than ``max_correction`` (another kind of
            part, or a camera beyond what a tone curve can fix: the message gives the numbers).
        """
        X = as_images(X, "X", channels=3)
        q = tone_quantiles(X)
        lv = np.log(np.clip(q, 1.0, 254.0) / 255.0)            # (3, Q) the camera's
        lu = np.log(np.clip(self.reference, 1.0, 254.0) / 255.0)
        # lu = log a_c + b lv : one slope, one intercept per channel
        A = np.zeros((lv.size, 4))
        A[:, 0] = lv.ravel()
        for c in range(3):
            A[c * len(_Q):(c + 1) * len(_Q), 1 + c] = 1.0
        sol, *_ = np.linalg.lstsq(A, lu.ravel(), rcond=None)
        b, a = float(sol[0]), np.exp(sol[1:])
        m = self.max_correction
        if not (1 / m <= b <= m) or (a < 1 / m).any() or (a > m).any():
            raise CalibrationError(f"the good parts need exponent {b:.2f} and gains {np.round(a, 2).tolist()} to look "
                                   f"like the training parts; at most a factor {m:g} either way is accepted "
                                   "(are these the same kind of parts, on the same table?)")
        self.exponent_, self.gains_ = b, a
        fitted = 255.0 * np.exp(A @ sol).reshape(3, -1)
        self.residual_ = float(np.sqrt(np.mean((fitted - self.reference) ** 2)))
        self.n_parts_ = len(X)
        return self

    def transform(self, X):
        """The crops as the training camera would have given them: ``255 a_c (v / 255)^b``.

        Parameters
        ----------
        X : array_like, uint8, shape (N, H, W, 3)
            Crops from the calibrated camera.

        Returns
        -------
        ndarray, uint8, shape (N, H, W, 3)
            Corrected crops.

        Raises
        ------
        InputError
            If not fitted, or ``X`` is not a batch of BGR images.
        """
        self._check_fitted()
        X = as_images(X, "X", channels=3)
        lut = np.empty((3, 256), np.float32)
        v = np.arange(256) / 255.0
        for c in range(3):
            lut[c] = 255.0 * self.gains_[c] * np.power(v, self.exponent_)
        lut = np.clip(np.rint(lut), 0, 255).astype(np.uint8)
        out = np.empty_like(X, dtype=np.uint8)
        Xi = X.astype(np.uint8) if X.dtype != np.uint8 else X
        for c in range(3):
            out[..., c] = lut[c][Xi[..., c]]
        return out
