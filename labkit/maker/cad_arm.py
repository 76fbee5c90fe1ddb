"""Printable parts of the desktop arm ([DesktopArm]) from the model's own DH numbers.

The OpenSCAD source ``hardware/desktop_arm/cad/arm.scad`` takes every dimension from one
generated file, ``params.scad``, that this module writes from

- :class:`labkit.robots.DesktopArm` (d1, a1, a2, a3 of [DesktopArm] Table 3 and the joint ranges),
- ``hardware/desktop_arm.toml`` (the home pose, posed in the assembly preview),
- the datasheet sizes of the bought parts (:data:`HARDWARE`, :data:`MOUNTS`: the NEMA-17 planetary
  gearmotors, 608ZZ / 623ZZ / 6809 bearings, M8 / M4 / M3),

so the joint axes lie the DH distances apart: the shoulder axis d1 above the table on the base
axis, the elbow a1 and the wrist a2 further along the links, the gripper centre a3 in front of the
wrist. The gripper link is kept horizontal (the passive theta4 = 90 deg - theta2 - theta3 of the
model) by two parallelograms, rods of lengths a1 and a2 whose pivots sit ``pivot_r`` off the
joint axes in directions chosen from the joint ranges (perpendicular to the middle of each link's
directions, so a rod never lies along its link inside the ranges). Millimetres and degrees;
robot frame x forward, y left, z up from the table, at theta1 = 0.

``labkit cad desktop_arm [--out DIR] [--parts ...] [--png] [--bom] [--list] [--params]`` exports the
parts (headless ``openscad``, Debian's package).
"""

import math

import numpy as np

from labkit.errors import ConfigError, InputError
from labkit.maker.cad_cli import run
from labkit.hardware.config import load_config
from labkit.hardware.configs import hardware_dir, is_robot_name, robot_config
from labkit.maker.openscad import PrintedRobot
from labkit.robots import DesktopArm

__all__ = ["ARM", "HARDWARE", "MOUNTS", "PARTS", "arm_params", "bill_of_materials", "bom_markdown", "cad_dir",
           "export_parts", "main", "params_scad", "render_preview", "write_params"]

#: parts and how many of each to print
PARTS = {"base": 1, "turret": 1, "upper_arm_drive": 1, "upper_arm_idler": 1, "arm_spacer": 2, "forearm": 1,
         "rocker": 1, "rod_upper": 1, "rod_fore": 1, "gripper_link": 1, "pivot_spacer": 2}

#: how a gearmotor is bolted on: hole circle (diameter), hole size and the centring boss, mm
MOUNTS = {
    # the 36 mm planetary gearbox's output face (hardware/desktop_arm/README.md: 4 x M4 on a 28 mm circle)
    "planetary": {"mount_pcd": 28.0, "mount_hole_d": 4.4, "mount_csk_d": 8.0, "pilot_d": 22.0, "pilot_h": 2.0},
    # a plain NEMA-17 face: 4 x M3 on a 31 mm square (its diagonal, 43.84 mm, is the hole circle)
    "nema17": {"mount_pcd": 31.0 * math.sqrt(2), "mount_hole_d": 3.4, "mount_csk_d": 6.0, "pilot_d": 22.0,
               "pilot_h": 2.0},
}

#: sizes of bought parts and print allowances, mm; arm_params(**overrides) changes any of them
HARDWARE = {
    # "42" (NEMA-17, 1.7 A) stepper with a 36 mm planetary gearbox, 8 mm D-flat output shaft; the lengths
    # are typical (a one-stage 5.18:1 box is shorter than a two-stage 19:1): measure yours
    "motor_sq": 42.3, "motor_len": 40.0, "gearbox_d": 36.0, "gearbox_len_base": 30.0, "gearbox_len_arm": 40.0,
    "shaft_d": 8.0, "shaft_flat": 0.5, "shaft_len": 20.0,
    # 608ZZ (8 x 22 x 7) at the shoulder, elbow, rocker and wrist; 6809 (45 x 58 x 7) under the turret;
    # 623ZZ (3 x 10 x 4) in the rod ends
    "bearing_od": 22.0, "bearing_w": 7.0, "base_bearing_bore": 45.0, "base_bearing_od": 58.0,
    "base_bearing_w": 7.0, "rod_bearing_od": 10.0, "rod_bearing_w": 4.0,
    # M8 (ISO 7380 button head, ISO 4032 nut, DIN 125 washer), M4, M3
    "m8_clear_d": 8.4, "m8_nut_af": 13.0, "m8_nut_h": 6.5, "m8_washer_t": 1.6, "m8_button_h": 4.4,
    "m4_clear_d": 4.4, "m4_nut_af": 7.0, "m4_nut_h": 3.2, "m4_csk_d": 8.0,
    "m3_clear_d": 3.4, "m3_nut_af": 5.5, "m3_nut_h": 2.4, "m3_washer_t": 0.5,
    # print allowances: clearance fits grow by fit_hole, press fits by fit_press (diameter)
    "fit_hole": 0.2, "fit_press": 0.1, "clear": 0.5,
    # printed sizes
    "plate_t": 6.0, "cheek_t": 6.0, "fore_t": 8.0, "deck_t": 5.0, "floor_t": 5.0, "wall": 3.0,
    "hub_d": 20.0, "shoulder_end_d": 24.0, "motor_clear": 2.0, "foot_clear": 1.0, "shaft_engage_min": 10.0,
    "pivot_r": 30.0, "pivot_pad_d": 12.0, "rod_end_d": 16.0, "flange_w": 14.0, "flange_t": 4.0,
    "claw_drop": 25.0, "tab_t": 5.0, "tab_len": 40.0, "claw_holes": 20.0, "mark_d": 3.0,
}

M8_LENGTHS = (16, 20, 25, 30, 35, 40, 45, 50, 55, 60)
M4_M3_LENGTHS = (6, 8, 10, 12, 16, 20, 25, 30, 35, 40, 45, 50)


def cad_dir():
    """The folder of ``arm.scad`` and its ``params.scad`` (shipped in the wheel too).

    Examples
    --------
    >>> from labkit.maker.cad_arm import cad_dir
    >>> (cad_dir() / "arm.scad").is_file()
    True
    """
    return hardware_dir() / "desktop_arm" / "cad"


def _bolt(grip, lengths, what):
    for n in lengths:
        if n >= grip - 1e-9:
            return n
    raise InputError(f"{what} needs a bolt of {grip:.1f} mm; the longest standard length here is {lengths[-1]}")


def _mid_perpendicular(lo, hi):
    """Direction (deg from +x in the x-z plane) perpendicular to the middle of a link's directions,
    the link at angle theta from the vertical tilting forward: 90 - theta, theta in [lo, hi]."""
    return float(180.0 - (lo + hi) / 2)


def arm_params(model=None, config="desktop_arm", mount="planetary", **overrides):
    """Every dimension of the printed desktop arm, mm/degrees, as an ordered dict of name -> value.

    Parameters
    ----------
    model : DesktopArm, optional
        Kinematic model; default ``labkit.robots.DesktopArm()`` (d1 = 103, a1 = 140, a2 = 160,
        a3 = 70 mm, [DesktopArm] Table 3).
    config : str or path, optional
        Robot config name or TOML path whose ``home_deg`` poses the assembly preview; None: the
        model's ``qr``.
    mount : {"planetary", "nema17"}
        The motor face the brackets are drilled for (:data:`MOUNTS`).
    **overrides
        Any key of :data:`HARDWARE` or of a :data:`MOUNTS` entry, e.g. ``motor_len=48``.

    Returns
    -------
    dict of str to float, str or list
        The model's ``d1``, ``a1``, ``a2``, ``a3``, the home pose, the mount and :data:`HARDWARE`
        with the overrides, then the derived y stack (joint planes), z levels, parallelogram
        pivots (``p1``, ``p2``: offsets (x, z) from the joint axes) and bolt lengths.

    Raises
    ------
    InputError
        For an unknown override or mount, a model that is not a :class:`DesktopArm`, or sizes that
        do not fit together (the message says which and by how much).
    ConfigError
        If ``config`` is not a valid config of a desktop arm.

    Examples
    --------
    >>> from labkit.maker.cad_arm import arm_params
    >>> p = arm_params()
    >>> p["d1"], p["a1"], p["a2"], p["a3"]              # mm, from labkit.robots.DesktopArm()
    (103.0, 140.0, 160.0, 70.0)
    >>> p["p1_deg"], p["p2_deg"]                        # rod pivots off the shoulder and elbow/wrist axes
    (147.5, 92.5)
    >>> round(arm_params(mount="nema17")["mount_pcd"] / 2 ** 0.5, 2)   # a NEMA-17 face: 31 mm square
    31.0
    >>> arm_params(motor_len=60)
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: the base motor (gearbox 30 + body 60 mm) does not fit under the deck (72.5 mm above the table, 1 mm clearance): a shorter motor, or a taller d1
    """
    if mount not in MOUNTS:
        raise InputError(f"mount = {mount!r}; allowed: {', '.join(MOUNTS)}")
    h = dict(HARDWARE, **MOUNTS[mount])
    bad = sorted(set(overrides) - set(h))
    if bad:
        raise InputError(f"unknown CAD parameter(s) {', '.join(bad)}; allowed: {', '.join(h)}")
    for k, v in overrides.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"CAD parameter {k} = {v!r} must be a finite number (mm)")
        h[k] = float(v)
    model = DesktopArm() if model is None else model
    if getattr(model, "model_key", None) != "desktop_arm":      # the registry entry these parts are drawn for
        raise InputError(f"model must be a labkit.robots.DesktopArm; got {type(model).__name__} (the parts are drawn "
                         f"for MODELS['desktop_arm'])")
    home = np.degrees(np.asarray(model.qr, dtype=float))[:3]
    if config is not None:
        cfg = load_config(robot_config(config) if is_robot_name(config) else config)
        if cfg["model"] != "desktop_arm":
            raise ConfigError(f"{cfg['path']}: model = {cfg['model']!r} is not a desktop arm; the printed parts are "
                              "for a labkit.robots.DesktopArm model")
        if cfg["home_q"] is not None:
            home = np.degrees(np.asarray(cfg["home_q"], dtype=float))
    lo, hi = np.degrees(model.qlim)
    p = {"d1": model.d1 * 1000, "a1": model.a1 * 1000, "a2": model.a2 * 1000, "a3": model.a3 * 1000,
         "home_q": [float(v) for v in home], "mount": mount}
    p.update(h)
    # parallelograms: rod 1 along the upper arm (theta2), rod 2 along the forearm (theta2 + theta3, which
    # the passive gripper joint's range bounds: theta4 = 90 - theta2 - theta3)
    s_lo = max(lo[1] + lo[2], 90 - hi[3])
    s_hi = min(hi[1] + hi[2], 90 - lo[3])
    p["p1_deg"] = _mid_perpendicular(lo[1], hi[1])
    p["p2_deg"] = _mid_perpendicular(s_lo, s_hi)
    for k in ("p1", "p2"):
        a = math.radians(p[f"{k}_deg"])
        p[k] = [h["pivot_r"] * math.cos(a), h["pivot_r"] * math.sin(a)]
    _stack(p)
    _check(p)
    return p


def _stack(p):
    """The joint planes along y, the z levels, the shaft engagements and the bolts (mm)."""
    w8, w3, bw, c = p["m8_washer_t"], p["m3_washer_t"], p["bearing_w"], p["clear"]
    p["engage_arm"] = p["shaft_len"] - max(p["plate_t"], p["cheek_t"]) - c      # into a link's D-hub
    p["engage_base"] = p["shaft_len"] - p["deck_t"] - c                          # into the turret's hub
    p["dbore_depth"] = p["engage_arm"] + 0.5
    p["boss_h"] = max(0.0, p["dbore_depth"] - p["plate_t"])          # shoulder hub on the drive plate
    # y: the forearm's elbow hub spans -H..H; everything else stacks outwards from it
    H = (p["dbore_depth"] + p["m8_nut_h"] + 2) / 2
    p["fore_hub_h"] = H
    p["y_drive_in"] = H + c
    p["y_drive_out"] = p["y_drive_in"] + p["plate_t"]
    p["y_cheek_a_in"] = p["y_drive_out"] + p["boss_h"] + c
    p["y_cheek_a_out"] = p["y_cheek_a_in"] + p["cheek_t"]           # the shoulder gearmotor's face
    p["y_idler_in"] = -H - w8
    p["y_idler_out"] = p["y_idler_in"] - bw
    p["y_slab_in"] = p["y_idler_out"] - w8       # cheek B, rocker and gripper link: one slab, bw thick
    p["y_slab_out"] = p["y_slab_in"] - bw
    p["pivot_spacer_l"] = p["rod_bearing_w"] + 2 * w3
    p["y_rod1"] = p["y_slab_out"] - w3           # rods' inner faces
    p["y_rod2"] = p["y_slab_out"] - p["pivot_spacer_l"]
    p["arm_spacer_l"] = p["y_drive_in"] - p["y_idler_in"]
    p["wrist_boss_l"] = (H - p["fore_t"]) - p["y_idler_out"]
    # z: the shoulder gearbox clears the turret floor; below it the deck, the base gearmotor hangs under it
    p["z_floor_top"] = p["d1"] - p["gearbox_d"] / 2 - p["motor_clear"]
    p["z_floor_bot"] = p["z_floor_top"] - p["floor_t"]
    p["z_deck_top"] = p["z_floor_bot"] - c
    p["z_face"] = p["z_deck_top"] - p["deck_t"]                     # base gearbox face, deck underside
    p["z_motor_bot"] = p["z_face"] - p["gearbox_len_base"] - p["motor_len"]
    p["z_bearing_bot"] = p["z_deck_top"] - p["base_bearing_w"]     # 6809 on the neck, flush with the deck
    p["z_hub_top"] = p["z_face"] + p["shaft_len"] + 1
    diag = p["motor_sq"] * math.sqrt(2) / 2 + c
    p["r_body_in"] = diag
    p["r_neck_in"] = p["gearbox_d"] / 2 + c
    p["r_neck"] = (p["base_bearing_bore"] + p["fit_press"]) / 2
    p["r_land"] = p["base_bearing_bore"] / 2 + 2.5
    p["r_tower"] = diag + p["wall"]
    p["z_body_top"] = p["z_face"] - p["gearbox_len_base"]
    p["z_inner_cone"] = p["z_body_top"] + (p["r_body_in"] - p["r_neck_in"])
    p["z_outer_cone"] = p["z_bearing_bot"] - (p["r_tower"] - p["r_land"])
    p["r_skirt_in"] = (p["base_bearing_od"] + p["fit_press"]) / 2
    p["r_cheek_a"] = max(p["mount_pcd"] / 2 + p["mount_hole_d"] / 2 + 3, p["gearbox_d"] / 2)
    p["r_cheek_b"] = p["bearing_od"] / 2 + 4
    p["r_floor"] = math.hypot(max(p["r_cheek_a"], p["r_cheek_b"]), max(p["y_cheek_a_out"], -p["y_slab_out"])) + 1
    p["r_elbow_end"] = p["r_cheek_a"]
    p["r_skirt_out"] = p["r_floor"]               # the skirt as wide as the floor: nothing overhangs in print
    p["spacer_x"] = [round(0.35 * p["a1"], 1), round(0.7 * p["a1"], 1)]
    # bolts: M8 button heads on the outer inner rings, nuts inside; M3 through the rods' bearings
    p["bolt_shoulder"] = _bolt(2 * bw + w8 + p["m8_nut_h"], M8_LENGTHS, "the shoulder")
    p["bolt_elbow"] = _bolt(2 * bw + 2 * w8 + p["m8_nut_h"], M8_LENGTHS, "the elbow")
    p["bolt_wrist"] = _bolt(bw + w8 + p["wrist_boss_l"] + p["fore_t"] + p["m8_nut_h"], M8_LENGTHS, "the wrist")
    p["bolt_pivot1"] = _bolt(p["rod_bearing_w"] + w3 + bw, M4_M3_LENGTHS, "a rod 1 pivot")
    p["bolt_pivot2"] = _bolt(p["rod_bearing_w"] + p["pivot_spacer_l"] + bw, M4_M3_LENGTHS, "a rod 2 pivot")
    p["bolt_motor"] = _bolt(max(p["plate_t"], p["cheek_t"], p["deck_t"]) + 4, M4_M3_LENGTHS, "a gearmotor")
    p["bolt_spacer"] = _bolt(p["plate_t"] + p["arm_spacer_l"] + bw, M4_M3_LENGTHS, "an arm spacer")


def _check(p):
    if p["z_motor_bot"] < p["foot_clear"]:
        raise InputError(f"the base motor (gearbox {p['gearbox_len_base']:g} + body {p['motor_len']:g} mm) does not "
                         f"fit under the deck ({p['z_face']:g} mm above the table, {p['foot_clear']:g} mm clearance): "
                         "a shorter motor, or a taller d1")
    for name in ("engage_arm", "engage_base"):
        if p[name] < p["shaft_engage_min"]:
            raise InputError(f"the motor shaft reaches only {p[name]:.1f} mm into its hub (at least "
                             f"{p['shaft_engage_min']:g}): a longer shaft_len or thinner plates")
    if p["z_inner_cone"] > p["z_face"] - 1 or p["r_neck"] - p["r_neck_in"] < 2:
        raise InputError(f"the gearbox (diameter {p['gearbox_d']:g} mm) does not fit in the 6809's neck "
                         f"(bore {p['base_bearing_bore']:g} mm)")
    if p["z_outer_cone"] < p["flange_t"] + 5:
        raise InputError("the base's bearing seat sits too low for the tower: d1 is too small")
    nut_r = p["m8_nut_af"] / math.sqrt(3)
    if p["z_hub_top"] + 0.5 > p["d1"] - nut_r:
        raise InputError(f"the turret's hub (top at z = {p['z_hub_top']:.1f} mm) would touch the shoulder nut "
                         f"(z = {p['d1'] - nut_r:.1f} mm): shorter shaft_len or a larger d1")
    if p["shoulder_end_d"] / 2 > p["d1"] - p["z_floor_top"] - p["clear"]:
        raise InputError(f"shoulder_end_d = {p['shoulder_end_d']:g} mm: the upper arm would touch the turret "
                         f"floor (at most {2 * (p['d1'] - p['z_floor_top'] - p['clear']):.1f})")
    if p["y_cheek_a_out"] + p["gearbox_len_arm"] < p["r_floor"] and \
            p["d1"] - p["motor_sq"] / 2 < p["z_floor_top"] + p["motor_clear"]:
        raise InputError("the shoulder motor's body would sit on the turret floor: a longer gearbox_len_arm")
    if p["pivot_r"] - p["pivot_pad_d"] / 2 < p["bearing_od"] / 2 + 2:
        raise InputError(f"pivot_r = {p['pivot_r']:g} mm puts the rod pivots into the 608ZZ bores")
    if p["a3"] - p["tab_len"] / 2 < p["bearing_od"] / 2 + 4:
        raise InputError(f"a3 = {p['a3']:g} mm is too short for the gripper tab (tab_len = {p['tab_len']:g} mm)")


_NOTES = {
    "d1": "[DesktopArm] Table 3 via labkit.robots.DesktopArm: shoulder axis above the table",
    "a1": "shoulder axis to elbow axis", "a2": "elbow axis to wrist axis", "a3": "wrist axis to gripper centre",
    "home_q": "assembly preview pose: the config's home_deg (theta1..theta3)",
    "motor_sq": "bought parts (datasheet sizes) from here on",
    "mount_pcd": "gearmotor face: hole circle, hole, centring boss (labkit.maker.cad_arm.MOUNTS)",
    "p1_deg": "parallelogram pivots: directions (deg from +x in the x-z plane) and offsets (x, z)",
    "engage_arm": "derived from here on: shaft engagements",
    "fore_hub_h": "y stack (joint planes) at theta1 = 0, +y = motor side",
    "z_floor_top": "z levels from the table",
    "bolt_shoulder": "bolt lengths, mm",
}


def bill_of_materials(params=None):
    """The bought parts as (qty, part, where) rows; ``params`` (:func:`arm_params`) sets the bolts and screws.

    Examples
    --------
    >>> from labkit.maker.cad_arm import bill_of_materials
    >>> [row[1] for row in bill_of_materials()][3:5]
    ['608ZZ ball bearing 8 x 22 x 7 mm', '6809-2RS ball bearing 45 x 58 x 7 mm']
    """
    p = arm_params() if params is None else params
    screw = "M4" if p["mount_hole_d"] > 4 else "M3"
    return [
        (1, "NEMA-17 planetary gearmotor 1.8 deg 1.7 A, 5.18:1, 8 mm D shaft", "base, hanging under the deck"),
        (2, "NEMA-17 planetary gearmotor 1.8 deg 1.7 A, 19:1, 8 mm D shaft", ("shoulder (turret cheek) and elbow "
                                                                              "(upper arm drive plate)")),
        (12, f"{screw} x {p['bolt_motor']} countersunk (DIN 7991)", "gearmotor faces to deck, cheek and plate"),
        (4, "608ZZ ball bearing 8 x 22 x 7 mm", "turret cheek, upper arm idler plate, rocker, gripper link"),
        (1, "6809-2RS ball bearing 45 x 58 x 7 mm", "base neck (inner ring) in the turret skirt (outer ring)"),
        (4, "623ZZ ball bearing 3 x 10 x 4 mm", "pressed into both ends of both rods"),
        (1, f"M8 x {p['bolt_shoulder']} button head (ISO 7380) + nut", "shoulder: cheek bearing to idler plate"),
        (1, f"M8 x {p['bolt_elbow']} button head (ISO 7380) + nut", "elbow: rocker, idler plate, forearm hub"),
        (1, f"M8 x {p['bolt_wrist']} button head (ISO 7380) + nut", "wrist: gripper link to forearm"),
        (5, f"M8 washer DIN 125 (8.4 x 16 x {p['m8_washer_t']:g} mm)", ("between each clamped inner ring and its "
                                                                       "neighbour; under the shoulder nut")),
        (2, f"M4 x {p['bolt_spacer']} socket head (ISO 4762) + nut", "through the arm spacers"),
        (2, f"M3 x {p['bolt_pivot1']} socket head + nut + washer", "rod 1 on the cheek and the rocker"),
        (2, f"M3 x {p['bolt_pivot2']} socket head + nut + washer", "rod 2 on the rocker and the gripper link"),
        (3, "M3 x 6 grub screw + nut", "the three D-hubs (turret, drive plate, forearm)"),
        (4, "M4 x 16 wood screw", "base flange to the table"),
        (1, "MG996R servo claw kit", "under the gripper tab, jaw centre over the mark"),
    ]


_HEAD = [
    "GENERATED by labkit.maker.cad_arm (labkit cad desktop_arm --params): do not edit.",
    "From labkit.robots.DesktopArm (d1, a1, a2, a3, joint ranges; [DesktopArm] Table 3),",
    "hardware/desktop_arm.toml (home pose) and labkit.maker.cad_arm.HARDWARE / MOUNTS (bought parts).",
    "Millimetres and degrees; robot frame at theta1 = 0, z from the table.",
]

#: the printed parts, their ``params.scad`` and bought parts (:class:`labkit.maker.openscad.PrintedRobot`)
ARM = PrintedRobot(cad_dir, "arm.scad", PARTS, arm_params, _HEAD, _NOTES, bill_of_materials,
                   first=("turret", "base"), camera="420,-560,380,60,0,120")
params_scad, write_params, bom_markdown = ARM.params_scad, ARM.write_params, ARM.bom_markdown
export_parts, render_preview = ARM.export_parts, ARM.render_preview


def main(argv=None):
    """``python -m labkit.maker.cad_arm``: ``labkit cad desktop_arm`` (:func:`labkit.maker.cad_cli.run`).

    Examples
    --------
    >>> from labkit.maker.cad_arm import main
    >>> main(["--bom"])
    | qty | part | where |
    |---|---|---|
    | 1 | NEMA-17 planetary gearmotor 1.8 deg 1.7 A, 5.18:1, 8 mm D shaft | base, hanging under the deck |
    ...
    0
    """
    return run("desktop_arm", argv)


if __name__ == "__main__":
    raise SystemExit(main())
