"""Write the motion tutorials and graded labs (notebooks/1[01]_*, solutions/lab1[01]_*).

Usage::

    python tools/make_motion_labs.py            # (re)write the four notebooks in place
    python tools/make_motion_labs.py --check    # exit 1 if a committed notebook differs

Uses the cell builder of ``tools/make_labs.py`` (same nbgrader v3 metadata, same ids scheme).
"""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("make_labs", ROOT / "tools" / "make_labs.py")
_ml = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ml)
Builder, join, RAISES_HELPER, _dumps = _ml.Builder, _ml.join, _ml.RAISES_HELPER, _ml._dumps

SEED = "`001_7cf8bce9db3b297d.txt`"


# ---------------------------------------------------------------------------------------------
# 10 movement primitives: tutorial
# ---------------------------------------------------------------------------------------------
def tutorial_10():
    b = Builder("t10", graded=False)
    b.md(rf'''
    # 10 — Movement primitives: learning a motion from one demonstration

    **What you will learn**

    - the discrete dynamic movement primitive (DMP) of seed 001 ch. 5 ({SEED}, eqs 5.1–5.6): a
      critically damped spring towards the goal plus a learned forcing term driven by a phase;
    - the canonical system (eq 5.4), the Gaussian basis functions (eq 5.5) and locally weighted
      regression (LWR) for the weights;
    - rolling a DMP out for a new start, goal and duration, and the difference-based DMP (eq 5.7)
      that the thesis uses for the Panda;
    - how many basis functions a demonstration needs;
    - a slip in the printed equations: the denominator of eqs 5.3 and 5.6.

    **The robot.** The Franka Emika Panda of seed 001; here only its end-effector path matters
    (x, y, z in metres). The graded lab is `solutions/lab10_dmp.ipynb`.
    ''')
    b.code(r'''
    %matplotlib inline
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit.motion import DMP, DMPSequence, demo_reach

    np.set_printoptions(precision=4, suppress=True)
    ''')
    b.md(r'''
    ## 1. A demonstration

    A "human" demonstration: 1000 samples over 2 s of a reach from the default position
    (0.555, 0, 0.521) m (seed 001 §3.3) towards an object, with a lift on the way and a little
    hand tremor. It is generated (seeded), not downloaded.
    ''')
    b.code(r'''
    t, y = demo_reach(start=[0.555, 0.0, 0.521], goal=[0.45, 0.25, 0.12], n=1000, duration=2.0,
                      lift=0.06, noise=0.01, seed=7)
    fig, ax = plt.subplots(1, 3, figsize=(11, 2.8))
    for j, name in enumerate("xyz"):
        ax[j].plot(t, y[:, j]); ax[j].set_title(name + " (m)"); ax[j].set_xlabel("t (s)")
    plt.tight_layout()
    ''')
    b.md(r'''
    ## 2. The transformation system and the phase

    Seed 001 eqs 5.1–5.2 (with $\tau$ — the thesis's $\zeta$ — the movement duration):

    $$\tau \dot v = \alpha(\beta(g - y) - v) + f(x), \qquad \tau \dot y = v.$$

    Without $f$ this is a spring–damper pulling $y$ to the goal $g$; with $\alpha = 4\beta$ it is
    critically damped (the thesis's $\alpha = 60$, $\beta = 15$). The forcing term is not a function of
    time but of the phase $x$ of the canonical system (eq 5.4), $\tau\dot x = -\alpha_x x$, so
    $x(t) = e^{-\alpha_x t/\tau}$: it starts at 1 and decays, whatever the duration.
    ''')
    b.code(r'''
    dmp = DMP(3, n_basis=50)             # alpha = 60, beta = 15, alpha_x = 1 (seed 001 §5.4.4)
    tt = np.linspace(0, 2, 200)
    for tau in (1.0, 2.0, 4.0):
        plt.plot(tt, dmp.phase(tt, tau), label=f"tau = {tau} s")
    plt.xlabel("t (s)"); plt.ylabel("phase x"); plt.legend(); plt.title("canonical system (eq 5.4)");
    ''')
    b.md(r'''
    ## 3. Basis functions and the forcing term

    Eq 5.5: $\Psi_i(x) = \exp(-h_i (x - c_i)^2)$. labkit puts the centres $c_i$ equally spaced *in time*
    along the phase ($c_i = e^{-\alpha_x i/(N-1)}$) and sets each width from the gap to the neighbour.
    The forcing term (eq 5.6) is a normalised weighted sum, scaled by the phase and by the movement's
    amplitude:

    $$f(x) = \frac{\sum_i \Psi_i(x) w_i}{\sum_i \Psi_i(x)}\; x\,(g - y_0).$$

    **The slip.** The thesis prints the denominator of eqs 5.3 and 5.6 as $\sum_i \Psi_i w_i$ —
    the same as the numerator, so the fraction is always 1 and the weights do nothing. The
    normalisation is by $\sum_i \Psi_i$ (Ijspeert et al.); labkit uses that.
    ''')
    b.code(r'''
    x = np.linspace(1, np.exp(-1), 400)
    psi = dmp.basis(x)
    plt.plot(x, psi[:, ::5]); plt.gca().invert_xaxis()
    plt.xlabel("phase x (runs from 1 down to e^-1)"); plt.title("every 5th of 50 basis functions (eq 5.5)");
    w = np.random.default_rng(0).normal(size=50)
    printed = (psi @ w) / (psi @ w)               # eq 5.6 as printed
    correct = (psi @ w) / psi.sum(axis=1)
    print("as printed: min", printed.min(), "max", printed.max(), "-> always 1")
    print("normalised by sum Psi: range", correct.min().round(3), correct.max().round(3))
    ''')
    b.md(r'''
    ## 4. Learning the weights

    Solving eqs 5.1–5.2 for $f$ along the demonstration gives a target
    $f_\text{target} = \tau^2\ddot y - \alpha(\beta(g - y) - \tau\dot y)$ (velocities and accelerations
    from the samples). With $\xi = x(g - y_0)$, each weight is an independent weighted least-squares
    fit (LWR): $w_i = \sum_t \Psi_i \xi f_\text{target} / \sum_t \Psi_i \xi^2$.
    ''')
    b.code(r'''
    dmp.fit(t, y)
    tr, yr = dmp.rollout()                          # same start, goal, duration and sample times
    print("reproduction RMSE (m):", np.sqrt(np.mean((yr - y) ** 2)))
    print("weights:", dmp.weights.shape)
    ''')
    b.md(r'''
    The rollout is not an Euler loop: because $x(t)$ is known in closed form, $f$ is a known input and
    the transformation system is a linear ODE, which labkit solves exactly (see `labkit/motion/dmp.py`).

    ## 5. New goals, new durations
    ''')
    b.code(r'''
    fig, ax = plt.subplots(1, 3, figsize=(11, 2.8))
    for g in ([0.45, 0.25, 0.12], [0.40, 0.35, 0.20], [0.50, 0.10, 0.05]):
        tg, yg = dmp.rollout(goal=g, duration=2.5, dt=0.002)
        for j in range(3):
            ax[j].plot(tg, yg[:, j])
    for j, name in enumerate("xyz"):
        ax[j].plot(t, y[:, j], "k--", lw=1); ax[j].set_title(name + " (m)")
    plt.tight_layout()
    ''')
    b.md(r'''
    ## 6. Standard vs difference-based DMP (eq 5.7)

    The standard DMP scales the forcing term by $(g - y_0)$: a dimension that barely moved in the demo
    but must move a lot now gets its wiggles magnified (or mirrored if the sign flips). The thesis's
    difference-based DMP starts at the robot's current state $x$ and keeps the demonstrated
    displacement: $\bar x_\text{start} = x$, $\bar x_\text{end} = x + (\hat x_\text{end} - \hat x_\text{start})$.
    ''')
    b.code(r'''
    x_now = np.array([0.30, -0.20, 0.40])
    _, y_std = dmp.rollout(y0=x_now, dt=0.002)                 # standard: same goal as the demo
    _, y_dif = dmp.rollout_difference(x_now, dt=0.002)         # eq 5.7: same displacement as the demo
    print("difference-based end - start:", y_dif[-1] - y_dif[0], " demo:", y[-1] - y[0])
    ax = plt.figure(figsize=(5, 4)).add_subplot(projection="3d")
    ax.plot(*y.T, "k--", label="demo"); ax.plot(*y_std.T, label="standard from x")
    ax.plot(*y_dif.T, label="difference-based from x"); ax.legend();
    ''')
    b.md(r'''
    ## 7. How many basis functions?
    ''')
    b.code(r'''
    counts = [5, 10, 20, 50, 100]
    rmse = [np.sqrt(np.mean((DMP(3, n_basis=n).fit(t, y).rollout()[1] - y) ** 2)) for n in counts]
    plt.semilogy(counts, rmse, "o-"); plt.xlabel("basis functions"); plt.ylabel("RMSE (m)");
    ''')
    b.md(r'''
    ## 8. A task as a sequence of segments

    The handover task chains segments (approach, place, ...); `DMPSequence` starts each where the
    previous one ended. `labkit.motion.simulate_handover` (tutorial 11) uses two DMP segments.
    ''')
    b.code(r'''
    t2, y2 = demo_reach(start=y[-1], goal=[0.40, -0.30, 0.35], lift=0.08, seed=8)
    seq = DMPSequence([dmp, DMP(3).fit(t2, y2)])
    ts, ys = seq.rollout(dt=0.005)
    plt.plot(ts, ys); plt.xlabel("t (s)"); plt.ylabel("m"); plt.legend(list("xyz"));
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# 10 movement primitives: graded lab
# ---------------------------------------------------------------------------------------------
def lab_10():
    b = Builder("lab10", graded=True)
    b.md(rf'''
    # Lab 10 — Dynamic movement primitives

    **Learning objectives.** After this lab you can

    1. write the canonical system (seed 001 {SEED}, eq 5.4) and the Gaussian basis functions (eq 5.5);
    2. write the normalised forcing term (eq 5.6) and show why the printed denominator is a slip;
    3. learn DMP weights from one demonstration by locally weighted regression;
    4. compute the goal of a difference-based DMP (eq 5.7);
    5. measure how the number of basis functions sets the reproduction error.

    **Robot.** The Panda of seed 001; we work with its end-effector path only.

    **How this lab is graded.** 14 points. Write code between the marked lines, then run the test
    cell under it. Visible checks catch typos and shapes; more run at grading. Later questions use
    labkit's `DMP` as input, so an early mistake does not cost the rest. Read
    `notebooks/10_movement_primitives.ipynb` first.

    | question | points |
    |---|---|
    | 1 canonical system | 1 |
    | 2 centres and widths; basis functions | 1 + 1 |
    | 3 forcing term (eq 5.6, corrected) | 2 |
    | 4 the printed denominator | 1 |
    | 5 LWR weights | 3 |
    | 6 difference-based goal (eq 5.7) | 1 |
    | 7 basis count vs error | 2 |
    | 8 reflection | 2 |
    ''')
    b.code(join(r'''
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from labkit.errors import InputError
    from labkit.motion import DMP, demo_reach

    np.set_printoptions(precision=4, suppress=True)
    ALPHA, BETA, ALPHA_X = 60.0, 15.0, 1.0       # seed 001 §5.4.4
    t_demo, y_demo = demo_reach([0.555, 0.0, 0.521], [0.45, 0.25, 0.12], n=1000, duration=2.0,
                                lift=0.06, noise=0.01, seed=7)
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. The canonical system (1 point)

    Seed 001 eq 5.4: $\tau \dot x = -\alpha_x x$ with $x(0) = 1$. Write its closed-form solution
    `phase(t, tau, alpha_x)` for an array of times `t` (s) and a duration `tau` (s).
    ''')
    b.answer("phase", r'''
    def phase(t, tau, alpha_x=ALPHA_X):
        """Phase x(t) of the canonical system (eq 5.4), same shape as t."""
        ### BEGIN SOLUTION
        return np.exp(-alpha_x * np.asarray(t, dtype=float) / tau)
        ### END SOLUTION
    ''')
    b.test("test_phase", 1, r'''
    _ref = DMP(1)
    assert np.isclose(phase(0.0, 2.0), 1.0), "the phase starts at 1"
    assert np.allclose(phase(np.linspace(0, 2, 5), 2.0), _ref.phase(np.linspace(0, 2, 5), 2.0))
    ''', r'''
    rng = np.random.default_rng(1001)
    for _ in range(10):
        tau, ax = rng.uniform(0.2, 5), rng.uniform(0.5, 4)
        tt = rng.uniform(0, 3 * tau, 20)
        assert np.allclose(phase(tt, tau, ax), DMP(1, alpha_x=ax).phase(tt, tau))
    assert np.shape(phase(np.zeros((3, 4)), 1.0)) == (3, 4)
    ''')
    b.md(r'''
    ## 2. Centres and basis functions (1 + 1 points)

    Place `n` centres equally spaced *in time* along the phase, $c_i = e^{-\alpha_x\, i/(n-1)}$,
    $i = 0 \ldots n-1$, and give each the width $h_i = \ln(1/0.1) / (c_{i+1} - c_i)^2$ (the last one
    reuses the last gap): neighbours overlap at 0.1. Then `basis(x, c, h)` returns eq 5.5,
    $\Psi_i(x) = \exp(-h_i (x - c_i)^2)$, as an array of shape `(len(x), n)`.
    ''')
    b.answer("centres_widths", r'''
    def centres_widths(n, alpha_x=ALPHA_X):
        """Centres c (n,) and widths h (n,) of the basis functions."""
        ### BEGIN SOLUTION
        c = np.exp(-alpha_x * np.linspace(0, 1, n))
        gaps = np.abs(np.diff(c))
        h = np.log(1 / 0.1) / np.append(gaps, gaps[-1]) ** 2
        return c, h
        ### END SOLUTION
    ''')
    b.test("test_centres_widths", 1, r'''
    c, h = centres_widths(10)
    assert c.shape == (10,) and h.shape == (10,)
    assert np.isclose(c[0], 1.0) and np.isclose(c[-1], np.exp(-1.0))
    _ref = DMP(1, n_basis=10)
    assert np.allclose(c, _ref.centers) and np.allclose(h, _ref.widths)
    ''', r'''
    for n, ax in [(5, 1.0), (50, 1.0), (23, 2.5)]:
        _ref = DMP(1, n_basis=n, alpha_x=ax)
        c, h = centres_widths(n, ax)
        assert np.allclose(c, _ref.centers) and np.allclose(h, _ref.widths)
    ''')
    b.answer("basis", r'''
    def basis(x, c, h):
        """Gaussian basis functions (eq 5.5): (len(x), n)."""
        ### BEGIN SOLUTION
        x = np.asarray(x, dtype=float)[:, None]
        return np.exp(-h * (x - c) ** 2)
        ### END SOLUTION
    ''')
    b.test("test_basis", 1, r'''
    _ref = DMP(1, n_basis=10)
    assert basis(np.linspace(1, 0.3, 7), _ref.centers, _ref.widths).shape == (7, 10)
    assert np.allclose(basis(np.linspace(1, 0.3, 7), _ref.centers, _ref.widths), _ref.basis(np.linspace(1, 0.3, 7)))
    ''', r'''
    for n, ax in [(5, 1.0), (50, 1.0), (23, 2.5)]:
        _ref = DMP(1, n_basis=n, alpha_x=ax)
        xx = np.random.default_rng(n).uniform(0, 1, 30)
        assert np.allclose(basis(xx, _ref.centers, _ref.widths), _ref.basis(xx))
    ''')
    b.md(r'''
    ## 3. The forcing term (2 points)

    Write eq 5.6 with the correct normalisation,
    $f(x) = \dfrac{\sum_i \Psi_i(x) w_i}{\sum_i \Psi_i(x)}\, x\,(g - y_0)$, for one dimension:
    `x` (T,), `psi` (T, n) from `basis`, `w` (n,), scalars `y0`, `g`. Return shape (T,).
    ''')
    b.answer("forcing", r'''
    def forcing(x, psi, w, y0, g):
        """Forcing term of eq 5.6 (normalised by sum Psi), shape (T,)."""
        ### BEGIN SOLUTION
        return (psi @ w) / psi.sum(axis=1) * np.asarray(x, dtype=float) * (g - y0)
        ### END SOLUTION
    ''')
    b.test("test_forcing", 2, r'''
    _d = DMP(1, n_basis=8)
    _d.weights = np.arange(8.0)[:, None]
    _x = np.linspace(1, 0.4, 6)
    _f = forcing(_x, _d.basis(_x), np.arange(8.0), 0.2, 0.7)
    assert np.shape(_f) == (6,)
    assert np.allclose(_f, _d.forcing(_x, [0.2], [0.7])[:, 0]), "compare with DMP.forcing"
    ''', r'''
    rng = np.random.default_rng(1003)
    for _ in range(5):
        n = int(rng.integers(5, 60))
        _d = DMP(1, n_basis=n)
        w = rng.normal(0, 50, n)
        _d.weights = w[:, None]
        xx = rng.uniform(0.3, 1, 40)
        y0, g = rng.uniform(-1, 1, 2)
        assert np.allclose(forcing(xx, _d.basis(xx), w, y0, g), _d.forcing(xx, [y0], [g])[:, 0])
    # constant weights: the normalised sum returns the weight itself
    _d = DMP(1, n_basis=12)
    xx = np.linspace(1, 0.4, 9)
    assert np.allclose(forcing(xx, _d.basis(xx), np.full(12, 3.0), 0.0, 1.0), 3.0 * xx)
    ''')
    b.md(r'''
    ## 4. The printed denominator (1 point)

    Seed 001 prints eqs 5.3 and 5.6 with $\sum_i \Psi_i w_i$ in the denominator too. Evaluate the
    *printed* eq 5.6 for the weights `w_try` below at the phase `x = 0.5` with `y0 = 0`, `g = 0.2`,
    and store the number in `printed_f`. (Then look at what it does not depend on.)
    ''')
    b.code(r'''
    w_try = np.random.default_rng(4).normal(0, 100, 20)
    c20, h20 = DMP(1, n_basis=20).centers, DMP(1, n_basis=20).widths
    ''')
    b.answer("printed_slip", r'''
    ### BEGIN SOLUTION
    _psi = np.exp(-h20 * (0.5 - c20) ** 2)
    printed_f = (_psi @ w_try) / (_psi @ w_try) * 0.5 * (0.2 - 0.0)
    ### END SOLUTION
    ''')
    b.test("test_printed_slip", 1, r'''
    assert np.ndim(printed_f) == 0, "a single number"
    ''', r'''
    assert np.isclose(printed_f, 0.1), "as printed the fraction is 1, so f = x (g - y0) = 0.1 whatever the weights"
    ''')
    b.md(r'''
    ## 5. Learning the weights by LWR (3 points)

    For one dimension: velocities and accelerations from the samples with `np.gradient` (use
    `edge_order=2`), the duration $\tau = t_{-1} - t_0$, the goal $g = y_{-1}$, start $y_0$, the phase of
    each sample, then
    $f_\text{target} = \tau^2 \ddot y - \alpha(\beta(g - y) - \tau \dot y)$,
    $\xi = x\,(g - y_0)$ and $w_i = \sum_t \Psi_i \xi f_\text{target} / \sum_t \Psi_i \xi^2$.
    Write `lwr_weights(t, y, n)` for `t` (T,) and `y` (T,); return the `n` weights.
    ''')
    b.answer("lwr", r'''
    def lwr_weights(t, y, n, alpha=ALPHA, beta=BETA, alpha_x=ALPHA_X):
        """DMP weights (n,) for a 1-D demonstration by locally weighted regression."""
        ### BEGIN SOLUTION
        s = np.asarray(t, dtype=float) - t[0]
        y = np.asarray(y, dtype=float)
        tau, g, y0 = s[-1], y[-1], y[0]
        yd = np.gradient(y, s, edge_order=2)
        ydd = np.gradient(yd, s, edge_order=2)
        f_target = tau ** 2 * ydd - alpha * (beta * (g - y) - tau * yd)
        x = np.exp(-alpha_x * s / tau)
        c, h = centres_widths(n, alpha_x)
        psi = basis(x, c, h)
        xi = x * (g - y0)
        return (psi.T @ (xi * f_target)) / (psi.T @ (xi ** 2))
        ### END SOLUTION
    ''')
    b.test("test_lwr", 3, r'''
    _w = lwr_weights(t_demo, y_demo[:, 0], 30)
    assert np.shape(_w) == (30,)
    _d = DMP(1, n_basis=30).fit(t_demo, y_demo[:, :1])
    _ref = _d.rollout()[1]
    _d.weights = np.asarray(_w, dtype=float)[:, None]      # your weights in labkit's DMP
    _mine = _d.rollout()[1]
    _rmse = np.sqrt(np.mean((_mine - y_demo[:, :1]) ** 2))
    print("reproduction RMSE with your weights:", _rmse)
    assert _rmse < 2e-3, "the DMP with your weights should reproduce the demonstration"
    ''', r'''
    rng = np.random.default_rng(1005)
    for k in range(3):
        dur = rng.uniform(1, 3)
        tt, yy = demo_reach(rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3), n=int(rng.integers(400, 900)),
                            duration=dur, lift=rng.uniform(0, 0.1), noise=0.02, seed=k)
        for j in range(3):
            _d = DMP(1, n_basis=40).fit(tt, yy[:, j:j + 1])
            _ref = _d.rollout()[1]
            _d.weights = np.asarray(lwr_weights(tt, yy[:, j], 40), dtype=float)[:, None]
            assert np.sqrt(np.mean((_d.rollout()[1] - _ref) ** 2)) < 5e-4 * max(np.ptp(yy[:, j]), 0.05)
    ''')
    b.md(r'''
    ## 6. The difference-based goal (1 point)

    Seed 001 eq 5.7: start at the current state `x`, end at `x + (demo end − demo start)`. Write
    `difference_goal(x, y_demo)` for `x` (d,) and a demonstration `y_demo` (T, d).
    ''')
    b.answer("difference_goal", r'''
    def difference_goal(x, y_demo):
        """Goal of the difference-based DMP (eq 5.7), shape (d,)."""
        ### BEGIN SOLUTION
        y_demo = np.asarray(y_demo, dtype=float)
        return np.asarray(x, dtype=float) + (y_demo[-1] - y_demo[0])
        ### END SOLUTION
    ''')
    b.test("test_difference_goal", 1, r'''
    _x = np.array([0.3, -0.2, 0.4])
    _g = difference_goal(_x, y_demo)
    assert np.shape(_g) == (3,)
    _d = DMP(3).fit(t_demo, y_demo)
    assert np.allclose(_g, _d.rollout_difference(_x, dt=0.01)[1][-1], atol=5e-3)
    ''', r'''
    rng = np.random.default_rng(1006)
    for _ in range(5):
        yy = rng.normal(size=(50, 2)).cumsum(axis=0)
        xx = rng.normal(size=2)
        assert np.allclose(difference_goal(xx, yy), xx + yy[-1] - yy[0])
    ''')
    b.md(r'''
    ## 7. Basis functions vs reproduction error (2 points)

    Use labkit's `DMP` (3-D) on `t_demo, y_demo`: write `rmse_by_basis(t, y, counts)` returning a numpy
    array with the reproduction RMSE (m, over all samples and dimensions; default rollout) for each
    number of basis functions in `counts`.
    ''')
    b.answer("basis_count", r'''
    def rmse_by_basis(t, y, counts):
        """Reproduction RMSE (m) for each basis count, shape (len(counts),)."""
        ### BEGIN SOLUTION
        out = []
        for n in counts:
            yr = DMP(y.shape[1], n_basis=n).fit(t, y).rollout()[1]
            out.append(np.sqrt(np.mean((yr - y) ** 2)))
        return np.array(out)
        ### END SOLUTION


    _counts = [5, 10, 20, 30, 50, 80]
    _rm = rmse_by_basis(t_demo, y_demo, _counts)
    plt.semilogy(_counts, _rm, "o-"); plt.xlabel("basis functions"); plt.ylabel("RMSE (m)")
    print(dict(zip(_counts, np.round(_rm, 6))))
    ''')
    b.test("test_basis_count", 2, r'''
    _r = rmse_by_basis(t_demo, y_demo, [5, 50])
    assert np.shape(_r) == (2,) and _r[1] < _r[0]
    ''', r'''
    _c = [5, 10, 20, 30, 50, 80]
    _ref = np.array([np.sqrt(np.mean((DMP(3, n_basis=n).fit(t_demo, y_demo).rollout()[1] - y_demo) ** 2)) for n in _c])
    assert np.allclose(rmse_by_basis(t_demo, y_demo, _c), _ref, rtol=1e-6)
    tt, yy = demo_reach([0, 0, 0], [0.2, 0.1, -0.1], n=300, lift=0.02, seed=3)
    _ref = [np.sqrt(np.mean((DMP(3, n_basis=n).fit(tt, yy).rollout()[1] - yy) ** 2)) for n in (7, 40)]
    assert np.allclose(rmse_by_basis(tt, yy, (7, 40)), _ref, rtol=1e-6)
    ''')
    b.md(r'''
    ## 8. Reflection (2 points, graded by hand)

    In three to five sentences: the thesis uses a difference-based DMP (eq 5.7) rather than the
    standard one to pick up objects at locations far from the demonstration. What goes wrong with the
    standard DMP's $(g - y_0)$ scaling when a new movement's displacement along one axis is much larger
    than, or opposite to, the demonstration's? And what does the difference-based DMP give up in exchange?
    ''')
    b.written("reflection", 2, r'''
    The forcing term is multiplied by $(g - y_0)$ per dimension, so the demonstrated shape (a lift, a
    detour) is stretched by the ratio of new to demonstrated displacement: a dimension that moved 1 cm in
    the demo but must move 30 cm now has its bump magnified 30×, and a displacement of the opposite sign
    mirrors the bump (a lift becomes a dip, possibly into the table). A dimension that did not move at all
    in the demo gives a degenerate scaling. The difference-based DMP keeps the demonstrated displacement
    and shape exactly, anchored at the current state, so the motion looks like the demo; but its end point
    is fixed by the demo's displacement, not by the target, so it cannot by itself reach an arbitrary
    goal — the thesis uses it for the orientation adjustment and relies on the impedance controller's
    straight moves (and the vision module's target) for the rest.
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# 11 impedance control: tutorial
# ---------------------------------------------------------------------------------------------
def tutorial_11():
    b = Builder("t11", graded=False)
    b.md(rf'''
    # 11 — Impedance control and variable impedance

    **What you will learn**

    - the 1-D model of seed 001 §6.1 (Fig 6.1; {SEED}): an end-effector of mass $m$ held by a virtual
      spring $k$ and damper $b$, pushing against an environment of stiffness $k_e$; the steady
      contact force; critical damping in free motion and in contact; transfer functions with
      python-control;
    - Cartesian impedance control of an arm (eqs 2.1 / 6.1): a planar two-link arm with its full
      dynamics, and the Panda with a simple diagonal-inertia model; passivity;
    - variable stiffness: by task stage (Table 6.1) and by time (eq 6.5, whose ramp is printed wrong);
    - the surface-cleaning task (§6.5) and the pick-and-handover task (§6.4) in simulation.

    **Robots.** A 1-D end-effector model, a two-link planar arm, and the Panda of seed 001.
    The graded lab is `solutions/lab11_impedance.ipynb`.
    ''')
    b.code(r'''
    %matplotlib inline
    import numpy as np
    import matplotlib.pyplot as plt

    from labkit import motion as lm
    from labkit.robots import panda

    np.set_printoptions(precision=4, suppress=True)
    ''')
    b.md(r'''
    ## 1. One dimension: free motion, contact, steady force

    $m\ddot x + b\dot x + k(x - x_d) = -f$ with $f = k_e(x - x_e)$ while $x \ge x_e$ (the wall only
    pushes). At rest in contact the two springs are in series:

    $$f = \frac{k\,(x_d - x_e)\,k_e}{k + k_e}\;\xrightarrow{k_e \to \infty}\; k\,(x_d - x_e).$$

    So *the stiffness sets the force*: with a stiff wall, a target 2 cm behind it gives 6 N at
    k = 300 N/m. Each 1 ms step of labkit's simulation is the exact solution of the mode it starts in.
    ''')
    b.code(r'''
    m, k, k_e, x_d, x_e = 1.0, 300.0, 2e4, 0.07, 0.05
    fig, ax = plt.subplots(1, 2, figsize=(11, 3))
    for name, b_ in [("critical (free)", lm.critical_damping(m, k)),
                     ("critical (contact)", lm.critical_damping(m, k, k_e)), ("light, 5 N·s/m", 5.0)]:
        r = lm.simulate_contact(m, b_, k, x_d, x_e=x_e, k_e=k_e, duration=1.5)
        ax[0].plot(r.t, r.x * 100, label=name); ax[1].plot(r.t, r.f, label=name)
    ax[0].axhline(x_e * 100, color="k", lw=0.8); ax[0].set_ylabel("x (cm)")
    ax[1].axhline(lm.steady_contact_force(k, k_e, x_d, x_e), color="k", ls="--", lw=0.8)
    ax[1].set_ylabel("contact force (N)")
    for a in ax:
        a.set_xlabel("t (s)"); a.legend()
    print("steady force:", lm.steady_contact_force(k, k_e, x_d, x_e), "N")
    ''')
    b.md(r'''
    **Damping.** $b = 2\sqrt{m k}$ is critical in free motion; in contact the wall's spring adds to
    $k$ and the critical value is $2\sqrt{m(k + k_e)}$ — much larger. Tuned for free motion, the contact is
    underdamped (damping ratio $\sqrt{k/(k+k_e)}$: it bounces); tuned for contact, the free approach
    crawls. A variable-impedance controller can switch.

    ## 2. Transfer functions (python-control)

    Free: $X/X_d = k/(ms^2 + bs + k)$. In contact: $F/X_d = k k_e/(ms^2 + bs + k + k_e)$; its DC
    gain is the steady force per metre.
    ''')
    b.code(r'''
    import control

    tfs = lm.transfer_functions(m, lm.critical_damping(m, k), k, k_e)
    print(tfs["free"]); print("force DC gain (N/m):", control.dcgain(tfs["force"]))
    t1, y1 = lm.step_response(m, lm.critical_damping(m, k), k, duration=1.0)
    r1 = lm.simulate_contact(m, lm.critical_damping(m, k), k, 1.0, duration=1.0)
    print("max |python-control - simulation|:", np.abs(y1 - r1.x).max())
    for zeta in (0.3, 0.7, 1.0, 2.0):
        tz, yz = lm.step_response(m, zeta * lm.critical_damping(m, k), k, duration=1.0)
        plt.plot(tz, yz, label=f"zeta = {zeta}")
    plt.xlabel("t (s)"); plt.ylabel("x / x_d"); plt.legend(); plt.title("free-motion step responses");
    ''')
    b.md(r'''
    ## 3. Cartesian impedance on an arm (eqs 2.1 / 6.1)

    $$\tau = J^\top(-K\tilde x - B J\dot q) + C(q,\dot q)\dot q\; (+\,G(q)),\qquad
    K = \mathrm{diag}(K_t, K_r),\; B = \mathrm{diag}(B_t, B_r).$$

    The thesis's gains: $K_t = 525$ N/m, $B_t = 35$ N·s/m and, for rotation, $K_r = 52.5$ and
    $B_r = 11$ — which the thesis writes in N/m and N·s/m, but a rotational stiffness is a torque per
    angle: **N·m/rad** and **N·m·s/rad**.

    The two-link arm has its full dynamics $M(q)\ddot q + C\dot q + G = \tau$ (uniform rods). Without the
    $C\dot q$ feed-forward, the energy $E = \tfrac12\dot q^\top M\dot q + \tfrac12\tilde x^\top K\tilde x$
    obeys $\dot E = -\dot x^\top B\dot x \le 0$ because $\dot M - 2C$ is skew-symmetric: the controlled arm
    is passive.
    ''')
    b.code(r'''
    arm = lm.TwoLinkArm()
    r = lm.simulate_two_link(arm, q0=[0.3, 1.2], x_d=[0.45, 0.25], qd0=[2.0, -3.0], duration=2.0, coriolis=False)
    E = np.array([arm.kinetic_energy(q, qd) for q, qd in zip(r.q, r.qd)]) + 0.5 * lm.K_T * np.sum((r.x - r.x_d) ** 2, 1)
    q, qd = np.array([0.2, 0.9]), np.array([1.0, -2.0])
    S = arm.Mdot(q, qd) - 2 * arm.C(q, qd)
    print("Mdot - 2C =\n", S, "\nskew-symmetric:", np.allclose(S, -S.T))
    fig, ax = plt.subplots(1, 2, figsize=(11, 3))
    ax[0].plot(r.x[:, 0], r.x[:, 1]); ax[0].plot(*r.x_d[0], "r*"); ax[0].set_aspect("equal"); ax[0].set_title("tip path (m)")
    ax[1].semilogy(r.t, E); ax[1].set_xlabel("t (s)"); ax[1].set_title("energy (J): never increases");
    ''')
    b.md(r'''
    The Panda: labkit's kinematics give $J$ and the pose; the dynamics are a *teaching model* —
    constant diagonal joint inertia, gravity compensated by the robot (as libfranka does), $C = 0$,
    plus a small joint damping for the 7-DOF arm's null space.
    ''')
    b.code(r'''
    robot = panda()
    T_d = robot.fkine(robot.qr)
    T_d[:3, 3] += [0.08, -0.10, 0.05]
    rp = lm.simulate_panda(T_d, duration=3.0)
    plt.plot(rp.t, rp.x - rp.x_d); plt.legend(["x", "y", "z"]); plt.xlabel("t (s)"); plt.ylabel("error (m)");
    print("final position error (m):", rp.x[-1] - rp.x_d[-1])
    ''')
    b.md(r'''
    ## 4. Variable stiffness

    **By task stage** (Table 6.1, §6.4.2): high / medium / low = 300 / 250 / 200 N/m.
    **By time** (eq 6.4 makes $K_t$ a function of time; eq 6.5 for cleaning): 150 N/m until 10 s, a linear
    ramp to 300 N/m at 48 s, then 300 N/m. The thesis prints the ramp as $150 + 0.375t$, which gives
    153.75 N/m at 10 s and only 168 N/m at 48 s; the ramp the text describes is
    $150 + \tfrac{150}{38}(t - 10)$.
    ''')
    b.code(r'''
    for row in lm.TABLE_6_1:
        print(row[0], f"{row[1]:<55s}", f"{row[3]:<7s}", lm.stage_stiffness(row[0]), "N/m")
    tt = np.linspace(0, 60, 601)
    plt.plot(tt, lm.cleaning_stiffness(tt), label="eq 6.5, corrected ramp")
    plt.plot(tt, lm.cleaning_stiffness_as_printed(tt), "--", label="eq 6.5 as printed")
    plt.xlabel("t (s)"); plt.ylabel("K_t (N/m)"); plt.legend();
    ''')
    b.md(r'''
    Switching stiffness does not move the arm by itself: position and velocity are continuous, so the
    commanded force $F = -K\tilde x - B\dot x$ jumps by exactly $\Delta K\,\tilde x$ — small when the error
    is small — and the motion stays smooth.
    ''')
    b.code(r'''
    t = np.arange(0, 6, 1e-3)
    s = np.clip(t / 5, 0, 1)
    x_d = np.column_stack([0.3 * (10 * s**3 - 15 * s**4 + 6 * s**5), 0.1 * np.sin(np.pi * s), 0.05 * s])
    K = lm.stage_stiffness(np.minimum(1 + (t // 0.8).astype(int), 7))
    r = lm.track(x_d, K, f_ext=[0, 0, -1.5])
    fig, ax = plt.subplots(1, 2, figsize=(11, 3))
    ax[0].plot(t, np.linalg.norm(r.force, axis=1)); ax[0].set_title("|commanded force| (N)")
    ax[1].plot(t, K); ax[1].set_title("K (N/m)")
    for a in ax:
        a.set_xlabel("t (s)")
    ''')
    b.md(r'''
    ## 5. Surface cleaning (§6.5, Fig 6.7)

    The gripper holds a duster on a box top, desired z 2 cm below the surface, sliding along +y to the
    edge and back along −y, with Coulomb friction ($\mu = 0.3$). The normal force follows the
    stiffness ramp; z sits above the desired z by $F_n/K$ and y lags by $\mu F_n / K$ — the constant
    offsets of the thesis's Fig 6.10.
    ''')
    b.code(r'''
    rc = lm.surface_cleaning()
    fig, ax = plt.subplots(1, 3, figsize=(13, 3))
    ax[0].plot(rc.t, rc.contact); ax[0].legend(["F_x", "F_y (friction)", "F_z = F_n"]); ax[0].set_title("force on the gripper (N)")
    for j, name in ((1, "y"), (2, "z")):
        ax[j].plot(rc.t, rc.x_d[:, j], "--", label="desired"); ax[j].plot(rc.t, rc.x[:, j], label="actual")
        ax[j].set_title(name + " (m)"); ax[j].legend()
    for a in ax:
        a.set_xlabel("t (s)")
    i = 30000
    print("z offset", rc.x[i, 2] - rc.x_d[i, 2], "m;  F_n / K =", rc.contact[i, 2] / rc.K[i], "m")
    ''')
    b.md(r'''
    ## 6. Pick and handover (§6.4, Table 6.1, eq 3.7)

    A stage machine runs the seven steps of Table 6.1. A step ends when its motion is done and the
    position error has stayed under a threshold for 500 consecutive loops (§3.3.5). Steps 2 and 4 are
    DMP segments; steps 1, 3, 6, 7 use the incremental error of eq 3.7, $\Delta X = \tfrac{C}{C_{max}}(X - X_d)$,
    so a new target is approached gradually; in step 5 the arm follows the moving hand at low stiffness.
    While the fruit is held its weight pulls z down by $mg/K$ (the thesis notes the worse z convergence).
    ''')
    b.code(r'''
    h = lm.simulate_handover(seed=0)
    for ev in h.events:
        print(f"{ev[0]:6.2f} s  step {ev[1]}  {ev[2]}")
    fig, ax = plt.subplots(4, 1, figsize=(10, 8), sharex=True)
    for j, name in enumerate("xyz"):
        ax[j].plot(h.t, h.x_d[:, j], "--", label="desired"); ax[j].plot(h.t, h.x[:, j], label="actual")
        ax[j].set_ylabel(name + " (m)")
    ax[0].legend()
    ax[3].plot(h.t, h.K); ax[3].set_ylabel("K_t (N/m)"); ax[3].set_xlabel("t (s)")
    for s_ in range(1, 8):
        ax[3].text(h.t[h.step == s_].mean(), 305, str(s_), ha="center")
    ''')
    b.code(r'''
    ax = plt.figure(figsize=(6, 5)).add_subplot(projection="3d")
    colours = {300.0: "k", 250.0: "purple", 200.0: "g"}      # as in the thesis's Fig 6.4
    for K_, col in colours.items():
        sel = h.K == K_
        ax.scatter(*h.x[sel][::40].T, s=2, c=col, label=f"K = {K_:.0f} N/m")
    ax.legend(); ax.set_title("end-effector path coloured by stiffness");
    ''')
    return b


# ---------------------------------------------------------------------------------------------
# 11 impedance control: graded lab
# ---------------------------------------------------------------------------------------------
def lab_11():
    b = Builder("lab11", graded=True)
    b.md(rf'''
    # Lab 11 — Impedance control and variable impedance

    **Learning objectives.** After this lab you can

    1. compute the steady contact force of an impedance-controlled end-effector against a stiff
       environment (seed 001 {SEED}, §6.1, Fig 6.1);
    2. choose the damping for critical damping, and say what it does in contact;
    3. simulate the 1-D model with a fixed-step integrator;
    4. write the stiffness schedules of Table 6.1 and of eq 6.5 (with its ramp corrected);
    5. predict the force jump when the stiffness switches and the offsets under load;
    6. implement the settle counter (§3.3.5) and the incremental error (eq 3.7) of the handover task.

    **Robot.** The 1-D end-effector model of §6.1 and the Panda's handover task.

    **How this lab is graded.** 15 points. Write code between the marked lines, then run the test
    cell under it. Visible checks catch typos and shapes; more run at grading. Read
    `notebooks/11_impedance_control.ipynb` first.

    | question | points |
    |---|---|
    | 1 steady contact force | 2 |
    | 2 critical damping, and in contact | 1 + 1 |
    | 3 a fixed-step simulation | 2 |
    | 4 eq 6.5, corrected | 2 |
    | 5 Table 6.1 | 1 |
    | 6 force jump and z offset | 1 |
    | 7 settle counter | 2 |
    | 8 incremental error (eq 3.7) | 1 |
    | 9 reflection | 2 |
    ''')
    b.code(join(r'''
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from labkit import motion as lm
    from labkit.errors import InputError

    np.set_printoptions(precision=4, suppress=True)
    ''', RAISES_HELPER))
    b.md(r'''
    ## 1. Steady contact force (2 points)

    At rest in contact (Fig 6.1 c), the impedance spring $k$ (pulling to $x_d$) and the environment
    $k_e$ (at $x_e$) balance: $k(x_d - x) = k_e(x - x_e)$. Write `steady_force(k, k_e, x_d, x_e)` giving
    the contact force (N); when the target is not behind the wall ($x_d \le x_e$) there is no contact
    and the force is 0.
    ''')
    b.answer("steady_force", r'''
    def steady_force(k, k_e, x_d, x_e):
        """Steady contact force (N) of spring k to x_d against a wall k_e at x_e."""
        ### BEGIN SOLUTION
        return k * max(x_d - x_e, 0.0) * k_e / (k + k_e)
        ### END SOLUTION
    ''')
    b.test("test_steady_force", 2, r'''
    assert np.isclose(steady_force(300.0, 1e4, 0.07, 0.05), lm.steady_contact_force(300.0, 1e4, 0.07, 0.05))
    _r = lm.simulate_contact(1.0, lm.critical_damping(1.0, 300.0, 1e4), 300.0, 0.07, x_e=0.05, k_e=1e4, duration=3.0)
    assert np.isclose(steady_force(300.0, 1e4, 0.07, 0.05), _r.f[-1], rtol=1e-4), "compare with the simulation"
    ''', r'''
    rng = np.random.default_rng(1101)
    for _ in range(20):
        k, k_e = rng.uniform(50, 1000), 10 ** rng.uniform(2, 6)
        x_e, x_d = rng.uniform(-0.1, 0.1, 2)
        assert np.isclose(steady_force(k, k_e, x_d, x_e), lm.steady_contact_force(k, k_e, x_d, x_e))
    assert steady_force(300.0, 1e4, 0.02, 0.05) == 0, "no contact when the target is in front of the wall"
    assert np.isclose(steady_force(300.0, 1e12, 0.07, 0.05), 6.0), "a rigid wall: f = k (x_d - x_e)"
    ''')
    b.md(r'''
    ## 2. Critical damping (1 + 1 points)

    (a) Write `critical_b(m, k, k_e=0.0)`: the damping (N·s/m) that makes $m\ddot x + b\dot x + (k + k_e)x$
    critically damped (k_e = 0 for free motion).

    (b) Use it: with $m = 1$ kg, $k = 300$ N/m, $b$ tuned for *free* motion, what is the damping ratio
    $\zeta = b/(2\sqrt{m(k + k_e)})$ once in contact with $k_e = 2\cdot10^4$ N/m? Store it in `zeta_contact`.
    ''')
    b.answer("critical_b", r'''
    def critical_b(m, k, k_e=0.0):
        """Critical damping (N·s/m)."""
        ### BEGIN SOLUTION
        return 2.0 * np.sqrt(m * (k + k_e))
        ### END SOLUTION
    ''')
    b.test("test_critical_b", 1, r'''
    assert np.isclose(critical_b(1.0, 300.0), lm.critical_damping(1.0, 300.0))
    _r = lm.simulate_contact(1.0, critical_b(1.0, 300.0), 300.0, 1.0, duration=2.0)
    assert _r.x.max() <= 1.0 + 1e-9, "critical damping: no overshoot"
    ''', r'''
    rng = np.random.default_rng(1102)
    for _ in range(10):
        m, k, k_e = rng.uniform(0.2, 5), rng.uniform(10, 1000), rng.uniform(0, 1e5)
        assert np.isclose(critical_b(m, k, k_e), lm.critical_damping(m, k, k_e))
    ''')
    b.answer("zeta_contact", r'''
    ### BEGIN SOLUTION
    zeta_contact = critical_b(1.0, 300.0) / critical_b(1.0, 300.0, 2e4)
    ### END SOLUTION
    print("damping ratio in contact:", zeta_contact)
    ''')
    b.test("test_zeta_contact", 1, r'''
    assert 0 < zeta_contact < 1, "in contact the free-motion damping is not enough: underdamped"
    ''', r'''
    assert np.isclose(zeta_contact, lm.damping_ratio(1.0, lm.critical_damping(1.0, 300.0), 300.0, 2e4))
    ''')
    b.md(r'''
    ## 3. A fixed-step simulation (2 points)

    Simulate free motion (no wall) $m\ddot x = -k(x - x_d) - b\dot x$ from rest at $x = 0$ with
    **semi-implicit Euler** at step `dt`: $v_{k+1} = v_k + dt\,a_k$, then $x_{k+1} = x_k + dt\,v_{k+1}$.
    Return the positions at times $0, dt, \ldots, n\,dt$ with $n$ = `round(duration / dt)` (shape (n+1,)).
    Raise `InputError` for `dt <= 0`.
    ''')
    b.answer("simulate_1d", r'''
    def simulate_1d(m, b, k, x_d, duration=1.0, dt=1e-3):
        """Positions (n+1,) of the free 1-D impedance model by semi-implicit Euler."""
        ### BEGIN SOLUTION
        if not dt > 0:
            raise InputError(f"dt must be > 0 s; got {dt}")
        n = int(round(duration / dt))
        x, v = 0.0, 0.0
        out = np.empty(n + 1)
        out[0] = x
        for i in range(1, n + 1):
            a = (-k * (x - x_d) - b * v) / m
            v += dt * a
            x += dt * v
            out[i] = x
        return out
        ### END SOLUTION
    ''')
    b.test("test_simulate_1d", 2, r'''
    _x = simulate_1d(1.0, 20.0, 300.0, 0.1, duration=1.0, dt=1e-3)
    assert np.shape(_x) == (1001,)
    _ref = lm.simulate_contact(1.0, 20.0, 300.0, 0.1, duration=1.0)        # exact per step
    assert np.abs(_x - _ref.x).max() < 1e-3, "at 1 kHz semi-implicit Euler stays within 1 mm of the exact solution (10 cm step)"
    ''', r'''
    _x = simulate_1d(2.0, 10.0, 500.0, -0.2, duration=0.5, dt=1e-3)
    _v, _xx, _ref = 0.0, 0.0, [0.0]
    for _ in range(500):
        _v += 1e-3 * (-500.0 * (_xx + 0.2) - 10.0 * _v) / 2.0
        _xx += 1e-3 * _v
        _ref.append(_xx)
    assert np.allclose(_x, _ref, atol=1e-12), "semi-implicit Euler: velocity first, then position with the new velocity"
    expect_raises(InputError, simulate_1d, 1.0, 1.0, 1.0, 0.1, 1.0, 0.0)
    expect_raises(InputError, simulate_1d, 1.0, 1.0, 1.0, 0.1, 1.0, -1e-3)
    ''')
    b.md(r'''
    ## 4. The cleaning stiffness ramp (2 points)

    Seed 001 eq 6.5 prints
    $K_t = 150$ for $t < 10$ s, $150 + 0.375t$ for $10 \le t < 48$ s, $300$ for $48 \le t \le 60$ s.
    The text says the stiffness rises *linearly from 10 to 48 s* between the two levels. Check the printed
    middle piece at 10 s and at 48 s (it jumps at both), then write `cleaning_K(t)` with the ramp the text
    describes, for a float or an array of times (N/m).
    ''')
    b.answer("cleaning_K", r'''
    def cleaning_K(t):
        """Corrected eq 6.5: stiffness (N/m) at time(s) t (s)."""
        ### BEGIN SOLUTION
        t = np.asarray(t, dtype=float)
        return 150.0 + 150.0 * np.clip((t - 10.0) / 38.0, 0.0, 1.0)
        ### END SOLUTION
    ''')
    b.test("test_cleaning_K", 2, r'''
    assert np.isclose(cleaning_K(0.0), 150) and np.isclose(cleaning_K(60.0), 300)
    assert np.shape(cleaning_K(np.array([1.0, 2.0]))) == (2,)
    ''', r'''
    _t = np.array([0, 5, 10, 29, 47.9, 48, 55, 60.0])
    assert np.allclose(cleaning_K(_t), lm.cleaning_stiffness(_t))
    assert np.isclose(cleaning_K(29.0), 225.0)
    _tt = np.linspace(0, 60, 6001)
    assert np.abs(np.diff(cleaning_K(_tt))).max() < 0.05, "the corrected ramp is continuous"
    ''')
    b.md(r'''
    ## 5. Table 6.1 (1 point)

    Write `table61_K(step)` giving the translational stiffness (N/m) of a task step 1–7 of Table 6.1 with
    high/medium/low = 300/250/200 N/m (§6.4.2); raise `InputError` for a step outside 1–7.
    ''')
    b.answer("table61_K", r'''
    def table61_K(step):
        """Stiffness (N/m) of Table 6.1 step 1-7."""
        ### BEGIN SOLUTION
        levels = {1: 300.0, 2: 300.0, 3: 250.0, 4: 250.0, 5: 200.0, 6: 300.0, 7: 300.0}
        if step not in levels:
            raise InputError(f"Table 6.1 has steps 1-7; got {step!r}")
        return levels[step]
        ### END SOLUTION
    ''')
    b.test("test_table61_K", 1, r'''
    assert table61_K(1) == 300 and table61_K(5) == 200
    ''', r'''
    for s in range(1, 8):
        assert table61_K(s) == lm.stage_stiffness(s)
    expect_raises(InputError, table61_K, 0)
    expect_raises(InputError, table61_K, 8)
    ''')
    b.md(r'''
    ## 6. Force jump and z offset (1 point)

    (a) `force_jump(K_old, K_new, x_err)`: when the stiffness switches with position and velocity
    continuous, by how much (N, a magnitude) does the commanded force $F = -K\tilde x - B\dot x$ change?
    `x_err` is the error vector $\tilde x$ (m).
    (b) `z_offset(F_n, K)`: in the cleaning task, how far (m) above the desired z does the gripper sit
    when the box pushes back with $F_n$ (N) at stiffness $K$?
    ''')
    b.answer("jump_offset", r'''
    # define force_jump(K_old, K_new, x_err) -> N and z_offset(F_n, K) -> m
    ### BEGIN SOLUTION
    def force_jump(K_old, K_new, x_err):
        """|dF| (N) when K switches."""
        return abs(K_new - K_old) * float(np.linalg.norm(x_err))


    def z_offset(F_n, K):
        """Actual minus desired z (m) under the normal force F_n."""
        return F_n / K
    ### END SOLUTION
    ''')
    b.test("test_jump_offset", 1, r'''
    assert np.isclose(force_jump(300.0, 250.0, [0.003, 0.004, 0.0]), 0.25)
    _rc = lm.surface_cleaning(duration=12.0)
    assert np.isclose(z_offset(_rc.contact[-1, 2], _rc.K[-1]), _rc.x[-1, 2] - _rc.x_d[-1, 2], rtol=1e-3)
    ''', r'''
    _t = np.arange(0, 2, 1e-3)
    _xd = np.column_stack([0.2 * np.clip(_t, 0, 1), 0 * _t, 0 * _t])
    _K = np.where(_t < 0.5, 300.0, 200.0)
    _r = lm.track(_xd, _K)
    _j = 499
    _dF = np.linalg.norm(_r.force[_j + 1] - _r.force[_j])
    _pred = force_jump(300.0, 200.0, _r.x[_j + 1] - _xd[_j + 1])
    assert abs(_dF - _pred) < 0.02 * _pred + 0.01
    assert np.isclose(force_jump(200.0, 300.0, [0.0, -0.01, 0.0]), 1.0)
    ''')
    b.md(r'''
    ## 7. The settle counter (2 points)

    Seed 001 §3.3.5: a step ends only when the error has stayed under the threshold for 500 consecutive
    loops — a single loop over it starts the count again. Write `settle_index(errors, threshold, n)`:
    `errors` (T,) are error norms (m) loop by loop; return the index of the loop at which the counter first
    reaches `n`, or `-1` if it never does.
    ''')
    b.answer("settle_index", r'''
    def settle_index(errors, threshold, n=500):
        """First loop index where n consecutive errors < threshold have been seen, else -1."""
        ### BEGIN SOLUTION
        count = 0
        for i, e in enumerate(np.asarray(errors, dtype=float)):
            count = count + 1 if e < threshold else 0
            if count >= n:
                return i
        return -1
        ### END SOLUTION
    ''')
    b.test("test_settle_index", 2, r'''
    assert settle_index([0.1, 0.001, 0.001, 0.001], 0.01, n=3) == 3
    assert settle_index([0.001] * 10, 0.01, n=20) == -1
    ''', r'''
    def _ref(errors, threshold, n):
        c = lm.SettleCounter(threshold, n)
        for i, e in enumerate(errors):
            if c.update(e):
                return i
        return -1
    rng = np.random.default_rng(1107)
    for _ in range(30):
        e = np.abs(rng.normal(0, 0.01, 400)) * (rng.uniform(size=400) < 0.97)
        assert settle_index(e, 0.012, 25) == _ref(e, 0.012, 25)
    assert settle_index([0.001] * 4 + [0.5] + [0.001] * 4, 0.01, 5) == -1, "a spike restarts the count"
    assert settle_index([0.01] * 10, 0.01, 1) == -1, "strictly below the threshold"
    assert settle_index(np.full(600, 1e-4), 0.01) == 499
    ''')
    b.md(r'''
    ## 8. Incremental error (1 point)

    Eq 3.7: $\Delta X = \frac{C}{C_{max}}(X - X_d)$ with $C$ the loops since the step began, capped at
    $C_{max}$. Write `incremental(x, x_d, C, C_max)` for vectors `x`, `x_d`.
    ''')
    b.answer("incremental", r'''
    def incremental(x, x_d, C, C_max):
        """Eq 3.7 incremental error (same shape as x)."""
        ### BEGIN SOLUTION
        return min(C, C_max) / C_max * (np.asarray(x, dtype=float) - np.asarray(x_d, dtype=float))
        ### END SOLUTION
    ''')
    b.test("test_incremental", 1, r'''
    assert np.allclose(incremental([1.0, 0.0], [0.0, 0.0], 50, 100), [0.5, 0.0])
    ''', r'''
    rng = np.random.default_rng(1108)
    for C in (0, 1, 37, 100, 250):
        x, xd = rng.normal(size=3), rng.normal(size=3)
        assert np.allclose(incremental(x, xd, C, 100), lm.incremental_error(x, xd, C, 100))
    ''')
    b.md(r'''
    ## The handover, with your pieces' reference versions

    labkit's stage machine uses the same settle counter and eq 3.7. Run it and look at the stiffness by
    stage and the desired vs actual path; then answer the reflection.
    ''')
    b.code(r'''
    h = lm.simulate_handover(seed=1)
    fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    ax[0].plot(h.t, h.x_d[:, 2], "--", label="desired z"); ax[0].plot(h.t, h.x[:, 2], label="actual z"); ax[0].legend()
    ax[1].plot(h.t, h.K); ax[1].set_ylabel("K (N/m)"); ax[1].set_xlabel("t (s)")
    print("task time:", h.t[-1], "s; largest |actual - desired| while holding the fruit:",
          np.abs(h.x - h.x_d)[h.holding].max(axis=0))
    ''')
    b.md(r'''
    ## 9. Reflection (2 points, graded by hand)

    In three to five sentences: Table 6.1 lowers the stiffness from 300 to 200 N/m when the robot
    interacts with a human. Using your answers above, what does that buy (force on the hand for a given
    position error) and what does it cost (error under a payload, like the fruit's weight)? Why does the
    thesis need the settle counter rather than "error below threshold once"?
    ''')
    b.written("reflection", 2, r'''
    The force the arm can exert for a given position error is $K\tilde x$: at 200 N/m a 2 cm disagreement
    with the hand pushes with 4 N instead of 6 N, and any contact is softer (the series-spring force
    $k k_e/(k+k_e)(x_d - x_e)$ falls with $k$), which is safer. The price is accuracy under load: the
    fruit's weight $mg$ makes a steady sag of $mg/K$ (1.5 N gives 7.5 mm at 200 N/m, 5 mm at 300 N/m), and
    tracking a moving hand lags more. The settle counter requires the error to stay small for 500 loops
    so that a transient pass through the target while overshooting, oscillating after a switch or
    being bumped does not count as "arrived"; a single sample under the threshold would trigger the next
    step (grasp, release) too early.
    ''')
    return b


LABS = {
    "notebooks/10_movement_primitives.ipynb": tutorial_10,
    "notebooks/11_impedance_control.ipynb": tutorial_11,
    "solutions/lab10_dmp.ipynb": lab_10,
    "solutions/lab11_impedance.ipynb": lab_11,
}


def main(argv):
    return _ml.write_or_check(LABS, argv, "make_motion_labs.py")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
