"""The robot configs, action XML and URDFs ship as package data; labkit.hardware finds them by name."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from labkit.errors import ConfigError
from labkit.hardware import (
    data_path,
    hardware_dir,
    load_robot,
    robot_config,
    robot_names,
)
from labkit.hardware.cli import resolve_robot

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ["desktop_arm.toml", "parallel_scara.toml", "desktop_arm/actions.xml",
           "urdf/desktop_arm.urdf", "urdf/parallel_scara.urdf",
           # the printed parts' OpenSCAD sources and their generated parameters (labkit cad ROBOT)
           "parallel_scara/cad/scara.scad", "parallel_scara/cad/params.scad",
           "desktop_arm/cad/arm.scad", "desktop_arm/cad/params.scad"]


# -- source checkout -----------------------------------------------------------------------------------

def test_source_checkout_uses_the_repository_hardware_folder():
    assert hardware_dir() == ROOT / "hardware"  # no labkit/hardware/data in a checkout: one source
    assert not (ROOT / "labkit" / "hardware" / "data").exists()
    assert robot_names() == ["desktop_arm", "parallel_scara"]
    for rel in SHIPPED:
        assert data_path(*rel.split("/")).is_file(), rel


def test_load_robot_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with load_robot("desktop_arm", backend="mock") as arm:
        assert arm.config["path"] == str(ROOT / "hardware" / "desktop_arm.toml")
        assert arm.config["action_file"] == str(ROOT / "hardware" / "desktop_arm" / "actions.xml")
        assert "ACT_G0" in dict([arm.plan_actions(group="ACT_G0")])
    with load_robot("parallel_scara", backend="mock") as sc:
        assert sc.config["model"] == "parallel_scara"


def test_load_robot_by_path_still_works(tmp_path, monkeypatch):
    text = (ROOT / "hardware" / "parallel_scara.toml").read_text()
    mine = tmp_path / "my_scara.toml"
    mine.write_text(text.replace('name = "', 'name = "my ', 1))
    monkeypatch.chdir(tmp_path)
    for p in (mine, str(mine), "my_scara.toml", "./my_scara.toml"):
        with load_robot(p, backend="mock") as r:
            assert r.config["path"] == str(mine)
    with load_robot(ROOT / "hardware" / "desktop_arm.toml", backend="mock") as r:
        assert r.config["model"] == "desktop_arm"


def test_unknown_name_lists_the_available_names(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as e:
        load_robot("nosuchbot", backend="mock")
    assert "nosuchbot" in str(e.value) and "['desktop_arm', 'parallel_scara']" in str(e.value)
    with pytest.raises(ConfigError, match="available: \\['desktop_arm', 'parallel_scara'\\]"):
        robot_config("desktop-arm")
    with pytest.raises(ConfigError, match="not found"):
        load_robot("nosuch.toml", backend="mock")  # a path stays a path
    with pytest.raises(ConfigError, match="ships no"):
        data_path("urdf", "nosuch.urdf")


def test_jog_resolves_names_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_robot("desktop_arm") == ROOT / "hardware" / "desktop_arm.toml"
    with pytest.raises(ConfigError, match="available: \\['desktop_arm', 'parallel_scara'\\]"):
        resolve_robot("nosuchbot")


# -- installed wheel -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def site(tmp_path_factory):
    pytest.importorskip("hatchling")
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                    "-w", str(out), str(ROOT)], check=True, capture_output=True)
    (whl,) = [f for f in os.listdir(out) if f.endswith(".whl")]
    whl = out / whl
    with zipfile.ZipFile(whl) as zf:
        names = set(zf.namelist())
        for rel in SHIPPED:
            assert f"labkit/hardware/data/{rel}" in names, rel
            assert zf.read(f"labkit/hardware/data/{rel}") == (ROOT / "hardware" / rel).read_bytes(), rel
        assert "labkit/hardware/configs.py" in names
    target = tmp_path_factory.mktemp("site")
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(whl)],
                   check=True, capture_output=True)
    return target


def _run(site, args, cwd, timeout=300, stdin=""):
    env = dict(os.environ, PYTHONPATH=str(site), LABKIT_GPIO="mock")
    return subprocess.run([sys.executable, *args], cwd=str(cwd), env=env, capture_output=True, text=True,
                          input=stdin, timeout=timeout, check=False)


def test_wheel_finds_configs_by_name(site, tmp_path):
    code = ("import labkit, labkit.hardware as hw\n"
            f"assert labkit.__file__.startswith({str(site)!r}), labkit.__file__\n"
            "from labkit.hardware import load_robot\n"
            "r = load_robot('desktop_arm', backend='mock')\n"
            "print(r.config['path']); print(r.config['action_file'])\n"
            "name, items = r.plan_actions(group='ACT_G0'); assert items, name\n"
            "r.close()\n"
            "load_robot('parallel_scara', backend='mock').close()\n"
            "print(hw.robot_names()); print(hw.data_path('urdf', 'desktop_arm.urdf'))\n"
            "try:\n"
            "    load_robot('nosuchbot')\n"
            "except Exception as exc:\n"
            "    print('ERR', exc)\n")
    r = _run(site, ["-c", code], tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    data = site / "labkit" / "hardware" / "data"
    assert lines[0] == str(data / "desktop_arm.toml")
    assert lines[1] == str(data / "desktop_arm" / "actions.xml")
    assert lines[2] == "['desktop_arm', 'parallel_scara']"
    assert lines[3] == str(data / "urdf" / "desktop_arm.urdf")
    assert lines[4].startswith("ERR no robot config 'nosuchbot'; available: ['desktop_arm', 'parallel_scara']")


def test_wheel_reads_the_free_sentence_sets_and_the_background_words(site, tmp_path):
    code = ("import labkit.skills as s\n"
            "from labkit.skills.langmodel import background_words\n"
            f"assert s.__file__.startswith({str(site)!r}), s.__file__\n"
            "print(len(s.load_free_sentences()), len(s.load_free_sentences(held_out=True)), len(background_words()))\n")
    r = _run(site, ["-c", code], tmp_path)
    assert r.returncode == 0, r.stderr
    tuning, held, background = map(int, r.stdout.split())
    assert tuning >= 40 and held >= 40 and background == 2000


def test_wheel_jog_and_doctor(site, tmp_path):
    r = _run(site, ["-m", "labkit", "jog", "desktop_arm"], tmp_path, stdin="qqp\nx\n")
    assert r.returncode == 0, r.stderr
    assert "jogging" in r.stdout and "final q" in r.stdout
    r = _run(site, ["-m", "labkit", "doctor", "--no-camera"], tmp_path)
    assert "desktop_arm.toml: ok" in r.stdout and "parallel_scara.toml: ok" in r.stdout, r.stdout + r.stderr


def test_wheel_demo(site, tmp_path):
    r = _run(site, ["-m", "labkit", "demo", "--out", "views"], tmp_path, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "== 2." in r.stdout and (tmp_path / "views" / "sorting.html").is_file()


# tutorial 04 (and every other notebook) from a fresh venv: tests/test_student_path.py


def test_wheel_draws_wiring_and_prints_parts_from_any_folder(site, tmp_path):
    """A maker with only the wheel: the wiring drawing and the SCARA's printable parts come from the
    shipped configs and OpenSCAD sources."""
    import shutil
    missing = [t for t in ("dot", "openscad") if shutil.which(t) is None]
    if missing:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(f"CI=true but {missing} not installed: run tools/system-deps.sh")
        pytest.skip(f"{missing} not installed (tools/system-deps.sh installs them)")
    pytest.importorskip("graphviz")
    r = _run(site, ["-m", "labkit", "wiring", "parallel_scara", "--out", "scara.svg", "--no-png"], tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    svg = (tmp_path / "scara.svg").read_text()
    assert "GPIO12" in svg and str(site) in r.stdout  # drawn from the wheel's own config
    r = _run(site, ["-m", "labkit.maker.cad", "--out", "parts", "--parts", "distal_arm"], tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    stl = tmp_path / "parts" / "distal_arm.stl"
    assert stl.is_file() and stl.stat().st_size > 1000
    assert not (ROOT / "hardware" / "parallel_scara" / "cad" / "distal_arm.stl").exists()
    # the desktop arm's parts and the SCARA's locator through the one `labkit cad` command
    r = _run(site, ["-m", "labkit", "cad", "desktop_arm", "--out", "arm", "--parts", "rod_upper", "pivot_spacer"],
             tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert all((tmp_path / "arm" / f"{n}.stl").stat().st_size > 1000 for n in ("rod_upper", "pivot_spacer"))
    r = _run(site, ["-m", "labkit", "cad", "parallel_scara", "--list"], tmp_path)
    assert r.returncode == 0 and "board_locator" in r.stdout and "homing_jig" in r.stdout, r.stdout + r.stderr
