"""How parts connect to thin feature components without carving them to slivers: a coupler peg
turning in a bearing block glued to a translating pole, and a slotted arm driven by an arm and a
post beside it (the waving-flag design) rather than a rod running up through it."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"


def _kinematics(asm, names=None) -> dict:
    frames = np.arange(asm.frames)
    return {p.name: float(np.max(np.abs(p.measure(frames)))) - p.tol for p in asm.probes
            if names is None or any(n in p.name for n in names)}


def _clash(asm, meshes, frames, a: str, b: str) -> float:
    """Largest intersection volume of solids a and b over ``frames``, mm^3."""
    from cadtoy.cad.checks import _manifold

    sa, sb = asm.solid(a), asm.solid(b)
    ma, mb = _manifold(*meshes[a]), _manifold(*meshes[b])
    worst = 0.0
    for j in frames:
        A, B = sa.at([j])[0], sb.at([j])[0]
        worst = max(worst, (ma.transform(A[:3]) ^ mb.transform(B[:3])).volume())
    return worst


def _built(tmp_path, data: str, example: str):
    """(toy, design, assembly, context, meshes, failed checks) of a stored design of an
    example, its spec path pointed at the checkout's."""
    import json

    from cadtoy.cad import rebuild
    from cadtoy.cad.build import build_assembly

    stored = json.loads((DATA / data).read_text())
    stored["spec_path"] = str(Path(__file__).resolve().parents[2] / "examples" / example
                              / "toy.yaml")
    mech = tmp_path / "mechanism.json"
    mech.write_text(json.dumps(stored))
    toy, d, evaluation = rebuild.load(mech)
    return (toy, d, *build_assembly(toy, d, evaluation.sim))


def _walls(asm, names, printer) -> dict:
    from part_templates.checks import check_walls

    return check_walls([(n, asm.solid(n).shape) for n in names], printer)


def _pole_toy(folder: Path):
    """A crank-slider whose coupler point lies behind the crank eye and 40 mm along x from the
    rod, driving a thin (5 x 40 x 5) pole by a translational handle at its foot's edge."""
    from tests.synthesis.realizable import pole_toy

    toy, d, evaluator = pole_toy(folder, ox=-40.0)
    evaluation = evaluator.evaluate(d)
    assert evaluation.sim is not None, evaluation.problems
    return toy, d, evaluation


@pytest.mark.slow
def test_coupler_peg_turns_in_a_bearing_glued_on_a_thin_pole(tmp_path):
    from cadtoy.cad.build import build_assembly

    toy, d, evaluation = _pole_toy(tmp_path)
    asm, ctx, meshes, failed = build_assembly(toy, d, evaluation.sim)
    assert not failed
    names = {s.name for s in asm.solids}
    assert "crank_slider-1-bearing" in names, asm.notes
    assert not [n for n in asm.notes if "carved" in n], asm.notes
    over = _kinematics(asm, ["crank_slider-1"])
    assert "crank_slider-1: peg in its bearing on pole" in over
    assert all(v <= 0 for v in over.values()), over
    walls = _walls(asm, ["pole", "crank_slider-1-bearing", "crank_slider-1-rod"], toy.printer)
    assert all(w["ok"] for w in walls.values()), walls
    # the pole keeps its whole section: nothing was cut from it
    V, _ = meshes["pole"]
    assert np.allclose(np.ptp(V, axis=0), [5, 40, 5], atol=1e-3)
    frames = range(0, toy.frames, 2)
    for a, b in itertools.combinations(["crank_slider-1-rod", "crank_slider-1-bearing",
                                        "pole", "crank_slider-1-crank"], 2):
        assert _clash(asm, meshes, frames, a, b) < 0.05, (a, b)


@pytest.mark.slow
def test_rod_is_one_solid_when_the_coupler_lies_behind_the_crank_eye(tmp_path):
    from cadtoy.cad.build import build_assembly

    toy, d, evaluation = _pole_toy(tmp_path)
    asm, ctx, meshes, failed = build_assembly(toy, d, evaluation.sim)
    rod = asm.solid("crank_slider-1-rod").shape
    assert len(rod.solids()) == 1


@pytest.mark.slow
@pytest.mark.parametrize(("data", "part", "under"), [
    ("waving-flag.mechanism.json", "double_cam-1", False),
    # the arm 1 mm over the top plate: the follower's arm runs under the plate, its post
    # through the plate's square hole (issue 7)
    ("waving-flag-under-plate.mechanism.json", "ellipse_cam-3", True)])
def test_waving_flag_arm_is_driven_from_beside_it_not_carved(tmp_path, data, part, under):
    toy, d, asm, ctx, meshes, failed = _built(tmp_path, data, "waving-flag")
    assert not failed
    assert part in ctx.slotted, asm.notes  # the arm-and-post route
    assert ctx.slotted[part].get("under", False) == under
    assert not [n for n in asm.notes if "carved" in n], asm.notes
    over = _kinematics(asm, [part])
    assert f"{part}: pin in arm's slot" in over
    assert all(v <= 0 for v in over.values()), over
    walls = _walls(asm, ["arm", f"{part}-connector", f"{part}-follower"], toy.printer)
    assert all(w["ok"] for w in walls.values()), walls
    frames = range(toy.frames)
    for a, b in [(f"{part}-follower", "arm"), (f"{part}-follower", f"{part}-connector"),
                 (f"{part}-slot-pin", "arm"), (f"{part}-follower", "top-plate")]:
        assert _clash(asm, meshes, frames, a, b) < 0.05, (a, b)


@pytest.mark.slow
def test_a_connector_beside_a_rod_run_up_to_the_slot_clears_the_rod_and_its_arm(tmp_path):
    """The waving flag's spec seed on 2026-12-22: the arm is too near the top plate for a post,
    so the rod runs up to the slot, its handle 1 mm off the rod's axis by a short arm. The
    connector went on the rod's side (0.7 mm into the rod, 24 mm³); on the other side the arm's
    end corners still reached 0.2 mm past its clearance (8.9 mm³). It now goes on the side the
    rod and arm reach less far, clear of both."""
    toy, d, asm, ctx, meshes, failed = _built(tmp_path, "waving-flag-rod-to-slot.mechanism.json",
                                              "waving-flag")
    part = "ellipse_cam-1"
    assert part not in ctx.slotted and part in ctx.near_pin  # the rod runs up to the slot
    assert _clash(asm, meshes, range(toy.frames), f"{part}-follower", f"{part}-connector") < 0.05
    assert all(v <= 0 for v in _kinematics(asm, [part]).values())


@pytest.mark.slow
def test_an_arm_from_an_offset_rod_to_its_post_passes_under_the_connector(tmp_path):
    """The crocodile's jaw cam (its spec seed's design on 2026-12-13): the handle sits 24.6 mm
    along x and 6.2 mm along z from the follower's rod, so the arm running straight from the
    rod to the post beside the jaw passes under the slotted connector, 6-12 mm from the handle
    (it went 0.9 mm into it, 4.9 mm³, when its drop was measured along a path by way of the
    handle instead)."""
    toy, d, asm, ctx, meshes, failed = _built(tmp_path, "crocodile-offset-arm.mechanism.json",
                                              "crocodile-feeding")
    assert not failed
    part = "snail_cam-1"
    assert part in ctx.slotted and np.hypot(d.part(part).part.ox, d.part(part).part.oz) > 20
    assert _clash(asm, meshes, range(toy.frames), f"{part}-follower", f"{part}-connector") < 0.05
