"""Double cam: two ellipses of different size at an angular offset, combined into one plate
(two unequal lifts per turn).

``combine="union"`` takes the union of the two ellipses (both contain the axle, so the union's
radius is the larger of the two in every direction); ``"hull"`` takes its convex hull, which is
what a flat-faced follower touches and keeps the profile convex for a roller. For the kinematics
module's exact profile, pass that polyline to ``ProfileCam`` instead.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from part_templates._geometry import require, require_positive
from part_templates.cam import ProfileCam
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


def ellipse_radius(a: float, b: float, offset: float, angle: float,
                   theta: np.ndarray) -> np.ndarray:
    """Distance from the axle to an ellipse along directions ``theta`` (N,) rad -> (N,) mm.

    The ellipse has semi-axes a (major) and b, its centre ``offset`` from the axle along the
    major axis, which points at ``angle`` rad. The axle must lie inside (offset < a).
    """
    ux, uy = np.cos(theta - angle), np.sin(theta - angle)
    qa = ux**2 / a**2 + uy**2 / b**2
    qb = ux * offset / a**2
    qc = offset**2 / a**2 - 1.0
    return (qb + np.sqrt(qb**2 - qa * qc)) / qa


def double_cam_profile(a1: float, b1: float, a2: float, b2: float, offset1: float = 0.0,
                       offset2: float = 0.0, angle: float = 180.0, combine: str = "hull",
                       samples: int = 360) -> np.ndarray:
    """(M, 2) float CCW outline of two ellipses, the first's major axis along +X, the second's
    ``angle`` degrees counter-clockwise from it; ``combine`` is "union" or "hull"."""
    theta = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    r = np.maximum(ellipse_radius(a1, b1, offset1, 0.0, theta),
                   ellipse_radius(a2, b2, offset2, np.radians(angle), theta))
    points = np.column_stack([r * np.cos(theta), r * np.sin(theta)])
    if combine == "hull":
        points = points[ConvexHull(points).vertices]  # counter-clockwise in 2-D
    return points


class DoubleCam(ProfileCam):
    """A double-ellipse plate cam.

    Args:
        a1, b1: semi-axes of the first ellipse (major along +X at phase 0), mm, a1 >= b1.
        a2, b2: semi-axes of the second ellipse, mm, a2 >= b2.
        offset1, offset2: distance of each ellipse centre from the axle along its major axis,
            mm, in [0, a).
        angle: direction of the second major axis from the first, degrees.
        combine: "hull" (convex, for flat-faced followers) or "union".
        thickness, axle_diameter, axle_flat, set_screw, phase, printer: as ``ProfileCam``.
        samples: directions sampled around the axle.

    Attributes:
        a1, b1, a2, b2, offset1, offset2, angle, combine; plus the ``ProfileCam`` attributes.
    """

    def __init__(self, a1: float = 20.0, b1: float = 14.0, a2: float = 16.0, b2: float = 14.0,
                 offset1: float = 4.0, offset2: float = 2.0, angle: float = 180.0,
                 combine: str = "hull", thickness: float = 6.0, axle_diameter: float = 6.0,
                 axle_flat: float = 0.5, set_screw: float = 0.0, phase: float = 0.0,
                 printer: PrinterLike = DEFAULT_PRINTER, samples: int = 360):
        require_positive("DoubleCam", a1=a1, b1=b1, a2=a2, b2=b2)
        for i, (a, b, e) in enumerate(((a1, b1, offset1), (a2, b2, offset2)), start=1):
            require(a >= b, f"DoubleCam: b{i}={b!r} > a{i}={a!r}; pass the semi-major axis as "
                            f"a{i} (swap them and turn that ellipse's direction by 90)")
            require(0 <= e < a, f"DoubleCam: offset{i}={e!r}; pass 0 <= offset{i} < a{i} so "
                                f"that the axle lies inside ellipse {i}")
        require(combine in ("hull", "union"),
                f"DoubleCam: combine={combine!r}; pass 'hull' or 'union'")
        self.a1, self.b1, self.a2, self.b2 = a1, b1, a2, b2
        self.offset1, self.offset2, self.angle, self.combine = offset1, offset2, angle, combine
        super().__init__(double_cam_profile(a1, b1, a2, b2, offset1, offset2, angle, combine,
                                            samples),
                         thickness, axle_diameter, axle_flat, set_screw, phase, printer)
