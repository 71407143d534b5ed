"""Simulated annealing over the design (paper 5.1, 5.4, 5.5).

f(x) = exp(-C(x)/T), a proposal accepted with probability min(1, f(x')/f(x)); T = 10, × 0.9
every 300 iterations; moves 0.7 shape / 0.2 layout / 0.1 topology; a type change is judged after
150 delayed-rejection shape moves on the new part; constrained sampling after each shape move;
per-part adaptive Gaussians from the best 30% every 300 iterations. Collision-freedom and IK
feasibility are hard constraints; a start that violates them is first driven out of violation
by the soft term (states compared by (IK problems, collision depth) first); after that the
uniform of the Metropolis test is drawn first, and a proposal costlier than it lets through is
not tested for collisions (`_limit`). The search tests
collisions on a subset of frames (``Evaluator.stride``); the result is tested on every frame
(`_checked`): when the latest best collides between the search's frames, a short search on every
frame from it competes with the latest earlier best that does not.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from itertools import islice

import numpy as np

from cadtoy.synthesis.design import Design
from cadtoy.synthesis.evaluate import Evaluation, Evaluator, is_static
from cadtoy.synthesis.moves import Proposals

T0 = 10.0
COOLING = 0.9
STAGE = 300
MOVE_ODDS = (0.7, 0.2, 0.1)
_MOVE_CDF = np.cumsum(MOVE_ODDS) / sum(MOVE_ODDS)
DELAYED = 150
DELAYED_BATCH = 15
REPAIR = 150  # iterations of the search on every frame from a best that collides between frames
WALK_BACK = 16  # earlier bests tested on every frame before the repair is tried


@dataclass(frozen=True, eq=False)
class AnnealResult:
    """The best state found. ``history`` (iterations,) is the best feasible cost after each
    iteration (inf before the first feasible state); ``evaluations`` counts full evaluations."""

    best: Evaluation
    iterations: int
    evaluations: int
    accepted: int
    history: np.ndarray
    stop: str


class Progress:
    """A one-line progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, total: int, enabled: bool | None = None):
        self.total = total
        self.enabled = sys.stderr.isatty() if enabled is None else enabled

    def show(self, i: int, T: float, best: float) -> None:
        if self.enabled and (i % 25 == 0 or i == self.total):
            width = 30
            done = int(width * i / max(self.total, 1))
            sys.stderr.write(f"\r[{'#' * done}{'.' * (width - done)}] {i}/{self.total} "
                             f"T={T:.3g} best={best:.6g}   ")
            if i == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def _limit(cur: Evaluation, T: float, rng: np.random.Generator) -> float:
    """The most a feasible proposal from ``cur`` may cost and be accepted: Metropolis's
    exp(-d / T) >= u (d = C' - C) for a uniform u drawn before the proposal is evaluated, so
    that one costlier than this need not be tested for collisions."""
    u = rng.random()
    return cur.terms.total - T * math.log(u) if u > 0.0 else math.inf


def _better(new: Evaluation, cur: Evaluation, T: float, rng: np.random.Generator,
            limit: float | None) -> bool:
    """Metropolis acceptance: with a ``limit`` (`_limit`), a feasible proposal up to it; in the
    escape phase (no limit), less violation always wins."""
    if limit is not None:
        return new.feasible and new.terms.total <= limit
    if new.violation != cur.violation:
        return new.violation < cur.violation
    d = new.terms.with_collision - cur.terms.with_collision
    return d <= 0 or rng.random() < np.exp(-d / T)


def anneal(evaluator: Evaluator, proposals: Proposals, start: Design, iterations: int,
           rng: np.random.Generator, progress: Progress | None = None) -> AnnealResult:
    """Run ``iterations`` proposals from ``start``; returns the best feasible state (or the
    least violating one when none was feasible)."""
    cur = evaluator.evaluate(start)
    hard = cur.feasible
    best = cur
    bests = [cur] if cur.feasible else []  # every new feasible best, in order
    evaluations, accepted = 1, 0
    history = np.full(iterations, np.inf)
    T = T0
    for i in range(iterations):
        if i and i % STAGE == 0:
            T *= COOLING
            proposals.adapt()
        kind = int(_MOVE_CDF.searchsorted(rng.random(), side="right"))  # rng.choice(3, p=...)
        # while escaping, half the shape and layout moves go to the colliding parts
        focus = [] if hard else sorted({n for pair in cur.depths for n in pair
                                        if not is_static(n)})
        if kind == 0:
            driving = [p for p in cur.design.parts if p.drives is not None]
            hot = [p for p in driving if p.name in focus]
            pool = hot if hot and rng.random() < 0.5 else driving
            p = pool[int(rng.integers(len(pool)))]
            new_part = proposals.shape(cur.design, p)
            design = None if new_part is None else cur.design.with_part(new_part)
        elif kind == 1:
            design = proposals.layout(cur.design, {n: b.swept[:, 0]
                                                   for n, b in cur.world.bodies.items()},
                                      focus if rng.random() < 0.5 else None)
        elif rng.random() < 0.5:
            design = _type_change(proposals, cur.design, rng)
        else:
            design = proposals.split_or_merge(cur.design)
        if design is not None:
            limit = _limit(cur, T, rng) if hard else None
            new = evaluator.evaluate(design, cur, feasible_only=hard,
                                     limit=math.inf if limit is None else limit)
            evaluations += 1
            if kind == 0:
                proposals.record(new_part, new.terms.with_collision)
            if _better(new, cur, T, rng, limit):
                cur = new
                accepted += 1
                hard = hard or cur.feasible
        if cur.feasible and (not best.feasible or cur.terms.total < best.terms.total):
            best = cur
            bests.append(cur)
        elif not best.feasible and cur.violation < best.violation:
            best = cur
        history[i] = best.terms.total if best.feasible else np.inf
        if progress is not None:
            progress.show(i + 1, T, best.terms.total)
    if evaluator.stride > 1:
        best, more = _checked(evaluator, proposals, bests, best, rng)
        evaluations += more
    stop = "iterations done" if best.feasible else "no feasible state found"
    return AnnealResult(best, iterations, evaluations, accepted, history, stop)


def _checked(evaluator: Evaluator, proposals: Proposals, bests: list[Evaluation],
             best: Evaluation, rng: np.random.Generator) -> tuple[Evaluation, int]:
    """``best`` with its collisions tested on every frame (the search tests a subset), and the
    evaluations this took beyond the rescorings. When it collides between the search's frames,
    the cheaper of two feasible states wins: the latest earlier best that does not collide (the
    last ``WALK_BACK`` tried first), and the best of ``REPAIR`` iterations of the search on
    every frame from it (driven out of the collision by the soft term first); failing both, the
    walk goes on through the older bests. Without a feasible best it is ``best`` so tested."""
    if not bests:
        return evaluator.rescored(best), 0
    latest = evaluator.rescored(bests[-1])
    if latest.feasible:
        return latest, 0
    older = (evaluator.rescored(e) for e in reversed(bests[:-1]))
    earlier = next((e for e in islice(older, WALK_BACK) if e.feasible), None)
    exact = Evaluator(evaluator.toy, evaluator.initial_axes, evaluator.ignored)
    repair = anneal(exact, proposals, bests[-1].design, REPAIR, rng)
    found = [e for e in (earlier, repair.best) if e is not None and e.feasible]
    if not found:
        found = [next((e for e in older if e.feasible), latest)]
    return min(found, key=lambda e: e.terms.total), repair.evaluations


def _type_change(proposals: Proposals, design: Design, rng: np.random.Generator
                 ) -> Design | None:
    """A type change with delayed rejection: the new part, fitted afresh, gets ``DELAYED``
    Gaussian shape moves on its own handle error (Eq. 3, paper 5.4) before the whole design is
    judged; they are drawn in rounds of ``DELAYED_BATCH`` from the current best and evaluated in
    one batched call, the best improving feasible one kept. They touch one part's handles only
    and count as one iteration."""
    change = proposals.type_change(design)
    if change is None:
        return None
    old, new = change
    part = new.part
    theta = proposals.angles(design.axis(new.axis))
    target = proposals.target(design, new)
    specs = proposals.specs(part)
    if not specs:
        return design.with_part(new, old)
    lo, hi = proposals.bounds(part)
    sigma = proposals.default_sigma(part)
    v = part.vector()
    err = float(((part.handle(theta) - target) ** 2).sum())
    for _ in range(DELAYED // DELAYED_BATCH):
        V = np.repeat(v[None], DELAYED_BATCH, 0)
        k = rng.integers(len(v), size=DELAYED_BATCH)
        rows = np.arange(DELAYED_BATCH)
        V[rows, k] = np.clip(V[rows, k] + rng.normal(0.0, sigma[k]), lo[k], hi[k])
        E = ((part._handles(part.batch(V), theta) - target) ** 2).sum((1, 2))
        for j in np.argsort(np.where(np.isfinite(E), E, np.inf)):
            if not E[j] < err:
                break
            moved = part.with_vector(V[j])
            if not moved.violations():
                part, v, err = moved, V[j], float(E[j])
                break
    return design.with_part(new.replace(part=part), old)
