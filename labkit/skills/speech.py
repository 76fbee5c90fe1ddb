"""Offline speech keyword spotting with pocketsphinx ([DesktopArm] §4.2, Fig 9).

The paper streams speech to Baidu's cloud recogniser and extracts action
keywords from the text with regular expressions. labkit stays offline: it
uses pocketsphinx (extra ``speech``; it ships its own US-English acoustic
model and dictionary) and then the same regular-expression step
(:mod:`labkit.skills.keywords`).

Pipeline (:meth:`KeywordSpotter.recognise`)
------------------------------------------
1. **Audio in**: int16 or float samples, mono or multi-channel, at any rate of
   8 kHz or more; converted to mono 16-bit at 16 kHz, the acoustic model's
   rate (:func:`~labkit.skills.audio.to_model_rate`).
2. **Utterances**: an energy voice-activity detector (10 ms frames, threshold
   above the noise floor and below the peak, pauses >= ``min_pause`` split)
   cuts the audio into utterances. Empty or silent audio has none, so it yields
   no keywords (not an error).
3. **Decoding** each utterance, in one of four modes:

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
   ``"free"`` (for instructions spoken freely)
       the paper's pipeline made to work offline: dictation with the bundled
       acoustic model and a trigram of lab instructions
       (:mod:`labkit.skills.langmodel`: the rules' verbs, objects, pronouns and
       fillers, any order), then the instruction rules of
       :mod:`labkit.skills.commands` in place of the fixed phrases, so
       "Okay, take the glass rod. Stir it. Place the test tube back." is 6, 3, 9.
       Stationary noise is taken out first (``denoise``), and the added noise
       floor is -50 dBFS here (a real microphone's; on synthetic speech with
       digital silence the acoustic model hears far better with it than with
       none).

4. **Keywords**: the hypothesis text goes through
   :func:`~labkit.skills.keywords.extract_keywords` (``"free"``:
   :func:`~labkit.skills.commands.command_hits`); each hit gets the start
   and end time (seconds from the start of the audio) of the words it covers,
   from pocketsphinx's word segmentation (10 ms frames).
"""

import math
import os
import tempfile
from contextlib import contextmanager
from dataclasses import replace

import numpy as np

from labkit.errors import HardwareError, InputError
from labkit.skills.audio import RATE, read_wav, suppress_noise, to_model_rate, utterances
from labkit.skills.commands import timed_command_hits
from labkit.skills.keywords import SPOKEN_PHRASES, KeywordHit, extract_keywords
from labkit.skills.langmodel import arpa, instruction_corpus, vocabulary

__all__ = ["RATE", "MODES", "FILLERS", "KeywordSpotter", "to_model_rate", "read_wav", "utterances", "listen",
           "pocketsphinx_available"]

#: the decoding modes of :class:`KeywordSpotter`
MODES = ("grammar", "kws", "lm", "free")
#: words a demonstrator may say around a keyword phrase (grammar mode)
FILLERS = ("now", "i", "then", "next", "and", "first", "finally", "we", "will")
#: pronunciations (CMU ARPAbet) for keyword words missing from the bundled dictionary
EXTRA_PRONUNCIATIONS = {
    "titrate": "T AY T R EY T",
    "titrated": "T AY T R EY T IH D",
    "titrates": "T AY T R EY T S",
    "titration": "T AY T R EY SH AH N",
    "titrating": "T AY T R EY T IH NG",
}
_QUIET_FLOOR_DB = 20 * math.log10(4 / 32768)  # about -78 dBFS: a noise of 4 (int16) rms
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


class KeywordSpotter:
    """Spot primitive keywords in speech (see the module docstring for the pipeline).

    Parameters
    ----------
    mode : {"grammar", "kws", "lm", "free"}
        How each utterance is decoded (the module docstring's step 3).
    phrases : dict primitive -> tuple of str, optional
        Phrases to listen for (default :data:`~labkit.skills.keywords.SPOKEN_PHRASES`);
        the regular-expression step also knows the library's keywords. Not used
        by ``"free"``, whose rules know verbs and objects instead.
    fillers : tuple of str
        Words allowed around phrases in grammar mode.
    kws_threshold : float
        Keyphrase detection threshold in kws mode (smaller: fewer detections).
    pronunciations : dict word -> ARPAbet string, optional
        For words missing from the bundled dictionary.
    min_pause : float
        Pauses of at least this many seconds split the audio into separate
        utterances (voice-activity detection, :func:`utterances`).
    noise_floor_db : float, optional
        Level of the seeded white noise added before decoding, dBFS (it keeps
        digital silence from making log energies infinite); default -50 in
        ``"free"`` mode, -78 in the others.
    denoise : bool, optional
        Take stationary noise out of the recording first (spectral subtraction,
        :func:`~labkit.skills.audio.suppress_noise`); default True in ``"free"``
        mode (at 20 dB SNR it raised keyword recall there from 83 % to 90 %),
        False in the others.

    Raises
    ------
    InputError
        If ``mode`` is not one of the four.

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
                 min_pause=0.35, noise_floor_db=None, denoise=None):
        if mode not in MODES:
            raise InputError(f"mode must be one of {', '.join(map(repr, MODES))}; got {mode!r}")
        self.mode = mode
        self.noise_floor_db = float(noise_floor_db if noise_floor_db is not None
                                    else -50.0 if mode == "free" else _QUIET_FLOOR_DB)
        self.denoise = bool(mode == "free" if denoise is None else denoise)
        self.phrases = {int(k): tuple(" ".join(p.lower().split()) for p in v)
                        for k, v in (SPOKEN_PHRASES if phrases is None else phrases).items()}
        self.fillers = tuple(f.lower() for f in fillers)
        self.kws_threshold = float(kws_threshold)
        self.pronunciations = dict(EXTRA_PRONUNCIATIONS, **(pronunciations or {}))
        self.min_pause = float(min_pause)
        self._decoder = None

    def __repr__(self):
        if self.mode == "free":
            return "KeywordSpotter(mode='free', instruction rules)"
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
        if self.mode == "free":
            return set(vocabulary(self._corpus()))
        ws = {w for ps in self.phrases.values() for p in ps for w in p.split()}
        if self.mode == "grammar":
            ws |= set(self.fillers)
        return ws

    def _corpus(self):
        if getattr(self, "_corpus_cache", None) is None:
            self._corpus_cache = instruction_corpus(4000, seed=0)
        return self._corpus_cache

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
        elif self.mode == "free":
            # a dictionary of the model's words alone: with all 134 000 of the bundled one, loading the
            # trigram takes pocketsphinx about 30 s; with these 90, a few milliseconds
            with _temp_file(_dictionary_lines(ps, self._words()), ".dict") as name:
                d = ps.Decoder(lm=None, dict=name, lw=5.0, **kw)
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
        elif self.mode == "free":
            with _temp_file(arpa(self._corpus(), order=3), ".arpa") as name:
                d.add_lm_file("labkit_free", name)
            d.activate_search("labkit_free")
        self._cmn = d.get_cmn(False)
        self._decoder = d
        return d

    # -- recognition ---------------------------------------------------------
    def _decode(self, x16):
        """``[(word, start_s, end_s), ...]`` for one utterance of int16 16 kHz audio."""
        d = self.decoder()
        # digital silence (exact zeros, as from a synthesiser or a muted mic) makes log energies -inf;
        # a fixed low-level noise floor (noise_floor_db, seeded: same audio, same answer) avoids it
        sigma = 32768.0 * 10 ** (self.noise_floor_db / 20)
        dither = np.random.default_rng(len(x16)).normal(0.0, sigma, len(x16))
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
        audio, samplerate, resample
            As :func:`to_model_rate` takes them.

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
        if self.denoise:
            x = suppress_noise(x)
        out = []
        segs = utterances(x, min_pause=self.min_pause)
        if segs:  # same audio, same answer: restart the front end's noise estimate and the CMN
            self.decoder().reinit_feat()
            self.decoder().set_cmn(self._cmn)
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
        audio, samplerate, resample
            As :func:`to_model_rate` takes them.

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
        if self.mode == "free":
            return timed_command_hits(words)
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
        """The primitive of each keyword hit of :meth:`recognise` (same arguments, same errors), in order.

        The audio channel's recognised sequence that :func:`~labkit.skills.match_groups` and
        :func:`~labkit.skills.fuse` take.

        Examples
        --------
        >>> from labkit.skills import KeywordSpotter, match_groups, say_sequence
        >>> audio, sr, _ = say_sequence([5, 9], rate=180, phrase=0, template="{}", gap=0.3)
        >>> seq = KeywordSpotter().sequence(audio, sr)
        >>> seq, [(m.group, round(m.coverage, 3)) for m in match_groups(seq)]   # task 12 is 1, 5, 9
        ([5, 9], [('task12', 0.667)])
        """
        return [h.primitive for h in self.recognise(audio, samplerate)]


@contextmanager
def _temp_file(text, suffix):
    """The name of a temporary file holding ``text``, removed on exit."""
    with tempfile.NamedTemporaryFile("w", suffix=suffix, delete=False, encoding="utf-8") as fh:
        fh.write(text)
    try:
        yield fh.name
    finally:
        os.unlink(fh.name)


def _dictionary_lines(ps, words):
    """The bundled dictionary's entries (alternative pronunciations too) of ``words``, as its text."""
    words = set(words)
    with open(ps.Config()["dict"], encoding="utf-8") as fh:
        return "".join(line for line in fh if line.split(" ", 1)[0].split("(", 1)[0] in words)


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
