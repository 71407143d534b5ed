"""The constrained-sampling refit and the search's caches agree with their plain forms."""

from __future__ import annotations

import numpy as np
import pytest

from cadtoy.spec import load_toy
from cadtoy.synthesis import cost, moves
from cadtoy.synthesis.evaluate import Evaluator
from cadtoy.synthesis.initialize import initialize
from cadtoy.synthesis.moves import Proposals, refine
from tests.conftest import EXAMPLES


@pytest.fixture(scope="module")
def start():
    init = initialize(load_toy(EXAMPLES / "waving-flag" / "toy.yaml"), np.random.default_rng(0))
    proposals = Proposals(init.toy, init.categories, {}, np.random.default_rng(1))
    return init, proposals


def reference_refine(part, fixed, target, theta, lo, hi, steps=moves.REFIT_STEPS):
    """The refit spelt out: every trial gets its own forward-difference Jacobian; a step that
    gains less than REFIT_GAIN of the error is the last."""
    v = part.vector()
    free = np.array([i for i in range(len(v)) if i != fixed])
    n = len(free)
    h = 1e-6 * np.maximum(1.0, np.abs(v[free]))

    def linearise(w):
        W = np.repeat(w[None], n + 1, 0)
        W[np.arange(1, n + 1), free] += h
        H = part._handles(part.batch(W), theta).reshape(n + 1, -1)
        return H[0] - target.ravel(), ((H[1:] - H[:1]) / h[:, None]).T

    r, J = linearise(v)
    lam = 1e-3
    for _ in range(steps):
        if not (np.isfinite(J).all() and np.isfinite(r).all()):
            break
        A, g, err = J.T @ J, J.T @ r, r @ r
        for k in range(moves.LM_TRIES):
            mu = lam * 4.0**k
            step = np.linalg.solve(A + mu * (np.diag(np.diag(A)) + 1e-9 * np.eye(n)), -g)
            w = v.copy()
            w[free] = np.clip(v[free] + step, lo[free], hi[free])
            r_new, J_new = linearise(w)
            if r_new @ r_new < err:
                v, r, J, lam = w, r_new, J_new, mu / 3
                break
        else:
            break
        if r @ r > (1 - moves.REFIT_GAIN) * err:
            break
    return part.with_vector(v)


def cases(init, proposals):
    """(part, fixed, target, theta, lo, hi) of a shape move on every driving part."""
    rng = np.random.default_rng(2)
    for p in init.design.parts:
        if p.drives is None or not p.part.names():
            continue
        theta = init.design.axis(p.axis).angles(init.toy.times)
        lo, hi = proposals.bounds(p.part)
        target = proposals.target(init.design, p)
        for _ in range(3):
            v = p.part.vector()
            i = int(rng.integers(len(v)))
            v[i] = np.clip(v[i] + rng.normal(0.0, proposals.default_sigma(p.part)[i]), lo[i],
                           hi[i])
            yield p.part.with_vector(v), i, target, theta, lo, hi


def error(part, target, theta):
    return float(((part.handle(theta) - target) ** 2).sum())


def test_the_refit_matches_the_reference_refit(start):
    init, proposals = start
    checked = 0
    for part, i, target, theta, lo, hi in cases(init, proposals):
        fast = refine(part, i, target, theta, lo, hi).vector()
        np.testing.assert_allclose(fast, reference_refine(part, i, target, theta, lo, hi)
                                   .vector(), rtol=1e-9, atol=1e-9)
        checked += 1
    assert checked


def test_the_refit_holds_its_parameter_and_never_worsens_the_fit(start):
    init, proposals = start
    for part, i, target, theta, lo, hi in cases(init, proposals):
        new = refine(part, i, target, theta, lo, hi)
        assert new.vector()[i] == part.vector()[i]
        assert np.all(new.vector() >= lo) and np.all(new.vector() <= hi)
        assert error(new, target, theta) <= error(part, target, theta)


def test_a_refit_ends_after_a_step_that_gains_little(start, monkeypatch):
    init, proposals = start
    steps = {}
    for gain in (0.0, 1.0):  # 1.0: every step gains less than all of the error
        monkeypatch.setattr(moves, "REFIT_GAIN", gain)
        steps[gain] = [refine(*case).vector() for case in cases(init, proposals)]
    one = [refine(*case, steps=1).vector() for case in cases(init, proposals)]
    np.testing.assert_array_equal(np.concatenate(steps[1.0]), np.concatenate(one))
    assert any((a != b).any() for a, b in zip(steps[0.0], one, strict=True))


def test_a_part_on_its_own_motion_is_left_where_it_is(start):
    init, proposals = start
    p = next(q for q in init.design.parts if q.drives is not None and q.part.names())
    theta = init.design.axis(p.axis).angles(init.toy.times)
    lo, hi = proposals.bounds(p.part)
    new = refine(p.part, 0, p.part.handle(theta), theta, lo, hi)
    assert error(new, p.part.handle(theta), theta) <= 1e-12


def test_the_target_is_kept_for_the_same_part_in_the_same_place(start):
    init, proposals = start
    p = next(q for q in init.design.parts if q.drives is not None)
    first = proposals.target(init.design, p)
    assert proposals.target(init.design, p) is first and not first.flags.writeable
    fresh = Proposals(init.toy, init.categories, {}, np.random.default_rng(1))
    np.testing.assert_array_equal(fresh.target(init.design, p), first)
    moved = init.design.with_part(p.replace(s=p.s + 1.0))
    again = proposals.target(moved, moved.part(p.name))
    assert again is not first
    np.testing.assert_allclose(again, fresh.target(moved, moved.part(p.name)))


def test_the_motion_cost_by_shares_is_eq_5(start):
    init, _ = start
    toy = init.toy
    ev = Evaluator(toy, {a.name: a.position for a in init.design.axes})
    sim = ev.evaluate(init.design).sim
    comps = toy.components
    handle_sim = np.stack([sim.motions[h.component].apply(h.point[None])[:, 0]
                           for h in toy.handles])
    whole = cost.motion_cost(handle_sim, ev.target_handle,
                             np.stack([sim.motions[c.name].t for c in comps]), ev.t_target,
                             np.stack([sim.motions[c.name].R for c in comps]), ev.R_target)
    assert ev.motion_cost(sim) == pytest.approx(whole, rel=1e-12, abs=1e-12)
    assert ev.motion_cost(sim) == ev.motion_cost(sim)  # the kept shares


def test_a_type_change_reuses_a_fit_made_for_about_the_same_target(start, monkeypatch):
    init, _ = start
    fits = []
    fit_part = moves.fit_part
    monkeypatch.setattr(moves, "fit_part", lambda *a, **k: fits.append(a[:2]) or fit_part(*a, **k))
    proposals = Proposals(init.toy, init.categories, {}, np.random.default_rng(1))
    target = proposals.target

    def change(shift):
        proposals.rng = np.random.default_rng(1)  # the same part and type each time
        monkeypatch.setattr(proposals, "target", lambda d, p: target(d, p) + [0, shift, 0])
        return proposals.type_change(init.design)[1].part

    first = change(0.0)
    assert len(fits) == 1
    assert change(0.0) is first and change(0.9 * moves.REUSE_FIT) is first and len(fits) == 1
    assert change(2.5 * moves.REUSE_FIT) is not first and len(fits) == 2


@pytest.mark.parametrize("n", range(1, 20))
def test_the_layout_sum_adds_as_numpy_does(n):
    rng = np.random.default_rng(n)
    for _ in range(50):  # magnitudes 1e-8 .. 1e7: most orders of adding round differently
        values = (rng.random(n) * 10.0 ** rng.integers(-8, 8, n)).tolist()
        assert cost._sum(values) == float(np.sum(values))
