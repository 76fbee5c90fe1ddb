"""`labkit doctor` and `jog --real` name why real pins cannot run (fakes, no Pi needed); cameras, audio; the arm's floor."""

import io
import os
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from labkit.errors import UnreachableError
from labkit.maker import doctor as hwcli
from labkit.hardware import pins
from labkit.hardware.pins import RealPinProbe, probe_real_backend

ROOT = Path(__file__).resolve().parents[1]
ON_PI = pins.is_raspberry_pi()


def fake_root(tmp_path, model=b"Raspberry Pi 5 Model B Rev 1.0\0", chips=("gpiochip0", "gpiochip4"), docker=False):
    r = tmp_path / "root"
    (r / "proc" / "device-tree").mkdir(parents=True)
    if model is not None:
        (r / "proc" / "device-tree" / "model").write_bytes(model)
    (r / "dev").mkdir()
    for c in chips:
        (r / "dev" / c).write_bytes(b"")
    if docker:
        (r / ".dockerenv").write_bytes(b"")
    return str(r)


def lgpio_ok():
    return "ok", "lgpio 0.2.2.0 (fake)"


class FakeFactory:
    made = []

    def __init__(self, chip=None):
        self.chip, self.closed, self.claimed = 0 if chip is None else chip, 0, []
        FakeFactory.made.append(self)

    def close(self):
        self.closed += 1


# -- the probe -------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("model", [None, b"Generic DT based system\0"])
def test_probe_says_not_a_raspberry_pi(tmp_path, model):
    p = probe_real_backend(fake_root(tmp_path, model=model), environ={}, lgpio_state=lgpio_ok,
                           factory_class=FakeFactory)
    assert not p.ok and p.problem == "not-pi" and p.message.startswith("not a Raspberry Pi")
    assert ("Generic DT based system" in p.message) == (model is not None)


@pytest.mark.parametrize("state", ["missing", "empty", "broken"])
def test_probe_names_a_missing_or_placeholder_lgpio(tmp_path, state):
    p = probe_real_backend(fake_root(tmp_path), environ={}, lgpio_state=lambda: (state, f"why {state}"),
                           factory_class=FakeFactory)
    assert p.problem == f"lgpio-{state}" and f"why {state}" in p.message and p.model.startswith("Raspberry Pi 5")


def test_probe_without_gpiochip_and_inside_a_container(tmp_path):
    bare = probe_real_backend(fake_root(tmp_path / "a", chips=()), environ={}, lgpio_state=lgpio_ok,
                              factory_class=FakeFactory)
    assert bare.problem == "no-gpiochip" and "/dev/gpiochip" in bare.message and bare.container is None
    boxed = probe_real_backend(fake_root(tmp_path / "b", chips=(), docker=True), environ={}, lgpio_state=lgpio_ok,
                               factory_class=FakeFactory)
    assert boxed.problem == "no-gpiochip" and boxed.container == "docker"
    assert "inside a docker container" in boxed.message and "--device /dev/gpiochip0" in boxed.message
    podman = probe_real_backend(fake_root(tmp_path / "c", chips=()), environ={"container": "podman"},
                                lgpio_state=lgpio_ok, factory_class=FakeFactory)
    assert podman.container == "podman" and "podman container" in podman.message


def test_probe_permission_error_names_the_gpio_group(tmp_path, monkeypatch):
    root = fake_root(tmp_path)
    real_open, asked = os.open, []

    def deny(path, flags, *a, **k):
        if str(path).startswith(root) and "gpiochip" in str(path):
            asked.append((path, flags))
            raise PermissionError(13, "Permission denied", path)
        return real_open(path, flags, *a, **k)

    monkeypatch.setattr(pins.os, "open", deny)
    FakeFactory.made.clear()
    p = probe_real_backend(root, environ={}, lgpio_state=lgpio_ok, factory_class=FakeFactory)
    assert p.problem == "permission" and "/dev/gpiochip0" in p.message and "group gpio" in p.message
    assert "usermod -aG gpio" in p.message and asked[0][1] & os.O_RDWR
    assert FakeFactory.made == []          # no factory built after the permission failure


def test_probe_builds_and_closes_the_factory_claiming_nothing(tmp_path):
    FakeFactory.made.clear()
    p = probe_real_backend(fake_root(tmp_path), environ={}, lgpio_state=lgpio_ok, factory_class=FakeFactory)
    assert p.ok and p.problem is None and p.chips == ("gpiochip0", "gpiochip4")
    assert len(FakeFactory.made) == 1 and FakeFactory.made[0].closed == 1 and FakeFactory.made[0].claimed == []
    assert "opened and closed on gpiochip0" in p.message


def test_probe_names_a_failing_factory(tmp_path):
    class PinUnknownPi(RuntimeError):
        pass

    def boom():
        raise PinUnknownPi("unable to parse Raspberry Pi revision")

    p = probe_real_backend(fake_root(tmp_path), environ={}, lgpio_state=lgpio_ok, factory_class=boom)
    assert p.problem == "factory" and "PinUnknownPi" in p.message and "revision" in p.message


@pytest.mark.skipif(ON_PI, reason="off a Pi only")
def test_probe_here_is_not_ok():
    p = probe_real_backend()
    assert not p.ok and p.problem == "not-pi" and "not a Raspberry Pi" in p.message


# -- doctor ----------------------------------------------------------------------------------------------------------

@pytest.mark.skipif(ON_PI, reason="off a Pi only")
def test_doctor_off_a_pi_says_not_a_raspberry_pi(capsys, monkeypatch):
    from labkit.cli import main
    monkeypatch.delenv("LABKIT_GPIO", raising=False)
    monkeypatch.delenv("GPIOZERO_PIN_FACTORY", raising=False)
    assert main(["doctor", "--no-camera"]) == 0          # on the mock the real-pins line informs
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("real pins"))
    assert "unavailable: not a Raspberry Pi" in line and " ok" not in line
    assert main(["doctor", "--no-camera", "--real"]) == 1  # asked for real pins: an error
    assert "FAILED: not a Raspberry Pi" in capsys.readouterr().out


def test_doctor_fails_when_lgpio_is_chosen_but_the_probe_fails(capsys, monkeypatch):
    from labkit.cli import main
    bad = RealPinProbe("permission", "no permission to open /dev/gpiochip0: user 'maker' is not in group gpio")
    monkeypatch.setattr(pins, "probe_real_backend", lambda: bad)
    monkeypatch.setattr(pins, "choose_backend", lambda: ("lgpio", "running on a Raspberry Pi"))
    assert main(["doctor", "--no-camera"]) == 1
    assert "real pins     FAILED: no permission to open /dev/gpiochip0" in capsys.readouterr().out
    good = RealPinProbe(None, "lgpio factory opened and closed on gpiochip0 (fake)")
    monkeypatch.setattr(pins, "probe_real_backend", lambda: good)
    assert main(["doctor", "--no-camera"]) == 0
    assert "real pins     ok: lgpio factory opened" in capsys.readouterr().out


# -- jog --real --------------------------------------------------------------------------------------------------------

def _no_pins(*a, **k):
    raise AssertionError("a pin factory was built")


def test_jog_real_refuses_before_any_pin(capsys, monkeypatch):
    from labkit.cli import main
    from labkit.hardware import robot as robot_mod
    monkeypatch.delenv("LABKIT_GPIO", raising=False)
    monkeypatch.setattr(robot_mod, "make_factory", _no_pins)
    monkeypatch.setattr(sys, "stdin", io.StringIO("qqq x"))
    for probe in ([None] if not ON_PI else []) + [RealPinProbe("no-gpiochip", "no /dev/gpiochip* on this Pi")]:
        if probe is not None:
            monkeypatch.setattr(pins, "probe_real_backend", lambda p=probe: p)
        expect = probe.message if probe is not None else "not a Raspberry Pi"
        assert main(["jog", "desktop_arm", "--real"]) == 2
        cap = capsys.readouterr()
        assert "--real refused: " + expect in cap.err and "no pin was touched" in cap.err
        assert "jogging" not in cap.out


# -- cameras and audio (fakes) -----------------------------------------------------------------------------------------

FAKE_PICAMERA2 = '''
import time
class Picamera2:
    @staticmethod
    def global_camera_info():
        time.sleep({delay})
        return [{{"Model": "imx708", "Location": 2, "Id": "/base/axi/pcie@120000/rp1/i2c@88000/imx708@1a", "Num": 0}}]
'''


def _fake_pkg(tmp_path, delay=0):
    pkg = tmp_path / "fakepkgs" / "picamera2"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text(FAKE_PICAMERA2.format(delay=delay))
    return dict(os.environ, PYTHONPATH=str(pkg.parent))


def test_camera_report_lists_libcamera_and_v4l2(tmp_path):
    dev = tmp_path / "dev"
    dev.mkdir()
    nodes = [0, 1, 10, 11, 12, 2]       # not cameras: regular files, so VideoCapture gets no frame
    for n in nodes:
        (dev / f"video{n}").write_bytes(b"")
    (dev / "videoX").write_bytes(b"")
    lines = hwcli.camera_report(str(dev), timeout=15, env=_fake_pkg(tmp_path))
    assert lines[0].startswith("libcamera 0: imx708 (/base/axi") and "picamera2" in lines[0]
    v4l2 = [ln for ln in lines if ln.startswith("V4L2 ")]
    order = sorted(nodes)
    assert [ln.split(":")[0] for ln in v4l2] == [f"V4L2 {dev}/video{n}" for n in order]
    probed = order[:hwcli.V4L2_PROBE]
    for n, ln in zip(order, v4l2):
        assert ("no frame" in ln) == (n in probed) and ("not probed" in ln) == (n not in probed)


def test_camera_report_none_and_timeout(tmp_path):
    empty = tmp_path / "dev"
    empty.mkdir()
    env = dict(os.environ, PYTHONPATH="")
    lines = hwcli.camera_report(str(empty), timeout=15, env=env)
    assert any(ln.startswith("V4L2: none") for ln in lines)
    slow = hwcli.camera_report(str(empty), timeout=1, env=_fake_pkg(tmp_path, delay=5))
    assert slow[-1] == "no answer within 1 s (camera busy or driver hung)" and slow[0] == "libcamera: not probed"


CARDS = """ 0 [vc4hdmi0       ]: vc4-hdmi - vc4-hdmi-0
                      vc4-hdmi-0
 1 [Device         ]: USB-Audio - USB PnP Sound Device
                      C-Media Electronics Inc. USB PnP Sound Device at usb-xhci-hcd.0-1, full speed
"""
PCM = """00-00: MAI PCM i2s-hifi-0 : MAI PCM i2s-hifi-0 : playback 1
01-00: USB Audio : USB Audio : playback 1 : capture 1
"""


def test_audio_report_from_proc_and_arecord(tmp_path):
    proc = tmp_path / "asound"
    proc.mkdir()
    (proc / "cards").write_text(CARDS)
    (proc / "pcm").write_text(PCM)
    lines = hwcli.audio_report(str(proc), arecord=str(tmp_path / "no-such-arecord"))
    cards = [ln for ln in lines if ln.startswith("sound card ")]
    import re
    assert cards == [f"sound card {ln.strip()}" for ln in CARDS.splitlines() if re.match(r"^ ?\d+ \[", ln)]
    assert len(cards) == 2
    inputs = [ln for ln in lines if ln.startswith("audio input ")]
    assert inputs == [f"audio input {ln} (/proc/asound/pcm)" for ln in PCM.splitlines() if "capture" in ln]
    assert lines[-1].startswith("arecord: not installed") and "alsa-utils" in lines[-1]
    tool = tmp_path / "arecord"
    listed = "card 1: Device [USB PnP Sound Device], device 0: USB Audio [USB Audio]"
    tool.write_text(textwrap.dedent(f"""\
        #!/bin/sh
        [ "$1" = "-l" ] || exit 3
        echo '**** List of CAPTURE Hardware Devices ****'
        echo '{listed}'
        echo '  Subdevices: 1/1'
        """))
    tool.chmod(0o755)
    lines = hwcli.audio_report(str(proc), arecord=str(tool))
    assert [ln for ln in lines if ln.startswith("audio input ")] == [f"audio input {listed} (arecord -l)"]
    assert not any("not installed" in ln for ln in lines)


def test_audio_report_says_none(tmp_path):
    lines = hwcli.audio_report(str(tmp_path / "absent"), arecord=str(tmp_path / "no-such-arecord"))
    assert lines[0].startswith("sound cards: none") and any(ln.startswith("audio inputs: none") for ln in lines)
    (tmp_path / "asound").mkdir()
    (tmp_path / "asound" / "cards").write_text("--- no soundcards ---\n")
    lines = hwcli.audio_report(str(tmp_path / "asound"), arecord=str(tmp_path / "no-such-arecord"))
    assert lines[0] == "sound cards: none" and any(ln.startswith("audio inputs: none") for ln in lines)


# -- the desktop arm's floor ------------------------------------------------------------------------------------------

@pytest.fixture
def arm():
    from labkit.hardware import load_robot
    with load_robot("desktop_arm", backend="mock") as r:
        yield r


def _tool_z(model, q):
    q = np.atleast_2d(q)
    full = np.column_stack([q, np.pi / 2 - q[:, 1] - q[:, 2]])      # passive link, [DesktopArm] eq 15
    return model.fkine(full)[:, 2, 3]


def test_move_below_the_base_plane_is_refused_and_nothing_moves(arm):
    before, q0 = len(arm.timeline), arm.q.copy()
    with pytest.raises(UnreachableError, match=r"target z = -10.0 mm is below the base plane.*z >= 0 mm"):
        arm.move_to(0.25, 0.0, -0.01)
    q = np.radians([0.0, 80.0, 95.0])                      # inside every joint limit and the passive link's
    assert _tool_z(arm.model, q)[0] < 0
    with pytest.raises(UnreachableError, match=r"below the base plane") as e:
        arm.move_joints(q)
    assert f"z = {_tool_z(arm.model, q)[0] * 1000:.1f} mm" in str(e.value)
    assert len(arm.timeline) == before and np.array_equal(arm.q, q0)
    arm.move_to(0.30, 0.0, 0.002)                          # just above the plane: allowed
    assert 0 <= arm.position[2] and np.isclose(arm.position[2], 0.002, atol=1e-3)


def test_the_floor_is_checked_along_the_path(arm):
    """Along the straight joint-space line the tool can dip below both ends; a raised floor shows it."""
    q0, q1 = np.radians([77.6, 75.1, 46.7]), np.radians([-95.1, 54.1, 89.9])
    path = q0 + np.linspace(0, 1, 201)[:, None] * (q1 - q0)
    z = _tool_z(arm.model, path)
    ends = min(z[0], z[-1])
    assert z.min() < ends - 2e-4                            # a real dip, found independently
    arm.move_joints(q0)
    arm.model.floor_z = (z.min() + ends) / 2              # the floor is the model's; raise it on this one
    before = len(arm.timeline)
    with pytest.raises(UnreachableError, match="on the way"):
        arm.move_joints(q1)
    assert len(arm.timeline) == before


def test_jog_stops_at_the_base_plane(capsys, monkeypatch):
    from labkit.cli import main
    from labkit import robots
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("LABKIT_GPIO", "mock")
    keys = "w" * 7 + "e" * 4                                # shoulder 45 -> 80, then elbow 75 -> 95 (5 deg a key)
    monkeypatch.setattr(sys, "stdin", io.StringIO(keys + " x"))
    assert main(["jog", "desktop_arm", "--step-deg", "5"]) == 0
    out = capsys.readouterr().out
    q, refused = np.radians([0.0, 45.0, 75.0]), 0          # home, from hardware/desktop_arm.toml
    model = robots.desktop_arm()
    for k in keys:
        t = q.copy()
        t["we".index(k) + 1] += np.radians(5)
        if _tool_z(model, t)[0] < 0:
            refused += 1
        else:
            q = t
    assert refused >= 1 and out.count("below the base plane") == refused
    import re
    final = np.radians([float(v) for v in re.search(r"final q = \[([^\]]*)\]", out).group(1).split(",")])
    assert np.allclose(final, q, atol=1e-3) and _tool_z(model, final)[0] >= 0
