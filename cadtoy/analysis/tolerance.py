"""The one tolerance record of target analysis: every threshold, with its unit, in one place."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class Tolerance:
    """Thresholds of target analysis. Relative values are fractions of the quantity named.

    Attributes:
        static: a trajectory whose peak-to-peak extent is at most ``static`` x box diagonal does not
            move (period None, k = 0).
        planar: principal spreads at most ``planar`` x the largest spread are flat: two such
            spreads make a line, one a planar curve; otherwise a space curve.
        angle: largest misalignment, rad, of a plane normal, line direction or helix axis with the
            world axis that names its plane or direction (Table 1).
        fit: a best primitive whose RMS residual exceeds ``fit`` x trajectory extent does not
            describe the motion: the category is "unsupported".
        exact: a simpler primitive whose RMS residual is at most ``exact`` x extent is taken even
            when a more general one fits better.
        evidence: a more general primitive replaces a simpler one only when its smaller residual
            is significant: F statistic above ``evidence`` (Gaussian noise alone exceeds 10 with
            probability at most about 1% at 8 frames, 0.2% at 50).
        significant: FFT amplitudes of at least ``significant`` x the peak amplitude count as
            present when the fundamental frequency is derived.
        bandwidth: mean-shift radius on the z of trajectory centres, x box diagonal (paper: 4%).
        perturb: offset of the perturbed handle point, x box diagonal (paper 5.2, rotation centres).
        wall: an axis end within ``wall`` x box length in x of its wall is extended to that wall.
    """

    static: float = 1e-6
    planar: float = 0.05
    angle: float = float(np.radians(10.0))
    fit: float = 0.05
    exact: float = 1e-3
    evidence: float = 10.0
    significant: float = 0.1
    bandwidth: float = 0.04
    perturb: float = 0.02
    wall: float = 0.2

    def __post_init__(self):
        bad = [f.name for f in fields(self) if not getattr(self, f.name) > 0]
        if bad:
            raise ValueError(f"Tolerance: {', '.join(bad)} must be > 0")
        if self.angle >= np.pi / 4:
            raise ValueError("Tolerance: angle must be < pi/4 rad (world planes stay distinct)")


DEFAULT = Tolerance()
