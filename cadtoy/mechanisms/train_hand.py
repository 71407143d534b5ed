"""A component turned by a solved gear train (the clock's hands, paper Figure 8): an output
gear's shaft on an axle parallel to x. Report type ``gear_train`` (a documented extension of
TOYSPEC's part types). Its shape is fixed by the train solver (cadtoy.synthesis.gear_train):
no continuous parameters for the annealer to move; the train's gears are its collision proxies.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.base import FAB, Part


@dataclass(frozen=True, kw_only=True)
class TrainHand(Part):
    """Local frame as every part (the driving axis is local x, the part at x = 0), mm, rad.

    Attributes:
        centre: (y, z) of the output shaft, local.
        axis_sign: +1 when the component's hinge axis is +x, -1 for -x.
        ratio: component turns per axis turn about its hinge axis, exact.
        point: (x, y, z) the handle point at frame 0, local.
        gears: one (x, y, z, tip radius, face width, teeth, module, profile shift, tooth phase,
            turns per axis turn about +x) per gear of the train, local, mm, rad, for the CAD and
            the collision proxies (empty for the second output of a train, whose gears the first
            carries).
    """

    TYPE: ClassVar[str] = "gear_train"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("hand",)
    MESSAGES: ClassVar[dict[str, str]] = {}

    follower: str = "hand"
    centre: tuple[float, float] = (0.0, 0.0)
    axis_sign: int = 1
    ratio: Fraction = Fraction(1)
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gears: tuple[tuple, ...] = ()

    def names(self):
        return ()

    def _specs(self, box):
        return []

    def _angles(self, theta: np.ndarray) -> np.ndarray:
        """(N,) rotation about +x of the output at axis angles ``theta``."""
        return self.axis_sign * float(self.ratio) * np.asarray(theta, float)

    def _handles(self, p, theta):
        a = self._angles(theta)
        c, s = np.cos(a), np.sin(a)
        dy, dz = self.point[1] - self.centre[0], self.point[2] - self.centre[1]
        pts = np.column_stack([np.full(len(a), self.point[0]), self.centre[0] + c * dy - s * dz,
                               self.centre[1] + s * dy + c * dz])
        return pts[None]  # no continuous parameters: one batch row

    def _rotations(self, p, theta):
        return px.rot_x(self._angles(theta))[None]

    def _margins(self, p):
        return {}

    def proxies(self, theta) -> list[px.Proxy]:
        n = len(np.asarray(theta))
        out = [px.cylinder(f"gear-{i}", g[:3], [1, 0, 0], g[3], g[4], n)
               for i, g in enumerate(self.gears)]
        if not out:  # the shaft alone
            out.append(px.cylinder("shaft", (self.point[0], *self.centre), [1, 0, 0],
                                   FAB.hub, FAB.plate, n))
        return out

    @classmethod
    def guesses(cls, follower, target, theta, box_size):
        return []
