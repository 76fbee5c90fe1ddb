"""Printable parts of the parallel SCARA ([ParallelScara]) from the model's own numbers.

The OpenSCAD source ``hardware/parallel_scara/cad/scara.scad`` takes every dimension from one
generated file, ``params.scad``, that this module writes from

- :class:`labkit.robots.ParallelScara` (motor spacing 2e, arm lengths l1, l2; [ParallelScara] §2, Fig 2),
- ``hardware/parallel_scara.toml`` (the home TCP, posed in the assembly preview),
- :func:`labkit.vision.scara_camera` (where the camera sits above the table, see below),
- the datasheet sizes of the bought parts (:data:`HARDWARE`: 28BYJ-48, 624ZZ, M4/M3/M2, magnet),

so a print cannot drift from the kinematics: change the model, regenerate, re-export. The lens
height is not stated in [ParallelScara]; it follows from its calibration (0.241 mm/px, §3.1.4) and the
camera's focal length in pixels, h = f s_c; labkit's model camera (f = 800 px at 640 x 480) gives
192.8 mm. All lengths here are millimetres, angles degrees (OpenSCAD's units).

``python -m labkit.maker.cad [--out DIR] [--png]`` exports every part as STL (headless
``openscad``, Debian's package) and optionally renders a preview of the assembly.
"""

import math
import warnings

import numpy as np

from labkit.errors import ConfigError, InputError
from labkit.maker.cad_cli import run
from labkit.maker.cad_registration import check_registration, registration_params
from labkit.hardware.config import load_config
from labkit.hardware.configs import hardware_dir, is_robot_name, robot_config
from labkit.maker.openscad import PrintedRobot
from labkit.robots import ParallelScara
from labkit.vision import scara_camera
from labkit.vision.scene import Checkerboard

__all__ = ["HARDWARE", "PARTS", "SCARA", "bill_of_materials", "bom_markdown", "cad_dir", "export_parts", "main",
           "params_scad", "render_preview", "scara_params", "write_params"]

#: parts and how many of each to print
PARTS = {"proximal_left": 1, "proximal_right": 1, "distal_arm": 2, "base": 1, "tcp_holder": 1,
         "tcp_marker": 1, "camera_mount": 1, "board_locator": 1, "homing_jig": 1}

#: sizes of bought parts and print allowances, mm; scara_params(**overrides) changes any of them
HARDWARE = {
    # 28BYJ-48 (datasheet): body 28 x 19, ears 35 mm apart (42 mm overall, 7 mm wide, 4.2 mm holes),
    # shaft 5 mm with flats 3 mm apart, 8 mm off the body's centre, 10 mm above the mounting face
    "motor_body_d": 28.0, "motor_body_h": 19.0, "motor_shaft_offset": 8.0, "motor_ear_spacing": 35.0,
    "motor_ear_w": 7.0, "motor_ear_hole_d": 4.2, "motor_ear_t": 0.8, "motor_boss_d": 9.0, "motor_boss_h": 1.5,
    "motor_shaft_d": 5.0, "motor_shaft_flats": 3.0, "motor_shaft_len": 10.0, "motor_cover_w": 14.6,
    "motor_cover_reach": 17.0, "motor_cover_h": 16.5,
    # 624ZZ deep-groove ball bearing 4 x 13 x 5 at all four passive joints (inner ring land about 6.5)
    "bearing_bore": 4.0, "bearing_od": 13.0, "bearing_w": 5.0, "bearing_inner_d": 6.5,
    # M4 (ISO 4032 nut, DIN 7991 countersunk head, ISO 7380 button head, DIN 125 washer), M3, M2
    "m4_clear_d": 4.4, "m4_nut_af": 7.0, "m4_nut_h": 3.2, "m4_csk_d": 8.0, "m4_button_d": 7.6,
    "m4_button_h": 2.2, "washer_t": 0.8, "m3_clear_d": 3.4, "m3_pilot_d": 2.5, "m2_pilot_d": 1.8,
    # electromagnet (25 mm x 20 mm, 5 V) and how far its face stays above the table
    "magnet_d": 25.0, "magnet_h": 20.0, "magnet_clearance": 4.0, "magnet_cup_depth": 8.0, "magnet_wire_slot": 4.0,
    # camera: USB board camera 32 x 32 mm, M2 holes 28 mm apart, optical centre this far below the pad
    "camera_lens_drop": 15.0, "camera_board": 32.0, "camera_board_holes": 28.0, "camera_board_t": 1.6,
    "camera_spacer": 3.0, "camera_lens_d": 14.0,
    # print allowances: clearance fits grow by fit_hole, press fits by fit_press (diameter)
    "fit_hole": 0.2, "fit_press": 0.1, "clear": 0.5,
    # printed sizes
    "prox_t": 6.0, "hub_d": 14.0, "prox_end_d": 14.0, "pillar_d": 10.0, "distal_w": 10.0, "ring_d": 19.0,
    "holder_wall": 2.0, "marker_d": 16.0, "marker_t": 4.0, "marker_recess_d": 12.0, "deck_t": 4.0,
    "base_wall": 3.0, "motor_gap_below": 2.0, "cable_slot_w": 12.0, "cable_slot_h": 12.0,
    "camera_post_y": -42.0, "post_t": 12.0, "post_d": 16.0, "socket_floor_z": 12.0, "boom_h": 16.0,
    "camera_pad": 36.0, "camera_pad_t": 4.0, "camera_hole_d": 8.0, "gusset": 40.0, "base_corner_r": 4.0,
    # board locator (lies on the table, fence hugging the base's front; the board sits in its window)
    # and homing jig (pegs into the locator, a cradle for the magnet at home, sight holes under the elbows)
    "locator_t": 2.0, "locator_border": 12.0, "fence_h": 6.0, "fence_w": 3.0, "fence_depth": 18.0,
    "peg_d": 4.0, "peg_x": 62.0, "jig_t": 3.0, "cradle_wall": 3.0, "cradle_h": 5.0, "sight_d": 3.0,
    "sight_pad_d": 12.0,
}

STANDARD_LENGTHS = (6, 8, 10, 12, 16, 20, 25, 30, 35, 40, 45, 50)
PRUSA_MK3S_BED = (250.0, 210.0, 210.0)      # build volume x, y, z, mm ([ParallelScara] §2: Prusa i3 MK3S)


def cad_dir():
    """The folder of ``scara.scad`` and its ``params.scad`` (shipped in the wheel too).

    Examples
    --------
    >>> from labkit.maker.cad import cad_dir
    >>> (cad_dir() / "scara.scad").is_file()
    True
    """
    return hardware_dir() / "parallel_scara" / "cad"


def _bolt(grip, nut_h=0.0):
    """Shortest standard length that passes ``grip`` and engages at least 3/4 of the nut."""
    need = grip + 0.75 * nut_h
    for n in STANDARD_LENGTHS:
        if n >= need - 1e-9:
            return n
    raise InputError(f"a bolt of {need:.1f} mm is needed; the longest standard length here is {STANDARD_LENGTHS[-1]}")


def scara_params(model=None, config="parallel_scara", camera=None, **overrides):
    """Every dimension of the printed SCARA, mm/degrees, as an ordered dict of name -> value.

    Parameters
    ----------
    model : ParallelScara, optional
        Kinematic model; default ``labkit.robots.ParallelScara()`` (e = 22.5, l1 = 75, l2 = 95 mm).
    config : str or path, optional
        Robot config name or TOML path whose ``home_mm`` poses the assembly; None: the model's home.
    camera : CameraModel, optional
        Camera above the table; default :func:`labkit.vision.scara_camera`. Its optical centre sets
        the camera mount (lens axis x, y and height h).
    **overrides
        Any key of :data:`HARDWARE`, e.g. ``magnet_d=20`` for a 20 mm magnet.

    Returns
    -------
    dict of str to float or list
        About a hundred entries in ``params.scad`` order: the model's ``e``, ``l1``, ``l2``, the home
        pose (``home_tcp``, ``home_phi``, ``home_gamma``), :data:`HARDWARE` with the overrides, and
        the derived z levels, bolt lengths, base and camera-mount sizes.

    Raises
    ------
    InputError
        For an unknown override, a model that is not a parallel SCARA, or sizes that do not fit
        together (the message says which and by how much).
    ConfigError
        If ``config`` is not a valid config of a parallel SCARA.

    Examples
    --------
    >>> from labkit.maker.cad import scara_params
    >>> p = scara_params()
    >>> p["e"], p["l1"], p["l2"], round(p["camera_h"], 1)    # mm: the model's sizes; h = 800 px x 0.241 mm/px
    (22.5, 75.0, 95.0, 192.8)
    >>> [round(v, 2) for v in p["home_phi"]]                  # motor angles at home (deg)
    [164.03, 15.97]
    >>> round(scara_params(magnet_d=20)["holder_d"], 1)       # a 20 mm magnet: a smaller holder
    24.1
    >>> from labkit.robots import ParallelScara
    >>> scara_params(model=ParallelScara(l2=0.02))
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: l2 = 20.0 mm is too short for its joint rings (21.0 mm at least)
    """
    bad = sorted(set(overrides) - set(HARDWARE))
    if bad:
        raise InputError(f"unknown CAD parameter(s) {', '.join(bad)}; allowed: {', '.join(HARDWARE)}")
    h = dict(HARDWARE)
    for k, v in overrides.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"CAD parameter {k} = {v!r} must be a finite number (mm)")
        h[k] = float(v)
    model = ParallelScara() if model is None else model
    if getattr(model, "model_key", None) != "parallel_scara":      # the registry entry these parts are drawn for
        raise InputError(f"model must be a labkit.robots.ParallelScara; got {type(model).__name__} (the parts are drawn "
                         f"for MODELS['parallel_scara'])")
    home = np.asarray(model.home_p, dtype=float)
    if config is not None:
        cfg = load_config(robot_config(config) if is_robot_name(config) else config)
        if cfg["model"] != "parallel_scara":
            raise ConfigError(f"{cfg['path']}: model = {cfg['model']!r} is not a five-bar; the printed parts are "
                              "for a labkit.robots.ParallelScara model")
        if cfg["home_p"] is not None:
            home = np.asarray(cfg["home_p"], dtype=float)
    if camera is None:
        camera = scara_camera()
    cam = np.asarray(camera.centre, dtype=float) * 1000

    e, l1, l2 = model.e * 1000, model.l1 * 1000, model.l2 * 1000
    for name, length, rings in (("l1", l1, (h["hub_d"], h["prox_end_d"])), ("l2", l2, (h["ring_d"],) * 2)):
        if length < sum(rings) / 2 + 2:
            raise InputError(f"{name} = {length:.1f} mm is too short for its joint rings ({sum(rings) / 2 + 2:.1f} mm "
                             f"at least)")
    # the pose of the assembly preview: the config's home TCP (reachable; the margins are the model's business)
    phi = np.asarray(model.ikine_geometric(home, check_workspace=False), dtype=float)
    AL, AR = (np.asarray(a) for a in model.elbows(phi))
    tcp = np.asarray(model.fkine(phi))
    gamma = [math.atan2(*(tcp - A)[::-1]) for A in (AL, AR)]

    p = {"e": e, "l1": l1, "l2": l2, "home_tcp": [float(v) for v in tcp * 1000],
         "home_phi": [float(v) for v in np.degrees(phi)], "home_gamma": [float(v) for v in np.degrees(gamma)]}
    p.update(h)
    gap = h["washer_t"]
    p["gap"] = gap
    p["distal_t"] = h["bearing_w"]                 # bearings pressed flush into the distal arms
    p["ear_pocket_d"] = h["m4_nut_af"] / math.cos(math.pi / 6) + 2
    # the vertical stack, z from the table (mm)
    p["motor_mount_z"] = h["motor_body_h"] + h["motor_gap_below"]
    p["deck_top_z"] = p["motor_mount_z"] + h["deck_t"]
    p["prox_z"] = p["deck_top_z"] + h["clear"]
    p["distal1_z"] = p["prox_z"] + h["prox_t"] + gap          # left distal arm
    p["distal2_z"] = p["distal1_z"] + p["distal_t"] + gap     # right distal arm, one level up
    p["prox_boss_h_left"] = gap
    p["prox_boss_h_right"] = p["distal2_z"] - p["prox_z"] - h["prox_t"]
    p["marker_recess_h"] = h["m4_button_h"] + 0.2
    p["marker_top_z"] = p["distal2_z"] + p["distal_t"] + gap + h["marker_t"]
    p["magnet_bottom_z"] = h["magnet_clearance"]
    p["magnet_top_z"] = h["magnet_clearance"] + h["magnet_h"]
    p["holder_bottom_z"] = p["magnet_top_z"] - h["magnet_cup_depth"]
    p["holder_top_z"] = p["distal1_z"] - gap
    p["holder_d"] = h["magnet_d"] + h["fit_press"] + 2 * h["holder_wall"]
    # TCP bolt: button head on the marker, through both bearings' inner rings into a nut in the holder
    stack = (h["marker_t"] - p["marker_recess_h"]) + 3 * gap + 2 * p["distal_t"]
    p["tcp_bolt"] = _bolt(stack + 2.0 + h["m4_nut_h"])
    p["tcp_nut_top_z"] = p["holder_top_z"] - (p["tcp_bolt"] - stack - h["m4_nut_h"])
    for side in ("left", "right"):        # washer + distal arm + boss + proximal arm down to its nut trap
        grip = gap + p["distal_t"] + p[f"prox_boss_h_{side}"] + h["prox_t"] - h["m4_nut_h"]
        p[f"elbow_bolt_{side}"] = _bolt(grip, h["m4_nut_h"])
    p["motor_screw"] = _bolt(h["deck_t"] + h["motor_ear_t"] + 1.0, h["m4_nut_h"])
    # base block
    p["base_half_w"] = e + h["motor_ear_spacing"] / 2 + p["ear_pocket_d"] / 2 + h["base_wall"]
    p["base_front_y"] = -h["motor_shaft_offset"] + h["motor_body_d"] / 2 + h["clear"] + h["base_wall"]
    p["base_back_y"] = h["camera_post_y"] - h["post_d"] / 2 - h["clear"] - h["base_wall"]
    p["socket_screw_z"] = (h["socket_floor_z"] + p["deck_top_z"]) / 2
    # camera: optical centre of labkit.vision.scara_camera(), mount on the post behind the motors
    p["camera_x"], p["camera_y"], p["camera_h"] = (float(v) for v in cam)
    p["camera_pad_z"] = p["camera_h"] + h["camera_lens_drop"]
    p["post_x0"] = p["camera_x"] - h["camera_pad"] / 2
    board = Checkerboard()
    p["board_squares"] = int(board.squares[0])
    p["board_square"] = board.square_size * 1000
    p["board_centre"] = [c * 1000 for c in board.center]
    registration_params(p, model, phi)
    _check(p, model)
    return p


def _check(p, model):
    shaft_tip = p["motor_mount_z"] + p["motor_shaft_len"]
    if shaft_tip - p["prox_z"] < 3:
        raise InputError(f"the motor shaft reaches only {shaft_tip - p['prox_z']:.1f} mm into the proximal hub "
                         f"(needs >= 3 mm): make deck_t or clear smaller")
    if shaft_tip > p["distal1_z"] - 0.3:
        raise InputError(f"the motor shaft tip (z = {shaft_tip:.1f} mm) would touch the distal arms at "
                         f"z = {p['distal1_z']:.1f} mm: make prox_t larger")
    if p["tcp_nut_top_z"] - p["m4_nut_h"] < p["magnet_top_z"]:
        raise InputError("the TCP nut would sit in the magnet pocket: lower magnet_clearance or magnet_h")
    if p["bearing_od"] + p["fit_press"] > p["ring_d"] - 3:
        raise InputError(f"ring_d = {p['ring_d']} mm leaves less than 1.5 mm of wall around the bearing")
    # the magnet cup hangs below the deck: it must stay clear of the base over the whole workspace
    _, Y, inside = model.workspace_map(resolution=0.002)
    y_min = float(Y[inside].min()) * 1000 if inside.any() else p["home_tcp"][1]
    y_min = min(y_min, p["home_tcp"][1])
    if y_min - p["holder_d"] / 2 < p["base_front_y"] + 0.5:
        raise InputError(f"the magnet cup (diameter {p['holder_d']:.1f} mm) would hit the base at TCP "
                         f"y = {y_min:.1f} mm "
                         f"(base front at y = {p['base_front_y']:.1f} mm): use a smaller magnet_d")
    check_registration(p)
    size = (p["camera_pad_z"] + p["boom_h"] - p["socket_floor_z"],
            p["camera_y"] + p["camera_pad"] / 2 - (p["camera_post_y"] - p["post_d"] / 2))
    if size[0] > PRUSA_MK3S_BED[0] or size[1] > PRUSA_MK3S_BED[1]:
        warnings.warn(f"the camera mount ({size[0]:.0f} x {size[1]:.0f} mm lying on its side) does not fit a "
                      f"Prusa MK3S bed ({PRUSA_MK3S_BED[0]:.0f} x {PRUSA_MK3S_BED[1]:.0f} mm)", stacklevel=3)


_NOTES = {
    "e": "half the motor spacing: motor axes O_L, O_R at x = -e, +e ([ParallelScara] Fig 2)",
    "l1": "proximal arms, motor axis to elbow, centre to centre",
    "l2": "distal arms, elbow to TCP, centre to centre",
    "home_tcp": "assembly preview pose: the config's home_mm",
    "home_phi": "motor angles phi_L, phi_R at home (model IK, [ParallelScara] eq 1)",
    "home_gamma": "directions of the distal arms, elbow to TCP, at home",
    "motor_body_d": "28BYJ-48 datasheet sizes from here on",
    "bearing_bore": "624ZZ 4 x 13 x 5 at the elbows and the TCP",
    "gap": "one M4 washer between stacked joint parts",
    "motor_mount_z": "z levels from the table: motor mounting face (deck underside)",
    "tcp_bolt": "bolt lengths, mm",
    "camera_x": "optical centre of labkit.vision.scara_camera(): h = f * 0.241 mm/px",
    "board_squares": "calibration checkerboard ([ParallelScara] Fig 8): squares per side, size, centre",
    "board_window": "board locator: the board's window x0, y0, x1, y1 (centred on board_centre)",
    "cradle_r": "homing jig: the magnet's cradle, centred on home_tcp",
    "home_elbows": "homing jig: sight holes under the elbows at home (model elbows at home_phi)",
}


def bill_of_materials(params=None):
    """The bought parts as (qty, part, where) rows; ``params`` (:func:`scara_params`) sets the bolts and magnet.

    Examples
    --------
    >>> from labkit.maker.cad import bill_of_materials
    >>> bom = bill_of_materials()
    >>> bom[0], bom[4][1]
    ((2, '28BYJ-48 5 V stepper (+ ULN2003 board)', 'under the base deck, ears up'), 'M4 x 20 button head (ISO 7380) + nut')
    """
    p = scara_params() if params is None else params
    return [
        (2, "28BYJ-48 5 V stepper (+ ULN2003 board)", "under the base deck, ears up"),
        (4, "624ZZ ball bearing 4 x 13 x 5 mm", "pressed flush into both ends of both distal arms"),
        (1, f"M4 x {p['elbow_bolt_left']} socket head (ISO 4762) + nut", "left elbow"),
        (1, f"M4 x {p['elbow_bolt_right']} socket head (ISO 4762) + nut", "right elbow (through the pillar)"),
        (1, f"M4 x {p['tcp_bolt']} button head (ISO 7380) + nut", "TCP: marker, both arms, holder"),
        (3, f"M4 washer DIN 125 (4.3 x 9 x {p['washer_t']:g} mm)", "under each elbow bolt's head; between the "
                                                                   "distal arms at the TCP"),
        (4, f"M4 x {p['motor_screw']} countersunk (DIN 7991) + nut", "motor ears to the deck"),
        (1, "M3 x 16 screw", "camera post into the base (from the back)"),
        (4, "M2 x 8 self-tapping screw + 3 mm spacer", "camera board under the pad"),
        (1, f"electromagnet {p['magnet_d']:g} x {p['magnet_h']:g} mm, 5 V", "pressed into the TCP holder"),
    ]


_HEAD = [
    "GENERATED by labkit.maker.cad (python -m labkit.maker.cad --params): do not edit.",
    "From labkit.robots.ParallelScara (e, l1, l2; [ParallelScara] Fig 2), hardware/parallel_scara.toml",
    "(home pose), labkit.vision.scara_camera() (camera) and labkit.maker.cad.HARDWARE (bought parts).",
    "Millimetres and degrees; z from the table.",
]

#: the printed parts, their ``params.scad`` and bought parts (:class:`labkit.maker.openscad.PrintedRobot`)
SCARA = PrintedRobot(cad_dir, "scara.scad", PARTS, scara_params, _HEAD, _NOTES, bill_of_materials,
                     first=("base",), camera="250,320,230,0,30,60")
params_scad, write_params, bom_markdown = SCARA.params_scad, SCARA.write_params, SCARA.bom_markdown
export_parts, render_preview = SCARA.export_parts, SCARA.render_preview


def main(argv=None):
    """``python -m labkit.maker.cad``: ``labkit cad parallel_scara`` (:func:`labkit.maker.cad_cli.run`).

    Examples
    --------
    >>> from labkit.maker.cad import main
    >>> main(["--list"])
    proximal_left    x1
    ...
    homing_jig       x1
    0
    """
    return run("parallel_scara", argv)


if __name__ == "__main__":
    raise SystemExit(main())
