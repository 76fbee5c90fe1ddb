"""A small n-gram language model of lab instructions, for pocketsphinx's free dictation.

pocketsphinx's bundled general English model was trained on news text: on
spoken lab instructions it hears "stir" as "store" and "titrate" not at all.
Command-and-control dictation uses a model of the domain instead: any word
sequence over its vocabulary can come out, but an operator's words and word
orders are the likely ones. labkit generates that corpus from
:data:`CLAUSE_PHRASES`, openers, connectives and adverbs, the rules' other
nouns and pronouns (:mod:`labkit.skills.commands`) swapped in now and then:
every word the rules read is in it, since the recogniser can say no word its
model lacks. The benchmark's sentence sets are not part of it.

The model is a back-off trigram with absolute discounting (Ney, Essen and
Kneser 1994), in the ARPA text format pocketsphinx reads (:func:`arpa`).
"""

import math
from collections import Counter, defaultdict

import numpy as np

from labkit.errors import InputError
from labkit.skills.commands import OBJECTS, PRONOUNS

__all__ = ["CLAUSE_PHRASES", "OPENERS", "CONNECTIVES", "ADVERBS", "BACKGROUND_MASS", "instruction_corpus", "arpa",
           "vocabulary", "background_words"]

#: what an operator says for each primitive: groups of (verb forms, objects, endings), crossed in the corpus
CLAUSE_PHRASES = {
    1: ((("take", "pick up", "grab", "get", "fetch"), ("the test tube", "a test tube", "the tube", "another test tube",
                                                             "one of the test tubes"),
         ("", "", "out", "from the rack")),),
    2: ((("shake",), ("it", "it", "the test tube", "the tube", ""), ("", "", "side to side", "sideways", "well",
                                                                    "gently")),),
    3: ((("stir", "mix"), ("", "it", "the solution", "the liquid", "the mixture"), ("", "", "in a circle", "well",
                                                                                   "slowly", "again",
                                                                                   "with the glass rod")),),
    4: ((("titrate",), ("", "the liquid", "the solution", "it"), ("", "", "drop by drop", "slowly")),
        (("add", "add", "pour"), ("the liquid", "the solution", "the reagent"), ("", "drop by drop", "slowly"))),
    5: ((("rinse", "wash", "clean"), ("it", "the tube", "the test tube", "the instrument", "an instrument"),
         ("", "", "well", "again")),),
    6: ((("take", "get", "grab", "pick up", "fetch"), ("the glass rod", "a glass rod", "the rod"), ("",)),),
    7: ((("grip", "clamp", "pinch", "grasp"), ("the solid", "the solid", "it", "the sample"), ("", "", "firmly",
                                                                                               "gently")),),
    8: ((("place", "put", "drop", "insert"), ("the solid", "it"), ("in", "in the tube", "into the test tube",
                                                                  "into the tube")),),
    9: ((("place", "put", "return", "set"), ("the test tube", "the tube", "it"), ("back", "back in the rack", "",
                                                                                 "down", "in the rack",
                                                                                 "on the holder")),),
    10: ((("raise", "lift"), ("it", "the test tube", "the tube"), ("", "up", "up high", "high")),
         (("hold",), ("it", "the test tube", "the tube"), ("up", "up high", "high"))),
}
#: what an instruction may start with
OPENERS = ("", "", "", "okay", "ok", "now", "so", "first", "let me", "i will", "please", "okay now", "now i", "we",
           "you")
#: what a clause may end with, whatever it does (drawn with half the synonym swaps' probability)
ADVERBS = ("carefully", "once more", "one more time", "again", "slowly", "gently")
#: the unigram share free mode's trigram keeps for :func:`background_words` (fixed beforehand, not tuned)
BACKGROUND_MASS = 0.1
#: what joins two clauses
CONNECTIVES = ("and", "then", "and then", "now", "next", "after that", "finally", "and finally", "", "", "so",
               "then i", "let me")


def instruction_corpus(n=4000, seed=0, max_clauses=5, synonyms=0.2):
    """``n`` generated instructions (lists of words) over :data:`CLAUSE_PHRASES`.

    Each has 1 to ``max_clauses`` clauses, a random opener and connectives
    between them. With probability ``synonyms`` a clause's object noun is
    swapped for another of :data:`~labkit.skills.commands.OBJECTS` naming the
    same thing ("the tube" -> "the instrument") and "it" for another pronoun,
    so every word the instruction rules know can be heard.

    Parameters
    ----------
    n : int, optional
        How many instructions.
    seed : int, optional
        Same seed, same corpus.
    max_clauses : int, optional
        Most clauses in one instruction.
    synonyms : float, optional
        Probability of a synonym swap per clause, in [0, 1].

    Returns
    -------
    list of list of str
        The words of each instruction, lower case.

    Raises
    ------
    InputError
        If ``n`` or ``max_clauses`` is below 1, or ``synonyms`` outside [0, 1].

    Examples
    --------
    >>> from labkit.skills.langmodel import instruction_corpus
    >>> corpus = instruction_corpus(3, seed=1)
    >>> len(corpus), instruction_corpus(3, seed=1) == corpus
    (3, True)
    """
    if int(n) < 1 or int(max_clauses) < 1 or not 0 <= float(synonyms) <= 1:
        raise InputError(f"n and max_clauses must be at least 1 and synonyms in [0, 1]; got {n!r}, "
                         f"{max_clauses!r}, {synonyms!r}")
    nouns = {}
    for noun, kind in OBJECTS.items():
        nouns.setdefault(kind, []).append(noun.replace("_", " "))
    rng = np.random.default_rng(seed)
    pick = lambda seq: seq[int(rng.integers(len(seq)))]  # noqa: E731
    out = []
    for _ in range(int(n)):
        words = pick(OPENERS).split()
        for j in range(int(rng.integers(1, int(max_clauses) + 1))):
            if j:
                words += pick(CONNECTIVES).split()
            verbs, objs, tails = pick(CLAUSE_PHRASES[int(rng.integers(1, 11))])
            obj = pick(objs)
            if obj and rng.random() < synonyms:
                kind = OBJECTS.get(obj.split()[-1])
                obj = pick(PRONOUNS) if kind is None else "the " + pick(nouns[kind])
            tail = pick(ADVERBS) if rng.random() < synonyms / 2 else pick(tails)
            words += f"{pick(verbs)} {obj} {tail}".split()
        out.append(words)
    return out


def background_words(n=None):
    """General English's most frequent words with their log10 probabilities, ``[(word, log10 P), ...]``.

    The shipped ``data/background_words.txt`` (the bundled pocketsphinx model's 2000 most probable
    unigrams, written by ``tools/extract_background_words.py``), most probable first; free mode gives them
    :data:`BACKGROUND_MASS` of its trigram's unigram mass.

    Parameters
    ----------
    n : int, optional
        Only the first ``n``.

    Returns
    -------
    list of (str, float)

    Examples
    --------
    >>> from labkit.skills.langmodel import background_words
    >>> [w for w, _ in background_words(5)]
    ['the', 'to', 'i', 'and', 'a']
    """
    from importlib.resources import files  # lazy: only free mode needs the file
    text = files("labkit.skills").joinpath("data", "background_words.txt").read_text(encoding="utf-8")
    rows = [line.split() for line in text.splitlines() if line and not line.startswith("#")]
    return [(w, float(lp)) for w, lp in rows][:n]


def vocabulary(sentences):
    """Every distinct word of the tokenised ``sentences`` (lists of words) once, sorted.

    Examples
    --------
    >>> from labkit.skills.langmodel import vocabulary
    >>> vocabulary([["stir", "it"], ["shake", "it"]])
    ['it', 'shake', 'stir']
    """
    return sorted({w for s in sentences for w in s})


def arpa(sentences, order=3, discount=0.5, background=None, background_mass=0.0):
    """An ARPA-format back-off n-gram model of ``sentences`` (absolute discounting).

    For an n-gram ``h w`` seen ``c(h w)`` times after history ``h`` (seen
    ``c(h)`` times, followed by ``N(h)`` distinct words),
    ``P(w | h) = (c(h w) - D) / c(h)``; the mass ``D N(h) / c(h)`` left over
    goes to the unseen words in proportion to the next lower order, through
    the back-off weight of ``h``. Unigrams are discounted the same way with the
    left-over mass spread evenly over the vocabulary. Sentences are wrapped in
    ``<s>`` ... ``</s>``.

    Parameters
    ----------
    sentences : iterable of sequence of str
        Tokenised training sentences (at least one word in all).
    order : int, optional
        Largest n (1 to 5).
    discount : float, optional
        ``D``, in (0, 1).
    background : sequence of (str, float), optional
        Words of an open vocabulary with their log10 probabilities (:func:`background_words`): they
        get ``background_mass`` of the unigram distribution, in proportion to those probabilities,
        and the sentences' own unigrams the rest; every back-off reaches them, so a word the
        sentences lack can still be recognised as itself.
    background_mass : float, optional
        Their share, in [0, 1) (0 with no ``background``).

    Returns
    -------
    str
        The model in ARPA text (log10 probabilities), for pocketsphinx's
        ``Decoder.add_lm_file``.

    Raises
    ------
    InputError
        If there are no words, or ``order``/``discount``/``background_mass`` are out of range.

    Examples
    --------
    >>> from labkit.skills.langmodel import arpa
    >>> text = arpa([["stir", "it"], ["shake", "it"]], order=2)
    >>> text.splitlines()[1:3]
    ['ngram 1=5', 'ngram 2=5']
    >>> [line for line in text.splitlines() if line.endswith("<s> shake")]   # P = (1 - 0.5) / 2
    ['-0.6021 <s> shake']
    >>> open_vocab = arpa([["stir", "it"]], order=2, background=[("could", -2.8), ("the", -1.4)],
    ...                   background_mass=0.1)
    >>> [line for line in open_vocab.splitlines() if line.split()[1:2] == ["could"]]  # 0.1 * 10**-2.8 / (10**-2.8 + 10**-1.4)
    ['-2.4170 could 0.0000']
    """
    if not 1 <= int(order) <= 5:
        raise InputError(f"order must be 1 to 5; got {order!r}")
    if not 0 < float(discount) < 1:
        raise InputError(f"discount must be in (0, 1); got {discount!r}")
    order, D = int(order), float(discount)
    lam = float(background_mass) if background else 0.0
    if not (0 <= lam < 1):
        raise InputError(f"background_mass must be in [0, 1); got {background_mass!r}")
    counts = [Counter() for _ in range(order + 1)]  # counts[k][ngram tuple of length k]
    for s in sentences:
        toks = ["<s>", *s, "</s>"]
        for k in range(1, order + 1):
            for i in range(len(toks) - k + 1):
                g = tuple(toks[i:i + k])
                if k == 1 and g == ("<s>",):
                    continue
                counts[k][g] += 1
    if not counts[1] or set(counts[1]) == {("</s>",)}:
        raise InputError("the sentences hold no words to model")
    # probabilities, order by order; unigrams by relative frequency (the vocabulary is closed)
    prob = [dict() for _ in range(order + 1)]
    total = sum(counts[1].values())
    for g, c in counts[1].items():
        prob[1][g] = (1 - lam) * c / total
    if lam:
        weights = {str(w): 10.0 ** float(lp) for w, lp in background}
        z = sum(weights.values())
        for w, q in weights.items():
            prob[1][(w,)] = prob[1].get((w,), 0.0) + lam * q / z
    prob[1][("<s>",)] = 0.0
    hist = [None] + [Counter() for _ in range(order)]   # hist[k][h]: c(h) over k-grams with |h| = k - 1
    types = [None] + [defaultdict(int) for _ in range(order)]
    for k in range(2, order + 1):
        for g, c in counts[k].items():
            hist[k][g[:-1]] += c
            types[k][g[:-1]] += 1
        for g, c in counts[k].items():
            prob[k][g] = (c - D) / hist[k][g[:-1]]
    bow = [dict() for _ in range(order + 1)]

    def p_lower(g):  # P(g[-1] | g[1:-1]) with back-off, for the context's left-over share
        k = len(g)
        if k == 1:
            return prob[1][g]
        if g in prob[k]:
            return prob[k][g]
        return bow[k - 1].get(g[:-1], 1.0) * p_lower(g[1:])

    for k in range(2, order + 1):
        followers = defaultdict(list)
        for g in counts[k]:
            followers[g[:-1]].append(g)
        for h, gs in followers.items():
            left = D * types[k][h] / hist[k][h]
            seen_lower = sum(p_lower(g[1:]) for g in gs)
            bow[k - 1][h] = left / max(1e-12, 1.0 - seen_lower)
    lines = ["", "\\data\\"] + [f"ngram {k}={len(prob[k])}" for k in range(1, order + 1)] + [""]
    for k in range(1, order + 1):
        lines.append(f"\\{k}-grams:")
        for g in sorted(prob[k]):
            lp = -99.0 if prob[k][g] <= 0 else math.log10(prob[k][g])
            row = f"{lp:.4f} {' '.join(g)}"
            if k < order:
                row += f" {math.log10(bow[k][g]) if g in bow[k] else 0.0:.4f}"
            lines.append(row)
        lines.append("")
    lines.append("\\end\\")
    return "\n".join(lines[1:]) + "\n"
