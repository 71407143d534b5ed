"""Feature chains (paper 4.3): inverse kinematics from the mechanism's handles to the features'
motion, the TOYSPEC error measures, and motion decomposition (paper 5.2). Pure numpy."""

from cadtoy.kinematics.chain import (
    FeatureChain,
    FeatureChains,
    HandleMotion,
    feature_chains,
    slot_direction,
)
from cadtoy.kinematics.decomposition import (
    DELTA_F,
    Decomposition,
    decompose,
    needs_decomposition,
)
from cadtoy.kinematics.errors import ComponentError, component_errors, motion_error
from cadtoy.kinematics.ik import IKResult, Infeasibility, solve_chain
from cadtoy.kinematics.simulate import Simulation, handle_targets, simulate, target_motion
from cadtoy.kinematics.slot import Slot, slot_drive

__all__ = [
    "DELTA_F", "ComponentError", "Decomposition", "FeatureChain", "FeatureChains", "HandleMotion",
    "IKResult", "Infeasibility", "Simulation", "Slot", "component_errors", "decompose",
    "feature_chains", "handle_targets", "motion_error", "needs_decomposition", "simulate",
    "slot_direction", "slot_drive", "solve_chain", "target_motion",
]
