"""Synthesis per bundled example at the paper's 3000 iterations (median of
``CADTOY_BENCH_REPEATS`` runs), beside the paper's Table 2 times (2012 quad-core), the CAD
seconds and failed CAD checks of each result, and the convergence plot of the paper's Figure 6.
Each toy's runs are timed in a fresh process of their own, as ``cadtoy synth`` runs a toy (in
one process after the other toys' syntheses, lazy-drawer-2 took 3.51-3.57 s where it took
3.17-3.32 s first; after their CAD too, the same code measured 4.44 and 4.70 s).
``CADTOY_BENCH_CAD=0`` skips the CAD."""

from __future__ import annotations

import multiprocessing
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from cadtoy.spec import load_toy
from cadtoy.synthesis.run import synthesize

ROOT = Path(__file__).resolve().parents[1]
ITERATIONS = int(os.environ.get("CADTOY_BENCH_ITERATIONS", "3000"))
PAPER_SECONDS = {"robot-dj": 52, "crocodile-feeding": 36, "construction-site": 135,
                 "new-year": 96, "lazy-drawer-1": 62, "lazy-drawer-2": 37, "lazy-drawer-3": 33,
                 "clock": None}  # the clock (paper Figure 8) is not in Table 2
CAD = os.environ.get("CADTOY_BENCH_CAD", "1") != "0"
# synthesis seconds are the median of this many runs ("spread s": slowest less fastest): on a
# shared 2-core machine one run has come out 45% slow
REPEATS = int(os.environ.get("CADTOY_BENCH_REPEATS", "3"))
FIGURE_6_TOY = os.environ.get("CADTOY_BENCH_FIG6", "crocodile-feeding")


def toy_size(toy) -> tuple[int, int, int]:
    """(components, chains, frames); a chain is a component tree hanging from the base."""
    chains = sum(c.parent == "base" for c in toy.components)
    return len(toy.components), chains, toy.frames


def parts_list(design) -> str:
    counts: dict[str, int] = {}
    for p in design.parts:
        if p.shares is None:
            counts[p.type] = counts.get(p.type, 0) + 1
    return ", ".join(f"{n} {t}" for t, n in sorted(counts.items()))


def timed(spec: Path):
    """(wall s, cpu s) of each of ``REPEATS`` syntheses of the toy at ``spec`` (the same seed
    gives the same design each time) and the last one's result."""
    toy = load_toy(spec)
    runs = []
    for _ in range(REPEATS):
        start, cpu = time.perf_counter(), time.process_time()
        s = synthesize(toy, toy.options.seed, ITERATIONS, progress=False)
        runs.append((time.perf_counter() - start, time.process_time() - cpu))
    return runs, s


def run() -> list[dict]:
    rows = []
    spawn = multiprocessing.get_context("spawn")  # a fresh interpreter: not a copy of this one
    for name, paper in PAPER_SECONDS.items():
        spec = ROOT / "examples" / name / "toy.yaml"
        if not spec.exists():
            continue
        toy = load_toy(spec)
        with ProcessPoolExecutor(1, mp_context=spawn) as pool:
            runs, s = pool.submit(timed, spec).result()
        seconds, cpu = (float(np.median(x)) for x in zip(*runs, strict=True))
        spread = max(r[0] for r in runs) - min(r[0] for r in runs)
        errors = s.best.sim.errors() if s.best.sim is not None else {}
        worst = max((e.rms_error_mm for e in errors.values()), default=float("nan"))
        comps, chains, frames = toy_size(toy)
        rows.append({"toy": name, "components": comps, "chains": chains, "frames": frames,
                     "parts": parts_list(s.best.design), "feasible": s.best.feasible,
                     "collisions": s.best.collisions, "synth s": seconds,
                     "spread s": spread, "cpu s": cpu,
                     "paper s": paper if paper else "-",
                     "ratio": seconds / paper if paper else "-", "worst rms mm": worst,
                     "% of diagonal": 100 * worst / toy.box.diagonal, **cad_columns(s)})
    figure_6(ROOT / "out" / "bench" / "convergence.png")
    return rows


def cad_columns(s) -> dict:
    """"CAD s" (``build_outputs``: solids, STEP, STL, 3MF plates, GIF, checks) and the failed
    CAD checks of a synthesis result; empty when ``CAD`` is off."""
    if not CAD:
        return {}
    from cadtoy.cad import build_outputs

    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        cad = build_outputs(s.toy, s.best.design, s.best.sim, Path(folder) / "out")
        seconds = time.perf_counter() - start
    return {"CAD s": seconds, "plates": len(cad.get("plates", [])),
            "CAD failures": ",".join(cad["checks"]["failures"]) or "none"}


def figure_6(path: Path) -> None:
    """Best cost against iteration with and without constrained sampling and the adaptive
    Gaussian (paper Figure 6), on one example; the figure is written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    toy = load_toy(ROOT / "examples" / FIGURE_6_TOY / "toy.yaml")
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, cs, ag in (("plain annealing", False, False), ("+ constrained sampling", True,
                          False), ("+ adaptive Gaussian", False, True), ("both", True, True)):
        s = synthesize(toy, toy.options.seed, ITERATIONS, constrained=cs, adaptive=ag,
                       progress=False)
        h = np.where(np.isfinite(s.result.history), s.result.history, np.nan)
        ax.plot(np.arange(1, len(h) + 1), h, label=label)
    ax.set_yscale("log")
    ax.set_xlabel("iteration")
    ax.set_ylabel("best cost C(x)")
    ax.set_title(f"Convergence on {FIGURE_6_TOY} (paper Figure 6)")
    ax.legend()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print(f"convergence plot: {path.relative_to(ROOT)}")
