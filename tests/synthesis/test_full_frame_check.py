"""The search samples frames for its collision tests: a turn of the fastest axis gets at least
``SEARCH_FRAMES`` of them, and the result is tested on every frame (`anneal._checked`)."""

from __future__ import annotations

from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest

from cadtoy.synthesis import anneal as A
from cadtoy.synthesis.evaluate import SEARCH_FRAMES, search_stride


def _design(*turns, still=()):
    """A stand-in `Design`: an axis per entry of ``turns``, each turning one part whose proxies
    move, or stay the same on every frame for the axes numbered in ``still``."""
    axes = [SimpleNamespace(name=i, turns=Fraction(t)) for i, t in enumerate(turns)]

    def on_axis(i):
        proxy = SimpleNamespace(static=i in still)
        return [SimpleNamespace(part=SimpleNamespace(proxies=lambda theta: [proxy]))]

    return SimpleNamespace(axes=axes, on_axis=on_axis)


@pytest.mark.parametrize(("frames", "turns", "still", "stride"), [
    (50, (1,), (), 4), (100, (1, 4, 2, 1), (), 2), (50, (1, 2), (), 2), (144, (12,), (), 1),
    (20, (1,), (), 1), (100, (Fraction(1, 4), 1), (), 8), (144, (12,), (0,), 12),
    (100, (1, 4, 2), (1,), 4)])
def test_the_fastest_moving_axis_gets_enough_frames_a_turn(frames, turns, still, stride):
    assert search_stride(frames, _design(*turns, still=still)) == stride
    fastest = max((-(-Fraction(t).numerator // Fraction(t).denominator)
                   for i, t in enumerate(turns) if i not in still), default=1)
    per_turn = len(range(0, frames, stride)) / fastest
    assert per_turn >= SEARCH_FRAMES or stride == 1


def _state(name: str, feasible: bool, total: float, full=None):
    """A stand-in `Evaluation`: ``full`` is what testing it on every frame gives."""
    e = SimpleNamespace(name=name, feasible=feasible, terms=SimpleNamespace(total=total),
                        design=name)
    e.full = full if full is not None else e
    return e


class _Search:
    """Records the states `_checked` tests on every frame."""

    toy, initial_axes, ignored = None, {}, frozenset()

    def __init__(self):
        self.tested = []

    def rescored(self, e):
        self.tested.append(e.name)
        return e.full


@pytest.fixture
def repair(monkeypatch):
    """`_checked`'s repair search, answering with ``repair.best`` and recording its start."""
    calls = []
    box = SimpleNamespace(best=_state("repaired", False, 0.0), calls=calls)

    def fake(evaluator, proposals, start, iterations, rng):
        calls.append((start, iterations, evaluator))
        return SimpleNamespace(best=box.best, evaluations=iterations)

    monkeypatch.setattr(A, "anneal", fake)
    monkeypatch.setattr(A, "Evaluator", lambda *args: "every frame")
    return box


def test_a_latest_best_clean_on_every_frame_is_the_result(repair):
    search = _Search()
    bests = [_state("a", True, 9.0), _state("b", True, 5.0)]
    best, more = A._checked(search, None, bests, bests[-1], np.random.default_rng(0))
    assert best.name == "b" and more == 0
    assert search.tested == ["b"] and not repair.calls


def test_a_repair_that_is_cheaper_wins_over_the_earlier_best(repair):
    search = _Search()
    bests = [_state("a", True, 9.0), _state("b", True, 7.0),
             _state("c", True, 5.0, full=_state("c-full", False, 5.0))]
    repair.best = _state("repaired", True, 6.0)
    best, more = A._checked(search, None, bests, bests[-1], np.random.default_rng(0))
    assert best.name == "repaired" and more == A.REPAIR
    assert repair.calls == [("c", A.REPAIR, "every frame")]  # from the colliding latest best
    assert search.tested == ["c", "b"]  # the walk back stops at the first clean one

    repair.best = _state("repaired", True, 8.0)  # dearer than the earlier best: it loses
    best, _ = A._checked(search, None, bests, bests[-1], np.random.default_rng(0))
    assert best.name == "b"


def test_a_failed_repair_walks_on_past_the_walk_back(repair):
    search = _Search()
    old = [_state("old", True, 3.0)]
    dirty = [_state(f"d{i}", True, 2.0, full=_state(f"d{i}-full", False, 2.0))
             for i in range(A.WALK_BACK + 2)]
    best, _ = A._checked(search, None, old + dirty, dirty[-1], np.random.default_rng(0))
    assert best.name == "old"
    assert len(search.tested) == len(dirty) + 1  # every state tested once, the latest first
    assert len(repair.calls) == 1


def test_no_feasible_best_is_tested_as_it_is(repair):
    search = _Search()
    least = _state("least", False, 1.0)
    best, more = A._checked(search, None, [], least, np.random.default_rng(0))
    assert best is least and more == 0 and not repair.calls
