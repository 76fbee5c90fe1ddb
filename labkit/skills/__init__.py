"""Skill acquisition: action primitives and groups, matching, audio-visual fusion (seed 000 §4)."""

from labkit.skills.fusion import FusionResult, fuse
from labkit.skills.library import PRIMITIVES, TASKS, Primitive, check_sequence, primitive
from labkit.skills.matching import Match, coverage, lcs_length, match_groups

__all__ = ["FusionResult", "fuse", "PRIMITIVES", "TASKS", "Primitive", "check_sequence", "primitive",
           "Match", "coverage", "lcs_length", "match_groups"]
