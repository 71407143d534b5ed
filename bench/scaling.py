"""Synthesis time and memory against toy size (robustness issue): toys of 3-component chains,
each driven by a known ellipse cam, at three sizes up to 60 components, 20 chains, 200 frames;
time per (frame x part) should stay flat or fall."""

from __future__ import annotations

import resource
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from cadtoy.mechanisms.registry import PARTS
from cadtoy.spec import load_toy
from cadtoy.synthesis.run import synthesize

ITERATIONS = 300
SIZES = ((5, 50), (10, 100), (20, 200))  # (chains, frames)


def large_toy(path: Path, chains: int, frames: int) -> Path:
    """``chains`` chains of a free body lifted by an ellipse cam with two fixed riders, in two
    rows along a box long enough for the cams (components = 3 x chains)."""
    per_row = (chains + 1) // 2
    box = np.array([40.0 * per_row + 40, 80.0, 200.0])
    comps, handles = [], []
    theta = 2 * np.pi * np.arange(frames) / frames
    for i in range(chains):
        row, col = divmod(i, per_row)
        x, z = 40.0 + 40.0 * col, 60.0 + 80.0 * row
        cam = PARTS["ellipse_cam"](follower="translating_flat", a=14.0 + (i % 5), b=11.0,
                                   e=3.0 + (i % 3), phase=0.4 * i, rod=60.0)
        lift = cam.handle(theta)[:, 1]
        base = np.array([x, 40.0 + lift[0], z])
        motion = [[0, round(float(v - lift[0]), 9), 0, 1, 0, 0, 0] for v in lift]
        name = f"body-{i}"
        comps.append({"name": name, "parent": "base", "joint": {"type": "free"},
                      "shape": {"box": {"center": (base + [0, 6, 0]).tolist(),
                                        "size": [10, 12, 10]}},
                      "motion": {"frames": motion}})
        for k in range(2):
            comps.append({"name": f"rider-{i}-{k}", "parent": name, "joint": {"type": "fixed"},
                          "shape": {"sphere": {"center": (base + [0, 16 + 8 * k, 0]).tolist(),
                                               "radius": 3}}})
        handles.append({"component": name, "connection": "rigid", "point": base.tolist()})
    spec = {"cadtoy": 1, "name": f"large-{chains}", "frames": frames,
            "box": {"size": box.tolist()}, "components": comps, "handles": handles}
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def run() -> list[dict]:
    rows, base = [], None
    with tempfile.TemporaryDirectory() as tmp:
        for chains, frames in SIZES:
            toy = load_toy(large_toy(Path(tmp) / f"large-{chains}.yaml", chains, frames))
            start = time.perf_counter()
            s = synthesize(toy, 0, ITERATIONS, progress=False)
            seconds = time.perf_counter() - start
            parts = len(s.best.design.parts)
            per = seconds / (frames * parts)
            base = base or per
            worst = max(e.rms_error_mm for e in s.best.sim.errors().values())
            rows.append({"components": len(toy.components), "chains": chains, "frames": frames,
                         "parts": parts, "iterations": ITERATIONS, "seconds": seconds,
                         "ms per frame x part": 1e3 * per, "ratio to smallest": per / base,
                         "feasible": s.best.feasible, "worst rms mm": worst,
                         "peak MiB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024})
    return rows
