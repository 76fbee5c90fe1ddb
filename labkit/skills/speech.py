"""Offline speech keyword spotting with pocketsphinx ([DesktopArm] §4.2, Fig 9).

The paper streams speech to Baidu's cloud recogniser and extracts action
keywords from the text with regular expressions. labkit stays offline: it
uses pocketsphinx (extra ``speech``; it ships its own US-English acoustic
model and dictionary) and then the same regular-expression step
(:mod:`labkit.skills.keywords`).

Pipeline (:meth:`KeywordSpotter.recognise`)
------------------------------------------
1. **Audio in**: int16 or float samples, mono or multi-channel, at any rate of
   8 kHz or more; converted to mono 16-bit at 16 kHz (the acoustic model's
   rate) with :func:`scipy.signal.resample_poly`. Rates below 8 kHz (no speech
   band left to recover) are refused with a message, as is any other rate
   when ``resample=False``.
2. **Utterances**: an energy voice-activity detector (10 ms frames, threshold
   above the noise floor and below the peak, pauses >= ``min_pause`` split)
   cuts the audio into utterances. Empty or silent audio has none, so it yields
   no keywords (not an error).
3. **Decoding** each utterance, in one of three modes:

   ``"grammar"`` (default, the most accurate on the test audio)
       a JSGF grammar: optional filler words ("now", "I", "then", ...) around
       one or more keyword phrases. A small closed vocabulary is what
       command-and-control recognisers do; on espeak-ng speech it reaches the
       >= 95 % target where free dictation does not (see ``benchmarks/skills.py``).
   ``"kws"``
       pocketsphinx keyphrase spotting over the phrases, each with a detection
       threshold (``kws_threshold``); ignores everything else that is said, at
       the price of misses and false alarms that depend on that threshold (on
       espeak-ng speech it finds only ~10 % of the keywords).
   ``"lm"``
       free dictation with the bundled English language model, then the
       regular expressions: the paper's pipeline; on synthetic speech the
       bundled dictation model gets almost no keyword right (~3 %).

4. **Keywords**: the hypothesis text goes through
   :func:`~labkit.skills.keywords.extract_keywords`; each hit gets the start
   and end time (seconds from the start of the audio) of the words it covers,
   from pocketsphinx's word segmentation (10 ms frames).
"""

import os
from dataclasses import replace
from fractions import Fraction

import numpy as np

from labkit.errors import HardwareError, InputError
from labkit.skills.keywords import SPOKEN_PHRASES, KeywordHit, extract_keywords

__all__ = ["RATE", "FILLERS", "KeywordSpotter", "to_model_rate", "read_wav", "utterances", "listen",
           "pocketsphinx_available"]

#: sample rate of pocketsphinx's bundled acoustic model
RATE = 16000
#: words a demonstrator may say around a keyword phrase (grammar mode)
FILLERS = ("now", "i", "then", "next", "and", "first", "finally", "we", "will")
#: pronunciations (CMU ARPAbet) for keyword words missing from the bundled dictionary
EXTRA_PRONUNCIATIONS = {
    "titrate": "T AY T R EY T",
    "titrates": "T AY T R EY T S",
    "titration": "T AY T R EY SH AH N",
    "titrating": "T AY T R EY T IH NG",
}
_FRAME_S = 0.01  # pocketsphinx's default frame rate: 100 frames per second


def pocketsphinx_available():
    """True when pocketsphinx (extra ``speech``) can be imported."""
    try:
        import pocketsphinx  # noqa: F401
    except ImportError:
        return False
    return True


def _require_pocketsphinx():
    try:
        import pocketsphinx
    except ImportError:
        raise InputError("speech recognition needs pocketsphinx >= 5: pip install 'labkit-robotics[speech]' "
                         "(or pip install pocketsphinx)") from None
    return pocketsphinx


def to_model_rate(audio, samplerate, resample=True):
    """Mono int16 samples at 16 kHz from ``audio`` at ``samplerate`` Hz.

    ``audio`` is int16 (or another integer type, scaled by its range) or float
    in [-1, 1], shape (n,) or (n, channels) (channels are averaged). A rate
    other than 16 kHz is resampled with a polyphase filter
    (:func:`scipy.signal.resample_poly`) unless ``resample=False``.

    Raises
    ------
    InputError
        For a rate below 8 kHz, a non-16 kHz rate with ``resample=False``, or
        samples that are not finite numbers.
    """
    x = np.asarray(audio)
    if x.ndim == 2:
        x = x.astype(float).mean(axis=1) if x.shape[1] > 0 else np.zeros(0)
    elif x.ndim != 1:
        raise InputError(f"audio must have shape (n,) or (n, channels); got {x.shape}")
    try:
        sr = float(samplerate)
    except (TypeError, ValueError):
        raise InputError(f"samplerate must be a number of Hz; got {samplerate!r}") from None
    if not np.isfinite(sr) or sr <= 0:
        raise InputError(f"samplerate must be a positive number of Hz; got {samplerate!r}")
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
            from scipy.signal import resample_poly
            xf = resample_poly(xf, ratio.numerator, ratio.denominator)
    return np.clip(np.round(xf * 32767.0), -32768, 32767).astype(np.int16)


def read_wav(path):
    """``(samples, samplerate)`` of a WAV file (any PCM/float format scipy reads)."""
    from scipy.io import wavfile
    path = os.fspath(path)
    if not os.path.exists(path):
        raise InputError(f"WAV file {path!r} not found")
    try:
        sr, x = wavfile.read(path)
    except ValueError as exc:
        raise InputError(f"{path}: not a readable WAV file ({exc})") from None
    return x, sr


def utterances(x16, rate=RATE, min_pause=0.25, min_length=0.12, pad=0.08, floor_db=-50.0):
    """``[(start, end), ...]`` sample ranges of speech in int16 audio (energy VAD).

    A 10 ms frame is speech when its energy is above ``max(noise floor + 9 dB,
    peak - 38 dB, floor_db)`` (dB re full scale; noise floor = 10th
    percentile of frame energies). Pauses shorter than ``min_pause`` seconds
    are bridged, segments shorter than ``min_length`` dropped, each padded by
    ``pad`` seconds. Silence or empty audio gives ``[]``.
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


class KeywordSpotter:
    """Spot primitive keywords in speech (see the module docstring for the pipeline).

    Parameters
    ----------
    mode : {"grammar", "kws", "lm"}
    phrases : dict primitive -> tuple of str, optional
        Phrases to listen for (default :data:`~labkit.skills.keywords.SPOKEN_PHRASES`);
        the regular-expression step also knows the library's keywords.
    fillers : tuple of str
        Words allowed around phrases in grammar mode.
    kws_threshold : float
        Keyphrase detection threshold in kws mode (smaller: fewer detections).
    pronunciations : dict word -> ARPAbet string, optional
        For words missing from the bundled dictionary.
    """

    def __init__(self, mode="grammar", phrases=None, fillers=FILLERS, kws_threshold=1e-40, pronunciations=None,
                 min_pause=0.35):
        if mode not in ("grammar", "kws", "lm"):
            raise InputError(f"mode must be 'grammar', 'kws' or 'lm'; got {mode!r}")
        self.mode = mode
        self.phrases = {int(k): tuple(" ".join(p.lower().split()) for p in v)
                        for k, v in (SPOKEN_PHRASES if phrases is None else phrases).items()}
        self.fillers = tuple(f.lower() for f in fillers)
        self.kws_threshold = float(kws_threshold)
        self.pronunciations = dict(EXTRA_PRONUNCIATIONS, **(pronunciations or {}))
        self.min_pause = float(min_pause)
        self._decoder = None

    def __repr__(self):
        return f"KeywordSpotter(mode={self.mode!r}, {sum(map(len, self.phrases.values()))} phrases)"

    # -- decoder -----------------------------------------------------------
    def grammar(self):
        """The JSGF grammar used in grammar mode (a string)."""
        kws = sorted({p for ps in self.phrases.values() for p in ps})
        return ("#JSGF V1.0;\ngrammar labkit;\n"
                "public <s> = [<fill>] [<fill>] <kw> ( [<fill>] [<fill>] <kw> )* [<fill>];\n"
                f"<fill> = {' | '.join(self.fillers)};\n<kw> = {' | '.join(kws)};\n")

    def _words(self):
        ws = {w for ps in self.phrases.values() for p in ps for w in p.split()}
        if self.mode == "grammar":
            ws |= set(self.fillers)
        return ws

    def decoder(self):
        """The pocketsphinx Decoder (built on first use)."""
        if self._decoder is not None:
            return self._decoder
        ps = _require_pocketsphinx()
        kw = {"samprate": RATE, "loglevel": "FATAL"}
        if self.mode == "lm":
            d = ps.Decoder(**kw)
        else:
            d = ps.Decoder(lm=None, **kw)
        missing = []
        for w in sorted(self._words()):
            if w in self.pronunciations:
                d.add_word(w, self.pronunciations[w], False)
            elif d.lookup_word(w) is None:
                missing.append(w)
        if missing:
            raise InputError(f"no pronunciation for {', '.join(missing)}: not in pocketsphinx's dictionary; "
                             "pass pronunciations={word: 'ARPAbet phones'}")
        if self.mode == "grammar":
            d.add_jsgf_string("labkit", self.grammar())
            d.activate_search("labkit")
        elif self.mode == "kws":
            phrases = sorted({p for ps in self.phrases.values() for p in ps})
            import tempfile
            with tempfile.NamedTemporaryFile("w", suffix=".kws", delete=False) as fh:
                for p in phrases:
                    fh.write(f"{p} /{self.kws_threshold:g}/\n")
                name = fh.name
            try:
                d.add_kws("labkit_kws", name)
            finally:
                os.unlink(name)
            d.activate_search("labkit_kws")
        self._cmn = d.get_cmn(False)
        self._decoder = d
        return d

    # -- recognition ---------------------------------------------------------
    def _decode(self, x16):
        """``[(word, start_s, end_s), ...]`` for one utterance of int16 16 kHz audio."""
        d = self.decoder()
        # digital silence (exact zeros, as from a synthesiser or a muted mic) makes log energies -inf;
        # a fixed low-level dither (about -78 dBFS, seeded: same audio, same answer) avoids it
        dither = np.random.default_rng(len(x16)).normal(0.0, 4.0, len(x16))
        x16 = np.clip(x16.astype(float) + dither, -32768, 32767).astype(np.int16)
        d.start_utt()
        d.process_raw(x16.tobytes(), no_search=False, full_utt=True)
        d.end_utt()
        if d.hyp() is None:
            return []
        words = []
        for s in d.seg() or []:
            w = s.word
            if w.startswith("<") or w.startswith("[") or w.startswith("+"):
                continue
            w = w.split("(")[0]
            words.append((w, s.start_frame * _FRAME_S, (s.end_frame + 1) * _FRAME_S))
        return words

    def transcribe(self, audio, samplerate=RATE, resample=True):
        """``[(word, start, end), ...]`` recognised in the audio, times in seconds."""
        x = to_model_rate(audio, samplerate, resample)
        out = []
        segs = utterances(x, min_pause=self.min_pause)
        if segs:
            self.decoder().set_cmn(self._cmn)  # same audio, same answer: restart the live CMN estimate
        for a, b in segs:
            t0 = a / RATE
            for w, s, e in self._decode(x[a:b]):
                if self.mode == "kws":  # one "word" per detected phrase
                    out.append((w.strip(), t0 + s, t0 + e))
                else:
                    out.append((w, t0 + s, t0 + e))
        return out

    def recognise(self, audio, samplerate=RATE, resample=True):
        """Keyword hits with timestamps, in order (list of :class:`KeywordHit`).

        Empty or silent audio gives ``[]``.
        """
        words = self.transcribe(audio, samplerate, resample)
        return hits_from_words(words)

    def recognise_file(self, path):
        """:meth:`recognise` on a WAV file."""
        x, sr = read_wav(path)
        return self.recognise(x, sr)

    def sequence(self, audio, samplerate=RATE):
        """The recognised primitive numbers, in order."""
        return [h.primitive for h in self.recognise(audio, samplerate)]


def hits_from_words(words):
    """Keyword hits (with times) from timed words ``[(word, start, end), ...]``."""
    text, spans = "", []
    for w, s, e in words:
        if text:
            text += " "
        spans.append((len(text), len(text) + len(w), s, e))
        text += w
    hits = []
    for h in extract_keywords(text):
        cover = [(s, e) for a, b, s, e in spans if a < h.span[1] and b > h.span[0]]
        hits.append(replace(h, start=round(min(c[0] for c in cover), 3), end=round(max(c[1] for c in cover), 3)))
    return hits


def listen(spotter, seconds=5.0, samplerate=RATE, device=None):
    """Record ``seconds`` from the microphone and spot keywords (needs ``sounddevice``).

    Raises
    ------
    HardwareError
        When ``sounddevice`` is not installed or no input device is available
        (record a WAV file and use :meth:`KeywordSpotter.recognise_file` instead).
    """
    try:
        import sounddevice as sd
    except (ImportError, OSError) as exc:
        raise HardwareError("microphone input needs the 'sounddevice' package and PortAudio "
                            f"({exc}); or record a WAV file and call recognise_file()") from None
    try:
        rec = sd.rec(int(seconds * samplerate), samplerate=samplerate, channels=1, dtype="int16", device=device)
        sd.wait()
    except Exception as exc:  # PortAudioError and friends: no device, busy device
        raise HardwareError(f"no usable microphone ({type(exc).__name__}: {exc}); record a WAV file and "
                            "call recognise_file() instead") from None
    return spotter.recognise(rec[:, 0], samplerate)


__all__ += ["hits_from_words", "KeywordHit"]
