"""``labkit doctor`` (what the hardware layer sees on this machine) and ``labkit wiring ROBOT``.

Maker tools: they read the runtime (:mod:`labkit.hardware`), never the other way round.
"""

import importlib.util
import json
import os
import platform
import re
import shutil
import subprocess
import sys

from labkit.errors import LabkitError
from labkit.hardware import pins
from labkit.hardware.cli import find_configs, resolve_robot
from labkit.hardware.config import load_config
from labkit.hardware.failsafe import config_txt
from labkit.hardware.robot import Robot
from labkit.maker.wiring import wiring_command

__all__ = ["add_parser", "audio_report", "camera_report", "doctor", "wiring"]

EXTRAS = {
    "ml": ("torch", "sklearn", "tqdm"),
    "viz": ("meshcat", "matplotlib", "ipywidgets"),
    "grading": ("nbformat", "nbclient", "ipykernel"),
    "speech": ("pocketsphinx",),
    "pi": ("gpiozero", "lgpio"),
}

def add_parser(sub):
    """Add the maker's subcommands (``doctor``, ``wiring``) to ``sub``."""
    p = sub.add_parser("doctor", help="check the pin backend, real pins, robot configs, cameras, audio inputs and extras")
    p.add_argument("--config-dir", help="folder with robot *.toml files (default: ./hardware and labkit's shipped configs)")
    p.add_argument("--no-camera", action="store_true", help="skip the camera probe")
    p.add_argument("--real", action="store_true", help="exit 1 unless the real (lgpio) pin backend works here")
    p.add_argument("--config-txt", metavar="ROBOT",
                   help="print only the config.txt lines (gpio=, dtparam=strict_gpiod) that make the Pi's firmware "
                        "set ROBOT's pins safe at boot: desktop_arm, parallel_scara or a .toml")
    p.set_defaults(func=doctor)
    w = sub.add_parser("wiring", help="draw a robot's wiring diagram (SVG + PNG) from its config")
    w.add_argument("robot", help="desktop_arm, parallel_scara, or a path to a robot .toml")
    w.add_argument("--out", required=True, help="the SVG to write (a PNG of the same name goes beside it)")
    w.add_argument("--no-png", action="store_true", help="write only the SVG")
    w.add_argument("--config-dir", help="folder with robot *.toml files")
    w.set_defaults(func=wiring)


_CAMERA_CHILD = r"""
import json, sys
out = {"libcamera": None, "v4l2": {}}
try:
    from picamera2 import Picamera2
except Exception as exc:
    out["libcamera"] = "picamera2 not importable (%s)" % type(exc).__name__
else:
    try:
        out["libcamera"] = [dict((k, str(v)) for k, v in dict(c).items()) for c in Picamera2.global_camera_info()]
    except Exception as exc:
        out["libcamera"] = "picamera2 failed: %s: %s" % (type(exc).__name__, exc)
print(json.dumps(out), flush=True)
try:
    import cv2
except Exception as exc:
    print(json.dumps({"cv2": "%s: %s" % (type(exc).__name__, exc)}), flush=True)
    sys.exit(0)
for path in sys.argv[1:]:
    c = cv2.VideoCapture(path)
    ok = bool(c.isOpened() and c.read()[0])
    c.release()
    print(json.dumps({"device": path, "frame": ok}), flush=True)
"""

#: the V4L2 nodes doctor opens (a Pi also lists its codec and ISP nodes, /dev/video10 and up, which are no cameras)
V4L2_PROBE = 4


def camera_report(dev_dir="/dev", timeout=5.0, python=None, env=None):
    """Lines about the cameras: libcamera ones via picamera2, then ``/dev/video*`` with a frame test.

    The probes run in a child process (``python``, default this interpreter) killed
    after ``timeout`` seconds, so a hung driver cannot hang doctor. The first
    :data:`V4L2_PROBE` video nodes are opened with ``cv2.VideoCapture``; the rest are listed.
    A child that cannot be started (no such interpreter, an exec format error under an emulator,
    no memory or process slot left) is reported as a probe not run, and every camera as not probed.
    """
    try:
        nodes = sorted((n for n in os.listdir(dev_dir) if re.fullmatch(r"video\d+", n)), key=lambda n: int(n[5:]))
    except OSError:
        nodes = []
    probe = [os.path.join(dev_dir, n) for n in nodes[:V4L2_PROBE]]
    lines, seen, started = [], {}, True
    child = python or sys.executable
    try:
        res = subprocess.run([child, "-c", _CAMERA_CHILD, *probe], capture_output=True,
                             text=True, timeout=timeout, env=env)
        stdout, note = res.stdout, (None if res.returncode == 0 else
                                    "probe failed: " + (res.stderr.strip().splitlines() or ["?"])[-1])
    except subprocess.TimeoutExpired as exc:
        stdout = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        note = f"no answer within {timeout:g} s (camera busy or driver hung)"
    except OSError as exc:          # the child never ran: nothing is known about the cameras
        stdout, started = "", False
        note = f"probe not run: could not start {child} ({exc.strerror or exc})"
    msgs = [json.loads(ln) for ln in stdout.splitlines() if ln.startswith("{")]
    lib = msgs[0]["libcamera"] if msgs and "libcamera" in msgs[0] else "not probed"
    if isinstance(lib, list):
        if lib:
            for i, c in enumerate(lib):
                lines.append(f"libcamera {i}: {c.get('Model', '?')} ({c.get('Id', '')}); open_camera({i}) uses picamera2")
        else:
            lines.append("libcamera: none (picamera2 lists no camera; check the ribbon cable and "
                         "`rpicam-hello --list-cameras`)")
    else:
        lines.append(f"libcamera: {lib}" + ("; on Raspberry Pi OS: sudo apt install python3-picamera2, venv with "
                                            "--system-site-packages" if "not importable" in lib else ""))
    for m in msgs[1:]:
        if "cv2" in m:
            lines.append(f"V4L2: cannot probe, opencv failed: {m['cv2']}")
        elif "device" in m:
            seen[m["device"]] = m["frame"]
    if not nodes:
        lines.append(f"V4L2: none ({dev_dir}/video* absent)")
    for n in nodes:
        p = os.path.join(dev_dir, n)
        if p in seen:
            state = "gave a frame (cv2.VideoCapture)" if seen[p] else "no frame (not a capture node, or busy)"
        elif p in probe and started:
            state = "not answered"
        else:
            state = "present, not probed"
        lines.append(f"V4L2 {p}: {state}")
    if note:
        lines.append(note)
    return lines


def audio_report(proc="/proc/asound", arecord="arecord", timeout=5.0):
    """Lines about the audio inputs (the speech lab's microphone): ALSA's card list and capture devices.

    ``/proc/asound/cards`` names every sound card (a Pi's HDMI outputs too),
    ``/proc/asound/pcm`` says which devices capture; ``arecord -l`` (Debian's
    ``alsa-utils``) is asked too when it is installed.
    """
    lines = []
    try:
        with open(os.path.join(proc, "cards"), encoding="utf-8", errors="replace") as fh:
            cards = [ln.strip() for ln in fh if ln.partition("[")[0].strip().isdigit()]
    except OSError:
        cards = None
    if cards is None:
        lines.append(f"sound cards: none ({proc}/cards absent: no ALSA here)")
    elif not cards:
        lines.append("sound cards: none")
    else:
        lines.extend(f"sound card {c}" for c in cards)
    try:
        with open(os.path.join(proc, "pcm"), encoding="utf-8", errors="replace") as fh:
            capture = [ln.strip() for ln in fh if "capture" in ln]
    except OSError:
        capture = []
    tool = shutil.which(arecord)
    listed = None
    if tool:
        try:
            res = subprocess.run([tool, "-l"], capture_output=True, text=True, timeout=timeout)
            listed = [ln.strip() for ln in res.stdout.splitlines() if ln.startswith("card ")]
        except (subprocess.TimeoutExpired, OSError) as exc:
            lines.append(f"arecord -l: failed ({type(exc).__name__})")
    if listed:
        lines.extend(f"audio input {ln} (arecord -l)" for ln in listed)
    elif capture:
        lines.extend(f"audio input {ln} (/proc/asound/pcm)" for ln in capture)
    if not listed and not capture:
        lines.append("audio inputs: none (plug in a USB microphone; the speech lab can use recorded files)")
    if not tool:
        lines.append("arecord: not installed (sudo apt install alsa-utils to test a microphone)")
    return lines


def doctor(args):
    """Print the environment labkit's hardware layer sees.

    Exit status 1 when a config is invalid, or when real pins are wanted (``--real``,
    or the chosen backend is lgpio) and :func:`~labkit.hardware.pins.probe_real_backend`
    fails; off a Pi, on the mock, the real-pins line only informs. With ``--config-txt ROBOT``
    it prints only ROBOT's config.txt lines (:func:`~labkit.hardware.failsafe.config_txt`).
    """
    if getattr(args, "config_txt", None):
        print(config_txt(load_config(resolve_robot(args.config_txt, args.config_dir))), end="")
        return 0
    rc = 0
    print("labkit doctor")
    print(f"  python        {platform.python_version()} ({sys.executable})")
    print(f"  platform      {platform.platform()}{' (Raspberry Pi)' if pins.is_raspberry_pi() else ''}")
    try:
        backend, reason = pins.choose_backend()
        print(f"  pin backend   {backend} ({reason})")
    except LabkitError as exc:
        backend = None
        print(f"  pin backend   ERROR: {exc}")
        rc = 1
    state, detail = pins.lgpio_status()
    print(f"  lgpio module  {state}: {detail}")
    probe = pins.probe_real_backend()
    wanted = getattr(args, "real", False) or backend == "lgpio"
    if probe.ok:
        print(f"  real pins     ok: {probe.message}")
    else:
        print(f"  real pins     {'FAILED' if wanted else 'unavailable'}: {probe.message}")
        if wanted:
            print("                the real (lgpio) backend cannot run; `labkit jog --real` will refuse")
            rc = 1
    configs = find_configs(args.config_dir)
    if not configs:
        print("  robot configs none found (looked in ./hardware and labkit's shipped configs)")
    for c in configs:
        try:
            cfg = load_config(c)
            with Robot(cfg, backend="mock"):
                pass
            print(f"  robot config  {c}: ok ({cfg['name']}, {len(cfg['joints'])} joints, "
                  f"{len(cfg['pins'])} pins)")
        except LabkitError as exc:
            print(f"  robot config  {c}: INVALID: {exc}")
            rc = 1
    if not args.no_camera:
        for line in camera_report():
            print(f"  camera        {line}")
    for line in audio_report():
        print(f"  audio         {line}")
    for extra, mods in EXTRAS.items():
        have = [f"{m} {'yes' if importlib.util.find_spec(m) else 'no'}" for m in mods]
        print(f"  extra {extra:<8}{', '.join(have)}")
    return rc


def wiring(args):
    """``labkit wiring ROBOT --out FILE``: see :func:`labkit.maker.wiring.wiring_command`."""
    return wiring_command(resolve_robot(args.robot, args.config_dir), args.out, png=not args.no_png)
