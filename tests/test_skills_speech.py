"""Seed 000 §4.2 offline: pocketsphinx keyword spotting on espeak-ng speech, timestamps,
resampling, silence.

Skips (with the reason) only when espeak-ng or pocketsphinx is missing and this is not CI; under
CI (env CI=true) a missing one fails: tools/system-deps.sh and the ``speech`` extra install them.
"""

import os

import numpy as np
import pytest

from labkit.errors import HardwareError, InputError
from labkit.skills.speech import KeywordSpotter, listen, pocketsphinx_available, read_wav, to_model_rate, utterances
from labkit.skills.tts import espeak_available, say_sequence, synthesise

CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _need(*what):
    missing = [name for name, ok in (("espeak-ng", espeak_available), ("pocketsphinx", pocketsphinx_available))
               if name in what and not ok()]
    if missing:
        msg = (f"{' and '.join(missing)} not installed (tools/system-deps.sh; "
               "pip install 'labkit-robotics[speech]')")
        if CI:
            pytest.fail("CI=true but " + msg)
        pytest.skip(msg)


@pytest.fixture(scope="module")
def spotter():
    _need("pocketsphinx")
    return KeywordSpotter()


def test_keywords_with_timestamps_two_voices(spotter):
    _need("espeak-ng")
    seq = [1, 4, 2, 9]
    for voice, rate, snr in (("en-us", 150, None), ("en-us+klatt", 180, 20)):
        audio, sr, truth = say_sequence(seq, voice, rate, snr_db=snr, seed=3, phrase=0)
        assert sr == 22050  # espeak-ng's rate: the spotter resamples to 16 kHz
        hits = spotter.recognise(audio, sr)
        assert [h.primitive for h in hits] == seq, (voice, [h.text for h in hits])
        for h, k in zip(hits, truth):  # each keyword inside its sentence (+-0.2 s)
            assert k.start - 0.2 <= h.start < h.end <= k.end + 0.2, (h, k)


def test_same_audio_same_answer(spotter):
    _need("espeak-ng")
    audio, sr, _ = say_sequence([3, 7], "en-us", 150, seed=1)
    assert spotter.recognise(audio, sr) == spotter.recognise(audio, sr)


def test_wav_file_and_resampled_rates(spotter, tmp_path):
    _need("espeak-ng")
    from scipy.io import wavfile
    from scipy.signal import resample_poly
    x, sr = synthesise("now I stir the solution", "en-us", 150)
    x = np.concatenate([np.zeros(4000, np.int16), x, np.zeros(4000, np.int16)])
    wavfile.write(tmp_path / "a.wav", sr, x)
    assert [h.primitive for h in spotter.recognise_file(tmp_path / "a.wav")] == [3]
    x48 = resample_poly(x.astype(float), 320, 147).astype(np.int16)  # 22050 -> 48000 Hz
    stereo = np.stack([x48, x48], 1)
    assert spotter.sequence(stereo, 48000) == [3]
    with pytest.raises(InputError, match="16000 Hz"):
        spotter.recognise(x, sr, resample=False)
    with pytest.raises(InputError, match="below 8 kHz"):
        spotter.recognise(x[::4], 5512)


def test_silence_and_empty_audio_give_no_keywords(spotter):
    assert spotter.recognise(np.zeros(0, np.int16), 16000) == []
    assert spotter.recognise(np.zeros(32000, np.int16), 16000) == []
    rng = np.random.default_rng(0)
    hiss = (rng.normal(0, 20, 48000)).astype(np.int16)  # -64 dBFS
    assert spotter.recognise(hiss, 16000) == []
    assert spotter.recognise(np.zeros(10, np.float32), 44100) == []


def test_conversion_and_vad():
    y = to_model_rate(np.array([0.0, 0.5, -1.0]), 16000)
    assert y.dtype == np.int16 and y.tolist() == [0, 16384, -32767]
    assert len(to_model_rate(np.zeros(22050, np.int16), 22050)) == 16000
    with pytest.raises(InputError, match="NaN"):
        to_model_rate(np.array([np.nan]), 16000)
    with pytest.raises(InputError, match="shape"):
        to_model_rate(np.zeros((2, 2, 2)), 16000)
    tone = np.zeros(32000, np.int16)
    tone[8000:16000] = (8000 * np.sin(np.arange(8000) * 0.3)).astype(np.int16)
    (a, b), = utterances(tone)
    assert abs(a - 8000) < 2000 and abs(b - 16000) < 2000
    with pytest.raises(InputError, match="mode"):
        KeywordSpotter(mode="cloud")


def test_unknown_word_needs_a_pronunciation():
    _need("pocketsphinx")
    with pytest.raises(InputError, match="pronunciation"):
        KeywordSpotter(phrases={3: ("zorbify the mixture",)}).decoder()
    ok = KeywordSpotter(phrases={3: ("zorbify",)}, pronunciations={"zorbify": "Z AO R B IH F AY"})
    assert ok.decoder() is not None
    # a word the dictionary has: the given pronunciation joins its own, in free mode with its RP variants after
    d = KeywordSpotter(mode="free", pronunciations={"grip": "G R IY P", "stir": "S T ER"}).decoder(1.0)
    assert (d.lookup_word("grip"), d.lookup_word("grip(2)")) == ("G R IH P", "G R IY P")
    assert (d.lookup_word("stir"), d.lookup_word("stir(2)"), d.lookup_word("stir(3)")) == ("S T ER", "S T AH", None)
    assert d.lookup_word("stirrer(2)") == "S T AH AH"      # a word labkit adds gets its variants too


def test_read_wav_errors(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_wav(tmp_path / "none.wav")
    (tmp_path / "x.wav").write_bytes(b"not a wav")
    with pytest.raises(InputError, match="WAV"):
        read_wav(tmp_path / "x.wav")


def test_microphone_without_device_is_a_clear_error(spotter, monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "sounddevice", None)  # import fails as if not installed
    with pytest.raises(HardwareError, match="sounddevice"):
        listen(spotter, 1.0)


def test_a_spotter_with_its_own_phrases_reports_them():
    """The decoder listens for the spotter's phrases, and the hits come from the same phrases (they once
    came from the default ones, so a custom phrase was decoded and then dropped)."""
    from labkit.skills.speech import KeywordSpotter, hits_from_words
    spot = KeywordSpotter(phrases={7: ("hold the solid",)})
    words = [("now", 0.0, 0.2), ("hold", 0.3, 0.5), ("the", 0.5, 0.6), ("solid", 0.6, 0.9)]
    assert [h.primitive for h in hits_from_words(words, spot.phrases)] == [7]
    assert hits_from_words(words) == []          # not one of the default phrases


def test_bad_primitive_numbers_are_input_errors():
    import pytest as _pytest
    from labkit.errors import InputError
    from labkit.skills import all_phrases, check_sequence
    for bad in (["x"], [None], [float("nan")], [11], [True]):
        with _pytest.raises(InputError, match=r"task\[0\] = .* is not a primitive number \(1 to 10\)"):
            check_sequence(bad, "task")
    with _pytest.raises(InputError, match="primitive_number = 11 is not a primitive number"):
        all_phrases(11)


# -- free instructions: transcribe, then the instruction rules (mode="free") -------------------------------------

def test_the_rules_read_every_shipped_free_sentence_exactly():
    """The 48 shipped instructions (fillers, pronouns, "then", "finally", "back", "let me") against the
    sequences written beside them by hand."""
    from labkit.skills import command_sequence, load_free_sentences
    sentences = load_free_sentences()
    assert len(sentences) >= 40
    wrong = [(seq, text, command_sequence(text)) for seq, text in sentences if tuple(command_sequence(text)) != seq]
    assert wrong == []


def test_the_held_out_sentences_are_new_and_well_formed():
    """The held-out set (never tuned on) is a second file of at least 40 instructions (issue 26's set size), none
    of them one of the tuning set's; its sequences are checked by read_free_sentences like the tuning set's."""
    from labkit.skills import load_free_sentences
    tuning, held = load_free_sentences(), load_free_sentences(held_out=True)
    assert len(held) >= 40
    norm = lambda text: " ".join(text.lower().replace(",", " ").replace(".", " ").split())  # noqa: E731
    assert not {norm(t) for _, t in held} & {norm(t) for _, t in tuning}
    assert all(seq and all(1 <= n <= 10 for n in seq) for seq, _ in held)


def test_the_rules_resolve_pronouns_to_the_object_in_hand():
    from labkit.skills import command_sequence
    assert command_sequence("Grip the solid, drop it in, and put it back.") == [7, 8, 9]   # solid in: tube in hand
    assert command_sequence("Take the glass rod, stir, then put it down.") == [6, 3]     # placing the rod: nothing
    assert command_sequence("Take the test tube and hold it up high.") == [1, 10]
    assert command_sequence("Hold the test tube.") == []                                  # names no primitive
    assert command_sequence("put it back", held="solid") == [8]
    assert command_sequence("Okay, um, let me see. Then, finally, and so on.") == []
    assert command_sequence("TAKE THE TEST-TUBE; shake it!") == [1, 2]


def test_the_rules_read_every_scripted_phrase_as_its_primitive():
    from labkit.skills import SPOKEN_PHRASES, command_sequence
    for n, phrases in SPOKEN_PHRASES.items():
        for p in phrases:
            assert command_sequence(p) == [n], p
            assert command_sequence(f"now I {p}, then finally") == [n], p


def test_the_rules_reject_bad_input():
    from labkit.skills import command_sequence
    from labkit.skills.commands import primitive_for, read_free_sentences
    with pytest.raises(InputError, match="text must be a str; got int"):
        command_sequence(5)
    with pytest.raises(InputError, match="held must be one of"):
        command_sequence("put it back", held="cup")
    with pytest.raises(InputError, match="verb must be one of"):
        primitive_for("juggle", "tube")
    with pytest.raises(InputError, match="line 2: primitives are numbered 1 to 10; got '1 12'"):
        read_free_sentences(["# c", "1 12 | take the tube"])
    with pytest.raises(InputError, match="line 1: 'x' are not primitive numbers"):
        read_free_sentences(["x | take the tube"])


def _arpa_model(text):
    """{order: {ngram: (log10 p, log10 backoff)}} parsed from ARPA text."""
    model, k = {}, None
    for line in text.splitlines():
        if line.startswith("\\") and line.endswith("-grams:"):
            k = int(line[1])
            model[k] = {}
        elif k and line.strip() and not line.startswith("\\"):
            f = line.split()
            bo = float(f[k + 1]) if len(f) > k + 1 else 0.0
            model[k][tuple(f[1:k + 1])] = (float(f[0]), bo)
    return model


@pytest.mark.parametrize("open_vocabulary", [False, True], ids=["closed", "with background words"])
def test_the_instruction_language_model_is_a_normalised_backoff_trigram(open_vocabulary):
    """For every history the model holds, P(w | h) summed over the vocabulary (with back-off) is 1; with background
    words, those hold their share of the unigram mass, in proportion to their general-English probabilities."""
    from labkit.skills.langmodel import arpa, background_words, instruction_corpus, vocabulary
    corpus = instruction_corpus(300, seed=2)
    assert corpus == instruction_corpus(300, seed=2) and corpus != instruction_corpus(300, seed=3)
    bg = background_words(400) if open_vocabulary else None
    m = _arpa_model(arpa(corpus, order=3, discount=0.5, background=bg, background_mass=0.1))
    vocab = [g[0] for g in m[1] if g != ("<s>",)]
    if open_vocabulary:
        own = set(vocabulary(corpus))
        new = [(w, lp) for w, lp in bg if w not in own]
        z = sum(10 ** lp for _, lp in bg)
        assert len(vocab) == len(own | {w for w, _ in bg}) + 1          # and </s>
        for w, lp in new[:50]:                                             # 0.1 of the mass, by frequency
            assert abs(10 ** m[1][(w,)][0] - 0.1 * 10 ** lp / z) < 2e-4 * 10 ** m[1][(w,)][0], w
        assert abs(sum(10 ** m[1][(w,)][0] for w, _ in new) - 0.1 * sum(10 ** lp for _, lp in new) / z) < 1e-3

    def p(h, w):
        g = (*h, w)
        if g in m[len(g)]:
            return 10 ** m[len(g)][g][0]
        return 10 ** m[len(h)].get(h, (0, 0.0))[1] * p(h[1:], w)

    for h in [h for h in list(m[1]) + list(m[2]) if h[-1] != "</s>"][:60]:
        assert abs(sum(p(h, w) for w in vocab) - 1.0) < 1e-3, h
    with pytest.raises(InputError, match="order must be 1 to 5"):
        arpa(corpus, order=7)
    with pytest.raises(InputError, match="no words"):
        arpa([[]])
    with pytest.raises(InputError, match="background_mass"):
        arpa(corpus, background=[("could", -2.8)], background_mass=1.0)


def test_the_language_model_can_say_every_word_the_rules_read():
    """The recogniser can only output words of its language model: every object noun, pronoun and filler the
    instruction rules know, and a form of every action, is in the corpus's vocabulary."""
    from labkit.skills.commands import FILLER_WORDS, OBJECTS, PRONOUNS, VERBS
    from labkit.skills.langmodel import instruction_corpus, vocabulary
    vocab = set(vocabulary(instruction_corpus()))
    rule_words = {w for term in (*OBJECTS, *PRONOUNS, *FILLER_WORDS) for w in term.split("_")}
    assert rule_words - vocab == set()
    actions = {a for form, a in VERBS.items() if set(form.split("_")) <= vocab}
    assert actions == set(VERBS.values())
    with pytest.raises(InputError, match="synonyms in"):
        instruction_corpus(synonyms=1.5)


def test_free_mode_decodes_free_sentences_end_to_end():
    """A few shipped instructions, two espeak-ng voices, one at 20 dB SNR: the transcript read by the
    rules gives the sequence, with each keyword timed inside the recording."""
    _need("espeak-ng", "pocketsphinx")
    from labkit.skills import load_free_sentences
    from labkit.skills.tts import add_noise
    sentences = load_free_sentences()
    spot = KeywordSpotter(mode="free")
    assert repr(spot) == "KeywordSpotter(mode='free', instruction rules)"
    found = total = exact = 0
    for i, (voice, rate, snr) in zip((0, 1, 4, 15), (("en-us", 130, None), ("en-us+klatt", 190, 20),
                                                     ("en-us+klatt", 150, None), ("en-us", 170, 20))):
        seq, text = sentences[i]
        x, sr = synthesise(text, voice, rate)
        x = add_noise(np.concatenate([np.zeros(sr // 2, np.int16), x]), snr, seed=i)
        hits = spot.recognise(x, sr)
        got = [h.primitive for h in hits]
        from labkit.skills.matching import lcs_length
        found, total, exact = found + lcs_length(seq, got), total + len(seq), exact + (tuple(got) == seq)
        assert all(0.4 < h.start < h.end <= len(x) / sr for h in hits), hits
        assert [h.start for h in hits] == sorted(h.start for h in hits)
    assert found / total >= 0.9 and exact >= 3, (found, total, exact)
    with pytest.raises(InputError, match="'grammar', 'kws', 'lm', 'free'"):
        KeywordSpotter(mode="cloud")


def test_the_shipped_background_words_are_the_bundled_model_s_most_probable():
    """tools/extract_background_words.py --check: the shipped list is what the installed pocketsphinx model gives."""
    _need("pocketsphinx")
    import subprocess
    import sys
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    run = subprocess.run([sys.executable, os.path.join(root, "tools", "extract_background_words.py"), "--check"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    from labkit.skills.langmodel import background_words
    words = background_words()
    assert len(words) == 2000 and [lp for _, lp in words] == sorted((lp for _, lp in words), reverse=True)


def test_an_open_vocabulary_hears_chatter_as_chatter():
    """Off-task speech holds words no lab phrase has: the closed instruction model must hear other words, some of
    them keywords (measured: 'what time it is' as 'lift it', 'done for today' as 'clean it and put them', 'a
    moment' as 'rinse'); with general English's frequent words beside it, the same recordings name no primitive,
    and an instruction with an unscripted opener is still read."""
    _need("espeak-ng", "pocketsphinx")
    closed, open_vocab = KeywordSpotter(mode="free"), KeywordSpotter(mode="free", open_vocabulary=True)
    assert repr(open_vocab) == "KeywordSpotter(mode='free', instruction rules, open vocabulary)"
    spurious = 0
    for text in ("Could you tell me what time it is?", "Alright, I think we are done for today.",
                 "Wait a moment, please."):
        x, sr = synthesise(text, "en-us", 160)
        assert open_vocab.sequence(x, sr) == [], text
        spurious += len(closed.sequence(x, sr))
    assert spurious >= 2, "the closed model heard no keyword in the chatter: the open vocabulary buys nothing here"
    x, sr = synthesise("Could you grab the glass rod and stir the mixture with it?", "en-us", 160)
    assert open_vocab.sequence(x, sr) == [6, 3]
    with pytest.raises(InputError, match="only in free mode"):
        KeywordSpotter(open_vocabulary=True)


def test_free_mode_keeps_the_transcript_of_one_of_its_warps():
    """Free mode decodes through every frequency warp and keeps one warp's transcript whole (not a mix)."""
    _need("espeak-ng", "pocketsphinx")
    from labkit.skills.speech import FREE_WARPS
    assert KeywordSpotter(mode="free").warps == FREE_WARPS and KeywordSpotter().warps == (1.0,)
    spot = KeywordSpotter(mode="free", warps=(0.8, 1.0))
    x, sr = synthesise("Okay, take the glass rod. Stir it. Place the test tube.", "en+m1", 160)
    x = np.concatenate([np.zeros(sr // 2, np.int16), x])
    alone = [KeywordSpotter(mode="free", warps=(w,)).transcribe(x, sr) for w in spot.warps]
    assert alone[0] != alone[1]   # the warps hear this one differently
    assert spot.transcribe(x, sr) in alone
    with pytest.raises(InputError, match=r"warps must be .* in \[0.5, 1.5\]; got \(2.0,\)"):
        KeywordSpotter(mode="free", warps=(2.0,))


def test_noise_removers_take_out_white_noise_and_keep_speech():
    """log-MMSE (free mode's default) and spectral subtraction: white noise alone drops, a 500 Hz tone
    20 dB above it keeps its level, digital silence stays silent; bad settings are InputErrors."""
    from labkit.skills.audio import log_mmse, suppress_noise
    rng = np.random.default_rng(1)
    t = np.arange(48000) / 16000
    tone = 3000 * np.sin(2 * np.pi * 500 * t) * (t > 1.0) * (t < 2.0)
    noisy = np.round(tone + rng.normal(0, 300, t.size)).astype(np.int16)

    def db(a):
        return 10 * np.log10(np.mean(a.astype(float) ** 2))
    drops = {}
    for f in (log_mmse, suppress_noise):
        y = f(noisy)
        assert y.dtype == np.int16 and y.shape == noisy.shape
        drops[f.__name__] = db(noisy[:12000]) - db(y[:12000])
        assert abs(db(y[20000:28000]) - db(noisy[20000:28000])) < 0.2
        assert not f(np.zeros(16000, np.int16)).any()
    assert drops["log_mmse"] > 6 > drops["suppress_noise"] > 1, drops
    assert db(log_mmse(noisy, noise_scale=1.0)[:12000]) < db(log_mmse(noisy)[:12000])   # more noise out
    for kw, match in ((dict(noise_scale=0), "noise_scale"), (dict(alpha=1.0), "alpha"),
                      (dict(quantile=100), "quantile")):
        with pytest.raises(InputError, match=match):
            log_mmse(noisy, **kw)


def test_free_mode_denoises_with_log_mmse_by_default():
    """``denoise``: free mode's default is log-MMSE, other modes none; True names log-MMSE, a name picks
    the remover, anything else is an InputError naming the choices."""
    assert KeywordSpotter(mode="free").denoise == "log-mmse" and KeywordSpotter().denoise is False
    assert KeywordSpotter(denoise=True).denoise == "log-mmse"
    assert KeywordSpotter(mode="free", denoise="subtract").denoise == "subtract"
    assert KeywordSpotter(mode="free", denoise=False).denoise is False
    with pytest.raises(InputError, match="denoise must be True, False or one of 'log-mmse', 'subtract'; got 'wiener'"):
        KeywordSpotter(mode="free", denoise="wiener")


def test_rp_variants_follow_the_two_rules_and_number_after_the_word_s_own():
    """Non-rhotic (an /r/ before a consonant or the end goes, ER -> AH) and BATH (a lexical set, AE -> AA); an /r/
    before a vowel stays; the variants of a word with alternatives already are numbered after them."""
    from labkit.skills.pronounce import BATH_WORDS, dictionary_text, rp_variants
    assert rp_variants("more", "M AO R") == ["M AO"]
    assert rp_variants("firmly", "F ER M L IY") == ["F AH M L IY"]
    assert rp_variants("sample", "S AE M P AH L") == ["S AA M P AH L"]
    assert rp_variants("mass", "M AE S") == [] and "mass" not in BATH_WORDS   # a sound rule would change it
    assert rp_variants("rinse", "R IH N S") == [] and rp_variants("very", "V EH R IY") == []
    import tempfile
    with tempfile.NamedTemporaryFile("w", suffix=".dict", delete=False) as fh:
        fh.write("return R IH T ER N\nreturn(2) R IY T ER N\nrack R AE K\nstir S T ER\n")
    try:
        text = dictionary_text(fh.name, {"return", "rack"})
        plain = dictionary_text(fh.name, {"return", "rack"}, vary=())
    finally:
        os.unlink(fh.name)
    assert text.splitlines() == ["return R IH T ER N", "return(2) R IY T ER N", "rack R AE K",
                                 "return(3) R IH T AH N", "return(4) R IY T AH N"]
    assert plain.splitlines() == text.splitlines()[:3]


def test_free_mode_hears_a_british_stir_with_the_rp_variants():
    """'Stir' said /stɜː/ (espeak-ng's RP and northern British voices): with the US dictionary alone free mode
    hears another word and loses the keyword; with the RP variants (its default) the whole sequence comes out."""
    _need("espeak-ng", "pocketsphinx")
    rp, us = KeywordSpotter(mode="free"), KeywordSpotter(mode="free", rp_pronunciations=False)
    assert rp.rp_pronunciations and not KeywordSpotter().rp_pronunciations
    for voice in ("en-gb-x-rp", "en+m1"):
        x, sr = synthesise("Stir, then raise the tube, then shake it.", voice, 160)
        x = np.concatenate([np.zeros(sr // 2, np.int16), x])
        assert rp.sequence(x, sr) == [3, 10, 2], voice
        assert us.sequence(x, sr) == [10, 2], voice
    with pytest.raises(InputError, match="rp_pronunciations must be True or False, and True only in free mode"):
        KeywordSpotter(rp_pronunciations=True)
