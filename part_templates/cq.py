"""CadQuery entry point: the same templates as CadQuery objects wrapping the same OCP shapes.

    from part_templates import cq
    cam = cq.workplane("EllipseCam", a=20, b=15, offset=5)   # a cadquery.Workplane
    cq.solid(cam_part)                                       # a cadquery.Solid

build123d and CadQuery share cadquery-ocp, so no geometry is converted or copied.
"""

from __future__ import annotations

import cadquery
from build123d import Shape

from part_templates.catalogue import resolve


def solid(part: Shape) -> cadquery.Solid:
    """The single solid of a build123d part as a ``cadquery.Solid`` (same OCP shape)."""
    solids = part.solids()
    if len(solids) != 1:
        raise ValueError(f"solid: the part holds {len(solids)} solids; pass a one-solid part or "
                         f"use cadquery.Shape.cast(part.wrapped)")
    return cadquery.Solid(solids[0].wrapped)


def build(template: str, **params) -> cadquery.Solid:
    """Build the template class called ``template`` with ``params``; return its solid."""
    return solid(resolve(template)(**params))


def workplane(template: str, **params) -> cadquery.Workplane:
    """Build a template and return a ``cadquery.Workplane`` holding its solid."""
    return cadquery.Workplane("XY").newObject([build(template, **params)])
