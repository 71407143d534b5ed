"""The annealer's Metropolis test, with its uniform drawn before the proposal is evaluated,
accepts a costlier feasible proposal with probability exp(-d / T)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from cadtoy.synthesis.anneal import _better, _limit
from cadtoy.synthesis.cost import CostTerms


def _state(total: float, feasible: bool = True):
    return SimpleNamespace(terms=CostTerms(total, 0.0, 0.0), feasible=feasible)


@pytest.mark.parametrize("d, T", [(0.0, 10.0), (5.0, 10.0), (20.0, 10.0), (3.0, 1.5)])
def test_a_costlier_proposal_is_accepted_with_the_metropolis_odds(d, T):
    rng = np.random.default_rng(1)
    cur, new = _state(100.0), _state(100.0 + d)
    n = 20000
    accepted = sum(_better(new, cur, T, rng, _limit(cur, T, rng)) for _ in range(n))
    p = np.exp(-d / T)
    assert abs(accepted / n - p) <= 4 * np.sqrt(p * (1 - p) / n) + 1e-12


def test_a_cheaper_proposal_is_always_accepted_and_an_infeasible_one_never():
    rng = np.random.default_rng(2)
    cur = _state(100.0)
    assert all(_better(_state(99.0), cur, 10.0, rng, _limit(cur, 10.0, rng))
               for _ in range(1000))
    assert not any(_better(_state(50.0, feasible=False), cur, 10.0, rng,
                           _limit(cur, 10.0, rng)) for _ in range(1000))
