"""The parallel SCARA's printed parts (labkit.maker.cad + hardware/parallel_scara/cad/scara.scad).

The STL files are exported with openscad and measured from the mesh: each is closed, and the
hole centres of every link (found by slicing the mesh and taking the centroid of each hole's
outline, ``tests/mesh_helpers.py``) lie the model's link length apart; the board locator puts the
checkerboard where the calibration assumes it and the homing jig holds the TCP at the runtime's home. openscad (tools/system-deps.sh) and trimesh (extra
``dev``) missing: the mesh tests skip, or fail under CI (env CI=true).
"""

import os
import re
import shutil
import struct
from pathlib import Path

import mesh_helpers as mh
import numpy as np
import pytest

from labkit.errors import ConfigError, InputError
from labkit.maker import cad
from labkit.maker.openscad import find_openscad
from labkit.robots import DESKTOP_ARM, ParallelScara, desktop_arm

ROOT = Path(__file__).resolve().parents[1]
TOL = 0.1   # mm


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
    out = tmp_path_factory.mktemp("stl")
    return {k: trimesh.load(p, force="mesh") for k, p in cad.export_parts(out).items()}


def _holes(trimesh, mesh, z):
    return mh.holes(trimesh, mesh, z)


def _circle_holes(trimesh, mesh, z, d):
    return mh.circle_holes(trimesh, mesh, z, d)


# -- the parameter file ----------------------------------------------------------------------------

def test_committed_params_file_is_the_generated_one():
    committed = (ROOT / "hardware" / "parallel_scara" / "cad" / "params.scad").read_text()
    assert committed == cad.params_scad(), ("hardware/parallel_scara/cad/params.scad is stale: "
                                            "run python -m labkit.maker.cad --params")


def test_params_follow_the_model_config_and_camera():
    from labkit.vision import scara_camera

    m = ParallelScara(l1=0.08, l2=0.1, e=0.025)
    p = cad.scara_params(model=m)
    assert (p["l1"], p["l2"], p["e"]) == pytest.approx((80, 100, 25))
    # the assembly's home pose closes the loop: both distal arms end at the config's home TCP
    tcp = np.array(p["home_tcp"])
    for s, phi, gamma in ((-1, p["home_phi"][0], p["home_gamma"][0]), (1, p["home_phi"][1], p["home_gamma"][1])):
        A = np.array([s * p["e"], 0]) + p["l1"] * np.array([np.cos(np.radians(phi)), np.sin(np.radians(phi))])
        end = A + p["l2"] * np.array([np.cos(np.radians(gamma)), np.sin(np.radians(gamma))])
        assert end == pytest.approx(tcp, abs=1e-6)
    assert tcp == pytest.approx([0, 29.3])           # hardware/parallel_scara.toml home_mm
    cam = scara_camera(f=1000.0)                      # a longer lens: the camera goes higher
    with pytest.warns(UserWarning, match="camera mount .* does not fit a Prusa MK3S bed"):
        assert cad.scara_params(camera=cam)["camera_h"] == pytest.approx(cam.centre[2] * 1000)


def test_bad_input_is_refused_with_the_allowed_values():
    with pytest.raises(InputError, match="unknown CAD parameter.*magnet_diameter.*allowed:.*magnet_d"):
        cad.scara_params(magnet_diameter=20)
    with pytest.raises(InputError, match="magnet_d = 'big' must be a finite number"):
        cad.scara_params(magnet_d="big")
    with pytest.raises(InputError, match="must be a labkit.robots.ParallelScara"):
        cad.scara_params(model=desktop_arm())
    with pytest.raises(ConfigError, match="model = 'desktop_arm' is not a five-bar.*ParallelScara"):
        cad.scara_params(config="desktop_arm")
    with pytest.raises(InputError, match="magnet cup .* would hit the base"):
        cad.scara_params(magnet_d=60)
    with pytest.raises(InputError, match="homing jig's cradle .* would hit the locator's fence"):
        cad.scara_params(fence_w=8)
    with pytest.raises(InputError, match=r"the locator \(locator_t = 4 mm\) reaches the magnet's face"):
        cad.scara_params(locator_t=4)
    with pytest.raises(InputError, match="cradle .* would touch the magnet holder"):
        cad.scara_params(cradle_h=12)
    with pytest.raises(InputError, match="l1 = 15.0 mm is too short"):
        cad.scara_params(model=ParallelScara(l1=0.015, l2=0.095))
    with pytest.raises(InputError, match=r"unknown part\(s\) wheel; allowed: proximal_left, "):
        cad.export_parts("unused", parts=["wheel"])


# -- the meshes ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", list(cad.PARTS))
def test_each_part_is_a_closed_solid(stls, name):
    mesh = stls[name]
    assert mesh.is_watertight, f"{name}.stl has open edges"
    assert mesh.is_winding_consistent and mesh.is_volume and mesh.volume > 0


def test_link_hole_distances_are_the_model_lengths(stls, trimesh):
    m = ParallelScara()
    hw = cad.HARDWARE
    for name, length, z, d in (("proximal_left", m.l1, 4.6, hw["m4_clear_d"]),
                               ("proximal_right", m.l1, 4.6, hw["m4_clear_d"]),
                               ("distal_arm", m.l2, 2.5, hw["bearing_od"])):
        holes = _holes(trimesh, stls[name], z)
        assert len(holes) == 2, f"{name}: expected 2 holes at z = {z}, found {len(holes)}"
        dist = np.linalg.norm(holes[0][1] - holes[1][1])
        assert abs(dist - length * 1000) < TOL, f"{name}: holes {dist:.3f} mm apart, model {length * 1000} mm"
        # sized for the bought parts: two 624ZZ bores in a distal arm, one M4 bolt hole in a proximal one
        distal = name == "distal_arm"
        bores = _circle_holes(trimesh, stls[name], z, d + hw["fit_press"] if distal else d)
        assert len(bores) == (2 if distal else 1), f"{name}: found {len(bores)} round {d} mm joint holes"
    # the right arm's pillar lifts its distal arm by one bearing width and one washer
    rise = stls["proximal_right"].bounds[1, 2] - stls["proximal_left"].bounds[1, 2]
    assert abs(rise - (hw["bearing_w"] + hw["washer_t"])) < 1e-6


def test_base_puts_the_motor_shafts_2e_apart_with_real_28byj48_mounting(stls, trimesh):
    m = ParallelScara()
    p = cad.scara_params()
    z = p["motor_mount_z"] + 1.0        # inside the deck, through the shaft-boss recesses and ear holes
    shafts = sorted(_circle_holes(trimesh, stls["base"], z, cad.HARDWARE["motor_boss_d"] + 1), key=lambda c: c[0])
    assert len(shafts) == 2
    assert shafts[0] == pytest.approx([-m.e * 1000, 0], abs=TOL)
    assert shafts[1] == pytest.approx([m.e * 1000, 0], abs=TOL)
    assert abs(np.linalg.norm(shafts[1] - shafts[0]) - 2 * m.e * 1000) < TOL
    ears = sorted(_circle_holes(trimesh, stls["base"], z, cad.HARDWARE["m4_clear_d"]), key=lambda c: c[0])
    assert len(ears) == 4
    for shaft, pair in zip(shafts, (ears[:2], ears[2:])):
        # 28BYJ-48 datasheet: ear holes 35 mm apart, shaft 8 mm off the line through them, centred
        assert abs(np.linalg.norm(pair[1] - pair[0]) - 35.0) < TOL
        mid = (pair[0] + pair[1]) / 2
        assert shaft - mid == pytest.approx([0, 8.0], abs=TOL)


def test_camera_mount_holds_the_camera_over_its_model_position(stls, trimesh):
    from labkit.vision import scara_camera

    cx, cy, cz = scara_camera().centre * 1000
    mesh = stls["camera_mount"]
    down = mesh.triangles[mesh.face_normals[:, 2] < -0.99]
    # the downward faces above a point under the pad, off its centre hole: the pad's underside
    q = np.array([cx + 12, cy])
    a, b, c = down[:, 0, :2], down[:, 1, :2], down[:, 2, :2]
    cross = lambda u, v: u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    s1, s2, s3 = cross(b - a, q - a), cross(c - b, q - b), cross(a - c, q - c)
    over = ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))
    assert over.any(), "no face of the camera mount over the point beside the lens axis"
    underside = down[over][:, :, 2].min()
    assert abs(underside - (cz + cad.HARDWARE["camera_lens_drop"])) < TOL
    (hole,) = _circle_holes(trimesh, mesh, underside + 1.0, cad.HARDWARE["camera_hole_d"])
    assert hole == pytest.approx([cx, cy], abs=TOL)


def test_tcp_parts_fit_the_bought_parts(stls, trimesh):
    hw = cad.HARDWARE
    holder, marker = stls["tcp_holder"], stls["tcp_marker"]
    (cup,) = _circle_holes(trimesh, holder, 1.0, hw["magnet_d"])
    assert cup == pytest.approx([0, 0], abs=TOL)                       # magnet on the TCP axis
    (recess,) = _circle_holes(trimesh, marker, 1.0, hw["marker_recess_d"])
    assert recess == pytest.approx([0, 0], abs=TOL)                    # marker centred on the TCP axis


def _base_frame(stls, trimesh):
    """The robot frame as the printed base defines it: the midpoint of its two motor shafts (measured),
    and its front face and side faces (mm)."""
    p = cad.scara_params()
    shafts = sorted(_circle_holes(trimesh, stls["base"], p["motor_mount_z"] + 1.0, cad.HARDWARE["motor_boss_d"] + 1),
                    key=lambda c: c[0])
    assert len(shafts) == 2
    (x0, _, _), (x1, y1, _) = stls["base"].bounds
    return (shafts[0] + shafts[1]) / 2, y1, (x0, x1)


def test_board_locator_puts_the_board_where_the_calibration_assumes(stls, trimesh):
    import inspect

    from labkit.vision import Checkerboard, ScaleCalibration
    from labkit.vision.camera import PAPER_BOARD_CENTRE

    # where the calibration takes the board to be: its default argument, the camera model's and the scene's
    assumed = inspect.signature(ScaleCalibration.from_checkerboard).parameters["board_center"].default
    board = Checkerboard()
    assert assumed == PAPER_BOARD_CENTRE == tuple(board.center)
    origin, front, (left, right) = _base_frame(stls, trimesh)
    p = cad.scara_params()
    loc = stls["board_locator"]
    assert loc.bounds[0, 2] == pytest.approx(0, abs=1e-9)                 # lies on the table
    _, centre, window = _holes(trimesh, loc, p["locator_t"] / 2)[0]       # the largest hole
    assert centre - origin == pytest.approx(np.array(assumed) * 1000, abs=TOL)
    side = board.squares[0] * board.square_size * 1000
    size = window.max(axis=0) - window.min(axis=0)
    assert np.all((size - side > 0) & (size - side <= 0.25)), f"window {size} mm for a {side} mm board"
    # the fence: its inner faces touch the base's front and sides with the fit clearance only
    (fence,) = mh.loops(trimesh, loc, p["locator_t"] + 1.0)
    mid = fence[np.abs(fence[:, 0] - origin[0]) < 20]
    back = fence[fence[:, 1] < front - 8]
    gaps = (mid[:, 1].min() - front, back[back[:, 0] > origin[0], 0].min() - right,
            left - back[back[:, 0] < origin[0], 0].max())
    assert all(0 < g <= 0.15 for g in gaps), f"fence to base gaps (front, right, left) {gaps} mm"
    assert back[:, 1].min() < front - 10, "the fence's side arms must reach back along the base"


def test_homing_jig_holds_the_tcp_at_the_runtimes_home(stls, trimesh):
    from labkit.hardware.config import load_config
    from labkit.hardware.configs import robot_config

    m = ParallelScara()
    home = np.asarray(m.home_p) * 1000
    cfg = load_config(robot_config("parallel_scara"))
    assert np.asarray(cfg["home_p"]) * 1000 == pytest.approx(home)       # the runtime starts at the model's home
    origin, _, _ = _base_frame(stls, trimesh)
    p = cad.scara_params()
    jig, loc = stls["homing_jig"], stls["board_locator"]
    # the cradle: the smallest arc in a cut through its wall, centred on the home TCP, the magnet's size
    arcs = [a for _, _, P in mh.outlines(trimesh, jig, p["jig_top_z"] + p["cradle_h"] / 2) for a in mh.arcs(P)]
    c, r, _ = min(arcs, key=lambda a: a[1])
    assert c - origin == pytest.approx(home, abs=TOL)
    assert 0 < 2 * r - cad.HARDWARE["magnet_d"] <= 0.25
    # the sight holes lie under the elbows of qr: l1 from each motor axis, at the angle qr gives
    qr = m.qr
    sights = sorted(_circle_holes(trimesh, jig, p["jig_z0"] + p["jig_t"] / 2, cad.HARDWARE["sight_d"]),
                    key=lambda h: h[0])
    assert len(sights) == 2
    for hole, motor_x, phi in zip(sights, (-m.e, m.e), qr):
        v = hole - origin - [motor_x * 1000, 0]
        assert abs(np.hypot(*v) - m.l1 * 1000) < TOL
        assert abs(np.arctan2(v[1], v[0]) - phi) * m.l1 * 1000 < TOL, f"sight hole at {np.degrees(np.arctan2(v[1], v[0])):.3f} deg, qr {np.degrees(phi):.3f} deg"
    # the jig's pegs stand in the locator's two small holes, the jig's underside on the locator's top
    pegs = sorted((c for _, c, _ in mh.outlines(trimesh, jig, p["locator_t"] / 2)), key=lambda c: c[0])
    sockets = sorted((c for a, c, _ in _holes(trimesh, loc, p["locator_t"] / 2)[1:]), key=lambda c: c[0])
    assert len(pegs) == len(sockets) == 2
    assert np.allclose(pegs, sockets, atol=TOL)
    assert jig.bounds[0, 2] > 0                                           # the pegs stop short of the table

    def faces_at(mesh, sign):     # z of the horizontal faces facing up (+1) or down (-1), and their areas
        k = sign * mesh.face_normals[:, 2] > 0.99
        return mesh.triangles_center[k, 2], mesh.area_faces[k]

    z_up, _ = faces_at(loc, 1)
    z_down, area = faces_at(jig, -1)
    levels = {round(z, 6): area[np.isclose(z_down, z)].sum() for z in z_down}
    assert max(levels, key=levels.get) == pytest.approx(z_up.min())     # the jig's plate lies on the locator's
    assert z_up.min() < cad.HARDWARE["magnet_clearance"]                   # both below the magnet's face


def test_a_changed_model_changes_the_print(tmp_path, trimesh):
    _need(find_openscad(), "openscad is not installed")
    m = ParallelScara(l1=0.082, l2=0.101, e=0.025)
    files = cad.export_parts(tmp_path, ["proximal_left", "distal_arm"], params=cad.scara_params(model=m))
    for name, length, z in (("proximal_left", m.l1, 4.6), ("distal_arm", m.l2, 2.5)):
        holes = _holes(trimesh, trimesh.load(files[name], force="mesh"), z)
        assert abs(np.linalg.norm(holes[0][1] - holes[1][1]) - length * 1000) < TOL


def test_assembly_preview_png(tmp_path):
    _need(find_openscad(), "openscad is not installed")
    _need(os.environ.get("DISPLAY") or shutil.which("xvfb-run"), "no display and no xvfb-run")
    png = cad.render_preview(tmp_path / "assembly.png", imgsize=(480, 360))
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert struct.unpack(">II", data[16:24]) == (480, 360)
    import cv2

    img = cv2.imread(str(png))
    assert len(np.unique(img.reshape(-1, 3) // 32, axis=0)) > 8, "the preview is (almost) one colour"


# -- the READMEs -------------------------------------------------------------------------------------

def test_scara_readme_bom_and_numbers_are_the_generated_ones():
    text = (ROOT / "hardware" / "parallel_scara" / "README.md").read_text()
    m = re.search(r"<!-- cad-bom -->\n(.*?)\n<!-- /cad-bom -->", text, re.DOTALL)
    assert m, "README lacks the <!-- cad-bom --> table"
    assert m.group(1).strip() == cad.bom_markdown(), "README's bought-parts table is stale (--bom)"
    p = cad.scara_params()
    assert f"{p['camera_h']:.1f} mm" in text and f"2e = {2 * p['e']:g} mm" in text


def test_desktop_arm_readme_lists_the_dh_link_lengths():
    text = (ROOT / "hardware" / "desktop_arm" / "README.md").read_text()
    part = text[text.index("## Parts list"):]
    part = part[:part.index("\n## ", 4)]
    for key in ("d1", "a1", "a2", "a3"):
        mm = DESKTOP_ARM[key] * 1000
        assert re.search(rf"\|\s*{key}\s*=\s*{mm:g} mm", part), f"parts list lacks {key} = {mm:g} mm"
