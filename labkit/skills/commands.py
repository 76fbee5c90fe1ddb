"""Primitive sequences from free instructions: verbs, objects and pronouns ([DesktopArm] §4.2).

The paper extracts fixed keyword phrases from a transcript with regular
expressions; an operator who speaks freely says them in pieces ("Okay, take
the glass rod. Stir it. Place the test tube back."). These rules read:

1. **Words**: lower case, punctuation and hyphens dropped; multi-word terms
   joined ("test tube", "glass rod", "pick up", "drop by drop", "up high").
2. **Clauses**: each verb of :data:`VERBS` starts a clause that runs to the
   next; every other word ("okay", "then", "finally", "let me", "back") is a
   filler and breaks nothing.
3. **Objects**: a clause acts on its first noun of :data:`OBJECTS`; a pronoun
   or no noun means the object in hand (the last one named or implied; a test
   tube before any). A solid put into the tube leaves the *tube* in hand, so
   "grip the solid, put it in, and put it back" is 7, 8, 9.
4. **Primitive**: verb and object choose the Table 4 number
   (:func:`primitive_for`); a clause that names none ("hold the tube") gives
   nothing.
"""

import re
from dataclasses import dataclass, replace

from labkit.errors import InputError
from labkit.skills.keywords import KeywordHit
from labkit.skills.library import PRIMITIVES

__all__ = ["VERBS", "OBJECTS", "PRONOUNS", "FILLER_WORDS", "Clause", "clauses", "primitive_for",
           "command_hits", "timed_command_hits", "command_sequence", "read_free_sentences", "load_free_sentences"]

#: action verbs (every inflection the rules accept) -> the action they name
VERBS = {
    **dict.fromkeys(("take", "takes", "taking", "took", "pick_up", "picks_up", "picking_up", "picked_up", "grab",
                     "grabs", "grabbing", "get", "gets", "getting", "fetch", "fetches", "fetching"), "take"),
    **dict.fromkeys(("shake", "shakes", "shaking", "shook"), "shake"),
    **dict.fromkeys(("stir", "stirs", "stirring", "stirred", "mix", "mixes", "mixing", "mixed"), "stir"),
    **dict.fromkeys(("titrate", "titrates", "titrating", "titrated", "titration"), "titrate"),
    **dict.fromkeys(("add", "adds", "adding", "added", "pour", "pours", "pouring"), "add"),
    **dict.fromkeys(("rinse", "rinses", "rinsing", "rinsed", "wash", "washes", "washing", "washed", "clean",
                     "cleans", "cleaning"), "rinse"),
    **dict.fromkeys(("grip", "grips", "gripping", "gripped", "clamp", "clamps", "clamping", "clamped", "pinch",
                     "pinches", "pinching", "grasp", "grasps", "grasping"), "grip"),
    **dict.fromkeys(("place", "places", "placing", "placed", "put", "puts", "putting", "return", "returns",
                     "returning", "set", "sets", "setting", "drop", "drops", "dropping", "insert", "inserts",
                     "inserting"), "place"),
    **dict.fromkeys(("raise", "raises", "raising", "raised", "lift", "lifts", "lifting", "lifted"), "raise"),
    **dict.fromkeys(("hold", "holds", "holding", "held"), "hold"),
}
#: object nouns -> the object they name (``tube``, ``rod``, ``solid``, ``liquid``)
OBJECTS = {
    **dict.fromkeys(("test_tube", "test_tubes", "tube", "tubes", "instrument", "instruments"), "tube"),
    **dict.fromkeys(("glass_rod", "glass_rods", "rod", "rods", "stirrer"), "rod"),
    **dict.fromkeys(("solid", "solids", "sample", "powder", "crystal", "crystals"), "solid"),
    **dict.fromkeys(("liquid", "liquids", "solution", "solutions", "mixture", "reagent", "acid"), "liquid"),
}
#: words that stand for the object in hand
PRONOUNS = ("it", "them", "this")
#: fillers and connectives an operator says around the commands (the rules skip them; the recogniser's
#: language model knows them)
FILLER_WORDS = ("okay", "ok", "now", "so", "first", "then", "next", "after", "that", "finally", "and", "let",
                "me", "i", "will", "we", "you", "please", "again", "back", "in", "into", "on", "to", "the", "a",
                "an", "another", "up", "high", "slowly", "gently", "carefully", "well", "side", "sideways",
                "circle", "rack", "holder", "by", "one", "more", "time", "once", "of", "with")

# multi-word terms, joined to one token before the clauses are read (longest first)
_TERMS = (("drop", "by", "drop"), ("test", "tubes"), ("test", "tube"), ("glass", "rods"), ("glass", "rod"),
          ("pick", "up"), ("picks", "up"), ("picking", "up"), ("picked", "up"), ("up", "high"))
_HOLDABLE = ("tube", "rod", "solid")
_CONNECTIVES = {"and", "then", "now", "next", "finally", "after", "that", "so", "first", "okay", "ok", "let", "me",
                "i", "will", "we", "you", "please"}


@dataclass(frozen=True)
class Clause:
    """One action clause: ``verb`` (a value of :data:`VERBS`), ``obj`` (a value of :data:`OBJECTS`,
    ``"it"`` for a pronoun, None), whether it says "high"/"up" and "drop by drop", and the index of its
    first and last word in :func:`clauses`' word list.

    Examples
    --------
    >>> from labkit.skills.commands import clauses
    >>> clauses("then lift the tube up high")[0][0]
    Clause(verb='raise', obj='tube', high=True, dropwise=False, first=1, last=5)
    """

    verb: str
    obj: str | None
    high: bool
    dropwise: bool
    first: int
    last: int


def _words(text):
    if not isinstance(text, str):
        raise InputError(f"text must be a str; got {type(text).__name__}")
    return re.findall(r"[a-z]+", text.lower().replace("'", ""))


def _join_terms(words):
    """Tokens (multi-word terms joined by "_") and, per token, the index of its last word."""
    toks, ends, i = [], [], 0
    while i < len(words):
        for t in _TERMS:
            if tuple(words[i:i + len(t)]) == t:
                toks.append("_".join(t))
                i += len(t)
                break
        else:
            toks.append(words[i])
            i += 1
        ends.append(i - 1)
    return toks, ends


def clauses(text):
    """``(clauses, words)``: one :class:`Clause` per action verb of ``text``, in order, and the
    lower-cased words of ``text`` they index (InputError if ``text`` is not a str).

    Examples
    --------
    >>> from labkit.skills.commands import clauses
    >>> cs, words = clauses("Okay, take the glass rod. Stir it.")
    >>> [(c.verb, c.obj, " ".join(words[c.first:c.last + 1])) for c in cs]
    [('take', 'rod', 'take the glass rod'), ('stir', 'it', 'stir it')]
    """
    words = _words(text)
    toks, ends = _join_terms(words)
    starts = [i for i, t in enumerate(toks) if t in VERBS]
    out = []
    for j, s in enumerate(starts):
        e = starts[j + 1] if j + 1 < len(starts) else len(toks)
        body = toks[s + 1:e]
        obj = next((OBJECTS.get(t, "it") for t in body if t in OBJECTS or t in PRONOUNS), None)
        high = "up_high" in body or "high" in body or "up" in body
        first = ends[s - 1] + 1 if s else 0
        while e - 1 > s and toks[e - 1] in _CONNECTIVES:  # "then", "and finally" belong to the next clause
            e -= 1
        out.append(Clause(VERBS[toks[s]], obj, high, "drop_by_drop" in body, first, ends[e - 1]))
    return out, words


def primitive_for(verb, obj, high=False, dropwise=False):
    """The Table 4 primitive ``verb`` (an action of :data:`VERBS`) names on ``obj`` (``"tube"``,
    ``"rod"``, ``"solid"``, ``"liquid"`` or None), None when it names none.

    take + tube 1, + rod 6, + solid 7; shake 2; stir 3; titrate 4, add + liquid
    (or ``dropwise``) 4, add + solid 8; rinse 5; grip 7; place + solid 8,
    + tube 9, + rod nothing; raise 10, take or hold with ``high`` 10, hold +
    solid 7. An unknown verb is an InputError.

    Examples
    --------
    >>> from labkit.skills.commands import primitive_for
    >>> primitive_for("take", "rod"), primitive_for("place", "solid"), primitive_for("hold", "tube", high=True)
    (6, 8, 10)
    >>> primitive_for("place", "rod") is None
    True
    """
    if verb not in set(VERBS.values()):
        raise InputError(f"verb must be one of {sorted(set(VERBS.values()))}; got {verb!r}")
    if verb == "take":
        return 10 if high else {"rod": 6, "solid": 7}.get(obj, 1)
    if verb == "hold":
        return 10 if high else 7 if obj == "solid" else None
    if verb == "add":
        return 8 if obj == "solid" else 4 if obj == "liquid" or dropwise else None
    if verb == "place":
        return {"solid": 8, "rod": None}.get(obj, 9)
    return {"shake": 2, "stir": 3, "titrate": 4, "rinse": 5, "grip": 7, "raise": 10}[verb]


def command_hits(text, held="tube"):
    """Every primitive ``text`` names, in order, as :class:`~labkit.skills.KeywordHit`.

    Parameters
    ----------
    text : str
        An instruction, typed or transcribed (the module docstring's rules).
    held : {"tube", "rod", "solid"}, optional
        What a pronoun means before any object is named.

    Returns
    -------
    list of KeywordHit
        ``phrase`` the primitive's Table 4 name, ``text`` the clause's words,
        ``span`` its first and one-past-last word index; no times.

    Raises
    ------
    InputError
        If ``text`` is not a str or ``held`` is not holdable.

    Examples
    --------
    >>> from labkit.skills.commands import command_hits
    >>> for h in command_hits("First take the test tube, then stir, and finally place the test tube back."):
    ...     print(h.primitive, repr(h.phrase), repr(h.text))
    1 'take test tube' 'take the test tube'
    3 'stir' 'stir'
    9 'place test tube' 'place the test tube back'
    """
    if held not in _HOLDABLE:
        raise InputError(f"held must be one of {_HOLDABLE}; got {held!r}")
    cs, words = clauses(text)
    out = []
    for c in cs:
        obj = held if c.obj in (None, "it") else c.obj
        n = primitive_for(c.verb, obj, c.high, c.dropwise)
        if c.obj in _HOLDABLE:
            held = c.obj
        if n == 8:
            held = "tube"  # the solid is in the tube now: "put it back" means the tube
        elif n == 7:
            held = "solid"
        elif n in (1, 9, 10) and held == "rod":
            held = "tube"
        if n is not None:
            out.append(KeywordHit(n, PRIMITIVES[n].name, " ".join(words[c.first:c.last + 1]),
                                  (c.first, c.last + 1)))
    return out


def timed_command_hits(words, held="tube"):
    """:func:`command_hits` of timed words ``[(word, start_s, end_s), ...]`` (as from
    :meth:`~labkit.skills.KeywordSpotter.transcribe`), each hit timed from the start of its clause's
    first word to the end of its last, seconds.

    Examples
    --------
    >>> from labkit.skills.commands import timed_command_hits
    >>> words = [("okay", 0.1, 0.4), ("stir", 0.6, 0.9), ("it", 0.9, 1.0), ("then", 1.1, 1.3),
    ...          ("put", 1.4, 1.6), ("it", 1.6, 1.7), ("back", 1.7, 2.0)]
    >>> [(h.primitive, h.start, h.end) for h in timed_command_hits(words)]
    [(3, 0.6, 1.0), (9, 1.4, 2.0)]
    """
    toks, owner = [], []
    for i, (w, _, _) in enumerate(words):
        for t in _words(w):
            toks.append(t)
            owner.append(i)
    out = []
    for h in command_hits(" ".join(toks), held):
        a, b = owner[h.span[0]], owner[h.span[1] - 1]
        out.append(replace(h, start=round(float(words[a][1]), 3), end=round(float(words[b][2]), 3)))
    return out


def command_sequence(text, held="tube"):
    """The Table 4 numbers an instruction names, left to right: the primitives of :func:`command_hits` (same arguments, same errors).

    Examples
    --------
    >>> from labkit.skills.commands import command_sequence
    >>> command_sequence("Okay, take the glass rod. Stir it. Place the test tube.")
    [6, 3, 9]
    >>> command_sequence("Let me grip the solid, drop it in, and put it back.")
    [7, 8, 9]
    """
    return [h.primitive for h in command_hits(text, held)]


def read_free_sentences(lines):
    """``[(sequence, sentence), ...]`` from the lines of a sentence file, ``"1 3 9 | take the tube, stir, put it
    back"``; blank and ``#`` lines skipped. A line without ``|``, with a number that is not a primitive or an
    empty sentence is an InputError naming the line.

    Examples
    --------
    >>> from labkit.skills.commands import read_free_sentences
    >>> read_free_sentences(["# a comment", "6 3 | Get the glass rod and stir."])
    [((6, 3), 'Get the glass rod and stir.')]
    >>> read_free_sentences(["6 3 Get the glass rod"])
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: line 1: expected 'numbers | sentence'; got '6 3 Get the glass rod'
    """
    out = []
    for i, line in enumerate(lines, 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        nums, bar, sentence = line.partition("|")
        if not bar or not sentence.strip():
            raise InputError(f"line {i}: expected 'numbers | sentence'; got {line!r}")
        try:
            seq = tuple(int(n) for n in nums.split())
        except ValueError:
            raise InputError(f"line {i}: {nums.strip()!r} are not primitive numbers") from None
        bad = [n for n in seq if n not in PRIMITIVES]
        if bad or not seq:
            raise InputError(f"line {i}: primitives are numbered 1 to {len(PRIMITIVES)}; got {nums.strip()!r}")
        out.append((seq, sentence.strip()))
    return out


def load_free_sentences(held_out=False):
    """The shipped free instructions, ``[(sequence, sentence), ...]``: the tuning set
    (``data/free_sentences.txt``, 48, on which the free mode was tuned) or, with ``held_out``, the held-out
    set (``data/free_sentences_heldout.txt``, 51 with other fillers, pronouns and orders: 33 written before
    further tuning, 18 added after the last tuning and before any run on them; used for none).

    Parameters
    ----------
    held_out : bool, optional
        The held-out set instead of the tuning set.

    Returns
    -------
    list of (tuple of int, str)
        As :func:`read_free_sentences`.

    Examples
    --------
    >>> from labkit.skills.commands import load_free_sentences
    >>> load_free_sentences()[0]
    ((6, 3, 9), 'Okay, take the glass rod. Stir it. Place the test tube.')
    >>> len(load_free_sentences(held_out=True))
    51
    """
    from importlib.resources import files  # lazy: only the sentence sets need it
    name = "free_sentences_heldout.txt" if held_out else "free_sentences.txt"
    text = files("labkit.skills").joinpath("data", name).read_text(encoding="utf-8")
    return read_free_sentences(text.splitlines())
