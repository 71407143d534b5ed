"""The error measures of TOYSPEC.md (Outputs): the one place that computes them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cadtoy.rigid import RigidMotion
from cadtoy.spec.model import Toy


@dataclass(frozen=True)
class ComponentError:
    """``rms_error_mm``: RMS over frames and the 8 corners of the component's frame-0 AABB of the
    distance between the simulated and the target corner; ``max_error_mm``: the largest such
    distance; ``rms_rotation_deg``: RMS over frames of the angle of R_sim^-1 R_target."""

    rms_error_mm: float
    max_error_mm: float
    rms_rotation_deg: float

    def as_dict(self) -> dict[str, float]:
        """The ``report.json`` entry."""
        return {"rms_error_mm": self.rms_error_mm, "max_error_mm": self.max_error_mm,
                "rms_rotation_deg": self.rms_rotation_deg}


def rotation_angles(R: np.ndarray) -> np.ndarray:
    """(N,) angles, rad, of rotations (N, 3, 3); accurate near 0 and near pi (atan2 form)."""
    s = 0.5 * np.linalg.norm(
        np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], 1),
        axis=1,
    )
    c = 0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0)
    return np.arctan2(s, c)


def motion_error(
    corners: np.ndarray, simulated: RigidMotion, target: RigidMotion
) -> ComponentError:
    """The measures for one component with frame-0 AABB ``corners`` (8, 3)."""
    dR = simulated.R - target.R
    d = np.linalg.norm(corners @ dR.transpose(0, 2, 1) + (simulated.t - target.t)[:, None], axis=2)
    rel = simulated.R.transpose(0, 2, 1) @ target.R  # R_sim^-1 R_target, (N, 3, 3)
    angles = np.degrees(rotation_angles(rel))
    return ComponentError(
        float(np.sqrt(np.mean(d**2))), float(d.max()), float(np.sqrt(np.mean(angles**2)))
    )


def component_errors(toy: Toy, simulated: dict[str, RigidMotion]) -> dict[str, ComponentError]:
    """Per component (every component of ``toy``, in spec order): simulated against target."""
    return {
        c.name: motion_error(c.shape.corners, simulated[c.name], c.motion) for c in toy.components
    }
