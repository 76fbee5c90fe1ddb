"""Wiring diagrams drawn from the robot configs (labkit.maker.wiring, ``labkit wiring``).

The drawing is read back from its SVG: the header cells' text positions give which name sits at which physical
pin, and each labelled wire's end must touch the header at that pin's row and side. Checked against a BCM ->
physical table written here from the Raspberry Pi 40-pin header documentation (and against gpiozero's board
data), and against the TOML read with tomllib, not through labkit's loader.
"""

import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from labkit.errors import ConfigError
from labkit.maker import wiring
from labkit.hardware.configs import robot_config

REPO = Path(__file__).resolve().parents[1]

# Raspberry Pi 40-pin header (J8), from the pinout in the Raspberry Pi documentation: BCM GPIO -> physical pin
BCM_TO_PHYSICAL = {
    2: 3, 3: 5, 4: 7, 14: 8, 15: 10, 17: 11, 18: 12, 27: 13, 22: 15, 23: 16, 24: 18, 10: 19, 9: 21, 25: 22,
    11: 23, 8: 24, 7: 26, 0: 27, 1: 28, 5: 29, 6: 31, 12: 32, 13: 33, 19: 35, 16: 36, 26: 37, 20: 38, 21: 40,
}
POWER = {1: "3V3", 17: "3V3", 2: "5V", 4: "5V", 6: "GND", 9: "GND", 14: "GND", 20: "GND", 25: "GND", 30: "GND",
         34: "GND", 39: "GND"}
EXPECTED_HEADER = {**POWER, **{phys: f"GPIO{bcm}" for bcm, phys in BCM_TO_PHYSICAL.items()}}
PULLED_UP_AT_BOOT = set(range(0, 9))          # BCM2711/BCM2837 reset state: GPIO0-8 pull-up, 9-27 pull-down

needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is missing (tools/system-deps.sh)")


def _graphviz():
    pytest.importorskip("graphviz", reason="the python graphviz package is missing (pip install -e .[dev])")


# ---- the TOML, read without labkit: {bcm: (joint or part, key)} ------------------------------------------------
def toml_pins(path):
    raw = tomllib.loads(Path(path).read_text())
    pins = {}
    for j in raw["joints"]:
        for key in ("step_pin", "dir_pin", "enable_pin"):
            if key in j:
                pins[j[key]] = (j["name"], key)
        for k, p in enumerate(j.get("pins", [])):
            pins[p] = (j["name"], f"pins[{k}]")
        for k, p in enumerate(j.get("ms_pins", [])):
            pins[p] = (j["name"], f"ms_pins[{k}]")
    shared = raw.get("a4988", {})
    if "enable_pin" in shared:
        pins[shared["enable_pin"]] = ("a4988", "enable_pin")
    for k, p in enumerate(shared.get("ms_pins", [])):
        pins[p] = ("a4988", f"ms_pins[{k}]")
    if "gripper" in raw:
        pins[raw["gripper"]["pin"]] = ("gripper", "pin")
    if "estop_pin" in raw["robot"]:
        pins[raw["robot"]["estop_pin"]] = ("robot", "estop_pin")
    return pins


def moving_pins(path):
    """BCM pins that move or grip when high: A4988 STEP, ULN2003 IN, the gripper (magnet or servo)."""
    raw = tomllib.loads(Path(path).read_text())
    out = {j["step_pin"] for j in raw["joints"] if "step_pin" in j}
    out |= {p for j in raw["joints"] for p in j.get("pins", [])}
    return out | ({raw["gripper"]["pin"]} if "gripper" in raw else set())


# ---- the SVG, read back ------------------------------------------------------------------------------------------
SVG = "{http://www.w3.org/2000/svg}"
NAME = re.compile(r"^(GPIO\d+|3V3|5V|GND)$")
WIRE = re.compile(r"^GPIO(\d+) · pin (\d+)")


def _numbers(d):
    v = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", d)]
    return list(zip(v[0::2], v[1::2]))


def read_svg(svg):
    """(header, roles, rows, bounds, wires): what the drawing shows at each physical pin."""
    root = ET.fromstring(svg)
    pi, wires = None, []
    for g in root.iter(f"{SVG}g"):
        title = g.find(f"{SVG}title")
        texts = [(float(t.get("x")), float(t.get("y")), "".join(t.itertext()).strip()) for t in g.iter(f"{SVG}text")]
        if g.get("class") == "node" and title is not None and title.text == "pi":
            pi = (g, texts)
        elif g.get("class") == "edge":
            path = g.find(f"{SVG}path")
            for _, _, s in texts:
                if WIRE.match(s):
                    pts = _numbers(path.get("d"))
                    wires.append((s, pts[0], pts[-1]))
    assert pi is not None, "no Raspberry Pi header node in the drawing"
    g, texts = pi
    nums = [(x, y, int(s)) for x, y, s in texts if s.isdigit() and 1 <= int(s) <= 40]
    assert sorted(n for *_, n in nums) == list(range(1, 41)), "the header does not show pins 1..40 once each"
    odd = sorted((y, x, n) for x, y, n in nums if n % 2)
    even = sorted((y, x, n) for x, y, n in nums if n % 2 == 0)
    assert [n for *_, n in odd] == list(range(1, 40, 2)), "odd pins are not in order from the top"
    assert [n for *_, n in even] == list(range(2, 41, 2)), "even pins are not in order from the top"
    assert max(x for _, x, _ in odd) < min(x for _, x, _ in even), "odd pins are not the left column"
    header, roles, rows = {}, {}, {}
    pitch = (odd[-1][0] - odd[0][0]) / 19
    for (yo, xo, no), (ye, xe, ne) in zip(odd, even):
        assert abs(yo - ye) < 0.2 * pitch, f"pins {no} and {ne} are not side by side"
        row = sorted((x, s) for x, y, s in texts if abs(y - yo) < 0.3 * pitch and not s.isdigit())
        names = [(x, s) for x, s in row if NAME.match(s)]
        assert len(names) == 2, f"row of pins {no}/{ne} shows names {names}"
        (xl, left), (xr, right) = names
        assert xl < xo and xr > xe, f"row {no}/{ne}: names not outside the numbers"
        header[no], header[ne] = left, right
        roles[no] = " ".join(s for x, s in row if x < xl)
        roles[ne] = " ".join(s for x, s in row if x > xr)
        rows[no] = rows[ne] = yo
    xs = [x for poly in g.iter(f"{SVG}polygon") for x, _ in _numbers(poly.get("points"))]
    return header, roles, rows, (min(xs), max(xs), pitch), wires


def check_drawing(svg, toml_path):
    """Every pin of the TOML drawn at its physical header position, with one wire leaving that very pin."""
    header, roles, rows, (xmin, xmax, pitch), wires = read_svg(svg)
    assert header == EXPECTED_HEADER, {p: (header[p], EXPECTED_HEADER[p]) for p in header
                                       if header[p] != EXPECTED_HEADER[p]}
    pins = toml_pins(toml_path)
    for bcm, (part, key) in pins.items():
        phys = BCM_TO_PHYSICAL[bcm]
        role = roles[phys]
        assert part in role and key in role, f"GPIO{bcm} (pin {phys}) is labelled {role!r}, not {part} {key}"
    drawn_roles = {p for p in range(1, 41) if roles[p] and EXPECTED_HEADER[p].startswith("GPIO")}
    assert drawn_roles == {BCM_TO_PHYSICAL[b] for b in pins}, "the header labels GPIOs the config does not use"
    seen = {}
    for label, a, b in wires:
        bcm, phys = map(int, WIRE.match(label).groups())
        assert BCM_TO_PHYSICAL[bcm] == phys, f"wire {label!r}: GPIO{bcm} is pin {BCM_TO_PHYSICAL[bcm]}"
        edge_x = xmin if phys % 2 else xmax
        ends = [p for p in (a, b) if abs(p[0] - edge_x) < 3 and abs(p[1] - rows[phys]) < 0.5 * pitch]
        assert ends, f"wire {label!r} does not end at header pin {phys} (ends {a}, {b}; pin at x={edge_x}, " \
                     f"y={rows[phys]})"
        seen[bcm] = seen.get(bcm, 0) + 1
    assert seen == {b: 1 for b in pins}, f"wires per GPIO {seen}, want one for each of {sorted(pins)}"


def variant(tmp_path, name, old, new, count=1):
    """A copy of a shipped config with ``old`` replaced by ``new`` (the first ``count`` times)."""
    text = robot_config(name).read_text()
    assert old in text, f"{old!r} is not in {name}.toml"
    p = tmp_path / f"{name}.toml"
    p.write_text(text.replace(old, new, count))
    return p


# ---- tests -------------------------------------------------------------------------------------------------------
def test_header_table_matches_the_documentation_and_gpiozero():
    for bcm, phys in BCM_TO_PHYSICAL.items():
        assert wiring.physical_pin(bcm) == phys
        assert wiring.boot_pull(bcm) == ("high" if bcm in PULLED_UP_AT_BOOT else "low")
    assert {i + 1: (n if isinstance(n, str) else f"GPIO{n}") for i, n in enumerate(wiring.HEADER)} == EXPECTED_HEADER
    from gpiozero.pins.pi import PiBoardInfo
    for rev in (0xc03111, 0x902120):  # Pi 4B, Zero 2W
        j8 = PiBoardInfo.from_revision(rev).headers["J8"].pins
        assert {n: j8[n].name for n in j8} == EXPECTED_HEADER, hex(rev)


@pytest.mark.parametrize("bad", [28, 40, -1, "GND", "5V", "3V3", True, 17.0])
def test_physical_pin_refuses_what_is_not_a_gpio(bad):
    with pytest.raises(ConfigError, match=r"not a GPIO on the 40-pin header; allowed: BCM numbers 0\.\.27"):
        wiring.physical_pin(bad)


@needs_dot
@pytest.mark.parametrize("name", ["desktop_arm", "parallel_scara"])
def test_drawing_names_every_config_pin_at_its_header_position(name):
    _graphviz()
    svg = wiring.wiring_graph(name).pipe(format="svg")
    check_drawing(svg, robot_config(name))


@needs_dot
def test_drawing_follows_a_changed_pin(tmp_path):
    _graphviz()
    p = variant(tmp_path, "desktop_arm", "step_pin = 17", "step_pin = 19")
    out = wiring.draw_wiring(p, tmp_path / "arm.svg", png=False)
    assert out == [tmp_path / "arm.svg"]
    svg = out[0].read_bytes()
    check_drawing(svg, p)
    _, roles, *_ = read_svg(svg)
    assert "base" in roles[BCM_TO_PHYSICAL[19]] and "step_pin" in roles[BCM_TO_PHYSICAL[19]]
    assert roles[BCM_TO_PHYSICAL[17]] == ""
    q = variant(tmp_path, "parallel_scara", "pins = [23, 24, 25, 16]", "pins = [23, 24, 25, 21]")
    check_drawing(wiring.wiring_graph(q).pipe(format="svg"), q)


@pytest.mark.parametrize("old,new,match", [
    ("step_pin = 22", "step_pin = 17", r"BCM pin 17 is used twice: by joints\.base\.step_pin and by joints\.shoulder"),
    ("dir_pin = 27", "dir_pin = 28", r"joints\.base\.dir_pin = 28 is not a usable BCM pin; allowed: 2\.\.27"),
    ("pin = 12", 'pin = "5V"', r"gripper\.pin = '5V' is not a BCM pin number; use an integer in 2\.\.27"),
    ("estop_pin = 26", 'estop_pin = "GND"', r"robot\.estop_pin = 'GND' is not a BCM pin number"),
    ("enable_pin = 4", "enable_pin = 1", r"a4988\.enable_pin = 1 is not a usable BCM pin"),
])
def test_bad_pins_are_refused_before_anything_is_drawn(tmp_path, old, new, match):
    p = variant(tmp_path, "desktop_arm", old, new)
    with pytest.raises(ConfigError, match=match):
        wiring.wiring_plan(p)
    with pytest.raises(ConfigError, match=match):
        wiring.draw_wiring(p, tmp_path / "w.svg")
    assert not list(tmp_path.glob("w.*"))


def _flagged(robot):
    return {int(re.match(r"GPIO(\d+)", t).group(1)) for lv, t in wiring.boot_warnings(robot) if lv == "warning"}


def test_boot_pull_ups_flag_moving_and_gripping_outputs(tmp_path):
    for name in ("desktop_arm", "parallel_scara"):
        assert _flagged(name) == moving_pins(robot_config(name)) & PULLED_UP_AT_BOOT
    assert _flagged("parallel_scara") == set()       # the magnet moved to GPIO12, pulled low at boot
    on_gpio6 = variant(tmp_path, "parallel_scara", "pin = 12 ", "pin = 6 ")  # where the paper had it
    assert _flagged(on_gpio6) == {6}                 # the magnet would be on while the Pi boots
    assert any("magnet on" in t for lv, t in wiring.boot_warnings(on_gpio6) if lv == "warning")
    stepping = variant(tmp_path, "desktop_arm", "step_pin = 24", "step_pin = 7")
    assert _flagged(stepping) == moving_pins(stepping) & PULLED_UP_AT_BOOT == {7}
    low_enable = variant(tmp_path, "desktop_arm", "enable_pin = 4", "enable_pin = 16")
    assert _flagged(low_enable) == {16}               # active-low ENABLE pulled low: drivers on during boot
    notes = [t for lv, t in wiring.boot_warnings("desktop_arm") if lv == "note"]
    assert any(t.startswith("GPIO4 ") and "stay off" in t for t in notes)


@needs_dot
def test_drawing_shows_the_safety_chain_and_the_boot_warning(tmp_path):
    _graphviz()
    on_gpio6 = variant(tmp_path, "parallel_scara", "pin = 12 ", "pin = 6 ")  # the paper's magnet pin
    svg = wiring.wiring_graph(on_gpio6).pipe(format="svg").decode()
    text = re.sub(r"\s+", " ", " ".join("".join(t.itertext()) for t in ET.fromstring(svg).iter(f"{SVG}text")))
    for needed in ("HARDWARE E-STOP", "FUSE", "MOTOR SUPPLY 5 V", "Pi SUPPLY", "WATCHED INPUT",
                   "NC 2: to the Pi (open = stop)", "GND STAR POINT",
                   "ULN2003", "28BYJ-48", "electromagnet", "GPIO6 · pin 31 ⚠ high at boot", "⚠ BOOT: GPIO6"):
        assert needed in text, needed
    shipped = wiring.wiring_graph("parallel_scara").pipe(format="svg").decode()
    assert "⚠" not in shipped and "GPIO12 · pin 32" in shipped
    arm = wiring.wiring_graph("desktop_arm").pipe(format="svg").decode()
    assert "⚠" not in arm and "Vref = 8 × R_sense × I_max" in arm and arm.count("A4988 ·") == 3


@pytest.mark.parametrize("name", ["desktop_arm", "parallel_scara"])
def test_committed_drawing_matches_its_config(name):
    svg = REPO / "hardware" / name / "wiring.svg"
    assert svg.is_file() and (REPO / "hardware" / name / "wiring.png").is_file(), \
        f"run: labkit wiring {name} --out hardware/{name}/wiring.svg"
    check_drawing(svg.read_bytes(), robot_config(name))


@needs_dot
def test_cli_writes_svg_and_png(tmp_path, capsys):
    _graphviz()
    from labkit.cli import main
    on_gpio6 = variant(tmp_path, "parallel_scara", "pin = 12 ", "pin = 6 ")
    assert main(["wiring", str(on_gpio6), "--out", str(tmp_path / "warned.svg"), "--no-png"]) == 0
    assert "GPIO6" in capsys.readouterr().out  # the boot-time warning is printed
    assert main(["wiring", "parallel_scara", "--out", str(tmp_path / "scara.svg")]) == 0
    out = capsys.readouterr().out
    assert "scara.svg" in out and "scara.png" in out
    assert (tmp_path / "scara.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    check_drawing((tmp_path / "scara.svg").read_bytes(), robot_config("parallel_scara"))
    assert main(["wiring", "no_such_robot", "--out", str(tmp_path / "x.svg")]) == 2
    assert "no robot config 'no_such_robot'" in capsys.readouterr().err


def test_import_stays_light():
    code = "import sys, labkit.maker.wiring; print('graphviz' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("name", ["desktop_arm", "parallel_scara"])
def test_readme_wiring_table_matches_config_and_header(name):
    text = (REPO / "hardware" / name / "README.md").read_text()
    rows = re.findall(r"^\| (GPIO(\d+)|GND|3V3) \((\d+)\) \|", text, flags=re.M)
    gpio = {int(b): int(p) for _, b, p in rows if b}
    assert gpio == {b: BCM_TO_PHYSICAL[b] for b in toml_pins(robot_config(name))}, \
        "the README's wiring table and the TOML name different pins (or a wrong header pin)"
    for label, b, p in rows:
        if not b:
            assert EXPECTED_HEADER[int(p)] == label, f"README: pin {p} is {EXPECTED_HEADER[int(p)]}, not {label}"
    assert "labkit wiring " + name in text and "](wiring.svg)" in text


def test_missing_graphviz_is_a_clear_error(tmp_path, monkeypatch):
    from labkit.errors import HardwareError
    if shutil.which("dot") is not None:
        _graphviz()
        monkeypatch.setenv("PATH", str(tmp_path))            # the python package is there, dot is not
        with pytest.raises(HardwareError, match=r"dot program is missing: apt-get install graphviz"):
            wiring.draw_wiring("desktop_arm", tmp_path / "w.svg")
    monkeypatch.setitem(sys.modules, "graphviz", None)      # no python package
    for draw in (lambda: wiring.wiring_graph("desktop_arm"), lambda: wiring.draw_wiring("desktop_arm", tmp_path / "w")):
        with pytest.raises(HardwareError, match=r"pip install graphviz"):
            draw()
    assert not list(tmp_path.iterdir())


@needs_dot
@pytest.mark.parametrize("name", ["desktop_arm", "parallel_scara"])
def test_drawing_lists_the_pull_resistors_safety_requires(name):
    from labkit.hardware.safety import required_pulls

    _graphviz()
    svg = wiring.wiring_graph(name).pipe(format="svg").decode()
    text = re.sub(r"\s+", " ", " ".join("".join(t.itertext()) for t in ET.fromstring(svg).iter(f"{SVG}text")))
    line = text[text.index("Pull resistors"):]
    line = line[:line.index(".", line.index("GPIO"))]
    drawn = {}
    for group in line.split("): ", 1)[1].split("; "):
        pull, pins = group.rsplit(": ", 1)
        drawn[pull] = {int(g) for g in re.findall(r"GPIO(\d+)", pins)}
    wanted = {}
    for bcm, r in required_pulls(name).items():
        wanted.setdefault(r.pull, set()).add(bcm)
    assert wanted and drawn == wanted, (drawn, wanted)


# ---- the pull resistors, drawn as parts ---------------------------------------------------------------------------
def toml_pulled(path):
    """{bcm: rail} of the pins a pull resistor must hold, from the TOML alone: ENABLE up to 3V3; STEP, ULN2003 IN
    and the gripper's line down to GND."""
    raw = tomllib.loads(Path(path).read_text())
    out = {p: "GND" for p in moving_pins(path)}
    enables = [raw.get("a4988", {}).get("enable_pin")] + [j.get("enable_pin") for j in raw["joints"]]
    out.update({p: "3V3" for p in enables if p is not None})
    return out


def strip_cells(svg):
    """{node title: [(text, (x0, x1, y0, y1))]}: every text cell of the pull-strip nodes, with its cell's box."""
    root = ET.fromstring(svg)
    out = {}
    for g in root.iter(f"{SVG}g"):
        title = g.find(f"{SVG}title")
        if g.get("class") != "node" or title is None or not title.text.startswith("pulls_"):
            continue
        cells, box = [], None
        for el in g:
            if el.tag == f"{SVG}polygon":
                pts = _numbers(el.get("points"))
                xs, ys = [p[0] for p in pts], [p[1] for p in pts]
                box = (min(xs), max(xs), min(ys), max(ys))
            elif el.tag == f"{SVG}text" and box is not None:
                cells.append(("".join(el.itertext()).strip(), box))
        out[title.text] = cells
    return out


def _on_box(pt, box, tol=3):
    x0, x1, y0, y1 = box
    return (abs(pt[0] - x0) < tol or abs(pt[0] - x1) < tol) and y0 - tol <= pt[1] <= y1 + tol


@needs_dot
@pytest.mark.parametrize("name, count", [("desktop_arm", 5), ("parallel_scara", 9)])
def test_drawing_draws_each_pull_resistor_as_a_part_on_its_wire(name, count):
    """Every pin the TOML says needs a pull has its resistor (R<n>, value, rail) drawn on a pull strip, and that
    pin's header wire ends at the resistor's row; the row goes on to the driver terminal."""
    from labkit.hardware.failsafe import ohms_text

    _graphviz()
    path = robot_config(name)
    want = toml_pulled(path)
    assert len(want) == count                                  # 9 on the SCARA, 5 on the arm (issue 23)
    svg = wiring.wiring_graph(name).pipe(format="svg")
    cells = strip_cells(svg)
    rows = {}
    for strip, cs in cells.items():
        for text, box in cs:
            m = re.match(r"GPIO(\d+) · (R\d+) (.+) to (GND|3V3)$", text)
            if m:
                rows[int(m.group(1))] = (strip, m.group(2), m.group(3), m.group(4), box)
    assert set(rows) == set(want), (sorted(rows), sorted(want))
    value = ohms_text(tomllib.loads(path.read_text())["pulls"]["ohms"], "kΩ")
    assert sorted(int(r[1][1:]) for r in rows.values()) == list(range(1, count + 1))   # R1..Rn once each
    assert [rows[b][1] for b in sorted(rows)] == [f"R{i}" for i in range(1, count + 1)]  # in BCM order
    for bcm, (strip, ref, val, rail, box) in rows.items():
        assert val == value and rail == want[bcm], (bcm, val, rail)
    _, _, _, _, wires = read_svg(svg)
    for label, a, b in wires:
        bcm = int(WIRE.match(label).group(1))
        if bcm in rows:                                        # the header wire lands on its resistor's row
            assert _on_box(a, rows[bcm][4]) or _on_box(b, rows[bcm][4]), (label, a, b, rows[bcm][4])
    root = ET.fromstring(svg)
    onward = {}
    for g in root.iter(f"{SVG}g"):
        if g.get("class") == "edge":
            for t in g.iter(f"{SVG}text"):
                m = re.match(r"GPIO(\d+) via (R\d+)$", "".join(t.itertext()).strip())
                if m:
                    onward[int(m.group(1))] = (m.group(2), _numbers(g.find(f"{SVG}path").get("d")))
    assert set(onward) == set(rows)
    for bcm, (ref, pts) in onward.items():
        strip, want_ref, *_, box = rows[bcm]
        assert ref == want_ref
        same_row = [bx for _, bx in cells[strip] if bx[2] == box[2] and bx != box]     # the row's other cell
        assert any(_on_box(p, bx) for p in (pts[0], pts[-1]) for bx in same_row), (bcm, pts[0], pts[-1])
    header, roles, *_ = read_svg(svg)
    rails = {p for p, r in roles.items() if "pull strip" in r}
    assert rails and all(header[p] in ("GND", "3V3") for p in rails)
    assert {header[p] for p in rails} == set(want.values())   # a GND rail, and a 3V3 rail where a pull-up is


def test_readme_wiring_table_names_each_resistor():
    from labkit.hardware.failsafe import ohms_text, pull_parts

    for name in ("desktop_arm", "parallel_scara"):
        text = (REPO / "hardware" / name / "README.md").read_text()
        for r in pull_parts(name):
            row = re.search(rf"^\| GPIO{r.bcm} \({BCM_TO_PHYSICAL[r.bcm]}\) \|([^|]*)\|", text, flags=re.M)
            assert row, (name, r.bcm)
            assert f"({r.ref}: {ohms_text(r.ohms, 'kΩ')} to {r.rail})" in row.group(1), (name, row.group(1))


@needs_dot
@pytest.mark.parametrize("name", ["desktop_arm", "parallel_scara"])
def test_readme_names_the_header_pins_of_the_pull_strip_rails(name):
    _graphviz()
    _, roles, *_ = read_svg(wiring.wiring_graph(name).pipe(format="svg"))
    drawn = {p for p, r in roles.items() if "pull strip" in r}
    text = (REPO / "hardware" / name / "README.md").read_text()
    listed = {int(p) for p in re.findall(r"^\| (?:GND|3V3) \((\d+)\) \| the (?:GND|3V3) rail of the pull strip",
                                         text, flags=re.M)}
    assert listed == drawn, (listed, drawn)
