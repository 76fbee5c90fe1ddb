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
    """True when the ``espeak-ng`` program is on PATH."""
    return shutil.which("espeak-ng") is not None


def synthesise(text, voice="en-us+klatt", rate=150, pitch=None):
    """``(int16 samples, samplerate)`` of ``text`` spoken by espeak-ng (22 050 Hz, mono).

    Raises
    ------
    InputError
        When espeak-ng is not installed (the message says how to install it)
        or rejects the voice.
    """
    exe = shutil.which("espeak-ng")
    if exe is None:
        raise InputError("espeak-ng is not installed: apt-get install espeak-ng (or run tools/system-deps.sh)")
    if not isinstance(text, str):
        raise InputError(f"text must be a str; got {type(text).__name__}")
    from scipy.io import wavfile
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
    """``x`` (int16) plus white Gaussian noise at ``snr_db`` dB below the speech power (seeded)."""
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
    """Ground truth for one spoken keyword: primitive, phrase, sentence and its time span (s)."""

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
    voice, rate : espeak-ng voice and words per minute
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
    samples : ndarray int16, samplerate : int, truth : list of SpokenKeyword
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
