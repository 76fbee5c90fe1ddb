"""Motion: DMPs (incl. difference-based), impedance and variable-impedance simulation, task sequencing."""

from labkit.motion.arm_dynamics import B_R, B_T, K_R, K_T, ArmResult, TwoLinkArm, simulate_two_link
from labkit.motion.cartesian import (CartesianMass, CleaningResult, TrackResult, cleaning_path,
                                     surface_cleaning, track)
from labkit.motion.dmp import DMP, DMPSequence
from labkit.motion.handover import (HandoverResult, SettleCounter, demo_reach, incremental_error,
                                    simulate_handover)
from labkit.motion.impedance import (ContactResult, critical_damping, damping_ratio, simulate_contact,
                                     steady_contact_force, steady_contact_position, step_response,
                                     transfer_functions)
from labkit.motion.panda_impedance import PANDA_INERTIA, PandaImpedance, orientation_error, simulate_panda
from labkit.motion.schedules import (STIFFNESS_LEVELS, TABLE_6_1, cleaning_stiffness,
                                     cleaning_stiffness_as_printed, ramp, stage_stiffness)

__all__ = [
    "DMP", "DMPSequence",
    "ContactResult", "steady_contact_force", "steady_contact_position", "critical_damping", "damping_ratio",
    "simulate_contact", "transfer_functions", "step_response",
    "TwoLinkArm", "ArmResult", "simulate_two_link", "K_T", "K_R", "B_T", "B_R",
    "PANDA_INERTIA", "PandaImpedance", "simulate_panda", "orientation_error",
    "CartesianMass", "TrackResult", "track", "CleaningResult", "surface_cleaning", "cleaning_path",
    "TABLE_6_1", "STIFFNESS_LEVELS", "stage_stiffness", "cleaning_stiffness", "cleaning_stiffness_as_printed",
    "ramp",
    "incremental_error", "SettleCounter", "demo_reach", "HandoverResult", "simulate_handover",
]
