"""Seed 000 §4: primitives and groups, coverage matching, audio-visual fusion (eqs 5-7)."""

import itertools

import numpy as np
import pytest

from labkit.errors import InputError
from labkit.skills import PRIMITIVES, TASKS, Match, coverage, fuse, lcs_length, match_groups


def _lcs_brute(a, b):
    best = 0
    for k in range(len(a), 0, -1):
        subs = set(itertools.combinations(a, k))
        if any(s in subs for s in itertools.combinations(b, k)):
            return k
    return best


def test_tables_4_and_5():
    assert sorted(PRIMITIVES) == list(range(1, 11))
    assert len(TASKS) == 12
    # Table 6's "Reality" row: primitives per task
    assert [len(TASKS[f"task{i}"]) for i in range(1, 13)] == [4, 5, 5, 6, 8, 8, 8, 8, 5, 8, 9, 3]


def test_lcs_against_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(200):
        a = tuple(rng.integers(1, 5, rng.integers(0, 8)))
        b = tuple(rng.integers(1, 5, rng.integers(0, 8)))
        assert lcs_length(a, b) == _lcs_brute(a, b)


def test_coverage_properties():
    for name, seq in TASKS.items():
        assert coverage(seq, seq) == 1.0
    # one missed primitive out of five: 80 % (Table 7, task 2 style)
    assert coverage((1, 7, 8, 9), TASKS["task2"]) == pytest.approx(0.8)
    # a short group inside a long recognition is not a perfect match
    assert coverage(TASKS["task5"], TASKS["task12"]) == pytest.approx(3 / 8)
    # order matters
    assert coverage((9, 2, 4, 1), TASKS["task1"]) == pytest.approx(1 / 4)


def test_match_groups_keeps_best_and_those_above_half():
    rec = (1, 4, 3, 5, 10)  # task 4 with its last primitive missed
    m = match_groups(rec)
    assert m[0].group == "task4" and m[0].coverage == pytest.approx(5 / 6)
    assert all(x.coverage > 0.5 for x in m[1:])
    expect = {g for g, s in TASKS.items() if coverage(rec, s) > 0.5}
    assert {x.group for x in m} == expect | {"task4"}
    assert match_groups([]) == []
    with pytest.raises(InputError, match="primitive number"):
        match_groups([1, 11])


def test_fusion_agreement_shortcut():
    r = fuse([Match("task3", 0.8), Match("task4", 0.6)], [Match("task3", 0.7)])
    assert r.group == "task3" and r.rule == "agree"


def test_fusion_eq5_on_table2_distribution():
    # Table 2's coverages; the channels' top groups differ but each appears lower in the other list
    video = [Match(g, c) for g, c in zip(["task5", "task7", "task10", "task11", "task6"], [0.8, 0.75, 0.7, 0.6, 0.5])]
    audio = [Match(g, c) for g, c in zip(["task7", "task5", "task10", "task11", "task6"], [0.8, 0.7, 0.7, 0.6, 0.6])]
    r = fuse(video, audio)
    assert r.rule == "eq5"
    # AG0 x VG1 = 0.8 * 0.75 = 0.60 beats VG0 x AG1 = 0.8 * 0.7 = 0.56
    assert r.group == "task7" and r.score == pytest.approx(0.60)
    assert r.candidates["task5"] == pytest.approx(0.56)


def test_fusion_eq6_7_similarity_search():
    # no group appears in both lists: pick the pair with the best coverage x coverage x Fit
    video = [Match("task10", 0.75), Match("task9", 0.55)]
    audio = [Match("task7", 0.7), Match("task12", 0.6)]
    r = fuse(video, audio)
    assert r.rule == "eq6-7"
    fq = {(a.group, v.group): a.coverage * v.coverage * coverage(TASKS[a.group], TASKS[v.group])
          for a in audio for v in video}
    (ga, gv), best = max(fq.items(), key=lambda kv: kv[1])
    assert r.score == pytest.approx(best)
    assert (ga, gv) == ("task7", "task10")           # the two nearly identical tasks
    assert r.group == "task10"                        # higher coverage in its own channel (0.75 > 0.7)


def test_fusion_single_channel_and_empty():
    assert fuse([], []).group is None
    r = fuse([], [Match("task1", 0.9)])
    assert r.group == "task1" and r.rule == "single"
    with pytest.raises(InputError, match="Match"):
        fuse([("task1", 0.9)], [])
