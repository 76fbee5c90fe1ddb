"""The build notes say what the code does: pull resistors, safe levels, Pi extras, footprint targets, snippets."""

import contextlib
import importlib.util
import io
import re
import sys
from pathlib import Path

import pytest

from labkit.hardware.safety import SAFE_LEVELS, required_pulls
from labkit.hardware.header import physical_pin

ROOT = Path(__file__).resolve().parents[1]
HW = ROOT / "hardware" / "README.md"
ROBOTS = {"desktop_arm": "desktop arm", "parallel_scara": "parallel SCARA"}


def _text(path):
    return path.read_text(encoding="utf-8")


def _pull_rows():
    """The rows of hardware/README.md's pull table (between the <!-- pulls --> markers) as tuples of cells."""
    text = _text(HW)
    m = re.search(r"<!-- pulls[^>]*-->(.*?)<!-- /pulls -->", text, re.DOTALL)
    assert m, "hardware/README.md has no <!-- pulls --> ... <!-- /pulls --> table"
    rows = [tuple(c.strip() for c in line.strip().strip("|").split("|")) for line in m.group(1).splitlines()
            if line.startswith("|")]
    return rows[2:]   # header and rule


def test_pull_table_lists_exactly_the_required_pulls():
    want = {(label, f"GPIO{p} (pin {physical_pin(p)})", f"`{r.role}`", r.kind, r.pull)
            for robot, label in ROBOTS.items() for p, r in required_pulls(robot).items()}
    got = set(_pull_rows())
    assert want - got == set(), f"pulls the code needs but hardware/README.md does not list: {sorted(want - got)}"
    assert got - want == set(), f"pulls hardware/README.md lists but the code does not need: {sorted(got - want)}"


def test_pull_text_and_safe_levels_agree_with_safety():
    text = _text(HW)
    start = text.index("## When a program stops")
    section = text[start:text.index("\n## ", start + 1)]
    # the prose bullets: each kind with a pull gets "10 kΩ to 3V3" when its safe level is high, "to GND" when low
    words = {"enable": "ENABLE", "step": "STEP", "uln": "IN1–IN4", "magnet": "magnet", "servo": "servo"}
    for kind, s in SAFE_LEVELS.items():
        if s.pull is None:
            continue
        rail = {"high": "3V3", "low": "GND"}[s.level]
        assert re.search(rf"- [^\n]*{re.escape(words[kind])}[^\n]*10 kΩ to {rail}", section), (kind, rail)
    assert "ENABLE high" in section and SAFE_LEVELS["enable"].level == "high"
    assert "STEP low" in section and SAFE_LEVELS["step"].level == "low"
    assert "IN1–IN4 low" in section and SAFE_LEVELS["uln"].level == "low"
    assert "DIR\nunchanged" in section or "DIR unchanged" in section
    assert SAFE_LEVELS["dir"].level == "held"
    assert "not a safety function" in section


def _readmes():
    skip = {".venv", "build", "node_modules", ".git"}
    return [p for p in ROOT.rglob("README.md") if not skip & set(p.relative_to(ROOT).parts)]


def test_no_placeholders_in_any_readme():
    found = [f"{p.relative_to(ROOT)}:{n}" for p in _readmes()
             for n, line in enumerate(_text(p).splitlines(), 1) if "<your" in line]
    assert not found, f"placeholder '<your ...>' left in: {found}"


def _benchmark():
    spec = importlib.util.spec_from_file_location("bench_hardware", ROOT / "benchmarks" / "hardware.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_readmes_quote_the_benchmark_targets():
    bench = _benchmark()
    assert set(bench.TARGETS) == set(bench.FOOTPRINT_STEPS)
    for path in (ROOT / "README.md", HW):
        text = _text(path)
        assert "benchmarks/hardware.py" in text, path
        for seconds, mb in bench.TARGETS.values():
            if seconds is not None:
                assert f"< {seconds:g} s" in text, (path, seconds)
            if mb is not None and path == HW:
                assert f"<= {mb:g} MB" in text, (path, mb)
    sorting = bench.TARGETS["sorting path: run_sorting_demo"][1]
    assert f"<= {sorting:g} MB" in _text(ROOT / "README.md")
    assert not re.search(r"\babout 75 MB", _text(ROOT / "hardware" / "parallel_scara" / "README.md"))


def test_footprint_rejects_bad_input():
    bench = _benchmark()
    with pytest.raises(ValueError, match="unknown footprint step 'nope'; choose one of"):
        bench.footprint("nope")
    with pytest.raises(ValueError, match="repeat must be a positive integer"):
        bench.footprint("import labkit", repeat=0)


def test_pi_extra_is_what_the_notes_say():
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    pi = tomllib.loads(_text(ROOT / "pyproject.toml"))["project"]["optional-dependencies"]["pi"]
    names = [re.match(r"[A-Za-z0-9_.-]+", d).group(0).lower() for d in pi]
    assert "lgpio" not in names and "picamera2" not in names and "rpi.gpio" not in names
    text = _text(HW)
    for n in names:
        assert f"`{n}`" in text, f"hardware/README.md does not say what [pi]'s {n} is for"
    for apt in ("python3-lgpio", "python3-picamera2", "alsa-utils", "--system-site-packages",
                'pip install "dist/labkit_robotics-0.1.0-py3-none-any.whl[pi]"', "./run wheel", "arecord -l", "rpicam-hello --list-cameras", "64-bit"):
        assert apt in text, apt


def _python_block(path, marker):
    blocks = re.findall(r"```python\n(.*?)```", _text(path), re.DOTALL)
    hits = [b for b in blocks if marker in b]
    assert len(hits) == 1, f"{path}: {len(hits)} python blocks contain {marker!r}"
    return hits[0]


def test_scara_calibration_snippet_recovers_the_real_gear(monkeypatch):
    """The README's FK calibration, run on the mock with its example readings, gives the 63.68:1 gear's
    steps/degree (half-steps: 2 x 32 x 63.68 / 360) to about 1 %, as the notes claim."""
    monkeypatch.setenv("LABKIT_GPIO", "mock")
    code = _python_block(ROOT / "hardware" / "parallel_scara" / "README.md", "brentq")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README snippet", "exec"), {})  # noqa: S102 - the README's own snippet
    k = float(re.search(r"steps_per_deg = ([0-9.]+)", out.getvalue()).group(1))
    true_k = 2 * 32 * 63.68 / 360
    assert abs(k - true_k) / true_k < 0.01, (k, true_k)
    assert f"{k:.3f}" in _text(ROOT / "hardware" / "parallel_scara" / "README.md")


def test_scara_free_motor_snippet_runs_on_the_mock(monkeypatch):
    monkeypatch.setenv("LABKIT_GPIO", "mock")
    monkeypatch.setattr(sys, "argv", ["snippet", "64"])   # 64 half-steps instead of 10 turns
    code = _python_block(ROOT / "hardware" / "parallel_scara" / "README.md", "plan_move")
    exec(compile(code, "README snippet", "exec"), {})  # noqa: S102 - the README's own snippet


def test_scara_free_motor_snippet_uses_the_left_motors_pins():
    from labkit.hardware.config import load_config
    from labkit.hardware.configs import robot_config
    code = _python_block(ROOT / "hardware" / "parallel_scara" / "README.md", "plan_move")
    pins = [int(v) for v in re.search(r"for p in \(([\d, ]+)\)", code).group(1).split(",")]
    joints = {j["name"]: j for j in load_config(robot_config("parallel_scara"))["joints"]}
    assert pins == list(joints["left"]["pins"])
    right = re.search(r"right motor's pins \(([\d, ]+)\)", _text(ROOT / "hardware" / "parallel_scara" / "README.md"))
    assert [int(v) for v in right.group(1).split(",")] == list(joints["right"]["pins"])
