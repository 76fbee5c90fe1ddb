"""What holds each pin when no program drives it: the pull resistors (as parts) and the firmware's ``gpio=`` lines.

labkit drives every output to a safe level while it runs (:mod:`labkit.hardware.safety`).
Before it runs (the seconds of a boot) and after its process ends (a crash, ``kill -9``, or a
kernel that returns released lines to inputs: ``dtparam=strict_gpiod``), software holds nothing;
two layers below it do:

1. **Pull resistors** (:func:`required_pulls`, as parts with designators: :func:`pull_parts`,
   :func:`bom_row`): one resistor per output that moves or grips, from the pin to the rail that
   is its safe level (an A4988 ENABLE up to 3V3; STEP, ULN2003 IN1-IN4, the magnet's switch and
   the servo line down to GND). They hold from the moment power is applied, whatever runs.
   Their value is the config's ``[pulls] ohms`` (default 10 kOhm).
2. **config.txt** ``gpio=`` lines (:func:`config_txt`): the Raspberry Pi firmware sets each
   listed pin's function, level and pull at boot, a few seconds after power is applied, before
   Linux starts, and the kernel leaves them so until a program claims the pin.

Every function takes ``robot`` as a shipped name (``"desktop_arm"``, ``"parallel_scara"``), a
robot ``.toml``, a loaded config or a Robot (ConfigError for an unknown name or an invalid
config). Nothing here drives a pin; :func:`~labkit.hardware.safety.drive_safe` does that from a
fresh process.
"""

import os
from collections import namedtuple
from os import PathLike

from labkit.errors import ConfigError
from labkit.hardware.config import load_config
from labkit.hardware.configs import is_robot_name, robot_config
from labkit.hardware.drivers import microstep_pins

__all__ = ["SAFE_LEVELS", "SafeLevel", "Pull", "PullPart", "pin_kinds", "safe_levels", "required_pulls",
           "wiring_requirements", "pull_parts", "ohms_text", "bom_row", "config_txt", "parse_config_txt"]

SafeLevel = namedtuple("SafeLevel", "level pull why")
SafeLevel.__doc__ = """What one kind of output is driven to when labkit releases it, and the pull resistor that
gives the same level while the line floats. ``level``: "high", "low" or "held" (kept at its last level: it
moves nothing); ``pull``: the resistor to fit, without its value (``[pulls] ohms`` gives that), or None where a
floating line is harmless."""

#: kind of pin (the kinds of :class:`labkit.maker.wiring.Wire`) -> its safe level and the pull it needs
SAFE_LEVELS = {
    "enable": SafeLevel("high", "pull-up to 3V3",
                        "A4988 ENABLE is active low: high disables the outputs. The carrier has no pull on EN, so a "
                        "floating line can enable the drivers"),
    "step": SafeLevel("low", "pull-down to GND",
                      "the A4988 translator counts STEP edges even while disabled; noise on a floating STEP shifts "
                      "the phase the motor jumps to when it is enabled again"),
    "dir": SafeLevel("held", None, "DIR is read only at a STEP edge; it moves nothing on its own"),
    "ms": SafeLevel("held", None, "MS1-MS3 choose the microstep mode (the A4988 pulls them down inside); they "
                    "move nothing on their own"),
    "uln": SafeLevel("low", "pull-down to GND",
                     "a high ULN2003 input switches a 28BYJ-48 coil on (the coil heats and the rotor jumps to that "
                     "phase)"),
    "magnet": SafeLevel("low", "pull-down to GND at the switch's input",
                        "a high input switches the magnet on (a floating MOSFET gate may too)"),
    "servo": SafeLevel("low", "pull-down to GND",
                       "a steady low is no pulse: the servo stops driving; noise on a floating line can look like "
                       "pulses"),
}

Pull = namedtuple("Pull", "level pull role kind why")
Pull.__doc__ = """A pull resistor a robot's wiring needs on one GPIO: ``level`` ("high"/"low") it must give a
floating line, ``pull`` the resistor text (value included), ``role`` the config key of the pin, ``kind``
(enable, step, uln, magnet, servo) and ``why``."""

PullPart = namedtuple("PullPart", "ref ohms rail bcm role kind goes_to")
PullPart.__doc__ = """One pull resistor as a part: designator ``ref`` ("R1", ...), ``ohms``, ``rail`` ("3V3" or
"GND": where its other leg goes), the GPIO ``bcm`` it holds, the pin's config ``role``, its ``kind`` and
``goes_to``, the driver terminal on the same wire (e.g. "left ULN2003 IN1")."""


# -- what each pin is -------------------------------------------------------------------------------

def _config(robot):
    """The normalised config of ``robot``: a shipped name, a .toml path, a loaded config or a Robot."""
    cfg = getattr(robot, "config", robot)
    if isinstance(cfg, dict) and "pins" in cfg and "joints" in cfg:
        return cfg
    if not isinstance(cfg, (str, PathLike)):
        raise ConfigError(f"{robot!r} is not a robot; give a shipped name (desktop_arm, parallel_scara), the path "
                          "of a robot .toml, a config from load_config or a Robot")
    return load_config(robot_config(cfg) if is_robot_name(cfg) else cfg)


def pin_kinds(robot):
    """``{bcm: (kind, role)}`` of every output pin of ``robot``, by BCM number (no inputs: the e-stop is left out).

    ``kind`` is one of :data:`SAFE_LEVELS`; ``role`` the config key the loader reports for the pin
    (``"a4988.enable_pin"``, ``"joints.left.pins[0] (IN1)"``...). A pin shared by several drivers appears once.

    Examples
    --------
    >>> from labkit.hardware.failsafe import pin_kinds
    >>> pin_kinds("parallel_scara")[12]
    ('magnet', 'gripper.pin')
    """
    cfg = _config(robot)
    role = {pin: key for key, pin in cfg["pins"].items()}
    out = {}
    for j in cfg["joints"]:
        if j["driver"] == "a4988":
            if j.get("enable_pin") is not None:
                out[j["enable_pin"]] = "enable"
            for p in j.get("ms_pins") or []:
                out[p] = "ms"
            out[j["step_pin"]], out[j["dir_pin"]] = "step", "dir"
        else:
            for p in j["pins"]:
                out[p] = "uln"
    if cfg["gripper"] is not None:
        out[cfg["gripper"]["pin"]] = cfg["gripper"]["type"]
    return {p: (k, role[p]) for p, k in sorted(out.items())}


def safe_levels(robot):
    """``{bcm: "high" | "low" | "held"}``, sorted by BCM number: the level every output of ``robot`` is left at when
    labkit releases it.

    Examples
    --------
    >>> from labkit.hardware.safety import safe_levels
    >>> safe_levels("desktop_arm")[4]          # the shared A4988 ENABLE: high = drivers off
    'high'
    """
    return {p: SAFE_LEVELS[k].level for p, (k, _) in pin_kinds(robot).items()}


def ohms_text(ohms, unit="kOhm"):
    """A resistor value as build notes write it: ``10000 -> "10 kOhm"``, ``4700 -> "4.7 kOhm"``.

    Up to 3 significant digits; ``unit`` "kOhm" (ASCII, for messages) or "kΩ" (drawings and build notes).

    Examples
    --------
    >>> from labkit.hardware.failsafe import ohms_text
    >>> ohms_text(10000), ohms_text(4700, "kΩ")
    ('10 kOhm', '4.7 kΩ')
    """
    return f"{float(ohms) / 1000:.3g} {unit}"


def required_pulls(robot):
    """The pull resistors ``robot``'s wiring needs so that a floating output line is safe.

    Software holds the safe levels only while the process runs (and, on Raspberry Pi OS's
    kernel, after it exits unless ``dtparam=strict_gpiod`` is set); at boot, after SIGKILL or a
    crash with ``strict_gpiod``, or whenever a line is an input, the line floats and only a
    resistor decides its level.

    Parameters
    ----------
    robot : str, Path, dict or Robot
        As the module docstring says.

    Returns
    -------
    dict of int to Pull
        Sorted by BCM number; DIR and MS pins (harmless when floating) and inputs are not listed.
        The resistor's value is the config's ``[pulls] ohms``.

    Examples
    --------
    >>> from labkit.hardware import required_pulls
    >>> pulls = required_pulls("desktop_arm")
    >>> {bcm: (p.kind, p.level) for bcm, p in pulls.items()}
    {4: ('enable', 'high'), 12: ('servo', 'low'), 17: ('step', 'low'), 22: ('step', 'low'), 24: ('step', 'low')}
    >>> pulls[4].role, pulls[4].pull
    ('a4988.enable_pin', '10 kOhm pull-up to 3V3')
    """
    cfg = _config(robot)
    value = ohms_text(cfg["pulls"]["ohms"])
    out = {}
    for p, (kind, role) in pin_kinds(cfg).items():
        s = SAFE_LEVELS[kind]
        if s.pull is not None:
            out[p] = Pull(s.level, f"{value} {s.pull}", role, kind, s.why)
    return out


def wiring_requirements(robot):
    """Lines of text for a robot's build notes: one per required pull, then what no resistor can fix.

    The last lines warn about an A4988 without a wired ENABLE (release cannot
    de-energise its coils) and about moving outputs on a pin pulled HIGH at
    power-on (BCM 0-8), which the pull must overcome (a 10 kOhm pull-down
    against the ~50-65 kOhm internal pull-up leaves about 0.5 V: low).

    Parameters
    ----------
    robot : str, Path, dict or Robot
        As the module docstring says.

    Returns
    -------
    list of str
        ``"GPIO<bcm> (<role>): <resistor>: <why>"`` per pull, then the warnings.

    Examples
    --------
    >>> from labkit.hardware import wiring_requirements
    >>> lines = wiring_requirements("parallel_scara")
    >>> len(lines)                          # 8 ULN2003 inputs and the magnet switch
    9
    >>> print(lines[0])
    GPIO12 (gripper.pin): 10 kOhm pull-down to GND at the switch's input: a high input switches the magnet on ...
    """
    cfg = _config(robot)
    lines = [f"GPIO{p} ({r.role}): {r.pull}: {r.why}" for p, r in required_pulls(cfg).items()]
    for j in cfg["joints"]:
        if j["driver"] == "a4988" and j.get("enable_pin") is None:
            lines.append(f"joints.{j['name']}: no enable_pin: labkit cannot disable this A4988, its coils carry "
                         "current whenever the motor supply is on; wire EN to a GPIO with a 10 kOhm pull-up")
    for p, r in required_pulls(cfg).items():
        if p <= 8 and r.level == "low":
            lines.append(f"GPIO{p} ({r.role}) is pulled HIGH from power-on until labkit claims it; the "
                         f"{ohms_text(cfg['pulls']['ohms'])} pull-down holds it low, a free GPIO 9-27 is better")
    return lines


# -- the resistors as parts -------------------------------------------------------------------------

def _goes_to(cfg):
    """``{bcm: text}``: the driver terminal each output's wire ends at (as the build notes name it)."""
    out, enables = {}, {}
    for j in cfg["joints"]:
        if j["driver"] == "a4988":
            out[j["step_pin"]] = f"{j['name']} A4988 STEP"
            out[j["dir_pin"]] = f"{j['name']} A4988 DIR"
            if j.get("enable_pin") is not None:
                enables.setdefault(j["enable_pin"], []).append(j["name"])
        else:
            for k, p in enumerate(j["pins"]):
                out[p] = f"{j['name']} ULN2003 IN{k + 1}"
    for p, names in enables.items():
        out[p] = f"{names[0]} A4988 ENABLE" if len(names) == 1 else f"ENABLE of all {len(names)} A4988"
    g = cfg["gripper"]
    if g is not None:
        out[g["pin"]] = "electromagnet module SIG" if g["type"] == "magnet" else "servo signal"
    return out


def pull_parts(robot):
    """The pull resistors of ``robot`` as parts: designators R1, R2, ... in BCM order, value and rail.

    Parameters
    ----------
    robot : str, Path, dict or Robot
        As the module docstring says.

    Returns
    -------
    list of PullPart
        One per :func:`required_pulls` entry.

    Examples
    --------
    >>> from labkit.hardware.failsafe import pull_parts
    >>> for r in pull_parts("desktop_arm")[:2]:
    ...     print(r.ref, r.ohms, r.rail, f"GPIO{r.bcm}", r.goes_to)
    R1 10000.0 3V3 GPIO4 ENABLE of all 3 A4988
    R2 10000.0 GND GPIO12 servo signal
    """
    cfg = _config(robot)
    where = _goes_to(cfg)
    return [PullPart(f"R{i}", cfg["pulls"]["ohms"], "3V3" if r.level == "high" else "GND", bcm, r.role, r.kind,
                     where[bcm]) for i, (bcm, r) in enumerate(required_pulls(cfg).items(), 1)]


def _refs(parts):
    """``"R1"``, ``"R1, R2"`` or ``"R2–R5"`` (consecutive designators as a range)."""
    nums = [int(p.ref[1:]) for p in parts]
    if len(nums) > 2 and nums == list(range(nums[0], nums[-1] + 1)):
        return f"R{nums[0]}–R{nums[-1]}"
    return ", ".join(p.ref for p in parts)


def bom_row(robot, price="0.05 each"):
    """The bill-of-materials row for ``robot``'s pull resistors, ``""`` when it needs none.

    ``| part | qty | price | notes |``, the columns of the robots' build notes (markdown), with
    ``price`` the price cell; the notes cell names each designator's GPIO and what it holds.

    Examples
    --------
    >>> from labkit.hardware.failsafe import bom_row
    >>> print(bom_row("parallel_scara"))
    | resistor 10 kΩ, 1/4 W, 5 % (R1–R9: pull-downs to GND) | 9 | 0.05 each | on the pull strip: R1 GPIO12 electromagnet module SIG, R2 GPIO16 right ULN2003 IN4, ... |
    """
    parts = pull_parts(robot)
    if not parts:
        return ""
    ups, downs = [p for p in parts if p.rail == "3V3"], [p for p in parts if p.rail == "GND"]
    what = "; ".join(f"{_refs(g)}: {label}" for g, label in ((ups, "pull-up to 3V3" if len(ups) == 1 else
                                                               "pull-ups to 3V3"),
                                                              (downs, "pull-down to GND" if len(downs) == 1 else
                                                               "pull-downs to GND")) if g)
    notes = ", ".join(f"{p.ref} GPIO{p.bcm} {p.goes_to}" for p in parts)
    return (f"| resistor {ohms_text(parts[0].ohms, 'kΩ')}, 1/4 W, 5 % ({what}) | {len(parts)} | {price} | on the "
            f"pull strip: {notes}; they hold every moving output safe while no program drives it "
            "([why](../README.md#when-a-program-stops-safe-states)) |")


# -- the firmware's layer: config.txt ----------------------------------------------------------------

def config_txt(robot):
    """``config.txt`` lines that make the Pi's firmware set ``robot``'s pins at boot, with comments.

    Each output gets ``gpio=<bcm>=op,dh,pu`` or ``op,dl,pd`` (an output driven high or low, and the
    chip's own pull the same way for whenever the line is an input) at its safe level (ENABLE high;
    STEP, ULN2003 IN, magnet, servo low), DIR low and MS1-MS3 at the config's microstep levels; the
    e-stop input gets ``ip,pu`` (an input with the pull-up its NC contact needs).
    Then ``dtparam=strict_gpiod``: a line a program releases (its exit, a crash, ``kill -9``) goes back
    to an input, where the pull resistor decides, instead of staying driven at whatever level the
    program left (Raspberry Pi OS keeps released outputs driven by default). An empty ``dtoverlay=``
    comes first: appended after the file's ``dtoverlay=`` lines, a ``dtparam`` would otherwise be
    taken as a parameter of the last overlay.

    Parameters
    ----------
    robot : str, Path, dict or Robot
        As the module docstring says.

    Returns
    -------
    str
        Ending with a newline; append it to ``/boot/firmware/config.txt`` (Bookworm) and reboot.

    Examples
    --------
    >>> from labkit.hardware.failsafe import config_txt
    >>> text = config_txt("parallel_scara")
    >>> [ln for ln in text.splitlines() if ln.startswith("gpio=")][:2]
    ['gpio=12=op,dl,pd', 'gpio=16=op,dl,pd']
    >>> print(next(ln for ln in text.splitlines() if "=ip" in ln))
    gpio=26=ip,pu
    """
    cfg = _config(robot)
    where = _goes_to(cfg)
    name = cfg["name"]
    levels = {}
    for j in cfg["joints"]:
        if j["driver"] == "a4988" and j.get("ms_pins"):
            for k, (p, lv) in enumerate(zip(j["ms_pins"], microstep_pins(j["microsteps"]))):
                levels[p] = ("high" if lv else "low", f"MS{k + 1} of the A4988, 1/{j['microsteps']} stepping")
    src = cfg.get("path", "its config")
    lines = [f"# labkit: {name} ({cfg['board']}), from {src}",
             "# the firmware sets these pins a few seconds after power-on, before Linux starts; the pull resistors",
             "# hold them before that. Append to /boot/firmware/config.txt and reboot:",
             f"#   labkit doctor --config-txt {os.path.splitext(os.path.basename(src))[0]} | sudo tee -a "
             "/boot/firmware/config.txt",
             "# [all]: these lines apply to every board, whatever section the file ended in",
             "[all]"]
    for p, (kind, role) in pin_kinds(cfg).items():
        level, what = levels.get(p, (SAFE_LEVELS[kind].level, where.get(p, role)))
        if level == "held":                   # DIR: low (moves nothing either way)
            level = "low"
        lines.append(f"# GPIO{p}: {what} ({role}): output driven {level}, the chip's pull {'up' if level == 'high' else 'down'}"
                     " too")
        lines.append(f"gpio={p}={'op,dh,pu' if level == 'high' else 'op,dl,pd'}")
    if cfg["estop_pin"] is not None:
        p = cfg["estop_pin"]
        lines.append(f"# GPIO{p}: e-stop input (robot.estop_pin), the mushroom's NC contact to GND: pull-up")
        lines.append(f"gpio={p}=ip,pu")
    lines.append("# end the last dtoverlay's parameter scope, so that the next dtparam is the base device tree's")
    lines.append("dtoverlay=")
    lines.append("# released lines return to inputs, where the pull resistors hold them safe (needs them fitted)")
    lines.append("dtparam=strict_gpiod")
    return "\n".join(lines) + "\n"


def parse_config_txt(text):
    r"""``{bcm: frozenset of attributes}`` in force after the ``gpio=`` lines of a config.txt ``text``.

    Understands single pins, ranges and comma lists (``gpio=5-7,9=op,dl``) and the attributes of the
    Raspberry Pi documentation (ip, op, a0-a5, dh, dl, pu, pd, pn/np; anything else is a ConfigError);
    a later line replaces a pin's function, level or pull. Other lines are ignored.

    Examples
    --------
    >>> from labkit.hardware.failsafe import parse_config_txt
    >>> parse_config_txt("gpio=4=op,dh\ngpio=5-6=ip,pu\ngpio=5=pd")[5] == {"ip", "pd"}
    True
    """
    groups = {"function": {"ip", "op", *(f"a{k}" for k in range(6))}, "level": {"dh", "dl"},
              "pull": {"pu", "pd", "pn", "np"}}
    out = {}
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line.startswith("gpio="):
            continue
        pins, sep, attrs = line[len("gpio="):].partition("=")
        try:
            bcm = []
            for part in pins.split(","):
                lo, _, hi = part.partition("-")
                bcm.extend(range(int(lo), int(hi or lo) + 1))
        except ValueError:
            raise ConfigError(f"config.txt line {n}: {raw!r}: bad pin set {pins!r}; allowed: 3, 3-4, 3-4,6,8") from None
        for a in (x.strip() for x in attrs.split(",")):
            group = next((g for g, names in groups.items() if a in names), None)
            if not sep or group is None:
                raise ConfigError(f"config.txt line {n}: {raw!r}: unknown attribute {a!r}; allowed: ip, op, a0-a5, "
                                  "dh, dl, pu, pd, pn/np")
            for p in bcm:
                cur = {x for x in out.get(p, ()) if x not in groups[group]}
                out[p] = frozenset(cur | {"pn" if a == "np" else a})
    return dict(sorted(out.items()))
