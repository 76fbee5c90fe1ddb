"""Teaching the desktop arm by showing and telling, end to end ([DesktopArm] §2.2, §4, Fig 2).

::

    demo = demonstrate("task3", seed=1)              # synthetic video + espeak-ng speech
    rec = train_recognizer(seed=0)                   # two-stream SVM on synthetic clips
    result = teach(demo, rec, KeywordSpotter())      # sequences -> matches -> fused group
    with load_robot("desktop_arm", backend="mock") as robot:
        replay(result.group, robot)                  # the hardware runner executes it

Stages: the video :class:`~labkit.skills.recognition.Segmenter` turns the
frames into primitives with timestamps, the speech
:class:`~labkit.skills.speech.KeywordSpotter` turns the audio into keywords
with timestamps; each channel's sequence is matched to the library
(:func:`~labkit.skills.match_groups`, >50 % coverage), the two candidate lists
are fused (:func:`~labkit.skills.fuse`, eqs 5-7) into an action group, and
the group's groups in the XML action file (:mod:`labkit.skills.actionfile`)
are executed by :meth:`labkit.hardware.Robot.run_actions`.
"""

import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

from labkit.errors import InputError
from labkit.skills.actionfile import default_file, save_library
from labkit.skills.fusion import fuse
from labkit.skills.library import TASKS, check_sequence
from labkit.skills.matching import match_groups
from labkit.skills.recognition import Segmenter, TwoStreamRecognizer
from labkit.skills.tts import espeak_available, say_sequence
from labkit.skills.video import make_dataset, make_demonstration

__all__ = ["Demonstration", "demonstrate", "train_recognizer", "TeachResult", "teach", "replay", "joint_path",
           "show_replay"]


@dataclass
class Demonstration:
    """Video frames and speech of one demonstration (:func:`demonstrate`), with the truth to check against.

    Parameters
    ----------
    frames : ndarray, uint8, shape (T, H, W, 3)
        The video, BGR.
    fps : float
        Frames per second.
    audio : ndarray or None, shape (S,)
        The spoken commentary (mono samples), or None without speech.
    samplerate : int or None
        Hz.
    primitives : tuple of int
        The true primitive sequence ([DesktopArm] Table 4 numbers).
    segments : list of (float, float)
        True (start, end) seconds of each primitive in the video.
    spoken : list of SpokenKeyword
        True keyword per primitive, with its times in the audio.
    task : str or None
        The Table 5 task name, None for a free sequence.

    Examples
    --------
    >>> from labkit.cells import demonstrate
    >>> demo = demonstrate("task12", seed=0, speech=False, size=32)
    >>> demo.frames.shape, demo.primitives, demo.segments     # take (1), rinse (5), place (9)
    ((102, 32, 32, 3), (1, 5, 9), [(1.2, 3.5), (4.5, 6.4), (7.7, 9.4)])
    """

    frames: np.ndarray
    fps: float
    audio: np.ndarray | None
    samplerate: int | None
    primitives: tuple
    segments: list                       # true (start, end) s of each primitive in the video
    spoken: list = field(default_factory=list)   # true SpokenKeyword per primitive
    task: str | None = None


def demonstrate(task, seed=0, voice="en-us", rate=150, snr_db=None, size=64, speech=True):
    """A synthetic demonstration of ``task``: a [DesktopArm] Table 5 name ("task1" ...) or primitive sequence (1-10).

    Parameters
    ----------
    task : str or sequence of int
        What to demonstrate.
    seed : int
        Seeds the video and the audio noise.
    voice, rate : str, int
        espeak-ng voice and words per minute of the commentary.
    snr_db : float, optional
        Signal-to-noise ratio of added noise, dB; None adds none.
    size : int
        Frame side, pixels (32-320).
    speech : bool or None
        Speak (needs espeak-ng), video only, or (None) speak when espeak-ng is there.

    Returns
    -------
    Demonstration

    Examples
    --------
    >>> from labkit.cells import demonstrate
    >>> demonstrate("task13", speech=False)
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: no task 'task13'; Table 5 has task1, task2, ..., task12
    """
    if isinstance(task, str):
        if task not in TASKS:
            raise InputError(f"no task {task!r}; Table 5 has {', '.join(TASKS)}")
        name, seq = task, TASKS[task]
    else:
        name, seq = None, check_sequence(task, "task")
    if not seq:
        raise InputError("a demonstration needs at least one primitive")
    d = make_demonstration(seq, seed=seed, size=size)
    audio = sr = None
    spoken = []
    if speech or (speech is None and espeak_available()):
        audio, sr, spoken = say_sequence(seq, voice, rate, snr_db=snr_db, seed=seed)
    return Demonstration(d.frames, d.fps, audio, sr, tuple(seq), d.segments, spoken, name)


def train_recognizer(n_per_class=20, seed=0, size=64):
    """A :class:`~labkit.skills.recognition.TwoStreamRecognizer` fitted on synthetic clips of each primitive.

    Parameters
    ----------
    n_per_class : int
        Clips per primitive; the default 20 takes seconds, 1 a tenth of one.
    seed : int
        Seeds the clips and the recogniser.
    size : int
        Frame side of the clips, pixels (32-320); match the demonstrations'.

    Returns
    -------
    TwoStreamRecognizer

    Examples
    --------
    >>> from labkit.cells import train_recognizer
    >>> type(train_recognizer(n_per_class=1, seed=0, size=32)).__name__     # a toy: one clip per primitive
    'TwoStreamRecognizer'
    """
    X, y = make_dataset(n_per_class, seed=seed, size=size)
    return TwoStreamRecognizer(seed=seed).fit(X, y)


@dataclass
class TeachResult:
    """What :func:`teach` found: per-channel sequences, their matches, and the fused action group.

    Parameters
    ----------
    video_segments : list of Segment
        The video segmenter's primitives with start, end (s) and confidence.
    audio_hits : list
        The keyword spotter's hits (empty without speech).
    video_sequence, audio_sequence : list of int
        Each channel's primitive sequence.
    video_matches, audio_matches : list of Match
        Library groups each sequence covers by more than half (:func:`labkit.skills.match_groups`).
    fusion : FusionResult
        The fused decision ([DesktopArm] eqs 5-7): ``group``, ``rule``, ``score``.

    Examples
    --------
    >>> from labkit.cells import demonstrate, teach, train_recognizer
    >>> result = teach(demonstrate("task12", seed=0, speech=False, size=32),
    ...                train_recognizer(n_per_class=1, seed=0, size=32))
    >>> print(result.summary())
    video: [9, 5, 9] -> task12 67%
    audio: [] -> -
    fused: task12 (rule single, score 0.67)
    """

    video_segments: list
    audio_hits: list
    video_sequence: list
    audio_sequence: list
    video_matches: list
    audio_matches: list
    fusion: object

    @property
    def group(self):
        """The fused action group's name (None when neither channel recognised anything)."""
        return self.fusion.group

    def summary(self):
        """Each channel's sequence and matches, and the fused group, rule and score (the class's example)."""
        vm = ", ".join(f"{m.group} {m.coverage:.0%}" for m in self.video_matches) or "-"
        am = ", ".join(f"{m.group} {m.coverage:.0%}" for m in self.audio_matches) or "-"
        return (f"video: {self.video_sequence} -> {vm}\naudio: {self.audio_sequence} -> {am}\n"
                f"fused: {self.fusion.group} (rule {self.fusion.rule}, score {self.fusion.score:.2f})")


def teach(demo, recognizer, spotter=None, library=None):
    """Recognise a :class:`Demonstration` on both channels and fuse them into an action group.

    Parameters
    ----------
    demo : Demonstration
        The frames (and audio) to recognise.
    recognizer : TwoStreamRecognizer
        Fitted video recogniser (:func:`train_recognizer`).
    spotter : KeywordSpotter, optional
        Speech keyword spotter (extra ``speech``); None, or a demonstration without audio: video alone.
    library : dict of str to tuple of int, optional
        Action groups to match; default [DesktopArm] Table 5 (``labkit.skills.TASKS``).

    Returns
    -------
    TeachResult

    Examples
    --------
    >>> from labkit.cells import demonstrate, teach, train_recognizer
    >>> demo = demonstrate("task12", seed=0, speech=False, size=32)
    >>> result = teach(demo, train_recognizer(n_per_class=1, seed=0, size=32))   # video only
    >>> result.video_sequence, demo.primitives           # the toy recogniser errs on primitive 1 ...
    ([9, 5, 9], (1, 5, 9))
    >>> result.group                                     # ... and the match (> 50 % coverage) still finds it
    'task12'
    """
    library = TASKS if library is None else library
    segs = Segmenter(recognizer, fps=demo.fps).segment(demo.frames)
    hits = spotter.recognise(demo.audio, demo.samplerate) if spotter is not None and demo.audio is not None else []
    vs, as_ = [s.primitive for s in segs], [h.primitive for h in hits]
    vm, am = match_groups(vs, library), match_groups(as_, library)
    f = fuse(vm, am, library, video_seq=vs, audio_seq=as_)
    return TeachResult(segs, hits, vs, as_, vm, am, f)


def _action_file(library, path):
    if library is None:
        return default_file()
    if path is None:
        fd, path = tempfile.mkstemp(suffix=".xml", prefix="labkit_skills_")
        os.close(fd)
    return save_library(library, path)


def replay(group, robot, library=None, path=None, dry_run=None):
    """Execute action group ``group`` on ``robot`` with the hardware runner (``Robot.run_actions``); returns its name.

    Parameters
    ----------
    group : str or None
        e.g. ``TeachResult.group`` ("task12") or a primitive ("P05"); None raises (nothing was found).
    robot : labkit.hardware.Robot
        The desktop arm (real or on mock pins).
    library : SkillLibrary, optional
        Groups to run, written to ``path`` first; default the shipped file
        (:func:`~labkit.skills.actionfile.default_file`).
    path : str or path-like, optional
        Where to write ``library`` (kept); default a temporary file, removed after.
    dry_run : bool, optional
        Print each move's plan instead of moving.

    Returns
    -------
    str

    Examples
    --------
    >>> from labkit.cells import replay
    >>> from labkit.hardware import load_robot
    >>> with load_robot("desktop_arm", backend="mock") as arm:
    ...     print(replay("P05", arm), arm.degrees())        # primitive 5 (rinse) ends where it started
    P05 [0.0, 44.998, 74.999]
    """
    if group is None:
        raise InputError("nothing to replay: the teaching found no action group")
    f = _action_file(library, path)
    try:
        return robot.run_actions(f, group, dry_run=dry_run)
    finally:
        if library is not None and path is None:
            os.unlink(f)


def joint_path(group, robot, library=None, frames_per_move=8):
    """Model joints (N, 4) rad, passive joint 4 too, while ``group`` runs from the current pose (the runner's plan).

    Moves are interpolated linearly in joint space, ``frames_per_move`` samples each; the robot does
    not move. ``library`` as in :func:`replay`.

    Parameters
    ----------
    group : str
        The action group.
    robot : labkit.hardware.Robot
        The desktop arm.
    library : SkillLibrary, optional
        Groups to plan from.
    frames_per_move : int
        Samples per move.

    Returns
    -------
    ndarray, shape (N, 4)

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.cells import joint_path
    >>> from labkit.hardware import load_robot
    >>> with load_robot("desktop_arm", backend="mock") as arm:
    ...     Q = joint_path("P05", arm)                      # 6 moves x 8 frames + the start
    >>> Q.shape, round(float(np.degrees(Q[:, 0].min())), 1)     # the base swings to -20 deg
    ((49, 4), -20.0)
    """
    f = _action_file(library, None)
    try:
        _, items = robot.plan_actions(f, group)
    finally:
        if library is not None:
            os.unlink(f)
    pos = np.array([s.position_steps for s in robot.joints], float)
    qs = [robot.full_q(robot.q)]
    for it in items:
        if it[0] != "steps":
            continue
        new = pos + np.asarray(it[1], float)
        for k in range(1, frames_per_move + 1):
            p = pos + (new - pos) * k / frames_per_move
            q = [s.steps_to_angle(v) for s, v in zip(robot.joints, p)]
            qs.append(robot.full_q(q))
        pos = new
    return np.array(qs)


def show_replay(group, robot, viewer=None, library=None, dt=0.05):
    """Animate :func:`joint_path` in a :class:`labkit.viz.Viewer` (default a new one; extra ``viz``); returns it.

    Parameters
    ----------
    group : str
        The action group.
    robot : labkit.hardware.Robot
        The desktop arm; it does not move.
    viewer : labkit.viz.Viewer, optional
        Where to animate.
    library : SkillLibrary, optional
        Groups to plan from.
    dt : float
        Seconds per animation frame.

    Returns
    -------
    labkit.viz.Viewer

    Examples
    --------
    >>> from labkit.cells import show_replay
    >>> from labkit.hardware import load_robot
    >>> from labkit.viz import Viewer
    >>> with load_robot("desktop_arm", backend="mock") as arm:
    ...     show_replay("P05", arm, viewer=Viewer(live=False))     # static: no server; .save_html() to keep it
    <labkit Viewer (static), ... objects>
    """
    from labkit.viz import Viewer   # lazy: a 3-D view is optional; the Pi's run never loads labkit.viz
    viewer = Viewer() if viewer is None else viewer
    return viewer.animate(robot.model, joint_path(group, robot, library), dt=dt, trace=True)
