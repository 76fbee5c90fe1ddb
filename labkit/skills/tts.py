"""Synthetic demonstration speech with espeak-ng, for tests and labs without recordings.

espeak-ng (Debian package ``espeak-ng``; ``tools/system-deps.sh`` installs it)
speaks a sentence into a 22.05 kHz WAV; :func:`say_sequence` strings sentences
for a primitive sequence together with pauses and returns the ground-truth
time of every keyword, so keyword accuracy and timestamps can be scored.
Noise (white, at a given SNR) is seeded.
"""

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass

import numpy as np

from labkit.errors import InputError
from labkit.skills.keywords import SPOKEN_PHRASES

__all__ = ["VOICES", "RATES", "espeak_available", "synthesise", "add_noise", "say_sequence", "SpokenKeyword",
           "TEMPLATES"]

#: the voices the benchmark speaks with (espeak-ng voice+variant names)
VOICES = ("en-us", "en-us+klatt", "en-gb-x-rp", "en-us+f2", "en+m1", "en-us+klatt4")
#: speaking rates (words per minute) the benchmark uses
RATES = (120, 150, 180)
#: sentence templates around a keyword phrase
TEMPLATES = ("now I {}", "{}", "next I {}", "then {}", "I {}")


def espeak_available():
    """True when the ``espeak-ng`` program is on PATH: :func:`synthesise` and :func:`say_sequence` can run here.

    Examples
    --------
    >>> import shutil
    >>> from labkit.skills import espeak_available
    >>> espeak_available() == (shutil.which("espeak-ng") is not None)
    True
    """
    return shutil.which("espeak-ng") is not None


def synthesise(text, voice="en-us+klatt", rate=150, pitch=None):
    """``(int16 samples, samplerate)`` of ``text`` spoken by espeak-ng (22 050 Hz, mono).

    Parameters
    ----------
    text : str
        What to say.
    voice : str, optional
        The espeak-ng voice, optionally with a variant (``"en-us"``, ``"en-us+klatt"``,
        ``"en+m1"``; see :data:`VOICES`).
    rate : int, optional
        Speaking rate, words per minute.
    pitch : int, optional
        The espeak-ng pitch, 0-99 (its default, 50, when None).

    Returns
    -------
    samples : ndarray of int16, shape (n,)
        The speech, mono.
    samplerate : int
        Samples per second (22 050 for espeak-ng).

    Raises
    ------
    InputError
        When espeak-ng is not installed (the message says how to install it)
        or rejects the voice, or ``text`` is not a string.

    Examples
    --------
    Needs the ``espeak-ng`` program (runs it once, a fraction of a second):

    >>> from labkit.skills import synthesise
    >>> x, sr = synthesise("take the test tube", rate=150)
    >>> sr, x.dtype.name, x.ndim
    (22050, 'int16', 1)
    >>> 1.0 < len(x) / sr < 3.0   # about 1.7 s of speech
    True
    """
    exe = shutil.which("espeak-ng")
    if exe is None:
        raise InputError("espeak-ng is not installed: apt-get install espeak-ng (or run tools/system-deps.sh)")
    if not isinstance(text, str):
        raise InputError(f"text must be a str; got {type(text).__name__}")
    from scipy.io import wavfile  # lazy: scipy.io (0.2 s, 25 MB)
    fd, path = tempfile.mkstemp(suffix=".wav")
    os.close(fd)
    try:
        cmd = [exe, "-v", str(voice), "-s", str(int(rate)), "-w", path]
        if pitch is not None:
            cmd += ["-p", str(int(pitch))]
        res = subprocess.run(cmd + ["--", text], capture_output=True, text=True, timeout=60)
        if res.returncode != 0 or os.path.getsize(path) < 44:
            raise InputError(f"espeak-ng failed for voice {voice!r}: {res.stderr.strip() or res.returncode}")
        sr, x = wavfile.read(path)
    finally:
        os.unlink(path)
    return x.astype(np.int16), int(sr)


def add_noise(x, snr_db, seed=None):
    """``x`` (int16) plus white Gaussian noise at ``snr_db`` dB below the speech power (seeded).

    The speech power is measured over the samples above 2 % of the peak, so
    pauses do not lower it.

    Parameters
    ----------
    x : array_like of int16, shape (n,)
        Clean audio.
    snr_db : float or None
        Signal-to-noise ratio, dB; None returns ``x`` unchanged.
    seed : int, optional
        Seeds the noise.

    Returns
    -------
    ndarray of int16, shape (n,)
        The noisy audio, clipped to the int16 range.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.skills.tts import add_noise
    >>> clean = (8000 * np.sin(2 * np.pi * 300 * np.arange(16000) / 16000)).astype(np.int16)
    >>> noise = add_noise(clean, 20, seed=0).astype(float) - clean
    >>> snr = 10 * np.log10(np.mean(clean.astype(float) ** 2) / np.mean(noise ** 2))
    >>> print(f"{snr:.1f} dB")
    20.0 dB
    """
    x = np.asarray(x)
    if x.size == 0 or snr_db is None:
        return x.astype(np.int16)
    xf = x.astype(float)
    active = np.abs(xf) > 0.02 * np.abs(xf).max() if np.abs(xf).max() > 0 else np.ones(x.shape, bool)
    p = np.mean(xf[active] ** 2) if active.any() else 0.0
    sigma = np.sqrt(p / 10 ** (snr_db / 10)) if p > 0 else 0.0
    rng = np.random.default_rng(seed)
    return np.clip(np.round(xf + rng.normal(0, sigma, x.shape)), -32768, 32767).astype(np.int16)


@dataclass(frozen=True)
class SpokenKeyword:
    """Ground truth for one spoken keyword: primitive, phrase, sentence and its time span (s).

    Parameters
    ----------
    primitive : int
        Table 4 number named.
    phrase : str
        The keyword phrase spoken (one of :data:`SPOKEN_PHRASES`).
    sentence : str
        The whole sentence spoken (the phrase in a template).
    start, end : float
        When the sentence starts and ends in the recording, seconds.

    Examples
    --------
    >>> from labkit.skills.tts import SpokenKeyword
    >>> k = SpokenKeyword(7, "grip the solid", "now I grip the solid", 0.5, 1.6)
    >>> k.phrase in k.sentence, round(k.end - k.start, 3)
    (True, 1.1)
    """

    primitive: int
    phrase: str
    sentence: str
    start: float
    end: float


def say_sequence(primitives, voice="en-us+klatt", rate=150, gap=0.5, snr_db=None, seed=0, phrase=None,
                 template=None):
    """A demonstrator speaking one sentence per primitive: ``(samples, samplerate, truth)``.

    Parameters
    ----------
    primitives : sequence of int
        The primitives to name, in order (Table 4 numbers that have
        :data:`SPOKEN_PHRASES`); one sentence each.
    voice, rate
        As :func:`synthesise` (rate in words per minute).
    gap : float
        Silence between sentences, seconds (also before the first and after the last).
    snr_db : float, optional
        White noise at this SNR (dB); None: clean.
    seed : int
        Chooses the phrase (of :data:`SPOKEN_PHRASES`) and the template per
        sentence, and the noise.
    phrase : int, optional
        Always use this phrase index (0 = the phrase the labs teach).
    template : str, optional
        Always use this template (``"{}"`` is replaced by the phrase).

    Returns
    -------
    samples : ndarray of int16, shape (n,)
        The whole recording, mono (leading and trailing silence of each sentence trimmed).
    samplerate : int
        Samples per second (22 050).
    truth : list of SpokenKeyword
        Per sentence: primitive, phrase, sentence and its ``start``/``end`` in seconds.

    Raises
    ------
    InputError
        If a primitive has no spoken phrase, or espeak-ng is missing (see :func:`synthesise`).

    Examples
    --------
    Needs the ``espeak-ng`` program:

    >>> from labkit.skills import say_sequence
    >>> audio, sr, truth = say_sequence([7, 9], phrase=0, template="now I {}", gap=0.5)
    >>> [(k.primitive, k.sentence) for k in truth]
    [(7, 'now I grip the solid'), (9, 'now I place the test tube')]
    >>> truth[0].start, round(truth[1].start - truth[0].end, 3)   # the gaps, seconds
    (0.5, 0.5)
    >>> round(len(audio) / sr - truth[-1].end, 3)                 # silence after the last
    0.5
    """
    rng = np.random.default_rng(seed)
    parts, truth, t, sr = [], [], 0.0, 22050
    silence = None
    for p in primitives:
        if int(p) not in SPOKEN_PHRASES:
            raise InputError(f"primitive {p!r} has no spoken phrase; primitives are 1 to {len(SPOKEN_PHRASES)}")
        phs = SPOKEN_PHRASES[int(p)]
        ph = phs[phrase % len(phs)] if phrase is not None else phs[rng.integers(len(phs))]
        tpl = template if template is not None else TEMPLATES[rng.integers(len(TEMPLATES))]
        sentence = tpl.format(ph)
        x, sr = synthesise(sentence, voice, rate)
        nz = np.nonzero(np.abs(x.astype(int)) > 300)[0]
        a, b = (nz[0], nz[-1] + 1) if nz.size else (0, 0)
        x = x[a:b]
        silence = np.zeros(int(round(gap * sr)), np.int16)
        parts += [silence, x]
        t += gap
        truth.append(SpokenKeyword(int(p), ph, sentence, round(t, 3), round(t + len(x) / sr, 3)))
        t += len(x) / sr
    if silence is None:
        silence = np.zeros(int(round(gap * sr)), np.int16)
    parts.append(silence)
    audio = np.concatenate(parts) if parts else np.zeros(0, np.int16)
    if snr_db is not None:
        audio = add_noise(audio, snr_db, seed=int(rng.integers(2 ** 31)))
    return audio, sr, truth
