"""Proposal moves of paper 5.4: shape (with 5.5's constrained sampling and per-part adaptive
Gaussians), layout (an axis in yz, a part along its axis) and topology (type change)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from numpy.linalg import _umath_linalg

from cadtoy.kinematics import target_motion
from cadtoy.mechanisms.base import Part
from cadtoy.mechanisms.fitting import CANDIDATES, candidates_for, fit_part
from cadtoy.rigid import RigidMotion
from cadtoy.spec.model import Toy
from cadtoy.synthesis.design import AxisState, Design, PlacedPart
from cadtoy.synthesis.initialize import REFIT_FRAMES, belt_room

ANGLE_STEP = np.radians(15.0)  # δ_s for angles (paper 5.4)
LENGTH_STEP = 1.0 / 20.0  # δ_s for lengths, of the box diagonal
TYPE_CHANGE_EVALS = 15  # optimiser iterations fitting the new part of a type change
NEAR = 0.01  # of the box diagonal: the layout cost's δ (Eq. 6)
NEAR_GAP = 0.25  # of δ: parts this close to a neighbour (exp(δ / gap) > e⁴ in Eq. 6) get ...
NEAR_ODDS = 0.5  # ... this share of the part slides, by steps of δ
FLIP_ODDS = 0.25  # of the slides under a handle: to the mirror place across it
REUSE_FIT = 1.0  # mm: a type change reuses a fit made for a target this close everywhere
FITS_KEPT = 8  # fits remembered per part, type and follower
REFIT_GAIN = 0.05  # a refit ends after a step that lowers the error by less than this share
REFIT_STEPS = 4  # Levenberg-Marquardt steps of one constrained-sampling refit
LM_TRIES = 4  # dampings tried at once in one Levenberg-Marquardt step
_POWERS = 4.0 ** np.arange(LM_TRIES)  # the dampings of one step, times lambda
_TRIALS = np.ones((LM_TRIES, 1, 1))  # A times this: one copy of A per trial
# np.linalg.solve's gufunc for one right-hand side without its checks and error-state context,
# a third of a refit's own time (numpy is pinned; the systems are positive definite, and a NaN
# ends the refit)
_solve1 = _umath_linalg.solve1


def refine(part: Part, fixed: int, target: np.ndarray, theta: np.ndarray, lo: np.ndarray,
           hi: np.ndarray, steps: int = REFIT_STEPS) -> Part:
    """Constrained sampling (paper 5.5): with parameter ``fixed`` held, at most ``steps`` damped
    Gauss-Newton (Levenberg-Marquardt) steps on the others towards ``target`` (N, 3). Each step
    tries the dampings lambda, 4 lambda, ... (``LM_TRIES`` of them) and takes the least damped
    trial that lowers the error; the refit stops when none does, or after a step that lowered
    it by less than ``REFIT_GAIN`` of itself. Bounds clip the steps.

    One batched handle evaluation per step gives every trial's residuals and the forward-
    difference Jacobian of the least damped trial, the one taken nine times in ten; a more
    damped trial gets its Jacobian from one more evaluation. (The gain stop changes every
    search's path; over seeds 0-7 of the paper's toys the results were as feasible and as
    costly as without it, and lazy-drawer-3 took 19% fewer instructions.)"""
    v = part.vector()
    free, rows = _free(len(v), fixed)
    n = len(free)
    if n == 0:
        return part
    x = v[free]  # the free values of v
    h = 1e-6 * np.maximum(1.0, np.abs(x))[:, None]
    bump = np.zeros((n + 1, len(v)))
    bump[rows, free] = h[:, 0]
    goal = target.ravel()
    lo, hi = lo[free], hi[free]
    diagonal = slice(None, None, n + 1)
    batch = np.empty((n + LM_TRIES, len(v)))  # trial 0 with its bumps, then the other trials

    def handles(V: np.ndarray) -> np.ndarray:
        """(K, 3N) handle points at parameter vectors ``V`` (K, len(v))."""
        return part._handles(part.batch(V), theta).reshape(len(V), -1)

    def jacobian_t(H: np.ndarray) -> np.ndarray:
        """(n, 3N) transposed forward differences from ``H`` (n + 1, 3N): a vector, its bumps."""
        return (H[1:n + 1] - H[:1]) / h

    H = handles(v + bump)
    r, JT = H[0] - goal, jacobian_t(H)
    lam = 1e-3
    for last in range(steps)[::-1]:
        A, err = JT @ JT.T, float(r @ r)
        dA = A.ravel()[diagonal]
        if not math.isfinite(err + float(A.trace())):  # a NaN or inf in J or r
            break
        lams = lam * _POWERS
        M = A * _TRIALS  # A + lambda (diag(A) + 1e-9 I), per trial
        M.reshape(LM_TRIES, n * n)[:, diagonal] += np.multiply.outer(lams, dA + 1e-9)
        X = _solve1(M, -(JT @ r), signature="dd->d")
        X += x
        np.maximum(X, lo, out=X)
        np.minimum(X, hi, out=X)
        W = np.empty((LM_TRIES, len(v)))  # the trials' vectors: v, the fixed value kept
        W[:] = v
        W[:, free] = X
        if last:  # no step follows the last: it needs no Jacobian
            np.add(W[0], bump, out=batch[:n + 1])
            batch[n + 1:] = W[1:]
            H = handles(batch)
            R = H[n:] - goal
            R[0] = H[0] - goal
        else:
            R = handles(W) - goal
        E = np.add.reduce(R * R, 1).tolist()
        k = next((j for j, e in enumerate(E) if e < err), None)
        if k is None:
            break
        v, x, r, lam = W[k], X[k], R[k], float(lams[k]) / 3
        if E[k] > (1.0 - REFIT_GAIN) * err:  # the step gained under REFIT_GAIN
            break
        if last:
            JT = jacobian_t(H if k == 0 else handles(v + bump))
    return part.with_vector(v)


@cache
def _free(size: int, fixed: int) -> tuple[np.ndarray, np.ndarray]:
    """(n,) indices of a vector of ``size`` values but ``fixed``, and (n,) 1 .. n: the rows
    of their forward-difference bumps (read-only)."""
    free = np.array([i for i in range(size) if i != fixed], dtype=np.intp)
    rows = np.arange(1, len(free) + 1)
    free.flags.writeable = rows.flags.writeable = False
    return free, rows


def rebelt(design: Design, axis: str, room: tuple[float, float]) -> Design | None:
    """Refit the belt-pulleys touching ``axis`` to its new place, ratios kept; None when no
    printable pulley pair gives a belt's ratio at the new distance (the axes' speeds would
    change) or none fits there at all. ``room``: the heights the pulleys should stay between
    (`cadtoy.synthesis.initialize.belt_room`; pairs inside it are preferred)."""
    from cadtoy.mechanisms.belt_pulley import BeltPulley

    for p in design.parts:
        if p.to_axis is not None and axis in (p.axis, p.to_axis):
            src, dst = design.axis(p.axis), design.axis(p.to_axis)
            belt = BeltPulley.for_ratio(p.part.ratio, src.position, dst.position, room)
            if belt.ratio != p.part.ratio or belt.violations():
                return None
            design = design.with_part(p.replace(part=belt))
    return design


def _key(p: PlacedPart) -> tuple[str, str, str]:
    """Adaptive step sizes belong to a part of one type and follower."""
    return (p.name, p.part.TYPE, p.part.follower)


@dataclass
class Proposals:
    """Move generator for one toy; ``sigma`` holds the adaptive per-part, per-parameter
    standard deviations (paper 5.5), ``history`` the samples they are estimated from."""

    toy: Toy
    categories: dict[str, str]
    slot_targets: dict[str, np.ndarray]  # component -> (N, 3) drive line of a slotted handle
    rng: np.random.Generator
    constrained: bool = True
    sigma: dict[tuple, np.ndarray] = field(default_factory=dict)
    history: dict[tuple, list[tuple[np.ndarray, float]]] = field(default_factory=dict)
    _cache: dict[tuple, object] = field(default_factory=dict)  # per part type and follower
    _fresh: dict[tuple, list] = field(default_factory=dict)  # [(target, fit)] per change
    _targets: dict[tuple, tuple[Part, np.ndarray]] = field(default_factory=dict)  # by place
    _motions: dict[str, RigidMotion] = field(default_factory=dict)  # `target_motion` by component
    _angles: dict[tuple[int, int], np.ndarray] = field(default_factory=dict)  # by turns

    @property
    def diag(self) -> float:
        return self.toy.box.diagonal

    def angles(self, a: AxisState) -> np.ndarray:
        """(N,) the axis' angles on the toy's frames, rad, read-only: one array per turns (keyed
        by its integers, as `Evaluator.theta`)."""
        key = (a.turns.numerator, a.turns.denominator)
        theta = self._angles.get(key)
        if theta is None:
            theta = self._angles[key] = a.angles(self.toy.times)
            theta.setflags(write=False)
        return theta

    def specs(self, part: Part) -> tuple:
        """The continuous parameters' specs of a part type and follower (cached)."""
        key = (part.TYPE, part.follower, "specs")
        if key not in self._cache:
            self._cache[key] = part.param_specs(self.toy.box.size)[:len(part.names())]
        return self._cache[key]

    def bounds(self, part: Part) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) of the continuous parameters (cached per part type and follower)."""
        key = (part.TYPE, part.follower, "bounds")
        if key not in self._cache:
            specs = self.specs(part)
            self._cache[key] = (np.array([s.lo for s in specs]), np.array([s.hi for s in specs]))
        return self._cache[key]

    def default_sigma(self, part: Part) -> np.ndarray:
        """δ_s of each continuous parameter (cached per part type and follower)."""
        key = (part.TYPE, part.follower, "sigma")
        if key not in self._cache:
            self._cache[key] = np.array([ANGLE_STEP if s.kind == "angle"
                                         else LENGTH_STEP * self.diag for s in self.specs(part)])
        return self._cache[key]

    def target(self, design: Design, p: PlacedPart) -> np.ndarray:
        """(N, 3) where the part's handle should go, local frame: the target motion of the
        current attachment point (paper 5.5 uses the actual, not the initial handle); for a
        slotted handle, the drive line found at initialisation."""
        offset = design.offset(p)
        if p.drives in self.slot_targets:
            return self.slot_targets[p.drives] - offset
        a = design.axis(p.axis)
        key = (id(p.part), p.drives, a.turns.numerator, a.turns.denominator, offset.tobytes())
        hit = self._targets.get(key)
        if hit is not None and hit[0] is p.part:  # a rejected move leaves the part as it was
            return hit[1]
        point = p.part.handle(a.angles(self.toy.times[:1]))[0] + offset
        motion = self._motions.get(p.drives)
        if motion is None:
            handle = next(h for h in self.toy.handles if h.component == p.drives)
            motion = self._motions[p.drives] = target_motion(self.toy, handle)
        target = motion.apply(point[None])[:, 0] - offset
        target.setflags(write=False)
        if len(self._targets) > 256:
            self._targets.clear()
        self._targets[key] = (p.part, target)
        return target

    # --- shape ----------------------------------------------------------------------------
    def shape(self, design: Design, p: PlacedPart, refit: bool = True) -> PlacedPart | None:
        """Change one parameter by a Gaussian step, then (``refit`` and constrained sampling
        on) refit the others with it fixed; None when the result is infeasible."""
        part = p.part
        names = part.names()
        if not names:
            return None
        specs = self.specs(part)
        i = int(self.rng.integers(len(names)))
        sigma = self.sigma[_key(p)] if _key(p) in self.sigma else self.default_sigma(part)
        v = part.vector()
        v[i] = min(max(float(v[i]) + self.rng.normal(0.0, sigma[i]), specs[i].lo), specs[i].hi)
        new = part.with_vector(v)
        slotted = p.drives is not None and self._connection(p) == "slotted"
        if refit and self.constrained and p.drives is not None and not slotted:
            theta = self.angles(design.axis(p.axis))
            lo, hi = self.bounds(part)
            step = max(1, len(theta) // REFIT_FRAMES)  # a proposal: a subsample will do
            new = refine(new, i, self.target(design, p)[::step], theta[::step], lo, hi)
        if new.violations():
            return None
        return p.replace(part=new)

    def _connection(self, p: PlacedPart) -> str:
        return next(h.connection for h in self.toy.handles if h.component == p.drives)

    def record(self, p: PlacedPart, cost: float) -> None:
        self.history.setdefault(_key(p), []).append((p.part.vector(), cost))

    def adapt(self) -> None:
        """Re-estimate each part's step sizes from its best 30% samples (paper 5.5)."""
        for key, samples in self.history.items():
            if len(samples) < 6:
                continue
            samples.sort(key=lambda s: s[1])
            top = np.array([s[0] for s in samples[:max(3, int(0.3 * len(samples)))]])
            if top.ndim != 2 or top.shape[1] == 0:
                continue
            floor = 1e-3 * LENGTH_STEP * self.diag
            self.sigma[key] = np.maximum(top.std(0), floor)
        self.history.clear()

    # --- layout ---------------------------------------------------------------------------
    def layout(self, design: Design, extents: dict[str, np.ndarray],
               focus: list[str] | None = None) -> Design | None:
        """Slide one axis in yz, or one part along its axis (equal odds; a linkage driving its
        handle by a bearing peg half the time under the handle, which stays, a quarter of
        those to the mirror place across the handle); ``extents`` gives
        each part's current (lo, hi) x extent, world, mm; the part is drawn from ``focus``
        (the colliding ones, while escaping a collision) when given, else ``NEAR_ODDS`` of the
        time from the parts crowding a neighbour (`_crowded`), if any, by small steps."""
        step = LENGTH_STEP * self.diag
        lo, hi = self.toy.box.min, self.toy.box.max
        if self.rng.random() < 0.5:
            a = design.axes[int(self.rng.integers(len(design.axes)))]
            y, z = np.array([a.y, a.z]) + self.rng.normal(0.0, step, 2)
            margin = 0.1 * self.toy.box.size
            if not (lo[1] + margin[1] < y < hi[1] - margin[1]
                    and lo[2] + margin[2] < z < hi[2] - margin[2]):
                return None
            moved = rebelt(design.with_axis(dataclasses.replace(a, y=float(y), z=float(z))),
                           a.name, belt_room(self.toy.box))
            return None if moved is None else self.follow(design, moved, a.name)
        delta = NEAR * self.diag
        if focus:
            pool = [q for q in design.parts if q.name in focus]
        elif (crowded := self._crowded(design, extents, NEAR_GAP * delta)) and (
                self.rng.random() < NEAR_ODDS):
            pool, step = crowded, delta  # a gap this narrow takes small steps to widen
        else:
            pool = list(design.parts)
        p = pool[int(self.rng.integers(len(pool)))]
        a = design.axis(p.axis)
        ds = float(self.rng.normal(0.0, step))
        under = p.drives is not None and p.part.follower in p.part.BEARING_PEGS and (
            self.rng.random() < 0.5)
        if under and self.rng.random() < FLIP_ODDS:  # to the other side of the handle
            ds = 2.0 * p.part.ox
        lo, hi = extents[p.name] + ds
        if (ds < 0 and lo < a.x_lo) or (ds > 0 and hi > a.x_hi):  # not further off the axis
            return None
        if under:
            # slide the linkage under its handle: the peg to the handle takes up the move
            # (the rod clears the component it drives for the peg's bearing block); a flip
            # hops over the component's room, which small slides cannot cross
            v = p.part.vector()
            i = p.part.names().index("ox")
            v[i] -= ds
            if not self.specs(p.part)[i].lo <= v[i] <= self.specs(p.part)[i].hi:
                return None
            part = p.part.with_vector(v)
            return None if part.violations() else design.with_part(p.replace(part=part,
                                                                              s=p.s + ds))
        group = {p.name, p.shares} | {q.name for q in design.parts if q.shares == p.name}
        for q in design.parts:
            if q.name in group:  # merged gear systems move together
                design = design.with_part(q.replace(s=q.s + ds))
        return design

    @staticmethod
    def _crowded(design: Design, extents: dict[str, np.ndarray], near: float
                 ) -> list[PlacedPart]:
        """The parts with another part on one of their axes ending within ``near`` mm along
        x (either way; merged gear systems, at one x, aside)."""
        out = []
        for p in design.parts:
            axes = {p.axis, p.to_axis} - {None}
            lo, hi = extents[p.name]
            for q in design.parts:
                if q is p or not axes & {q.axis, q.to_axis} or p.name == q.shares or (
                        q.name == p.shares):
                    continue
                q_lo, q_hi = extents[q.name]
                if min(abs(q_lo - hi), abs(lo - q_hi)) < near:
                    out.append(p)
                    break
        return out

    def follow(self, old: Design, new: Design, axis: str) -> Design:
        """After ``axis`` moved (``old`` -> ``new``), refit every part on it that drives a
        handle (not a slotted one) so its handle keeps its old attachment point: exactly when
        the part's handle offsets take the move (`Part.shifted`: its motion stays the same in
        the world), else all of its parameters, a few Levenberg-Marquardt steps towards that
        point's target seen from the new mount. A part whose refit breaks its own
        constraints keeps its shape."""
        if not self.constrained:
            return new
        theta = self.angles(new.axis(axis))
        step = max(1, len(theta) // REFIT_FRAMES)
        for p in new.parts:
            if p.axis != axis or p.drives is None or self._connection(p) == "slotted" or (
                    not p.part.names()):
                continue
            _, dy, dz = (old.offset(p) - new.offset(p)).tolist()
            part = p.part.shifted(dy, dz)
            if part is None or part.violations():
                target = self.target(old, old.part(p.name)) + old.offset(p) - new.offset(p)
                lo, hi = self.bounds(p.part)
                part = refine(p.part, -1, target[::step], theta[::step], lo, hi)
                if part.violations():
                    continue
            new = new.with_part(p.replace(part=part))
        return new

    # --- topology -------------------------------------------------------------------------
    def type_change(self, design: Design) -> tuple[str, PlacedPart] | None:
        """Replace a part by another type (or follower) that makes the same motion category,
        fitted afresh and named by its new type: (the old part's name, the new part). The
        caller then runs the delayed-rejection shape moves."""
        driving = [p for p in design.parts if self.categories.get(p.drives) in CANDIDATES]
        if not driving:
            return None
        p = driving[int(self.rng.integers(len(driving)))]
        category = self.categories[p.drives]
        options = [c for c in candidates_for(category) if c[0] in self.toy.options.parts
                   and c != (p.part.TYPE, p.part.follower)]
        if not options:
            return None
        part_type, follower = options[int(self.rng.integers(len(options)))]
        a = design.axis(p.axis)
        target = self.target(design, p)
        fits = self._fresh.setdefault((p.name, part_type, follower, a.turns), [])
        part = next((f for t, f in fits if np.abs(t - target).max() <= REUSE_FIT), False)
        if part is False:  # a change from about the same place fits the same
            try:
                fit = fit_part(part_type, follower, target, self.angles(a),
                               self.toy.box.size, self.rng, starts=1,
                               max_evals=TYPE_CHANGE_EVALS)
            except ValueError:
                fit = None
            part = fit.part if fit is not None and fit.feasible else None
            fits.insert(0, (target, part))
            del fits[FITS_KEPT:]
        if part is None:
            return None
        taken = {q.name for q in design.parts}
        n = 1 + sum(q.type == part_type for q in design.parts)
        while f"{part_type}-{n}" in taken:
            n += 1
        return p.name, p.replace(part=part, name=f"{part_type}-{n}")

    def split_or_merge(self, design: Design) -> Design | None:
        """Merge two gear systems on one axis that turn their outputs in opposite directions
        with the same bevel pair into one driving gear for both, or split a merged pair
        (paper 5.4, Figure 7d); None when no pair qualifies."""
        gears = [p for p in design.parts if p.type == "gear"]
        merged = [p for p in gears if p.shares]
        pairs = [(a, b) for i, a in enumerate(gears) for b in gears[i + 1:]
                 if not a.shares and not b.shares and a.axis == b.axis
                 and tuple(a.part.bevel) == tuple(b.part.bevel) and a.part.side != b.part.side
                 and not any(g.shares in (a.name, b.name) for g in merged)]
        options = [("merge", pair) for pair in pairs] + [("split", (p, None)) for p in merged]
        if not options:
            return None
        kind, (a, b) = options[int(self.rng.integers(len(options)))]
        if kind == "split":
            step = self.rng.normal(0.0, LENGTH_STEP * self.diag)
            return design.with_part(a.replace(shares=None, s=a.s + float(step)))
        return design.with_part(b.replace(shares=a.name, s=a.s))
