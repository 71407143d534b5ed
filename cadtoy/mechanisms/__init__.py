"""Mechanism parts, their fitting and the assembly graph (pure numpy/scipy/nlopt, no CAD).

Every part is a frozen dataclass with a vectorised ``handle(theta)`` in its local frame (the
driving axis is the local x axis, the part at x = 0); see docs/mechanisms.md.
"""

from cadtoy.mechanisms.base import FAB, ParamSpec, Part
from cadtoy.mechanisms.belt_pulley import BeltPulley
from cadtoy.mechanisms.crank_slider import CrankSlider
from cadtoy.mechanisms.double_cam import DoubleCam
from cadtoy.mechanisms.ellipse_cam import EllipseCam
from cadtoy.mechanisms.fitting import FitResult, best_fit, candidates_for, fit_part
from cadtoy.mechanisms.gear import Gear, gear_train_ratio
from cadtoy.mechanisms.graph import AssemblyGraph, Axis, Edge, Mount
from cadtoy.mechanisms.proxies import Proxy
from cadtoy.mechanisms.quick_return import QuickReturn
from cadtoy.mechanisms.registry import PARTS
from cadtoy.mechanisms.snail_cam import SnailCam

__all__ = [
    "FAB", "PARTS", "AssemblyGraph", "Axis", "BeltPulley", "CrankSlider", "DoubleCam", "Edge",
    "EllipseCam", "FitResult", "Gear", "Mount", "ParamSpec", "Part", "Proxy", "QuickReturn",
    "SnailCam", "best_fit", "candidates_for", "fit_part", "gear_train_ratio",
]
