"""Seed 000 §2.2/§4.2: the XML action library (round trip, refusal of XML attacks, the hardware
runner executes it) and regular-expression keyword extraction on text."""

import pytest

from labkit.errors import ConfigError, InputError
from labkit.skills import (PRIMITIVES, TASKS, default_file, default_library, extract_keywords, keyword_sequence,
                           load_library, make_default_library, save_library)
from labkit.skills.keywords import SPOKEN_PHRASES, phrase_pattern


def test_shipped_file_is_the_default_library_and_round_trips(tmp_path):
    lib = default_library()
    assert lib == make_default_library()  # the data file is what the code builds
    assert sorted(lib.primitives) == list(range(1, 11)) and lib.tasks == dict(TASKS)
    p = save_library(lib, tmp_path / "a.xml")
    again = load_library(p)
    assert again == lib
    save_library(again, tmp_path / "b.xml")
    assert (tmp_path / "a.xml").read_bytes() == (tmp_path / "b.xml").read_bytes()
    # keywords are read from the action file (seed 000 §4.2)
    assert all(SPOKEN_PHRASES[n][0] in lib.primitives[n].keywords for n in PRIMITIVES)


def test_every_primitive_returns_home():
    for n, p in default_library().primitives.items():
        assert all(v == 0 for v in p.net_steps().values()), n


def test_edited_task_that_no_longer_matches_its_primitives_is_refused(tmp_path):
    text = open(default_file(), encoding="utf-8").read()
    bad = text.replace('<group name="task1" primitives="1 4 2 9"', '<group name="task1" primitives="1 4 9"')
    (tmp_path / "bad.xml").write_text(bad)
    with pytest.raises(ConfigError, match="task1.*not the items"):
        load_library(tmp_path / "bad.xml")
    (tmp_path / "bad2.xml").write_text(text.replace('primitive="3"', 'primitive="13"'))
    with pytest.raises(ConfigError, match="primitive 13"):
        load_library(tmp_path / "bad2.xml")


BOMB = """<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>
<actions robot="desktop_arm" version="1"><group name="P01" primitive="1" title="&lol3;"/></actions>
"""
XXE = """<?xml version="1.0"?>
<!DOCTYPE a [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<actions robot="desktop_arm" version="1"><group name="P01" primitive="1" title="&xxe;"/></actions>
"""


@pytest.mark.parametrize("doc", [BOMB, XXE], ids=["entity-bomb", "external-entity"])
def test_xml_attacks_are_refused(tmp_path, doc):
    f = tmp_path / "evil.xml"
    f.write_text(doc)
    with pytest.raises(ConfigError, match="refused"):
        load_library(f)


def test_malformed_and_empty_files(tmp_path):
    (tmp_path / "m.xml").write_text("<actions><group name='x'>")
    with pytest.raises(ConfigError, match="well-formed"):
        load_library(tmp_path / "m.xml")
    (tmp_path / "e.xml").write_text("<actions><group name='t' primitives='1'/></actions>")
    with pytest.raises(ConfigError):
        load_library(tmp_path / "e.xml")
    with pytest.raises(ConfigError, match="not found"):
        load_library(tmp_path / "missing.xml")


def test_the_hardware_runner_executes_a_task_and_comes_home():
    hw = pytest.importorskip("labkit.hardware")
    import pathlib
    cfg = pathlib.Path(__file__).resolve().parents[1] / "hardware" / "desktop_arm.toml"
    with hw.load_robot(cfg, backend="mock") as robot:
        q0 = robot.q.copy()
        assert robot.run_actions(default_file(), "task12") == "task12"
        assert abs(robot.q - q0).max() < 1e-9
        assert len(robot.timeline) > 1000  # step pulses were recorded


def test_keywords_on_text():
    text = "Now I take the test-tube; then I titrate the liquid. Shake it side to side, and place the test tubes."
    assert keyword_sequence(text) == [1, 4, 2, 9]
    hits = extract_keywords(text)
    assert [text[slice(*h.span)] for h in hits][0] == "take the test-tube"
    # the longest phrase wins: "place the test tube" is primitive 9, not a shorter keyword inside it
    assert keyword_sequence("place the test tube") == [9]
    assert keyword_sequence("Pick up a test tube and put the solid in the tube") == [1, 8]
    assert keyword_sequence("STIRRING... then rinse") == [3, 5]
    assert keyword_sequence("") == [] and keyword_sequence("nothing to see here") == []
    assert keyword_sequence(None) == []
    # words must match whole: "stirrup" is not "stir"
    assert keyword_sequence("a stirrup") == []
    with pytest.raises(InputError):
        extract_keywords(42)
    with pytest.raises(InputError):
        phrase_pattern("   ")


def test_custom_phrases():
    assert keyword_sequence("please agitate", phrases={2: ("agitate",)}) == [2]
    with pytest.raises(InputError, match="primitive"):
        keyword_sequence("x", phrases={11: ("x",)})


def test_the_skills_use_the_one_shipped_arm_config(tmp_path, monkeypatch):
    """No copy of hardware/desktop_arm.toml in labkit/skills: lab 12's mock arm is load_robot("desktop_arm")."""
    from importlib import resources

    from labkit.cells import replay
    from labkit.hardware import load_robot
    from labkit.hardware.configs import robot_config
    copy = resources.files("labkit.skills").joinpath("data", "desktop_arm.toml")
    assert not copy.is_file(), f"{copy} is back: the desktop arm has one config, {robot_config('desktop_arm')}"
    monkeypatch.chdir(tmp_path)  # from any folder (a grading folder, a wheel install)
    with load_robot("desktop_arm", backend="mock") as robot:
        assert robot.config["path"] == str(robot_config("desktop_arm")), robot.config["path"]
        n0 = len(robot.timeline)
        assert replay("task12", robot) == "task12" and len(robot.timeline) > n0, "replay did not run task12"
