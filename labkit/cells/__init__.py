"""Course scenarios: what a robot does with what the library sees, learns and plans.

The sorting cell of [ParallelScara] (camera -> detection -> CNN -> the SCARA sorts, :mod:`.sorting`),
its pick-and-place loop (Fig A.1, :mod:`.pickplace`) and visual TCP correction (eq 5, :mod:`.servo`),
the kinematic SCARA they also run on (:mod:`.sim_scara`), and teaching the desktop arm by showing and
telling ([DesktopArm] §4, :mod:`.teaching`) and its teach pendant, a controller that drives a
viewer and a hardware robot (:mod:`.pendant`). A cell may import every floor below it; no floor below
imports a cell (``labkit.IMPORT_RULES``).

The package imports a cell's module when one of its names is first used, so the sorting cell on
a Pi Zero does not load the teaching cell's speech and video stack.
"""

from labkit._lazy import lazy_exports

# where each public name lives; the submodule is imported on first use (labkit._lazy)
_WHERE = {
    "labkit.cells.pendant": ["TeachPendant", "hardware_driver"],
    "labkit.cells.pickplace": ["PickPlaceRobot", "drop_offset", "execute", "pick_and_place", "plan",
                              "plan_pick_and_place"],
    "labkit.cells.servo": ["ServoResult", "marker_observer", "servo_to", "tcp_correction"],
    "labkit.cells.sim_scara": ["SimScara"],
    "labkit.cells.sorting": ["SortingSummary", "calibrate_tone", "carry_parts_by_pins", "run_sorting_demo"],
    "labkit.cells.teaching": ["Demonstration", "TeachResult", "demonstrate", "joint_path", "replay", "show_replay",
                           "teach", "train_recognizer"],
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _WHERE)
