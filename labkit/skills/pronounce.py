"""Pronunciations for free mode's dictionary: the bundled US entries and their British (RP) variants.

pocketsphinx's dictionary (CMUdict) is General American: "stir" is S T ER with an r-coloured
vowel, "glass" G L AE S. A speaker of Received Pronunciation says /stɜː/ and /ɡlɑːs/, and the
decoder, which can only pick among the dictionary's phone strings, then hears the nearest word
it has ("stir" as "so"). Free mode therefore adds, for every word of its vocabulary, the
variants :func:`rp_variants` derives by two rules of RP against General American (Wells,
*Accents of English*, 1982, vol. 2 §5.1):

- **non-rhotic**: an /r/ after a vowel and before a consonant or the word's end is not
  pronounced (``AO R`` -> ``AO``, ``EH R`` -> ``EH``), and the r-coloured ER becomes AH,
  the nearest vowel of the US phone set ("stir" S T AH, "powder" P AW D AH);
- **BATH**: in the lexical set :data:`BATH_WORDS` ("glass", "after", "sample"), AE becomes
  AA (which is lexical, not a sound rule: "mass" and "cat" keep AE).

The variants are alternative pronunciations (``stir(2)``), so an American speaker is heard
as before; the acoustic model is unchanged. Keyword recall / exact sequences on the tuning set
(288 clips): clean 94.2 -> 96.2 % / 85 -> 90 %, 20 dB 92.5 -> 93.9 % / 82 -> 85 %; on the
held-out set (306): clean 92.8 -> 94.3 % / 71 -> 75 %, 20 dB 89.1 -> 91.4 % / 71 -> 73 %; the two
British voices gain most, the American ones lose nothing (``benchmarks/skills.py --free``).
"""

__all__ = ["EXTRA_PRONUNCIATIONS", "BATH_WORDS", "rp_variants", "dictionary_text"]

#: pronunciations (CMU ARPAbet) for keyword words missing from the bundled dictionary
EXTRA_PRONUNCIATIONS = {
    "titrate": "T AY T R EY T",
    "titrated": "T AY T R EY T IH D",
    "titrates": "T AY T R EY T S",
    "titration": "T AY T R EY SH AH N",
    "titrating": "T AY T R EY T IH NG",
    "stirrer": "S T ER ER",
}
#: words of the BATH lexical set: RP says /ɑː/ where General American says /æ/ (AE -> AA)
BATH_WORDS = frozenset({"after", "afterwards", "ask", "basket", "can't", "class", "fast", "glass", "glasses",
                        "grasp", "half", "last", "pass", "past", "plant", "rather", "sample", "samples"})
_VOWELS = frozenset("AA AE AH AO AW AY EH ER EY IH IY OW OY UH UW".split())


def _non_rhotic(phones):
    """``phones`` (a list) as RP says them: no /r/ after a vowel unless a vowel follows; ER -> AH."""
    out = []
    for k, p in enumerate(phones):
        nxt = phones[k + 1] if k + 1 < len(phones) else None
        if p == "R" and out and out[-1] in _VOWELS and (nxt is None or nxt not in _VOWELS):
            continue
        out.append("AH" if p == "ER" else p)
    return out


def rp_variants(word, phones):
    """The RP (British) pronunciations of ``word`` that differ from the General American ``phones``.

    Parameters
    ----------
    word : str
        The word, lower case (its BATH membership is looked up in :data:`BATH_WORDS`).
    phones : str
        Its CMUdict pronunciation, ARPAbet phones separated by spaces, no stress marks.

    Returns
    -------
    list of str
        The non-rhotic form, the BATH form (for a BATH word) and both together, each once, none
        equal to ``phones``; empty for a word RP says as General American does.

    Examples
    --------
    >>> from labkit.skills.pronounce import rp_variants
    >>> rp_variants("stir", "S T ER")
    ['S T AH']
    >>> rp_variants("pour", "P AO R")              # the /r/ before the word's end goes
    ['P AO']
    >>> rp_variants("after", "AE F T ER")          # non-rhotic, BATH, both
    ['AE F T AH', 'AA F T ER', 'AA F T AH']
    >>> rp_variants("rack", "R AE K"), rp_variants("carry", "K AE R IY")   # /r/ before a vowel stays
    ([], [])
    """
    base = phones.split()
    forms = [_non_rhotic(base)]
    if word in BATH_WORDS and "AE" in base:
        k = base.index("AE")
        bath = base[:k] + ["AA"] + base[k + 1:]
        forms += [bath, _non_rhotic(bath)]
    out = []
    for f in forms:
        s = " ".join(f)
        if s != phones and s not in out:
            out.append(s)
    return out


def dictionary_text(path, words, vary=None):
    """The dictionary entries of ``words`` in the CMUdict-format file ``path``, with RP variants of ``vary``.

    Parameters
    ----------
    path : str or path-like
        A pocketsphinx dictionary (``word phones`` a line, ``word(2) phones`` for alternatives).
    words : iterable of str
        The vocabulary to keep.
    vary : iterable of str, optional
        The words whose :func:`rp_variants` are added, numbered after each word's own alternatives:
        default all of ``words``; ``()`` none.

    Returns
    -------
    str
        Dictionary text pocketsphinx reads (``dict=``), one entry a line.

    Examples
    --------
    >>> import tempfile
    >>> from labkit.skills.pronounce import dictionary_text
    >>> with tempfile.NamedTemporaryFile("w", suffix=".dict", delete=False) as fh:
    ...     _ = fh.write("glass G L AE S\\nrod R AA D\\nstore S T AO R\\n")
    >>> print(dictionary_text(fh.name, {"glass", "rod"}), end="")
    glass G L AE S
    rod R AA D
    glass(2) G L AA S
    """
    words = set(words)
    vary = words if vary is None else set(vary)
    entries = {}
    lines = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            head, _, phones = line.strip().partition(" ")
            base = head.split("(", 1)[0]
            if base in words:
                lines.append(line if line.endswith("\n") else line + "\n")
                entries.setdefault(base, []).append(" ".join(phones.split()))
    for w, prons in entries.items():
        if w in vary:
            for p in list(prons):
                for v in rp_variants(w, p):
                    if v not in prons:
                        prons.append(v)
                        lines.append(f"{w}({len(prons)}) {v}\n")
    return "".join(lines)
