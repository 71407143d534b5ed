"""Realizable motions are recovered (synthesis issue): a toy whose target is made by one known
part of each type, and one with two parts on two axes at different speeds, synthesizes to an rms
error <= 2% of the component's RMS displacement with no collision."""

from __future__ import annotations

import numpy as np
import pytest

from cadtoy.spec import load_toy
from cadtoy.synthesis.run import synthesize
from tests.synthesis.realizable import KNOWN, known_part, write_toy

ITERATIONS = 150


def rms_displacement(toy, name: str) -> float:
    comp = toy.component(name)
    corners = comp.shape.corners
    moved = comp.motion.apply(corners)
    return float(np.sqrt(np.mean(np.sum((moved - corners) ** 2, axis=-1))))


def check(toy, s) -> dict[str, float]:
    best = s.best
    assert best.feasible, best.problems
    assert best.collisions == 0
    errors = best.sim.errors()
    ratios = {}
    for c in toy.components:
        ratios[c.name] = errors[c.name].rms_error_mm / rms_displacement(toy, c.name)
    return ratios


@pytest.mark.parametrize("part_type", list(KNOWN))
def test_one_known_part_is_recovered(part_type, tmp_path):
    path = write_toy(tmp_path / "toy.yaml", f"known-{part_type.replace('_', '-')}",
                     [(known_part(part_type), 120.0, 80.0, 1)])
    toy = load_toy(path)
    s = synthesize(toy, seed=0, iterations=ITERATIONS, progress=False)
    ratios = check(toy, s)
    print(part_type, {k: f"{v:.2e}" for k, v in ratios.items()},
          [p.type for p in s.best.design.parts])
    assert max(ratios.values()) <= 0.02, ratios


def test_two_parts_on_two_axes_at_different_speeds(tmp_path):
    cam = known_part("ellipse_cam")
    path = write_toy(tmp_path / "toy.yaml", "two-speeds",
                     [(cam, 60.0, 40.0, 1), (cam, 180.0, 120.0, 2)])
    toy = load_toy(path)
    s = synthesize(toy, seed=0, iterations=ITERATIONS, progress=False)
    ratios = check(toy, s)
    axes = s.best.design.axes
    assert sorted(a.turns for a in axes) == [1, 2]
    assert [p.type for p in s.best.design.parts].count("belt_pulley") == 1
    assert max(ratios.values()) <= 0.02, ratios
