"""``cadtoy synth``: initialise, anneal, simulate and write the outputs (TOYSPEC "Outputs")."""

from __future__ import annotations

import dataclasses
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cadtoy import __version__
from cadtoy.spec.model import Toy
from cadtoy.synthesis import mechanism_file
from cadtoy.synthesis.anneal import AnnealResult, Progress, anneal
from cadtoy.synthesis.design import Design
from cadtoy.synthesis.evaluate import Evaluation, Evaluator, search_stride
from cadtoy.synthesis.initialize import Initial, initialize, keep_previous
from cadtoy.synthesis.moves import Proposals
from cadtoy.synthesis.outputs import atomic_folder, write_json, write_motion_csv
from cadtoy.synthesis.plot import plot_trajectories

KEEP_TOLERANCE = 0.01  # a previous part is kept when within 1% of the box diagonal, rms


@dataclass(frozen=True, eq=False)
class Synthesis:
    """A finished search: the toy it ran on (after decomposition), its start and result."""

    toy: Toy
    initial: Initial
    result: AnnealResult
    seed: int
    seconds: float

    @property
    def best(self) -> Evaluation:
        return self.result.best


def synthesize(toy: Toy, seed: int, iterations: int, *, constrained: bool = True,
               adaptive: bool = True, progress: bool | None = None,
               previous: Design | None = None) -> Synthesis:
    """One seeded search: the same toy and seed give the same design. ``previous``: a design
    of an earlier version of the toy to start from where it still fits (motion editing)."""
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    init = initialize(toy, rng)
    if previous is not None:
        init = keep_previous(init, previous, KEEP_TOLERANCE * init.toy.box.diagonal)
    toy = init.toy
    evaluator = Evaluator(toy, {a.name: a.position for a in init.design.axes},
                          stride=search_stride(toy.frames, init.design))
    slots = {c: t for c, t in init.targets.items()
             if next(h for h in toy.handles if h.component == c).connection == "slotted"}
    proposals = Proposals(toy, init.categories, slots, rng, constrained=constrained)
    if not adaptive:
        proposals.adapt = lambda: None
    result = anneal(evaluator, proposals, init.design, iterations, rng,
                    Progress(iterations, progress))
    return Synthesis(toy, init, result, seed, time.perf_counter() - start)


def _job(args) -> Synthesis:
    toy, seed, iterations, previous = args
    return synthesize(toy, seed, iterations, progress=False, previous=previous)


def best_of(toy: Toy, seed: int, iterations: int, jobs: int,
            previous: Design | None = None) -> Synthesis:
    """``jobs`` seeded restarts (seed, seed + 1, ...) in processes; the best feasible wins."""
    if jobs <= 1:
        return synthesize(toy, seed, iterations, previous=previous)
    with ProcessPoolExecutor(jobs) as pool:
        runs = list(pool.map(_job, [(toy, seed + i, iterations, previous)
                                    for i in range(jobs)]))
    return min(runs, key=lambda s: (not s.best.feasible, s.best.violation, s.best.terms.total))


def report(s: Synthesis, seconds: dict[str, float], cad_checks: dict | None) -> dict:
    best = s.best
    errors = best.sim.errors() if best.sim is not None else {}
    warnings = list(s.toy.warnings) + list(s.initial.warnings) + list(best.problems)
    for name, e in errors.items():
        if e.rms_error_mm > 0.03 * s.toy.box.diagonal:
            warnings.append(f"{name}: rms error {e.rms_error_mm:.3g} mm is more than 3% of the "
                            "box diagonal: no supported part makes this motion closely")
    out = {
        "cadtoy": __version__, "spec": s.toy.name, "seed": s.seed,
        "iterations": s.result.iterations, "seconds": seconds,
        "cost": {"total": best.terms.total, "motion": best.terms.motion,
                 "layout": best.terms.layout, "topology": best.terms.topology},
        "collisions": best.collisions,
        "collision_pairs": [{"parts": list(pair), "depth_mm": round(depth, 3)}
                            for pair, depth in sorted(best.depths.items())],
        "feasible": best.feasible,
        "components": {k: v.as_dict() for k, v in errors.items()},
        "parts": [{"name": p.name, "type": p.type, "follower": p.part.follower,
                   "axis": p.axis, "drives": p.drives} for p in best.design.parts],
        "axes": [{"name": a.name, "turns_per_cycle": str(a.turns), "main": a.main}
                 for a in best.design.axes],
        "search": {"evaluations": s.result.evaluations, "accepted": s.result.accepted,
                   "stop": s.result.stop},
        "warnings": warnings,
    }
    if cad_checks is not None:
        out["cad"] = cad_checks
    return out


def write_outputs(s: Synthesis, out: Path, no_cad: bool, started: float
                  ) -> tuple[bool, list[str]]:
    """Write every output into ``out`` atomically: (the design is feasible, the CAD checks that
    failed)."""
    best = s.best
    with atomic_folder(out) as tmp:
        write_json(tmp / "mechanism.json", mechanism_file.to_json(
            best.design, s.toy.name, s.seed, s.toy.options.decompose, spec_path=s.toy.path))
        if best.sim is not None:
            for name, motion in best.sim.motions.items():
                write_motion_csv(tmp / "motion" / f"{name}.csv", motion.rows())
            plot_trajectories(tmp / "trajectories.png", s.toy, best.sim.motions)
        cad_seconds, checks = 0.0, None
        if not no_cad:
            from cadtoy.cad import build_outputs  # lazy: build123d takes seconds to import

            t = time.perf_counter()
            checks = build_outputs(s.toy, best.design, best.sim, tmp)
            cad_seconds = time.perf_counter() - t
        seconds = {"total": time.perf_counter() - started, "synthesis": s.seconds,
                   "cad": cad_seconds}
        write_json(tmp / "report.json", report(s, seconds, checks))
    return best.feasible, list(checks["checks"]["failures"]) if checks else []


def run_synth(toy: Toy, out: Path, seed: int | None, iterations: int | None, no_cad: bool,
              jobs: int, start: Path | None = None) -> int:
    """The synth command after validation: exit 0 (feasible) or 3 (no feasible design)."""
    started = time.perf_counter()
    seed = toy.options.seed if seed is None else seed
    iterations = toy.options.iterations if iterations is None else iterations
    toy = dataclasses.replace(toy, options=dataclasses.replace(toy.options, seed=seed,
                                                               iterations=iterations))
    previous = mechanism_file.read(start)[0] if start is not None else None
    s = best_of(toy, seed, iterations, jobs, previous)
    feasible, failed = write_outputs(s, out, no_cad, started)
    for w in s.initial.warnings:
        print(f"warning: {w}", file=sys.stderr)
    for name in failed:  # as `cadtoy build` says them
        print(f"warning: CAD check {name} failed (see report.json cad.checks.{name})",
              file=sys.stderr)
    errors = s.best.sim.errors() if s.best.sim is not None else {}
    worst = max(errors.items(), key=lambda kv: kv[1].rms_error_mm, default=None)
    parts = ", ".join(p.name for p in s.best.design.parts if p.shares is None)
    print(f"{out}: {len(s.best.design.parts)} parts ({parts}), {s.best.collisions} collisions"
          + (f", worst rms error {worst[1].rms_error_mm:.3g} mm ({worst[0]})" if worst else "")
          + f", {time.perf_counter() - started:.1f} s")
    if not feasible:
        clashes = ", ".join(" vs ".join(pair) for pair in sorted(s.best.depths))
        print(f"cadtoy: no feasible design found ({'; '.join(s.best.problems) or 'collisions'}"
              f"{': ' + clashes if clashes else ''}); the report is in {out}", file=sys.stderr)
        return 3
    return 0
