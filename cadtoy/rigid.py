"""Rigid motions over a cycle: N frames of rotation and translation, vectorised.

A point p at frame 0 is at ``R[j] @ p + t[j]`` at frame j. Rows in files are
``tx, ty, tz, qw, qx, qy, qz`` (scalar-first quaternions).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.spatial.transform import Rotation


@lru_cache(maxsize=64)
def identities(n: int) -> np.ndarray:
    """(n, 3, 3) identity rotations, read-only (one array per n: the IK's inner loop)."""
    return np.broadcast_to(np.eye(3), (n, 3, 3))


@dataclass(frozen=True, eq=False)
class RigidMotion:
    """``R``: (N, 3, 3) float rotations; ``t``: (N, 3) float translations, mm."""

    R: np.ndarray
    t: np.ndarray

    @property
    def frames(self) -> int:
        return len(self.t)

    @classmethod
    def identity(cls, n: int) -> RigidMotion:
        return cls(np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), np.zeros((n, 3)))

    @classmethod
    def from_rows(cls, rows: np.ndarray) -> RigidMotion:
        """(N, 7) ``tx, ty, tz, qw, qx, qy, qz`` rows; quaternions are normalised."""
        rows = np.asarray(rows, float)
        q = rows[:, [4, 5, 6, 3]]
        return cls(Rotation.from_quat(q).as_matrix(), rows[:, :3].copy())

    def rows(self) -> np.ndarray:
        """(N, 7) rows ``tx, ty, tz, qw, qx, qy, qz`` with qw >= 0."""
        q = Rotation.from_matrix(self.R).as_quat()  # x, y, z, w
        q[q[:, 3] < 0] *= -1
        return np.column_stack([self.t, q[:, 3], q[:, :3]])

    @classmethod
    def about_axis(cls, origin: np.ndarray, axis: np.ndarray, angles: np.ndarray) -> RigidMotion:
        """Rotations by ``angles`` (N,) rad about the line through ``origin``, unit ``axis``."""
        R = Rotation.from_rotvec(np.outer(angles, axis)).as_matrix()
        t = origin - R @ origin
        return cls(R, t)

    @classmethod
    def along_axis(cls, axis: np.ndarray, distances: np.ndarray) -> RigidMotion:
        """Translations by ``distances`` (N,) mm along unit ``axis``."""
        n = len(distances)
        return cls(np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), np.outer(distances, axis))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """(P, 3) frame-0 points -> (N, P, 3) positions over the cycle."""
        return np.einsum("nij,pj->npi", self.R, np.asarray(points, float)) + self.t[:, None, :]

    def apply_each(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) one point per frame -> (N, 3)."""
        return np.einsum("nij,nj->ni", self.R, points) + self.t

    def compose(self, other: RigidMotion) -> RigidMotion:
        """``self ∘ other`` frame by frame: apply ``other`` first."""
        eye = identities(len(self.t))
        # I @ I is I exactly (products of 0 and 1): a copy, without the per-frame products
        R = eye.copy() if self.R is eye and other.R is eye else self.R @ other.R
        return RigidMotion(R, np.einsum("nij,nj->ni", self.R, other.t) + self.t)

    def inverse(self) -> RigidMotion:
        Rt = np.transpose(self.R, (0, 2, 1))
        return RigidMotion(Rt, -np.einsum("nij,nj->ni", Rt, self.t))

    def rotation_angles(self) -> np.ndarray:
        """(N,) rotation angle of each frame, rad."""
        c = (np.trace(self.R, axis1=1, axis2=2) - 1.0) / 2.0
        return np.arccos(np.clip(c, -1.0, 1.0))
