"""The cost C = C_a + C_l + C_t of paper section 5.3 (Eqs. 5-7) and the soft collision term.

Weights and thresholds are the paper's: w_p = 40; w1..w4 = 1, 5, 10, 5; δ = 1% of the box
diagonal; w_T = w_P = 10. The soft collision term C_c = exp(α Σ D_i) takes the paper's
α = 1e6 per metre (1e3 per mm of depth) and is capped at exp(50) so it stays finite; beyond the
cap the annealer compares colliding states by their summed depth (see anneal.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

W_P = 40.0
W_LAYOUT = (1.0, 5.0, 10.0, 5.0)
W_TYPES = 10.0
W_PARTS = 10.0
ALPHA = 1e3  # per mm of penetration depth (the paper's 1e6 per metre)
LOG_CAP = 50.0


@dataclass(frozen=True)
class CostTerms:
    """The terms of one state's cost; ``total`` excludes the soft collision term."""

    motion: float
    layout: float
    topology: float
    collision: float = 0.0

    @property
    def total(self) -> float:
        return self.motion + self.layout + self.topology

    @property
    def with_collision(self) -> float:
        return self.total + self.collision


def motion_cost(handle_sim: np.ndarray, handle_target: np.ndarray, t_sim: np.ndarray,
                t_target: np.ndarray, R_sim: np.ndarray, R_target: np.ndarray) -> float:
    """Eq. 5. ``handle_*`` (H, N, 3): initial handle points carried by the simulated and the
    target motions; ``t_*`` (C, N, 3) component translations; ``R_*`` (C, N, 3, 3) rotations.
    ||log(q_sim⁻¹ q_target)|| is half the relative rotation angle (rad)."""
    c = W_P * float(np.sum((handle_sim - handle_target) ** 2))
    c += float(np.sum((t_sim - t_target) ** 2))
    rel = np.einsum("cnji,cnjk->cnik", R_sim, R_target)
    cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    return c + float(np.sum((np.arccos(cos) / 2.0) ** 2))


def handle_motion_cost(handle_sim: np.ndarray, handle_target: np.ndarray) -> float:
    """One handle's share of Eq. 5: ``handle_*`` (N, 3) its initial point carried by the
    simulated and the target motion."""
    d = handle_sim - handle_target
    return W_P * float(np.add.reduce(d * d, None))


def component_motion_cost(t_sim: np.ndarray, t_target: np.ndarray, R_sim: np.ndarray,
                          R_target: np.ndarray) -> float:
    """One component's share of Eq. 5: ``t_*`` (N, 3) translations, ``R_*`` (N, 3, 3) rotations.
    `motion_cost` is the sum of these shares and of `handle_motion_cost` (up to rounding)."""
    d = t_sim - t_target
    cos = np.minimum(np.maximum((np.add.reduce(R_sim * R_target, (1, 2)) - 1.0) / 2.0, -1.0),
                     1.0)  # np.clip's floats, without its Python wrappers (the inner loop)
    half = np.arccos(cos) / 2.0
    return float(np.add.reduce(d * d, None)) + float(np.add.reduce(half * half))


def sigmoid(d: float) -> float:
    return 1.0 / (1.0 + math.exp(min(max(8.0 * d, -60.0), 60.0)))


def axis_layout_cost(centers, lo, hi, walls: tuple[float, float], delta: float) -> float:
    """The second and third terms of Eq. 6 for one driving axis. ``centers``, ``lo``, ``hi``
    (m,) are the x of the parts' AABB centres and sides; ``walls`` the axis ends, mm. In
    Python floats (a handful of parts: numpy's per-call cost would dominate), summed in the
    order ``np.sum`` takes."""
    if len(centers) == 0:
        return 0.0
    order = sorted(range(len(centers)), key=lambda i: centers[i])  # stable, as np.argsort
    l = [float(walls[0]), *(float(centers[i]) for i in order), float(walls[1])]
    bends = [l[i + 2] + l[i] - 2.0 * l[i + 1] for i in range(len(order))]
    spread = _sum([b * b for b in bends])
    floor = 1e-3 * delta
    g = [max(abs(float(lo[j]) - float(hi[i])), floor)  # the gaps between neighbours
         for i, j in zip(order[:-1], order[1:], strict=True)]
    near = _sum([sigmoid(x / delta) * math.exp(min(delta / x, 600.0)) for x in g])
    return W_LAYOUT[1] * spread + W_LAYOUT[2] * near


def _sum(values: list[float]) -> float:
    """``float(np.sum(values))``: numpy adds fewer than 8 values in order, more pairwise."""
    return sum(values) if len(values) < 8 else float(np.sum(values))


def layout_cost(axis_shift: np.ndarray, per_axis: float, handle_shift: np.ndarray) -> float:
    """Eq. 6: ``axis_shift`` (n, 2) yz moves of the axes from their initial place, ``per_axis``
    the summed `axis_layout_cost`, ``handle_shift`` (H, 3) handle moves on their components."""
    return (W_LAYOUT[0] * float(np.add.reduce(axis_shift ** 2, None)) + per_axis
            + W_LAYOUT[3] * float(np.add.reduce(handle_shift ** 2, None)))


def topology_cost(part_types: list[str]) -> float:
    """Eq. 7: w_T · (number of part types) + w_P · (number of parts)."""
    return W_TYPES * len(set(part_types)) + W_PARTS * len(part_types)


def collision_cost(depths: list[float]) -> float:
    """C_c = exp(α Σ D_i) for depths D_i in mm, capped at exp(LOG_CAP); 0 when nothing
    collides."""
    if not depths:
        return 0.0
    return float(np.exp(min(ALPHA * float(np.sum(depths)), LOG_CAP)))
