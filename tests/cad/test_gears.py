"""Gear pairs from the templates mesh: the centre distance is m (z1 + z2) / 2 (plus any
allowance), the teeth interleave without touching, and the backlash is the one asked for."""

from __future__ import annotations

import numpy as np
import pytest
from build123d import Pos, Rot, Vector

from part_templates.checks import interference
from part_templates.gears import (
    PRESSURE_ANGLE,
    SpurGear,
    _spur_part,
    balanced_shifts,
    bevel_pair,
    spur_pair,
    undercut_limit,
)
from part_templates.printer import Printer


def _turn_gear2(pair, degrees: float):
    """gear2 turned about its own axis by ``degrees``."""
    return pair.placement * Rot(0, 0, degrees) * pair.placement.inverse() * pair.gear2


@pytest.mark.slow
def test_spur_pair_meshes_at_the_nominal_centre_distance_with_its_backlash():
    pair = spur_pair(18, 25, module=2, thickness=6, backlash=0.2)
    assert pair.centre_distance == pytest.approx(2 * (18 + 25) / 2)
    assert pair.ratio == pytest.approx(25 / 18)
    assert interference([("g1", pair.gear1), ("g2", pair.gear2)])["pairs"] == {}
    # teeth engage: half a millimetre closer and they collide
    closer = Pos(-0.5, 0, 0) * pair.gear2
    assert interference([("g1", pair.gear1), ("g2", closer)])["total"] > 1
    # half the normal backlash either side, measured on the base circle of gear 2
    contact = np.degrees(0.1 / (pair.gear2.pitch_radius * np.cos(np.radians(PRESSURE_ANGLE))))
    for sign in (1, -1):
        free = interference([("g1", pair.gear1), ("g2", _turn_gear2(pair, 0.5 * sign * contact))])
        jammed = interference([("g1", pair.gear1),
                               ("g2", _turn_gear2(pair, 1.5 * sign * contact))])
        assert free["pairs"] == {} and jammed["total"] > 0


def test_centre_allowance_moves_the_gears_apart():
    assert spur_pair(18, 25, centre_allowance=0.2).centre_distance == pytest.approx(43.2)


@pytest.mark.slow
def test_small_pinion_gets_a_shift_that_keeps_the_centre_distance():
    x1, x2 = balanced_shifts(12, 40)
    assert x1 == pytest.approx(undercut_limit(12)) and x2 == pytest.approx(-x1)
    assert x2 >= undercut_limit(40)
    pair = spur_pair(12, 40)
    assert pair.centre_distance == pytest.approx(52.0)
    assert interference([("g1", pair.gear1), ("g2", pair.gear2)])["pairs"] == {}
    assert balanced_shifts(18, 25) == (0.0, 0.0)


def test_built_gears_are_cached():
    before = _spur_part.cache_info()
    first = SpurGear(19, thickness=5)
    second = SpurGear(19, thickness=5)
    after = _spur_part.cache_info()
    assert (after.misses - before.misses, after.hits - before.hits) == (1, 1)
    assert first.solids()[0].wrapped.IsSame(second.solids()[0].wrapped)
    assert SpurGear(19, thickness=5, printer=Printer(hole_clearance=0.3)).volume < first.volume


@pytest.mark.slow
def test_bevel_pair_meets_at_right_angles_at_a_common_apex():
    pair = bevel_pair(18, 24, module=2, face_width=6)
    g1, g2 = pair.gear1, pair.gear2
    assert g1.is_valid and g2.is_valid and g1.volume > 0 and g2.volume > 0
    assert g1.cone_angle == pytest.approx(np.degrees(np.arctan2(18, 24)))
    assert g1.cone_angle + g2.cone_angle == pytest.approx(90)
    apex2 = pair.placement * Pos(*g2.apex)
    assert Vector(*apex2.position) == Vector(*g1.apex)
    axis2 = pair.placement * Rot(0, 0, 0)
    assert abs(axis2.z_axis.direction.Z) < 1e-9  # gear 2's axis is horizontal
    assert interference([("g1", g1), ("g2", g2)])["pairs"] == {}
    assert interference([("g1", g1), ("g2", Pos(-0.5, 0, -0.5) * g2)])["total"] > 0
