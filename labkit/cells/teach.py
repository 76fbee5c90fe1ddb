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
from labkit.skills.fusion import fuse
from labkit.skills.library import TASKS, check_sequence
from labkit.skills.matching import match_groups

__all__ = ["desktop_arm_config", "mock_desktop_arm", "Demonstration", "demonstrate", "train_recognizer", "TeachResult",
           "teach", "replay", "joint_path", "pulse_path", "show_replay"]


def desktop_arm_config():
    """Path of the desktop arm's TOML config: the one labkit ships,
    :func:`labkit.hardware.configs.robot_config` ``("desktop_arm")`` (``hardware/desktop_arm.toml`` of a
    source checkout, ``labkit/hardware/data/`` of an installed wheel), from any working folder.

    Its ``action_file`` is the runner's demo file; :func:`replay` always passes the skills library's
    file (:func:`~labkit.skills.actionfile.default_file`) explicitly."""
    from labkit.hardware.configs import robot_config
    return str(robot_config("desktop_arm"))


def mock_desktop_arm():
    """The desktop arm on mock pins: ``labkit.hardware.load_robot("desktop_arm", backend="mock")``."""
    from labkit.hardware import load_robot
    return load_robot("desktop_arm", backend="mock")


@dataclass
class Demonstration:
    """Video frames and speech of one demonstration, with the truth."""

    frames: np.ndarray
    fps: float
    audio: np.ndarray | None
    samplerate: int | None
    primitives: tuple
    segments: list                       # true (start, end) s of each primitive in the video
    spoken: list = field(default_factory=list)   # true SpokenKeyword per primitive
    task: str | None = None


def demonstrate(task, seed=0, voice="en-us", rate=150, snr_db=None, size=64, speech=True):
    """A synthetic demonstration of ``task`` (a Table 5 name or a primitive sequence).

    ``speech=False`` (or espeak-ng missing when ``speech=None``) leaves the audio out.
    """
    from labkit.skills.tts import espeak_available, say_sequence
    from labkit.skills.video import make_demonstration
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
    """A :class:`~labkit.skills.recognition.TwoStreamRecognizer` fitted on seeded synthetic clips."""
    from labkit.skills.recognition import TwoStreamRecognizer
    from labkit.skills.video import make_dataset
    X, y = make_dataset(n_per_class, seed=seed, size=size)
    return TwoStreamRecognizer(seed=seed).fit(X, y)


@dataclass
class TeachResult:
    """Everything the teaching found: per-channel sequences, matches, and the fused action group."""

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
        """A few lines for a notebook or a log."""
        vm = ", ".join(f"{m.group} {m.coverage:.0%}" for m in self.video_matches) or "-"
        am = ", ".join(f"{m.group} {m.coverage:.0%}" for m in self.audio_matches) or "-"
        return (f"video: {self.video_sequence} -> {vm}\naudio: {self.audio_sequence} -> {am}\n"
                f"fused: {self.fusion.group} (rule {self.fusion.rule}, score {self.fusion.score:.2f})")


def teach(demo, recognizer, spotter=None, library=None):
    """Recognise a :class:`Demonstration` on both channels and fuse them into an action group.

    ``spotter`` None (or a demonstration without audio) uses the video alone.
    """
    from labkit.skills.recognition import Segmenter
    library = TASKS if library is None else library
    segs = Segmenter(recognizer, fps=demo.fps).segment(demo.frames)
    hits = spotter.recognise(demo.audio, demo.samplerate) if spotter is not None and demo.audio is not None else []
    vs, as_ = [s.primitive for s in segs], [h.primitive for h in hits]
    vm, am = match_groups(vs, library), match_groups(as_, library)
    f = fuse(vm, am, library, video_seq=vs, audio_seq=as_)
    return TeachResult(segs, hits, vs, as_, vm, am, f)


def _action_file(library, path):
    from labkit.skills.actionfile import default_file, save_library
    if library is None:
        return default_file()
    if path is None:
        fd, path = tempfile.mkstemp(suffix=".xml", prefix="labkit_skills_")
        os.close(fd)
    return save_library(library, path)


def replay(group, robot, library=None, path=None, dry_run=None):
    """Execute action group ``group`` on ``robot`` with the hardware runner (``Robot.run_actions``).

    ``library`` (a :class:`~labkit.skills.actionfile.SkillLibrary`) is written
    to ``path`` (a temporary file by default) first; None runs the shipped
    default action file. Returns the group's name.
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
    """Joint configurations (N, 4) of the arm model while ``group`` runs (for the visualiser).

    Uses the runner's own plan (``Robot.plan_actions``) from the robot's
    current position; moves are interpolated linearly in joint space.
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
    """Animate ``group`` on the arm model in a :class:`labkit.viz.Viewer` (extra ``viz``); returns it."""
    from labkit.viz import Viewer
    viewer = Viewer() if viewer is None else viewer
    return viewer.animate(robot.model, joint_path(group, robot, library), dt=dt, trace=True)


def pulse_path(robot, dt=0.1, since=0):
    """What the arm did, decoded from the mock pins: ``(t, q)`` for :meth:`labkit.viz.Viewer.animate`.

    Every STEP pulse a driver received since timeline mark ``since``
    (:meth:`~labkit.hardware.timeline.Timeline.mark`), its DIR level latched at the rising edge
    (:meth:`~labkit.hardware.timeline.Timeline.step_dir_sequence`; coil phases for a ULN2003), is
    counted per joint. The counts are sampled every ``dt`` seconds of the robot's clock and turned
    into joint angles; the desktop arm's passive joint 4 keeps the gripper level ([DesktopArm]
    eq 15, :meth:`~labkit.hardware.Robot.full_q`). The last sample is where the robot is now.

    Returns
    -------
    t : ndarray, shape (N,)
        Sample times, seconds from the first pin event after ``since``.
    q : ndarray, shape (N, n)
        Joint configurations of ``robot.model`` (radians), one per sample.
    """
    tl = robot.timeline
    if tl is None:
        raise InputError("pulse_path decodes the pin timeline of the mock pins; this robot runs on real pins")
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"dt must be a positive sample time in seconds; got {dt!r}")
    part = tl.since(int(since))
    if len(part) == 0:
        return np.zeros(1), robot.full_q()[None, :]
    t0, t1 = part.t[0], part.t[-1]
    ts = t0 + dt * np.arange(int(np.floor((t1 - t0) / dt)) + 2)
    ts[-1] = max(ts[-1], t1)
    cols = []
    for j, st in zip(robot.config["joints"], robot.joints):
        if j["driver"] == "a4988":
            tp, sg = part.step_dir_sequence(j["step_pin"], j["dir_pin"], invert=j["invert"])
        else:
            tp, sg = part.coil_steps(j["pins"], j["mode"])
            sg = -sg if j["invert"] else sg
        k = np.searchsorted(tp, ts, side="left")            # pulses before each sample time ...
        k[-1] = len(tp)                                      # ... and all of them at the end
        done = np.concatenate([[0], np.cumsum(sg)])[k]
        start = st.position_steps - int(sg.sum())          # the count now, less what these pulses did
        cols.append(st.steps_to_angle(start + done))
    q = np.column_stack(cols)
    return ts - t0, np.array([robot.full_q(row) for row in q])
