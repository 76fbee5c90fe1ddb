"""The desktop arm's printed parts (labkit.maker.cad_arm + hardware/desktop_arm/cad/arm.scad).

The STL files are exported with openscad and measured from the mesh (``tests/mesh_helpers.py``:
slices, hole centroids, circle fits): the joint axes of every link lie the model's DH distances
apart, the shoulder axis sits d1 above the table once the turret rests on the base's bearing,
the gearmotor holes are the bought part's pattern, and an arm assembled from the measured parts
(the parallelograms solved as four-bar linkages) puts its gripper centre where
``DesktopArm.fkine`` does. openscad (tools/system-deps.sh) and trimesh (extra ``dev``) missing:
the mesh tests skip, or fail under CI (env CI=true).
"""

import math
import os
import re
from pathlib import Path

import mesh_helpers as mh
import numpy as np
import pytest
from scipy.optimize import newton

from labkit.errors import ConfigError, InputError
from labkit.maker import cad_arm
from labkit.maker.openscad import find_openscad
from labkit.robots import DesktopArm, ParallelScara

ROOT = Path(__file__).resolve().parents[1]
TOL = 0.1   # mm
HW = cad_arm.HARDWARE


def _need(ok, what):
    if not ok:
        if os.environ.get("CI"):
            pytest.fail(f"CI=true but {what} (tools/system-deps.sh, extra 'dev')")
        pytest.skip(f"{what} (tools/system-deps.sh, extra 'dev')")


@pytest.fixture(scope="module")
def trimesh():
    try:
        import trimesh
    except ImportError:
        trimesh = None
    _need(trimesh is not None, "trimesh is not installed")
    return trimesh


@pytest.fixture(scope="module")
def stls(tmp_path_factory, trimesh):
    _need(find_openscad(), "openscad is not installed")
    out = tmp_path_factory.mktemp("arm_stl")
    return {k: trimesh.load(p, force="mesh") for k, p in cad_arm.export_parts(out).items()}


def _mm(model):
    return {k: getattr(model, k) * 1000 for k in ("d1", "a1", "a2", "a3")}


def _d_hole_centre(trimesh, mesh, z, axis="z"):
    """Axis of the D-shaped shaft hole in the slice: the centre of its round part."""
    found = [(c, r) for _, _, P in mh.holes(trimesh, mesh, z, axis) for c, r, _ in mh.arcs(P)
             if abs(2 * r - HW["shaft_d"] - HW["fit_hole"]) < 0.05]
    assert len(found) == 1, f"expected one D-shaped shaft hole, found {len(found)}"
    return found[0][0]


def _pattern(trimesh, mesh, z, centre, mount, axis="z"):
    """The gearmotor screw holes around ``centre``: their distances from it and their spacing."""
    m = cad_arm.MOUNTS[mount]
    holes = [c for c in mh.circle_holes(trimesh, mesh, z, m["mount_hole_d"], axis)
             if np.linalg.norm(c - centre) < m["mount_pcd"] / 2 + 2]
    assert len(holes) == 4, f"expected 4 screw holes around the motor axis, found {len(holes)}"
    holes = sorted(holes, key=lambda c: math.atan2(*(c - centre)[::-1]))
    radii = [np.linalg.norm(c - centre) for c in holes]
    sides = [np.linalg.norm(holes[i] - holes[i - 1]) for i in range(4)]
    return radii, sides


# -- the parameter file ----------------------------------------------------------------------------

def test_committed_params_file_is_the_generated_one():
    committed = (ROOT / "hardware" / "desktop_arm" / "cad" / "params.scad").read_text()
    assert committed == cad_arm.params_scad(), ("hardware/desktop_arm/cad/params.scad is stale: "
                                                "run labkit cad desktop_arm --params")


def test_params_follow_the_model_and_the_config():
    m = DesktopArm(d1=0.110, a1=0.150, a2=0.170, a3=0.080)
    p = cad_arm.arm_params(model=m)
    assert [p[k] for k in ("d1", "a1", "a2", "a3")] == pytest.approx([110, 150, 170, 80])
    assert p["z_floor_top"] - cad_arm.arm_params()["z_floor_top"] == pytest.approx(7)   # the stack follows d1
    assert p["home_q"] == pytest.approx([0, 45, 75])                # hardware/desktop_arm.toml home_deg
    # the rod pivots: perpendicular to the middle of each link's directions over the model's ranges
    lo, hi = np.degrees(m.qlim)
    assert p["p1_deg"] == pytest.approx(90 + (90 - (lo[1] + hi[1]) / 2))
    s = (max(lo[1] + lo[2], 90 - hi[3]), min(hi[1] + hi[2], 90 - lo[3]))   # theta2 + theta3 with theta4 in range
    assert p["p2_deg"] == pytest.approx(90 + (90 - sum(s) / 2))
    assert np.hypot(*p["p1"]) == pytest.approx(HW["pivot_r"])


def test_bad_input_is_refused_with_the_allowed_values():
    with pytest.raises(InputError, match="unknown CAD parameter.*motor_length.*allowed:.*motor_len"):
        cad_arm.arm_params(motor_length=48)
    with pytest.raises(InputError, match="motor_len = 'long' must be a finite number"):
        cad_arm.arm_params(motor_len="long")
    with pytest.raises(InputError, match="mount = 'nema23'; allowed: planetary, nema17"):
        cad_arm.arm_params(mount="nema23")
    with pytest.raises(InputError, match="must be a labkit.robots.DesktopArm; got ParallelScara"):
        cad_arm.arm_params(model=ParallelScara())
    with pytest.raises(ConfigError, match="model = 'parallel_scara' is not a desktop arm"):
        cad_arm.arm_params(config="parallel_scara")
    with pytest.raises(InputError, match=r"the base motor \(gearbox 30 \+ body 48 mm\) does not fit under the deck"):
        cad_arm.arm_params(motor_len=48)
    with pytest.raises(InputError, match="shaft reaches only 8.5 mm into its hub"):
        cad_arm.arm_params(shaft_len=15)
    with pytest.raises(InputError, match="a3 = 20 mm is too short for the gripper tab"):
        cad_arm.arm_params(model=DesktopArm(a3=0.020))
    with pytest.raises(InputError, match=r"unknown part\(s\) wheel; allowed: base, turret, "):
        cad_arm.export_parts("unused", parts=["wheel"])


# -- the meshes ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", list(cad_arm.PARTS))
def test_each_part_is_a_closed_solid(stls, name):
    mesh = stls[name]
    assert mesh.is_watertight, f"{name}.stl has open edges"
    assert mesh.is_winding_consistent and mesh.is_volume and mesh.volume > 0


def _links(stls, trimesh):
    """Every joint axis and pivot measured from the meshes, mm: lengths along the links, offsets (x, z)."""
    p = cad_arm.arm_params()
    y_slab = (p["y_slab_in"] + p["y_slab_out"]) / 2
    out = {}
    # upper arm: shoulder D-hub to elbow gearmotor on the drive plate; shoulder bolt to elbow 608ZZ on the idler
    drive, idler = stls["upper_arm_drive"], stls["upper_arm_idler"]
    shoulder = _d_hole_centre(trimesh, drive, p["plate_t"] / 2)
    (elbow,) = mh.circle_holes(trimesh, drive, p["plate_t"] / 2, HW["shaft_d"] + 2)
    out["a1_drive"] = np.linalg.norm(elbow - shoulder)
    out["drive_pattern"] = _pattern(trimesh, drive, p["plate_t"] / 2, elbow, "planetary")
    (s_bolt,) = mh.circle_holes(trimesh, idler, HW["bearing_w"] / 2, HW["m8_clear_d"])
    (e_bore,) = mh.circle_holes(trimesh, idler, HW["bearing_w"] / 2, HW["bearing_od"] + HW["fit_press"])
    out["a1_idler"] = np.linalg.norm(e_bore - s_bolt)
    # forearm: elbow and wrist bolt holes, cut between the D-hub's floor and the nut trap
    fore = stls["forearm"]
    bolts = mh.circle_holes(trimesh, fore, p["dbore_depth"] + 1, HW["m8_clear_d"])
    assert len(bolts) == 2
    out["a2"] = np.linalg.norm(bolts[1] - bolts[0])
    d_axis = _d_hole_centre(trimesh, fore, p["dbore_depth"] - 1.5)     # above the grub screw
    out["forearm_coaxial"] = min(np.linalg.norm(d_axis - b) for b in bolts)
    for rod in ("rod_upper", "rod_fore"):
        ends = mh.circle_holes(trimesh, stls[rod], HW["rod_bearing_w"] / 2, HW["rod_bearing_od"] + HW["fit_press"])
        assert len(ends) == 2
        out[rod] = np.linalg.norm(ends[1] - ends[0])
    # turret (robot frame): cheek A's gearmotor axis, cheek B's bearing and rod 1's fixed pivot, the base hub
    turret = stls["turret"]
    y_a = (p["y_cheek_a_in"] + p["y_cheek_a_out"]) / 2
    (axis_a,) = mh.circle_holes(trimesh, turret, y_a, HW["shaft_d"] + 2, axis="y")
    out["shoulder_xz"] = axis_a
    out["cheek_pattern"] = _pattern(trimesh, turret, y_a, axis_a, "planetary", axis="y")
    (axis_b,) = mh.circle_holes(trimesh, turret, y_slab, HW["bearing_od"] + HW["fit_press"], axis="y")
    out["shoulder_b_xz"] = axis_b
    (f_pivot,) = mh.circle_holes(trimesh, turret, y_slab, HW["m3_clear_d"], axis="y")
    out["p1_turret"] = f_pivot - axis_b
    out["turret_hub_xy"] = _d_hole_centre(trimesh, turret, (p["z_floor_bot"] + p["z_floor_top"]) / 2)
    # rocker and gripper link (robot-oriented): the bearing on the origin, the pivots around it
    rk, gl = stls["rocker"], stls["gripper_link"]
    (rk_axis,) = mh.circle_holes(trimesh, rk, y_slab, HW["bearing_od"] + HW["fit_press"], axis="y")
    piv = mh.circle_holes(trimesh, rk, y_slab, HW["m3_clear_d"], axis="y")
    assert len(piv) == 2
    piv = sorted((c - rk_axis for c in piv), key=lambda v: -v[0])     # p2 (up) has the larger x here
    out["p2_rocker"], out["p1_rocker"] = piv
    (gl_axis,) = mh.circle_holes(trimesh, gl, y_slab, HW["bearing_od"] + HW["fit_press"], axis="y")
    (gl_piv,) = mh.circle_holes(trimesh, gl, y_slab, HW["m3_clear_d"], axis="y")
    out["p2_gripper"] = gl_piv - gl_axis
    (mark,) = mh.circle_holes(trimesh, gl, p["claw_drop"] + p["tab_t"] / 2, HW["mark_d"])
    out["mark_xy"] = mark - [gl_axis[0], 0]             # the gripper centre mark: x from the wrist axis, and y
    return out


def test_link_axes_are_the_dh_lengths(stls, trimesh):
    dh = _mm(DesktopArm())
    m = _links(stls, trimesh)
    for key, want in (("a1_drive", dh["a1"]), ("a1_idler", dh["a1"]), ("a2", dh["a2"]),
                      ("rod_upper", dh["a1"]), ("rod_fore", dh["a2"])):
        assert abs(m[key] - want) < TOL, f"{key}: {m[key]:.3f} mm, model {want} mm"
    assert m["forearm_coaxial"] < TOL                     # the elbow's D-hub and its bolt share one axis
    assert m["shoulder_xz"] == pytest.approx([0, dh["d1"]], abs=TOL)       # cheek A: on the base axis, d1 up
    assert m["shoulder_b_xz"] == pytest.approx([0, dh["d1"]], abs=TOL)     # cheek B: the same axis
    assert m["turret_hub_xy"] == pytest.approx([0, 0], abs=TOL)            # the base shaft on the base axis
    assert m["mark_xy"] == pytest.approx([dh["a3"], 0], abs=TOL)           # gripper centre: a3 ahead, on y = 0
    # the parallelograms: each rod's two pivots sit at the same offset from their joint axes
    assert m["p1_turret"] == pytest.approx(m["p1_rocker"], abs=TOL)
    assert m["p2_rocker"] == pytest.approx(m["p2_gripper"], abs=TOL)


def test_gearmotor_holes_are_the_bought_parts_pattern(stls, trimesh, tmp_path):
    pcd = cad_arm.MOUNTS["planetary"]["mount_pcd"]
    m = _links(stls, trimesh)
    for key in ("drive_pattern", "cheek_pattern"):
        radii, sides = m[key]
        assert np.allclose(radii, pcd / 2, atol=TOL), f"{key}: holes at {radii} mm from the axis, want {pcd / 2}"
        assert np.allclose(sides, pcd / math.sqrt(2), atol=TOL)
    p = cad_arm.arm_params()
    base = stls["base"]
    z = p["z_face"] + (p["pilot_h"] + 0.2 + p["deck_t"] - p["mount_csk_d"] / 2 + p["mount_hole_d"] / 2) / 2
    (shaft,) = mh.circle_holes(trimesh, base, z, HW["shaft_d"] + 2)
    assert shaft == pytest.approx([0, 0], abs=TOL)
    radii, sides = _pattern(trimesh, base, z, shaft, "planetary")
    assert np.allclose(radii, pcd / 2, atol=TOL) and np.allclose(sides, pcd / math.sqrt(2), atol=TOL)
    # a plain NEMA-17 face instead: 4 x M3 on a 31 mm square
    files = cad_arm.export_parts(tmp_path, ["upper_arm_drive"], params=cad_arm.arm_params(mount="nema17"))
    mesh = trimesh.load(files["upper_arm_drive"], force="mesh")
    (elbow,) = mh.circle_holes(trimesh, mesh, HW["plate_t"] / 2, HW["shaft_d"] + 2)
    _, sides = _pattern(trimesh, mesh, HW["plate_t"] / 2, elbow, "nema17")
    assert np.allclose(sides, 31.0, atol=TOL)


def test_the_turret_on_the_base_puts_the_shoulder_d1_above_the_table(stls, trimesh):
    p = cad_arm.arm_params()
    base, turret = stls["base"], stls["turret"]
    assert base.bounds[0, 2] == pytest.approx(0, abs=1e-9)          # the base stands on the table

    def faces(mesh, sign, r0, r1):   # z of the horizontal faces facing up (+1) / down (-1) at radius r0..r1
        c = mesh.triangles_center
        r = np.hypot(c[:, 0], c[:, 1])
        k = (sign * mesh.face_normals[:, 2] > 0.99) & (r > r0) & (r < r1)
        return np.unique(np.round(c[k, 2], 6))

    bore, od, w = HW["base_bearing_bore"], HW["base_bearing_od"], HW["base_bearing_w"]
    (seat,) = faces(base, 1, bore / 2 + 0.2, bore / 2 + 2)        # the inner ring rests here
    land = faces(turret, -1, od / 2 - 2.4, od / 2 - 0.2).min()    # the outer ring's top touches here
    assert land - seat == pytest.approx(w, abs=1e-6)               # the 6809 between them
    # bearing fits, measured: the neck through the inner ring, the skirt round the outer ring
    z = seat + w / 2
    neck = max((a for _, _, P in mh.outlines(trimesh, base, z) for a in mh.arcs(P)), key=lambda a: a[1])
    skirt = min((a for _, _, P in mh.outlines(trimesh, turret, z) for a in mh.arcs(P)), key=lambda a: a[1])
    assert neck[0] == pytest.approx([0, 0], abs=TOL) and skirt[0] == pytest.approx([0, 0], abs=TOL)
    assert 0 <= 2 * neck[1] - bore <= 0.15 and 0 <= 2 * skirt[1] - od <= 0.15
    # and the turret's cheeks hold the shoulder axis d1 above the table (the frame both are exported in)
    m = _links(stls, trimesh)
    assert abs(m["shoulder_xz"][1] - DesktopArm().d1 * 1000) < TOL
    # the base gearmotor fits under the deck: its face is the deck's underside
    assert p["z_face"] - HW["gearbox_len_base"] - HW["motor_len"] >= HW["foot_clear"]


def test_an_arm_built_from_the_measured_parts_reaches_where_fkine_says(stls, trimesh):
    model = DesktopArm()
    m = _links(stls, trimesh)
    a1 = (m["a1_drive"] + m["a1_idler"]) / 2
    S = m["shoulder_xz"]

    def rot(v, ang):
        c, s = math.cos(ang), math.sin(ang)
        return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])

    def rod_angle(A, pa, B, pb, length):
        """Turn of the part at B that closes the four-bar: |B + rot(pb) - (A + pa)| = length."""
        return newton(lambda t: np.linalg.norm(B + rot(pb, t) - A - pa) - length, 0.0, tol=1e-12)

    rng = np.random.default_rng(23)
    lo, hi = model.qlim
    worst = 0.0
    for _ in range(50):
        t2 = rng.uniform(lo[1], hi[1])
        s = rng.uniform(max(lo[1] + lo[2], math.radians(10)), min(hi[1] + hi[2], math.radians(165)))
        t3 = s - t2
        if not lo[2] <= t3 <= hi[2]:
            continue
        E = S + a1 * np.array([math.sin(t2), math.cos(t2)])
        W = E + m["a2"] * np.array([math.sin(s), math.cos(s)])
        psi = rod_angle(S, m["p1_turret"], E, m["p1_rocker"], m["rod_upper"])       # the rocker's turn
        R2 = E + rot(m["p2_rocker"], psi)
        chi = rod_angle(R2, np.zeros(2), W, m["p2_gripper"], m["rod_fore"])          # the gripper link's turn
        tcp = W + rot([m["mark_xy"][0], 0.0], chi)
        want = model.fkine([0.0, t2, t3, math.pi / 2 - s])[:3, 3] * 1000
        worst = max(worst, float(np.abs(tcp - want[[0, 2]]).max()))
        assert abs(want[1]) < 1e-9
        assert abs(chi) * math.degrees(1) < 0.1, f"the gripper link tilts {math.degrees(chi):.3f} deg"
    assert worst < TOL, f"the measured arm's gripper centre is up to {worst:.3f} mm off the model's"


def test_a_changed_model_changes_the_print(tmp_path, trimesh):
    _need(find_openscad(), "openscad is not installed")
    model = DesktopArm(a1=0.150, a2=0.175)
    files = cad_arm.export_parts(tmp_path, ["rod_upper", "rod_fore"], params=cad_arm.arm_params(model=model))
    for name, length in (("rod_upper", model.a1), ("rod_fore", model.a2)):
        mesh = trimesh.load(files[name], force="mesh")
        ends = mh.circle_holes(trimesh, mesh, HW["rod_bearing_w"] / 2, HW["rod_bearing_od"] + HW["fit_press"])
        assert abs(np.linalg.norm(ends[1] - ends[0]) - length * 1000) < TOL


def test_assembly_preview_png(tmp_path):
    import shutil
    import struct

    import cv2

    _need(find_openscad(), "openscad is not installed")
    _need(os.environ.get("DISPLAY") or shutil.which("xvfb-run"), "no display and no xvfb-run")
    png = cad_arm.render_preview(tmp_path / "arm.png", imgsize=(480, 360))
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", data[16:24]) == (480, 360)
    img = cv2.imread(str(png))
    assert len(np.unique(img.reshape(-1, 3) // 32, axis=0)) > 8, "the preview is (almost) one colour"


# -- the README ----------------------------------------------------------------------------------------

def test_readme_bom_is_the_generated_one():
    text = (ROOT / "hardware" / "desktop_arm" / "README.md").read_text()
    m = re.search(r"<!-- cad-bom -->\n(.*?)\n<!-- /cad-bom -->", text, re.DOTALL)
    assert m, "hardware/desktop_arm/README.md lacks the <!-- cad-bom --> table"
    assert m.group(1).strip() == cad_arm.bom_markdown(), "README's bought-parts table is stale (--bom)"
    for name in cad_arm.PARTS:
        assert f"`{name}.stl`" in text, f"README's parts table lacks {name}.stl"
