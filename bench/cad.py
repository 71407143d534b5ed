"""CAD per toy: ``build_outputs`` (every solid, STEP, STL, 3MF, GIF and the checks) on a quick
synthesized design of the crocodile-feeding toy, cold (first gear build in the process) and
warm (the templates' gear cache filled), with the stages of the cold build."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from cadtoy.spec import load_toy
from cadtoy.synthesis.run import synthesize

ROOT = Path(__file__).resolve().parents[1]
ITERATIONS = int(os.environ.get("CADTOY_BENCH_CAD_ITERATIONS", "300"))
TOYS = ("crocodile-feeding",)


def run() -> list[tuple[str, float]]:
    rows = []
    start = time.perf_counter()
    import build123d  # noqa: F401  (the kernel's import, once per process)

    rows.append(("import build123d", time.perf_counter() - start))
    from cadtoy.cad import build_outputs

    for name in TOYS:
        toy = load_toy(ROOT / "examples" / name / "toy.yaml")
        s = synthesize(toy, toy.options.seed, ITERATIONS, progress=False)
        with tempfile.TemporaryDirectory() as folder:
            for label in ("", ", warm gear cache"):
                start = time.perf_counter()
                cad = build_outputs(s.toy, s.best.design, s.best.sim, Path(folder) / "out")
                rows.append((f"{name} CAD{label}", time.perf_counter() - start))
                if not label:
                    rows += [(f"  {stage}", seconds) for stage, seconds in cad["seconds"].items()
                             if stage != "total"]
            rows.append((f"  checks failed (count, {ITERATIONS} iterations)",
                         float(cad["failed"])))
    return rows


if __name__ == "__main__":
    for label, value in run():
        print(f"{label:50s} {value:8.2f}")
