"""Degenerate inputs give sensible answers, never exceptions; the rotation-centre perturbation."""

import subprocess
import sys

import numpy as np
import pytest

from cadtoy.analysis import HandleProbe, analyze, analyze_handle
from cadtoy.rigid import RigidMotion

SCALE = 300.0


def test_static_handle(box):
    a = analyze({"still": np.tile([50.0, 120.0, 40.0], (50, 1))}, box)
    h = a.handle("still")
    assert (h.k, h.period, h.primitive, h.category) == (0, None, "point", "static")
    assert h.fits == () and h.best is None and h.candidates == () and h.nearest is None
    assert a.axes == () and a.axis_of("still") is None and a.main is None


def test_eight_frames(curves):
    h = analyze_handle("c", curves.circle(plane="yz", n=8), SCALE)
    assert (h.primitive, h.category, h.k) == ("circle", "rotary_yz", 1)
    h = analyze_handle("l", curves.line(direction=(0, 0, 1), k=2, n=8), SCALE)
    assert (h.primitive, h.category, h.k) == ("line", "linear_z", 2)


@pytest.mark.parametrize(
    "y",
    [
        [0, 0, 10, 10, 20, 20, 10, 10],  # three positions
        [0, 10, 0, 10, 0, 10, 0, 10],  # toggling between two: the Nyquist frequency
        [0, 0, 0, 0, 0, 0, 0, 5],  # one jump
    ],
)
def test_collinear_points(y):
    y = np.asarray(y, float)
    points = np.column_stack([np.full_like(y, 50.0), 120.0 + y, np.full_like(y, 40.0)])
    h = analyze_handle("h", points, SCALE)
    assert (h.pca.dim, h.primitive, h.category) == (1, "line", "linear_y")
    assert h.k >= 1 and h.fits[0].rms == pytest.approx(0.0, abs=1e-12)


def test_four_frames_and_far_from_origin(curves):
    h = analyze_handle("c", curves.circle(n=4), SCALE)
    assert h.k == 1 and h.category in ("rotary_yz", "unsupported")
    far = analyze_handle("far", curves.circle(center=(1e5, 2e5, -3e5), plane="xz"), SCALE)
    assert (far.primitive, far.category) == ("circle", "rotary_xz")


@pytest.mark.parametrize(
    "points, message",
    [
        (np.zeros((50, 2)), "(N, 3)"),
        (np.zeros((3, 3)), "N >= 4"),
        (np.full((8, 3), np.nan), "NaN"),
    ],
)
def test_bad_trajectories_say_what_to_fix(box, points, message):
    with pytest.raises(ValueError, match=r"handle 'bad'") as err:
        analyze({"bad": points}, box)
    assert message in str(err.value)


def test_no_handles(box):
    a = analyze({}, box)
    assert a.handles == () and a.axes == ()


def _probe(motion: RigidMotion, point) -> HandleProbe:
    point = np.asarray(point, float)
    return HandleProbe(point, lambda p: motion.apply(p[None])[:, 0])


T = np.arange(50) / 50
CENTRE = np.array([150.0, 120.0, 80.0])


def test_turntable_centre_is_perturbed(box):
    spin = RigidMotion.about_axis(CENTRE, np.array([0.0, 1.0, 0.0]), 2 * np.pi * T)
    assert analyze_handle("t", spin.apply(CENTRE[None])[:, 0], box.diagonal).category == "static"
    h = analyze({"t": _probe(spin, CENTRE)}, box).handle("t")
    assert (h.primitive, h.category, h.k) == ("circle", "rotary_xz", 1)
    assert h.offset is not None and np.linalg.norm(h.offset) == pytest.approx(0.02 * box.diagonal)
    np.testing.assert_allclose(h.center, CENTRE, atol=1e-9)  # m_i stays the handle's own


def test_rod_rising_and_turning_is_helical(box):
    y = np.array([0.0, 1.0, 0.0])
    turn = RigidMotion.about_axis(CENTRE, y, 0.8 * np.sin(2 * np.pi * T))
    rod = RigidMotion.along_axis(y, 10.0 * np.sin(2 * np.pi * T)).compose(turn)
    own = analyze_handle("rod", rod.apply(CENTRE[None])[:, 0], box.diagonal)
    assert (own.primitive, own.category) == ("line", "linear_y")
    h = analyze_handle("rod", _probe(rod, CENTRE), box.diagonal)
    assert (h.primitive, h.category) == ("helix", "helical_y")
    assert h.best.radius == pytest.approx(0.02 * box.diagonal)


def test_crank_axis_point_is_perturbed_into_yz(box):
    crank = RigidMotion.about_axis(CENTRE, np.array([1.0, 0.0, 0.0]), 4 * np.pi * T)
    h = analyze_handle("c", _probe(crank, CENTRE), box.diagonal)
    assert (h.category, h.k) == ("rotary_yz", 2)


@pytest.mark.parametrize("kind", ["slider", "static"])
def test_no_rotation_no_perturbation(box, kind):
    if kind == "slider":
        motion = RigidMotion.along_axis(np.array([0.0, 1.0, 0.0]), 12.0 * np.sin(2 * np.pi * T))
    else:
        motion = RigidMotion.identity(50)
    h = analyze_handle("h", _probe(motion, CENTRE), box.diagonal)
    assert h.offset is None
    assert h.category == ("linear_y" if kind == "slider" else "static")


def test_random_trajectories_never_raise(rng):
    for i in range(30):
        n = int(rng.choice([4, 5, 8, 13, 50]))
        t = np.arange(n) / n
        points = sum(
            np.outer(np.cos(2 * np.pi * f * t), rng.normal(size=3))
            + np.outer(np.sin(2 * np.pi * f * t), rng.normal(size=3))
            for f in (1, 2, 3)
        ) * rng.choice([1e-3, 1.0, 100.0])
        if i % 5 == 0:
            points = np.outer(rng.integers(0, 3, n), rng.normal(size=3))
        h = analyze_handle("h", points, SCALE)
        assert h.category in ("static", "unsupported") or h.candidates


def test_analysis_never_imports_cad():
    code = (
        "import sys, cadtoy.analysis, cadtoy.analysis.report;"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('build123d', 'cadquery', 'OCP')];"
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
