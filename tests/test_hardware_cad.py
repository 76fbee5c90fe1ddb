"""The parallel SCARA's printed parts (labkit.hardware.cad + hardware/parallel_scara/cad/scara.scad).

The STL files are exported with openscad and measured from the mesh: each is closed, and the
hole centres of every link (found by slicing the mesh and taking the centroid of each hole's
outline) lie the model's link length apart. openscad (tools/system-deps.sh) and trimesh (extra
``dev``) missing: the mesh tests skip, or fail under CI (env CI=true).
"""

import os
import re
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest

from labkit.errors import ConfigError, InputError
from labkit.hardware import cad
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
    _need(cad.find_openscad(), "openscad is not installed")
    out = tmp_path_factory.mktemp("stl")
    return {k: trimesh.load(p, force="mesh") for k, p in cad.export_parts(out).items()}


# -- measuring a mesh ------------------------------------------------------------------------------

def _loops(trimesh, mesh, z):
    """Closed outlines (each an (n, 2) array) where the plane at height ``z`` cuts ``mesh``."""
    from scipy.spatial import cKDTree

    pts = trimesh.intersections.mesh_plane(mesh, [0, 0, 1], [0, 0, z])[:, :, :2].reshape(-1, 2)
    # one id per point: segment ends closer than 1e-4 mm are the same point of the outline
    near = cKDTree(pts).query_ball_point(pts, 1e-4)
    ids = [min(n) for n in near]
    nbr = {}
    for a, b in zip(ids[0::2], ids[1::2]):
        if a != b:
            nbr.setdefault(a, []).append(b)
            nbr.setdefault(b, []).append(a)
    assert all(len(v) == 2 for v in nbr.values()), f"the slice at z = {z} is not closed"
    seen, loops = set(), []
    for start in nbr:
        if start in seen:
            continue
        loop, prev, cur = [start], None, start
        seen.add(start)
        while True:
            nxt = nbr[cur][0] if nbr[cur][0] != prev else nbr[cur][1]
            if nxt == start:
                break
            loop.append(nxt)
            seen.add(nxt)
            prev, cur = cur, nxt
        loops.append(pts[loop])
    return loops


def _area_centroid(P):
    x, y = P[:, 0], P[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    A = c.sum() / 2
    return abs(A), np.array([((x + x1) * c).sum(), ((y + y1) * c).sum()]) / (6 * A)


def _holes(trimesh, mesh, z):
    """(area, centre, outline) of every hole in the slice at ``z``: all outlines but the largest."""
    shapes = sorted(((*_area_centroid(P), P) for P in _loops(trimesh, mesh, z)), key=lambda s: -s[0])
    return shapes[1:]


def _circle_holes(trimesh, mesh, z, d):
    """Centres of the round holes of diameter ``d`` (within 2 %) in the slice at ``z``."""
    return [c for _, c, P in _holes(trimesh, mesh, z)
            if np.abs(np.linalg.norm(P - c, axis=1) - d / 2).max() < 0.02 * d]


# -- the parameter file ----------------------------------------------------------------------------

def test_committed_params_file_is_the_generated_one():
    committed = (ROOT / "hardware" / "parallel_scara" / "cad" / "params.scad").read_text()
    assert committed == cad.params_scad(), ("hardware/parallel_scara/cad/params.scad is stale: "
                                            "run python -m labkit.hardware.cad --params")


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


def test_a_changed_model_changes_the_print(tmp_path, trimesh):
    _need(cad.find_openscad(), "openscad is not installed")
    m = ParallelScara(l1=0.082, l2=0.101, e=0.025)
    files = cad.export_parts(tmp_path, ["proximal_left", "distal_arm"], params=cad.scara_params(model=m))
    for name, length, z in (("proximal_left", m.l1, 4.6), ("distal_arm", m.l2, 2.5)):
        holes = _holes(trimesh, trimesh.load(files[name], force="mesh"), z)
        assert abs(np.linalg.norm(holes[0][1] - holes[1][1]) - length * 1000) < TOL


def test_assembly_preview_png(tmp_path):
    _need(cad.find_openscad(), "openscad is not installed")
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
