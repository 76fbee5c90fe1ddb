"""Where the parallel SCARA's board locator and homing jig go ([ParallelScara] §3.1.4), mm.

Both are placed from the printed base's front face and sides (:func:`labkit.maker.cad.scara_params`
computes the base): the locator lies on the table for good, its fence hugging the base with
``fence_gap`` all round, and holds the calibration checkerboard in a window centred where the
calibration assumes the board (``labkit.vision.Checkerboard``: x = 0, y = 95 mm); the homing jig
pegs into the locator while the robot is homed by hand, its cradle centred on the home TCP and its
sight holes under the elbows at the home motor angles (``ParallelScara.elbows``).
"""

import numpy as np

from labkit.errors import InputError

__all__ = ["check_registration", "registration_params"]


def registration_params(p, model, phi):
    """Add the locator's and the jig's sizes to the SCARA's parameters ``p`` (in place).

    Parameters
    ----------
    p : dict
        The parameters :func:`labkit.maker.cad.scara_params` has computed so far (the base's
        ``base_front_y``, ``base_half_w``, the board and the home pose), mm.
    model : ParallelScara
        The kinematic model (its elbows at the home pose).
    phi : array_like, shape (2,)
        The motor angles at home, rad.

    Returns
    -------
    None
        ``p`` gains ``board_window``, ``fence_*``, ``peg_*``, ``locator_*``, ``cradle_r``, ``jig_*`` and
        ``home_elbows``.

    Examples
    --------
    >>> from labkit.maker.cad import scara_params
    >>> p = scara_params()                    # calls registration_params
    >>> [round(v, 1) for v in p["board_window"]], round(p["cradle_r"], 2)
    ([-50.1, 44.9, 50.1, 145.1], 12.6)
    """
    half = p["board_squares"] * p["board_square"] / 2 + p["fit_hole"] / 2
    cx, cy = p["board_centre"]
    p["board_window"] = [cx - half, cy - half, cx + half, cy + half]        # x0, y0, x1, y1
    p["fence_gap"] = p["fit_hole"] / 2                                       # per side, fence to base
    p["fence_y0"] = p["base_front_y"] - p["fence_depth"]
    p["fence_front_y"] = p["base_front_y"] + p["fence_gap"] + p["fence_w"]
    p["peg_y"] = p["fence_front_y"] + p["peg_d"] / 2 + 4
    p["locator_half_w"] = max(half + p["locator_border"], p["peg_x"] + p["peg_d"] / 2 + 6)
    p["locator_y1"] = cy + half + p["locator_border"]
    # the jig: the magnet's side against a half-round cradle centred on the home TCP, open to +y
    p["cradle_r"] = (p["magnet_d"] + p["fit_hole"]) / 2
    p["jig_z0"] = p["locator_t"]
    p["jig_top_z"] = p["jig_z0"] + p["jig_t"]
    p["cradle_top_z"] = p["jig_top_z"] + p["cradle_h"]
    p["jig_front_y"] = p["home_tcp"][1] + p["cradle_r"] + p["cradle_wall"]
    elbows = np.asarray(model.elbows(phi), dtype=float) * 1000
    p["home_elbows"] = [[float(v) for v in e] for e in elbows]


def check_registration(p):
    """Refuse locator and jig sizes that collide with the base, the magnet or each other.

    Parameters
    ----------
    p : dict
        The SCARA's parameters with :func:`registration_params` applied, mm.

    Returns
    -------
    None

    Raises
    ------
    InputError
        Naming the parts that would collide and the parameter to change.

    Examples
    --------
    >>> from labkit.maker.cad import scara_params
    >>> scara_params(fence_w=8)
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: the homing jig's cradle (back at y = 13.7 mm) would hit the locator's fence (front at y = 17.6 mm): make fence_w or cradle_wall smaller
    """
    back = p["home_tcp"][1] - p["cradle_r"] - p["cradle_wall"]
    if back - p["fence_front_y"] < 0.5:
        raise InputError(f"the homing jig's cradle (back at y = {back:.1f} mm) would hit the locator's fence "
                         f"(front at y = {p['fence_front_y']:.1f} mm): make fence_w or cradle_wall smaller")
    if p["jig_z0"] >= p["magnet_bottom_z"]:
        raise InputError(f"the locator (locator_t = {p['locator_t']:g} mm) reaches the magnet's face at "
                         f"z = {p['magnet_bottom_z']:g} mm: make it thinner")
    if p["cradle_top_z"] > p["holder_bottom_z"] - 0.5:
        raise InputError(f"the jig's cradle (top at z = {p['cradle_top_z']:g} mm) would touch the magnet holder "
                         f"(z = {p['holder_bottom_z']:g} mm): make cradle_h smaller")
    if p["peg_x"] - p["peg_d"] / 2 < p["base_half_w"] + p["fence_gap"] + p["fence_w"] + 1:
        raise InputError(f"peg_x = {p['peg_x']:g} mm puts the jig's pegs into the fence: at least "
                         f"{p['base_half_w'] + p['fence_gap'] + p['fence_w'] + 1 + p['peg_d'] / 2:.1f} mm")
    if p["board_window"][1] - p["locator_border"] < p["fence_front_y"]:
        raise InputError("the board's border would overlap the fence: the board centre is too close to the base")
