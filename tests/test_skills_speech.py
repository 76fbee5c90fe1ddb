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
