"""Primitive fits, best-primitive choice and Table 1 categories on synthetic trajectories."""

import numpy as np
import pytest

from cadtoy.analysis import CANDIDATES, analyze_handle

SCALE = 300.0  # mm, about a box diagonal
PEAK = np.sin(2 * np.pi * 12 / 50)  # largest sampled value of sin(2πt) at 50 frames

# shape -> (primitive, category, curve builder)
SHAPES = {
    "circle": ("circle", "rotary_yz", lambda c: c.circle(radius=20.0, plane="yz")),
    "line": ("line", "linear_y", lambda c: c.line(direction=(0, 1, 0), amplitude=15.0)),
    "arc": ("arc", "oscillating_xy", lambda c: c.arc(radius=30.0, plane="xy", swing=0.7)),
    "ellipse": ("ellipse", "elliptical_yz", lambda c: c.ellipse(a=20.0, b=12.0, plane="yz")),
    "helix": ("helix", "helical_y", lambda c: c.helix(radius=15.0, rise=10.0, swing=1.5)),
}


@pytest.mark.parametrize("shape", SHAPES)
def test_exact_shapes(curves, shape):
    primitive, category, build = SHAPES[shape]
    points = build(curves)
    h = analyze_handle(shape, points, SCALE)
    assert (h.primitive, h.category, h.k) == (primitive, category, 1)
    assert h.best.rms < 1e-6 * curves.size(points)
    assert h.candidates == CANDIDATES[category]
    assert h.planar == (shape != "helix")


@pytest.mark.parametrize("shape", SHAPES)
def test_noisy_shapes(curves, rng, shape):
    primitive, category, build = SHAPES[shape]
    points = curves.noisy(build(curves), rng, 0.01)
    h = analyze_handle(shape, points, SCALE)
    assert (h.primitive, h.category, h.k) == (primitive, category, 1)
    assert h.best.rms < 0.03 * curves.size(points)


def test_fitted_parameters(curves):
    c = analyze_handle("c", curves.circle(center=(60, 120, 40), radius=20.0), SCALE).best
    assert c.radius == pytest.approx(20.0)
    np.testing.assert_allclose(c.center, [60, 120, 40], atol=1e-9)
    np.testing.assert_allclose(c.normal, [1, 0, 0], atol=1e-12)
    assert c.winding == 1
    a = analyze_handle("a", curves.arc(radius=30.0, swing=0.7), SCALE).best
    assert (a.radius, a.swing) == (pytest.approx(30.0), pytest.approx(1.4 * PEAK))
    assert a.winding == 0 and a.coverage < 2 * np.pi - 1
    e = analyze_handle("e", curves.ellipse(a=20.0, b=12.0, plane="yz"), SCALE).best
    assert (e.a, e.b) == (pytest.approx(20.0), pytest.approx(12.0))
    np.testing.assert_allclose(e.major, [0, 1, 0], atol=1e-9)
    hx = analyze_handle("h", curves.helix(radius=15.0, rise=10.0, swing=1.5), SCALE).best
    np.testing.assert_allclose(hx.axis, [0, 1, 0], atol=1e-9)
    np.testing.assert_allclose(hx.point, [60, 120, 40], atol=1e-8)
    assert hx.radius == pytest.approx(15.0)
    assert hx.pitch == pytest.approx(2 * np.pi * 10.0)  # right-handed about +y
    assert hx.rise == pytest.approx(30.0 * PEAK)


def test_tilted_helix_axis(curves):
    """A general helix axis: the same helix rotated 30 degrees about z."""
    points = curves.helix(center=(0, 0, 0), radius=15.0, rise=8.0, swing=2.0)
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    h = analyze_handle("h", points @ rot.T + [100, 150, 60], SCALE)
    assert h.primitive == "helix" and h.best.rms < 1e-8
    np.testing.assert_allclose(np.abs(h.best.axis), np.abs(rot[:, 1]), atol=1e-9)
    assert h.category == "unsupported" and h.nearest == "helical_y"


# every Table 1 category from a trajectory producing it
CATEGORY_CURVES = {
    "rotary_xz": lambda c: c.circle(plane="xz"),
    "rotary_yz": lambda c: c.circle(plane="yz", k=2),
    "linear_y": lambda c: c.line(direction=(0, 1, 0)),
    "linear_z": lambda c: c.line(direction=(0, 0, -1), k=3),
    "oscillating_xy": lambda c: c.arc(plane="xy"),
    "oscillating_yz": lambda c: c.arc(plane="yz", swing=0.4),
    "elliptical_yz": lambda c: c.ellipse(a=15.0, b=25.0, plane="yz"),
    "helical_y": lambda c: c.helix(rise=-6.0),
}
TABLE_1 = {
    "rotary_xz": ("gear",),
    "rotary_yz": ("crank_slider", "belt_pulley"),
    "linear_y": ("ellipse_cam", "snail_cam", "double_cam"),
    "linear_z": ("quick_return",),
    "oscillating_xy": ("ellipse_cam", "snail_cam"),
    "oscillating_yz": ("ellipse_cam", "snail_cam", "quick_return"),
    "elliptical_yz": ("crank_slider",),
    "helical_y": ("ellipse_cam", "double_cam"),
}


@pytest.mark.parametrize("category", TABLE_1)
def test_each_category_maps_to_table_1(curves, category):
    h = analyze_handle(category, CATEGORY_CURVES[category](curves), SCALE)
    assert (h.category, h.nearest, h.reason) == (category, category, "")
    assert h.candidates == TABLE_1[category] == CANDIDATES[category]


@pytest.mark.parametrize(
    "build, nearest",
    [
        (lambda c: c.circle(plane="xy"), ("rotary_xz", "rotary_yz")),
        (lambda c: c.line(direction=(1, 0, 0)), ("linear_y", "linear_z")),
        (lambda c: c.line(direction=(0, 1, 1)), ("linear_y", "linear_z")),
        (lambda c: c.arc(plane="xz"), ("oscillating_xy", "oscillating_yz")),
        (lambda c: c.ellipse(plane="xy"), ("elliptical_yz",)),
        (lambda c: c.helix(axis=0), ("helical_y",)),
    ],
)
def test_outside_table_1_is_unsupported_with_nearest_candidates(curves, build, nearest):
    h = analyze_handle("h", build(curves), SCALE)
    assert h.category == "unsupported"
    assert h.nearest in nearest and h.candidates == CANDIDATES[h.nearest]
    assert "not in Table 1" in h.reason


def test_no_primitive_fits(curves):
    """A figure of eight fits nothing: unsupported, with the nearest category's candidates."""
    t = curves.times()
    points = np.column_stack([0 * t + 50, 120 + 20 * np.sin(2 * np.pi * t),
                              40 + 10 * np.sin(4 * np.pi * t)])
    h = analyze_handle("eight", points, SCALE)
    assert h.category == "unsupported" and "no primitive fits" in h.reason
    assert h.candidates == CANDIDATES[h.nearest]


@pytest.mark.parametrize("level", [0.0, 0.01, 0.02])
def test_preference_keeps_simple_primitives(curves, rng, level):
    """A noisy line is never a thin ellipse or a thin helix, a noisy circle never a round
    ellipse, although those fit the noise a little better."""
    for build, primitive in ((curves.line, "line"), (curves.circle, "circle")):
        for _ in range(5):
            h = analyze_handle("h", curves.noisy(build(), rng, level), SCALE)
            assert h.primitive == primitive


def test_near_circle_ellipse_is_ellipse_without_noise(curves):
    h = analyze_handle("e", curves.ellipse(a=20.0, b=19.0, plane="xz"), SCALE)
    assert (h.primitive, h.category) == ("ellipse", "unsupported")
    assert h.nearest == "elliptical_yz"
