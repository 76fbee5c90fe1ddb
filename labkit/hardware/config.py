"""Robot configuration files (TOML): schema, validation, unit conversion.

A config names the kinematic model, one ``[[joints]]`` table per motor, an
optional ``[gripper]`` and e-stop pin. Keys in millimetres or degrees say so
(``_mm``, ``_deg``, ``_us``); :func:`load_config` returns SI values (m, rad, s).
Every BCM pin is checked (integer, GPIO 2-27, used once) before any device is
created. See ``hardware/desktop_arm.toml`` and ``hardware/parallel_scara.toml``
for annotated examples.
"""

import math
import os

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from labkit.errors import ConfigError
from labkit.hardware.drivers import microstep_pins
from labkit.hardware.pins import validate_pins
from labkit.hardware.stepper import parse_ratio
from labkit.robots import MODELS, SteppedModel, robot_model

__all__ = ["load_config", "validate_config"]

_ROBOT_KEYS = {"name", "model", "step_rate_hz", "max_rate_hz", "accel_steps_s2", "start_rate_hz",
               "home_deg", "home_mm", "estop_pin", "action_file", "board"}
_POWER_KEYS = {"motor_volts", "supply_amps", "fuse_amps"}
_PULL_KEYS = {"ohms"}
#: allowed pull resistor values, ohms: below, a driven pin sources over 1.5 mA into its pull (the nine of the
#: SCARA together over 13 mA); above, a pull-down on GPIO 0-8 loses to the chip's ~50 kOhm power-on pull-up
#: (over 0.76 V at the input, near the A4988's 0.99 V logic-low limit)
PULL_OHMS = (2200.0, 15000.0)
_A4988_KEYS = {"enable_pin", "ms_pins", "microsteps", "pulse_width_us", "dir_setup_us"}
_JOINT_KEYS = {"name", "axis", "driver", "step_pin", "dir_pin", "enable_pin", "ms_pins", "microsteps",
               "pins", "mode", "steps_per_rev", "gear_ratio", "steps_per_deg", "limits_deg", "invert"}
_GRIPPER_KEYS = {"type", "pin", "open_deg", "closed_deg", "min_pulse_ms", "max_pulse_ms", "approach_mm",
                 "settle_s"}


def _check_keys(table, allowed, where):
    if not isinstance(table, dict):
        raise ConfigError(f"{where} must be a table; got {type(table).__name__}")
    extra = sorted(set(table) - allowed)
    if extra:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(extra)}; allowed: {', '.join(sorted(allowed))}")


def _number(value, where, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where} = {value!r} must be a finite number")
    if positive and value <= 0:
        raise ConfigError(f"{where} = {value!r} must be positive")
    return float(value)


def _pair(value, where):
    if not (isinstance(value, list) and len(value) == 2):
        raise ConfigError(f"{where} = {value!r} must be a list [low, high]")
    lo, hi = (_number(v, where) for v in value)
    if not lo < hi:
        raise ConfigError(f"{where} = {value!r} must have low < high")
    return lo, hi


def load_config(path):
    """Read and :func:`validate_config` a robot TOML file: the normalised dict (m, rad, s) plus ``"path"``, its
    absolute path.

    A relative ``action_file`` is resolved against the file's folder; errors name the file, the key
    and what is allowed.

    Parameters
    ----------
    path : str or path-like
        The robot ``.toml`` (a shipped one: :func:`~labkit.hardware.configs.robot_config`).

    Returns
    -------
    dict

    Examples
    --------
    >>> from labkit.hardware import load_config, robot_config
    >>> cfg = load_config(robot_config("desktop_arm"))
    >>> cfg["model"], len(cfg["joints"]), [round(v, 4) for v in cfg["home_q"]]   # home_deg = [0, 45, 75] -> rad
    ('desktop_arm', 3, [0.0, 0.7854, 1.309])
    >>> load_config("missing.toml")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: robot config 'missing.toml' not found
    """
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            raw = tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"robot config {path!r} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    cfg = validate_config(raw, where=path)
    cfg["path"] = os.path.abspath(path)
    if cfg["action_file"] is not None and not os.path.isabs(cfg["action_file"]):
        cfg["action_file"] = os.path.join(os.path.dirname(cfg["path"]), cfg["action_file"])
    return cfg


def validate_config(raw, where="config"):
    """Validate a parsed config against the schema, convert ``_mm``/``_deg``/``_us`` keys to SI and fill the defaults.

    The joint count is checked against the model's motors and every BCM pin (integer, GPIO 2-27,
    used once) before any device exists.

    Parameters
    ----------
    raw : dict
        A parsed TOML document: ``[robot]`` and ``[[joints]]`` (required), ``[a4988]``,
        ``[gripper]``, ``[power]``, ``[pulls]``.
    where : str
        What the messages call the source (usually the file's name).

    Returns
    -------
    dict
        ``name``, ``model``, ``board``, ``power``, ``pulls`` (``ohms``, default 10 kOhm),
        ``step_rate_hz``, ``max_rate_hz``, ``accel``, ``start_rate_hz``, ``home_q`` (rad) or
        ``home_p`` (m), ``action_file``, ``estop_pin``, ``a4988``, ``joints`` (one dict per motor),
        ``gripper`` and ``pins`` (role -> BCM pin).

    Examples
    --------
    >>> from labkit.hardware import validate_config
    >>> raw = {"robot": {"model": "parallel_scara", "home_mm": [0, 29.3]},
    ...        "joints": [{"name": "left", "driver": "uln2003", "pins": [17, 18, 27, 22]},
    ...                   {"name": "right", "driver": "uln2003", "pins": [23, 24, 25, 16]}]}
    >>> cfg = validate_config(raw)
    >>> cfg["home_p"], cfg["step_rate_hz"], cfg["joints"][1]["mode"]     # mm -> m; defaults filled
    ([0.0, 0.0293], 500.0, 'half')
    >>> raw["joints"][1]["pins"] = [23, 24, 25, 17]
    >>> validate_config(raw, where="my_scara.toml")
    Traceback (most recent call last):
    ...
    labkit.errors.ConfigError: my_scara.toml: BCM pin 17 is used twice: by joints.left.pins[0] (IN1) and by joints.right.pins[3] (IN4)
    """
    _check_keys(raw, {"robot", "a4988", "joints", "gripper", "power", "pulls"}, where)
    robot = raw.get("robot")
    if robot is None:
        raise ConfigError(f"{where}: missing [robot] table")
    _check_keys(robot, _ROBOT_KEYS, f"{where}: [robot]")
    model = robot.get("model")
    kin = robot_model(model) if isinstance(model, str) and model in MODELS else None
    if not isinstance(kin, SteppedModel):     # unknown, or a model with no motors (the Panda)
        drivable = [name for name in MODELS if isinstance(robot_model(name), SteppedModel)]
        raise ConfigError(f"{where}: [robot] model = {model!r}; allowed: {', '.join(drivable)} "
                          "(the models labkit drives on motors)")
    out = {"name": str(robot.get("name", model)), "model": model, "board": str(robot.get("board", "Raspberry Pi"))}
    power = raw.get("power", {})
    _check_keys(power, _POWER_KEYS, f"{where}: [power]")
    out["power"] = {k: _number(v, f"{where}: power.{k}", True) for k, v in power.items()}
    pulls = raw.get("pulls", {})
    _check_keys(pulls, _PULL_KEYS, f"{where}: [pulls]")
    ohms = _number(pulls.get("ohms", 10000), f"{where}: pulls.ohms", True)
    if not PULL_OHMS[0] <= ohms <= PULL_OHMS[1]:
        raise ConfigError(f"{where}: pulls.ohms = {pulls['ohms']!r} is outside {PULL_OHMS[0]:g}..{PULL_OHMS[1]:g} "
                          "ohms: lower loads every driven pin, higher loses to the Pi's ~50 kOhm power-on pull-ups "
                          "on GPIO 0-8 (hardware/README.md, safe states)")
    out["pulls"] = {"ohms": ohms}
    out["step_rate_hz"] = _number(robot.get("step_rate_hz", 500), f"{where}: robot.step_rate_hz", True)
    out["max_rate_hz"] = _number(robot.get("max_rate_hz", 4000), f"{where}: robot.max_rate_hz", True)
    if out["step_rate_hz"] > out["max_rate_hz"]:
        raise ConfigError(f"{where}: robot.step_rate_hz = {out['step_rate_hz']} exceeds max_rate_hz = "
                          f"{out['max_rate_hz']}")
    acc = robot.get("accel_steps_s2")
    out["accel"] = None if acc is None else _number(acc, f"{where}: robot.accel_steps_s2", True)
    sr = robot.get("start_rate_hz")
    out["start_rate_hz"] = None if sr is None else _number(sr, f"{where}: robot.start_rate_hz", True)
    if "home_deg" in robot and "home_mm" in robot:
        raise ConfigError(f"{where}: give robot.home_deg or robot.home_mm, not both")
    out["home_q"] = None if "home_deg" not in robot else [math.radians(_number(v, f"{where}: robot.home_deg"))
                                                          for v in robot["home_deg"]]
    out["home_p"] = None if "home_mm" not in robot else [_number(v, f"{where}: robot.home_mm") / 1000
                                                         for v in robot["home_mm"]]
    out["action_file"] = robot.get("action_file")
    pin_uses = []
    out["estop_pin"] = robot.get("estop_pin")
    if out["estop_pin"] is not None:
        pin_uses.append((out["estop_pin"], "robot.estop_pin"))

    shared = raw.get("a4988", {})
    _check_keys(shared, _A4988_KEYS, f"{where}: [a4988]")
    out["a4988"] = _driver_common(shared, f"{where}: a4988")
    for key in ("enable_pin",):
        if shared.get(key) is not None:
            pin_uses.append((shared[key], f"a4988.{key}"))
    for k, p in enumerate(shared.get("ms_pins") or []):
        pin_uses.append((p, f"a4988.ms_pins[{k}] (MS{k + 1})"))

    joints = raw.get("joints")
    if not isinstance(joints, list) or not joints:
        raise ConfigError(f"{where}: needs at least one [[joints]] table")
    out["joints"] = [_joint(j, i, shared, pin_uses, where) for i, j in enumerate(joints)]
    for key in ("name", "axis"):
        vals = [j[key] for j in out["joints"]]
        if len(set(vals)) != len(vals):
            raise ConfigError(f"{where}: joint {key}s must be unique; got {vals}")
    want = kin.motor_count
    if len(out["joints"]) != want:
        raise ConfigError(f"{where}: model {model} has {want} motor joints; the config lists {len(out['joints'])}")
    if out["home_q"] is not None and len(out["home_q"]) != want:
        raise ConfigError(f"{where}: robot.home_deg needs {want} values; got {len(out['home_q'])}")
    axes = kin.task_axes
    if out["home_p"] is not None and len(out["home_p"]) != len(axes):
        raise ConfigError(f"{where}: robot.home_mm needs {len(axes)} values ({', '.join(axes)}) for model {model}; "
                          f"got {len(out['home_p'])}")

    out["gripper"] = None
    if raw.get("gripper") is not None:
        out["gripper"] = _gripper(raw["gripper"], pin_uses, where)
    validate_pins(pin_uses, where)
    out["pins"] = {role: pin for pin, role in pin_uses}
    return out


def _driver_common(t, where):
    out = {}
    if "microsteps" in t:
        microstep_pins(t["microsteps"])
        out["microsteps"] = int(t["microsteps"])
    if "ms_pins" in t and t["ms_pins"] is not None:
        if not (isinstance(t["ms_pins"], list) and len(t["ms_pins"]) == 3):
            raise ConfigError(f"{where}.ms_pins = {t['ms_pins']!r} must list MS1, MS2, MS3")
        out["ms_pins"] = list(t["ms_pins"])
    if "enable_pin" in t:
        out["enable_pin"] = t["enable_pin"]
    out["pulse_width_s"] = _number(t.get("pulse_width_us", 2), f"{where}.pulse_width_us", True) * 1e-6
    out["dir_setup_s"] = _number(t.get("dir_setup_us", 1), f"{where}.dir_setup_us", True) * 1e-6
    if out["pulse_width_s"] < 1e-6:
        raise ConfigError(f"{where}.pulse_width_us = {out['pulse_width_s'] * 1e6} is below the A4988's 1 us minimum")
    if out["dir_setup_s"] < 2e-7:
        raise ConfigError(f"{where}.dir_setup_us = {out['dir_setup_s'] * 1e6} is below the A4988's 0.2 us minimum")
    return out


def _joint(j, i, shared, pin_uses, where):
    w = f"{where}: joints[{i}]"
    _check_keys(j, _JOINT_KEYS, w)
    name = str(j.get("name", f"joint{i + 1}"))
    w = f"{where}: joints[{i}] ({name})"
    out = {"name": name, "axis": str(j.get("axis", name)), "driver": j.get("driver")}
    if out["driver"] == "a4988":
        for key in ("step_pin", "dir_pin"):
            if key not in j:
                raise ConfigError(f"{w}: an a4988 joint needs {key}")
            pin_uses.append((j[key], f"joints.{name}.{key}"))
        out["step_pin"], out["dir_pin"] = j["step_pin"], j["dir_pin"]
        if "enable_pin" in j:
            pin_uses.append((j["enable_pin"], f"joints.{name}.enable_pin"))
        for k, p in enumerate(j.get("ms_pins") or []):
            pin_uses.append((p, f"joints.{name}.ms_pins[{k}] (MS{k + 1})"))
        common = _driver_common(shared, f"{where}: a4988")
        own = _driver_common(j, w)
        for key in ("microsteps", "ms_pins", "enable_pin"):
            if key in own:
                common[key] = own[key]
        for key in ("pulse_width", "dir_setup"):
            if f"{key}_us" in j:
                common[f"{key}_s"] = own[f"{key}_s"]
        common.setdefault("microsteps", 16)
        if "microsteps" in own and "ms_pins" not in own and shared.get("ms_pins") and \
                own["microsteps"] != int(shared.get("microsteps", 16)):
            raise ConfigError(f"{w}: microsteps = {own['microsteps']} differs from the shared [a4988] MS pins' "
                              f"{int(shared.get('microsteps', 16))}; give this joint its own ms_pins")
        out.update(common)
        out["steps_per_rev"] = int(_number(j.get("steps_per_rev", 200), f"{w}.steps_per_rev", True))
    elif out["driver"] == "uln2003":
        pins = j.get("pins")
        if not (isinstance(pins, list) and len(pins) == 4):
            raise ConfigError(f"{w}: a uln2003 joint needs pins = [IN1, IN2, IN3, IN4]; got {pins!r}")
        for k, p in enumerate(pins):
            pin_uses.append((p, f"joints.{name}.pins[{k}] (IN{k + 1})"))
        out["pins"] = list(pins)
        out["mode"] = j.get("mode", "half")
        if out["mode"] not in ("half", "full"):
            raise ConfigError(f"{w}.mode = {out['mode']!r}; allowed: half, full")
        out["steps_per_rev"] = int(_number(j.get("steps_per_rev", 32), f"{w}.steps_per_rev", True))
    else:
        raise ConfigError(f"{w}.driver = {out['driver']!r}; allowed: a4988, uln2003")
    out["gear_ratio"] = parse_ratio(j.get("gear_ratio", 1.0))
    spd = j.get("steps_per_deg")
    out["steps_per_deg"] = None if spd is None else _number(spd, f"{w}.steps_per_deg", True)
    out["limits"] = None
    if "limits_deg" in j:
        lo, hi = _pair(j["limits_deg"], f"{w}.limits_deg")
        out["limits"] = (math.radians(lo), math.radians(hi))
    out["invert"] = bool(j.get("invert", False))
    return out


def _gripper(g, pin_uses, where):
    _check_keys(g, _GRIPPER_KEYS, f"{where}: [gripper]")
    kind = g.get("type")
    if kind not in ("magnet", "servo"):
        raise ConfigError(f"{where}: gripper.type = {kind!r}; allowed: magnet, servo")
    if "pin" not in g:
        raise ConfigError(f"{where}: gripper needs pin")
    pin_uses.append((g["pin"], "gripper.pin"))
    out = {"type": kind, "pin": g["pin"],
           "approach": _number(g.get("approach_mm", 0), f"{where}: gripper.approach_mm") / 1000,
           "settle_s": _number(g.get("settle_s", 0.2), f"{where}: gripper.settle_s")}
    if kind == "servo":
        out["open_deg"] = _number(g.get("open_deg", 60), f"{where}: gripper.open_deg")
        out["closed_deg"] = _number(g.get("closed_deg", 0), f"{where}: gripper.closed_deg")
        out["min_pulse_s"] = _number(g.get("min_pulse_ms", 0.5), f"{where}: gripper.min_pulse_ms", True) / 1000
        out["max_pulse_s"] = _number(g.get("max_pulse_ms", 2.5), f"{where}: gripper.max_pulse_ms", True) / 1000
        if not out["min_pulse_s"] < out["max_pulse_s"]:
            raise ConfigError(f"{where}: gripper.min_pulse_ms must be below max_pulse_ms")
    return out
