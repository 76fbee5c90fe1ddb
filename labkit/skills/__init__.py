"""Skill acquisition ([DesktopArm] §4): action primitives and groups, the XML action library,
speech keywords, two-stream motion recognition, matching, audio-visual fusion.

Teaching the arm end to end (demonstrate, recognise, fuse, replay on the robot) is a course
scenario: :mod:`labkit.cells.teaching`.

Heavy dependencies load on first use: pocketsphinx (speech, extra ``speech``),
scikit-learn (the SVMs), OpenCV (video) and espeak-ng (synthetic speech).
"""

from labkit.skills.actionfile import (PrimitiveMotion, SkillLibrary, default_file, default_library, load_library,
                                      make_default_library, primitive_group_name, save_library)
from labkit.skills.commands import command_hits, command_sequence, load_free_sentences
from labkit.skills.experiment import Table8Result, score_trial, simulate_channel, simulate_table8
from labkit.skills.fusion import FusionResult, fuse
from labkit.skills.keywords import SPOKEN_PHRASES, KeywordHit, all_phrases, extract_keywords, keyword_sequence
from labkit.skills.library import PRIMITIVES, TASKS, Primitive, check_sequence, primitive
from labkit.skills.matching import Match, coverage, lcs_length, match_groups
from labkit.skills.recognition import Segment, Segmenter, StreamSVM, TwoStreamRecognizer, clip_features
from labkit.skills.speech import KeywordSpotter, read_wav, to_model_rate
from labkit.skills.tts import espeak_available, say_sequence, synthesise
from labkit.skills.video import make_clip, make_dataset, make_demonstration

__all__ = ["FusionResult", "fuse", "PRIMITIVES", "TASKS", "Primitive", "check_sequence", "primitive",
           "Match", "coverage", "lcs_length", "match_groups",
           "PrimitiveMotion", "SkillLibrary", "default_file", "default_library", "load_library",
           "make_default_library", "primitive_group_name", "save_library",
           "Table8Result", "score_trial", "simulate_channel", "simulate_table8",
           "command_hits", "command_sequence", "load_free_sentences",
           "SPOKEN_PHRASES", "KeywordHit", "all_phrases", "extract_keywords", "keyword_sequence",
           "Segment", "Segmenter", "StreamSVM", "TwoStreamRecognizer", "clip_features",
           "KeywordSpotter", "read_wav", "to_model_rate",
           "espeak_available", "say_sequence", "synthesise",
           "make_clip", "make_dataset", "make_demonstration"]
