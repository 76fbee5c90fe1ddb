"""Offline speech keyword spotting with pocketsphinx ([DesktopArm] §4.2, Fig 9).

The paper sends speech to Baidu's cloud recogniser and pulls action keywords
out of the text with regular expressions; labkit stays offline with
pocketsphinx (extra ``speech``: its bundled US-English acoustic model and
dictionary). :meth:`KeywordSpotter.recognise` converts the audio to 16 kHz
mono (:func:`~labkit.skills.audio.to_model_rate`), cuts it into utterances
at pauses (:func:`~labkit.skills.audio.utterances`), decodes each and reads
the keywords, timed by pocketsphinx's word segmentation. The modes:

``"grammar"`` (default; scripted phrases)
    a JSGF grammar of the keyword phrases with optional fillers: the closed
    vocabulary of command-and-control, >= 95 % on the list's own phrases.
``"kws"``
    pocketsphinx keyphrase spotting (``kws_threshold``); ~10 % on espeak-ng.
``"lm"``
    dictation with the bundled news-text model, then the phrases' regular
    expressions: the paper's pipeline, almost no keyword right.
``"free"`` (instructions spoken freely)
    dictation with a trigram of lab instructions
    (:mod:`labkit.skills.langmodel`), then the instruction rules of
    :mod:`labkit.skills.commands` ("Okay, take the glass rod. Stir it. Place
    the test tube back." is 6, 3, 9); stationary noise is taken out first
    (the Ephraim-Malah log-spectral amplitude estimator,
    :func:`~labkit.skills.audio.log_mmse`), the dither floor is -50 dBFS (a
    real microphone's, which the acoustic model hears far better than
    digital silence), and each recording is
    decoded through four frequency warps (vocal tract length normalisation,
    :data:`FREE_WARPS`), the most likely transcript kept: four times the
    decoding time, for voices unlike the model's; each frame is scored with
    eight Gaussians of each codebook, not pocketsphinx's four
    (:data:`FREE_TOPN`: a closer likelihood in noise); its dictionary holds the
    British (RP) variants of each word beside the US pronunciations
    (:mod:`labkit.skills.pronounce`: "stir" said /stɜː/ is not heard as
    "so"). ``open_vocabulary=True``
    adds general English's frequent words to the trigram, so off-task remarks
    ("Wait a moment, please.") are heard as themselves rather than as commands:
    better on clean speech with unscripted words, worse at 20 dB (see
    :class:`KeywordSpotter`).
"""

import functools
import math
import os
import tempfile
from contextlib import contextmanager
from dataclasses import replace

import numpy as np

from labkit.errors import HardwareError, InputError
from labkit.skills.audio import RATE, log_mmse, read_wav, suppress_noise, to_model_rate, utterances
from labkit.skills.commands import timed_command_hits
from labkit.skills.keywords import SPOKEN_PHRASES, KeywordHit, extract_keywords
from labkit.skills.langmodel import BACKGROUND_MASS, arpa, background_words, instruction_corpus, vocabulary
from labkit.skills.pronounce import EXTRA_PRONUNCIATIONS, dictionary_text, rp_variants

__all__ = ["RATE", "MODES", "FILLERS", "FREE_WARPS", "DENOISERS", "KeywordSpotter", "to_model_rate", "read_wav",
           "utterances", "listen", "pocketsphinx_available"]

#: the decoding modes of :class:`KeywordSpotter`
MODES = ("grammar", "kws", "lm", "free")
#: words a demonstrator may say around a keyword phrase (grammar mode)
FILLERS = ("now", "i", "then", "next", "and", "first", "finally", "we", "will")
#: free mode's frequency warps: each recording is decoded with each, the most likely transcript kept
FREE_WARPS = (0.8, 0.85, 0.9, 1.0)
#: the noise removers ``denoise`` names (True: the first)
DENOISERS = {"log-mmse": log_mmse, "subtract": suppress_noise}
#: Gaussians of each codebook free mode scores a frame with (pocketsphinx's -topn; its default is 4)
FREE_TOPN = 8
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
    """Spot primitive keywords in speech (the module docstring's modes and pipeline).

    Parameters
    ----------
    mode : {"grammar", "kws", "lm", "free"}
        How each utterance is decoded.
    phrases : dict primitive -> tuple of str, optional
        Phrases to listen for (default :data:`~labkit.skills.keywords.SPOKEN_PHRASES`); not used by
        ``"free"``, whose rules know verbs and objects instead.
    fillers : tuple of str
        Words allowed around phrases in grammar mode.
    kws_threshold : float
        Keyphrase detection threshold in kws mode (smaller: fewer detections).
    pronunciations : dict word -> ARPAbet string, optional
        For words missing from the bundled dictionary; for a word it has, an alternative beside its own.
    min_pause : float
        Pauses of at least this many seconds split utterances.
    noise_floor_db : float, optional
        Seeded white dither added before decoding, dBFS; default -50 in ``"free"``, -78 otherwise.
    denoise : bool or {"log-mmse", "subtract"}, optional
        Take stationary noise out first: ``"log-mmse"`` (True) the Ephraim-Malah log-spectral amplitude
        estimator (:func:`~labkit.skills.audio.log_mmse`), ``"subtract"`` spectral subtraction
        (:func:`~labkit.skills.audio.suppress_noise`); default ``"log-mmse"`` in ``"free"``, none otherwise
        (tuning set at 20 dB SNR: keyword recall 89.6 % with subtraction, 92.2 % with log-MMSE; exact
        sequences 77 and 81 %).
    warps : tuple of float, optional
        Frequency warp factors (vocal tract length normalisation): each recording is decoded with each
        and the most likely transcript kept, so a voice unlike the acoustic model's is heard through
        the warp that fits it best; default :data:`FREE_WARPS` in ``"free"``, ``(1.0,)`` (none) otherwise.
    open_vocabulary : bool
        Free mode only: the trigram keeps :data:`~labkit.skills.langmodel.BACKGROUND_MASS` (0.1) of its
        unigram mass for general English's 2000 most frequent words
        (:func:`~labkit.skills.langmodel.background_words`), so a word no lab phrase has ("could you",
        "alright") can be heard as itself instead of as the nearest keyword. A trade: on the held-out
        sentences (3.3 % of their words outside the instruction model) clean speech gains (keyword recall
        94.3 -> 95.4 %, exact sequences 75 -> 84 %) and 20 dB noise loses recall (91.4 -> 89.1 %; exact
        73 % both), the noise left after denoising heard as short words; the tuning set (0.4 % outside)
        loses both (clean 96.2 -> 94.5 % / 90 -> 85 %, 20 dB 93.9 -> 93.6 % / 85 -> 83 %). Off by default.
    rp_pronunciations : bool, optional
        Free mode only (its default there): the dictionary also holds each word's British (Received
        Pronunciation) variants, non-rhotic and with BATH's /ɑː/ (:func:`~labkit.skills.pronounce.rp_variants`),
        so "stir" said /stɜː/ is not heard as "so". Keyword recall / exact sequences, tuning set: clean
        94.2 -> 96.2 % / 85 -> 90 %, 20 dB 92.5 -> 93.9 % / 82 -> 85 %; held-out set: clean 92.8 -> 94.3 % /
        71 -> 75 %, 20 dB 89.1 -> 91.4 % / 71 -> 73 %.

    Raises
    ------
    InputError
        If ``mode`` is not one of the four, ``denoise`` not a bool or a name of :data:`DENOISERS`, or a
        warp is outside [0.5, 1.5].

    Examples
    --------
    Needs pocketsphinx (extra ``speech``); the speech comes from espeak-ng:

    >>> from labkit.skills import KeywordSpotter, say_sequence
    >>> audio, sr, truth = say_sequence([7], rate=180, phrase=0, template="now I {}", gap=0.3)
    >>> spotter = KeywordSpotter()
    >>> spotter
    KeywordSpotter(mode='grammar', 20 phrases)
    >>> [(h.primitive, h.phrase) for h in spotter.recognise(audio, sr)]   # 22.05 kHz in, resampled
    [(7, 'grip the solid')]
    """

    def __init__(self, mode="grammar", phrases=None, fillers=FILLERS, kws_threshold=1e-40, pronunciations=None,
                 min_pause=0.35, noise_floor_db=None, denoise=None, warps=None, open_vocabulary=False,
                 rp_pronunciations=None):
        if mode not in MODES:
            raise InputError(f"mode must be one of {', '.join(map(repr, MODES))}; got {mode!r}")
        self.mode = mode
        self.noise_floor_db = float(noise_floor_db if noise_floor_db is not None
                                    else -50.0 if mode == "free" else _QUIET_FLOOR_DB)
        if denoise is None:
            denoise = mode == "free"
        if denoise is True:
            denoise = "log-mmse"
        if denoise is not False and denoise not in DENOISERS:
            raise InputError(f"denoise must be True, False or one of {', '.join(map(repr, DENOISERS))}; "
                             f"got {denoise!r}")
        self.denoise = denoise
        self.phrases = {int(k): tuple(" ".join(p.lower().split()) for p in v)
                        for k, v in (SPOKEN_PHRASES if phrases is None else phrases).items()}
        self.fillers = tuple(f.lower() for f in fillers)
        self.kws_threshold = float(kws_threshold)
        self.pronunciations = dict(EXTRA_PRONUNCIATIONS, **(pronunciations or {}))
        self.min_pause = float(min_pause)
        self.warps = tuple(float(w) for w in (warps if warps is not None else FREE_WARPS if mode == "free" else (1.0,)))
        if not self.warps or not all(0.5 <= w <= 1.5 for w in self.warps):
            raise InputError(f"warps must be one or more frequency warp factors in [0.5, 1.5]; got {warps!r}")
        if open_vocabulary not in (True, False) or (open_vocabulary and mode != "free"):
            raise InputError(f"open_vocabulary must be True or False, and True only in free mode; got "
                             f"{open_vocabulary!r} in mode {mode!r}")
        self.open_vocabulary = bool(open_vocabulary)
        if rp_pronunciations is None:
            rp_pronunciations = mode == "free"
        if rp_pronunciations not in (True, False) or (rp_pronunciations and mode != "free"):
            raise InputError(f"rp_pronunciations must be True or False, and True only in free mode; got "
                             f"{rp_pronunciations!r} in mode {mode!r}")
        self.rp_pronunciations = bool(rp_pronunciations)
        self._decoders = {}

    def __repr__(self):
        if self.mode == "free":
            return f"KeywordSpotter(mode='free', instruction rules{', open vocabulary' if self.open_vocabulary else ''})"
        return f"KeywordSpotter(mode={self.mode!r}, {sum(map(len, self.phrases.values()))} phrases)"

    # -- decoder -----------------------------------------------------------
    def grammar(self):
        """The JSGF grammar of grammar mode: up to two optional fillers, then keyword phrases (each after
        optional fillers), an optional filler at the end.

        Returns
        -------
        str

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
            return set(_free_lm(self.open_vocabulary)[0])
        ws = {w for ps in self.phrases.values() for p in ps for w in p.split()}
        if self.mode == "grammar":
            ws |= set(self.fillers)
        return ws

    def decoder(self, warp=None):
        """The pocketsphinx Decoder for 16 kHz audio in this mode and frequency ``warp`` (default the first of
        ``warps``), built on first use, then the same one.

        InputError if pocketsphinx is missing or a word has no pronunciation.
        """
        warp = self.warps[0] if warp is None else float(warp)
        if warp in self._decoders:
            return self._decoders[warp]
        ps = _require_pocketsphinx()
        kw = {"samprate": RATE, "loglevel": "FATAL"}
        if warp != 1.0:
            kw["warp_params"] = f"{warp:g}"   # warp_type inverse_linear, pocketsphinx's default
        if self.mode == "lm":
            d = ps.Decoder(**kw)
        elif self.mode == "free":
            # a dictionary of the model's words alone: with all 134 000 of the bundled one, loading the
            # trigram takes pocketsphinx about 30 s; with these 102 (2041 with open_vocabulary), under 0.5 s
            # topn: more of each codebook's Gaussians per frame, a closer likelihood where noise blurs
            # the frame (tuning set at 20 dB SNR, topn 4 -> 8: recall 88.1 -> 89.6 %, exact 75 -> 77 % after
            # spectral subtraction; 89.0 -> 92.2 %, 75 -> 81 % after log-MMSE; clean 94.2 -> 94.5 %)
            # RP variants of the instruction words only: of all 2041 words (open_vocabulary) they made
            # "could you tell me what time it is" a command ("lift")
            vary = _free_lm(False)[0] if self.rp_pronunciations else ()
            text = dictionary_text(ps.Config()["dict"], self._words(), vary)
            with _temp_file(text, ".dict") as name:
                d = ps.Decoder(lm=None, dict=name, lw=5.0, topn=FREE_TOPN, **kw)
        else:
            d = ps.Decoder(lm=None, **kw)
        missing = []
        for w in sorted(self._words()):
            if w in self.pronunciations:
                # the RP variants the dictionary's own words get (dictionary_text)
                pron = self.pronunciations[w]
                _add_pronunciations(d, w, [pron] + (rp_variants(w, pron) if self.rp_pronunciations else []))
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
            with _temp_file(_free_lm(self.open_vocabulary)[1], ".arpa") as name:
                d.add_lm_file("labkit_free", name)
            d.activate_search("labkit_free")
        self._cmn = d.get_cmn(False)
        self._decoders[warp] = d
        return d

    # -- recognition ---------------------------------------------------------
    def _decode(self, x16, d):
        """``([(word, start_s, end_s), ...], log score)`` for one utterance of int16 16 kHz audio (score None
        when nothing was heard)."""
        # digital silence (exact zeros, as from a synthesiser or a muted mic) makes log energies -inf;
        # a fixed low-level noise floor (noise_floor_db, seeded: same audio, same answer) avoids it
        sigma = 32768.0 * 10 ** (self.noise_floor_db / 20)
        dither = np.random.default_rng(len(x16)).normal(0.0, sigma, len(x16))
        x16 = np.clip(x16.astype(float) + dither, -32768, 32767).astype(np.int16)
        d.start_utt()
        d.process_raw(x16.tobytes(), no_search=False, full_utt=True)
        d.end_utt()
        if d.hyp() is None:
            return [], None
        words = []
        for s in d.seg() or []:
            w = s.word
            if w.startswith("<") or w.startswith("[") or w.startswith("+"):
                continue
            w = w.split("(")[0]
            words.append((w, s.start_frame * _FRAME_S, (s.end_frame + 1) * _FRAME_S))
        return words, d.hyp().best_score

    def transcribe(self, audio, samplerate=RATE, resample=True):
        """``[(word, start_s, end_s), ...]`` recognised in the audio (``audio``, ``samplerate``, ``resample`` and
        errors as :func:`to_model_rate`); in kws mode one entry per detected phrase.

        Parameters
        ----------
        audio, samplerate, resample
            As :func:`to_model_rate`.

        Returns
        -------
        list of (str, float, float)

        Examples
        --------
        >>> from labkit.skills import KeywordSpotter, say_sequence
        >>> audio, sr, _ = say_sequence([7], rate=180, phrase=0, template="now I {}", gap=0.3)
        >>> [w for w, start, end in KeywordSpotter().transcribe(audio, sr)]
        ['now', 'i', 'grip', 'the', 'solid']
        """
        x = to_model_rate(audio, samplerate, resample)
        if self.denoise:
            x = DENOISERS[self.denoise](x)
        segs = utterances(x, min_pause=self.min_pause)
        best, best_score = [], (-1, -math.inf)   # (utterances heard, their summed log score)
        for warp in self.warps if segs else ():
            d = self.decoder(warp)
            d.reinit_feat()  # same audio, same answer: restart the front end's noise estimate and the CMN
            d.set_cmn(self._cmn)
            out, score = [], (0, 0.0)
            for a, b in segs:
                words, sc = self._decode(x[a:b], d)
                score = score if sc is None else (score[0] + 1, score[1] + sc)
                out += [(w.strip() if self.mode == "kws" else w, a / RATE + s, a / RATE + e) for w, s, e in words]
            if score > best_score:
                best, best_score = out, score
        return best

    def recognise(self, audio, samplerate=RATE, resample=True):
        """The :class:`KeywordHit` of every keyword heard, in order, ``start``/``end`` in seconds; ``[]`` for
        empty or silent audio.

        Parameters
        ----------
        audio, samplerate, resample
            As :func:`to_model_rate` (and its errors).

        Returns
        -------
        list of KeywordHit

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
        """:meth:`recognise` on a WAV file at 8 kHz or more (any format :func:`read_wav` reads).

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        list of KeywordHit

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


@functools.lru_cache(maxsize=2)
def _free_lm(open_vocabulary=False):
    """``(vocabulary, ARPA text)`` of free mode's instruction trigram, with general English's frequent words
    (``open_vocabulary``) or without (built once each: 1 s)."""
    corpus = instruction_corpus(4000, seed=0)
    if not open_vocabulary:
        return tuple(vocabulary(corpus)), arpa(corpus, order=3)
    background = background_words()
    words = sorted(set(vocabulary(corpus)) | {w for w, _ in background})
    return tuple(words), arpa(corpus, order=3, background=background, background_mass=BACKGROUND_MASS)


def _add_pronunciations(d, word, prons):
    """Add ``prons`` (ARPAbet strings) to decoder ``d``'s dictionary for ``word``: the first as ``word`` itself when
    the dictionary lacks it, each other (and every one for a word it has) as the next free ``word(k)``; one it
    already holds is skipped."""
    name = lambda k: word if k == 1 else f"{word}({k})"  # noqa: E731
    have = []
    while (p := d.lookup_word(name(len(have) + 1))) is not None:
        have.append(p)
    for p in prons:
        p = " ".join(p.split())
        if p not in have:
            d.add_word(name(len(have) + 1), p, False)
            have.append(p)


@contextmanager
def _temp_file(text, suffix):
    """The name of a temporary file holding ``text``, removed on exit."""
    with tempfile.NamedTemporaryFile("w", suffix=suffix, delete=False, encoding="utf-8") as fh:
        fh.write(text)
    try:
        yield fh.name
    finally:
        os.unlink(fh.name)


def hits_from_words(words, phrases=None):
    """:func:`~labkit.skills.extract_keywords` of timed words ``[(word, start_s, end_s), ...]``, each hit timed
    by the first and last word it covers; ``phrases`` as a spotter's (default every primitive's
    :func:`~labkit.skills.all_phrases`).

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
    """:meth:`KeywordSpotter.recognise` on ``seconds`` recorded from the microphone (``sounddevice``'s
    ``device``, default input), times from the start of the recording. No example runs: it needs a
    microphone (:meth:`KeywordSpotter.recognise_file` takes the same path from a WAV file).

    Parameters
    ----------
    spotter : KeywordSpotter
    seconds : float, optional
    samplerate : int, optional
        Recording rate, Hz (16 kHz needs no resampling).
    device : int or str, optional

    Returns
    -------
    list of KeywordHit

    Raises
    ------
    HardwareError
        Without ``sounddevice`` or an input device.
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
