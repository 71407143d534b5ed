"""Inverse kinematics of one feature chain over the cycle (paper 4.3).

Targets are given in the chain anchor's frame-0 coordinates. What each connection asks:

- translational: the handle point on the component is at the handle position (3 residuals);
- rigid: the component's pose is the handle's pose, measured on the 8 corners of the component's
  frame-0 AABB (the TOYSPEC error measure), weighted 1/sqrt(8) so a rigid handle counts as much
  as one point;
- slotted: the handle position lies on the slot, a line fixed in the lever through the handle's
  frame-0 point along ``slot_direction`` (one-hinge chains only).

One-DOF chains are solved in closed form, vectorised over frames (a hinge: the angle maximising
sum w v.R(theta)q, an atan2; a slider: a projection). Longer chains use damped least squares
(Wampler 1986) in its Levenberg-Marquardt form: Marquardt's diagonal scaling, so hinge (rad) and
slider (mm) columns are damped alike, and a damping that shrinks while steps succeed (quadratic
convergence where the target is reachable) and grows when they fail. Chains whose handles leave
joints undetermined are refused when the chains are built (``FeatureChain.free_dof``).

The reference solver goes frame by frame, each frame warm-started from the previous frame's
solution (frame 0 from ``start[0]``, or the frame-0 pose), which keeps the elbow on the side it
starts on. The fast one solves all frames at once, each from its ``start`` (the target joint
values, or the previous solution), which keeps the elbow on the start's side. From the first
frame that it jumps to by JUMP more than the start does (it landed on another branch), or that
misses its target (from a poor start the solver can stall on a saddle, an arm stretched toward a
target it could reach bent), the reference takes over, warm-started from the frame before. The
reference stops at the first frame that misses its target: the chain is infeasible there.

Nothing is clamped: a residual above ``tol`` (default 1e-3 of the box diagonal, about 0.2 mm in a
200 mm box, below the 0.3 mm print clearance) or a joint value beyond its limits by as much
(``limit_slack``) makes the chain infeasible, reported with the first offending frame and the
component.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from cadtoy.kinematics.chain import FeatureChain, HandleMotion, _cross, slot_direction
from cadtoy.rigid import RigidMotion, identities
from cadtoy.spec.model import Joint

DAMPING = 1e-3  # initial Marquardt lambda, relative to the diagonal of J^T J
MAX_ITERATIONS = 60
MAX_HINGE_STEP = 0.5  # rad per iteration
JUMP = {"hinge": 0.5, "slider": 0.05}  # rad, fraction of the box diagonal: a branch change


@dataclass(frozen=True)
class Infeasibility:
    """Why a chain cannot follow its handles. ``kind``: "unreachable" (``value`` the residual,
    mm, ``bound`` the tolerance), "limit" (``value`` the joint value, rad or mm, ``bound`` the
    broken limit) or "singular" (the handle cannot turn the hinge: it is on its axis; ``value``
    its distance from the axis, mm). ``frame`` is the first offending frame; ``component`` the
    handle's component (unreachable) or the joint's (limit, singular)."""

    frame: int
    component: str
    kind: str
    value: float
    bound: float

    def __str__(self) -> str:
        what = {
            "unreachable": "handle unreachable, residual {v:.4g} mm > {b:.4g} mm",
            "limit": "joint value {v:.4g} beyond its limit {b:.4g}",
            "singular": "handle {v:.4g} mm from the hinge axis (< {b:.4g} mm) cannot turn it",
        }[self.kind]
        return f"frame {self.frame}: {self.component}: " + what.format(v=self.value, b=self.bound)


@dataclass(frozen=True, eq=False)
class IKResult:
    """``values`` (N, dof) joint values relative to frame 0 (rad, mm), in ``chain.components``
    order. ``residuals`` (N, H) per handle, mm: the point's distance from its target
    (translational), the RMS corner distance (rigid), the distance from the slot line (slotted).
    ``method``: "fixed" (no joint), "closed-form", "batched" or "sequential"; ``iterations``: DLS
    iterations summed over frames (0 for the closed forms). ``motions``: ``chain.forward(values)``,
    each solved component's motion in the anchor's frame-0 coordinates."""

    values: np.ndarray
    residuals: np.ndarray
    problems: tuple[Infeasibility, ...]
    iterations: int
    method: str
    motions: tuple[RigidMotion, ...]

    @property
    def feasible(self) -> bool:
        return not self.problems


@dataclass(frozen=True, eq=False)
class _Pairs:
    """One handle's residual points: ``local`` (P, 3) frame-0 points on the component that must
    reach ``goal`` (N, P, 3), anchor frame, each weighted ``weight``."""

    local: np.ndarray
    goal: np.ndarray
    weight: float
    node: int
    slot: np.ndarray | None


def solve_chain(
    chain: FeatureChain,
    targets: tuple[HandleMotion, ...],
    *,
    start: np.ndarray | None = None,
    tol: float | None = None,
) -> IKResult:
    """Joint values of ``chain`` following ``targets`` (one per ``chain.handles``, in the anchor's
    frame-0 coordinates) at every frame. ``start`` (N, dof): an initial guess per frame."""
    if len(targets) != len(chain.handles):
        raise ValueError(f"chain {chain.name!r} needs {len(chain.handles)} handle motions")
    tol = 1e-3 * chain.scale if tol is None else tol
    pairs = [_pairs(chain, i, m) for i, m in enumerate(targets)]
    n = len(targets[0].points)
    problems: list[Infeasibility] = []
    iterations = 0
    if chain.dof == 0:
        q, method = np.zeros((n, 0)), "fixed"
    elif chain.dof == 1:
        q, method = _closed_form(chain, pairs, start, tol, problems), "closed-form"
    elif start is None:
        q, iterations = _sequential(chain, pairs, np.zeros(chain.dof), tol)
        method = "sequential"
    else:
        start = np.asarray(start, float)
        q, iterations = _dls(chain, pairs, start)
        method = "batched"
        first = _first_doubtful(chain, q, start, _residuals(pairs, chain.forward(q)), tol)
        if first < n:  # the reference takes over from there, warm-started from the frame before
            q0 = q[first - 1] if first else start[0]
            q[first:], more = _sequential(chain, _frames(pairs, slice(first, None)), q0, tol)
            iterations, method = iterations + more, "sequential"
    motions = chain.forward(q)
    residuals = _residuals(pairs, motions)
    for handle, r in zip(chain.handles, residuals.T, strict=True):
        bad = (r > tol).nonzero()[0]
        if bad.size:
            problems.append(Infeasibility(int(bad[0]), handle.component, "unreachable",
                                          float(r[bad[0]]), tol))
    for i, (name, joint) in enumerate(zip(chain.components, chain.joints, strict=True)):
        if joint.limits is None:
            continue
        lo, hi = joint.limits
        slack = limit_slack(joint.type, tol, chain.scale)
        bad = ((q[:, i] < lo - slack) | (q[:, i] > hi + slack)).nonzero()[0]
        if bad.size:
            v = float(q[bad[0], i])
            problems.append(Infeasibility(int(bad[0]), name, "limit", v, lo if v < lo else hi))
    return IKResult(q, residuals, tuple(problems), iterations, method, tuple(motions))


def limit_slack(joint_type: str, tol: float, scale: float) -> float:
    """How far a joint may pass its limit before the chain counts as infeasible: the handle
    tolerance ``tol`` (mm) for a slider, the angle turning a lever of the box diagonal
    ``scale`` (mm) by it for a hinge (rad). A target touching its limit is then followed by
    mechanisms that reproduce it only to within the tolerance."""
    return tol if joint_type == "slider" else tol / scale


def _pairs(chain: FeatureChain, i: int, motion: HandleMotion) -> _Pairs:
    """The residual points of handle ``i`` driven by ``motion`` (anchor frame)."""
    handle = chain.handles[i]
    point = handle.point if motion.point is None else np.asarray(motion.point, float)
    points = np.asarray(motion.points, float)
    if handle.connection == "rigid":
        if motion.rotations is None:
            raise ValueError(f"rigid handle on {handle.component!r} needs rotations (N, 3, 3)")
        R = np.asarray(motion.rotations, float)
        local = chain.corners[i]
        goal = _rotated(R, local - point, points)
        return _Pairs(local, goal, _weights(chain)[0][i], chain.nodes[i], None)
    slot = slot_direction(chain.joints[0], point) if handle.connection == "slotted" else None
    return _Pairs(point[None], points[:, None, :], 1.0, chain.nodes[i], slot)


def _closed_form(chain, pairs, start, tol, problems) -> np.ndarray:
    """(N, 1) least-squares values of a one-joint chain; appends "singular" problems. The hinge
    angle is unwrapped over the cycle, frame 0 within pi of ``start[0]`` (or 0)."""
    joint, name = chain.joints[0], chain.components[0]
    goal = _joined([p.goal for p in pairs], axis=1)  # (N, P, 3)
    a = joint.axis
    if joint.type == "slider":
        _, w, total = _weights(chain)
        return (((goal - _joined([p.local for p in pairs])) @ a) @ w / total)[:, None]
    if all(h.connection == "rigid" for h in chain.handles):  # the points are the corners
        w, q_perp, turn, spread = _corner_arms(chain)
    else:
        w = _weights(chain)[1]
        q_perp, turn, spread = _arms(joint, _joined([p.local for p in pairs]), w)
    v = goal - joint.origin
    A = np.einsum("npi,pi,p->n", v, q_perp, w)
    B = np.einsum("npi,pi,p->n", v, turn, w)
    if pairs[0].slot is not None:  # the handle must stay off the hinge axis
        dist = np.linalg.norm(v[:, 0] - np.outer(v[:, 0] @ a, a), axis=1)
        bad = np.flatnonzero(dist < tol)
        if bad.size:
            problems.append(Infeasibility(int(bad[0]), name, "singular", float(dist[bad[0]]), tol))
    elif spread < tol:  # the handle points must be off the axis to turn it (at every frame)
        problems.append(Infeasibility(0, name, "singular", spread, tol))
    theta = np.arctan2(B, A)
    if np.abs(theta[1:] - theta[:-1]).max(initial=0.0) < np.pi:  # no jump to unwrap:
        theta[1:] += 0.0  # what np.unwrap would add (a -0.0 becomes 0.0)
    else:
        theta = np.unwrap(theta)
    ref = 0.0 if start is None else float(np.asarray(start)[0, 0])
    theta += 2 * np.pi * np.round((ref - theta[0]) / (2 * np.pi))
    return theta[:, None]


def _arms(joint: Joint, local: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """How points ``local`` (P, 3) weighted ``w`` (P,) turn with a hinge: their arms
    perpendicular to its axis (P, 3), ``axis x arm`` (P, 3) and their weighted RMS distance from
    the axis, mm."""
    q = local - joint.origin
    q_perp = q - np.outer(q @ joint.axis, joint.axis)
    return q_perp, _cross(joint.axis, q), float(np.sqrt(w @ (q_perp**2).sum(1) / w.sum()))


@lru_cache(maxsize=64)
def _weights(chain: FeatureChain) -> tuple[tuple[float, ...], np.ndarray, float]:
    """Per handle, the weight of each of its residual points (1/sqrt(8) on the 8 corners of a
    rigid handle, 1 on the one point of another); the squared weights (P,) of all the chain's
    residual points, handle after handle; and their sum. The same at every call."""
    rigid = [h.connection == "rigid" for h in chain.handles]
    weight = tuple(1 / np.sqrt(len(c)) if r else 1.0
                   for r, c in zip(rigid, chain.corners, strict=True))
    w = _joined([np.full(len(c) if r else 1, x**2)
                 for r, c, x in zip(rigid, chain.corners, weight, strict=True)])
    w.flags.writeable = False
    return weight, w, np.add.reduce(w)


@lru_cache(maxsize=64)
def _corner_arms(chain: FeatureChain) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The weights and ``_arms`` of a one-hinge chain whose handles are all rigid: their residual
    points are the corners, the same at every call."""
    w = _weights(chain)[1]
    return (w, *_arms(chain.joints[0], _joined(list(chain.corners)), w))


def _positions(motions: list[RigidMotion], p: _Pairs) -> np.ndarray:
    """(F, P, 3) current positions of the handle's residual points."""
    if p.node < 0:
        return np.broadcast_to(p.local, (len(p.goal), *p.local.shape))
    m = motions[p.node]
    return p.local @ m.R.transpose(0, 2, 1) + _per_point(m.t, len(p.local))


def _per_point(t: np.ndarray, points: int) -> np.ndarray:
    """``t`` (F, 3) to add to ``points`` points per frame (F, P, 3): a copy per point, the sum then
    far cheaper than one broadcasting ``t[:, None]`` (inner loops of 3 elements); the same sums."""
    return t[:, None] if points == 1 else np.repeat(t, points, axis=0).reshape(len(t), points, 3)


def _residuals(pairs: list[_Pairs], motions: list[RigidMotion]) -> np.ndarray:
    """(F, H) residuals of every handle at the configuration ``motions`` (``chain.forward``)."""
    out = []
    for p in pairs:
        m = motions[p.node] if p.node >= 0 else None
        if m is not None and m.R is identities(len(m.t)):
            # a slider's points, not rotated: x @ I is x but for the signs of zeros, squared away
            e = p.goal - (p.local + _per_point(m.t, len(p.local)))  # (N, P, 3)
        else:
            e = p.goal - _positions(motions, p)
        if p.slot is not None:
            d = np.einsum("nij,j->ni", motions[p.node].R, p.slot)
            e = e[:, 0] - np.einsum("ni,ni->n", e[:, 0], d)[:, None] * d
            out.append(np.linalg.norm(e, axis=1))
        else:
            e *= e
            d2 = e[..., 0] + e[..., 1]  # (N, P): np.add.reduce(e, 2) in its order, far cheaper
            d2 += e[..., 2]
            # .mean(1), without its overhead (nor that of the sums' wrappers); one point's: its own
            P = d2.shape[1]
            out.append(np.sqrt(d2[:, 0] if P == 1 else np.add.reduce(d2, 1) / P))
    return out[0][:, None].copy() if len(out) == 1 else np.column_stack(out)


def _dls(chain: FeatureChain, pairs: list[_Pairs], q: np.ndarray) -> tuple[np.ndarray, int]:
    """Damped least squares (Levenberg-Marquardt: a step is kept only if it lowers |e|^2, else
    the damping grows) on all frames of ``q`` (F, dof) at once, from ``q``. Returns the values
    and the iterations summed over frames."""
    q = q.copy()
    hinge = np.array([j.type == "hinge" for j in chain.joints])
    mu = np.full(len(q), DAMPING)
    e, J = _linearise(chain, pairs, q)
    cost = (e**2).sum(1)
    active = np.ones(len(q), bool)
    iterations = 0
    for _ in range(MAX_ITERATIONS):
        Jt = J.transpose(0, 2, 1)
        JtJ = Jt @ J
        diag = np.einsum("fii->fi", JtJ)
        damp = mu[:, None] * diag + 1e-15 * diag.max(1, keepdims=True) + 1e-300
        step = np.linalg.solve(JtJ + damp[:, :, None] * np.eye(chain.dof), Jt @ e[:, :, None])
        step = step[:, :, 0]
        big = np.abs(step[:, hinge]).max(1, initial=0.0)
        step *= np.minimum(1.0, MAX_HINGE_STEP / np.maximum(big, 1e-300))[:, None]
        trial = q + step
        e_new, J_new = _linearise(chain, pairs, trial)
        cost_new = (e_new**2).sum(1)
        keep = active & (cost_new <= cost)
        q[keep], e[keep], J[keep] = trial[keep], e_new[keep], J_new[keep]
        cost[keep] = cost_new[keep]
        mu = np.where(keep, np.maximum(mu / 10, 1e-15), mu * 10)
        iterations += int(active.sum())
        moved = (np.abs(step) * np.sqrt(diag)).max(1)  # mm
        active &= ~(keep & (moved < 1e-10 * chain.scale)) & (mu < 1e12)
        if not active.any():
            break
    return q, iterations


def _linearise(chain: FeatureChain, pairs, q) -> tuple[np.ndarray, np.ndarray]:
    """Stacked weighted residuals (F, m) and their Jacobian (F, m, dof) at values ``q``."""
    motions = chain.forward(q)
    es, Js = [], []
    for p in pairs:
        x = _positions(motions, p)
        es.append((p.weight * (p.goal - x)).reshape(len(q), -1))
        Js.append((p.weight * chain.jacobian(motions, p.node, x)).reshape(len(q), -1, chain.dof))
    return np.concatenate(es, 1), np.concatenate(Js, 1)


def _sequential(chain, pairs, q0: np.ndarray, tol: float) -> tuple[np.ndarray, int]:
    """The reference solver: frame by frame, each warm-started from the previous solution (frame
    0 from ``q0`` (dof,)). It stops at the first frame that misses a target by more than ``tol``:
    the later frames keep that frame's values."""
    n = len(pairs[0].goal)
    q = np.empty((n, chain.dof))
    prev, iterations = np.asarray(q0, float)[None], 0
    for j in range(n):
        frame = _frames(pairs, slice(j, j + 1))
        prev, it = _dls(chain, frame, prev)
        q[j:] = prev[0]
        iterations += it
        if _residuals(frame, chain.forward(prev)).max() > tol:
            break
    return q, iterations


def _joined(arrays: list[np.ndarray], axis: int = 0) -> np.ndarray:
    """``np.concatenate(arrays, axis)``, without its copy for one array."""
    return arrays[0] if len(arrays) == 1 else np.concatenate(arrays, axis)


def _rotated(R: np.ndarray, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(N, P, 3) points ``x`` (P, 3) rotated by ``R`` (N, 3, 3) and translated by ``t`` (N, 3) at
    every frame: ``np.einsum("nij,pj->npi", R, x) + t[:, None]`` summed in its order, each
    product over all frames at once (the einsum's inner loops run over 3 elements)."""
    Rt = R.transpose(2, 1, 0).copy()  # (j, i, N)
    xt = x.T[:, :, None, None]  # (j, P, 1, 1)
    out = xt[0] * Rt[0]  # (P, i, N)
    out += xt[2] * Rt[2]
    out += xt[1] * Rt[1]
    out += t.T
    # C order: what follows sums in the order of its memory layout
    return np.ascontiguousarray(out.transpose(2, 0, 1))


def _frames(pairs: list[_Pairs], frames: slice) -> list[_Pairs]:
    return [_Pairs(p.local, p.goal[frames], p.weight, p.node, p.slot) for p in pairs]


def _first_doubtful(chain, q, start, residuals, tol) -> int:
    """The first frame that misses its target, or that ``q`` jumps to by JUMP more than
    ``start`` does (another branch); N if none."""
    limit = np.array([JUMP[j.type] * (1.0 if j.type == "hinge" else chain.scale)
                      for j in chain.joints])
    jumps = (np.abs(np.diff(q, axis=0) - np.diff(start, axis=0)) > limit).any(1)
    bad = np.flatnonzero((residuals > tol).any(1) | np.concatenate([[False], jumps]))
    return int(bad[0]) if bad.size else len(q)
