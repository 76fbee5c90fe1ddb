"""The three papers labkit is built from, and how to cite them.

Cite a paper in text as its key in brackets plus the section, equation, table
or figure, e.g. ``[DesktopArm] §4.2, Fig 9`` or ``[ParallelScara] eq 1``. The
references, as far as the paper texts give them, are in :data:`BIBLIOGRAPHY` and in the "References" section of
README.md. Fields the paper texts do not give are ``None``.
"""

BIBLIOGRAPHY = {
    "DesktopArm": {
        "title": ("Skill acquisition and controller design of a desktop robot manipulator "
                  "based on audio-visual information fusion"),
        "authors": None,
        "venue": None,
        "year": None,
    },
    "PandaHandover": {
        "title": "Vision-based robotic pick-and-handover maneuvers using variable impedance control",
        # the title page's "by" line is empty in the text; Appendix A ("my publication list") names him
        "authors": "QiGuang Chen",
        "venue": "thesis, Dalhousie University",
        "year": 2023,
    },
    "ParallelScara": {
        "title": "Vision-based control of a small educational parallel SCARA robot",
        "authors": None,
        "venue": None,
        "year": None,
    },
}


def cite(key):
    """Full reference of ``key`` (with or without brackets) as "Title (Authors, Venue Year)".

    Parts the paper texts do not give are left out; raises ``KeyError`` for an unknown key.

    Parameters
    ----------
    key : str
        A key of :data:`BIBLIOGRAPHY`, e.g. ``"PandaHandover"`` or ``"[PandaHandover]"``.

    Returns
    -------
    str
        The paper's title, followed by its authors, venue and year where known.

    Raises
    ------
    KeyError
        ``key`` is not one of the three papers.

    Examples
    --------
    >>> from labkit.bibliography import BIBLIOGRAPHY, cite
    >>> sorted(BIBLIOGRAPHY)
    ['DesktopArm', 'PandaHandover', 'ParallelScara']
    >>> print(cite("[PandaHandover]"))
    Vision-based robotic pick-and-handover maneuvers using variable impedance control (QiGuang Chen, thesis, Dalhousie University 2023)
    >>> print(cite("ParallelScara"))                 # no authors, venue or year in the paper text
    Vision-based control of a small educational parallel SCARA robot
    """
    entry = BIBLIOGRAPHY[key.strip("[]")]
    where = " ".join(str(p) for p in (entry["venue"], entry["year"]) if p)
    details = ", ".join(p for p in (entry["authors"], where) if p)
    return f"{entry['title']} ({details})" if details else entry["title"]
