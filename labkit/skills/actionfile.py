"""The action-group library as an XML action file ([DesktopArm] §2.2 and §5).

[DesktopArm] stores what the teach GUI defines in an XML file: per action, "the
direction and step parameters of the X, Y and Z motors", which the runtime
"reads in sequence and executes in sequence"; the speech module reads its
keywords from the same file (§4.2). labkit's skills library is one such file
in the **hardware runner's format** (:mod:`labkit.action_xml`, run by
:meth:`labkit.hardware.Robot.run_actions`), with a few attributes that the
runner ignores and this module reads::

    <actions robot="desktop_arm" version="1" library="labkit-skills">
      <!-- one group per action primitive (Table 4) -->
      <group name="P01" primitive="1" title="take test tube"
             keywords="take the test tube|pick up the test tube">
        <action><motor axis="x" dir="1" steps="1842"/></action>
        <gripper state="open"/>
        ...
      </group>
      ...
      <!-- one group per action group (Table 5): its primitives' items in order -->
      <group name="task1" primitives="1 4 2 9" title="Task 1"> ... </group>
    </actions>

* ``primitive`` (1-10), ``title`` and ``keywords`` (phrases separated by
  ``|``) mark a primitive's group; ``primitives`` (space-separated numbers)
  marks an action group, whose items must be exactly its primitives' items
  concatenated (checked on load: a hand-edited task that no longer matches
  is an error, not a silent divergence). Every group runs on the robot as is:
  ``robot.run_actions(path, group="task1")``.
* Each default primitive starts and ends at the home pose (every motor's
  steps sum to zero), so any sequence of primitives stays inside the joint
  limits that held for each one (the runner still checks every group whole
  before moving).
"""

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import resources

from labkit.errors import ConfigError, InputError
from labkit.action_xml import MAX_STEPS, read_actions_tree
from labkit.skills.keywords import all_phrases
from labkit.skills.library import PRIMITIVES, TASKS, check_sequence

__all__ = ["PrimitiveMotion", "SkillLibrary", "load_library", "save_library", "default_library",
           "make_default_library", "DEFAULT_FILE", "primitive_group_name"]

DEFAULT_FILE = "desktop_arm_skills.xml"


def primitive_group_name(number):
    """The group name of Table 4 primitive ``number`` in an action file: ``P01`` ... ``P10``.

    Examples
    --------
    >>> from labkit.skills import primitive_group_name
    >>> primitive_group_name(3), primitive_group_name(10)
    ('P03', 'P10')
    """
    return f"P{int(number):02d}"


@dataclass(frozen=True)
class PrimitiveMotion:
    """An action primitive with its robot motion in the hardware runner's item form.

    Parameters
    ----------
    number : int
        Table 4 number, 1-10.
    title : str
        Human-readable name (the group's ``title``).
    keywords : tuple of str
        Phrases that name the primitive in speech (the group's ``keywords``, ``|``-separated there).
    items : tuple
        ``("move", ((axis, signed_steps), ...), sync)``, ``("gripper", "grip" | "ungrip")`` and
        ``("wait", seconds)``; steps are signed motor (micro)steps.

    Examples
    --------
    >>> from labkit.skills import PrimitiveMotion
    >>> stir = PrimitiveMotion(3, "stir", ("stir",), (
    ...     ("move", (("y", 512), ("z", 512)), True),
    ...     ("wait", 0.5),
    ...     ("move", (("y", -512), ("z", -512)), True)))
    >>> stir.net_steps()   # comes back to where it started
    {'y': 0, 'z': 0}
    """

    number: int
    title: str
    keywords: tuple
    items: tuple

    def net_steps(self):
        """``{axis: net signed steps}`` over every move; all zero for a primitive that returns to its start pose.

        Examples
        --------
        Every default primitive starts and ends at the home pose:

        >>> from labkit.skills import default_library
        >>> default_library().primitives[1].net_steps()
        {'x': 0, 'y': 0, 'z': 0}
        """
        net = {}
        for it in self.items:
            if it[0] == "move":
                for axis, s in it[1]:
                    net[axis] = net.get(axis, 0) + s
        return net


@dataclass
class SkillLibrary:
    """Primitives with their motions and the action groups built from them.

    Parameters
    ----------
    primitives : dict of int to PrimitiveMotion
        Table 4 number -> the primitive with its motion.
    tasks : dict of str to tuple of int
        Action-group name -> its primitive sequence (Table 5).
    robot : str, optional
        The robot the steps are for (the file's ``robot``).
    task_titles : dict of str to str, optional
        Action-group name -> human-readable title.

    Examples
    --------
    >>> from labkit.skills import default_library
    >>> lib = default_library()
    >>> lib.robot, lib.tasks["task1"], lib.task_titles["task1"]
    ('desktop_arm', (1, 4, 2, 9), 'Task 1')
    >>> lib.primitives[2].title
    'shake test tube'
    >>> lib.primitives[2].items   # one unsynchronised move of the base, side to side
    (('move', (('x', 461), ('x', -922), ('x', 922), ('x', -922), ('x', 461)), False),)
    """

    primitives: dict                      # number -> PrimitiveMotion
    tasks: dict                           # name -> tuple of primitive numbers
    robot: str = "desktop_arm"
    task_titles: dict = field(default_factory=dict)

    def group_items(self, name):
        """Runner items of task ``name`` (its primitives' items, in order) or of a primitive's group (``"P01"``).

        Any other name is an InputError listing the tasks.

        Examples
        --------
        >>> from labkit.skills import default_library
        >>> lib = default_library()
        >>> lib.group_items("P01")[:2]   # take test tube: turn the base, open the gripper
        [('move', (('x', 1842),), True), ('gripper', 'ungrip')]
        >>> items = lib.group_items("task12")   # take (1), rinse (5), place (9)
        >>> items == lib.group_items("P01") + lib.group_items("P05") + lib.group_items("P09")
        True
        """
        if name in self.tasks:
            return [it for p in self.tasks[name] for it in self.primitives[p].items]
        for p in self.primitives.values():
            if name == primitive_group_name(p.number):
                return list(p.items)
        raise InputError(f"no group {name!r} in the library; tasks: {', '.join(self.tasks)}")

    def sequence_items(self, primitives):
        """Runner items of any sequence of Table 4 numbers (e.g. a recognised one): its primitives' items, in order.

        A number that is not a primitive, or has no motion in this library, is an InputError.

        Examples
        --------
        >>> from labkit.skills import default_library
        >>> lib = default_library()
        >>> lib.sequence_items([1, 4, 2, 9]) == lib.group_items("task1")
        True
        """
        seq = check_sequence(primitives)
        missing = [p for p in seq if p not in self.primitives]
        if missing:
            raise InputError(f"primitives {missing} have no motion in this library")
        return [it for p in seq for it in self.primitives[p].items]

    def groups(self):
        """``{group name: items}``, ``"P01"`` ... ``"P10"`` then every task: what the runner reads.

        Examples
        --------
        >>> from labkit.skills import default_library
        >>> groups = default_library().groups()
        >>> len(groups), list(groups)[:3], list(groups)[-1]
        (22, ['P01', 'P02', 'P03'], 'task12')
        """
        out = {primitive_group_name(n): list(p.items) for n, p in sorted(self.primitives.items())}
        out.update({name: self.group_items(name) for name in self.tasks})
        return out

    def keywords(self):
        """``{Table 4 number: keyword phrases}`` read from the action file ([DesktopArm] §4.2).

        The form :func:`~labkit.skills.extract_keywords` takes as ``phrases``.

        Examples
        --------
        >>> from labkit.skills import default_library, keyword_sequence
        >>> kw = default_library().keywords()
        >>> kw[7]
        ('grip the solid', 'clamp the solid', 'grip', 'pinch')
        >>> keyword_sequence("now pinch it", phrases=kw)
        [7]
        """
        return {n: p.keywords for n, p in self.primitives.items()}


def _item_xml(parent, item):
    kind = item[0]
    if kind == "move":
        a = ET.SubElement(parent, "action")
        if len(item) > 2 and not item[2]:
            a.set("sync", "false")
        for axis, s in item[1]:
            s = int(s)
            if abs(s) > MAX_STEPS:
                raise InputError(f"motor {axis}: {s} steps is beyond the runner's {MAX_STEPS}")
            ET.SubElement(a, "motor", axis=str(axis), dir="1" if s >= 0 else "0", steps=str(abs(s)))
    elif kind == "gripper":
        if item[1] not in ("grip", "ungrip"):
            raise InputError(f"gripper item {item!r}: state must be 'grip' or 'ungrip'")
        ET.SubElement(parent, "gripper", state="close" if item[1] == "grip" else "open")
    elif kind == "wait":
        s = float(item[1])
        if not (math.isfinite(s) and 0 <= s <= 60):
            raise InputError(f"wait {item[1]!r} s outside 0..60")
        ET.SubElement(parent, "wait", seconds=repr(s))
    else:
        raise InputError(f"unknown item {item!r}; items are move, gripper or wait")


def save_library(lib, path):
    """Write ``lib`` as an XML action file (the module docstring's); :func:`load_library` reads it back equal.

    Parameters
    ----------
    lib : SkillLibrary
        The library to write.
    path : str or os.PathLike
        Where to write it (overwritten if it exists).

    Returns
    -------
    str
        ``path``, as a string.

    Raises
    ------
    InputError
        For what the runner would refuse: a keyword that is empty or holds ``|``, a move beyond
        its step limit, an unknown item or gripper state, a wait outside 0-60 s.

    Examples
    --------
    >>> from labkit.skills import PrimitiveMotion, SkillLibrary, load_library, save_library
    >>> stir = PrimitiveMotion(3, "stir", ("stir", "mix"), (
    ...     ("move", (("y", 512), ("z", 512)), True), ("wait", 0.5),
    ...     ("move", (("y", -512), ("z", -512)), True)))
    >>> lib = SkillLibrary({3: stir}, {"stir2": (3, 3)})
    >>> save_library(lib, "stir.xml")
    'stir.xml'
    >>> print(open("stir.xml").read())   # doctest: +ELLIPSIS
    <?xml version='1.0' encoding='utf-8'?>
    <actions robot="desktop_arm" version="1" library="labkit-skills">
    ...
      <group name="P03" primitive="3" title="stir" keywords="stir|mix">
        <action>
          <motor axis="y" dir="1" steps="512" />
          <motor axis="z" dir="1" steps="512" />
        </action>
        <wait seconds="0.5" />
    ...
      <group name="stir2" primitives="3 3">
    ...
    >>> load_library("stir.xml") == lib   # lossless round trip
    True
    """
    root = ET.Element("actions", robot=lib.robot, version="1", library="labkit-skills")
    root.append(ET.Comment(" action primitives ([DesktopArm] Table 4): per-motor direction and steps "))
    for n, p in sorted(lib.primitives.items()):
        for k in p.keywords:
            if "|" in k or not k.strip():
                raise InputError(f"primitive {n} keyword {k!r}: keywords must be non-empty and contain no '|'")
        g = ET.SubElement(root, "group", name=primitive_group_name(n), primitive=str(n), title=p.title,
                          keywords="|".join(p.keywords))
        for it in p.items:
            _item_xml(g, it)
    root.append(ET.Comment(" action groups ([DesktopArm] Table 5): their primitives' items in order "))
    for name, seq in lib.tasks.items():
        g = ET.SubElement(root, "group", name=name, primitives=" ".join(map(str, seq)))
        if name in lib.task_titles:
            g.set("title", lib.task_titles[name])
        for it in lib.group_items(name):
            _item_xml(g, it)
    ET.indent(root)
    path = os.fspath(path)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
    return path


def _norm(item):
    if item[0] == "move":
        return ("move", tuple((str(a), int(s)) for a, s in item[1]), bool(item[2]))
    if item[0] == "wait":
        return ("wait", float(item[1]))
    return tuple(item)


def load_library(path):
    """Read a skills action file (as :func:`save_library` writes it) into a :class:`SkillLibrary`.

    Parameters
    ----------
    path : str or os.PathLike
        The XML file; it is parsed as :func:`labkit.action_xml.read_actions` parses any action file.

    Returns
    -------
    SkillLibrary
        Its groups with ``primitive="N"`` as primitives, those with ``primitives="..."`` as tasks.

    Raises
    ------
    ConfigError
        For a DTD, entity or XML bomb (refused by defusedxml), malformed XML or items, a bad
        ``primitive``/``primitives`` attribute, or a task whose items are not its primitives'.

    Examples
    --------
    >>> from labkit.skills import default_file, load_library
    >>> lib = load_library(default_file())
    >>> len(lib.primitives), len(lib.tasks), lib.tasks["task12"]
    (10, 12, (1, 5, 9))

    A file with a DTD (the way in for XML bombs and external entities) is refused:

    >>> with open("bomb.xml", "w") as f:
    ...     _ = f.write('<!DOCTYPE a [<!ENTITY x "xx">]><actions>&x;</actions>')
    >>> load_library("bomb.xml")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: bomb.xml: refused: DTDForbidden (...); action files may not contain a DTD, ...
    """
    path = os.fspath(path)
    groups, root = read_actions_tree(path)  # size limit, defusedxml, item validation; parsed once
    prims, tasks, titles = {}, {}, {}
    for g in root:
        if not isinstance(g.tag, str) or g.tag != "group":
            continue
        name = g.get("name")
        items = tuple(_norm(it) for it in groups[name])
        if g.get("primitive") is not None:
            try:
                n = int(g.get("primitive"))
            except ValueError:
                raise ConfigError(f"{path}: group {name!r}: primitive={g.get('primitive')!r} is not a number") from None
            if n not in PRIMITIVES:
                raise ConfigError(f"{path}: group {name!r}: primitive {n} is not in Table 4 (1 to {len(PRIMITIVES)})")
            if n in prims:
                raise ConfigError(f"{path}: primitive {n} is defined twice")
            kw = tuple(k.strip() for k in (g.get("keywords") or "").split("|") if k.strip())
            prims[n] = PrimitiveMotion(n, g.get("title") or PRIMITIVES[n].name, kw, items)
        elif g.get("primitives") is not None:
            try:
                seq = check_sequence([int(t) for t in g.get("primitives").split()], f"group {name!r} primitives")
            except (ValueError, InputError) as exc:
                raise ConfigError(f"{path}: group {name!r}: {exc}") from None
            tasks[name] = (seq, items)
            if g.get("title") is not None:
                titles[name] = g.get("title")
    lib_tasks = {}
    for name, (seq, items) in tasks.items():
        missing = sorted({p for p in seq if p not in prims})
        if missing:
            raise ConfigError(f"{path}: task {name!r} uses primitives {missing} that have no group here")
        expect = tuple(it for p in seq for it in prims[p].items)
        if items != expect:
            raise ConfigError(f"{path}: task {name!r}: its items are not the items of primitives "
                              f"{' '.join(map(str, seq))} in order; edit the primitive groups and save the "
                              "library again (labkit.skills.save_library)")
        lib_tasks[name] = seq
    if not prims:
        raise ConfigError(f"{path}: no primitive groups (groups with a primitive=\"N\" attribute)")
    return SkillLibrary(prims, lib_tasks, root.get("robot", ""), titles)


# -- the default library (desktop arm, hardware/desktop_arm.toml) ------------------------------
# Steps are the A4988's 1/16 microsteps; the config's gear ratios give about 46.1 steps/deg on the
# base (x, 57/11) and 170.7 steps/deg on shoulder (y) and elbow (z) (3591/187). From the home pose
# (0, 45, 75) deg every primitive stays within Table 3's ranges and returns home.
_X, _YZ = 46.06, 170.67


def _deg(axis, d):
    return int(round(d * (_X if axis == "x" else _YZ)))


def _mv(*pairs, sync=True):
    return ("move", tuple((a, _deg(a, d)) for a, d in pairs), sync)


def _reach(base_deg, down_y, down_z, grip):
    """Turn to ``base_deg``, come down, grip/ungrip, go up, turn back."""
    g = ("gripper", grip)
    pre = (("gripper", "ungrip"),) if grip == "grip" else ()
    return (_mv(("x", base_deg)),) + pre + (_mv(("y", down_y), ("z", down_z)), g, ("wait", 0.3),
                                            _mv(("y", -down_y), ("z", -down_z)), _mv(("x", -base_deg)))


def _default_items():
    s = _deg("x", 10)
    shake = tuple(("move", (("x", k * s),), True) for k in (1, -2, 2, -2, 1))
    circle = (_mv(("y", 3), ("z", 3)), _mv(("y", -3), ("z", 3)), _mv(("y", -3), ("z", -3)), _mv(("y", 3), ("z", -3)))
    return {
        1: _reach(40, 15, -10, "grip"),
        2: (("move", tuple(m[1][0] for m in shake), False),),
        3: circle * 2,
        4: (_mv(("y", -10)), ("wait", 0.5)) + (_mv(("z", 1.5)), _mv(("z", -1.5))) * 3 + (_mv(("y", 10)),),
        5: (_mv(("x", -20)),) + (_mv(("z", 5)), _mv(("z", -5))) * 2 + (_mv(("x", 20)),),
        6: _reach(-40, 15, -10, "grip"),
        7: (("gripper", "ungrip"), _mv(("y", 20), ("z", -10)), ("gripper", "grip"), ("wait", 0.3),
            _mv(("y", -20), ("z", 10))),
        8: _reach(20, 10, 0, "ungrip"),
        9: _reach(40, 15, -10, "ungrip"),
        10: (_mv(("y", -20), ("z", -20)), ("wait", 1.0), _mv(("y", 20), ("z", 20))),
    }


def make_default_library():
    """The default desktop-arm library, built in code: what ``data/desktop_arm_skills.xml`` holds.

    ``python -m labkit.skills.actionfile`` writes it to the shipped file.

    Returns
    -------
    SkillLibrary
        The ten primitives of [DesktopArm] Table 4, in the 1/16 microsteps of
        ``hardware/desktop_arm.toml``, each starting and ending at home, and the twelve tasks of Table 5.

    Examples
    --------
    >>> from labkit.skills import default_library, make_default_library
    >>> lib = make_default_library()
    >>> lib == default_library()   # the shipped file is up to date
    True
    >>> all(set(p.net_steps().values()) == {0} for p in lib.primitives.values())
    True
    """
    items = _default_items()
    prims = {n: PrimitiveMotion(n, p.name, all_phrases(n), tuple(_norm(it) for it in items[n]))
             for n, p in PRIMITIVES.items()}
    titles = {name: f"Task {name[4:]}" for name in TASKS}
    return SkillLibrary(prims, dict(TASKS), "desktop_arm", titles)


def default_library():
    """The desktop arm's ten primitives and twelve tasks: the :class:`SkillLibrary` of :func:`default_file`.

    Examples
    --------
    >>> from labkit.skills import default_library
    >>> lib = default_library()
    >>> sorted(lib.primitives) == list(range(1, 11)), len(lib.tasks)
    (True, 12)
    >>> lib.primitives[4].title, lib.primitives[4].keywords[0]
    ('liquid titration', 'titrate the liquid')
    """
    return load_library(default_file())


def default_file():
    """Absolute path of the shipped ``desktop_arm_skills.xml``, which the hardware runner reads as is.

    Examples
    --------
    >>> import os
    >>> from labkit.skills import default_file
    >>> path = default_file()
    >>> os.path.basename(path), os.path.exists(path)
    ('desktop_arm_skills.xml', True)
    """
    return str(resources.files("labkit.skills").joinpath("data", DEFAULT_FILE))


__all__ += ["default_file"]

if __name__ == "__main__":  # python -m labkit.skills.actionfile  regenerates the shipped file
    print(save_library(make_default_library(), default_file()))
