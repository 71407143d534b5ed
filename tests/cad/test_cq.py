"""The CadQuery entry point returns CadQuery objects around the very same OCP shapes."""

from __future__ import annotations

import pytest

from part_templates.ellipse_cam import EllipseCam

cadquery = pytest.importorskip("cadquery")


@pytest.mark.slow
def test_cadquery_and_build123d_share_one_shape():
    from part_templates import cq

    part = EllipseCam(offset=5, samples=96)
    solid = cq.solid(part)
    assert isinstance(solid, cadquery.Solid) and solid.isValid()
    assert solid.wrapped.IsSame(part.solids()[0].wrapped)
    assert solid.Volume() == pytest.approx(part.volume)
    wp = cq.workplane("EllipseCam", offset=5, samples=96)
    assert isinstance(wp, cadquery.Workplane)
    assert wp.val().Volume() == pytest.approx(part.volume)
    # CadQuery operations work on it
    drilled = wp.faces(">Z").workplane(centerOption="CenterOfBoundBox").hole(2)
    assert drilled.val().Volume() < part.volume
    with pytest.raises(AttributeError, match="pick one of"):
        cq.build("NoSuchCam")
