"""``build_outputs``: a synthesized design -> every solid -> assembly.step, stl/<part>.stl,
toy.3mf and plates/plate-<k>.3mf (every printable solid on bed-sized plates), preview.gif, and
the checks (a plain dict for report.json "cad")."""

from __future__ import annotations

import copy
import time
from pathlib import Path

from cadtoy.cad import kernel
from cadtoy.cad.cams import build_cam
from cadtoy.cad.checks import run_checks
from cadtoy.cad.context import Context
from cadtoy.cad.features import build_features, channels, connect
from cadtoy.cad.gears import build_belt, build_gear
from cadtoy.cad.layout import build_axles, build_top_plate, drill_posts, split_panels
from cadtoy.cad.linkages import build_crank_slider, build_quick_return
from cadtoy.cad.model import Assembly
from cadtoy.cad.train import build_train

BUILDERS = {"ellipse_cam": build_cam, "snail_cam": build_cam, "double_cam": build_cam,
            "crank_slider": build_crank_slider, "quick_return": build_quick_return,
            "gear": build_gear, "belt_pulley": build_belt,
            "gear_train": build_train}
CHECK_TOLERANCE = 0.05  # mm, tessellation of the meshes the checks measure
PREVIEW_TOLERANCE = 0.5  # mm, coarse meshes for the GIF
TMF_TOLERANCE = 0.02  # mm, toy.3mf meshes (the STLs keep the templates' 0.01)
PLATE_GAP = 6.0  # mm between parts on a plate (PrusaSlicer's arrange distance), and plates


def _order(parts):
    """Parts in build order: a gear system sharing another's bevel after that one."""
    first = [p for p in parts if not (p.type == "gear" and p.shares)
             and not (p.type == "gear_train" and not p.part.gears)]
    return first + [p for p in parts if p not in first]


def _axle_diameters(ctx) -> None:
    """6 mm axles, 4 mm where a 12 mm pulley must sit (it cannot be bored for 6)."""
    for pp in ctx.design.parts:
        if pp.type != "belt_pulley":
            continue
        if pp.part.d1 <= 12:
            ctx.axle_d[pp.axis] = 4.0
        if pp.to_axis is not None and pp.part.d2 <= 12:
            ctx.axle_d[pp.to_axis] = 4.0


def build_assembly(toy, design, sim, timings: dict | None = None):
    """(Assembly, Context, check meshes name -> (V, F), failed parts name -> reason)."""
    timings = {} if timings is None else timings
    t = time.perf_counter()
    asm = Assembly(frames=toy.frames)
    ctx = Context(toy, design, sim, asm)
    _axle_diameters(ctx)
    from cadtoy.synthesis.evaluate import ignored_pairs

    asm.ignored = {frozenset(p) for p in ignored_pairs(toy, design)} | {
        frozenset(p) for p in design.merged_pairs}
    failed = {}
    for pp in _order(design.parts):
        saved = {k: list(v) for k, v in ctx.gaps.items()}, len(ctx.guides), len(ctx.shafts), \
            len(ctx.posts), len(asm.probes), len(ctx.bores), len(ctx.through_top)
        try:
            if pp.type not in BUILDERS:
                raise ValueError(f"no CAD builder for part type {pp.type!r} yet")
            BUILDERS[pp.type](ctx, pp)
        except (ValueError, KeyError) as exc:
            failed[pp.name] = f"{type(exc).__name__}: {exc}"
            ctx.note(f"{pp.name}: not built ({exc})")
            asm.solids = [s for s in asm.solids if s.owner != pp.name]
            ctx.gaps = saved[0]
            del ctx.guides[saved[1]:], ctx.shafts[saved[2]:], ctx.posts[saved[3]:]
            del asm.probes[saved[4]:], ctx.bores[saved[5]:], ctx.through_top[saved[6]:]
            ctx.trains.pop(pp.name, None)
            ctx.outputs.pop(pp.name, None)
            names = {s.name for s in asm.solids}
            ctx.keyed = {a: [k for k in ks if k[2] in names] for a, ks in ctx.keyed.items()}
    timings["parts"] = time.perf_counter() - t
    t = time.perf_counter()
    axles = build_axles(ctx)
    drill_posts(ctx, axles)
    features = build_features(ctx)
    connect(ctx, features)
    timings["layout"] = time.perf_counter() - t
    t = time.perf_counter()
    meshes = {s.name: kernel.mesh(s.shape, CHECK_TOLERANCE) for s in asm.solids}
    for name in channels(ctx, meshes, features):
        meshes[name] = kernel.mesh(asm.solid(name).shape, CHECK_TOLERANCE)
    build_top_plate(ctx, meshes)
    meshes["top-plate"] = kernel.mesh(asm.solid("top-plate").shape, CHECK_TOLERANCE)
    timings["meshes"] = time.perf_counter() - t
    t = time.perf_counter()
    split_panels(ctx, meshes)  # panels larger than the bed -> dovetailed pieces
    timings["split"] = time.perf_counter() - t
    return asm, ctx, meshes, failed


def build_outputs(toy, design, sim, folder) -> dict:
    """See ``cadtoy.cad.build_outputs``."""
    import shutil

    from cadtoy.cad.preview import render
    from part_templates.export import export_plates, export_step, export_stls, lay_flat, mesh_of

    start = time.perf_counter()
    timings: dict[str, float] = {}
    asm, ctx, meshes, failed = build_assembly(toy, design, sim, timings)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t = time.perf_counter()
    export_step([(s.name, s.colour, s.shape) for s in asm.solids], folder / "assembly.step")
    timings["step"] = time.perf_counter() - t
    t = time.perf_counter()
    flat = [(s.name, lay_flat(s.shape)) for s in asm.printable]  # as printed, once
    stls = export_stls(flat, folder / "stl", laid=True)
    timings["stl"] = time.perf_counter() - t
    t = time.perf_counter()
    shutil.rmtree(folder / "plates", ignore_errors=True)  # a rebuild may have fewer plates
    printed = {name: mesh_of(shape, TMF_TOLERANCE) for name, shape in flat}
    layout = export_plates(printed, folder, toy.printer, PLATE_GAP)
    timings["3mf"] = time.perf_counter() - t
    t = time.perf_counter()
    coarse = {s.name: kernel.mesh(copy.deepcopy(s.shape), PREVIEW_TOLERANCE, 0.8)
              for s in asm.solids}
    render(asm, coarse, folder / "preview.gif", ctx.box_min, ctx.box_max)
    timings["preview"] = time.perf_counter() - t
    t = time.perf_counter()
    checks = run_checks(asm, meshes, stls, toy.printer, layout["fit"])
    timings["checks"] = time.perf_counter() - t
    if failed:
        checks["parts_failed"] = failed
        checks["failed"] += len(failed)
        checks["failures"].append("parts")
        checks["ok"] = False
    timings["total"] = time.perf_counter() - start
    return {
        "ok": checks["ok"],
        "failed": checks["failed"],
        "solids": len(asm.solids),
        "printable": len(asm.printable),
        "files": ["assembly.step", "toy.3mf", "preview.gif"] + [
            p["file"] for p in layout["plates"]] + [f"stl/{p.name}" for p in stls.values()],
        "plates": layout["plates"],
        "bed_layout": {"parts": layout["parts"], "plates": len(layout["plates"]),
                       "bed": list(toy.printer.bed), "gap": PLATE_GAP,
                       "fits_bed": layout["fits_bed"],
                       "toy_3mf": "plate k (from 0) is moved along x by k (bed x + gap), "
                       "PrusaSlicer 2.9's multiple beds; plates/plate-<k>.3mf is one bed each"},
        "not_in_3mf": layout["left_out"],
        "checks": checks,
        "notes": list(asm.notes),
        "seconds": {k: round(v, 3) for k, v in timings.items()},
    }
