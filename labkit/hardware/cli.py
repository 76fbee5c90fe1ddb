"""``labkit jog ROBOT``, and how a robot's name finds its config (:func:`resolve_robot`)."""

import math
import os
import sys
from pathlib import Path

from labkit.errors import ConfigError, LabkitError
from labkit.hardware import pins
from labkit.hardware.clock import MonotonicClock
from labkit.hardware.configs import hardware_dir
from labkit.hardware.robot import load_robot
from labkit.hardware.safety import install_sigterm

__all__ = ["add_parser", "find_configs", "jog", "resolve_robot"]

JOG_KEYS = (("q", "a"), ("w", "s"), ("e", "d"))
HELP = ("keys: q/a joint 1 +/-, w/s joint 2 +/-, e/d joint 3 +/-, g grip, o open/ungrip, h home, "
        "r reset the e-stop, p print, ? help, x quit")


def add_parser(sub):
    """Add ``labkit jog`` to ``sub`` (``doctor`` and ``wiring`` are the maker's: :mod:`labkit.maker.doctor`)."""
    j = sub.add_parser("jog", help="jog a robot's joints from the keyboard (mock pins unless --real)")
    j.add_argument("robot", help="desktop_arm, parallel_scara, or a path to a robot .toml")
    j.add_argument("--real", action="store_true", help="use the real pin backend (lgpio on a Pi)")
    j.add_argument("--step-deg", type=float, default=2.0, help="joint step per key press, degrees (default 2)")
    j.add_argument("--realtime", action="store_true", help="on the mock, take the real time of each move")
    j.add_argument("--config-dir", help="folder with robot *.toml files")
    j.set_defaults(func=jog)


def _config_dirs(explicit=None):
    if explicit:
        return [Path(explicit)]
    here = (Path.cwd() / "hardware").resolve()
    shipped = hardware_dir().resolve()
    return [d for d in dict.fromkeys([here, shipped]) if d.is_dir()]


def find_configs(config_dir=None):
    """Robot ``*.toml`` files in the config folder(s), sorted."""
    out = []
    for d in _config_dirs(config_dir):
        out.extend(sorted(d.glob("*.toml")))
    return out


def resolve_robot(name, config_dir=None):
    """Path of a robot config from a name ("desktop_arm": ./hardware, then labkit's shipped
    configs, or only ``config_dir`` when given) or a path."""
    p = Path(name)
    if p.suffix == ".toml" or p.is_file():
        return p
    for c in find_configs(config_dir):
        if c.stem == name:
            return c
    names = sorted(dict.fromkeys(c.stem for c in find_configs(config_dir)))
    raise ConfigError(f"no robot config {name!r}; available: {names} (or give a path to a .toml)")


def _keys(stream):
    """Yield single characters from ``stream``; cbreak mode when it is a terminal."""
    if stream.isatty():
        import termios  # lazy: termios (Unix only)
        import tty  # lazy: tty (Unix only)
        fd = stream.fileno()
        old = termios.tcgetattr(fd)
        try:
            tty.setcbreak(fd)
            while True:
                ch = stream.read(1)
                if not ch:
                    return
                yield ch
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, old)
    else:
        for line in stream:
            yield from line


def jog(args):
    """Keyboard jog; reads keys from the terminal, or from stdin when it is not a terminal."""
    path = resolve_robot(args.robot, args.config_dir)
    backend = "mock"
    if args.real and os.environ.get("LABKIT_GPIO", "").strip().lower() == "mock":
        print("labkit jog: LABKIT_GPIO=mock overrides --real", file=sys.stderr)
    elif args.real:
        probe = pins.probe_real_backend()
        if not probe.ok:
            print(f"labkit jog: --real refused: {probe.message}; no pin was touched "
                  "(`labkit doctor --real` says more; drop --real to jog the mock)", file=sys.stderr)
            return 2
        backend = "lgpio"
    clock = MonotonicClock() if args.realtime else None
    step = math.radians(args.step_deg)
    install_sigterm()
    with load_robot(path, backend=backend, clock=clock) as robot:
        print(f"jogging {robot.name} on {robot.backend} pins; {HELP}")
        try:
            for ch in _keys(sys.stdin):
                if ch in " \n\r\t":
                    continue
                if ch in ("x", "\x1b", "\x04"):
                    break
                try:
                    if ch == "?":
                        print(HELP)
                    elif ch == "p":
                        print(f"q = {robot.degrees()} deg, tool at {[round(float(v) * 1000, 2) for v in robot.position]} mm")
                    elif ch == "h":
                        robot.home()
                        print(f"home: q = {robot.degrees()} deg")
                    elif ch in ("g", "o"):
                        if robot.gripper is None:
                            print("no gripper configured")
                        else:
                            robot.pick() if ch == "g" else robot.place()   # refused while the e-stop is tripped
                            print(f"gripper {robot.gripper.state}")
                    elif ch == "r":
                        print("e-stop reset: moves allowed again" if robot.reset_estop() else
                              "e-stop not tripped: nothing to reset")
                    else:
                        hit = [(i, 1 if ch == k[0] else -1) for i, k in enumerate(JOG_KEYS) if ch in k]
                        if not hit or hit[0][0] >= len(robot.joints):
                            print(f"key {ch!r} does nothing; {HELP}")
                            continue
                        i, sgn = hit[0]
                        robot.jog(i, sgn * step)
                        print(f"{robot.joints[i].name} {'+' if sgn > 0 else '-'}{args.step_deg:g} deg -> "
                              f"q = {robot.degrees()} deg")
                except LabkitError as exc:
                    print(f"refused: {exc}")
        except KeyboardInterrupt:
            print("interrupted")
        print(f"final q = {robot.degrees()} deg")
        if robot.timeline is not None:
            print("pulses per pin: " + ", ".join(f"BCM{p}={n}" for p, n in robot.timeline.summary().items()))
    return 0
