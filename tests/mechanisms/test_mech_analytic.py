"""Kinematics against independent computations: closed forms, brute-force contact over densely
sampled printed profiles, pitch-point velocities of meshing gears, exact tooth ratios."""

from fractions import Fraction

import numpy as np
import pytest

from cadtoy.mechanisms import (
    FAB,
    BeltPulley,
    CrankSlider,
    DoubleCam,
    EllipseCam,
    Gear,
    QuickReturn,
    SnailCam,
    gear_train_ratio,
)
from cadtoy.mechanisms.snail_cam import sawtooth_derivs

BOX = np.array([240.0, 90.0, 160.0])
THETA = np.linspace(0.0, 2 * np.pi, 90, endpoint=False)


def turned(points, psi):
    """Cam-frame (M, 2) points (y, z) turned by psi (N,) about +x: world y, z (N, M)."""
    c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
    return points[:, 0] * c - points[:, 1] * s, points[:, 0] * s + points[:, 1] * c


def dense_ellipse(a, b, e, delta=0.0, m=20000):
    s = np.linspace(0, 2 * np.pi, m, endpoint=False)
    p = np.column_stack([e + a * np.cos(s), b * np.sin(s)])
    c, sn = np.cos(delta), np.sin(delta)
    return p @ np.array([[c, sn], [-sn, c]])


def roller_height(profile, psi, rho):
    """Highest roller centre on the +y ray touching the profile: brute force."""
    y, z = turned(profile, psi)
    lift = np.where(np.abs(z) <= rho, y + np.sqrt(np.clip(rho * rho - z * z, 0, None)), -np.inf)
    return lift.max(1)


def seeds(n=5):
    return [np.random.default_rng(s) for s in range(n)]


# --- crank-slider and quick-return ----------------------------------------------------------
def test_crank_slider_matches_textbook_closed_form():
    """Vertical guide (guide = 0), offset e: y = r cos θ + sqrt(l² - (r sin θ - e)²)."""
    for r, l, e in [(15.0, 50.0, 0.0), (20.0, 45.0, 8.0), (12.0, 30.0, -10.0)]:
        part = CrankSlider(follower="slider", r=r, l=l, e=e, guide=0.0, ext=0.0)
        h = part.handle(THETA)
        expected = r * np.cos(THETA) + np.sqrt(l * l - (r * np.sin(THETA) - e) ** 2)
        np.testing.assert_allclose(h[:, 1], expected, atol=1e-12)
        np.testing.assert_allclose(h[:, 2], e, atol=1e-12)  # the guide line z = e


def test_crank_slider_loop_closes_for_any_guide():
    for rng in seeds():
        part = CrankSlider.random(rng, BOX, follower="slider")
        pin, slider, u = (a[0] for a in part._linkage(part.batch(), THETA))
        np.testing.assert_allclose(np.linalg.norm(slider - pin, axis=1), part.l, atol=1e-9)
        n = np.array([-u[0, 1], u[0, 0]])
        np.testing.assert_allclose(slider @ n, part.e, atol=1e-9)  # on the guide line
        assert ((slider - pin) @ u[0] > 0).all()  # slider ahead of the pin along the guide
        h = part.handle(THETA)
        np.testing.assert_allclose(h[:, 1:], slider + part.ext * u[0], atol=1e-12)


def test_quick_return_time_ratio_is_acos_r_over_d():
    theta = np.linspace(0, 2 * np.pi, 72000, endpoint=False)
    for r, d in [(15.0, 30.0), (10.0, 40.0), (20.0, 27.0)]:
        part = QuickReturn(follower="lever_tip", r=r, d=d, pivot=-np.pi / 2, arm=60.0)
        psi = part._lever(part.batch(), theta)[0][0]
        rising = np.mean(np.diff(np.unwrap(np.append(psi, psi[0]))) > 0)
        slow = (np.pi - np.arccos(r / d)) / np.pi
        assert max(rising, 1 - rising) == pytest.approx(slow, abs=1e-4)
        assert part.slow_fraction == pytest.approx(slow)
        assert np.abs(psi).max() == pytest.approx(np.arcsin(r / d), abs=1e-6)
        ratio = slow / (1 - slow)
        assert ratio == pytest.approx((np.pi - np.arccos(r / d)) / np.arccos(r / d))


def test_quick_return_lever_passes_through_the_pin():
    for rng in seeds():
        part = QuickReturn.random(rng, BOX, follower="lever_tip")
        psi, P, a, _ = (t[0] for t in part._lever(part.batch(), THETA))
        ang = np.arctan2(a[0, 1], a[0, 0]) + psi
        pin = part.r * np.column_stack([np.cos(THETA + part.phase), np.sin(THETA + part.phase)])
        rel = pin - P[0]
        cross = np.cos(ang) * rel[:, 1] - np.sin(ang) * rel[:, 0]
        np.testing.assert_allclose(cross, 0.0, atol=1e-9)


def test_quick_return_slider_is_guide_tan_psi():
    part = QuickReturn(follower="slider_z", r=15.0, d=40.0, pivot=np.pi, guide=70.0,
                       ext=10.0, lat=3.0)
    psi = part._lever(part.batch(), THETA)[0][0]
    h = part.handle(THETA)
    # pivot below the axis: a = +y, v = (-a_z, a_y) = +z, so the handle moves along z
    np.testing.assert_allclose(h[:, 2], 3.0 + 70.0 * np.tan(psi), atol=1e-12)
    np.testing.assert_allclose(h[:, 1], -40.0 + 80.0, atol=1e-12)


# --- cams -----------------------------------------------------------------------------------
@pytest.mark.parametrize("follower", ["translating_flat", "helical"])
def test_ellipse_flat_lift_is_support_of_dense_profile(follower):
    for rng in seeds():
        cam = EllipseCam.random(rng, BOX, follower=follower)
        y, _ = turned(dense_ellipse(cam.a, cam.b, cam.e), THETA + cam.phase)
        np.testing.assert_allclose(cam.handle(THETA)[:, 1] - cam.rod, y.max(1), atol=2e-6)


def test_double_cam_lift_is_support_of_the_union():
    for rng in seeds():
        cam = DoubleCam.random(rng, BOX, follower="translating_flat")
        pts = np.vstack([dense_ellipse(cam.a1, cam.b1, cam.e1),
                         dense_ellipse(cam.a2, cam.b2, cam.e2, cam.delta)])
        y, _ = turned(pts, THETA + cam.phase)
        np.testing.assert_allclose(cam.handle(THETA)[:, 1] - cam.rod, y.max(1), atol=2e-6)


def test_ellipse_roller_rides_the_printed_profile():
    """The roller centre, found by brute force against the printed profile (the pitch ellipse
    offset inward by the roller), is where the model puts it."""
    for rng in seeds():
        cam = EllipseCam.random(rng, BOX, follower="translating_roller")
        s = np.linspace(0, 2 * np.pi, 40000, endpoint=False)
        n = np.column_stack([cam.b * np.cos(s), cam.a * np.sin(s)])
        prof = (np.column_stack([cam.e + cam.a * np.cos(s), cam.b * np.sin(s)])
                - cam.roller * n / np.linalg.norm(n, axis=1, keepdims=True))
        got = cam.handle(THETA)[:, 1] - cam.rod
        np.testing.assert_allclose(got, roller_height(prof, THETA + cam.phase, cam.roller),
                                   atol=2e-6)


def test_snail_roller_rides_the_printed_profile():
    for rng in seeds():
        cam = SnailCam.random(rng, BOX, follower="translating_roller")
        a = np.linspace(0, 2 * np.pi, 80000, endpoint=False)
        G, G1, _ = sawtooth_derivs(cam.k, -cam.lobes * a)
        r, dr = cam.r0 + cam.h * G, -cam.h * cam.lobes * G1
        er = np.column_stack([np.cos(a), np.sin(a)])
        et = np.column_stack([-np.sin(a), np.cos(a)])
        n = r[:, None] * er - dr[:, None] * et
        prof = r[:, None] * er - cam.roller * n / np.linalg.norm(n, axis=1, keepdims=True)
        got = cam.handle(THETA)[:, 1] - cam.rod
        np.testing.assert_allclose(got, roller_height(prof, THETA + cam.phase, cam.roller),
                                   atol=5e-6)


def test_snail_drops_suddenly_on_the_trailing_side():
    cam = SnailCam(follower="translating_roller", r0=20.0, h=10.0, k=0.95, lobes=2, rod=0.0)
    theta = np.linspace(0, 2 * np.pi, 7200, endpoint=False)
    lift = cam.handle(theta)[:, 1]
    step = np.diff(np.append(lift, lift[0]))
    assert np.ptp(lift) == pytest.approx(10.0, abs=1e-6)
    assert (step > 0).mean() > 0.85  # slow rise most of the turn...
    assert -step.min() > 10 * step.max()  # ...and a much steeper drop, twice per turn
    assert np.sum((step[:-1] > 0) & (step[1:] < 0)) == 2


def test_rocker_x_lever_is_tangent_and_above_the_cam():
    for rng in seeds():
        cam = EllipseCam.random(rng, BOX, follower="rocker_x")
        alpha = cam._rocker_angle(cam.batch(), (THETA + cam.phase)[None])[0]
        y, z = turned(dense_ellipse(cam.a, cam.b, cam.e), THETA + cam.phase)
        up = np.column_stack([-np.sin(alpha), np.cos(alpha)])
        up *= np.where(up[:, :1] >= 0, 1.0, -1.0)
        dist = (y - cam.pivot_y) * up[:, :1] + (z - cam.pivot_z) * up[:, 1:]
        np.testing.assert_allclose(dist.max(1), 0.0, atol=2e-6)  # touching, cam below


def test_rocker_z_plate_rests_on_the_cam_top():
    for rng in seeds():
        cam = EllipseCam.random(rng, BOX, follower="rocker_z")
        beta = cam._rocker_angle(cam.batch(), (THETA + cam.phase)[None])[0]
        y, _ = turned(dense_ellipse(cam.a, cam.b, cam.e), THETA + cam.phase)
        plate = cam.pivot_y + np.tan(beta) * (0.0 - cam.pivot_x)  # plane through the pivot
        np.testing.assert_allclose(plate, y.max(1), atol=2e-6)


@pytest.mark.parametrize("follower", ["rocker_z", "rocker_x"])
def test_push_rod_ball_touches_the_lever_from_below(follower):
    for rng in seeds():
        cam = SnailCam.random(rng, BOX, follower=follower)
        p, psi = cam.batch(), (THETA + cam.phase)[None]
        ang = cam._rocker_angle(p, psi)[0]
        ball = cam._push_top(p, psi)[0] - cam.pivot_y
        lateral = cam.pivot_x if follower == "rocker_z" else cam.pivot_z
        # lever direction in (lateral, vertical) coordinates and its upward normal
        d = (np.column_stack([np.cos(ang), np.sin(ang)]) if follower == "rocker_z"
             else np.column_stack([np.sin(ang), np.cos(ang)]))
        up = np.column_stack([-d[:, 1], d[:, 0]])
        up *= np.where(up[:, 1:] >= 0, 1.0, -1.0)
        rel = np.column_stack([np.full_like(ball, -lateral), ball])
        np.testing.assert_allclose((rel * up).sum(1), -FAB.ball, atol=1e-9)


# --- gears and belts -------------------------------------------------------------------------
def rate(part, theta=THETA):
    """Measured turns of the output per axis turn, from the unwrapped handle angle."""
    R = part.orientation(theta)
    axis = {"gear": (0, 2), "ellipse_cam": (0, 2), "double_cam": (0, 2),
            "belt_pulley": (2, 1)}[part.TYPE]
    ang = np.unwrap(np.arctan2(R[:, axis[0], axis[1]], R[:, axis[1], axis[1]]))
    return np.polyfit(theta, ang, 1)[0]


def test_gear_train_ratio_is_exact():
    assert gear_train_ratio([(18, 54), (18, 72)]) == Fraction(1, 12)
    assert gear_train_ratio([(20, 30)]) == Fraction(-2, 3)
    assert gear_train_ratio([]) == Fraction(1)
    assert isinstance(gear_train_ratio([(7, 3)]), Fraction)


def test_gear_system_ratio_equals_its_tooth_ratio():
    cases = [((36, 24), -1, ()), ((24, 36), 1, ()), ((30, 18), -1, (18, 36)),
             ((42, 30), 1, (24, 18, 30))]
    for bevel, side, spur in cases:
        g = Gear(bevel=bevel, side=side, spur=spur, module=2.0)
        expected = Fraction(-side * bevel[0], bevel[1]) * gear_train_ratio(
            list(zip(spur[:-1], spur[1:], strict=False)))
        assert g.ratio == expected
        assert rate(g) == pytest.approx(float(expected), abs=1e-9)
        # the turntable keeps the handle on a circle about the chain's last shaft
        h = g.handle(THETA)
        centre = sum(g.centre_distances) * np.array([np.cos(g.heading), np.sin(g.heading)])
        np.testing.assert_allclose(np.hypot(h[:, 0] - centre[0], h[:, 2] - centre[1]),
                                   g.radius, atol=1e-9)


def pitch_speed(centre, axis, rate_, point):
    return rate_ * np.cross(axis, np.asarray(point, float) - centre)


def test_bevel_pair_turns_the_way_the_pitch_point_says():
    """At the bevel pitch point both gears' surface velocities agree for the model's ratio."""
    for side in (-1, 1):
        g = Gear(bevel=(36, 24), side=side, module=2.0)
        r1, r2 = g.pitch_radii[:2]
        point = [side * r2, r1, 0.0]
        v_drive = pitch_speed(np.array([side * r2, 0, 0]), np.array([1.0, 0, 0]), 1.0, point)
        bevel_rate = -side * Fraction(36, 24)
        v_out = pitch_speed(np.array([0, r1, 0]), np.array([0, 1.0, 0]), float(bevel_rate),
                            point)
        np.testing.assert_allclose(v_drive, v_out, atol=1e-12)
        cam = EllipseCam(follower="helical", spin_teeth=(36, 24), spin_side=side)
        assert cam.spin_ratio == bevel_rate
        assert rate(cam) == pytest.approx(float(bevel_rate), abs=1e-9)


def test_spur_mesh_pitch_point_velocities_agree():
    g = Gear(bevel=(30, 30), side=-1, spur=(20, 40), module=2.0, heading=0.3)
    d = np.array([np.cos(g.heading), 0.0, np.sin(g.heading)])
    c0, c1 = np.zeros(3), g.centre_distances[0] * d
    point = g.module * 20 / 2 * d  # on the line of centres, pitch radius of the first gear
    w0 = float(Fraction(1) * g.ratio / Fraction(-20, 40))  # rate of the first spur gear
    v0 = pitch_speed(c0, np.array([0, 1.0, 0]), w0, point)
    v1 = pitch_speed(c1, np.array([0, 1.0, 0]), float(g.ratio), point)
    np.testing.assert_allclose(v0, v1, atol=1e-9)


def test_belt_ratio_and_direction():
    for d1, d2, crossed in [(24, 48, False), (40, 16, True), (30, 30, False)]:
        b = BeltPulley(d1=d1, d2=d2, crossed=crossed, dist=80.0)
        assert b.ratio == Fraction(d1, d2) * (-1 if crossed else 1)
        assert rate(b) == pytest.approx(float(b.ratio), abs=1e-9)
        r1, r2 = d1 / 2, d2 / 2  # no slip: the belt speed is the same on both pulleys
        assert abs(float(b.ratio)) * r2 == pytest.approx(r1)
    open_, crossed = BeltPulley(d1=24, d2=48, dist=80.0), BeltPulley(d1=24, d2=48, crossed=True,
                                                                         dist=80.0)
    assert open_.belt_length == pytest.approx(2 * np.sqrt(80**2 - 12**2) + np.pi * 36
                                              + 24 * np.arcsin(12 / 80))
    assert crossed.belt_length > open_.belt_length


def test_belt_for_ratio_is_exact_when_a_pair_fits():
    b = BeltPulley.for_ratio(Fraction(1, 2), np.array([45.0, 80.0]), np.array([45.0, 10.0]))
    assert b.ratio == Fraction(1, 2) and not b.violations()
    assert b.dist == pytest.approx(70.0) and b.heading == pytest.approx(-np.pi / 2)
    r = BeltPulley.for_ratio(Fraction(-3, 2), [0.0, 0.0], [60.0, 0.0])
    assert r.ratio == Fraction(-3, 2) and r.crossed


def test_belt_for_ratio_keeps_the_pulleys_in_the_box_height():
    """The largest exact pair grips best but may reach the top plate: with ``room`` the
    largest pair that stays between the floor and the plate wins (issue 7's new-year)."""
    src, dst = np.array([45.0, 135.0]), np.array([70.0, 50.0])
    free = BeltPulley.for_ratio(Fraction(1, 2), src, dst)
    assert free.outside(45.0, 70.0, (3.0, 87.0))  # the 60 mm pulley reaches past y = 87
    held = BeltPulley.for_ratio(Fraction(1, 2), src, dst, (3.0, 87.0))
    assert held.ratio == Fraction(1, 2) and not held.violations()
    assert not held.outside(45.0, 70.0, (3.0, 87.0)) and held.d2 < free.d2


@pytest.mark.parametrize(("cls", "follower"), [
    (EllipseCam, "translating_flat"), (EllipseCam, "translating_roller"),
    (EllipseCam, "rocker_x"), (EllipseCam, "rocker_z"), (DoubleCam, "helical"),
    (SnailCam, "translating_roller"), (SnailCam, "rocker_x")])
def test_contact_points_lie_on_both_solids(cls, follower):
    cam = cls.random(np.random.default_rng(11), BOX, follower=follower)
    c = cam.contact(THETA)
    p, psi = cam.batch(), (THETA + cam.phase)[None]
    assert c.shape == (90, 3) and np.allclose(c[:, 0], 0.0)
    if follower in ("translating_flat", "helical", "rocker_z"):
        np.testing.assert_allclose(c[:, 1], cam._lift(p, psi)[0], atol=1e-3)  # top of the cam
    elif follower == "translating_roller" or cls is SnailCam:
        centre = np.column_stack([cam._lift(p, psi)[0], np.zeros(90)])
        np.testing.assert_allclose(np.linalg.norm(c[:, 1:] - centre, axis=1), cam.roller,
                                   atol=2e-2)
    else:
        a = cam._rocker_angle(p, psi)[0]
        rel = c[:, 1:] - [cam.pivot_y, cam.pivot_z]
        np.testing.assert_allclose(np.cos(a) * rel[:, 1] - np.sin(a) * rel[:, 0], 0.0, atol=1e-3)
    if cls is SnailCam and follower.startswith("rocker"):
        assert cam.push_rod_length == pytest.approx(cam.pivot_y - cam.r0 - cam.h / 2)
