"""The clock (paper Figure 8) through `cadtoy synth`: its hands turn at exactly 12:1 by tooth
counts and follow their targets; its mechanism.json rebuilds the same design."""

from __future__ import annotations

import json
from fractions import Fraction

from cadtoy.spec import load_toy
from cadtoy.synthesis import mechanism_file
from cadtoy.synthesis.run import synthesize
from tests.conftest import EXAMPLES


def test_clock_hands_exact_and_layout_round_trips():
    toy = load_toy(EXAMPLES / "clock" / "toy.yaml")
    s = synthesize(toy, seed=0, iterations=50, progress=False)
    assert s.best.feasible, s.best.problems
    hands = {p.drives: p.part for p in s.best.design.parts if p.type == "gear_train"}
    axis = s.best.design.axes[0]
    turns = {name: part.ratio * axis.turns for name, part in hands.items()}
    assert turns == {"hour-hand": Fraction(1), "minute-hand": Fraction(12)}
    assert turns["minute-hand"] / turns["hour-hand"] == 12
    errors = s.best.sim.errors()
    assert max(errors[n].rms_error_mm for n in hands) < 1e-6
    data = json.loads(json.dumps(mechanism_file.to_json(s.best.design, toy.name, 0, ())))
    again = mechanism_file.from_json(data)
    assert [p.part for p in again.parts] == [p.part for p in s.best.design.parts]
