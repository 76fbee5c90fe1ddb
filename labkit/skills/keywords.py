"""Keyword extraction from recognised text with regular expressions ([DesktopArm] §4.2, Fig 9).

The paper turns speech into text and then "uses regular expressions to extract
action keywords": the keywords of every primitive are read from the action
file, the text is matched against them, and each match records the
primitive's number (*IdentNumber*) in order. labkit does the same:

* each primitive has **spoken phrases** (what a demonstrator is told to say and
  what the recogniser listens for: :data:`SPOKEN_PHRASES`, multi-word and
  acoustically distinct so a small-vocabulary recogniser does not confuse
  "shake" with "take") plus the **keywords** of Table 4's library entry
  (:data:`labkit.skills.library.PRIMITIVES`);
* every phrase becomes a pattern that tolerates what recognisers and people
  write: any case, punctuation, hyphens ("test-tube"), plurals ("tubes"),
  an optional article ("take test tube", "take a test tube");
* :func:`extract_keywords` finds the matches left to right, **longest match
  first**, without overlaps, so "place the test tube" is primitive 9 and not
  the shorter keyword of another primitive inside it.
"""

import re
from dataclasses import dataclass

from labkit.errors import InputError
from labkit.skills.library import PRIMITIVES

__all__ = ["SPOKEN_PHRASES", "KeywordHit", "phrase_pattern", "keyword_patterns", "extract_keywords",
           "keyword_sequence", "all_phrases"]

#: phrases a demonstrator says for each primitive (first = the one the labs teach)
SPOKEN_PHRASES = {
    1: ("take the test tube", "pick up the test tube"),
    2: ("shake it side to side", "shake it sideways"),
    3: ("stir the solution", "stir in a circle"),
    4: ("titrate the liquid", "add the liquid drop by drop"),
    5: ("rinse the instrument", "rinse the tube"),
    6: ("take the glass rod", "get the glass rod"),
    7: ("grip the solid", "clamp the solid"),
    8: ("place the solid", "put the solid in the tube"),
    9: ("place the test tube", "put the test tube back"),
    10: ("raise the test tube", "lift the tube up high"),
}

_ARTICLES = {"the", "a", "an"}


def all_phrases(primitive_number):
    """Spoken phrases then library keywords of one primitive, without duplicates, lower case."""
    p = PRIMITIVES[primitive_number]
    seen = []
    for k in SPOKEN_PHRASES.get(primitive_number, ()) + tuple(p.keywords):
        k = " ".join(k.lower().split())
        if k and k not in seen:
            seen.append(k)
    return tuple(seen)


def _word(w):
    w = re.escape(w)
    # plural / verb -s, and "tube" also matches "tubes"
    return w + r"(?:e?s)?"


def phrase_pattern(phrase):
    """Regular-expression source for one keyword phrase (see module docstring).

    Words are separated by any run of spaces, punctuation or hyphens; an
    article may be dropped or swapped ("the"/"a"/"an"); a word may take a
    plural ``s``; the phrase must start and end on word boundaries.
    """
    words = phrase.lower().split()
    if not words:
        raise InputError("an empty keyword phrase cannot be matched")
    sep = r"[\s\-,.;:!?]+"
    parts = []
    for i, w in enumerate(words):
        if w in _ARTICLES:
            parts.append(r"(?:(?:the|a|an)" + sep + ")?")
        else:
            parts.append(_word(w) + (sep if i < len(words) - 1 else ""))
    src = "".join(parts)
    return r"\b" + src + r"\b"


def keyword_patterns(phrases=None):
    """``[(primitive, phrase, compiled pattern), ...]``, longest phrase first.

    ``phrases`` maps primitive number -> phrases (default: :func:`all_phrases`
    of every primitive).
    """
    if phrases is None:
        phrases = {n: all_phrases(n) for n in PRIMITIVES}
    out = []
    for n, ps in phrases.items():
        if n not in PRIMITIVES:
            raise InputError(f"keyword phrases given for primitive {n!r}; Table 4 numbers them 1 to {len(PRIMITIVES)}")
        for ph in ps:
            out.append((n, ph, re.compile(phrase_pattern(ph), re.IGNORECASE)))
    out.sort(key=lambda t: (-len(t[1].split()), -len(t[1]), t[0]))
    return out


@dataclass(frozen=True)
class KeywordHit:
    """One recognised keyword: the primitive it names, the phrase, where it was found.

    ``span`` is the character span in the text; ``start``/``end`` are times in
    seconds when the text came from speech (None for plain text).
    """

    primitive: int
    phrase: str
    text: str
    span: tuple
    start: float | None = None
    end: float | None = None


_DEFAULT = None


def extract_keywords(text, phrases=None):
    """All keyword hits in ``text``, in order ([DesktopArm] §4.2).

    Matching is case-insensitive, longest phrase first and non-overlapping:
    every phrase's matches are collected, then taken greedily by length so
    that a long phrase wins over a shorter one inside it. An empty or
    keyword-free text gives ``[]``.
    """
    global _DEFAULT
    if text is None:
        return []
    if not isinstance(text, str):
        raise InputError(f"text must be a str; got {type(text).__name__}")
    if phrases is None:
        if _DEFAULT is None:
            _DEFAULT = keyword_patterns()
        pats = _DEFAULT
    else:
        pats = keyword_patterns(phrases)
    taken = []  # (start, end, primitive, phrase)
    for n, ph, pat in pats:  # longest first
        for m in pat.finditer(text):
            s, e = m.span()
            if all(e <= s2 or s >= e2 for s2, e2, _, _ in taken):
                taken.append((s, e, n, ph))
    taken.sort()
    return [KeywordHit(n, ph, text[s:e], (s, e)) for s, e, n, ph in taken]


def keyword_sequence(text, phrases=None):
    """The primitive numbers named in ``text``, in order (``IdentNumber`` list of §4.2)."""
    return [h.primitive for h in extract_keywords(text, phrases)]
