"""TOYSPEC error measures on motions whose errors are known in closed form."""

import numpy as np
import pytest

from cadtoy.kinematics import component_errors, motion_error
from cadtoy.kinematics.errors import rotation_angles
from cadtoy.rigid import RigidMotion

from .toys import Part, hinge, make_toy

N = 10
CORNERS = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], float) * [6, 8, 2]
CENTER = np.array([3.0, 4.0, 1.0])


def test_a_translation_offset_is_its_length_at_every_corner():
    target = RigidMotion.identity(N)
    sim = RigidMotion(target.R, np.tile([3.0, 4.0, 0.0], (N, 1)))
    err = motion_error(CORNERS, sim, target)
    assert err.rms_error_mm == pytest.approx(5.0) and err.max_error_mm == pytest.approx(5.0)
    assert err.rms_rotation_deg == 0.0


def test_a_rotation_about_the_box_centre():
    angles = np.radians(np.linspace(0, 30, N))
    sim = RigidMotion.about_axis(CENTER, np.array([0.0, 0, 1]), angles)
    err = motion_error(CORNERS, sim, RigidMotion.identity(N))
    chord = 2 * 5.0 * np.sin(angles / 2)  # every corner is 5 mm from the axis (3-4-5)
    assert err.rms_error_mm == pytest.approx(np.sqrt(np.mean(chord**2)))
    assert err.max_error_mm == pytest.approx(chord.max())
    assert err.rms_rotation_deg == pytest.approx(np.sqrt(np.mean(np.degrees(angles) ** 2)))


def test_rotation_error_is_relative_to_the_target():
    target = RigidMotion.about_axis(CENTER, np.array([1.0, 0, 0]), np.full(N, 1.0))
    sim = RigidMotion.about_axis(CENTER, np.array([1.0, 0, 0]), np.full(N, 1.1))
    assert motion_error(CORNERS, sim, target).rms_rotation_deg == pytest.approx(np.degrees(0.1))


def test_rotation_angles_are_accurate_near_zero_and_pi():
    axis = np.array([0.0, 0.6, 0.8])
    angles = np.array([1e-9, 1e-4, 1.0, np.pi - 1e-7, np.pi])
    R = RigidMotion.about_axis(np.zeros(3), axis, angles).R
    assert np.allclose(rotation_angles(R), angles, rtol=1e-6, atol=1e-15)


def test_component_errors_cover_every_component_with_its_own_box():
    toy = make_toy([Part("a", "base", hinge([0, 0, 0], [0, 0, 1]), (10, 0, 0), (4, 2, 2),
                         np.full(N, 0.1)),
                    Part("b", "base", hinge([0, 0, 0], [0, 0, 1]), (50, 0, 0), (4, 2, 2))],
                   [("a", "translational", (12, 0, 0))], N)
    errs = component_errors(toy, {"a": RigidMotion.identity(N), "b": RigidMotion.identity(N)})
    assert list(errs) == ["a", "b"]
    assert errs["b"].max_error_mm == 0.0
    corners = toy.component("a").shape.corners
    far = np.linalg.norm(corners[:, :2], axis=1).max()
    assert errs["a"].max_error_mm == pytest.approx(2 * far * np.sin(0.05))
    assert errs["a"].as_dict()["rms_rotation_deg"] == pytest.approx(np.degrees(0.1))
