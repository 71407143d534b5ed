"""Driving-axis initialisation (paper 5.2, steps 1-3).

1. Cluster the trajectory centres m_i by z with a flat-kernel mean shift, radius
   ``tol.bandwidth`` x box diagonal (4% in the paper).
2. One axis per cluster, parallel to x, at the cluster's mean z and half the box height.
3. Split a cluster whose handles have different periods: one axis per period. "The driving axis
   with the lowest period remains the initial axis": the period 1/k is a fraction of the cycle, so
   the lowest period is the largest k (the fastest-turning group); it keeps the initial position
   and the slower groups are moved above it, in order of increasing period, evenly spaced in the
   upper half of the box (y0 + i H / (2 m), m groups, i = 1 .. m-1), so the top one stays a
   spacing below the top plate. An axis covers the x range of its handles' centres (from the
   first to the last centre with its period), extended to the nearest wall, and to both walls
   when both ends lie within ``tol.wall`` x box length of them.

The main (cranked) axis must span the box in x: of the axes that do, the one driving the most
handles (initial axes before split ones, then cluster order); when none does, the axis driving
the most handles is extended to both walls. Every other axis records the ``parent`` it is driven
from by a belt and the speed ratio k / k_parent, so that the axes form a tree rooted at the main
axis: each split axis hangs from its cluster's initial axis, each other initial axis from the
main axis. Axes are named "axis-1" (the main axis), "axis-2", ... in cluster (z ascending) then
split order.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from cadtoy.analysis.tolerance import DEFAULT, Tolerance
from cadtoy.spec.model import Box


@dataclass(frozen=True)
class DrivingAxis:
    """A driving axis parallel to x through (y, z), spanning x_lo .. x_hi, mm.

    Attributes:
        name: "axis-1", "axis-2", ... ("axis-1" is the main axis).
        y, z: position of the axis line, mm.
        x_lo, x_hi: extent along x, mm.
        k: turns per cycle (its angle is 2π k t + φ); the period is 1/k of the cycle.
        handles: names of the handles it drives.
        main: the cranked axis spanning the whole box.
        cluster: index of its z cluster (z ascending).
        split: moved above its cluster's initial axis by a period split.
        parent: the axis it is driven from by a belt (None for the main axis).
        ratio: turns of this axis per turn of ``parent`` (k / k_parent), None for the main axis.
    """

    name: str
    y: float
    z: float
    x_lo: float
    x_hi: float
    k: int
    handles: tuple[str, ...]
    main: bool = False
    cluster: int = 0
    split: bool = False
    parent: str | None = None
    ratio: Fraction | None = None

    @property
    def period(self) -> Fraction:
        """Period as a fraction of the cycle, 1/k."""
        return Fraction(1, self.k)

    @property
    def length(self) -> float:
        return self.x_hi - self.x_lo


def mean_shift_1d(values: np.ndarray, bandwidth: float) -> np.ndarray:
    """Flat-kernel mean shift of ``values`` (n,) with radius ``bandwidth``: (n,) int cluster
    labels, numbered by increasing cluster mode. Deterministic; follows scikit-learn's MeanShift
    (every point a seed, convergence at 1e-3 bandwidth, modes closer than the bandwidth merged
    keeping the one with more points in reach, each point to its nearest mode)."""
    values = np.asarray(values, float)
    modes = values.copy()
    for _ in range(300):
        inside = np.abs(modes[:, None] - values[None, :]) <= bandwidth
        new = (inside * values).sum(axis=1) / inside.sum(axis=1)
        done = np.abs(new - modes).max() <= 1e-3 * bandwidth
        modes = new
        if done:
            break
    reach = (np.abs(modes[:, None] - values[None, :]) <= bandwidth).sum(axis=1)
    kept: list[float] = []
    for i in np.lexsort((modes, -reach)):
        if all(abs(modes[i] - m) > bandwidth for m in kept):
            kept.append(float(modes[i]))
    kept.sort()
    return np.argmin(np.abs(values[:, None] - np.array(kept)[None, :]), axis=1)


def _reach_wall(lo: float, hi: float, box: Box, tol: Tolerance) -> tuple[float, float]:
    """Extend [lo, hi] to the nearer x wall, or to both when both ends are within reach."""
    wall_lo, wall_hi = float(box.min[0]), float(box.max[0])
    lo, hi = np.clip([lo, hi], wall_lo, wall_hi).tolist()
    left, right = lo - wall_lo, wall_hi - hi
    close = tol.wall * float(box.size[0])
    new_lo = wall_lo if left <= close or left <= right else lo
    new_hi = wall_hi if right <= close or right < left else hi
    return new_lo, new_hi


def driving_axes(
    handles: list[tuple[str, np.ndarray, int]], box: Box, tol: Tolerance = DEFAULT
) -> tuple[DrivingAxis, ...]:
    """Axes for ``handles`` (name, trajectory centre (3,) mm, k turns per cycle); handles with
    k = 0 (static) need no axis and are skipped. Returns the axes, main axis first."""
    moving = [(n, np.asarray(c, float), int(k)) for n, c, k in handles if k > 0]
    if not moving:
        return ()
    z = np.array([c[2] for _, c, _ in moving])
    labels = mean_shift_1d(z, tol.bandwidth * box.diagonal)
    y0 = float(box.min[1] + box.size[1] / 2)
    drafts: list[DrivingAxis] = []
    for cluster in range(labels.max() + 1):
        members = [h for h, lab in zip(moving, labels, strict=True) if lab == cluster]
        zc = float(np.mean([c[2] for _, c, _ in members]))
        ks = sorted({k for _, _, k in members}, reverse=True)
        for i, k in enumerate(ks):
            group = [(n, c) for n, c, kk in members if kk == k]
            xs = [c[0] for _, c in group]
            lo, hi = _reach_wall(min(xs), max(xs), box, tol)
            y = y0 + i * float(box.size[1]) / (2 * len(ks))
            names = tuple(n for n, _ in group)
            drafts.append(DrivingAxis("", y, zc, lo, hi, k, names, cluster=cluster, split=i > 0))
    wall_lo, wall_hi = float(box.min[0]), float(box.max[0])
    spans = [i for i, a in enumerate(drafts) if a.x_lo <= wall_lo and a.x_hi >= wall_hi]
    rank = {i: (-len(a.handles), a.split, i) for i, a in enumerate(drafts)}
    m = min(spans or rank, key=rank.__getitem__)
    drafts[m] = replace(drafts[m], x_lo=wall_lo, x_hi=wall_hi, main=True)
    order = [m] + [i for i in range(len(drafts)) if i != m]
    names = {i: f"axis-{j + 1}" for j, i in enumerate(order)}
    initial = {a.cluster: i for i, a in enumerate(drafts) if not a.split}
    out = []
    for i in order:
        a = drafts[i]
        if i == m:
            out.append(replace(a, name=names[i]))
            continue
        p = initial[a.cluster] if a.split else m
        ratio = Fraction(a.k, drafts[p].k)
        out.append(replace(a, name=names[i], parent=names[p], ratio=ratio))
    return tuple(out)
