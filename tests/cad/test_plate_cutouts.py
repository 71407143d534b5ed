"""The top plate's cut-outs for swept solids: two that would leave a sliver of plate between
them become one (construction-site's crank-slider rod and bearing left 0.09 mm)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from cadtoy.cad.layout import _cut_gap, _fit_cutout, _merged, _segment_distance, _stadium
from part_templates.box import Cutout
from part_templates.printer import Printer


def _ctx():
    notes = []
    return SimpleNamespace(printer=Printer(), note=notes.append, notes=notes)


def _bar(x0, x1, z, width=4.0, n=30):
    """Section points (P, 2) of a bar swept along x at height z."""
    x = np.linspace(x0, x1, n)
    return np.concatenate([np.c_[x, np.full(n, z + side * width / 2)] for side in (-1, 1)])


def test_gap_between_stadiums():
    pr = Printer()
    a = Cutout(0.0, 0.0, "slot", (24.0, 4.0), 0.0)  # ends at x = -10 and 10, radius 2
    b = Cutout(0.0, 10.0, "hole", 4.0)
    assert _cut_gap(a, b, 0.0) == pytest.approx(6.0)
    assert _cut_gap(a, b, pr.clearance) == pytest.approx(6.0 - 2 * pr.clearance)
    crossing = Cutout(0.0, 0.0, "slot", (24.0, 4.0), 90.0)
    assert _cut_gap(a, crossing, 0.0) < 0


@pytest.mark.parametrize("apart, merged", [(5.0, True), (12.0, False)])
def test_near_swept_cutouts_merge(apart, merged):
    ctx = _ctx()
    pa, pb = _bar(0, 20, 0.0), _bar(0, 20, apart)
    a, b = _fit_cutout(pa), _fit_cutout(pb)
    guide = Cutout(50.0, 2.0, "bushing", 3.0)  # a guide is never merged
    sections = {id(a): ("rod", pa), id(b): ("bearing", pb)}
    out = _merged([a, guide, b], sections, ctx)
    assert (len(out) == 2) is merged and guide in out
    if merged:
        both = next(c for c in out if c is not guide)
        assert sections[id(both)][0] == "rod and bearing"
        assert "rod and bearing" in ctx.notes[0]
        e0, e1, r = _stadium(both, 0.0)
        for p in np.concatenate([pa, pb]):  # the one cut-out covers both sections
            assert _segment_distance(p, p, e0, e1) <= r + 1e-9
    else:
        assert _cut_gap(a, b, ctx.printer.clearance) >= 2 * ctx.printer.min_wall


def test_a_carve_within_a_wall_of_a_face_opens_to_it():
    """A cutter leaving under min_wall to a side face of the feature is pushed through it (a
    notch); one entering through a face, or well inside, is left as it is."""
    from cadtoy.cad.features import _to_near_faces

    lo, hi = np.zeros(3), np.array([10.0, 20.0, 20.0])
    cutter = np.array([[x, y, z] for x in (1.0, 5.0) for y in (-2.0, 6.0) for z in (8.0, 12.0)])
    pts, opened = _to_near_faces(cutter, lo, hi, 1.4)  # 1 mm from x = 0; through y = 0
    assert opened and pts[:, 0].min() == -1.0 and pts[:, 0].max() == 5.0
    assert pts[:, 1].min() == -2.0 and pts[:, 2].min() == 8.0 and pts[:, 2].max() == 12.0
    inside = cutter + [2.0, 0.0, 0.0]  # 3 mm from x = 0, 3 mm from x = 10
    same, opened = _to_near_faces(inside, lo, hi, 1.4)
    assert not opened and same is inside
