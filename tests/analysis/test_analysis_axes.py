"""Driving-axis initialisation (paper 5.2 steps 1-3)."""

from fractions import Fraction

import numpy as np
import pytest

from cadtoy.analysis import analyze
from cadtoy.analysis.axes import driving_axes, mean_shift_1d

Y0 = 45.0  # half the 90 mm box height


def _handles(*specs):
    """(name, x, z, k) -> (name, centre, k) with the centres above the box."""
    return [(n, np.array([x, 120.0, z]), k) for n, x, z, k in specs]


def _tree_ok(axes):
    by = {a.name: a for a in axes}
    for a in axes:
        seen = a
        for _ in axes:
            if seen.main:
                break
            assert by[seen.parent].k * seen.ratio == seen.k
            seen = by[seen.parent]
        assert seen.main


def test_mean_shift_matches_scikit_learn(rng):
    from sklearn.cluster import MeanShift

    z = np.concatenate([rng.normal(c, 2.0, 6) for c in (20.0, 60.0, 130.0)])
    ours = mean_shift_1d(z, 12.0)
    theirs = MeanShift(bandwidth=12.0).fit(z[:, None]).labels_
    assert len(set(ours)) == 3
    pairs = set(zip(ours.tolist(), theirs.tolist(), strict=True))
    assert len(pairs) == 3  # the same partition
    assert np.all(np.diff([z[ours == c].mean() for c in range(3)]) > 0)  # numbered by z


def test_two_z_clusters_give_two_axes(curves, box):
    """Trajectories from analyze: two groups of centres in z, all period 1."""
    trajectories = {
        "a": curves.circle(center=(40, 120, 40), plane="yz"),
        "b": curves.line(center=(160, 120, 44), direction=(0, 1, 0)),
        "c": curves.arc(center=(200, 100, 121), plane="xy"),
        "d": curves.ellipse(center=(120, 120, 119), plane="yz"),
    }
    a = analyze(trajectories, box)
    assert len(a.axes) == 2
    back, front = sorted(a.axes, key=lambda ax: ax.z)
    assert back.z == pytest.approx(42.0) and front.z == pytest.approx(120.0)
    assert set(back.handles) == {"a", "b"} and set(front.handles) == {"c", "d"}
    assert back.y == front.y == Y0 and back.k == front.k == 1
    assert a.axis_of("c") is front
    main = a.main
    assert main.name == "axis-1" and (main.x_lo, main.x_hi) == (0.0, 240.0)
    other = a.axis("axis-2")
    assert (other.parent, other.ratio, other.split) == ("axis-1", Fraction(1), False)


def test_mixed_periods_split_an_axis(box):
    axes = driving_axes(
        _handles(("p1", 30, 40, 1), ("q1", 60, 42, 1), ("p2", 150, 40, 2), ("q2", 200, 38, 2)),
        box,
    )
    assert len(axes) == 2
    initial, split = axes  # main first; the split axis was not extended
    # the lowest period (1/2: k = 2) keeps the initial axis; period 1 moves up
    assert (initial.k, initial.y, initial.split, initial.main) == (2, Y0, False, True)
    assert (split.k, split.y, split.split) == (1, Y0 + 90.0 / 4, True)
    assert initial.z == split.z == pytest.approx(40.0)
    assert (split.parent, split.ratio) == (initial.name, Fraction(1, 2))
    assert split.period == Fraction(1) and initial.period == Fraction(1, 2)
    assert (split.x_lo, split.x_hi) == (0.0, 60.0)  # reaches the nearer wall
    assert (initial.x_lo, initial.x_hi) == (0.0, 240.0)  # main: spans the box
    assert set(split.handles) == {"p1", "q1"}


def test_three_periods_stack_up(box):
    """Figure 5: periods 1, 1/2 and 1/4 on one cluster give three axes."""
    axes = driving_axes(
        _handles(("a", 20, 80, 1), ("b", 100, 80, 2), ("c", 120, 82, 4), ("d", 220, 81, 4)),
        box,
    )
    by_k = {a.k: a for a in axes}
    assert sorted(by_k) == [1, 2, 4]
    assert [by_k[k].y for k in (4, 2, 1)] == [Y0, Y0 + 15.0, Y0 + 30.0]
    assert by_k[4].main and (by_k[4].x_lo, by_k[4].x_hi) == (0.0, 240.0)
    assert by_k[2].ratio == Fraction(1, 2) and by_k[1].ratio == Fraction(1, 4)
    assert all(a.y < box.max[1] for a in axes)
    _tree_ok(axes)


def test_main_axis_can_be_a_split_axis(box):
    """The period-1 handles span the box: that split axis is the main one, and the initial
    (faster) axis is driven from it."""
    axes = driving_axes(
        _handles(("a", 10, 60, 1), ("b", 120, 60, 1), ("c", 230, 60, 1), ("d", 100, 60, 3)),
        box,
    )
    main, initial = axes
    assert main.main and main.split and main.k == 1 and main.y > initial.y
    assert (initial.parent, initial.ratio) == (main.name, Fraction(3))
    _tree_ok(axes)


@pytest.mark.parametrize(
    "xs, extent",
    [
        ((20, 80), (0.0, 80.0)),  # near the left wall
        ((150, 200), (150.0, 240.0)),  # near the right wall
        ((100, 130), (0.0, 130.0)),  # both far: the nearer end (left, 100 < 110)
        ((30, 210), (0.0, 240.0)),  # both close: both ends
    ],
)
def test_axis_reaches_a_wall(box, xs, extent):
    handles = _handles(("m1", 5, 20, 1), ("m2", 235, 20, 1), ("m3", 120, 20, 1))
    handles += _handles(*[(f"h{i}", x, 130, 1) for i, x in enumerate(xs)])
    axes = driving_axes(handles, box)
    assert axes[0].main and (axes[0].x_lo, axes[0].x_hi) == (0.0, 240.0)
    assert (axes[1].x_lo, axes[1].x_hi) == extent


def test_static_handles_need_no_axis(box):
    assert driving_axes(_handles(("s", 50, 50, 0)), box) == ()
    axes = driving_axes(_handles(("s", 50, 50, 0), ("m", 50, 50, 1)), box)
    assert len(axes) == 1 and axes[0].handles == ("m",)
