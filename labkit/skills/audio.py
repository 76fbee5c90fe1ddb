"""Audio in for speech recognition: samples to 16 kHz mono, WAV files, noise removal, utterances (energy VAD)."""

import os
from fractions import Fraction

import numpy as np

from labkit._checks import positive
from labkit.errors import InputError

__all__ = ["RATE", "log_mmse", "read_wav", "suppress_noise", "to_model_rate", "utterances"]

#: sample rate of pocketsphinx's bundled acoustic model
RATE = 16000


def to_model_rate(audio, samplerate, resample=True):
    """Mono int16 samples at 16 kHz from ``audio`` at ``samplerate`` Hz.

    Parameters
    ----------
    audio : array_like, shape (n,) or (n, channels)
        Integers (full scale of their type) or floats in [-1, 1]; channels are averaged.
    samplerate : float
        Hz, 8000 or more.
    resample : bool, optional
        Resample another rate (:func:`scipy.signal.resample_poly`); with False it is an error.

    Returns
    -------
    ndarray of int16, shape (n * 16000 / samplerate,)

    Raises
    ------
    InputError
        Below 8 kHz, another rate with ``resample=False``, or samples that are not finite numbers.

    Examples
    --------
    One second of a half-scale 440 Hz tone, in stereo at 44.1 kHz:

    >>> import numpy as np
    >>> from labkit.skills import to_model_rate
    >>> tone = 0.5 * np.sin(2 * np.pi * 440 * np.arange(44100) / 44100)
    >>> x = to_model_rate(np.stack([tone, tone], axis=1), 44100)
    >>> x.shape, x.dtype.name, bool(abs(int(np.abs(x).max()) - 16384) < 100)
    ((16000,), 'int16', True)
    >>> to_model_rate(tone, 4000)
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: audio at 4000 Hz is below 8 kHz: too little of the speech band is left ...
    """
    x = np.asarray(audio)
    if x.ndim == 2:
        x = x.astype(float).mean(axis=1) if x.shape[1] > 0 else np.zeros(0)
    elif x.ndim != 1:
        raise InputError(f"audio must have shape (n,) or (n, channels); got {x.shape}")
    sr = positive(samplerate, "samplerate", "Hz")
    if np.issubdtype(x.dtype, np.integer):
        info = np.iinfo(x.dtype)
        xf = (x.astype(float) - (info.max + 1 + info.min) / 2) / ((info.max - info.min + 1) / 2)
    elif np.issubdtype(x.dtype, np.floating):
        xf = x.astype(float)
    elif x.size == 0:
        xf = np.zeros(0)
    else:
        raise InputError(f"audio samples must be integers or floats; got dtype {x.dtype}")
    if not np.isfinite(xf).all():
        raise InputError("audio holds NaN or infinite samples")
    if round(sr) != RATE:
        if not resample:
            raise InputError(f"audio is at {sr:g} Hz; the English model needs {RATE} Hz "
                             "(pass resample=True, or resample it yourself)")
        if sr < 8000:
            raise InputError(f"audio at {sr:g} Hz is below 8 kHz: too little of the speech band is left "
                             f"to recognise; record at 16 kHz (or at least 8 kHz)")
        ratio = Fraction(RATE / sr).limit_denominator(2000)
        if xf.size:
            from scipy.signal import resample_poly  # lazy: scipy.signal (1 s, 77 MB)
            xf = resample_poly(xf, ratio.numerator, ratio.denominator)
    return np.clip(np.round(xf * 32767.0), -32768, 32767).astype(np.int16)


def read_wav(path):
    """``(samples, samplerate)`` of a WAV file: the samples in the file's own type, shape (n,) or
    (n, channels), and the rate in Hz; InputError if it is missing or not a WAV file scipy reads.

    Parameters
    ----------
    path : str or os.PathLike
        The WAV file.

    Returns
    -------
    samples : ndarray
    samplerate : int

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.io import wavfile
    >>> from labkit.skills import read_wav
    >>> tone = (0.3 * 32767 * np.sin(2 * np.pi * 440 * np.arange(11025) / 22050)).astype(np.int16)
    >>> wavfile.write("tone.wav", 22050, tone)
    >>> x, sr = read_wav("tone.wav")
    >>> x.dtype.name, sr, bool((x == tone).all())
    ('int16', 22050, True)
    >>> read_wav("missing.wav")
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: WAV file 'missing.wav' not found
    """
    from scipy.io import wavfile  # lazy: scipy.io (0.2 s, 25 MB)
    path = os.fspath(path)
    if not os.path.exists(path):
        raise InputError(f"WAV file {path!r} not found")
    try:
        sr, x = wavfile.read(path)
    except ValueError as exc:
        raise InputError(f"{path}: not a readable WAV file ({exc})") from None
    return x, sr


def utterances(x16, rate=RATE, min_pause=0.25, min_length=0.12, pad=0.08, floor_db=-50.0):
    """``[(start, end), ...]``: sample ranges of speech in mono int16 audio at ``rate`` Hz.

    A 10 ms frame is speech when its energy is above ``max(noise floor + 9 dB,
    peak - 38 dB, floor_db)`` (dBFS; noise floor: the 10th percentile of the
    frames). Pauses under ``min_pause`` s are bridged, segments under
    ``min_length`` s dropped, the rest padded by ``pad`` s on each side.
    Silence or empty audio gives ``[]``.

    Examples
    --------
    Two 0.4 s tones in two seconds of silence:

    >>> import numpy as np
    >>> from labkit.skills.speech import utterances
    >>> x = np.zeros(32000, np.int16)
    >>> tone = (8000 * np.sin(2 * np.pi * 300 * np.arange(6400) / 16000)).astype(np.int16)
    >>> x[4000:10400] = x[20000:26400] = tone
    >>> [(a / 16000, b / 16000) for a, b in utterances(x)]   # seconds
    [(0.17, 0.73), (1.17, 1.73)]
    """
    n = len(x16)
    hop = int(rate * 0.01)
    if n < hop:
        return []
    nf = n // hop
    fr = x16[: nf * hop].astype(float).reshape(nf, hop) / 32768.0
    e = 10 * np.log10(np.mean(fr ** 2, axis=1) + 1e-12)
    peak, floor = np.max(e), np.percentile(e, 10)
    if peak < floor_db:
        return []
    thr = max(floor + 9.0, peak - 38.0, floor_db)
    on = e > thr
    segs, i = [], 0
    while i < nf:
        if on[i]:
            j = i
            while j < nf and on[j]:
                j += 1
            segs.append([i, j])
            i = j
        else:
            i += 1
    merged = []
    for s in segs:
        if merged and (s[0] - merged[-1][1]) * 0.01 < min_pause:
            merged[-1][1] = s[1]
        else:
            merged.append(s)
    out = []
    p = int(round(pad / 0.01))
    for s, e_ in merged:
        if (e_ - s) * 0.01 >= min_length:
            out.append((max(0, (s - p) * hop), min(n, (e_ + p) * hop)))
    return out


def suppress_noise(x16, rate=RATE, over=3.0, floor=0.05, quantile=10.0):
    """``x16`` (mono int16 at ``rate`` Hz) with stationary noise taken out by spectral subtraction (Boll 1979).

    A bin's noise power ``N`` is the ``quantile``-th percentile of its power
    over the recording; each bin of each 32 ms frame (power ``P``) keeps the
    amplitude gain ``sqrt(max(1 - over * N / P, floor))``. The defaults are
    mild: in white noise a bin's 10th percentile is a tenth of its mean, so a
    third of the noise goes where nobody speaks and little is taken from
    speech far above it, which is what helped pocketsphinx most at 20 dB SNR
    (``benchmarks/skills.py --free``). Digital silence passes unchanged.

    Examples
    --------
    A tone in white noise: the noise alone drops by about 1.5 dB, the tone stays.

    >>> import numpy as np
    >>> from labkit.skills.audio import suppress_noise
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(32000) / 16000
    >>> tone = 3000 * np.sin(2 * np.pi * 500 * t) * (t > 0.5) * (t < 1.5)
    >>> noisy = np.round(tone + rng.normal(0, 300, t.size)).astype(np.int16)
    >>> clean = suppress_noise(noisy)
    >>> def db(a):
    ...     return 10 * np.log10(np.mean(a.astype(float) ** 2))
    >>> round(float(db(noisy[:4000]) - db(clean[:4000])), 1)            # the noise alone, dB
    1.6
    >>> bool(abs(db(clean[12000:20000]) - db(noisy[12000:20000])) < 0.1)   # the tone, dB
    True
    """
    def gain(P):
        N = np.percentile(P, quantile, axis=1, keepdims=True)
        return np.sqrt(np.maximum(1.0 - over * N / np.maximum(P, 1e-12), floor))
    return _scaled_bins(x16, rate, gain)


def _scaled_bins(x16, rate, gain):
    """``x16`` through a short-time Fourier transform (512-sample frames, 384 overlapping), each bin's
    amplitude times ``gain(P)`` (``P``: the power, bins x frames; a None gain leaves the audio as it was),
    and back to int16 of the same length. Shorter than one frame: unchanged."""
    from scipy.signal import istft, stft  # lazy: scipy.signal (1 s, 77 MB)
    x = np.asarray(x16)
    if x.size < 512:
        return x.astype(np.int16)
    _, _, Z = stft(x.astype(float), fs=rate, nperseg=512, noverlap=384)
    G = gain(np.abs(Z) ** 2)
    if G is None:
        return x.astype(np.int16)
    _, y = istft(Z * G, fs=rate, nperseg=512, noverlap=384)
    y = np.pad(y[:x.size], (0, max(0, x.size - y.size)))
    return np.clip(np.round(y), -32768, 32767).astype(np.int16)


def log_mmse(x16, rate=RATE, noise_scale=0.5, alpha=0.98, xi_min_db=-25.0, quantile=10.0):
    """``x16`` (mono int16 at ``rate`` Hz) with stationary noise taken out by the MMSE log-spectral amplitude
    estimator.

    Ephraim and Malah, "Speech enhancement using a minimum mean-square error
    log-spectral amplitude estimator" (IEEE Trans. ASSP 33(2), 1985), with the
    decision-directed a-priori SNR of their "Speech enhancement using a minimum
    mean-square error short-time spectral amplitude estimator" (IEEE Trans.
    ASSP 32(6), 1984). Per bin of each 32 ms frame (8 ms hop): a-posteriori SNR
    ``g = P / N``, a-priori SNR ``xi = max(alpha * A_prev**2 / N + (1 - alpha)
    * max(g - 1, 0), 10**(xi_min_db / 10))`` (``A_prev``: the previous frame's
    estimate), ``v = xi g / (1 + xi)`` and amplitude gain ``xi / (1 + xi) *
    exp(E1(v) / 2)`` (at most 1). The noise power ``N`` of a bin is its mean,
    estimated from the ``quantile``-th percentile of its power over the
    recording (a noise periodogram is exponentially distributed: percentile q
    is ``-ln(1 - q)`` times the mean), times ``noise_scale``: below 1 the
    estimator takes out less than all the noise and distorts speech less,
    which is what pocketsphinx's acoustic model (which takes out noise of
    its own after this) heard best at 20 dB SNR: on half the free
    sentences' tuning set (``benchmarks/skills.py --free``), keyword recall
    90.9, 92.6, 93.2, 90.9 and 89.8 % with 0.15, 0.3, 0.5, 0.7 and 1.
    Digital silence passes unchanged.

    Parameters
    ----------
    x16 : array_like of int16, shape (n,)
    rate : float, optional
        Hz.
    noise_scale : float, optional
        Scale of the noise estimate, > 0.
    alpha : float, optional
        Decision-directed smoothing, in [0, 1).
    xi_min_db : float, optional
        Floor of the a-priori SNR, dB.
    quantile : float, optional
        Percentile of a bin's power taken for its noise, in (0, 100).

    Returns
    -------
    ndarray of int16, shape (n,)

    Raises
    ------
    InputError
        If ``noise_scale``, ``alpha`` or ``quantile`` is out of range.

    Examples
    --------
    A tone in white noise: the noise alone drops by several dB, the tone stays.

    >>> import numpy as np
    >>> from labkit.skills.audio import log_mmse
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(32000) / 16000
    >>> tone = 3000 * np.sin(2 * np.pi * 500 * t) * (t > 0.5) * (t < 1.5)
    >>> noisy = np.round(tone + rng.normal(0, 300, t.size)).astype(np.int16)
    >>> clean = log_mmse(noisy)
    >>> def db(a):
    ...     return 10 * np.log10(np.mean(a.astype(float) ** 2))
    >>> round(float(db(noisy[:4000]) - db(clean[:4000])), 1)            # the noise alone, dB
    12.2
    >>> bool(abs(db(clean[12000:20000]) - db(noisy[12000:20000])) < 0.1)   # the tone, dB
    True
    """
    from scipy.special import exp1  # lazy: scipy.special
    if not noise_scale > 0:
        raise InputError(f"noise_scale must be > 0; got {noise_scale!r}")
    if not 0 <= alpha < 1:
        raise InputError(f"alpha must be in [0, 1); got {alpha!r}")
    if not 0 < quantile < 100:
        raise InputError(f"quantile must be in (0, 100) (a percentile); got {quantile!r}")

    def gain(P):
        N = np.percentile(P, quantile, axis=1) / -np.log1p(-quantile / 100) * noise_scale
        if not np.any(N > 0):
            return None   # digital silence in every bin: nothing to estimate
        gamma = P / np.maximum(N, 1e-12)[:, None]
        xi_min = 10 ** (xi_min_db / 10)
        G = np.empty_like(P)
        prev = np.ones(P.shape[0])   # the previous frame's estimated |A|^2 / N
        for t in range(P.shape[1]):
            g = gamma[:, t]
            xi = np.maximum(alpha * prev + (1 - alpha) * np.maximum(g - 1, 0), xi_min)
            v = np.maximum(xi * g / (1 + xi), 1e-12)
            G[:, t] = np.minimum(xi / (1 + xi) * np.exp(0.5 * exp1(v)), 1.0)
            prev = G[:, t] ** 2 * g
        return G
    return _scaled_bins(x16, rate, gain)
