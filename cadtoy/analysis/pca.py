"""Principal component analysis of a trajectory: a point, a line, a planar or a space curve."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cadtoy.analysis.tolerance import DEFAULT, Tolerance

WORLD_PLANES = ("yz", "xz", "xy")  # indexed by the world axis of the plane normal


def flipped(v: np.ndarray) -> bool:
    """True when the largest-magnitude component of ``v`` (3,) is negative."""
    return bool(v[np.argmax(np.abs(v))] < 0)


def canonical(v: np.ndarray) -> np.ndarray:
    """The unit vector ``v`` (3,) signed so that its largest-magnitude component is positive."""
    return -v if flipped(v) else v


def world_axis(v: np.ndarray, tol: Tolerance = DEFAULT) -> int | None:
    """Index 0, 1, 2 of the world axis x, y, z that the unit ``v`` (3,) is parallel to within
    ``tol.angle``, else None."""
    i = int(np.argmax(np.abs(v)))
    return i if abs(v[i]) >= np.cos(tol.angle) else None


def world_plane(normal: np.ndarray, tol: Tolerance = DEFAULT) -> str | None:
    """"xy", "yz" or "xz": the world plane whose normal is ``normal`` (3,) within ``tol.angle``."""
    i = world_axis(normal, tol)
    return None if i is None else WORLD_PLANES[i]


@dataclass(frozen=True, eq=False)
class Pca:
    """Principal axes of an (N, 3) trajectory.

    Attributes:
        center: (3,) mean point, mm.
        axes: (3, 3) rows: unit principal directions, spread descending, each canonically signed
            (largest component positive).
        sigma: (3,) RMS spread along each row of ``axes``, mm.
        extent: largest peak-to-peak spread along a principal direction, mm (the trajectory size).
        dim: 0 a point (static), 1 a line, 2 a planar curve, 3 a space curve.
        plane: the world plane ("xy", "yz", "xz") of a planar (dim 2) trajectory, else None.
    """

    center: np.ndarray
    axes: np.ndarray
    sigma: np.ndarray
    extent: float
    dim: int
    plane: str | None

    @property
    def planar(self) -> bool:
        """2D in the paper's sense: a line or a planar curve (or a point)."""
        return self.dim <= 2

    @property
    def normal(self) -> np.ndarray:
        """(3,) the least-spread direction: the plane normal of a planar trajectory."""
        return self.axes[2]

    @property
    def direction(self) -> np.ndarray:
        """(3,) the most-spread direction: the direction of a line."""
        return self.axes[0]


def pca(points: np.ndarray, scale: float, tol: Tolerance = DEFAULT) -> Pca:
    """PCA of ``points`` (N, 3) mm; ``scale`` mm (box diagonal) sets the static threshold."""
    center = points.mean(axis=0)
    d = points - center
    _, s, vt = np.linalg.svd(d, full_matrices=False)
    axes = np.array([canonical(v) for v in vt])
    sigma = s / np.sqrt(len(points))
    extent = float(np.ptp(d @ axes.T, axis=0).max())
    if extent <= tol.static * scale:
        dim = 0
    else:
        dim = int(np.count_nonzero(sigma > tol.planar * sigma[0]))
    plane = world_plane(axes[2], tol) if dim == 2 else None
    for a in (center, axes, sigma):
        a.setflags(write=False)
    return Pca(center, axes, sigma, extent, dim, plane)
