"""Per-part fitting (paper Eq. 3) and the best-of over Table 1's compatible part types.

``fit_part`` starts from closed-form guesses (primitive fit + the part's own inversion, see each
part's ``guesses``) and minimises the mean squared handle error with nlopt under the bounds
(LD_SLSQP, gradients by one batched central-difference stencil per call); if that leaves the
feasible set it re-settles the values the motion leaves free and, if still needed, runs again
with the feasibility margins as constraints (LD_SLSQP, then LN_COBYLA). One or more parameters
can be kept ``fixed`` (paper 5.5 constrained sampling).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import nlopt
import numpy as np

from cadtoy.mechanisms.base import Part
from cadtoy.mechanisms.registry import PARTS

CANDIDATES = {  # paper Table 1: output motion -> (part type, follower)
    "rotary_xz": (("gear", "turntable"),),
    "rotary_yz": (("crank_slider", "pin"), ("belt_pulley", "crank")),
    "linear_y": (("ellipse_cam", "translating_flat"), ("ellipse_cam", "translating_roller"),
                 ("snail_cam", "translating_roller"), ("double_cam", "translating_flat")),
    "linear_z": (("quick_return", "slider_z"),),
    "oscillating_xy": (("ellipse_cam", "rocker_z"), ("snail_cam", "rocker_z")),
    "oscillating_yz": (("ellipse_cam", "rocker_x"), ("snail_cam", "rocker_x"),
                       ("quick_return", "lever_tip")),
    "elliptical_yz": (("crank_slider", "coupler"),),
    "helical_y": (("ellipse_cam", "helical"), ("double_cam", "helical")),
}
EXTENSIONS = {  # beyond Table 1: a crank-slider's slider gives a straight line in any yz direction
    "linear_y": (("crank_slider", "slider"),),
    "linear_z": (("crank_slider", "slider"),),
}
STOPS = {nlopt.SUCCESS: "success", nlopt.STOPVAL_REACHED: "tolerance reached",
         nlopt.FTOL_REACHED: "ftol", nlopt.XTOL_REACHED: "xtol",
         nlopt.MAXEVAL_REACHED: "max evaluations", nlopt.MAXTIME_REACHED: "max time"}
BAD = 1e12  # finite stand-in for a NaN objective (COBYLA/SLSQP misbehave on NaN)


@dataclass(frozen=True, eq=False)
class FitResult:
    """A fitted part: ``rms_mm`` is sqrt(E / N) of Eq. 3; ``evaluations`` counts handle
    evaluations (stencil rows); ``stop`` says why the optimiser stopped."""

    part: Part
    rms_mm: float
    evaluations: int
    stop: str
    violations: tuple[str, ...]

    @property
    def feasible(self) -> bool:
        return not self.violations


def candidates_for(category: str, extended: bool = False) -> tuple[tuple[str, str], ...]:
    """(part type, follower) pairs that can produce ``category`` (paper Table 1), plus the
    documented extensions when ``extended``."""
    if category not in CANDIDATES:
        raise ValueError(f"motion category {category!r}; use one of {tuple(CANDIDATES)}")
    return CANDIDATES[category] + (EXTENSIONS.get(category, ()) if extended else ())


class _Problem:
    """Mean squared handle error and feasibility margins over the free parameters, scaled to
    [0, 1] by their bounds."""

    def __init__(self, part: Part, free: list[int], target, theta, lo, hi):
        self.part, self.free, self.target, self.theta = part, free, target, theta
        self.x0 = part.vector()
        self.lo, self.hi = lo[free], hi[free]
        self.span = np.maximum(self.hi - self.lo, 1e-9)
        self.all_free = list(free) == list(range(len(self.x0)))
        self.evals = 0
        self.best = (np.inf, None)
        self._eye = np.eye(len(free)) * 1e-7

    def full(self, U: np.ndarray) -> np.ndarray:
        if self.all_free:
            return self.lo + U * self.span
        V = np.repeat(self.x0[None], len(U), 0)
        V[:, self.free] = self.lo + U * self.span
        return V

    def mse(self, U: np.ndarray) -> np.ndarray:
        V = self.full(U)
        H = self.part._handles(self.part.batch(V), self.theta)
        self.evals += len(U)
        f = ((H - self.target) ** 2).sum(-1).mean(-1)
        return np.where(np.isfinite(f), f, BAD)

    def margins(self, U: np.ndarray) -> np.ndarray:
        m = self.part._margins(self.part.batch(self.full(U)))
        g = np.column_stack(list(m.values())) if m else np.zeros((len(U), 0))
        return np.where(np.isfinite(g), g, -1e3)

    def stencil(self, u: np.ndarray, h: float = 1e-7) -> np.ndarray:
        E = self._eye if h == 1e-7 and len(u) == len(self._eye) else np.eye(len(u)) * h
        return np.vstack([u, u + E, u - E])

    def objective(self, u, grad):
        k = len(u)
        U = self.stencil(u) if grad.size else u[None]
        f = self.mse(U)
        if grad.size:
            grad[:] = (f[1:k + 1] - f[k + 1:]) / 2e-7
        if f[0] < self.best[0]:
            self.best = (float(f[0]), u.copy())
        return float(f[0])

    def constraints(self, result, u, grad):
        k = len(u)
        U = self.stencil(u) if grad.size else u[None]
        g = -self.margins(U)  # nlopt wants <= 0
        result[:] = g[0]
        if grad.size:
            grad[:] = ((g[1:k + 1] - g[k + 1:]) / 2e-7).T


def _clip_part(part: Part, lo, hi) -> Part:
    v = part.vector()
    return part.with_vector(np.clip(v, lo, hi))


def _optimize(prob: _Problem, u0, mode: str, tol, max_evals, seed):
    """One nlopt run from ``u0``. ``mode`` "free": LD_SLSQP on the error alone; "slsqp": with
    the feasibility margins as constraints (stencil gradients); "cobyla": the same derivative-
    free, for margins that jump where a part's geometry changes branch."""
    nlopt.srand(seed)
    algorithm = nlopt.LN_COBYLA if mode == "cobyla" else nlopt.LD_SLSQP
    opt = nlopt.opt(algorithm, len(u0))
    if mode != "free":
        n_con = prob.margins(u0[None]).shape[1]
        opt.add_inequality_mconstraint(prob.constraints, np.full(n_con, 1e-6))
    if mode == "cobyla":
        opt.set_initial_step(0.02)
    opt.set_lower_bounds(np.zeros(len(u0)))
    opt.set_upper_bounds(np.ones(len(u0)))
    opt.set_min_objective(prob.objective)
    opt.set_stopval(tol * tol)
    opt.set_ftol_rel(1e-9)  # noisy targets never reach tol: stop when progress stalls
    opt.set_xtol_rel(1e-12)
    opt.set_maxeval(max_evals)
    prob.best = (np.inf, None)
    try:
        u = opt.optimize(u0)
        stop = STOPS.get(opt.last_optimize_result(), "stopped")
    except (nlopt.RoundoffLimited, nlopt.ForcedStop, nlopt.runtime_error, RuntimeError) as exc:
        u = prob.best[1] if prob.best[1] is not None and mode == "free" else u0
        stop = f"nlopt {type(exc).__name__}"
    return np.asarray(u), stop


def _feasible(prob: _Problem, u) -> bool:
    return bool((prob.margins(u[None]) >= -1e-6).all())


def _local(part: Part, free: list[int], target, theta, lo, hi, box, fixed, tol, max_evals,
           seed):
    """Refine ``part``: an unconstrained pass, the free values re-settled (``Part.settle``),
    then, only while still infeasible, a constrained SLSQP pass and a COBYLA one."""
    prob = _Problem(part, free, target, theta, lo, hi)
    u0 = np.clip((part.vector()[free] - prob.lo) / prob.span, 0, 1)
    f0 = prob.mse(u0[None])[0]
    if f0 <= tol * tol or not free:
        return part, f0, prob.evals, "tolerance reached at start"
    u, stop = _optimize(prob, u0, "free", tol, max_evals, seed)
    settled = part.with_vector(prob.full(u[None])[0]).settle(box, keep=fixed)
    u = np.clip((settled.vector()[free] - prob.lo) / prob.span, 0, 1)
    for mode in ("slsqp", "cobyla"):
        if _feasible(prob, u):
            break
        start = u0 if _feasible(prob, u0) else u
        u, stop = _optimize(prob, start, mode, tol, max_evals, seed)
        stop = f"{mode}, {stop}"
    return part.with_vector(prob.full(u[None])[0]), prob.mse(u[None])[0], prob.evals, stop


def fit_part(part_type: str, follower: str, target, theta, box_size, rng: np.random.Generator,
             fixed: dict | None = None, init: Part | None = None, *, tol: float = 1e-5,
             starts: int = 3, max_evals: int = 200) -> FitResult:
    """Fit one part to a handle trajectory.

    Args:
        part_type, follower: a registered type (``PARTS``) and one of its ``FOLLOWERS``.
        target: (N, 3) handle trajectory in the part's local frame, mm.
        theta: (N,) axis angles at the frames, rad.
        box_size: (3,) assembly box, mm (scales the bounds).
        rng: seeds nlopt.
        fixed: field -> value kept fixed (continuous ones are left out of the optimisation).
        init: start from this part instead of the closed-form guesses.
        tol: stop when the handle RMS error is below this, mm.
        starts: how many of the best guesses to refine.
        max_evals: nlopt evaluations (each one batched stencil) per optimiser run.
    """
    cls = PARTS.get(part_type)
    if cls is None:
        raise ValueError(f"part type {part_type!r}; use one of {tuple(PARTS)}")
    if follower not in cls.FOLLOWERS:
        raise ValueError(f"{part_type} follower {follower!r}; use one of {cls.FOLLOWERS}")
    target = np.asarray(target, float)
    theta = np.asarray(theta, float)
    fixed = dict(fixed or {})
    fields = {f.name for f in dataclasses.fields(cls)}
    if set(fixed) - fields:
        raise ValueError(f"{part_type}: cannot fix {sorted(set(fixed) - fields)}; its fields are "
                         f"{sorted(fields)}")
    guesses = [init] if init is not None else cls.guesses(follower, target, theta, box_size)
    if not guesses:
        guesses = [cls(follower=follower)]
    guesses = [dataclasses.replace(g, **fixed) if fixed else g for g in guesses]
    specs = guesses[0].param_specs(box_size)
    names = guesses[0].names()
    lo = np.array([s.lo for s in specs[:len(names)]])
    hi = np.array([s.hi for s in specs[:len(names)]])
    free = [i for i, n in enumerate(names) if n not in fixed]
    clipped = [_clip_part(g, lo, hi) for g in guesses]
    err = [float(((g.handle(theta) - target) ** 2).sum(1).mean()) for g in clipped]
    order = np.argsort(np.where(np.isfinite(err), err, np.inf))
    best, evals = None, len(clipped)
    for i in order[:starts]:
        if best is not None and not best[0][0] and err[i] > 4 * best[2]:
            break  # a feasible fit already beats this start by far
        seed = int(rng.integers(2**31 - 1))
        part, f, n, stop = _local(clipped[i], free, target, theta, lo, hi, box_size, fixed, tol,
                                  max_evals, seed)
        evals += n
        key = (bool(part.violations()), f)
        if best is None or key < best[0]:
            best = (key, part, f, stop)
        if not key[0] and f <= tol * tol:
            break
    _, part, f, stop = best
    return FitResult(part, float(np.sqrt(f)), evals, stop, tuple(part.violations()))


def best_fit(target, theta, box_size, rng: np.random.Generator,
             candidates) -> FitResult:
    """The best feasible fit (lowest RMS; infeasible ones only if nothing is feasible) over
    ``candidates``, a sequence of (part type, follower) pairs such as ``candidates_for(c)``."""
    results = [fit_part(t, f, target, theta, box_size, rng) for t, f in candidates]
    if not results:
        raise ValueError("best_fit needs at least one (part type, follower) candidate")
    return min(results, key=lambda r: (not r.feasible, r.rms_mm))
