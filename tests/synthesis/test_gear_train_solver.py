"""Gear-train synthesis (cadtoy/synthesis/gear_train.py, docs/gear_train.md "How cadtoy lays
out the train"): the paper's clock (section 6, Figure 8) with exact 12:1 hands, exact contact,
no overlaps, the stroke guiding the layout, and reproducibility."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import time
from fractions import Fraction

import numpy as np
import pytest
import yaml

from cadtoy.mechanisms.base import undercut_free
from cadtoy.mechanisms.gear import gear_train_ratio
from cadtoy.spec.fields import Problems
from cadtoy.spec.gear_train import read_gear_train
from cadtoy.synthesis.gear_train import (
    BACKLASH,
    CLEAR,
    MIN_TEETH,
    SHAFT_KEEP,
    GearTrainResult,
    solve_gear_train,
)
from tests.conftest import EXAMPLES, ROOT

CLOCK = yaml.safe_load((EXAMPLES / "clock" / "toy.yaml").read_text())
AXIS = (40.0, 60.0)  # the analysis's main axis (examples/clock/README.md): minute-hand speed
K_MAIN = 12
BOX_MIN, BOX_SIZE = CLOCK["box"]["min"], CLOCK["box"]["size"]
# the hands hinge about -x: a positive driven count is clockwise seen from +x
HINGE_X = {c["name"]: int(np.sign(c["joint"]["axis"][0])) for c in CLOCK["components"]
           if c["name"] in ("hour-hand", "minute-hand")}
STROKE_D = np.array([[40, 60], [60, 25], [100, 18], [135, 32], [155, 60]], float)  # Figure 8d


def clock_train():
    p = Problems("clock/toy.yaml")
    train = read_gear_train(p, CLOCK["gear_train"], "gear_train",
                            {c["name"] for c in CLOCK["components"]})
    assert train is not None, p.lines
    return train


def solve(train=None, seed=0, iterations=2000, **kw) -> GearTrainResult:
    kw.setdefault("hinge_x", HINGE_X)
    return solve_gear_train(clock_train() if train is None else train, AXIS, K_MAIN, BOX_MIN,
                            BOX_SIZE, np.random.default_rng(seed), iterations, **kw)


@pytest.fixture(scope="module")
def clock():
    return solve()


@pytest.fixture(scope="module")
def clock_d():
    return solve(dataclasses.replace(clock_train(), stroke=STROKE_D))


def free_centres(r: GearTrainResult) -> np.ndarray:
    """Centres of the gears that are neither on the main axis nor at the hands' centre."""
    fixed = {"main", *r.outputs}
    return np.array([g.centre for g in r.gears if g.shaft not in fixed])


def stroke_d2(points, line) -> np.ndarray:
    """Squared distance of each point to a polyline (independent of the solver's helper)."""
    out = []
    for p in points:
        best = np.inf
        for a, b in zip(line[:-1], line[1:], strict=True):
            t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
            best = min(best, float(np.sum((p - a - t * (b - a)) ** 2)))
        out.append(best)
    return np.array(out)


def test_clock_topology(clock):
    names = [g.name for g in clock.gears]
    assert len(names) == 9
    # the hands turn against the crank about +x: an odd mesh count, so one idler is compound
    assert names == ["G1", "I1", "I2a", "I2b", "B", "E", "F", "G", "A"]
    assert clock.outputs == {"minute-hand": "B", "hour-hand": "A"}
    for name in ("A", "B", "E"):
        np.testing.assert_array_equal(clock.gear(name).centre, clock_train().center)
    np.testing.assert_array_equal(clock.gear("G1").centre, AXIS)
    assert clock.gear("E").shaft == clock.gear("B").shaft == "minute-hand"
    assert clock.gear("F").shaft == clock.gear("G").shaft
    assert clock.gear("I2a").shaft == clock.gear("I2b").shaft


def test_clock_hands_exactly_12_to_1(clock):
    assert clock.feasible, clock.problems
    assert clock.turns("minute-hand") == Fraction(12)
    assert clock.turns("hour-hand") == Fraction(1)
    assert clock.turns("minute-hand") / clock.turns("hour-hand") == 12
    z = {g.name: g.teeth for g in clock.gears}
    # the motion work by its tooth counts, and the drive chain from G1 to B
    assert gear_train_ratio([(z["E"], z["F"]), (z["G"], z["A"])]) == Fraction(1, 12)
    assert z["E"] + z["F"] == z["G"] + z["A"]  # equal centre distances
    chain = [(z["G1"], z["I1"]), (z["I1"], z["I2a"]), (z["I2b"], z["B"])]
    assert K_MAIN * gear_train_ratio(chain) * HINGE_X["minute-hand"] == 12
    assert all(isinstance(g.teeth, int) and isinstance(g.turns, Fraction) for g in clock.gears)
    assert clock.ratio_error < 1e-8
    # the same in floats, as the paper measures it: the ratio of the hands' periods
    w = {"G1": float(K_MAIN)}
    for a, b, _ in clock.meshes:
        w[b] = -w[a] * z[a] / z[b]
        for g in clock.gears:  # gears on one shaft turn together
            if g.shaft == clock.gear(b).shaft:
                w[g.name] = w[b]
    assert abs(w["B"] / w["A"] - 12) / 12 < 1e-8


def test_every_mesh_at_centre_distance_plus_backlash(clock, clock_d):
    for r in (clock, clock_d):
        assert len(r.meshes) == 5
        for a, b, dist in r.meshes:
            ga, gb = r.gear(a), r.gear(b)
            want = ga.module * (ga.teeth + gb.teeth) / 2 + BACKLASH
            assert dist == pytest.approx(want, abs=1e-12)
            assert abs(np.linalg.norm(ga.centre - gb.centre) - want) < 1e-9
            assert ga.layer == gb.layer and ga.x == gb.x
            assert gb.turns == -ga.turns * Fraction(ga.teeth, gb.teeth)


def test_teeth_phases_interlock_while_turning(clock):
    """A driver's tooth faces a gap of the driven gear at every instant."""
    t = np.linspace(0, 1, 13)
    for a, b, _ in clock.meshes:
        ga, gb = clock.gear(a), clock.gear(b)
        alpha = np.arctan2(*(gb.centre - ga.centre)[::-1])
        ea = ga.angles(t) - alpha
        eb = gb.angles(t) - (alpha + np.pi)
        miss = (eb + ga.teeth / gb.teeth * ea - np.pi / gb.teeth) % (2 * np.pi / gb.teeth)
        miss = np.minimum(miss, 2 * np.pi / gb.teeth - miss)
        assert np.abs(miss).max() < 1e-6


def test_no_overlaps_and_inside_the_region(clock, clock_d):
    for r in (clock, clock_d):
        assert r.feasible and r.terms.violation == 0 and r.problems == ()
        meshing = {frozenset((a, b)) for a, b, _ in r.meshes}
        centre = tuple(clock_train().center)
        shafts = {s.name: s for s in r.shafts}
        for i, g in enumerate(r.gears):
            for h in r.gears[i + 1:]:
                coaxial = tuple(g.centre) == tuple(h.centre) == centre or g.shaft == h.shaft
                if coaxial:  # stacked on one shaft or on the tube round it
                    assert g.layer != h.layer
                    continue
                if frozenset((g.name, h.name)) in meshing:
                    continue
                d = np.linalg.norm(g.centre - h.centre)
                if g.layer == h.layer:
                    assert d >= g.tip_radius + h.tip_radius + CLEAR - 1e-9, (g.name, h.name)
            for s in r.shafts:  # no gear reaches a shaft that passes its layer
                lo, hi = s.layers
                if g.name in s.gears or not lo <= g.layer <= hi \
                        or (tuple(g.centre) == centre and s.centre == centre):
                    continue
                d = np.linalg.norm(g.centre - np.array(s.centre))
                assert d >= g.tip_radius + SHAFT_KEEP - 1e-9, (g.name, s.name)
            assert g.shaft in shafts
        y_lo, y_hi, z_lo, z_hi = r.region
        assert (y_lo, z_lo, z_hi) == (BOX_MIN[1], BOX_MIN[2], BOX_MIN[2] + BOX_SIZE[2])
        tips = max(g.tip_radius for g in r.gears)
        assert y_hi == pytest.approx(centre[0] + tips + CLEAR)
        for g in r.gears:
            (y, z), t = g.centre, g.tip_radius + CLEAR
            assert y - t >= y_lo - 1e-9 and y + t <= y_hi + 1e-9
            assert z - t >= z_lo - 1e-9 and z + t <= z_hi + 1e-9


def test_teeth_18_or_profile_shift(clock, clock_d):
    for r in (clock, clock_d):
        for g in r.gears:
            assert g.teeth >= MIN_TEETH or g.shift >= (17 - g.teeth) / 17 > 0, g.name
            assert undercut_free(g.teeth, g.shift)
            if g.teeth < MIN_TEETH:
                assert g.role == "pinion"
        for pinion, wheel in (("E", "F"), ("G", "A")):  # S0 gearing: distance unchanged
            assert r.gear(pinion).shift == -r.gear(wheel).shift
            assert r.gear(wheel).shift >= (17 - r.gear(wheel).teeth) / 17


def test_stroke_energy_drops(clock, clock_d):
    for r, line in ((clock, clock_train().stroke), (clock_d, STROKE_D)):
        assert r.terms.stroke < 0.5 * r.initial.stroke
        assert r.terms.stroke == pytest.approx(stroke_d2(free_centres(r), line).sum())
        assert np.isfinite(r.history).any() and np.all(np.diff(r.history[np.isfinite(
            r.history)]) <= 0)


def test_two_strokes_two_layouts(clock, clock_d):
    """Figure 8c / 8d: each stroke pulls the free gears toward itself."""
    c, d = free_centres(clock), free_centres(clock_d)
    assert np.abs(c - d).max() > 10.0
    line_c, line_d = clock_train().stroke, STROKE_D
    assert np.all(stroke_d2(c, line_c) < stroke_d2(c, line_d))
    assert np.all(stroke_d2(d, line_d) < stroke_d2(d, line_c))
    assert stroke_d2(c, line_c).sum() < stroke_d2(d, line_c).sum()
    assert stroke_d2(d, line_d).sum() < stroke_d2(c, line_d).sum()


def test_same_seed_same_train(clock):
    again = solve()
    assert [(g.name, g.teeth, g.layer, g.turns) for g in again.gears] == \
        [(g.name, g.teeth, g.layer, g.turns) for g in clock.gears]
    for g, h in zip(again.gears, clock.gears, strict=True):
        np.testing.assert_array_equal(g.centre, h.centre)
        assert g.phase == h.phase
    assert again.terms == clock.terms and again.initial == clock.initial
    assert (again.evaluations, again.accepted) == (clock.evaluations, clock.accepted)
    np.testing.assert_array_equal(again.history, clock.history)
    other = solve(seed=1)
    assert other.initial != clock.initial


def test_fast():
    start = time.perf_counter()
    r = solve(seed=3)
    assert time.perf_counter() - start < 2.0
    assert r.iterations == 2000 and r.evaluations > 2000


def test_hand_angles(clock):
    t = np.linspace(0.0, 1.0, 145)
    minute = clock.hand_angles("minute-hand", t)
    hour = clock.hand_angles("hour-hand", t)
    assert minute.shape == hour.shape == (145,)
    np.testing.assert_allclose(minute, 2 * np.pi * 12 * t)
    np.testing.assert_allclose(hour, 2 * np.pi * t)
    # the joint sense is -x: about +x the output gears turn the other way
    assert clock.gear("B").turns == -12 and clock.gear("A").turns == -1


def test_hinges_about_plus_x_need_no_compound():
    r = solve(hinge_x=None)
    assert [g.name for g in r.gears] == ["G1", "I1", "I2", "I3", "B", "E", "F", "G", "A"]
    assert r.feasible
    assert r.gear("B").turns == 12 and r.turns("minute-hand") == 12
    assert r.turns("hour-hand") == 1


def test_one_driven_component_ends_the_chain():
    train = dataclasses.replace(clock_train(), gears=4, driven=(("minute-hand", 12),))
    r = solve(train)
    assert [g.name for g in r.gears] == ["G1", "I1", "I2", "B"]
    assert r.feasible and r.turns("minute-hand") == 12 and r.ratio_error < 1e-8
    for a, b, dist in r.meshes:
        assert abs(np.linalg.norm(r.gear(a).centre - r.gear(b).centre) - dist) < 1e-9


@pytest.mark.parametrize("gears, hinge, need", [(7, HINGE_X, 8), (6, None, 7)])
def test_too_few_gears(gears, hinge, need):
    train = dataclasses.replace(clock_train(), gears=gears)
    with pytest.raises(ValueError, match=f"gears = {gears} is too few.*set gears: {need} or "
                       "more"):
        solve(train, hinge_x=hinge)
    assert solve(dataclasses.replace(clock_train(), gears=need), iterations=50,
                 hinge_x=hinge).turns("minute-hand") == 12


def test_bad_requests():
    with pytest.raises(ValueError, match="opposite ways"):
        solve(hinge_x={"hour-hand": 1, "minute-hand": -1})
    with pytest.raises(ValueError, match=r"hinge_x gives no direction for \['minute-hand'\]"):
        solve(hinge_x={"hour-hand": -1, "minute_hand": -1})
    with pytest.raises(ValueError, match="one component .* or two"):
        train = dataclasses.replace(clock_train(), driven=(("hour-hand", 1), ("minute-hand", 12),
                                                           ("tower", 720)))
        solve(train, hinge_x=None)
    with pytest.raises(ValueError, match="outside the box"):
        solve_gear_train(clock_train(), (40, 200), 12, BOX_MIN, BOX_SIZE,
                         np.random.default_rng(0))
    with pytest.raises(ValueError, match="k_main"):
        solve_gear_train(clock_train(), AXIS, 0, BOX_MIN, BOX_SIZE, np.random.default_rng(0))
    with pytest.raises(TypeError, match="default_rng"):
        solve_gear_train(clock_train(), AXIS, 12, BOX_MIN, BOX_SIZE, 0)
    with pytest.raises(ValueError, match="drive chain its ratio 1/4"):  # 18:72 does not fit
        train = dataclasses.replace(clock_train(), gears=3, driven=(("hour-hand", 3),))
        solve(train, hinge_x=None)


def test_no_cad_import():
    code = ("import sys, numpy as np; from cadtoy.synthesis.gear_train import solve_gear_train; "
            "assert not any(m.startswith(('build123d', 'cadquery', 'OCP')) for m in sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
