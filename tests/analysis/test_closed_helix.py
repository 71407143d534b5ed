"""A lifting, spinning follower rod's handle: a closed curve on a vertical cylinder is
helical_y; the same circle without the lift stays rotary_xz."""

import numpy as np
import pytest

from cadtoy.analysis import analyze_handle


@pytest.mark.parametrize("turn", [1.0, 0.5])
def test_closed_helix_is_helical_y(turn):
    t = np.arange(50) / 50 * 2 * np.pi
    a = turn * t
    pts = np.column_stack([100 + 20 * np.cos(a), 120 + 8 * (1 - np.cos(t)), 60 + 20 * np.sin(a)])
    h = analyze_handle("stand", pts, 300.0)
    assert h.category == "helical_y" and h.primitive == "helix"


def test_flat_circle_stays_rotary():
    t = np.arange(50) / 50 * 2 * np.pi
    pts = np.column_stack([100 + 20 * np.cos(t), np.full(50, 120.0), 60 + 20 * np.sin(t)])
    assert analyze_handle("record", pts, 300.0).category == "rotary_xz"
