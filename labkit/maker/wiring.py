"""Wiring diagrams drawn from the robot configs, so a drawn pin is the pin the code drives.

:func:`wiring_plan` reads a robot config through the loader :func:`~labkit.hardware.robot.load_robot`
uses (:func:`~labkit.hardware.configs.robot_config` for a shipped name, then
:func:`~labkit.hardware.config.load_config`) and lists every wire from the Raspberry Pi's 40-pin header
(BCM number, physical pin) to a driver terminal; :func:`wiring_graph` lays that out with Graphviz
(Debian's ``graphviz`` + the Python ``graphviz`` package, imported inside the function) and
:func:`draw_wiring` writes SVG and PNG (``labkit wiring ROBOT --out FILE``).

The drawing shows the header (BCM and physical numbers, 5 V / 3V3 / GND), each driver board with
its pins, the motors, the gripper, the motor supply *separate* from the Pi's, a fuse and a hardware
emergency-stop switch in the motor supply line (one NC contact), and the software e-stop input on its
second NC contact (open = stop, so a cut wire stops too), labelled as what it is: a watched input, not a
safety function. Pins pulled up at power-on (BCM 0-8; 9-27 are pulled down,
BCM2711/BCM2837 reset state) that drive something that moves or grips are flagged.
"""

import html
import os
from collections import namedtuple
from pathlib import Path

from labkit.errors import ConfigError, HardwareError
from labkit.hardware.config import load_config
from labkit.hardware.configs import is_robot_name, robot_config
from labkit.hardware.drivers import microstep_pins
from labkit.hardware.failsafe import ohms_text, pull_parts, required_pulls
from labkit.hardware.header import HEADER, physical_pin

__all__ = ["Wire", "boot_pull", "boot_warnings", "draw_wiring", "wiring_command",
           "wiring_graph", "wiring_plan"]

_MOVES = {"step": "a rising edge is one microstep", "uln": "holds a coil on: the rotor jumps to that phase",
          "magnet": "switches the magnet on", "servo": "a steady high is no servo pulse: many servos run to an end"}

Wire = namedtuple("Wire", "bcm physical device terminal kind role")
Wire.__doc__ = """One wire from a header pin: ``device``/``terminal`` it goes to, ``kind`` (step, dir, enable, ms,
uln, magnet, servo, estop) and ``role``, the config key the loader reports for that pin.

Parameters
----------
bcm : int
    The GPIO's BCM number.
physical : int
    Its pin on the 40-pin header (1-40, :func:`physical_pin`).
device : str
    The node it goes to: ``"drv_<joint>"``, ``"bus"`` (a pin shared by several A4988 boards),
    ``"magnet"``, ``"servo"`` or ``"estop"``.
terminal : str
    The device's terminal ("STEP", "DIR", "EN", "MS1", "IN1", "SIG", "NC", ...).
kind : str
    step, dir, enable, ms, uln, magnet, servo or estop.
role : str
    The config key of the pin, as the loader names it (e.g. ``"joints.left.pins[0] (IN1)"``).

Examples
--------
>>> from labkit.maker.wiring import wiring_plan
>>> _, wires = wiring_plan("parallel_scara")
>>> w = wires[0]
>>> w.bcm, w.physical, w.device, w.terminal, w.kind
(17, 11, 'drv_left', 'IN1', 'uln')
"""

_FONT = "Helvetica"
_PULL_BG = {"high": "#ffe082", "low": "#b3e5fc"}
_POWER_BG = {"5V": "#ef9a9a", "3V3": "#ffcc80", "GND": "#bdbdbd"}
_KIND_COLOR = {"step": "#1565c0", "dir": "#6a1b9a", "enable": "#00838f", "ms": "#558b2f", "uln": "#1565c0",
               "magnet": "#ad1457", "servo": "#ad1457", "estop": "#d50000"}


def boot_pull(bcm):
    """``"high"`` or ``"low"``: the pull a GPIO has from power-on until software sets it (BCM 0-8 up, 9-27 down).

    Parameters
    ----------
    bcm : int
        BCM GPIO number, 0-27.

    Returns
    -------
    str
        ``"high"`` or ``"low"`` (the BCM2711/BCM2837 reset state).

    Raises
    ------
    ConfigError
        If ``bcm`` is not a GPIO on the header.

    Examples
    --------
    >>> from labkit.maker.wiring import boot_pull
    >>> boot_pull(4), boot_pull(17)       # a magnet on GPIO4 would switch on while the Pi boots
    ('high', 'low')
    """
    physical_pin(bcm)
    return "high" if bcm <= 8 else "low"


def _load(robot):
    """The normalised config of ``robot`` (a shipped name, a .toml path, or an already loaded config dict)."""
    if isinstance(robot, dict) and "pins" in robot and "joints" in robot:
        return robot
    if is_robot_name(robot):
        robot = robot_config(robot)
    return load_config(robot)


def wiring_plan(robot):
    """The config and every header wire of ``robot``, from the same loader the runtime uses.

    Parameters
    ----------
    robot : str, Path or dict
        ``"desktop_arm"``, ``"parallel_scara"``, the path of a robot ``.toml``, or a config returned by
        :func:`~labkit.hardware.config.load_config`.

    Returns
    -------
    cfg : dict
        The loaded config.
    wires : list of Wire
        One per (pin, terminal); a pin shared by several A4988 boards (common ENABLE, MS1-MS3) goes to the
        ``"bus"`` device once.

    Raises
    ------
    ConfigError
        What the loader refuses (a pin outside GPIO 2-27, a power pin, a pin used twice; the message names the key).
    HardwareError
        If a config pin is not drawn (a config key this module does not know yet), so no pin goes missing silently.

    Examples
    --------
    >>> from labkit.maker.wiring import wiring_plan
    >>> cfg, wires = wiring_plan("desktop_arm")
    >>> len(wires), wires[0]                  # ENABLE is shared by the three A4988 boards: one bus wire
    (12, Wire(bcm=4, physical=7, device='bus', terminal='EN', kind='enable', role='a4988.enable_pin'))
    >>> sorted({w.kind for w in wires})
    ['dir', 'enable', 'estop', 'ms', 'servo', 'step']
    """
    cfg = _load(robot)
    role = {pin: key for key, pin in cfg["pins"].items()}  # the loader's {config key: BCM pin}
    wires = []
    a4988 = [j for j in cfg["joints"] if j["driver"] == "a4988"]
    for key, term, kind in (("enable_pin", "EN", "enable"), ("ms_pins", "MS", "ms")):
        per_pin = {}
        for j in a4988:
            pins = j.get(key)
            pins = [] if pins is None else (pins if isinstance(pins, list) else [pins])
            for k, p in enumerate(pins):
                per_pin.setdefault(p, []).append((j["name"], term if kind == "enable" else f"MS{k + 1}"))
        for p, users in per_pin.items():
            if len(users) > 1:
                wires.append(Wire(p, physical_pin(p), "bus", users[0][1], kind, role[p]))
            else:
                wires.append(Wire(p, physical_pin(p), f"drv_{users[0][0]}", users[0][1], kind, role[p]))
    for j in cfg["joints"]:
        if j["driver"] == "a4988":
            for key, term, kind in (("step_pin", "STEP", "step"), ("dir_pin", "DIR", "dir")):
                wires.append(Wire(j[key], physical_pin(j[key]), f"drv_{j['name']}", term, kind, role[j[key]]))
        else:
            for k, p in enumerate(j["pins"]):
                wires.append(Wire(p, physical_pin(p), f"drv_{j['name']}", f"IN{k + 1}", "uln", role[p]))
    g = cfg["gripper"]
    if g is not None:
        dev, term = ("magnet", "SIG") if g["type"] == "magnet" else ("servo", "SIG")
        wires.append(Wire(g["pin"], physical_pin(g["pin"]), dev, term, g["type"], role[g["pin"]]))
    if cfg["estop_pin"] is not None:
        wires.append(Wire(cfg["estop_pin"], physical_pin(cfg["estop_pin"]), "estop", "NC", "estop",
                          role[cfg["estop_pin"]]))
    missing = sorted(set(role) - {w.bcm for w in wires})
    if missing:
        raise HardwareError(f"{cfg['name']}: pins {missing} ({', '.join(role[p] for p in missing)}) are in the "
                            "config but labkit.maker.wiring does not know how to draw them")
    return cfg, wires


def boot_warnings(robot):
    """Boot-time hazards of ``robot``'s pins: list of ``(level, text)``, level "warning" or "note".

    A moving or gripping output (STEP, ULN2003 IN, magnet, servo) on a pin pulled HIGH at power-on acts
    before labkit runs; so does an A4988 ENABLE (active low) on a pin pulled LOW. Suggests free GPIO 9-27.

    Parameters
    ----------
    robot : str, Path, dict or (dict, list of Wire)
        What :func:`wiring_plan` takes, or its answer.

    Returns
    -------
    list of (str, str)
        ``(level, text)`` per finding, in header order; empty when nothing is worth saying.

    Examples
    --------
    >>> from labkit.maker.wiring import boot_warnings
    >>> boot_warnings("parallel_scara")                   # GPIO12 (magnet) is pulled low: nothing to warn
    []
    >>> for level, text in boot_warnings("desktop_arm")[:2]:
    ...     print(level, text)
    note GPIO4 (pin 7, a4988.enable_pin): ENABLE is pulled high at power-on, so the drivers stay off while the Pi boots (good).
    note GPIO5 (pin 29, a4988.ms_pins[0] (MS1)) is pulled high at power-on; harmless (MS1 moves nothing).
    """
    _, wires = robot if isinstance(robot, tuple) else wiring_plan(robot)
    used = {w.bcm for w in wires}
    free = sorted((p for p in range(9, 28) if p not in used and p not in (14, 15)), key=lambda p: (p in (9, 10, 11), p))
    alt = ", ".join(f"GPIO{p} (pin {physical_pin(p)})" for p in free[:3])
    out = []
    for w in sorted({(w.bcm, w.kind, w.role): w for w in wires}.values(), key=lambda w: w.physical):
        pull, where = boot_pull(w.bcm), f"GPIO{w.bcm} (pin {w.physical}, {w.role})"
        if w.kind in _MOVES and pull == "high":
            out.append(("warning", f"{where} is pulled HIGH from power-on until labkit claims it: "
                        f"{_MOVES[w.kind]} while the Pi boots. Move it to a free GPIO 9-27 ({alt}) or add a "
                        "10 kOhm pull-down to GND."))
        elif w.kind == "enable" and pull == "low":
            out.append(("warning", f"{where}: A4988 ENABLE is active low and this pin is pulled LOW at power-on: "
                        f"the drivers are enabled while the Pi boots. Use a GPIO 2-8 pin or a 10 kOhm pull-up."))
        elif w.kind == "enable":
            out.append(("note", f"{where}: ENABLE is pulled high at power-on, so the drivers stay off while the "
                        "Pi boots (good)."))
        elif w.kind in ("ms", "dir") and pull == "high":
            out.append(("note", f"{where} is pulled high at power-on; harmless ({w.terminal} moves nothing)."))
        if w.bcm in (2, 3) and w.kind in _MOVES:
            out.append(("warning", f"{where}: GPIO2/3 have 1.8 kOhm pull-ups on the board (I2C): always high "
                        "when not driven."))
    return out


def _esc(text):
    return html.escape(str(text), quote=True)


def _pi_label(cfg, wires, power_roles, flagged):
    by_phys = {}
    for w in wires:
        by_phys.setdefault(w.physical, w)
    board = cfg["board"]
    rows = [f'<TR><TD COLSPAN="6" PORT="usb" BGCOLOR="#2e7d32"><FONT COLOR="white"><B>{board}</B>: 40-pin header J8, '
            'component side</FONT></TD></TR>',
            '<TR><TD COLSPAN="6">pin 1 = square pad; odd pins nearer the board centre</TD></TR>']
    for r in range(20):
        cells = []
        for phys in (2 * r + 1, 2 * r + 2):
            name = HEADER[phys - 1]
            w = by_phys.get(phys)
            if isinstance(name, int):
                text, bg = f"GPIO{name}", _PULL_BG[boot_pull(name)]
            else:
                text, bg = name, _POWER_BG[name]
            use = ""
            if w is not None:
                use, text = _esc(w.role), f"<B>{_esc(text)}</B>"
                if w.bcm in flagged:
                    use = f'<FONT COLOR="#d50000"><B>{use} ⚠ {boot_pull(w.bcm)} at boot</B></FONT>'
                    bg = "#ff8a80"
            elif phys in power_roles:
                use, text = _esc(power_roles[phys]), f"<B>{_esc(text)}</B>"
            name_td = f'<TD BGCOLOR="{bg}">{text}</TD>'
            num_td = f'<TD BGCOLOR="#424242"><FONT COLOR="white">{phys}</FONT></TD>'
            use_td = f'<TD PORT="p{phys}" ALIGN="{"RIGHT" if phys % 2 else "LEFT"}">{use}</TD>'
            cells.append((use_td, name_td, num_td) if phys % 2 else (num_td, name_td, use_td))
        rows.append("<TR>" + "".join(cells[0]) + "".join(cells[1]) + "</TR>")
    rows.append(f'<TR><TD COLSPAN="3" BGCOLOR="{_PULL_BG["high"]}">pulled HIGH at power-on (GPIO 0-8)</TD>'
                f'<TD COLSPAN="3" BGCOLOR="{_PULL_BG["low"]}">pulled LOW at power-on (GPIO 9-27)</TD></TR>')
    return "<" + '<TABLE BORDER="0" CELLBORDER="1" CELLSPACING="0" CELLPADDING="3">' + "".join(rows) + "</TABLE>>"


def _board(title, ports, facing_pi_right, color="#eeeeee"):
    """HTML table of a board: ``ports`` = (side facing the Pi, far side), each a list of (port, text)."""
    near, far = ports
    n, cols = max(len(near), len(far)), 2 if far and near else 1
    near, far = near + [(None, "")] * (n - len(near)), far + [(None, "")] * (n - len(far))
    rows = [f'<TR><TD COLSPAN="{cols}" BGCOLOR="{color}"><B>{title}</B></TD></TR>']
    for (pa, ta), (pb, tb) in zip(near, far):
        a = f'<TD PORT="{pa}">{ta}</TD>' if pa else f"<TD>{ta}</TD>"
        b = f'<TD PORT="{pb}">{tb}</TD>' if pb else f"<TD>{tb}</TD>"
        if cols == 1:
            rows.append(f"<TR>{a if near[0][0] else b}</TR>")
        else:
            rows.append(f"<TR>{b}{a}</TR>" if facing_pi_right else f"<TR>{a}{b}</TR>")
    return "<" + '<TABLE BORDER="0" CELLBORDER="1" CELLSPACING="0" CELLPADDING="3">' + "".join(rows) + "</TABLE>>"


def _box(port, text, bg):
    """One-cell node (``text`` is HTML) with one port."""
    return (f"<<TABLE BORDER='0' CELLBORDER='1' CELLSPACING='0' CELLPADDING='4'><TR><TD PORT='{port}' "
            f"BGCOLOR='{bg}'>{text}</TD></TR></TABLE>>")


def _nearest_gnd(phys, avoid=()):
    """The GND pin nearest ``phys`` in the same column (odd/even), else any."""
    gnds = [i + 1 for i, n in enumerate(HEADER) if n == "GND" and i + 1 not in avoid]
    same = [p for p in gnds if p % 2 == phys % 2] or gnds
    return min(same, key=lambda p: abs(p - phys))


def _ports(*pairs):
    return [(p, _esc(t)) for p, t in pairs]


def wiring_graph(robot):
    """A :class:`graphviz.Graph` of ``robot``'s wiring (see :func:`wiring_plan`); render it with :func:`draw_wiring`.

    Parameters
    ----------
    robot : str, Path or dict
        A shipped name, a robot ``.toml`` path or a loaded config (as :func:`wiring_plan`); the
        config needs a ``[power]`` table (motor_volts, supply_amps, fuse_amps).

    Returns
    -------
    graphviz.Graph
        The drawing (dot engine): header, driver boards, motors, gripper, supplies, e-stops and notes.

    Raises
    ------
    ConfigError, HardwareError
        As :func:`wiring_plan`.
    HardwareError
        If the Python ``graphviz`` package is missing (``pip install graphviz``).

    Examples
    --------
    >>> from labkit.maker.wiring import wiring_graph
    >>> g = wiring_graph("parallel_scara")                # needs the graphviz package (extra dev)
    >>> g.name, g.engine, "GPIO17" in g.source
    ('parallel SCARA', 'dot', True)
    """
    try:
        import graphviz   # lazy: the Python graphviz package (extra dev), needed only to draw
    except ImportError:
        raise HardwareError("drawing needs the Python package graphviz (pip install graphviz) and Debian's "
                            "graphviz (tools/system-deps.sh)") from None
    cfg, wires = wiring_plan(robot)
    warnings = boot_warnings((cfg, wires))
    power = cfg["power"]
    missing = sorted({"motor_volts", "supply_amps", "fuse_amps"} - set(power))
    if missing:
        raise ConfigError(f"{cfg['path']}: the drawing needs the motor supply: add {', '.join(missing)} to [power] "
                          "(volts and amps, positive numbers)")
    volts = power["motor_volts"]
    supply = f"{volts:g} V / {power['supply_amps']:g} A"
    a4988 = [j for j in cfg["joints"] if j["driver"] == "a4988"]

    # which side of the header each device sits on: where most of its pins are (the A4988 boards and their
    # shared bus together; the e-stop and a magnet on one wire with the motor supply, whose side is the e-stop's)
    count = {}
    for w in wires:
        grp = "a4988" if w.device == "bus" or w.device in {f"drv_{j['name']}" for j in a4988} else w.device
        count.setdefault(grp, [0, 0])[w.physical % 2 == 0] += 1
    side = {grp: (-1 if odd >= even else 1) for grp, (odd, even) in count.items()}
    power_side = side.get("estop", side.get("a4988", -1))
    for grp, (odd, even) in count.items():
        if odd + even == 1 and grp == "magnet":
            side[grp] = power_side

    g = graphviz.Graph(name=cfg["name"], engine="dot")
    g.attr(rankdir="LR", newrank="true", nodesep="0.18", ranksep="0.7", fontname=_FONT, fontsize="11",
           labelloc="t", labeljust="l", pad="0.3")
    g.attr("node", shape="plain", fontname=_FONT, fontsize="10")
    g.attr("edge", fontname=_FONT, fontsize="9", penwidth="1.6")
    cols = {}

    sides = {}  # two-column boards: the ports of the column facing the Pi, and of the other one

    def node(name, label, col, **kw):
        g.node(name, label=label, **kw)
        cols[name] = col

    def board(name, title, near, far, col, color):
        node(name, _board(title, (_ports(*near), _ports(*far)), col < 0, color), col)
        if near and far:
            sides[name] = ({p for p, _ in near}, {p for p, _ in far})

    def compass(n, p, default):
        if n == "pi" and p != "usb":
            return "w" if int(p[1:]) % 2 else "e"
        near, far = sides.get(n, ((), ()))
        toward_pi = "e" if cols[n] < 0 else "w"
        if p in near:
            return toward_pi
        if p in far:
            return "w" if toward_pi == "e" else "e"
        return default

    def edge(a, b, color="black", label=None, at=None, **kw):
        """Wire between ``a`` and ``b`` ("node:port"), from the left one to the right one, each at its port's side
        (or at ``at``, the compass points of ``a`` and ``b``)."""
        (na, pa), (nb, pb) = a.split(":", 1), b.split(":", 1)
        if at is None and cols[na] > cols[nb]:
            (na, pa), (nb, pb) = (nb, pb), (na, pa)
        ca, cb = at or (compass(na, pa, "e"), compass(nb, pb, "w"))
        attrs = dict(color=color, **kw)
        if label:
            attrs.update(label=label, fontcolor=color)
        g.edge(f"{na}:{pa}:{ca}", f"{nb}:{pb}:{cb}", **attrs)

    # Pi header: power pins used get their role too
    estop_w = next((w for w in wires if w.kind == "estop"), None)
    pw = {}
    if a4988:
        vdd = 17 if side["a4988"] < 0 else 1
        pw[vdd] = "A4988 VDD (3.3 V logic)"
    star_gnd = _nearest_gnd(25 if power_side < 0 else 30)
    pw[star_gnd] = "to GND star point"
    if estop_w is not None:
        no_gnd = _nearest_gnd(estop_w.physical, avoid=(star_gnd,))
        pw[no_gnd] = "e-stop NC 2 contact return"
    for p in (2, 4):
        pw[p] = "not connected"
    # the pull resistors (R1..Rn): one perfboard strip per side, on the side of the boards they feed
    parts = {r.bcm: r for r in pull_parts(cfg)}
    by_wire = {w.bcm: w for w in wires}

    def dev_side(w):
        if w.device == "bus" or w.device in {f"drv_{j['name']}" for j in a4988}:
            return side["a4988"]
        return power_side if w.device == "magnet" else side[w.device]
    strips = {}
    for bcm, r in parts.items():
        strips.setdefault(dev_side(by_wire[bcm]), []).append(r)
    rails = {}
    for sd, rs in strips.items():
        if any(r.rail == "GND" for r in rs):
            mid = sorted(by_wire[r.bcm].physical for r in rs)[len(rs) // 2]
            gnd = _nearest_gnd(mid if (mid % 2 == 0) == (sd > 0) else mid + sd, avoid=set(pw))
            pw[gnd], rails[(sd, "GND")] = "pull strip GND rail", gnd
        if any(r.rail == "3V3" for r in rs):
            v = next((p for p in (1, 17) if p not in pw), 1)
            pw[v] = (pw[v] + "; " if v in pw else "") + "pull strip 3V3 rail"
            rails[(sd, "3V3")] = v
    flagged = {int(t.split("GPIO")[1].split()[0]) for lv, t in warnings if lv == "warning"}
    node("pi", _pi_label(cfg, wires, pw, flagged), 0)

    # motor supply chain: PSU + -> fuse -> hardware e-stop NC -> loads; PSU - = GND star point
    s = 5 * power_side
    node("psu", _board(f"MOTOR SUPPLY {supply}", (_ports(("plus", "+"), ("minus", "−")), []),
                       power_side < 0, "#ffcdd2"), s)
    node("fuse", _box("a", f"<B>FUSE</B> {power['fuse_amps']:g} A slow-blow<BR/>in the + line, at the supply",
                      "#fff59d"), s - power_side)
    board("estop", "<FONT COLOR='white'>HARDWARE E-STOP<BR/>latching mushroom switch, 2 NC contacts</FONT>",
          [("ncout", "NC 1 out: breaks the motor supply"), ("NC", "NC 2: to the Pi (open = stop)")],
          [("ncin", "NC 1 in"), ("ncgnd", "NC 2: to GND")], 3 * power_side, "#d50000")
    node("star", _box("g", "<B>GND STAR POINT</B><BR/>at the supply's − terminal;<BR/>the Pi joins it by ONE wire",
                      "#bdbdbd"), s)
    edge("psu:plus", "fuse:a", "#c62828", "+")
    edge("fuse:a", "estop:ncin", "#c62828")
    edge("psu:minus", "star:g", "black", at=("s", "n"))  # the star sits right below the supply
    edge("star:g", f"pi:p{star_gnd}", "black", "GND")
    node("pipsu", _box("o", "<B>Pi SUPPLY</B> 5 V / 3 A USB<BR/>its own: not the motor supply,<BR/>"
                            "not through the e-stop", "#c8e6c9"), -power_side)
    edge("pipsu:o", "pi:usb", "#2e7d32", "USB power", style="dashed")

    if a4988:
        sd = side["a4988"]
        shared = [w for w in wires if w.device == "bus"]
        dcol = 2 * sd if shared else sd
        if shared:
            rows = [(f"b{w.terminal}", f"{w.terminal} of all A4988") for w in shared] + [("bvdd", "VDD of all A4988")]
            node("bus", _board("shared lines (breadboard rows)", (_ports(*rows), []), sd < 0, "#e0f2f1"), sd)
            edge(f"pi:p{vdd}", "bus:bvdd", "#ef6c00", "3V3")
        for j in a4988:
            d = f"drv_{j['name']}"
            ms = j.get("ms_pins")
            levels = microstep_pins(j["microsteps"])
            mst = [(f"MS{k + 1}", f"MS{k + 1}" if ms else f"MS{k + 1}: {'VDD' if lv else 'open'}")
                   for k, lv in enumerate(levels)]
            en = ("EN", "ENABLE (low = on)") if j.get("enable_pin") is not None else ("EN", "ENABLE: open = on")
            near = [en, *mst, ("STEP", "STEP"), ("DIR", "DIR"), ("VDD", "VDD (3.3 V logic)")]
            far = [("VMOT", "VMOT + 100 µF"), ("GNDP", "GND (power)"), ("2B", "2B"), ("2A", "2A"), ("1A", "1A"),
                   ("1B", "1B")]
            board(d, f"A4988 · {j['name']} ({j['axis']})<BR/>RESET joined to SLEEP", near, far, dcol, "#e3f2fd")
            m = f"mot_{j['name']}"
            node(m, _board(f"NEMA-17 1.8° · {j['name']}<BR/>gear {j['gear_ratio']:.2f}:1",
                           (_ports(("A", "coil A"), ("B", "coil B")), []), sd < 0, "#f5f5f5"), dcol + 2 * sd)
            edge(f"{d}:1A", f"{m}:A", "#2e7d32", "1A")
            edge(f"{d}:1B", f"{m}:A", "#2e7d32", "1B")
            edge(f"{d}:2A", f"{m}:B", "#6d4c41", "2A")
            edge(f"{d}:2B", f"{m}:B", "#6d4c41", "2B")
            edge("estop:ncout", f"{d}:VMOT", "#c62828", f"+{volts:g} V")
            edge(f"{d}:GNDP", "star:g", "black")
            if shared:
                for w in shared:
                    edge(f"bus:b{w.terminal}", f"{d}:{w.terminal}", _KIND_COLOR[w.kind])
                edge("bus:bvdd", f"{d}:VDD", "#ef6c00")
            else:
                edge(f"pi:p{vdd}", f"{d}:VDD", "#ef6c00", "3V3")
    for j in cfg["joints"]:
        if j["driver"] != "uln2003":
            continue
        d, sd = f"drv_{j['name']}", side[f"drv_{j['name']}"]
        near, far = [(f"IN{k + 1}", f"IN{k + 1}") for k in range(4)], [("MOT", "motor socket")]
        (far if sd == power_side else near).extend([("PLUS", "+ (5-12 V)"), ("MINUS", "−")])
        board(d, f"ULN2003 board · {j['name']} ({j['axis']})", near, far, sd, "#e3f2fd")
        m = f"mot_{j['name']}"
        node(m, _board(f"28BYJ-48 5 V · {j['name']}<BR/>{j['mode']}-step, gear {j['gear_ratio']:g}:1",
                       (_ports(("P", "5-wire plug")), []), sd < 0, "#f5f5f5"), 3 * sd)
        edge(f"{d}:MOT", f"{m}:P", "#6d4c41", "keyed plug")
        edge("estop:ncout", f"{d}:PLUS", "#c62828", f"+{volts:g} V")
        edge(f"{d}:MINUS", "star:g", "black")
    gr = cfg["gripper"]
    if gr is not None and gr["type"] == "magnet":
        sd = side["magnet"]
        near, far = [("SIG", "SIG (high = on)")], []
        (far if sd == power_side else near).extend([("VCC", "VCC"), ("GND", "GND")])
        board("magnet", "electromagnet module (SEN-MAG25N)", near, far, sd, "#fce4ec")
        edge("estop:ncout", "magnet:VCC", "#c62828", f"+{volts:g} V")
        edge("magnet:GND", "star:g", "black")
    elif gr is not None:
        sd = side["servo"]
        board("servo", "servo claw (MG996R)", [("SIG", "signal (PWM)")], [("V", "V+ 5 V"), ("GND", "GND")], sd,
              "#fce4ec")
        near, far = [("OUT", "OUT+ 5 V"), ("OM", "OUT−")], []
        (far if sd == power_side else near).extend([("IN", "IN+ 12 V"), ("IM", "IN−")])
        board("buck", "buck 12 V → 5 V", near, far, 3 * sd, "#fff3e0")
        edge("estop:ncout", "buck:IN", "#c62828")
        edge("buck:IM", "star:g", "black")
        edge("buck:OUT", "servo:V", "#c62828", "+5 V")
        edge("buck:OM", "servo:GND", "black")
    for sd, rs in sorted(strips.items()):
        strip = "pulls_l" if sd < 0 else "pulls_r"
        near = [(f"i{r.bcm}", f"GPIO{r.bcm} · {r.ref} {ohms_text(r.ohms, 'kΩ')} to {r.rail}") for r in rs]
        near += [(f"rail{rail}", f"{rail} rail: the resistors' other legs") for rail in ("GND", "3V3")
                 if (sd, rail) in rails]
        far = [(f"o{r.bcm}", f"on to {r.goes_to}") for r in rs]
        board(strip, "PULL RESISTORS (perfboard strip)<BR/>hold each output safe while no program drives it",
              near, far, 0.5 * sd, "#fff8e1")
        for rail, color in (("GND", "black"), ("3V3", "#ef6c00")):
            if (sd, rail) in rails:
                edge(f"{strip}:rail{rail}", f"pi:p{rails[(sd, rail)]}", color, rail)
    # the header wires, labelled with the pin: a wire and its header cell say the same GPIO; a pulled one runs
    # through its row of the pull strip
    for w in wires:
        color = "#d50000" if w.bcm in flagged else _KIND_COLOR[w.kind]
        label = f"GPIO{w.bcm} · pin {w.physical}" + (f" ⚠ {boot_pull(w.bcm)} at boot" if w.bcm in flagged else "")
        end = f"bus:b{w.terminal}" if w.device == "bus" else f"{w.device}:{w.terminal}"
        if w.bcm in parts:
            strip = "pulls_l" if dev_side(w) < 0 else "pulls_r"
            edge(f"pi:p{w.physical}", f"{strip}:i{w.bcm}", color, label)
            edge(f"{strip}:o{w.bcm}", end, color, f"GPIO{w.bcm} via {parts[w.bcm].ref}")
            continue
        edge(f"pi:p{w.physical}", end, color, label,
             **({"style": "dashed"} if w.kind == "estop" else {}))
    if estop_w is not None:
        edge("estop:ncgnd", f"pi:p{no_gnd}", "black", "GND")

    for c in sorted(set(cols.values())):  # one column per distance from the header, boards in config order
        with g.subgraph() as sub:
            sub.attr(rank="same")
            names = [n for n, cc in cols.items() if cc == c]
            for n in names:
                sub.node(n)
            chain = [n for n in names if n.startswith(("drv_", "mot_"))]
            for a, b in zip(chain[:-1], chain[1:]):
                sub.edge(a, b, style="invis")
    g.attr(label=_notes(cfg, warnings, estop_w))
    return g


def _notes(cfg, warnings, estop_w):
    src = os.path.basename(cfg.get("path", "config"))
    lines = [f"<B>{_esc(cfg['name'])}: wiring drawn by labkit wiring from {_esc(src)}</B> "
             "(edit the TOML and redraw; never edit this drawing)"]
    for lv, text in warnings:
        if lv == "warning":
            lines.append(f"<FONT COLOR='#d50000'><B>⚠ BOOT:</B> {_esc(text)}</FONT>")
    if estop_w is not None:
        lines.append(f"<FONT COLOR='#d50000'><B>Software e-stop</B> GPIO{estop_w.bcm} (pin {estop_w.physical}) is a "
                     "WATCHED INPUT on the mushroom's 2nd NC contact to GND (internal pull-up): open = STOP, so a "
                     "press, a cut wire or an unplugged plug all stop.</FONT>")
        lines.append("<FONT COLOR='#d50000'>labkit watches it between moves and reads it before each step; a trip "
                     "holds until reset_estop(). It is no safety function: the HARDWARE e-stop's 1st NC contact "
                     "breaks the motor supply.</FONT>")
    else:
        lines.append("<FONT COLOR='#d50000'>No software e-stop input in this config: the HARDWARE e-stop alone "
                     "stops the motors.</FONT>")
    lines.append("Motor supply separate from the Pi's; fuse at the supply's + terminal; grounds meet only at "
                 "the star point.")

    by_pull = {}
    for bcm, r in required_pulls(cfg).items():
        by_pull.setdefault(r.pull, []).append(f"GPIO{bcm}")
    if by_pull:  # a line floats at boot, after a crash or kill -9: only a resistor keeps it safe then
        n = len(required_pulls(cfg))
        lines.append(f"<B>Pull resistors</B> R1–R{n} on the pull strip (safe while no program drives the pins): "
                     + "; ".join(f"{_esc(pull)}: {', '.join(pins)}" for pull, pins in by_pull.items()) + ".")
        lines.append("Second layer: labkit doctor --config-txt ROBOT prints the config.txt gpio= lines that make the "
                     "firmware drive the same levels at boot.")
    if any(j["driver"] == "a4988" for j in cfg["joints"]):
        lines.append("Set each A4988's Vref BEFORE connecting its motor: Vref = 8 × R_sense × I_max "
                     "(0.068 Ω, 1.7 A: 0.92 V; 70 % for cool motors: 0.65 V). Never plug or unplug a motor "
                     "while VMOT is live.")
    body = "".join(f"<TR><TD ALIGN='LEFT'>{t}</TD></TR>" for t in lines)
    return f"<<TABLE BORDER='0' CELLBORDER='0' CELLSPACING='1'>{body}</TABLE>>"


def draw_wiring(robot, out, png=True):
    """Write the wiring diagram of ``robot`` as SVG (``out`` with suffix .svg) and, if ``png``, PNG beside it.

    Parameters
    ----------
    robot : str, Path or dict
        A shipped name, a robot ``.toml`` path or a loaded config (as :func:`wiring_plan`).
    out : str or Path
        Output file; its suffix (.svg, .png or none) is replaced. Missing folders are made.
    png : bool
        Also write the PNG.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    ConfigError, HardwareError
        As :func:`wiring_graph`; HardwareError also when Graphviz's ``dot`` program is missing.

    Examples
    --------
    >>> from labkit.maker.wiring import draw_wiring
    >>> draw_wiring("parallel_scara", "scara_wiring.svg", png=False)     # runs Graphviz's dot
    [PosixPath('scara_wiring.svg')]
    >>> "<svg" in open("scara_wiring.svg").read()
    True
    """
    g = wiring_graph(robot)   # first: it says what is missing when graphviz is not installed
    import graphviz   # lazy: the graphviz package (extra dev), needed only to draw
    base = Path(out)
    base = base.with_suffix("") if base.suffix.lower() in (".svg", ".png") else base
    base.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for fmt in ("svg", "png") if png else ("svg",):
        try:
            data = g.pipe(format=fmt)
        except graphviz.ExecutableNotFound:
            raise HardwareError("Graphviz's dot program is missing: apt-get install graphviz "
                                "(tools/system-deps.sh installs it)") from None
        path = base.with_suffix(f".{fmt}")
        path.write_bytes(data)
        written.append(path)
    return written


def wiring_command(robot, out, png=True):
    """What ``labkit wiring ROBOT --out FILE`` does: draw, print the files and the boot-time warnings; returns 0.

    Parameters
    ----------
    robot : str, Path or dict
        A shipped name, a robot ``.toml`` path or a loaded config.
    out : str or Path
        Output file, as :func:`draw_wiring`.
    png : bool
        Also write the PNG.

    Returns
    -------
    int
        0 (the command's exit status); errors raise instead.

    Examples
    --------
    >>> from labkit.maker.wiring import wiring_command
    >>> wiring_command("parallel_scara", "wiring", png=False)
    parallel SCARA: 10 header wires drawn from .../parallel_scara.toml
      wrote wiring.svg
    0
    """
    cfg, wires = wiring_plan(robot)
    paths = draw_wiring(cfg, out, png=png)
    print(f"{cfg['name']}: {len(wires)} header wires drawn from {cfg['path']}")
    for p in paths:
        print(f"  wrote {p}")
    for level, text in boot_warnings((cfg, wires)):
        print(f"  {level}: {text}")
    return 0
