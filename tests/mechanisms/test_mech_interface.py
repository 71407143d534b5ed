"""The part contract the synthesis builds on: vectorised handles, batched evaluation, poses,
parameter vectors and specs, proxies, fitting options, Table 1, and no CAD imports."""

import dataclasses
import subprocess
import sys
import time

import numpy as np
import pytest

from cadtoy.mechanisms import (
    PARTS,
    CrankSlider,
    EllipseCam,
    FitResult,
    Proxy,
    best_fit,
    candidates_for,
    fit_part,
)
from cadtoy.mechanisms.fitting import CANDIDATES
from cadtoy.synthesis.collision import proxy_aabbs

BOX = np.array([240.0, 90.0, 160.0])
THETA = np.linspace(0.0, 2 * np.pi, 50, endpoint=False)
VARIANTS = [(t, f) for t, cls in PARTS.items() for f in cls.FOLLOWERS]
ROTATING = {"rocker_z", "rocker_x", "helical", "turntable", "lever_tip", "pin", "coupler",
            "crank"}


@pytest.fixture(params=VARIANTS, ids=[f"{t}/{f}" for t, f in VARIANTS])
def part(request):
    t, f = request.param
    return PARTS[t].random(np.random.default_rng(5), BOX, follower=f)


def test_handle_is_vectorised_and_batched(part):
    h = part.handle(THETA)
    assert h.shape == (50, 3) and np.isfinite(h).all()
    np.testing.assert_allclose(part.handle(THETA[7:8])[0], h[7], atol=1e-12)
    V = part.vector()[None] + np.outer([0.0, 1e-3, -2e-3], np.ones(len(part.vector())))
    batched = part._handles(part.batch(V), THETA)
    for row, v in zip(batched, V, strict=True):
        np.testing.assert_allclose(row, part.with_vector(v).handle(THETA), atol=1e-10)


def test_pose_is_relative_to_the_first_frame(part):
    R = part.pose(THETA)
    assert R.shape == (50, 3, 3)
    np.testing.assert_allclose(R[0], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)
    moves = np.abs(R - np.eye(3)).max() > 1e-6
    assert moves == (part.follower in ROTATING)


SHIFTED = {("ellipse_cam", "translating_flat"), ("ellipse_cam", "translating_roller"),
           ("snail_cam", "translating_roller"), ("double_cam", "translating_flat"),
           ("quick_return", "slider_z")}


def test_shifted_moves_the_motion_exactly(part):
    """`shifted` exists for the followers whose handle offsets take a move of the mount, and
    moves the handle's path by exactly that, its pose unchanged."""
    moved = part.shifted(7.5, -4.25)
    assert (moved is not None) == ((part.TYPE, part.follower) in SHIFTED)
    if moved is not None:
        np.testing.assert_allclose(moved.handle(THETA), part.handle(THETA) + [0.0, 7.5, -4.25],
                                   atol=1e-9)
        np.testing.assert_allclose(moved.pose(THETA), part.pose(THETA), atol=1e-12)


SPANNED = {("ellipse_cam", "translating_flat"), ("ellipse_cam", "translating_roller"),
           ("snail_cam", "translating_roller"), ("double_cam", "translating_flat"),
           ("quick_return", "slider_z"), ("quick_return", "lever_tip")}


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_x_span_is_the_proxies_x_extent(part, seed):
    """`x_span`, where a part has it, is the x extent of its proxies' bounds as the search
    takes them (`proxy_aabbs`) on any frames, to rounding."""
    part = type(part).random(np.random.default_rng(seed), BOX, follower=part.follower)
    span = part.x_span()
    assert (span is not None) == ((part.TYPE, part.follower) in SPANNED)
    if span is not None:
        for theta in (THETA[::4], THETA[3:4]):
            boxes = proxy_aabbs(part.placed_proxies(theta, 30.0))
            np.testing.assert_allclose(span, (boxes[..., 0, 0].min(), boxes[..., 1, 0].max()),
                                       rtol=0, atol=1e-9)


def test_vector_specs_and_roundtrip(part):
    v = part.vector()
    names = part.names()
    specs = part.param_specs(BOX)
    assert [s.name for s in specs[:len(v)]] == list(names)
    assert all(s.kind in ("length", "angle") for s in specs[:len(v)])
    assert all(s.kind in ("int", "choice") for s in specs[len(v):])
    lo, hi = np.array([[s.lo, s.hi] for s in specs[:len(v)]]).T
    assert ((lo <= v) & (v <= hi)).all()
    assert part.with_vector(v) == part
    assert dataclasses.is_dataclass(part)
    with pytest.raises(dataclasses.FrozenInstanceError):
        part.follower = "x"


def test_proxies_are_few_posed_per_frame_and_bound_the_handle_region(part):
    proxies = part.proxies(THETA)
    assert 2 <= len(proxies) <= 9
    for p in proxies:
        assert isinstance(p, Proxy) and p.kind in ("box", "cylinder", "convex")
        assert p.R.shape == (50, 3, 3) and p.t.shape == (50, 3)
        np.testing.assert_allclose(p.R @ p.R.transpose(0, 2, 1),
                                   np.broadcast_to(np.eye(3), p.R.shape), atol=1e-9)
        if p.kind == "convex":
            assert p.vertices.shape[1] == 3
    lo, hi = part.x_extent()
    assert lo < hi
    boxes = np.concatenate([p.aabb() for p in proxies])
    assert boxes[:, 0, 0].min() >= lo - 1e-6 and boxes[:, 1, 0].max() <= hi + 1e-6


def test_fit_keeps_fixed_parameters():
    rng = np.random.default_rng(3)
    truth = EllipseCam.random(rng, BOX, follower="translating_flat")
    target = truth.handle(THETA)
    fit = fit_part("ellipse_cam", "translating_flat", target, THETA, BOX, rng,
                   fixed={"ox": truth.ox})
    assert fit.part.ox == truth.ox and fit.rms_mm < 1e-6
    moved = fit_part("ellipse_cam", "translating_flat", target, THETA, BOX, rng,
                     fixed={"a": truth.a * 1.1}, init=truth)
    assert moved.part.a == pytest.approx(truth.a * 1.1)
    start = np.sqrt(((dataclasses.replace(truth, a=truth.a * 1.1).handle(THETA) - target) ** 2)
                    .sum(1).mean())
    assert moved.rms_mm < 0.5 * start  # the others moved to make up for it (paper 5.5)


def test_fit_is_reproducible_and_returns_a_record():
    target = CrankSlider(follower="coupler", r=14, l=60, e=6, guide=0.3, lam=0.4,
                         mu=8).handle(THETA) + np.random.default_rng(0).normal(0, 0.2, (50, 3))
    a = fit_part("crank_slider", "coupler", target, THETA, BOX, np.random.default_rng(1))
    b = fit_part("crank_slider", "coupler", target, THETA, BOX, np.random.default_rng(1))
    assert isinstance(a, FitResult) and a.part == b.part and a.rms_mm == b.rms_mm
    assert 0.1 < a.rms_mm < 0.4 and a.evaluations > 0 and a.stop and a.feasible


def test_fit_is_fast():
    rng = np.random.default_rng(4)
    times = []
    for t, f in [("ellipse_cam", "translating_flat"), ("crank_slider", "slider"),
                 ("quick_return", "slider_z"), ("gear", "turntable")]:
        target = PARTS[t].random(rng, BOX, follower=f).handle(THETA)
        start = time.perf_counter()
        fit_part(t, f, target, THETA, BOX, rng)
        times.append(time.perf_counter() - start)
    assert np.median(times) < 0.05


def test_best_fit_finds_the_generating_type():
    rng = np.random.default_rng(2)
    truth = EllipseCam.random(rng, BOX, follower="rocker_x")
    best = best_fit(truth.handle(THETA), THETA, BOX, rng, candidates_for("oscillating_yz"))
    assert best.rms_mm < 1e-3 and best.feasible
    with pytest.raises(ValueError, match="at least one"):
        best_fit(truth.handle(THETA), THETA, BOX, rng, [])


def test_table_1_every_motion_has_a_part():
    assert set(CANDIDATES) == {"rotary_xz", "rotary_yz", "linear_y", "linear_z",
                               "oscillating_xy", "oscillating_yz", "elliptical_yz", "helical_y"}
    for category in CANDIDATES:
        pairs = candidates_for(category, extended=True)
        assert pairs
        for t, f in pairs:
            assert f in PARTS[t].FOLLOWERS
    covered = {t for c in CANDIDATES for t, _ in candidates_for(c)}
    assert covered == set(PARTS)
    with pytest.raises(ValueError, match="rotary_xz"):
        candidates_for("wobbly")
    with pytest.raises(ValueError, match="use one of"):
        fit_part("ellipse_cam", "slider", np.zeros((50, 3)), THETA, BOX, np.random.default_rng())


def test_mechanisms_never_import_cad():
    code = ("import sys, cadtoy.mechanisms, bench.mechanisms; "
            "cad = ('build123d', 'cadquery', 'OCP'); "
            "bad = [m for m in sys.modules if m.split('.')[0] in cad]; "
            "print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
