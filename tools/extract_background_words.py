"""Write ``labkit/skills/data/background_words.txt``: general English's most frequent words, for free dictation.

An operator's instructions hold words no list of lab phrases has ("could you", "alright", "the
holder"). A recogniser whose language model lacks a word must hear another in its place, and that
other may be a keyword. labkit's instruction trigram (:mod:`labkit.skills.langmodel`) therefore
keeps a small share of its unigram mass for the most frequent words of general English: taken here
from the unigrams of pocketsphinx's bundled US-English model (news and conversation text), those
spelt with letters alone and in its pronouncing dictionary, with their log10 probabilities.

    .venv/bin/python tools/extract_background_words.py           # write the file (needs pocketsphinx)
    .venv/bin/python tools/extract_background_words.py --check   # compare with the shipped file
"""

import argparse
import math
import os
import re
import sys
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "labkit" / "skills" / "data" / "background_words.txt"
#: how many words the file keeps
N_WORDS = 2000


def background_words(n=N_WORDS):
    """``[(word, log10 P(word)), ...]``: the ``n`` most probable unigrams of the bundled model, most probable first."""
    import pocketsphinx as ps
    model_dir = os.path.join(ps.get_model_path(), "en-us")
    lm = ps.NGramModel.readfile(os.path.join(model_dir, "en-us.lm.bin"))
    to_log10 = math.log10(1.0001)            # pocketsphinx's log base (logmath's default)
    words = set()
    with open(os.path.join(model_dir, "cmudict-en-us.dict"), encoding="utf-8") as fh:
        for line in fh:
            w = line.split(maxsplit=1)[0].split("(")[0]
            if re.fullmatch(r"[a-z]+", w):
                words.add(w)
    unknown = lm.prob(["zzzqxq"])           # what a word outside the model's vocabulary scores
    scored = [(w, lm.prob([w])) for w in sorted(words)]
    scored = [(w, s * to_log10) for w, s in scored if s > unknown]
    scored.sort(key=lambda t: (-t[1], t[0]))
    return scored[:int(n)]


def render(rows):
    head = ["# The most probable words of pocketsphinx's bundled US-English language model (letters only, in its",
            "# pronouncing dictionary), with their log10 unigram probabilities: free mode's background vocabulary",
            "# (labkit.skills.langmodel). Made by tools/extract_background_words.py; one word a line."]
    return "\n".join(head + [f"{w} {lp:.4f}" for w, lp in rows]) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the shipped file instead of writing it")
    a = ap.parse_args(argv)
    text = render(background_words())
    if a.check:
        same = OUT.is_file() and OUT.read_text(encoding="utf-8") == text
        print(f"{OUT}: {'the same' if same else 'DIFFERS'}")
        return 0 if same else 1
    OUT.write_text(text, encoding="utf-8")
    print(f"wrote {OUT} ({len(text.splitlines()) - 3} words)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
