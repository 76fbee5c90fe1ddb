"""Write the lab 12 notebooks (notebooks/12_skill_acquisition.ipynb, solutions/lab12_skills.ipynb).

    python tools/make_skills_labs.py [--check]   (--check: exit 1 if the committed notebooks differ)

Uses the cell builder of tools/make_labs.py (same nbgrader v3 metadata and id scheme).
"""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("make_labs", ROOT / "tools" / "make_labs.py")
_ml = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ml)
Builder, RAISES_HELPER, _dumps, join = _ml.Builder, _ml.RAISES_HELPER, _ml._dumps, _ml.join

SEED = "`000_5b62f0e223a446df.txt`"


def tutorial_12():
    b = Builder("t12", graded=False)
    b.md(rf'''
    # 12 — Teaching by showing and telling

    **What you will learn**

    - how seed 000 ({SEED}, §4) teaches its desktop arm a chemistry task without programming: the
      demonstrator performs the steps and says them; the arm *sees* (motion recognition, §4.1) and
      *hears* (speech keywords, §4.2), fuses the two (§4.3, eqs 5–7) and replays the matching action
      group from its XML action file (§2.2, §5);
    - the action primitives (Table 4) and action groups (Table 5) and the XML file the robot runs;
    - offline keyword spotting with pocketsphinx and regular expressions, on synthetic espeak-ng speech;
    - two-stream motion recognition: an appearance stream and an optical-flow stream (Farnebäck, the
      polynomial-expansion flow of eqs 1–3), each an SVM, the two normalised scores fused (Figs 5, 8);
    - coverage matching and the fusion rule, and the shape of Table 8 (fusion beats each channel).

    **The robot.** The desktop 3-DOF stepper arm of seed 000 on the mock pins (no hardware needed).
    The graded lab is `solutions/lab12_skills.ipynb`.
    ''')
    b.code(r'''
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from labkit import skills
    from labkit.skills import PRIMITIVES, TASKS

    np.set_printoptions(precision=3, suppress=True)
    for n, p in PRIMITIVES.items():
        print(f"{n:2d}  {p.name:22s} {p.description}")
    ''')
    b.md(r'''
    ## 1. Primitives, groups and the XML action file

    A task (Table 5) is a sequence of primitives (Table 4). Each primitive has a robot motion: per
    motor (x = base, y = shoulder, z = elbow) a direction and a number of A4988 microsteps, plus
    gripper and wait items — what the paper's teach GUI stores in its XML file. labkit ships the
    library as one file in the hardware runner's format: one `<group>` per primitive and one per task
    (the task's primitives' items in order), parsed with defusedxml so XML bombs and external entities
    are refused.
    ''')
    b.code(r'''
    lib = skills.default_library()
    print(open(skills.default_file()).read()[:900], "...")
    print("task 3 =", TASKS["task3"], "->", len(lib.group_items("task3")), "runner items")
    ''')
    b.md(r'''
    ## 2. Hearing: speech to keywords (§4.2)

    The paper sends audio to a cloud recogniser and extracts keywords from the text with regular
    expressions. Offline, labkit synthesises a demonstrator's speech with espeak-ng, decodes it with
    pocketsphinx against a small grammar of the keyword phrases (a closed vocabulary, as
    command-and-control recognisers use), and runs the same regular expressions on the words. Every
    keyword keeps its time stamp.
    ''')
    b.code(r'''
    from labkit.skills import KeywordSpotter, espeak_available, extract_keywords

    print(extract_keywords("Now I take the test-tube, then titrate the liquid."))
    if espeak_available():
        audio, sr, truth = skills.say_sequence([1, 4, 3], voice="en-us", rate=150, seed=0)
        spotter = KeywordSpotter()
        for h in spotter.recognise(audio, sr):
            print(f"{h.start:5.2f}-{h.end:5.2f} s  primitive {h.primitive:2d}  '{h.text}'")
        print("said:", [k.sentence for k in truth])
    else:
        spotter = None
        print("espeak-ng is not installed (tools/system-deps.sh): skipping the speech demo")
    ''')
    b.md(r'''
    ## 3. Seeing: two-stream motion recognition (§4.1)

    The generator draws an arm performing each primitive with random speed, amplitude, position,
    lighting, noise and occlusion. The appearance stream describes each clip by HOG and colour layout
    per time segment; the motion stream by histograms of Farnebäck optical flow. Farnebäck fits a
    quadratic polynomial to every neighbourhood; requiring its gradient to be carried along by the
    displacement $d$ gives eq 1, $H(I)\,d + (\nabla I)_t = 0$; its least-squares solution over the
    neighbourhood (eqs 2–3) is $d = -(H^T H)^{-1} H^T (\nabla I)_t$. The paper extracts features with
    EfficientNetV2; classical descriptors do here, so the lab runs on a Pi without a GPU.
    ''')
    b.code(r'''
    from labkit.skills.recognition import optical_flow
    import cv2

    clip = skills.make_clip(3, seed=1)          # primitive 3: stir
    g = [cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in clip.frames]
    flow = optical_flow(g[5], g[6])
    fig, ax = plt.subplots(1, 3, figsize=(9, 3))
    ax[0].imshow(clip.frames[5]); ax[0].set_title("frame 5")
    ax[1].imshow(clip.frames[6]); ax[1].set_title("frame 6")
    ax[2].imshow(np.hypot(flow[..., 0], flow[..., 1])); ax[2].set_title("|flow| (px)")
    for a in ax: a.axis("off")
    plt.tight_layout()
    ''')
    b.code(r'''
    X, y = skills.make_dataset(8, seed=1)       # 8 clips per primitive: small, to keep the lab fast
    Xt, yt = skills.make_dataset(3, seed=2)     # held out
    rec = skills.TwoStreamRecognizer(seed=0)
    rec.fit(X, y)
    F = rec.transform(Xt)
    for stream in ("appearance", "motion", "fused"):
        print(f"{stream:10s} {rec.score(None, yt, stream, features=F):.0%}")
    ''')
    b.md(r'''
    With 40 clips per primitive `benchmarks/skills.py` reaches the paper's 92 % fused; here the
    training set is small on purpose. A long demonstration is cut into primitives by the streaming
    segmenter: motion energy from the flow separates movements from pauses, each movement is
    classified.
    ''')
    b.code(r'''
    demo = skills.demonstrate("task12", seed=3, speech=spotter is not None)
    segs = skills.Segmenter(rec, fps=demo.fps).segment(demo.frames)
    for s in segs:
        print(f"{s.start:5.1f}-{s.end:5.1f} s  primitive {s.primitive}  (p = {s.confidence:.2f})")
    print("true:", demo.primitives, [tuple(round(t, 1) for t in seg) for seg in demo.segments])
    ''')
    b.md(r'''
    ## 4. Matching and fusion (§4.1, §4.3)

    Each channel's sequence is matched to the library with a *coverage*; the paper never defines it.
    labkit uses $\mathrm{LCS}(r, g)/\max(|r|, |g|)$. The candidates (the best and all above 50 %) of
    both channels are fused: if both best groups agree, done; otherwise eq 5 multiplies the
    coverages of exact cross matches; otherwise eqs 6–7 search all pairs weighted by their
    similarity Fit.
    ''')
    b.code(r'''
    result = skills.teach(demo, rec, spotter)
    print(result.summary())
    ''')
    b.md(r'''
    ## 5. Replay on the (mock) desktop arm

    The fused group is executed by the hardware runner from the XML file; on the mock pins every step
    pulse is recorded, and the viewer animates the arm model along the runner's plan.
    ''')
    b.code(r'''
    from labkit.skills.teach import joint_path

    with skills.mock_desktop_arm() as robot:
        skills.replay(result.group, robot)
        print(robot, "| step pulses per motor:", [robot.timeline.pulse_count(j["step_pin"])
                                                   for j in robot.config["joints"]])
        q = joint_path(result.group, robot)
    fig, ax = plt.subplots(figsize=(7, 2.5))
    ax.plot(np.degrees(q[:, :3])); ax.set_xlabel("sample"); ax.set_ylabel("joint angle (deg)")
    ax.legend(["base", "shoulder", "elbow"]); plt.tight_layout()
    try:
        from labkit.viz import Viewer
        view = Viewer(live=False).animate(robot.model, q, dt=0.05)
    except ImportError:
        print("labkit.viz needs the 'viz' extra (meshcat)")
    ''')
    b.md(r'''
    ## 6. The shape of Table 8

    Simulated channels with the paper's error rates (video 76–89 %, audio 80–93 % of primitives
    correct; errors are misses or confusions) over many seeded trials: fusion picks the right group
    more often than either channel alone.
    ''')
    b.code(r'''
    r8 = skills.simulate_table8(400, seed=0)
    print(r8.table())
    print("rules:", r8.rules)
    ''')
    return b


def lab_12():
    b = Builder("lab12", graded=True)
    b.md(rf'''
    # Lab 12 — Teaching by showing and telling

    **Learning objectives.** After this lab you can

    1. extract action keywords from recognised speech with regular expressions (seed 000
       {SEED}, §4.2);
    2. define and compute the *coverage* of an action group by a recognised primitive sequence with
       the longest common subsequence, and keep the candidates above 50 % (§4.1);
    3. read the paper's Table 7 critically: which definition of coverage its 71.4 % implies;
    4. implement the audio-visual fusion rule (§4.3, eqs 5–7) and apply it to Table 2;
    5. count what the hardware runner will do with an action group and teach and replay a task on the
       mock desktop arm.

    **The robot.** The desktop 3-DOF stepper arm of seed 000 on mock pins. Points: 15 (13
    autograded, 2 for the reflection). Later questions use labkit's reference implementation as input,
    so one early mistake does not cost the rest.
    ''')
    b.code(join(r'''
    import re
    import numpy as np

    from labkit import skills
    from labkit.skills import PRIMITIVES, TASKS, Match
    from labkit.errors import InputError

    PHRASES = {1: ("take the test tube", "pick up the test tube"), 2: ("shake it side to side",),
               3: ("stir", "stir the solution"), 4: ("titrate the liquid", "titrate"),
               5: ("rinse the instrument", "rinse"), 6: ("take the glass rod",),
               7: ("grip the solid",), 8: ("place the solid",), 9: ("place the test tube",),
               10: ("raise the test tube",)}
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. Keywords from text (2 points)

    Seed 000 §4.2: the recognised text is matched against the keywords of every primitive with
    regular expressions, and the primitive numbers (*IdentNumber*) are recorded in order. Write
    `extract(text, phrases)` returning the list of primitive numbers named in `text`, in order of
    appearance. Rules:

    - case-insensitive, whole words only (`"stirrup"` is not `"stir"`);
    - words of a phrase may be separated by any run of spaces, hyphens or punctuation
      (`"test-tube"` matches `"test tube"`);
    - **longest phrase first, no overlaps**: in `"place the test tube"` only primitive 9 counts, even if
      a shorter phrase of another primitive occurs inside it.

    Hint: build one pattern per phrase with `re.escape` on each word and `r"[\s\-,.;:!?]+"` between
    words, `\b` at both ends; collect all matches of all phrases, take them longest first while they
    do not overlap what you already took, then sort by position.
    ''')
    b.answer("extract", r'''
    def extract(text, phrases=PHRASES):
        """Primitive numbers named in text, in order (longest phrase first, no overlaps)."""
        ### BEGIN SOLUTION
        sep = r"[\s\-,.;:!?]+"
        cands = []
        for n, ps in phrases.items():
            for ph in ps:
                pat = r"\b" + sep.join(re.escape(w) for w in ph.lower().split()) + r"\b"
                for m in re.finditer(pat, text, flags=re.IGNORECASE):
                    cands.append((-(m.end() - m.start()), m.start(), m.end(), n))
        taken = []
        for _, s, e, n in sorted(cands):
            if all(e <= s2 or s >= e2 for s2, e2, _ in taken):
                taken.append((s, e, n))
        return [n for s, e, n in sorted(taken)]
        ### END SOLUTION
    ''')
    b.test("test_extract", 2, r'''
    assert extract("Now I take the test tube, then I titrate the liquid.") == [1, 4]
    assert extract("Place the test tube.") == [9]
    assert extract("nothing here") == []
    ''', r'''
    assert extract("TAKE the Test-Tube; rinse!") == [1, 5]
    assert extract("a stirrup, a stirring") == []
    assert extract("") == []
    assert extract("stir the solution") == [3]          # longest phrase, counted once
    assert extract("grip the solid and place the solid") == [7, 8]
    assert extract("please agitate", {2: ("agitate",), 3: ("stir",)}) == [2]
    rng = np.random.default_rng(1201)
    fill = ["now", "I", "then", "and", "the", "will", "stirrup", "tubes"]
    for _ in range(40):
        words = []
        for _ in range(rng.integers(1, 6)):
            words += list(rng.choice(fill, rng.integers(0, 3)))
            n = int(rng.integers(1, 11))
            words.append(PHRASES[n][int(rng.integers(len(PHRASES[n])))])
        text = " ".join(words)
        ref = skills.keyword_sequence(text, PHRASES)
        assert extract(text) == ref, (text, ref)
    ''')
    b.md(r'''
    ## 2. Coverage (2 points)

    The paper gives every candidate action group a *coverage* without defining it. We define

    $$\mathrm{coverage}(r, g) = \frac{\mathrm{LCS}(r, g)}{\max(|r|, |g|)}$$

    with LCS the length of the longest common subsequence (order matters; a missed and a spurious
    primitive both cost; 1 only for identical sequences; empty sequences give 0). Write `lcs(a, b)`
    (dynamic programming) and `coverage(r, g)`.
    ''')
    b.answer("lcs", r'''
    def lcs(a, b):
        """Length of the longest common subsequence of a and b."""
        ### BEGIN SOLUTION
        a, b = list(a), list(b)
        L = np.zeros((len(a) + 1, len(b) + 1), dtype=int)
        for i in range(1, len(a) + 1):
            for j in range(1, len(b) + 1):
                L[i, j] = L[i - 1, j - 1] + 1 if a[i - 1] == b[j - 1] else max(L[i - 1, j], L[i, j - 1])
        return int(L[-1, -1])
        ### END SOLUTION
    ''')
    b.test("test_lcs", 1, r'''
    assert lcs([1, 4, 2, 9], [1, 4, 3, 9, 10]) == 3
    assert lcs([], [1, 2]) == 0
    ''', r'''
    rng = np.random.default_rng(1202)
    for _ in range(200):
        a = rng.integers(1, 5, rng.integers(0, 9))
        b_ = rng.integers(1, 5, rng.integers(0, 9))
        assert lcs(a, b_) == skills.lcs_length(a, b_), (a, b_)
    assert lcs([9, 2, 4, 1], [1, 4, 2, 9]) == 1
    ''')
    b.answer("coverage", r'''
    def coverage(r, g):
        """LCS(r, g) / max(len(r), len(g)); 0 if either is empty."""
        ### BEGIN SOLUTION
        if len(r) == 0 or len(g) == 0:
            return 0.0
        return lcs(r, g) / max(len(r), len(g))
        ### END SOLUTION
    ''')
    b.test("test_coverage", 1, r'''
    assert np.isclose(coverage((1, 7, 8, 9), TASKS["task2"]), 0.8)      # one primitive missed
    assert coverage(TASKS["task4"], TASKS["task4"]) == 1.0
    ''', r'''
    assert np.isclose(coverage(TASKS["task5"], TASKS["task12"]), 3 / 8)  # short group in a long recognition
    assert coverage((), TASKS["task1"]) == 0.0 and coverage((1,), ()) == 0.0
    rng = np.random.default_rng(1203)
    for _ in range(100):
        r = tuple(rng.integers(1, 11, rng.integers(1, 10)))
        for g in TASKS.values():
            assert np.isclose(coverage(r, g), skills.coverage(r, g)), (r, g)
    ''')
    b.md(r'''
    ## 3. Candidates above 50 % (1 point)

    §4.1: "After the program finds the action group with the greatest match, it continues to match
    with the action group in the library and stores [those] higher than 50 %". Write
    `candidates(recognised, library)` returning a list of `Match(group, coverage)`: the best group first
    (ties: the library's order), then every *other* group with coverage > 0.5, by decreasing coverage
    (ties: library order). An empty recognition gives `[]`. Use labkit's `skills.coverage`.
    ''')
    b.answer("candidates", r'''
    def candidates(recognised, library=TASKS):
        """[Match(best)] + [Match(g) for the other groups with coverage > 0.5], best first."""
        ### BEGIN SOLUTION
        if len(recognised) == 0:
            return []
        scored = [Match(name, skills.coverage(recognised, seq)) for name, seq in library.items()]
        order = sorted(range(len(scored)), key=lambda i: (-scored[i].coverage, i))
        return [scored[order[0]]] + [scored[i] for i in order[1:] if scored[i].coverage > 0.5]
        ### END SOLUTION
    ''')
    b.test("test_candidates", 1, r'''
    c = candidates((1, 4, 3, 5, 10))
    assert c[0].group == "task4" and np.isclose(c[0].coverage, 5 / 6)
    assert all(m.coverage > 0.5 for m in c[1:])
    ''', r'''
    rng = np.random.default_rng(1204)
    for _ in range(60):
        t = list(TASKS)[int(rng.integers(12))]
        r = [p for p in TASKS[t] if rng.random() < 0.85]
        assert candidates(r) == skills.match_groups(r), r
    assert candidates([]) == []
    assert candidates((1, 2, 3)) == skills.match_groups((1, 2, 3))   # nothing above 50 %: the best only
    ''')
    b.md(r'''
    ## 4. What does Table 7 measure? (1 point)

    Table 7 gives task 8 (eight primitives, Table 5) a coverage of **71.4 %**. No count out of 8 gives
    71.4 % (5/8 = 62.5 %, 6/8 = 75 %). Table 6 says both modules recognised **7** primitives of task 8.
    Set `T7_NUM, T7_DEN` to the integers whose ratio the paper must have printed, and write
    `coverage_per_recognised(r, g)` = LCS / len(r), the reading that gives it (0 for an empty `r`).
    Then compare: for `r8` below (task 8 with one primitive lost and one confused), what do the two
    definitions give?
    ''')
    b.answer("table7", r'''
    r8 = (1, 7, 8, 9, 1, 5, 9)     # task 8 = (1, 7, 8, 9, 1, 4, 2, 9): 2 lost, 4 -> 5
    ### BEGIN SOLUTION
    T7_NUM, T7_DEN = 5, 7

    def coverage_per_recognised(r, g):
        return lcs(r, g) / len(r) if len(r) else 0.0
    ### END SOLUTION
    print(f"per recognised: {coverage_per_recognised(r8, TASKS['task8']):.1%}, "
          f"labkit's max-length: {skills.coverage(r8, TASKS['task8']):.1%}")
    ''')
    b.test("test_table7", 1, r'''
    assert round(100 * T7_NUM / T7_DEN, 1) == 71.4
    assert T7_DEN == 7
    ''', r'''
    assert (T7_NUM, T7_DEN) == (5, 7)
    assert np.isclose(coverage_per_recognised((1, 7, 8, 9, 1, 5, 9), TASKS["task8"]), 6 / 7)
    assert coverage_per_recognised((), TASKS["task1"]) == 0.0
    assert np.isclose(coverage_per_recognised((1,), TASKS["task5"]), 1.0)  # why this reading is dangerous
    ''')
    b.md(r'''
    ## 5. Fusion, eq 5 (2 points)

    §4.3: each channel gives its candidates best first, `VG0, VG1, …` (video) and `AG0, AG1, …`
    (audio). Write `fuse_eq5(video, audio)`:

    1. if `VG0` and `AG0` are the same group, return that group;
    2. otherwise, eq 5: for every `VGx` (x ≥ 1) that is the same group as `AG0` score
       `AG0.coverage × VGx.coverage`; for every `AGy` (y ≥ 1) the same group as `VG0` score
       `VG0.coverage × AGy.coverage`; return the group with the largest score (a tie goes to `AG0`'s
       group);
    3. if there is no such cross match, return `None` (eqs 6–7 take over, next question).

    The paper asks for a `VGx` "that has a similarity of 100 % with AG0" without defining the
    similarity of two groups; we read it as *the same group*.

    **Table 2** lists coverages only. Below, group names are attached to them; which group does
    eq 5 choose?
    ''')
    b.code(r'''
    # Table 2's coverages with group names attached (video 0.8, 0.75, 0.7, 0.6, 0.5; audio 0.8, 0.7, 0.7, 0.6, 0.6)
    VIDEO_T2 = [Match("task4", 0.8), Match("task3", 0.75), Match("task1", 0.7), Match("task9", 0.6), Match("task12", 0.5)]
    AUDIO_T2 = [Match("task3", 0.8), Match("task4", 0.7), Match("task2", 0.7), Match("task1", 0.6), Match("task9", 0.6)]
    ''')
    b.answer("fuse_eq5", r'''
    def fuse_eq5(video, audio):
        """Agreement, then eq 5 over exact cross matches; None if neither applies."""
        ### BEGIN SOLUTION
        VG0, AG0 = video[0], audio[0]
        if VG0.group == AG0.group:
            return VG0.group
        scores = {}
        for VGx in video[1:]:
            if VGx.group == AG0.group:
                scores[AG0.group] = max(scores.get(AG0.group, 0.0), AG0.coverage * VGx.coverage)
        for AGy in audio[1:]:
            if AGy.group == VG0.group:
                scores[VG0.group] = max(scores.get(VG0.group, 0.0), VG0.coverage * AGy.coverage)
        if not scores:
            return None
        return max(scores, key=lambda g: (scores[g], g == AG0.group))
        ### END SOLUTION
    ''')
    b.test("test_fuse_eq5", 2, r'''
    assert fuse_eq5(VIDEO_T2, AUDIO_T2) == "task3"        # 0.8 x 0.75 = 0.60 beats 0.8 x 0.7 = 0.56
    assert fuse_eq5([Match("task2", 0.9)], [Match("task2", 0.6)]) == "task2"
    ''', r'''
    assert fuse_eq5([Match("task1", 0.8)], [Match("task2", 0.8)]) is None
    # a tie goes to AG0's group
    assert fuse_eq5([Match("task1", 0.8), Match("task2", 0.7)], [Match("task2", 0.8), Match("task1", 0.7)]) == "task2"
    rng = np.random.default_rng(1205)
    names = list(TASKS)
    for _ in range(200):
        def cands():
            k = int(rng.integers(1, 5))
            gs = list(rng.choice(names, k, replace=False))
            cov = sorted(np.round(rng.uniform(0.5, 1.0, k), 2), reverse=True)
            return [Match(g, float(c)) for g, c in zip(gs, cov)]
        v, a = cands(), cands()
        ref = skills.fuse(v, a)
        mine = fuse_eq5(v, a)
        if ref.rule in ("agree", "eq5"):
            assert mine == ref.group, (v, a, ref)
        else:
            assert mine is None, (v, a)
    ''')
    b.md(r'''
    ## 6. Fusion, eqs 6–7 (2 points)

    When no cross match exists, eq 6 scores every pair, $FQ(x, y) = AG_x \times VG_y \times
    \mathrm{Fit}(AG_x, VG_y)$, where Fit is the similarity of the two groups' primitive sequences
    (use `skills.coverage(library[AGx.group], library[VGy.group])`). Eq 7 takes the best pair and, of
    its two groups, the one "closest to the original sequence": the one with the larger coverage in its
    own channel (a tie: the audio one). Write `fuse_eq67(video, audio, library)` returning the group
    (take the first best pair when scanning `audio` in the outer loop and `video` in the inner loop).
    ''')
    b.answer("fuse_eq67", r'''
    def fuse_eq67(video, audio, library=TASKS):
        """Eqs 6-7: best pair by AGx * VGy * Fit, then the member with the larger own coverage."""
        ### BEGIN SOLUTION
        best, best_fq = None, -1.0
        for AGx in audio:
            for VGy in video:
                fq = AGx.coverage * VGy.coverage * skills.coverage(library[AGx.group], library[VGy.group])
                if fq > best_fq:
                    best, best_fq = (AGx, VGy), fq
        AGx, VGy = best
        return VGy.group if VGy.coverage > AGx.coverage else AGx.group
        ### END SOLUTION
    ''')
    b.test("test_fuse_eq67", 2, r'''
    v, a = [Match("task4", 0.83), Match("task3", 0.6)], [Match("task11", 0.78), Match("task7", 0.62)]
    assert fuse_eq67(v, a) in ("task4", "task3", "task11", "task7")
    assert fuse_eq67([Match("task1", 0.9)], [Match("task9", 0.6)]) == "task1"
    ''', r'''
    rng = np.random.default_rng(1206)
    names = list(TASKS)
    checked = 0
    for _ in range(400):
        def cands():
            k = int(rng.integers(1, 4))
            gs = list(rng.choice(names, k, replace=False))
            cov = sorted(np.round(rng.uniform(0.5, 1.0, k), 2), reverse=True)
            return [Match(g, float(c)) for g, c in zip(gs, cov)]
        v, a = cands(), cands()
        ref = skills.fuse(v, a)
        if ref.rule == "eq6-7":
            best = max(((x, y) for x in a for y in v),
                       key=lambda p: p[0].coverage * p[1].coverage * skills.coverage(TASKS[p[0].group], TASKS[p[1].group]))
            if best[0].coverage != best[1].coverage:   # labkit breaks exact ties with the sequences
                assert fuse_eq67(v, a) == ref.group, (v, a, ref)
                checked += 1
    assert checked > 20
    ''')
    b.md(r'''
    ## 7. What the runner will do (1 point)

    The hardware runner "reads the corresponding direction and step parameters of the X, Y and Z
    motors in sequence" (§5). Items of a group are `("move", ((axis, signed_steps), ...), sync)`,
    `("gripper", state)` and `("wait", seconds)`. Write `total_steps(items)` returning a dict
    `{"x": …, "y": …, "z": …}` of the **absolute** steps each motor makes (the number of STEP pulses
    its A4988 will receive).
    ''')
    b.answer("total_steps", r'''
    def total_steps(items):
        """{axis: sum of |steps|} over the move items."""
        ### BEGIN SOLUTION
        out = {"x": 0, "y": 0, "z": 0}
        for it in items:
            if it[0] == "move":
                for axis, s in it[1]:
                    out[axis] = out.get(axis, 0) + abs(int(s))
        return out
        ### END SOLUTION
    ''')
    b.test("test_total_steps", 1, r'''
    lib = skills.default_library()
    assert total_steps([("move", (("x", 100), ("y", -50)), True), ("wait", 0.5)]) == {"x": 100, "y": 50, "z": 0}
    assert set(total_steps(lib.group_items("task1"))) == {"x", "y", "z"}
    ''', r'''
    with skills.mock_desktop_arm() as robot:
        robot.run_actions(skills.default_file(), "task2")
        pulses = {j["axis"]: robot.timeline.pulse_count(j["step_pin"]) for j in robot.config["joints"]}
    assert total_steps(lib.group_items("task2")) == pulses
    assert total_steps([]) == {"x": 0, "y": 0, "z": 0}
    assert total_steps([("move", (("z", -7),), False)] * 3)["z"] == 21
    ''')
    b.md(r'''
    ## 8. Teach and replay (2 points)

    Put it together. `teach_and_replay(video_seq, audio_seq, robot)` must match each channel's
    recognised sequence to the library (`skills.match_groups`), fuse (`skills.fuse`, with the
    sequences passed as `video_seq=`, `audio_seq=`), replay the fused group on `robot` with
    `skills.replay(group, robot)` and return the group's name. If neither channel recognised anything,
    raise `InputError` without moving the robot.

    The recognised sequences below come from labkit's recognisers on a synthetic demonstration of
    task 3 (video, small training set) and espeak-ng speech.
    ''')
    b.code(r'''
    rec = skills.train_recognizer(6, seed=0)              # small on purpose: a few seconds
    speech = skills.espeak_available()
    demo = skills.demonstrate("task3", seed=2, speech=speech)
    video_seq = [s.primitive for s in skills.Segmenter(rec, fps=demo.fps).segment(demo.frames)]
    audio_seq = skills.KeywordSpotter().sequence(demo.audio, demo.samplerate) if speech else list(TASKS["task3"])
    print("video:", video_seq, " audio:", audio_seq, " true:", TASKS["task3"])
    ''')
    b.answer("teach_and_replay", r'''
    def teach_and_replay(video_seq, audio_seq, robot):
        """Match both channels, fuse (eqs 5-7), replay the group on robot; returns its name."""
        ### BEGIN SOLUTION
        if not video_seq and not audio_seq:
            raise InputError("nothing recognised: no action group to replay")
        vm, am = skills.match_groups(video_seq), skills.match_groups(audio_seq)
        group = skills.fuse(vm, am, video_seq=video_seq, audio_seq=audio_seq).group
        skills.replay(group, robot)
        return group
        ### END SOLUTION
    ''')
    b.test("test_teach_and_replay", 2, r'''
    with skills.mock_desktop_arm() as robot:
        g = teach_and_replay(video_seq, audio_seq, robot)
        assert g == "task3", g
        assert len(robot.timeline) > 0, "the robot did not move"
    ''', r'''
    def run(v, a):
        with skills.mock_desktop_arm() as robot:
            n0 = len(robot.timeline)
            g = teach_and_replay(v, a, robot)
            x = robot.timeline.pulse_count(robot.config["joints"][0]["step_pin"])
            return g, x, len(robot.timeline) > n0
    for v, a in [([1, 7, 8, 9, 1, 4, 9], [1, 7, 8, 1, 4, 2, 9]), ([1, 5], [1, 5, 9]), ([1, 4, 2, 9], []),
                 ([1, 10, 7, 8, 4, 3, 9], [1, 4, 6, 3, 10, 2, 5, 9])]:
        ref = skills.fuse(skills.match_groups(v), skills.match_groups(a), video_seq=v, audio_seq=a).group
        g, x, moved = run(v, a)
        assert g == ref and moved, (v, a, g, ref)
        assert x == total_steps(skills.default_library().group_items(ref))["x"]
    with skills.mock_desktop_arm() as robot:
        expect_raises(InputError, teach_and_replay, [], [], robot)
        assert robot.timeline.pulse_count(robot.config["joints"][0]["step_pin"]) == 0
    ''')
    b.md(r'''
    ## 9. Reflection (2 points, graded by hand)

    In three to five sentences: the paper's fusion (eqs 5–7) works on *action groups* with coverages,
    not on individual primitives. Give one situation where this fusion cannot recover the task the
    demonstrator performed even though every primitive was recognised by at least one channel, and
    say what fusing earlier (per primitive, using the keyword and segment time stamps) would need
    and gain.
    ''')
    b.written("reflection", 2, r'''
    Fusion at the group level can only choose among groups that are already in the library and among
    the candidates each channel kept (>50 %): if the demonstrator performs a new sequence that is not
    in the library, or if video recognises only the first half of the primitives and audio only the
    second half (each channel then matches a different, wrong group, or a short group such as task 12
    that is contained in many), the fused result is one of those wrong groups although the union of
    the two channels saw everything. Fusing per primitive would align the two streams in time (the
    segmenter's and the keyword spotter's time stamps), take for each time slot the primitive both
    agree on or the more confident one, and only then match the fused sequence to the library; it
    needs synchronised clocks and per-primitive confidences, and gains the ability to fill one
    channel's misses with the other's hits, and to teach sequences that are not yet groups.
    ''')
    return b


def main(argv):
    labs = {"notebooks/12_skill_acquisition.ipynb": tutorial_12, "solutions/lab12_skills.ipynb": lab_12}
    return _ml.write_or_check(labs, argv, "make_skills_labs.py")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
