"""The visible checks of labs 01-04 name the quantity that is wrong, and only that one.

Each slip below is a mistake students make (arguments swapped, degrees for radians, a transpose, a row
for a column, a sign), written as a crafted answer: the answer cell's solution region replaced by the
slip. The lab's visible test cell (as the exercise has it: hidden tests removed) must then fail with an
AssertionError whose message names the wrong quantity (every phrase of ``names``) and none of the
quantities that are still right (``not_blamed``). One kernel per lab: the solution runs once, then
for each slip the slipped answer, its test, and the right answer again.
"""

import textwrap
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
from nbclient import NotebookClient  # noqa: E402

from labkit.grading import core  # noqa: E402
from labkit.grading.assign import exercise_cell  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

# lab -> [(slip, answer grade_id, body of its solution region, test grade_id, names, not_blamed)]
SLIPS = {
    "lab01_frames_dh": [
        ("translation not rotated", "invert_transform", """
            T = np.asarray(T, dtype=float)
            out = np.eye(4)
            out[:3, :3] = T[:3, :3].T
            out[:3, 3] = -T[:3, 3]
            return out
         """, "test_invert_transform", ["translation Ti[:3, 3]", "-p"], ["rotation block"]),
        ("rotation not transposed", "invert_transform", """
            T = np.asarray(T, dtype=float)
            out = np.eye(4)
            out[:3, :3] = T[:3, :3]
            out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
            return out
         """, "test_invert_transform", ["rotation block Ti[:3, :3]", "transpose"], ["translation"]),
        ("sign of one DH entry", "dh_transform", """
            th = np.asarray(theta, dtype=float)
            ct, st = np.cos(th), np.sin(th)
            ca, sa = np.cos(alpha), np.sin(alpha)
            A = np.zeros(th.shape + (4, 4))
            A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
            A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, ct * sa, a * st
            A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
            A[..., 3, 3] = 1.0
            return A
         """, "test_dh_transform", ["A[1, 2]", "-cos(theta) sin(alpha)"], ["A[0, 0]", "A[0, 1]", "A[2, 3]"]),
        ("quaternion w last", "euler_to_quat", """
            from scipy.spatial.transform import Rotation
            return Rotation.from_euler("xyz", angles).as_quat()
         """, "test_euler_to_quat", ["(x, y, z, w)", "w first"], ["half angles"]),
        ("DH twist in degrees", "desktop_dh_table", """
            DESKTOP_DH = np.array([[0.103, 0.0, -90.0, 0.0], [0.0, 0.140, 0.0, -90.0],
                                   [0.0, 0.160, 0.0, 0.0], [0.0, 0.070, 0.0, 0.0]])
         """, "test_desktop_dh_table", ["alpha", "offset", "radians"], ["metres"]),
    ],
    "lab02_inverse_kinematics": [
        ("arctan2(x, y)", "wrist_point", """
            p = np.asarray(p, dtype=float)
            x, y, z = p[..., 0], p[..., 1], p[..., 2]
            return np.arctan2(x, y), np.hypot(x, y) - a3, z - d1
         """, "test_wrist_point", ["theta1", "arctan2(y, x)"], ["x1", "z1"]),
        ("z1 from the table", "wrist_point", """
            p = np.asarray(p, dtype=float)
            x, y, z = p[..., 0], p[..., 1], p[..., 2]
            return np.arctan2(y, x), np.hypot(x, y) - a3, z
         """, "test_wrist_point", ["z1", "z - d1"], ["theta1", "x1 should"]),
        ("theta3 without pi -", "geometric_ik", """
            p = np.asarray(p, dtype=float)
            theta1 = np.arctan2(p[1], p[0])
            x1, z1 = np.hypot(p[0], p[1]) - a3, p[2] - d1
            D2 = x1 ** 2 + z1 ** 2
            D = np.sqrt(D2)
            if D > a1 + a2 + 1e-9 or D < abs(a1 - a2) - 1e-9:
                raise UnreachableError("out of reach")
            th_aoc = np.arctan2(z1, x1)
            th_boa = np.arccos((a1 ** 2 + D2 - a2 ** 2) / (2 * a1 * D))
            th_oba = np.arccos((a1 ** 2 + a2 ** 2 - D2) / (2 * a1 * a2))
            theta2 = np.pi / 2 - th_aoc - th_boa
            theta3 = th_oba
            return np.array([theta1, theta2, theta3, np.pi / 2 - theta2 - theta3])
         """, "test_geometric_ik", ["theta3: eqs 12 and 14"], ["theta1:", "theta2:"]),
        ("qlim row for a column", "check_limits", """
            q = np.asarray(q, dtype=float)
            qlim = np.asarray(qlim, dtype=float)
            for j, v in enumerate(q):
                lo, hi = qlim[j][0], qlim[j][1]
                if v < lo or v > hi:
                    raise JointLimitError(f"joint {j + 1} ({names[j]}) out of range", joint=j, value=float(v),
                                          qlim=(float(lo), float(hi)))
         """, "test_check_limits", ["qlim[0, j]", "row 0 the lows"], ["joint=", "'base'"]),
        ("joint counted from 1", "check_limits", """
            q = np.asarray(q, dtype=float)
            qlim = np.asarray(qlim, dtype=float)
            for j, (v, lo, hi) in enumerate(zip(q, qlim[0], qlim[1])):
                if v < lo or v > hi:
                    raise JointLimitError(f"joint {j + 1} ({names[j]}) out of range", joint=j + 1, value=float(v),
                                          qlim=(float(lo), float(hi)))
         """, "test_check_limits", ["joint should be 0", "got joint=1"], ["qlim[0, j]", "'base', got"]),
    ],
    "lab03_parallel_scara": [
        ("right motor at -e", "scara_ik", """
            p = np.asarray(p, dtype=float)
            x, y = p[..., 0], p[..., 1]
            rR, rL = np.hypot(x + e, y), np.hypot(x + e, y)
            cR = np.clip((rR ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rR), -1, 1)
            cL = np.clip((rL ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rL), -1, 1)
            return np.stack([np.arctan2(y, x + e) + np.arccos(cL), np.arctan2(y, x + e) - np.arccos(cR)], axis=-1)
         """, "test_scara_ik", ["phi_R", "(x - e, y)"], ["phi_L"]),
        ("phi_R and phi_L swapped", "scara_ik", """
            p = np.asarray(p, dtype=float)
            x, y = p[..., 0], p[..., 1]
            rR, rL = np.hypot(x - e, y), np.hypot(x + e, y)
            cR = np.clip((rR ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rR), -1, 1)
            cL = np.clip((rL ** 2 + l1 ** 2 - l2 ** 2) / (2 * l1 * rL), -1, 1)
            return np.stack([np.arctan2(y, x - e) - np.arccos(cR), np.arctan2(y, x + e) + np.arccos(cL)], axis=-1)
         """, "test_scara_ik", ["[phi_R, phi_L]", "phi_L first"], ["r_R ="]),
        ("elbow_R with the wrong sign", "margins", """
            phi = np.asarray(phi, dtype=float)
            return {"distal": np.pi - gamma_L - gamma_R,
                    "elbow_L": gamma_L + np.pi - phi[..., 0],
                    "elbow_R": gamma_R - phi[..., 1]}
         """, "test_margins", ["elbow_R", "gamma_R + phi_R"], ["elbow_L", "distal"]),
        ("A transposed", "loop_matrices", """
            phi = np.asarray(phi, dtype=float)
            AL, AR = s.elbows(phi)
            P = s.fkine(phi)
            uL, uR = P - AL, P - AR
            dAL = L1 * np.array([-np.sin(phi[0]), np.cos(phi[0])])
            dAR = L1 * np.array([-np.sin(phi[1]), np.cos(phi[1])])
            return np.array([uL, uR]).T, np.diag([uL @ dAL, uR @ dAR])
         """, "test_loop_matrices", ["A is transposed", "rows"], ["B's diagonal"]),
    ],
    "lab04_steppers_gpio": [
        ("MS3 first", "q1-answer", """
            table = {1: (0, 0, 0), 2: (0, 0, 1), 4: (0, 1, 0), 8: (0, 1, 1), 16: (1, 1, 1)}
            if microsteps not in table:
                raise ValueError(f"microsteps = {microsteps!r}; allowed: 1, 2, 4, 8, 16")
            return table[microsteps]
         """, "q1-tests", ["ms_levels(2)", "MS1 first", "(MS3, MS2, MS1)"], ["ms_levels(1)", "ms_levels(16)"]),
        ("gear ratio divided", "q2-answer", """
            return int(round(angle_deg / 360.0 * steps_per_rev * microsteps / gear_ratio))
         """, "q2-tests", ["gear_ratio", "multiplies"], ["microsteps (", "radians"]),
        ("angle taken as radians", "q2-answer", """
            return int(round(angle_deg / (2 * np.pi) * steps_per_rev * microsteps * gear_ratio))
         """, "q2-tests", ["angle_deg", "degrees", "360"], ["gear_ratio"]),
        ("axes swapped", "q4-answer", """
            n = max(steps_a, steps_b)

            def ticks(d):
                if d == 0:
                    return []
                if d == 1:
                    return [n - 1]
                return [(2 * j * (n - 1) + (d - 1)) // (2 * (d - 1)) for j in range(d)]
            return ticks(steps_b), ticks(steps_a)
         """, "q4-tests", ["(ticks of B, ticks of A)", "A's first"], ["round(j (n - 1)"]),
    ],
}


def _with_region(source, body):
    """``source`` with its first solution region replaced by ``body`` (indented like the region); a second
    region (lab 04's angle_for_steps) keeps the solution."""
    lines = source.split("\n")
    b = next(i for i, line in enumerate(lines) if core.BEGIN_SOLUTION in line)
    e = next(i for i, line in enumerate(lines) if core.END_SOLUTION in line)
    indent = lines[b][: len(lines[b]) - len(lines[b].lstrip())]
    new = textwrap.indent(textwrap.dedent(body).strip("\n"), indent).split("\n")
    return "\n".join(lines[:b] + new + lines[e + 1:])


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """``{lab: {slip: (test cell's error outputs)}}``, one kernel per lab."""
    out = {}
    for lab, slips in SLIPS.items():
        path = ROOT / "solutions" / f"{lab}.ipynb"
        sol = nbformat.read(path, as_version=4)
        by = {core.grade_id(c): c for c in sol.cells}
        last = max(sol.cells.index(by[t]) for _, _, _, t, _, _ in slips)
        nb = nbformat.v4.new_notebook(metadata=sol.metadata)
        nb.cells = [c for c in sol.cells[: last + 1] if c.cell_type == "code"]
        where = {}
        for name, answer, body, test, _, _ in slips:
            nb.cells.append(nbformat.v4.new_code_cell(_with_region(by[answer].source, body)))
            nb.cells.append(nbformat.v4.new_code_cell(exercise_cell(by[test]).source))  # the visible checks
            where[name] = len(nb.cells) - 1
            nb.cells.append(nbformat.v4.new_code_cell(by[answer].source))  # the right answer again
        NotebookClient(nb, timeout=120, kernel_name="python3", allow_errors=True,
                       resources={"metadata": {"path": str(path.parent)}}).execute()
        out[lab] = {name: ([o for o in nb.cells[i - 1].outputs if o.output_type == "error"],
                           [o for o in nb.cells[i].outputs if o.output_type == "error"])
                    for name, i in where.items()}
    return out


CASES = [(lab, *slip) for lab, slips in SLIPS.items() for slip in slips]


@pytest.mark.parametrize("lab, name, answer, body, test, names, not_blamed", CASES,
                         ids=[f"{c[0][:5]}-{c[1]}" for c in CASES])
def test_a_slip_gets_a_message_naming_what_is_wrong(ran, lab, name, answer, body, test, names, not_blamed):
    answer_errors, errors = ran[lab][name]
    assert not answer_errors, f"the slipped answer itself failed to run: {answer_errors[0]['evalue']}"
    assert errors, f"{test} passed with the slip '{name}' in {answer}"
    err = errors[0]
    assert err["ename"] == "AssertionError", f"{test} failed with {err['ename']}: {err['evalue']}, not a check"
    message = err["evalue"]
    for phrase in names:
        assert phrase in message, f"the message for '{name}' does not say {phrase!r}:\n{message}"
    for phrase in not_blamed:
        assert phrase not in message, f"the message for '{name}' blames {phrase!r}, which was right:\n{message}"


def test_every_lab_has_two_slips():
    assert all(len(slips) >= 2 for slips in SLIPS.values()) and len(SLIPS) == 4
