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
import tempfile
from dataclasses import replace
from fractions import Fraction

import numpy as np

from labkit._checks import positive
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
    """True when pocketsphinx (extra ``speech``) can be imported.

    Returns
    -------
    bool
        Whether :class:`KeywordSpotter` can decode here.

    Examples
    --------
    >>> import importlib.util
    >>> from labkit.skills.speech import pocketsphinx_available
    >>> pocketsphinx_available() == (importlib.util.find_spec("pocketsphinx") is not None)
    True
    """
    try:
        # lazy: pocketsphinx (speech extra)
        import pocketsphinx  # noqa: F401
    except ImportError:
        return False
    return True


def _require_pocketsphinx():
    try:
        import pocketsphinx  # lazy: pocketsphinx (speech extra)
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

    Parameters
    ----------
    audio : array_like, shape (n,) or (n, channels)
        Samples: integers (full scale of their type) or floats in [-1, 1].
    samplerate : float
        Rate of ``audio``, Hz (8000 or more).
    resample : bool, optional
        Resample a rate other than 16 kHz; with False such a rate is an error.

    Returns
    -------
    ndarray of int16, shape (m,)
        Mono samples at 16 kHz (m = n x 16000 / samplerate, rounded).

    Raises
    ------
    InputError
        For a rate below 8 kHz, a non-16 kHz rate with ``resample=False``, or
        samples that are not finite numbers.

    Examples
    --------
    One second of a 440 Hz tone at half amplitude, recorded in stereo at 44.1 kHz:

    >>> import numpy as np
    >>> from labkit.skills import to_model_rate
    >>> t = np.arange(44100) / 44100
    >>> tone = 0.5 * np.sin(2 * np.pi * 440 * t)
    >>> x = to_model_rate(np.stack([tone, tone], axis=1), 44100)
    >>> x.shape, x.dtype.name
    ((16000,), 'int16')
    >>> bool(abs(int(np.abs(x).max()) - 16384) < 100)   # half of int16 full scale
    True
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
    """``(samples, samplerate)`` of a WAV file (any PCM/float format scipy reads).

    Parameters
    ----------
    path : str or os.PathLike
        The WAV file.

    Returns
    -------
    samples : ndarray, shape (n,) or (n, channels)
        The samples in the file's own type (int16, int32, float32, ...).
    samplerate : int
        Samples per second.

    Raises
    ------
    InputError
        If the file does not exist or is not a WAV file scipy can read.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.io import wavfile
    >>> from labkit.skills import read_wav
    >>> tone = (0.3 * 32767 * np.sin(2 * np.pi * 440 * np.arange(11025) / 22050)).astype(np.int16)
    >>> wavfile.write("tone.wav", 22050, tone)            # half a second at 22.05 kHz
    >>> x, sr = read_wav("tone.wav")
    >>> x.shape, x.dtype.name, sr, bool((x == tone).all())
    ((11025,), 'int16', 22050, True)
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
    """``[(start, end), ...]`` sample ranges of speech in int16 audio (energy VAD).

    A 10 ms frame is speech when its energy is above ``max(noise floor + 9 dB,
    peak - 38 dB, floor_db)`` (dB re full scale; noise floor = 10th
    percentile of frame energies). Pauses shorter than ``min_pause`` seconds
    are bridged, segments shorter than ``min_length`` dropped, each padded by
    ``pad`` seconds. Silence or empty audio gives ``[]``.

    Parameters
    ----------
    x16 : ndarray of int16, shape (n,)
        Mono audio.
    rate : int, optional
        Its sample rate, Hz.
    min_pause : float, optional
        Shortest pause that separates two utterances, seconds.
    min_length : float, optional
        Shortest utterance kept, seconds.
    pad : float, optional
        Margin added on each side of an utterance, seconds.
    floor_db : float, optional
        Frames below this energy (dBFS) are never speech.

    Returns
    -------
    list of (int, int)
        Start and end sample index of each utterance.

    Examples
    --------
    Two 0.4 s tones in two seconds of silence:

    >>> import numpy as np
    >>> from labkit.skills.speech import utterances
    >>> x = np.zeros(32000, np.int16)
    >>> tone = (8000 * np.sin(2 * np.pi * 300 * np.arange(6400) / 16000)).astype(np.int16)
    >>> x[4000:10400] = x[20000:26400] = tone
    >>> [(a / 16000, b / 16000) for a, b in utterances(x)]   # seconds, padded by 0.08 s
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


class KeywordSpotter:
    """Spot primitive keywords in speech (see the module docstring for the pipeline).

    Parameters
    ----------
    mode : {"grammar", "kws", "lm"}
        How each utterance is decoded (see the module docstring): a JSGF grammar of
        fillers and phrases (the most accurate), keyphrase spotting, or free dictation.
    phrases : dict primitive -> tuple of str, optional
        Phrases to listen for (default :data:`~labkit.skills.keywords.SPOKEN_PHRASES`);
        the regular-expression step also knows the library's keywords.
    fillers : tuple of str
        Words allowed around phrases in grammar mode.
    kws_threshold : float
        Keyphrase detection threshold in kws mode (smaller: fewer detections).
    pronunciations : dict word -> ARPAbet string, optional
        For words missing from the bundled dictionary.
    min_pause : float
        Pauses of at least this many seconds split the audio into separate
        utterances (voice-activity detection, :func:`utterances`).

    Raises
    ------
    InputError
        If ``mode`` is not one of the three.

    Examples
    --------
    Needs pocketsphinx (extra ``speech``); the speech here comes from espeak-ng:

    >>> from labkit.skills import KeywordSpotter, say_sequence
    >>> audio, sr, truth = say_sequence([7], rate=180, phrase=0, template="now I {}", gap=0.3)
    >>> spotter = KeywordSpotter()
    >>> spotter
    KeywordSpotter(mode='grammar', 20 phrases)
    >>> [(h.primitive, h.phrase) for h in spotter.recognise(audio, sr)]   # 22.05 kHz in, resampled
    [(7, 'grip the solid')]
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
        """The JSGF grammar used in grammar mode (a string).

        Returns
        -------
        str
            Up to two optional fillers, one or more keyword phrases (each optionally
            preceded by fillers), an optional filler at the end.

        Examples
        --------
        >>> from labkit.skills import KeywordSpotter
        >>> print(KeywordSpotter(phrases={7: ("grip the solid",)}, fillers=("now", "i")).grammar())
        #JSGF V1.0;
        grammar labkit;
        public <s> = [<fill>] [<fill>] <kw> ( [<fill>] [<fill>] <kw> )* [<fill>];
        <fill> = now | i;
        <kw> = grip the solid;
        """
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
        """The pocketsphinx Decoder (built on first use).

        Returns
        -------
        pocketsphinx.Decoder
            Configured for 16 kHz audio and this spotter's mode, with the extra
            pronunciations added; the same object on later calls.

        Raises
        ------
        InputError
            If pocketsphinx is not installed, or a word has no pronunciation.
        """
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
        """``[(word, start, end), ...]`` recognised in the audio, times in seconds.

        Parameters
        ----------
        audio : array_like, shape (n,) or (n, channels)
            Samples, as for :func:`to_model_rate`.
        samplerate : float, optional
            Rate of ``audio``, Hz.
        resample : bool, optional
            Resample a rate other than 16 kHz (else it is an error).

        Returns
        -------
        list of (str, float, float)
            Each recognised word with its start and end, seconds from the start of
            the audio (in kws mode one entry per detected phrase).

        Raises
        ------
        InputError
            For audio :func:`to_model_rate` refuses, or pocketsphinx missing.

        Examples
        --------
        >>> from labkit.skills import KeywordSpotter, say_sequence
        >>> audio, sr, _ = say_sequence([7], rate=180, phrase=0, template="now I {}", gap=0.3)
        >>> [w for w, start, end in KeywordSpotter().transcribe(audio, sr)]
        ['now', 'i', 'grip', 'the', 'solid']
        """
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

        Parameters
        ----------
        audio : array_like, shape (n,) or (n, channels)
            Samples, as for :func:`to_model_rate`.
        samplerate : float, optional
            Rate of ``audio``, Hz.
        resample : bool, optional
            Resample a rate other than 16 kHz (else it is an error).

        Returns
        -------
        list of KeywordHit
            The primitive, phrase and ``start``/``end`` (seconds) of every keyword heard.

        Raises
        ------
        InputError
            For audio :func:`to_model_rate` refuses, or pocketsphinx missing.

        Examples
        --------
        The hits' times agree with when espeak-ng said the phrases:

        >>> import numpy as np
        >>> from labkit.skills import KeywordSpotter, say_sequence
        >>> audio, sr, truth = say_sequence([7, 9], rate=180, phrase=0, template="{}", gap=0.3)
        >>> spotter = KeywordSpotter()
        >>> hits = spotter.recognise(audio, sr)
        >>> [(h.primitive, h.phrase) for h in hits]
        [(7, 'grip the solid'), (9, 'place the test tube')]
        >>> all(abs(h.start - k.start) < 0.2 and abs(h.end - k.end) < 0.2 for h, k in zip(hits, truth))
        True
        >>> spotter.recognise(np.zeros(16000, np.int16))   # one second of silence
        []
        """
        words = self.transcribe(audio, samplerate, resample)
        return hits_from_words(words, self.phrases)

    def recognise_file(self, path):
        """:meth:`recognise` on a WAV file.

        Parameters
        ----------
        path : str or os.PathLike
            A WAV file at 8 kHz or more (any format :func:`read_wav` reads).

        Returns
        -------
        list of KeywordHit
            As :meth:`recognise`.

        Raises
        ------
        InputError
            If the file is missing or unreadable, or its audio is refused.

        Examples
        --------
        >>> from scipy.io import wavfile
        >>> from labkit.skills import KeywordSpotter, say_sequence
        >>> audio, sr, _ = say_sequence([7], rate=180, phrase=0, template="{}", gap=0.3)
        >>> wavfile.write("demo.wav", sr, audio)
        >>> [h.phrase for h in KeywordSpotter().recognise_file("demo.wav")]
        ['grip the solid']
        """
        x, sr = read_wav(path)
        return self.recognise(x, sr)

    def sequence(self, audio, samplerate=RATE):
        """The recognised primitive numbers, in order.

        This is the audio channel's recognised sequence that
        :func:`~labkit.skills.match_groups` and :func:`~labkit.skills.fuse` take.

        Parameters
        ----------
        audio : array_like, shape (n,) or (n, channels)
            Samples, as for :func:`to_model_rate`.
        samplerate : float, optional
            Rate of ``audio``, Hz (resampled to 16 kHz).

        Returns
        -------
        list of int
            The primitive of each keyword hit of :meth:`recognise`.

        Raises
        ------
        InputError
            For audio :func:`to_model_rate` refuses, or pocketsphinx missing.

        Examples
        --------
        >>> from labkit.skills import KeywordSpotter, match_groups, say_sequence
        >>> audio, sr, _ = say_sequence([5, 9], rate=180, phrase=0, template="{}", gap=0.3)
        >>> seq = KeywordSpotter().sequence(audio, sr)
        >>> seq, [(m.group, round(m.coverage, 3)) for m in match_groups(seq)]   # task 12 is 1, 5, 9
        ([5, 9], [('task12', 0.667)])
        """
        return [h.primitive for h in self.recognise(audio, samplerate)]


def hits_from_words(words, phrases=None):
    """Keyword hits (with times) from timed words ``[(word, start, end), ...]``.

    Parameters
    ----------
    words : sequence of (str, float, float)
        Recognised words with start and end times, seconds (as from
        :meth:`KeywordSpotter.transcribe`).
    phrases : dict of int to sequence of str, optional
        The phrases to look for (a spotter's own ``phrases``); default: every primitive's
        :func:`~labkit.skills.all_phrases`.

    Returns
    -------
    list of KeywordHit
        :func:`~labkit.skills.extract_keywords` of the words joined by spaces; each hit's
        ``start``/``end`` are those of the first and last word it covers.

    Examples
    --------
    >>> from labkit.skills.speech import hits_from_words
    >>> words = [("now", 0.1, 0.3), ("grip", 0.4, 0.6), ("the", 0.6, 0.7), ("solid", 0.7, 1.1)]
    >>> [(h.primitive, h.start, h.end) for h in hits_from_words(words)]
    [(7, 0.4, 1.1)]
    >>> [h.primitive for h in hits_from_words([("hold", 0, .2), ("the", .2, .3), ("solid", .3, .6)],
    ...                                        phrases={7: ("hold the solid",)})]
    [7]
    """
    text, spans = "", []
    for w, s, e in words:
        if text:
            text += " "
        spans.append((len(text), len(text) + len(w), s, e))
        text += w
    hits = []
    for h in extract_keywords(text, phrases):
        cover = [(s, e) for a, b, s, e in spans if a < h.span[1] and b > h.span[0]]
        hits.append(replace(h, start=round(min(c[0] for c in cover), 3), end=round(max(c[1] for c in cover), 3)))
    return hits


def listen(spotter, seconds=5.0, samplerate=RATE, device=None):
    """Record ``seconds`` from the microphone and spot keywords (needs ``sounddevice``).

    No example runs here: it needs a microphone (record a WAV file and use
    :meth:`KeywordSpotter.recognise_file` to try the same path without one).

    Parameters
    ----------
    spotter : KeywordSpotter
        The spotter that decodes the recording.
    seconds : float, optional
        How long to record.
    samplerate : int, optional
        Recording rate, Hz (16 kHz needs no resampling).
    device : int or str, optional
        ``sounddevice`` input device (default: the system's default input).

    Returns
    -------
    list of KeywordHit
        As :meth:`KeywordSpotter.recognise`, times from the start of the recording.

    Raises
    ------
    HardwareError
        When ``sounddevice`` is not installed or no input device is available
        (record a WAV file and use :meth:`KeywordSpotter.recognise_file` instead).
    """
    try:
        import sounddevice as sd  # lazy: sounddevice (pi extra)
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
