"""The start's layout (issue 7): split axes stacked so rods do not cross axles, belts from an
axis each driven axis meets, a quick-return turned to fit the box, belts off other axles."""

from pathlib import Path

import numpy as np
import pytest

from cadtoy.analysis import analyze_toy
from cadtoy.mechanisms.quick_return import QuickReturn
from cadtoy.spec import load_toy
from cadtoy.synthesis.initialize import (
    AXLE_REACH,
    BELT_END,
    axes_from,
    initialize,
    reparent,
    restack,
)

SITE = Path(__file__).resolve().parents[2] / "examples" / "construction-site" / "toy.yaml"


@pytest.fixture(scope="module")
def site():
    toy = load_toy(SITE)
    return toy, analyze_toy(toy, frozenset())


def test_quick_return_twin_makes_the_same_motion():
    q = QuickReturn(follower="slider_z", r=34.2, d=68.4, pivot=np.pi, phase=0.3, guide=26.0,
                    ext=104.5, lat=2.0)
    theta = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    box = (300.0, 120.0, 180.0)
    (twin,) = q.twins(box)
    assert not twin.violations()
    assert np.allclose(twin.handle(theta), q.handle(theta), atol=1e-6)
    assert twin.d + twin.r < q.d + q.r  # the turned one is re-settled smaller
    assert QuickReturn(follower="lever_tip").twins(box) == []


def test_every_driven_axis_meets_its_parent(site):
    _, analysis = site
    axes = reparent(axes_from(analysis), site[0].box)
    by_name = {a.name: a for a in axes}
    for a in axes:
        if a.parent is not None:
            p = by_name[a.parent]
            assert min(a.x_hi, p.x_hi) - max(a.x_lo, p.x_lo) >= 2 * BELT_END


def test_no_handle_sits_under_a_higher_axle_of_its_cluster(site):
    _, analysis = site
    axes = restack(reparent(axes_from(analysis), site[0].box), analysis)
    y = {a.name: a.y for a in axes}
    assert sorted(y[a.name] for a in analysis.axes) == sorted(a.y for a in analysis.axes)
    for a in analysis.axes:
        for b in analysis.axes:
            if a.cluster != b.cluster or y[a.name] >= y[b.name]:
                continue
            for h in a.handles:
                x = analysis.handle(h).center[0]
                assert not b.x_lo - AXLE_REACH <= x <= b.x_hi + AXLE_REACH, (h, b.name)


def test_start_is_deterministic_and_belts_clear_other_axles(site):
    toy, _ = site
    one = initialize(toy, np.random.default_rng(0)).design
    two = initialize(toy, np.random.default_rng(0)).design
    assert [(p.name, p.s, p.part) for p in one.parts] == [(p.name, p.s, p.part) for p in two.parts]
    qr = next(p for p in one.parts if p.type == "quick_return")
    assert qr.part.pivot == pytest.approx(0.0, abs=1e-6)  # pivot above: inside the box
    for belt in (p for p in one.parts if p.to_axis is not None):
        lo, hi = np.array(belt.part.x_extent()) + belt.s
        for p in one.parts:
            if p is not belt and {p.axis, p.to_axis} & {belt.axis, belt.to_axis}:
                plo, phi = np.array(p.part.x_extent()) + p.s
                assert hi <= plo or phi <= lo, (belt.name, p.name)
