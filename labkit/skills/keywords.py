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
    """Spoken phrases then library keywords of one primitive, without duplicates, lower case.

    Parameters
    ----------
    primitive_number : int
        Table 4 number, 1-10.

    Returns
    -------
    tuple of str
        :data:`SPOKEN_PHRASES` of the primitive first, then the keywords of its
        :class:`~labkit.skills.Primitive`, whitespace normalised.

    Raises
    ------
    InputError
        If ``primitive_number`` is not a key of :data:`~labkit.skills.PRIMITIVES`.

    Examples
    --------
    >>> from labkit.skills import all_phrases
    >>> all_phrases(9)
    ('place the test tube', 'put the test tube back', 'return the test tube')
    >>> all_phrases(11)
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: primitive_number = 11 is not a primitive number (1 to 10)
    """
    if isinstance(primitive_number, bool) or primitive_number not in PRIMITIVES:
        raise InputError(f"primitive_number = {primitive_number!r} is not a primitive number "
                         f"(1 to {len(PRIMITIVES)})")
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

    Parameters
    ----------
    phrase : str
        A keyword phrase, words separated by spaces.

    Returns
    -------
    str
        The pattern's source; compile it with ``re.IGNORECASE`` for any case.

    Raises
    ------
    InputError
        If ``phrase`` has no words.

    Examples
    --------
    >>> import re
    >>> from labkit.skills.keywords import phrase_pattern
    >>> pat = re.compile(phrase_pattern("take the test tube"), re.IGNORECASE)
    >>> [bool(pat.search(t)) for t in ("Take a test-tube", "take test tubes", "retake the test tube")]
    [True, True, False]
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

    Parameters
    ----------
    phrases : dict of int to sequence of str, optional
        Phrases per primitive number.

    Returns
    -------
    list of (int, str, re.Pattern)
        Most words first, then longest text, then primitive number.

    Raises
    ------
    InputError
        If a key is not a primitive number or a phrase is empty.

    Examples
    --------
    >>> from labkit.skills.keywords import keyword_patterns
    >>> [(n, ph) for n, ph, _ in keyword_patterns({7: ("grip", "grip the solid")})]
    [(7, 'grip the solid'), (7, 'grip')]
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

    Parameters
    ----------
    primitive : int
        Table 4 number of the primitive the phrase names (the paper's *IdentNumber*).
    phrase : str
        The keyword phrase that matched, as listed (lower case).
    text : str
        The matched text as written (case, hyphens and plurals kept).
    span : (int, int)
        Start and end character index of ``text`` in the searched string.
    start, end : float or None, optional
        Time of the first and last word in the audio, seconds (set by
        :class:`~labkit.skills.KeywordSpotter`); None for plain text.

    Examples
    --------
    >>> from labkit.skills import extract_keywords
    >>> text = "now I rinse the tubes"
    >>> hit = extract_keywords(text)[0]
    >>> hit.primitive, hit.phrase, hit.text
    (5, 'rinse the tube', 'rinse the tubes')
    >>> text[slice(*hit.span)]
    'rinse the tubes'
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

    Parameters
    ----------
    text : str or None
        Recognised or typed text; None gives ``[]``.
    phrases : dict of int to sequence of str, optional
        Phrases to look for per primitive number; by default :func:`all_phrases` of
        every primitive (spoken phrases and Table 4's keywords).

    Returns
    -------
    list of KeywordHit
        The hits in the order they occur in ``text`` (``start``/``end`` None).

    Raises
    ------
    InputError
        If ``text`` is not a string, or ``phrases`` names a primitive that does not exist
        or holds an empty phrase.

    Examples
    --------
    Case, hyphens, plurals and a swapped article are tolerated; the longest
    phrase wins ("place the test tube" is 9, not the "test tube" of 1):

    >>> from labkit.skills import extract_keywords
    >>> text = "Now I take a test-tube, SHAKE IT SIDEWAYS and place the test tubes back"
    >>> for h in extract_keywords(text):
    ...     print(h.primitive, repr(h.text), h.span)
    1 'take a test-tube' (6, 22)
    2 'SHAKE IT SIDEWAYS' (24, 41)
    9 'place the test tubes' (46, 66)
    >>> extract_keywords("I grip it", phrases={7: ("grip",)})[0].primitive
    7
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
    """The primitive numbers named in ``text``, left to right (``IdentNumber`` list of §4.2): the primitives of :func:`extract_keywords`.

    Examples
    --------
    >>> from labkit.skills import keyword_sequence, match_groups
    >>> seq = keyword_sequence("take the test tube, titrate the liquid, shake it, put the test tube back")
    >>> seq
    [1, 4, 2, 9]
    >>> match_groups(seq)[0].group
    'task1'
    """
    return [h.primitive for h in extract_keywords(text, phrases)]
