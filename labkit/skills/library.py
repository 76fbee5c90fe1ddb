"""Action primitives and action groups of [DesktopArm] (Tables 4 and 5).

Primitives are numbered 1-10 as in Table 4 (the paper's circled numbers);
an action group is a sequence of primitive numbers (Table 5's twelve tasks).
"""

from dataclasses import dataclass

from labkit.errors import InputError

__all__ = ["Primitive", "PRIMITIVES", "TASKS", "primitive", "check_sequence"]


@dataclass(frozen=True)
class Primitive:
    """One action primitive of Table 4.

    Parameters
    ----------
    number : int
        Table 4 number, 1-10 (the paper's circled numbers).
    name : str
        Short name, e.g. ``"take test tube"``.
    description : str
        What the demonstrator does (Table 4's description).
    keywords : tuple of str
        Phrases that name the primitive in speech (:mod:`labkit.skills.keywords` reads them).

    Examples
    --------
    >>> from labkit.skills import PRIMITIVES
    >>> p = PRIMITIVES[2]
    >>> p.number, p.name
    (2, 'shake test tube')
    >>> p.keywords
    ('shake the test tube', 'shake', 'shake it')
    """

    number: int
    name: str
    description: str
    keywords: tuple


#: [DesktopArm] Table 4; keywords are the phrases a demonstrator says (used by the speech matcher)
PRIMITIVES = {p.number: p for p in (
    Primitive(1, "take test tube", "Remove the test tubes from the test tube rack.",
              ("take the test tube", "take test tube", "pick up the test tube", "grab the test tube")),
    Primitive(2, "shake test tube", "Hold the test tube and shake it from side to side.",
              ("shake the test tube", "shake", "shake it")),
    Primitive(3, "stir", "Circle stirring movements with the arm kept in one position.",
              ("stir", "stirring", "mix")),
    Primitive(4, "liquid titration", "Arm balanced, wrist vertical: the titration action.",
              ("titrate", "titration", "liquid titration", "add the liquid")),
    Primitive(5, "rinse instrument", "Hold the test tube for rinsing.",
              ("rinse", "rinse the instrument", "wash")),
    Primitive(6, "take glass rod", "Retrieve the glass rod from its holder.",
              ("take the glass rod", "glass rod", "get the rod")),
    Primitive(7, "grip solid", "Hold the jig and pinch the object.",
              ("grip the solid", "grip", "pinch", "clamp the solid")),
    Primitive(8, "place solid", "Put the clamped solid into the test tube.",
              ("place the solid", "put the solid in", "drop the solid")),
    Primitive(9, "place test tube", "Put the test tube back into the rack.",
              ("place the test tube", "put the test tube back", "return the test tube")),
    Primitive(10, "take high test tube", "Hold the test tube and raise the arm to head height.",
              ("raise the test tube", "lift the test tube", "hold it high", "take high test tube")),
)}

#: [DesktopArm] Table 5: the twelve action groups as primitive sequences
TASKS = {
    "task1": (1, 4, 2, 9),
    "task2": (1, 7, 8, 4, 9),
    "task3": (1, 4, 3, 9, 10),
    "task4": (1, 4, 3, 5, 10, 9),
    "task5": (1, 4, 6, 3, 10, 2, 5, 9),
    "task6": (1, 10, 7, 8, 4, 6, 3, 9),
    "task7": (1, 4, 2, 3, 5, 7, 8, 9),
    "task8": (1, 7, 8, 9, 1, 4, 2, 9),
    "task9": (1, 5, 10, 4, 2),
    "task10": (1, 2, 4, 3, 5, 7, 8, 9),
    "task11": (1, 7, 8, 4, 3, 10, 2, 5, 9),
    "task12": (1, 5, 9),
}


def primitive(number):
    """The :class:`Primitive` with Table 4 number ``number``.

    Parameters
    ----------
    number : int
        1 to 10, or anything ``int()`` makes one of them (``4.0``, ``"4"``).

    Returns
    -------
    Primitive
        The entry of :data:`PRIMITIVES`.

    Examples
    --------
    >>> from labkit.skills import primitive
    >>> primitive(4).name
    'liquid titration'
    >>> primitive("10").description
    'Hold the test tube and raise the arm to head height.'
    >>> primitive(11)
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: no action primitive 11; Table 4 numbers them 1 to 10
    """
    try:
        return PRIMITIVES[int(number)]
    except (KeyError, ValueError, TypeError):
        raise InputError(f"no action primitive {number!r}; Table 4 numbers them 1 to {len(PRIMITIVES)}") from None


def check_sequence(seq, name="sequence"):
    """``seq`` as a tuple of Python ints, each a primitive number (InputError naming the first bad entry).

    Parameters
    ----------
    seq : sequence of int
        Table 4 numbers; integral floats such as ``4.0`` are accepted, booleans are not.
    name : str, optional
        What the error message calls ``seq``.

    Returns
    -------
    tuple of int

    Examples
    --------
    >>> from labkit.skills import TASKS, check_sequence
    >>> check_sequence([1, 4.0, 2, 9]) == TASKS["task1"]
    True
    >>> check_sequence([1, 12], name="task")
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: task[1] = 12 is not a primitive number (1 to 10)
    """
    out = []
    for i, p in enumerate(seq):
        try:
            bad = isinstance(p, bool) or int(p) != p or int(p) not in PRIMITIVES
        except (TypeError, ValueError, OverflowError):   # "x", None, nan: not a number at all
            bad = True
        if bad:
            raise InputError(f"{name}[{i}] = {p!r} is not a primitive number (1 to {len(PRIMITIVES)})")
        out.append(int(p))
    return tuple(out)
