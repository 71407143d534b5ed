"""Every part class by its report type."""

from __future__ import annotations

from cadtoy.mechanisms.base import Part
from cadtoy.mechanisms.belt_pulley import BeltPulley
from cadtoy.mechanisms.crank_slider import CrankSlider
from cadtoy.mechanisms.double_cam import DoubleCam
from cadtoy.mechanisms.ellipse_cam import EllipseCam
from cadtoy.mechanisms.gear import Gear
from cadtoy.mechanisms.quick_return import QuickReturn
from cadtoy.mechanisms.snail_cam import SnailCam
from cadtoy.mechanisms.train_hand import TrainHand

PARTS: dict[str, type[Part]] = {c.TYPE: c for c in (
    EllipseCam, SnailCam, DoubleCam, CrankSlider, QuickReturn, Gear, BeltPulley)}

# every part class a design may hold: the fitted ones above and those a solver makes
# (a gear train's output, cadtoy.synthesis.gear_train)
ALL_PARTS: dict[str, type[Part]] = {**PARTS, TrainHand.TYPE: TrainHand}
