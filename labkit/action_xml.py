"""XML action files ([DesktopArm] §2.2 and §5): action groups of per-motor direction and steps.

[DesktopArm] stores taught motions in an XML file; the runtime "reads the
corresponding direction and step parameters of the X, Y and Z motors in
sequence, executes them in sequence", with step parameters up to 10 240.
labkit's schema (version 1)::

    <actions robot="desktop_arm" version="1">
      <group name="ACT_G0">
        <action>                               <!-- one move: its motors run synchronised -->
          <motor axis="x" dir="1" steps="1024"/>   <!-- dir: 1 or + positive, 0 or - negative -->
          <motor axis="y" dir="0" steps="512"/>
        </action>
        <gripper state="close"/>               <!-- close/open (claw) or on/off (magnet) -->
        <wait seconds="0.5"/>
      </group>
    </actions>

``axis`` is a joint's ``axis`` (x, y, z) or ``name`` from the robot config;
``steps`` are driver (micro)steps, 0..10240. A ``sync="false"`` attribute on an
``<action>`` runs its motors one after another in document order.

Files are parsed with defusedxml with DTDs forbidden, so entity-expansion
bombs and external entities are refused, and files over 1 MB are refused
before parsing.
"""

import os
import xml.etree.ElementTree as ET

import defusedxml
import defusedxml.ElementTree as DET

from labkit.errors import ConfigError

__all__ = ["read_actions", "read_actions_tree", "write_actions", "MAX_STEPS", "MAX_FILE_BYTES"]

#: [DesktopArm] §5: "the maximum is 10,240"
MAX_STEPS = 10240
MAX_FILE_BYTES = 1_000_000
_DIRS = {"1": 1, "+": 1, "+1": 1, "0": -1, "-": -1, "-1": -1}
_GRIP = {"close": "grip", "on": "grip", "open": "ungrip", "off": "ungrip"}


def read_actions(path):
    """Parse an action file into ``{group name: [item, ...]}``, groups and items in document order.

    Items are ``("move", [(axis, signed_steps), ...], sync)`` (driver (micro)steps, negative
    for ``dir="0"``), ``("gripper", "grip" | "ungrip")`` and ``("wait", seconds)``.

    Raises
    ------
    ConfigError
        For a missing file, a DTD/entity/external reference, malformed XML, an unknown
        element or attribute value, or steps outside 0..10240; the message names the file
        and the group.

    Examples
    --------
    >>> from labkit.hardware import read_actions, write_actions
    >>> groups = {"ACT_G0": [("move", [("x", 1024), ("y", -512)], True),
    ...                      ("gripper", "grip"), ("wait", 0.5)]}
    >>> write_actions("pick.xml", groups, robot="desktop_arm")
    >>> read_actions("pick.xml")
    {'ACT_G0': [('move', [('x', 1024), ('y', -512)], True), ('gripper', 'grip'), ('wait', 0.5)]}
    >>> read_actions("pick.xml") == groups       # a lossless round trip
    True
    """
    return read_actions_tree(path)[0]


def read_actions_tree(path):
    """:func:`read_actions` plus the parsed root element, for readers of extra attributes.

    Parameters
    ----------
    path : str or os.PathLike
        The action file (as :func:`read_actions` takes it, with its errors).

    Returns
    -------
    groups : dict
        As :func:`read_actions` returns.
    root : xml.etree.ElementTree.Element
        The ``<actions>`` element.
    """
    path = os.fspath(path)
    try:
        size = os.path.getsize(path)
    except OSError:
        raise ConfigError(f"action file {path!r} not found") from None
    if size > MAX_FILE_BYTES:
        raise ConfigError(f"{path}: {size} bytes is over the {MAX_FILE_BYTES}-byte limit for action files")
    try:
        root = DET.parse(path, forbid_dtd=True, forbid_entities=True, forbid_external=True).getroot()
    except defusedxml.DefusedXmlException as exc:
        raise ConfigError(f"{path}: refused: {type(exc).__name__} ({exc}); action files may not contain a "
                          "DTD, entities or external references") from None
    except ET.ParseError as exc:
        raise ConfigError(f"{path}: not well-formed XML: {exc}") from None
    if root.tag != "actions":
        raise ConfigError(f"{path}: root element is <{root.tag}>; expected <actions>")
    groups = {}
    for g in root:
        if g.tag != "group":
            raise ConfigError(f"{path}: <{g.tag}> under <actions>; only <group> is allowed")
        name = g.get("name")
        if not name:
            raise ConfigError(f"{path}: a <group> has no name attribute")
        if name in groups:
            raise ConfigError(f"{path}: group {name!r} appears twice")
        groups[name] = [_item(el, f"{path}: group {name!r}") for el in g]
    if not groups:
        raise ConfigError(f"{path}: no <group> found")
    return groups, root


def _item(el, where):
    if el.tag == "action":
        sync = el.get("sync", "true").lower()
        if sync not in ("true", "false"):
            raise ConfigError(f"{where}: <action sync={sync!r}>; allowed: true, false")
        motors = []
        for m in el:
            if m.tag != "motor":
                raise ConfigError(f"{where}: <{m.tag}> inside <action>; only <motor> is allowed")
            axis, d, steps = m.get("axis"), m.get("dir", "1"), m.get("steps")
            if not axis:
                raise ConfigError(f"{where}: a <motor> has no axis")
            if d not in _DIRS:
                raise ConfigError(f"{where}: motor {axis} dir={d!r}; allowed: 1/+ (positive), 0/- (negative)")
            try:
                n = int(steps)
            except (TypeError, ValueError):
                raise ConfigError(f"{where}: motor {axis} steps={steps!r} is not an integer") from None
            if not 0 <= n <= MAX_STEPS:
                raise ConfigError(f"{where}: motor {axis} steps={n} outside 0..{MAX_STEPS} ([DesktopArm] §5)")
            motors.append((axis, _DIRS[d] * n))
        return ("move", motors, sync == "true")
    if el.tag == "gripper":
        st = (el.get("state") or "").lower()
        if st not in _GRIP:
            raise ConfigError(f"{where}: <gripper state={st!r}>; allowed: close, open, on, off")
        return ("gripper", _GRIP[st])
    if el.tag == "wait":
        try:
            s = float(el.get("seconds"))
        except (TypeError, ValueError):
            raise ConfigError(f"{where}: <wait> needs seconds=\"number\"") from None
        if not 0 <= s <= 60:
            raise ConfigError(f"{where}: <wait seconds={s}> outside 0..60")
        return ("wait", s)
    raise ConfigError(f"{where}: unknown element <{el.tag}>; allowed: action, gripper, wait")


def write_actions(path, groups, robot=""):
    """Write ``{name: items}`` (as returned by :func:`read_actions`) to an action file.

    Parameters
    ----------
    path : str or os.PathLike
        File to write (UTF-8 XML with declaration; overwritten if it exists).
    groups : dict of str to list of tuple
        Group name -> items: ``("move", [(axis, signed_steps), ...][, sync])``,
        ``("gripper", "grip" | "ungrip")`` or ``("wait", seconds)``. A negative
        step count is written as ``dir="0"``; ``sync=False`` as ``sync="false"``.
    robot : str, optional
        Robot config name stored in the root's ``robot`` attribute.

    Examples
    --------
    >>> from labkit.hardware import write_actions
    >>> write_actions("wave.xml", {"ACT_G0": [("move", [("z", -300)], False)]}, robot="desktop_arm")
    >>> print(open("wave.xml").read())  # doctest: +NORMALIZE_WHITESPACE
    <?xml version='1.0' encoding='utf-8'?>
    <actions robot="desktop_arm" version="1">
      <group name="ACT_G0">
        <action sync="false">
          <motor axis="z" dir="0" steps="300" />
        </action>
      </group>
    </actions>
    """
    root = ET.Element("actions", robot=robot, version="1")
    for name, items in groups.items():
        g = ET.SubElement(root, "group", name=name)
        for item in items:
            if item[0] == "move":
                a = ET.SubElement(g, "action")
                if len(item) > 2 and not item[2]:
                    a.set("sync", "false")
                for axis, s in item[1]:
                    ET.SubElement(a, "motor", axis=str(axis), dir="1" if s >= 0 else "0", steps=str(abs(int(s))))
            elif item[0] == "gripper":
                ET.SubElement(g, "gripper", state="close" if item[1] == "grip" else "open")
            elif item[0] == "wait":
                ET.SubElement(g, "wait", seconds=repr(float(item[1])))
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
