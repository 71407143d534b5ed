"""The fast path of ``simulate(..., previous=...)`` (chains kept, solutions reused) gives the
same bits as simulating afresh, on every call a short search makes."""

from pathlib import Path

import numpy as np
import pytest

import cadtoy.synthesis.evaluate as evaluate
from cadtoy.kinematics import simulate
from cadtoy.spec import load_toy
from cadtoy.synthesis.run import synthesize

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("toy_name", ["lazy-drawer-2", "crocodile-feeding", "robot-dj"])
def test_reused_simulation_equals_a_fresh_one(monkeypatch, toy_name):
    toy = load_toy(EXAMPLES / toy_name / "toy.yaml")
    reused = []

    def checked(toy_, motions, previous=None, **kw):
        sim = simulate(toy_, motions, previous=previous, **kw)
        if previous is not None:
            fresh = simulate(toy_, motions, **kw)
            assert sim.joint_values.keys() == fresh.joint_values.keys()
            for name, q in fresh.joint_values.items():
                assert np.array_equal(sim.joint_values[name], q), name
            for name, m in fresh.motions.items():
                assert np.array_equal(sim.motions[name].R, m.R), name
                assert np.array_equal(sim.motions[name].t, m.t), name
            assert [str(p) for p in sim.problems] == [str(p) for p in fresh.problems]
            reused.append(toy_name)
        return sim

    monkeypatch.setattr(evaluate, "simulate", checked)
    synthesize(toy, toy.options.seed, 80, progress=False)
    assert len(reused) > 20  # the search did reuse earlier simulations
