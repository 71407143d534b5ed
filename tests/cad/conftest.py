"""Shared helpers for the CAD template tests (build123d is imported by the test modules)."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def radii_about_z():
    """Radii of the cylindrical faces of a solid whose axis is the Z axis through (x, y)."""

    def radii(part, x: float = 0.0, y: float = 0.0) -> list[float]:
        from build123d import GeomType

        out = []
        for face in part.faces().filter_by(GeomType.CYLINDER):
            axis = face.axis_of_rotation
            if (abs(abs(axis.direction.Z) - 1) < 1e-9
                    and np.hypot(axis.position.X - x, axis.position.Y - y) < 1e-6):
                out.append(round(face.radius, 6))
        return sorted(set(out))

    return radii
