"""The clock's gear train in CAD (cadtoy/cad/train.py): a 20-iteration synthesis of
examples/clock, built without the mesh exports."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import EXAMPLES


@pytest.fixture(scope="module")
def clock(tmp_path_factory):
    from cadtoy.cad import build_assembly
    from cadtoy.cad.checks import MIN_VOLUME, interference, sample_frames
    from cadtoy.spec import load_toy
    from cadtoy.synthesis.run import synthesize
    from part_templates.export import export_step

    toy = load_toy(EXAMPLES / "clock" / "toy.yaml")
    s = synthesize(toy, 0, 20, progress=False)
    asm, ctx, meshes, failed = build_assembly(s.toy, s.best.design, s.best.sim)
    step = tmp_path_factory.mktemp("clock") / "assembly.step"
    export_step([(x.name, x.colour, x.shape) for x in asm.solids], step)
    _, gears, _, _ = interference(asm, meshes, sample_frames(asm.frames))
    return {"design": s.best.design, "asm": asm, "failed": failed, "gears": gears,
            "step": step.read_text(errors="replace"), "limit": MIN_VOLUME}


@pytest.mark.slow
def test_every_train_gear_is_built_and_valid(clock):
    asm, design = clock["asm"], clock["design"]
    assert not clock["failed"]
    train = next(p for p in design.parts if p.type == "gear_train" and p.part.gears)
    gears = [s for s in asm.solids if s.owner == train.name and s.kind == "gear"]
    assert len(gears) == len(train.part.gears)
    for solid, g in zip(gears, train.part.gears, strict=True):
        assert solid.shape.is_valid and solid.shape.volume > 0
        assert solid.template.teeth == g[5] and solid.template.module == g[6]
        # posed about +x at its tuple's turns per axis turn
        axis = design.axis(train.axis)
        theta = axis.angles(np.array([0.25 / float(axis.turns)]))[0]  # a quarter axis turn
        R = solid.at([asm.frames // (4 * int(axis.turns))])[0][:3, :3]
        want = float(g[9]) * theta
        assert np.isclose(np.arctan2(R[2, 1], R[1, 1]), np.arctan2(np.sin(want), np.cos(want)),
                          atol=1e-6)
    hubs = [s for s in asm.solids if s.kind == "hub"]
    assert len(hubs) == sum(p.type == "gear_train" for p in design.parts)


@pytest.mark.slow
def test_meshing_gears_at_centre_distance_and_not_overlapping(clock):
    asm = clock["asm"]
    assert len(asm.meshing) >= 5  # the clock: 4 drive-chain meshes... and the motion work
    frames = np.arange(asm.frames)
    probes = [p for p in asm.probes if p.kind == "gear_mesh"]
    assert len(probes) == len(asm.meshing)
    for p in probes:
        assert np.abs(p.measure(frames)).max() <= p.tol, p.name
    assert set(clock["gears"]) == {f"{a}|{b}" for a, b in asm.meshing}
    assert all(v["volume"] <= clock["limit"] for v in clock["gears"].values())


@pytest.mark.slow
def test_step_has_a_labelled_solid_per_gear(clock):
    names = [s.name for s in clock["asm"].solids if s.kind == "gear"]
    assert names
    for name in names:
        assert f"'{name}'" in clock["step"], name
