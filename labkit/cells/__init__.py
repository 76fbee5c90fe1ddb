"""Course scenarios: what a robot does with what the library sees, learns and plans.

The sorting cell of [ParallelScara] (camera -> detection -> CNN -> the SCARA sorts, :mod:`.sorting`),
its pick-and-place loop (Fig A.1, :mod:`.pickplace`) and visual TCP correction (eq 5, :mod:`.servo`),
the kinematic SCARA they also run on (:mod:`.sim_scara`), and teaching the desktop arm by showing and
telling ([DesktopArm] §4, :mod:`.teaching`). A cell may import every floor below it; no floor below
imports a cell (``labkit.IMPORT_RULES``).

The package imports a cell's module when one of its names is first used, so the sorting cell on
a Pi Zero does not load the teaching cell's speech and video stack.
"""

import importlib

# where each public name lives; the submodule is imported on first use (PEP 562's module __getattr__)
_WHERE = {
    "labkit.cells.pickplace": ["PickPlaceRobot", "drop_offset", "pick_and_place", "plan_pick_and_place"],
    "labkit.cells.servo": ["ServoResult", "marker_observer", "servo_to", "tcp_correction"],
    "labkit.cells.sim_scara": ["SimScara"],
    "labkit.cells.sorting": ["SortingSummary", "carry_parts_by_pins", "run_sorting_demo"],
    "labkit.cells.teaching": ["Demonstration", "TeachResult", "demonstrate", "desktop_arm_config", "joint_path",
                           "mock_desktop_arm", "replay", "show_replay", "teach", "train_recognizer"],
}
_MODULE_OF = {name: module for module, names in _WHERE.items() for name in names}

__all__ = list(_MODULE_OF)


def __getattr__(name):
    module = _MODULE_OF.get(name)
    if module is None:
        if name.startswith("__"):
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
        try:                                       # a submodule not imported yet: labkit.cells.sorting
            return importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
