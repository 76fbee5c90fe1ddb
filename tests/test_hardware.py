"""Hardware layer on the mock: drivers, timeline, synchronised moves, safety, configs, XML."""

import math

import numpy as np
import pytest

from labkit.errors import ConfigError, HardwareError, JointLimitError
from labkit.hardware import (A4988, MICROSTEP_TABLE, ULN2003, EStopError, FakeClock, PinBank, Safety, Stepper,
                             TimelineFactory, bresenham_ticks, choose_backend, execute, make_factory,
                             microstep_pins, microsteps_from_pins, parse_ratio, plan_move, read_actions,
                             sync_schedule, tick_times, timing_stats, validate_config, validate_pins,
                             write_actions)


@pytest.fixture
def rig():
    clock = FakeClock()
    factory = TimelineFactory(clock)
    bank = PinBank(factory)
    yield clock, factory.timeline, bank
    bank.close()


def a4988(bank, clock, step, dir, enable=None, ms=None, microsteps=16):
    return A4988(bank.output(step), bank.output(dir), enable=None if enable is None else bank.output(enable, True),
                 ms=None if ms is None else [bank.output(p) for p in ms], microsteps=microsteps, clock=clock)


# -- microstep table (seed 000 Table 1) ----------------------------------------------

def test_microstep_table_is_seed000_table1():
    assert MICROSTEP_TABLE == {1: (0, 0, 0), 2: (1, 0, 0), 4: (0, 1, 0), 8: (1, 1, 0), 16: (1, 1, 1)}
    for n, pins in MICROSTEP_TABLE.items():
        assert microsteps_from_pins(*pins) == n


@pytest.mark.parametrize("combo", [(0, 0, 1), (1, 0, 1), (0, 1, 1)])
def test_invalid_ms_combinations_rejected(combo):
    with pytest.raises(ConfigError, match="not a valid A4988"):
        microsteps_from_pins(*combo)


@pytest.mark.parametrize("n", [0, 3, 32, "x"])
def test_invalid_microstep_mode_rejected(n):
    with pytest.raises(ConfigError, match="allowed: 1, 2, 4, 8, 16"):
        microstep_pins(n)


@pytest.mark.parametrize("n", [1, 2, 4, 8, 16])
def test_ms_pins_per_mode_on_timeline(rig, n):
    clock, tl, bank = rig
    drv = a4988(bank, clock, 17, 27, ms=(5, 6, 13), microsteps=16)
    drv.set_microsteps(n)
    assert tuple(int(tl.level_at(p)) for p in (5, 6, 13)) == MICROSTEP_TABLE[n]
    assert drv.read_microsteps() == n


# -- gear ratios and steps <-> angle ------------------------------------------------

def test_parse_ratio_seed000_values():
    assert parse_ratio("11:57") == pytest.approx(57 / 11)
    assert parse_ratio("187:3591") == pytest.approx(3591 / 187)
    assert parse_ratio("1:5.18") == pytest.approx(5.18) and parse_ratio(19) == 19
    for bad in ("0:5", "a:b", -2, "1:2:3"):
        with pytest.raises(ConfigError):
            parse_ratio(bad)


def test_steps_angle_and_calibration_override(rig):
    clock, tl, bank = rig
    drv = a4988(bank, clock, 17, 27)
    s = Stepper(drv, steps_per_rev=200, gear_ratio=5.18, limits=(-3, 3))
    assert s.angle_to_steps(math.radians(18)) == round(200 * 16 * 5.18 / 20)   # 828.8 -> 829, not 1024
    cal = Stepper(drv, steps_per_rev=200, gear_ratio=5.18, steps_per_deg=1024 / 18, limits=(-3, 3))
    assert cal.angle_to_steps(math.radians(18)) == 1024
    assert cal.steps_to_angle(1024) == pytest.approx(math.radians(18))


# -- single axis: exact pulses, DIR levels, pulse width, set-up time ----------------------

@pytest.mark.parametrize("delta", [250, -137, 1])
def test_single_axis_exact_pulses_and_dir(rig, delta):
    clock, tl, bank = rig
    drv = a4988(bank, clock, 17, 27, enable=4)
    s = Stepper(drv, steps_per_rev=200, gear_ratio=1, limits=(-10, 10))
    m = tl.mark()
    execute(plan_move([s], [delta], rate_hz=1000), clock)
    sub = tl.since(m)
    t, sign = sub.step_dir_sequence(17, 27)
    assert len(t) == abs(delta) and set(sign.tolist()) == {int(np.sign(delta))}
    assert sub.level_at(27) == (1.0 if delta > 0 else 0.0)
    assert s.position_steps == delta
    assert (sub.pulse_widths(17) >= 1e-6).all() and sub.level_at(17) == 0
    assert sub.level_at(4) == 0.0    # enabled (active low) during and after the move
    if len(t) > 1:
        assert timing_stats(t, 1e-3)["jitter_max_s"] < 1e-9
        assert np.diff(t) == pytest.approx(1e-3)


def test_dir_setup_time_before_first_step(rig):
    clock, tl, bank = rig
    drv = a4988(bank, clock, 17, 27)
    s = Stepper(drv, limits=(-10, 10))
    execute(plan_move([s], [5], 500), clock)
    execute(plan_move([s], [-5], 500), clock)
    setup = tl.dir_setup_times(17, 27)
    assert len(setup) == 2 and (setup >= 2e-7).all()
    assert tl.net_steps(17, 27) == 0


# -- ULN2003 / 28BYJ-48 ----------------------------------------------------------------

@pytest.mark.parametrize("mode, nphase", [("half", 8), ("full", 4)])
def test_uln2003_sequences(rig, mode, nphase):
    clock, tl, bank = rig
    pins = [17, 18, 27, 22]
    drv = ULN2003([bank.output(p) for p in pins], mode=mode, clock=clock)
    s = Stepper(drv, steps_per_rev=32, gear_ratio=64, limits=(-10, 10))
    assert s.steps_per_rad * 2 * math.pi == pytest.approx(32 * drv.microsteps * 64)  # 4096 half-steps/rev
    execute(plan_move([s], [21], 500), clock)
    execute(plan_move([s], [-6], 500), clock)
    t, steps = tl.coil_steps(pins, mode)
    assert steps.tolist() == [1] * 21 + [-1] * 6
    assert drv.phase == 15 % nphase
    assert np.diff(t[:21]) == pytest.approx(2e-3)   # seed 002: 2 ms step time
    drv.release()
    assert all(tl.level_at(p) == 0 for p in pins)


def test_coil_decoder_flags_skipped_phase(rig):
    clock, tl, bank = rig
    pins = [17, 18, 27, 22]
    coils = [bank.output(p) for p in pins]
    for pattern in ((1, 0, 0, 0), (0, 1, 1, 0)):   # phase 0 -> 3: a jump
        for c, v in zip(coils, pattern):
            c.value = v
        clock.sleep(1e-3)
    with pytest.raises(ValueError, match="phase jumped"):
        tl.coil_steps(pins, "half")


# -- synchronised moves (seed 002 motorSync, generalised) -------------------------------

def test_bresenham_ticks_start_and_finish_together():
    for d, n in [(3, 10), (10, 10), (7, 1000), (2, 2), (999, 1000)]:
        ticks = bresenham_ticks(d, n)
        assert len(ticks) == d and ticks[0] == 0 and ticks[-1] == n - 1 and (np.diff(ticks) > 0).all()
    assert bresenham_ticks(1, 50).tolist() == [49] and len(bresenham_ticks(0, 5)) == 0
    sched = sync_schedule([12, -5, 0])
    assert sched.shape == (12, 3) and sched.sum(axis=0).tolist() == [12, 5, 0]


@pytest.mark.parametrize("rate, accel", [(1000, None), (2000, 20000)])
def test_three_axis_synchronised_arrival(rig, rate, accel):
    clock, tl, bank = rig
    axes = [(17, 27), (22, 23), (24, 25)]
    st = [Stepper(a4988(bank, clock, sp, dp), limits=(-100, 100)) for sp, dp in axes]
    deltas = [3000, -1234, 77]
    plan = plan_move(st, deltas, rate, accel=accel)
    execute(plan, clock)
    period = 1.0 / rate
    firsts, lasts = [], []
    for (sp, dp), d in zip(axes, deltas):
        t, sgn = tl.step_dir_sequence(sp, dp)
        assert len(t) == abs(d) and int(sgn.sum()) == d
        firsts.append(t[0]), lasts.append(t[-1])
    assert max(lasts) - min(lasts) <= period and max(firsts) - min(firsts) <= period
    assert [s.position_steps for s in st] == deltas
    if accel:
        d = np.diff(tl.rising_edges(17))
        assert d[0] > 5 * period and d[len(d) // 2] == pytest.approx(period) and d[-1] > 5 * period


def test_tick_times_trapezoid_is_symmetric_and_capped():
    t = tick_times(2000, 1000, accel=5000, start_rate_hz=100)
    dt = np.diff(t)
    assert dt == pytest.approx(dt[::-1]) and dt.min() == pytest.approx(1e-3) and dt[0] == pytest.approx(
        (math.sqrt(100 ** 2 + 2 * 5000) - 100) / 5000)
    assert np.diff(tick_times(5, 500)) == pytest.approx(2e-3)


def test_deadlines_do_not_accumulate_drift(rig):
    clock, tl, bank = rig
    clock.tick = 3e-6     # every now() costs 3 us: a sleep-based loop would drift
    s = Stepper(a4988(bank, clock, 17, 27), limits=(-100, 100))
    execute(plan_move([s], [2000], 1000), clock)
    t = tl.rising_edges(17)
    ideal = t[0] + np.arange(len(t)) * 1e-3
    assert np.abs(t - ideal).max() < 2e-5


def test_limit_violating_move_sends_zero_pulses(rig):
    clock, tl, bank = rig
    a = Stepper(a4988(bank, clock, 17, 27), limits=(-0.1, 0.1), name="a")
    b = Stepper(a4988(bank, clock, 22, 23), limits=(-0.1, 0.1), name="b")
    m = tl.mark()
    with pytest.raises(JointLimitError, match="b: .* outside the soft limits"):
        execute(plan_move([a, b], [10, 100000], 1000), clock)
    assert tl.since(m).pulse_count(17) == 0 and tl.since(m).pulse_count(22) == 0
    assert a.position_steps == 0 and b.position_steps == 0


# -- safety --------------------------------------------------------------------------

def test_estop_aborts_within_one_period(rig):
    clock, tl, bank = rig
    st = [Stepper(a4988(bank, clock, 17, 27, enable=4), limits=(-100, 100)),
          Stepper(ULN2003([bank.output(p) for p in (5, 6, 13, 19)], clock=clock), limits=(-100, 100))]
    button = bank.button(26)
    safety = Safety([s.driver for s in st])
    t_press = 0.2503
    clock.call_at(t_press, lambda: button.pin.drive_low())
    period = 1 / 1000
    with pytest.raises(EStopError), safety:
        execute(plan_move(st, [5000, 3000], 1000), clock, estop=lambda: not button.pin.state)
    last = max(tl.rising_edges(17)[-1], tl.coil_steps((5, 6, 13, 19))[0][-1])
    assert t_press - period <= last <= t_press + period
    assert clock.t <= t_press + period
    assert tl.level_at(4) == 1.0 and all(tl.level_at(p) == 0 for p in (5, 6, 13, 19))
    assert st[0].position_steps == tl.net_steps(17, 27)


def test_exception_releases_everything(rig):
    clock, tl, bank = rig
    from labkit.hardware import Electromagnet
    drv = a4988(bank, clock, 17, 27, enable=4)
    uln = ULN2003([bank.output(p) for p in (5, 6, 13, 19)], clock=clock)
    mag = Electromagnet(bank.output(21))
    s = Stepper(uln, limits=(-100, 100))
    clock.call_at(0.05, lambda: (_ for _ in ()).throw(KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt), Safety([drv, uln, mag]):
        drv.enable()
        mag.grip()
        execute(plan_move([s], [1000], 500), clock)
    assert tl.level_at(21) == 0 and tl.level_at(4) == 1 and not any(tl.level_at(p) for p in (5, 6, 13, 19))
    assert not drv.energised and not uln.energised and not mag.energised


# -- pins and backends -----------------------------------------------------------------

def test_validate_pins_names_the_pin():
    validate_pins([(17, "a"), (27, "b")])
    with pytest.raises(ConfigError, match="BCM pin 17 is used twice: by a and by b"):
        validate_pins([(17, "a"), (17, "b")])
    for bad, msg in ((1, "not a usable BCM pin"), (28, "not a usable"), ("17", "not a BCM pin number"),
                     (True, "not a BCM pin number")):
        with pytest.raises(ConfigError, match=msg):
            validate_pins([(bad, "gripper.pin")])


def test_backend_choice_from_environment():
    assert choose_backend({"LABKIT_GPIO": "mock"})[0] == "mock"
    assert choose_backend({"GPIOZERO_PIN_FACTORY": "mock"})[0] == "mock"
    assert choose_backend({"LABKIT_GPIO": "mock", "GPIOZERO_PIN_FACTORY": "lgpio"})[0] == "mock"
    assert choose_backend({})[0] in ("mock", "lgpio")
    with pytest.raises(HardwareError, match="RPi.GPIO"):
        choose_backend({"GPIOZERO_PIN_FACTORY": "rpigpio"})
    with pytest.raises(HardwareError, match="allowed: mock, lgpio"):
        choose_backend({"LABKIT_GPIO": "pigpio"})
    assert isinstance(make_factory("mock"), TimelineFactory)


def test_lgpio_backend_reports_missing_or_empty(monkeypatch, tmp_path):
    from labkit.hardware import lgpio_status
    (tmp_path / "lgpio.py").write_text("# the empty PyPI placeholder\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(__import__("sys").modules, "lgpio", raising=False)
    state, detail = lgpio_status()
    assert state == "empty" and "placeholder" in detail
    with pytest.raises(HardwareError, match="placeholder"):
        make_factory("lgpio")


# -- configs -------------------------------------------------------------------------

def _cfg(**over):
    raw = {"robot": {"model": "parallel_scara", "estop_pin": 26},
           "joints": [{"name": "left", "driver": "uln2003", "pins": [17, 18, 27, 22]},
                      {"name": "right", "driver": "uln2003", "pins": [23, 24, 25, 16]}],
           "gripper": {"type": "magnet", "pin": 6}}
    for k, v in over.items():
        raw[k] = v
    return raw


def test_valid_config_passes():
    cfg = validate_config(_cfg())
    assert cfg["pins"]["gripper.pin"] == 6 and len(cfg["joints"]) == 2


@pytest.mark.parametrize("mutate, msg", [
    (lambda r: r["gripper"].update(pin=17), r"BCM pin 17 is used twice: by joints.left.pins\[0\] \(IN1\) and by gripper.pin"),
    (lambda r: r["joints"][1].update(pins=[23, 24, 25, 40]), r"joints.right.pins\[3\] \(IN4\) = 40 is not a usable BCM pin"),
    (lambda r: r["robot"].update(estop_pin=0), "robot.estop_pin = 0 is not a usable BCM pin"),
    (lambda r: r["joints"][0].update(pins=[17, 18, 27]), "needs pins = \\[IN1, IN2, IN3, IN4\\]"),
    (lambda r: r["robot"].update(model="delta"), "allowed: desktop_arm, parallel_scara"),
    (lambda r: r["joints"][0].update(gear="64"), "unknown key\\(s\\) gear"),
    (lambda r: r["joints"][0].update(driver="drv8825"), "allowed: a4988, uln2003"),
])
def test_invalid_configs_refused_with_the_pin_named(mutate, msg):
    raw = _cfg()
    mutate(raw)
    with pytest.raises(ConfigError, match=msg):
        validate_config(raw)


def test_a4988_config_checks_microsteps():
    raw = {"robot": {"model": "desktop_arm"}, "a4988": {"ms_pins": [5, 6, 13], "microsteps": 12},
           "joints": [{"name": n, "driver": "a4988", "step_pin": s, "dir_pin": d}
                      for n, s, d in (("a", 17, 27), ("b", 22, 23), ("c", 24, 25))]}
    with pytest.raises(ConfigError, match="microsteps = 12 is not an A4988 mode"):
        validate_config(raw)
    raw["a4988"]["microsteps"] = 16
    raw["joints"][2]["dir_pin"] = 13
    with pytest.raises(ConfigError, match=r"BCM pin 13 is used twice: by a4988.ms_pins\[2\] \(MS3\) and by joints.c.dir_pin"):
        validate_config(raw)


# -- XML action files ---------------------------------------------------------------

BOMB = """<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>
<actions><group name="&lol3;"/></actions>"""
XXE = """<?xml version="1.0"?>
<!DOCTYPE actions [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<actions><group name="g"><wait seconds="&xxe;"/></group></actions>"""


@pytest.mark.parametrize("text", [BOMB, XXE], ids=["billion-laughs", "external-entity"])
def test_xml_bombs_and_external_entities_refused(tmp_path, text):
    p = tmp_path / "evil.xml"
    p.write_text(text)
    with pytest.raises(ConfigError, match="refused"):
        read_actions(p)


@pytest.mark.parametrize("body, msg", [
    ('<group name="g"><action><motor axis="x" dir="1" steps="10241"/></action></group>', "outside 0..10240"),
    ('<group name="g"><action><motor axis="x" dir="up" steps="1"/></action></group>', "dir='up'"),
    ('<group name="g"><jump/></group>', "unknown element <jump>"),
    ('<group name="g"><action><motor axis="x"', "not well-formed"),
])
def test_bad_action_files_refused(tmp_path, body, msg):
    p = tmp_path / "a.xml"
    p.write_text(f"<actions>{body}</actions>")
    with pytest.raises(ConfigError, match=msg):
        read_actions(p)


def test_action_file_round_trip(tmp_path):
    groups = {"G": [("move", [("x", 1024), ("y", -512)], True), ("gripper", "grip"), ("wait", 0.5),
                    ("move", [("z", 10)], False)]}
    write_actions(tmp_path / "a.xml", groups, robot="desktop_arm")
    assert read_actions(tmp_path / "a.xml") == groups


def test_imports_stay_light():
    import subprocess
    import sys
    code = ("import sys, labkit; assert 'labkit.hardware' not in sys.modules and 'gpiozero' not in sys.modules; "
            "import labkit.hardware; "
            "print(' '.join(m for m in ('torch', 'matplotlib', 'meshcat', 'nbformat', 'RPi') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == ""
