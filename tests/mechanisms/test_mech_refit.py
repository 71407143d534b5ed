"""Every part type and follower: trajectories made by random valid parts are refitted from the
trajectory alone (closed-form guesses, then nlopt) to under 1e-3 mm RMS in >= 95% of 200 draws;
and the nlopt stage alone recovers perturbed starts."""

import zlib

import numpy as np
import pytest

from cadtoy.mechanisms import PARTS, fit_part

BOX = np.array([240.0, 90.0, 160.0])
THETA = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
VARIANTS = [(t, f) for t, cls in PARTS.items() for f in cls.FOLLOWERS]
DRAWS = 200


@pytest.mark.parametrize(("part_type", "follower"), VARIANTS, ids=[f"{t}/{f}" for t, f in VARIANTS])
def test_refit_rate(part_type, follower):
    rng = np.random.default_rng(zlib.crc32(f"{part_type}/{follower}".encode()))
    ok, worst = 0, []
    for _ in range(DRAWS):
        truth = PARTS[part_type].random(rng, BOX, follower=follower)
        target = truth.handle(THETA)
        fit = fit_part(part_type, follower, target, THETA, BOX, rng)
        err = np.sqrt(((fit.part.handle(THETA) - target) ** 2).sum(1).mean())
        assert err == pytest.approx(fit.rms_mm, rel=1e-6, abs=1e-9)
        ok += err < 1e-3
        worst.append(err)
    rate = ok / DRAWS
    print(f"refit {part_type}/{follower}: {rate:.1%} of {DRAWS} under 1e-3 mm "
          f"(median {np.median(worst):.1e} mm)")
    assert rate >= 0.95


@pytest.mark.parametrize(("part_type", "follower"), [
    ("ellipse_cam", "translating_flat"), ("ellipse_cam", "rocker_x"),
    ("snail_cam", "translating_roller"), ("crank_slider", "coupler"),
    ("quick_return", "lever_tip")])
def test_nlopt_recovers_perturbed_start(part_type, follower):
    """From the truth perturbed by 2% of each parameter's range, the optimiser alone gets
    back under 1e-3 mm (this is the annealer's constrained-sampling refit)."""
    rng = np.random.default_rng(7)
    ok = 0
    for _ in range(12):
        truth = PARTS[part_type].random(rng, BOX, follower=follower)
        specs = truth.param_specs(BOX)[:len(truth.names())]
        span = np.array([s.hi - s.lo for s in specs])
        start = truth.with_vector(truth.vector() + rng.normal(0, 0.02, len(span)) * span)
        target = truth.handle(THETA)
        before = np.sqrt(((start.handle(THETA) - target) ** 2).sum(1).mean())
        fit = fit_part(part_type, follower, target, THETA, BOX, rng, init=start)
        assert fit.rms_mm <= before
        ok += fit.rms_mm < 1e-3
    assert ok >= 10
