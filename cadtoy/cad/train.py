"""The clock's gear train (``gear_train`` parts, cadtoy.synthesis.gear_train) in CAD.

The first ``gear_train`` part carries every gear of the train; it builds them all as the
templates' cached involute spur gears (teeth, module, profile shift, 0.1 mm backlash per gear),
each turned by its tooth phase at frame 0 (the template has a tooth on +X, which maps to local
+y, the phase's zero), so meshing teeth interlock. Gears at one (y, z) centre turning together
share an arbor; a coaxial gear turning otherwise (the hour wheel) sits on a tube round the
arbor. Arbors run from the nearest plate behind their gears to the nearest plate in front (or
to their hand's hub); plates stand on the box floor in the gaps between the gear layers (and
behind the rearmost layer), drilled for every arbor and axle through them. Each
``gear_train`` part ends in a hub on its output shaft, at its hand.

Gears are round-bored and fixed to their arbors at their phase (glued or pinned): the phases
of the gears on one arbor differ, so one D-flat cannot key them all.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from cadtoy.cad import kernel
from cadtoy.cad.model import AXLE, Probe, rigid, rotations, transform
from part_templates.axles import Axle
from part_templates.gears import SpurGear, undercut_limit

ARBOR_D = 6.0  # mm, idler arbors and the motion-work arbor
CENTRE_D = 4.0  # mm, the arbor inside the hour tube
TUBE_D = 8.0  # mm, the hour tube's outside
PLATE_T = 6.0  # mm, thickest plate
PLATE_MARGIN = 8.0  # mm, plate edge round its holes
GEAR_BACKLASH = 0.1  # mm per gear (0.2 per pair, cut into the teeth)
MESH_ALLOWANCE = 0.2  # mm the solver adds to every mesh's centre distance
TOL_MESH = 0.05  # mm
GAP = 1.0  # mm between a plate and the gear faces beside it


def _gears(part):
    """Gear dicts (local) from the part's gear tuples."""
    out = []
    for i, g in enumerate(part.gears):
        x, y, z, tip, face, teeth, module, shift, phase, turns = g
        out.append({"i": i, "x": float(x), "c": (float(y), float(z)), "tip": float(tip),
                    "face": float(face), "teeth": int(teeth), "module": float(module),
                    "shift": float(shift), "phase": float(phase), "turns": Fraction(turns)})
    return out


def _same(c1, c2) -> bool:
    return float(np.hypot(c1[0] - c2[0], c1[1] - c2[1])) < 1e-6


def _shafts(gears):
    """Gears grouped by (centre, turns): [{"c", "turns", "gears"}]."""
    shafts = []
    for g in gears:
        for s in shafts:
            if _same(s["c"], g["c"]) and s["turns"] == g["turns"]:
                s["gears"].append(g)
                break
        else:
            shafts.append({"c": g["c"], "turns": g["turns"], "gears": [g]})
    return shafts


def _meshes(gears):
    """Meshing pairs: consecutive gears in the train on different shafts in one layer."""
    out = []
    for a, b in zip(gears[:-1], gears[1:], strict=True):
        if _same(a["c"], b["c"]):
            continue
        if abs(a["x"] - b["x"]) > 1e-6:
            raise ValueError(f"train gears {a['i']} and {b['i']} are consecutive on different "
                             "shafts but not in one layer")
        if a["turns"] * a["teeth"] != -b["turns"] * b["teeth"]:
            raise ValueError(f"train gears {a['i']} and {b['i']}: turns {a['turns']} and "
                             f"{b['turns']} do not follow their teeth {a['teeth']}:{b['teeth']}")
        out.append((a, b))
    return out


def _plates(gears):
    """Plate slabs (x0, x1), local: behind the rearmost layer and in every gap between layers
    wide enough for a 3 mm plate with GAP each side."""
    layers = sorted({(g["x"], g["face"]) for g in gears})
    xs = sorted({x for x, _ in layers})
    half = {x: max(f for xx, f in layers if xx == x) / 2 for x in xs}
    back = xs[0] - half[xs[0]] - GAP
    plates = [(back - PLATE_T, back)]
    for a, b in zip(xs[:-1], xs[1:], strict=True):
        lo, hi = a + half[a] + GAP, b - half[b] - GAP
        if hi - lo >= 3.0:
            t = min(PLATE_T, hi - lo)
            mid = (lo + hi) / 2
            plates.append((mid - t / 2, mid + t / 2))
    return plates


def build_train(ctx, pp) -> None:
    """A ``gear_train`` part: the whole train (first part), then the part's hub."""
    if pp.part.gears:
        _build_gears(ctx, pp)
    train = next((t for t in ctx.trains.values() if t["axis"] == pp.axis), None)
    if train is None:
        raise ValueError(f"{pp.name}: the gear_train part carrying the train's gears is not "
                         "built")
    _build_hub(ctx, pp, train)


def _build_gears(ctx, pp) -> None:
    pr = ctx.printer
    part = pp.part
    off = ctx.offset(pp)
    theta = ctx.theta[pp.axis]
    gears = _gears(part)
    shafts = _shafts(gears)
    meshes = _meshes(gears)
    centre = tuple(map(float, part.centre))
    # which shaft is the main axis, the centre arbor and the hour tube
    main = [s for s in shafts if _same(s["c"], (0.0, 0.0))]
    at_centre = [s for s in shafts if _same(s["c"], centre)]
    fast = max(at_centre, key=lambda s: abs(s["turns"])) if at_centre else None
    for s in shafts:
        s["kind"] = ("main" if s in main else "tube" if s in at_centre and s is not fast
                     else "centre" if s is fast else "arbor")
        s["d"] = {"main": ctx.axle_d[pp.axis], "tube": TUBE_D, "centre": CENTRE_D,
                  "arbor": ARBOR_D}[s["kind"]]
        s["w"] = np.array([0.0, s["c"][0], s["c"][1]]) + off  # world point on the axis
        s["pose"] = rotations([1.0, 0, 0], float(s["turns"]) * theta, s["w"])
    solids = {}
    for s in shafts:
        for g in s["gears"]:
            shift = max(g["shift"], undercut_limit(g["teeth"]))
            if shift > g["shift"] + 1e-9:
                ctx.note(f"{pp.name}: train gear {g['i'] + 1} ({g['teeth']} teeth): profile "
                         f"shift {g['shift']:.3f} raised to the template's undercut limit "
                         f"{shift:.3f} (the solver's 17-tooth rule is slightly looser; the "
                         "0.2 mm mesh allowance covers it)")
            try:
                gear_t = SpurGear(g["teeth"], g["module"], g["face"], shift, GEAR_BACKLASH,
                                  s["d"], 0.0, printer=pr)
            except ValueError as exc:
                raise ValueError(f"{pp.name}: train gear {g['i'] + 1}: {exc}") from exc
            rz = rotations([0, 0, 1.0], [g["phase"]])[0]
            place = rigid(AXLE, off + [g["x"], *g["c"]]) @ rz
            name = f"{pp.name}-gear-{g['i'] + 1}"
            solids[g["i"]] = ctx.add(name, gear_t, "gear", pp.name, place, template=gear_t,
                                     pose=s["pose"])
            if s["kind"] == "main":
                w = off[0] + g["x"]
                ctx.key(pp.axis, name, w - g["face"] / 2, w + g["face"] / 2)
    for a, b in meshes:
        na, nb = solids[a["i"]].name, solids[b["i"]].name
        ctx.asm.meshing.append((na, nb))
        ctx.asm.touch(na, nb)
        want = a["module"] * (a["teeth"] + b["teeth"]) / 2 + MESH_ALLOWANCE

        def cd(frames, sa=solids[a["i"]], sb=solids[b["i"]], want=want):
            o = np.zeros(3)
            return np.linalg.norm(sa.world(o, frames) - sb.world(o, frames), axis=1) - want

        ctx.asm.probes.append(Probe(
            "gear_mesh", f"{pp.name}: train gears {a['i'] + 1}-{b['i'] + 1} centre distance",
            cd, TOL_MESH, "posed centre distance minus m (z1 + z2) / 2 + 0.2 mm (the solver's "
            "allowance; 0.2 mm backlash is cut into the teeth), mm"))
    if any(g["shift"] for g in gears):
        ctx.note(f"{pp.name}: the motion-work pinions carry the solver's profile shifts and "
                 "their wheels the opposite (S0 gearing)")
    ctx.note(f"{pp.name}: train gears are round-bored and glued (or pinned) to their arbors "
             "at their tooth phase")
    plates = _plates(gears)
    # arbors and the tube: from the plate behind their gears to the plate in front (or the hub)
    out_x = {}
    for q in ctx.design.parts:
        if q.type == "gear_train" and q.axis == pp.axis:
            x_lo, x_hi = _hand_x(ctx, q)
            want = q.part.axis_sign * q.part.ratio
            for s in shafts:
                if s["kind"] in ("centre", "tube") and s["turns"] == want:
                    out_x[id(s)] = (x_lo - off[0], x_hi - off[0], q.name)
    runs = []
    for s in shafts:
        if s["kind"] == "main":
            continue
        lo = min(g["x"] - g["face"] / 2 for g in s["gears"])
        hi = max(g["x"] + g["face"] / 2 for g in s["gears"])
        if s["kind"] == "tube":
            x0 = lo
        else:
            behind = [p for p in plates if p[1] <= lo + 1e-9]
            x0 = max(behind, key=lambda p: p[1])[0] if behind else lo - 2.0
        if id(s) in out_x:
            x1 = out_x[id(s)][1]
        else:
            front = [p for p in plates if p[0] >= hi - 1e-9]
            x1 = min(front, key=lambda p: p[0])[1] if front else hi + 0.5
            if not front:
                ctx.note(f"{pp.name}: the arbor at (y={s['w'][1]:.1f}, z={s['w'][2]:.1f}) "
                         "is a stud held by the plate behind its gears")
        runs.append((s, x0, x1))
    for k, (s, x0, x1) in enumerate(runs):
        name = f"{pp.name}-arbor-{k + 1}" if s["kind"] == "arbor" else f"{pp.name}-{s['kind']}"
        if s["kind"] == "tube":
            inner = next((r for r in shafts if r["kind"] == "centre"), None)
            bore = (inner["d"] if inner else CENTRE_D) + pr.hole_clearance
            tube = Axle(s["d"], x1 - x0, 0.0, pr) - kernel.cylinder(
                (0, 0, -1.0), (0, 0, x1 - x0 + 1.0), bore / 2)
            tube.wall = (s["d"] - bore) / 2
            shape = tube
        else:
            shape = Axle(s["d"], x1 - x0, 0.0, pr)
        solid = ctx.add(name, shape, "arbor", pp.name, rigid(AXLE, off + [x0, *s["c"]]),
                        template=shape, pose=s["pose"],
                        wall=getattr(shape, "wall", None))
        s["solid"] = solid.name
        if s["kind"] in ("centre", "tube"):  # through the dial and the hands
            r = (s["d"] + pr.hole_clearance) / 2
            ctx.bores.append((off + [x0, *s["c"]], off + [x1, *s["c"]], r, solid.name))
        s["x"] = (off[0] + x0, off[0] + x1)
        for g in s["gears"]:
            ctx.asm.touch(solid.name, solids[g["i"]].name)
    tube = next((s for s in shafts if s["kind"] == "tube"), None)
    inner = next((s for s in shafts if s["kind"] == "centre"), None)
    if tube is not None and inner is not None:
        ctx.asm.touch(tube["solid"], inner["solid"])
    # plates, standing on the floor, drilled for every axle through them
    plate_names = []
    for k, (x0, x1) in enumerate(plates):
        holes = [s for s in shafts if s["kind"] != "main" and "x" in s
                 and s["x"][0] < off[0] + x1 - 1e-6 and s["x"][1] > off[0] + x0 + 1e-6]
        holes_all = holes + [s for s in shafts if s["kind"] == "main"]
        if not holes:
            continue
        ys = [s["w"][1] for s in holes_all]
        zs = [s["w"][2] for s in holes_all]
        z_lo = max(ctx.box_min[2] + ctx.wall_t, min(zs) - PLATE_MARGIN)
        z_hi = min(ctx.box_max[2] - ctx.wall_t, max(zs) + PLATE_MARGIN)
        lo = np.array([off[0] + x0, ctx.floor_y, z_lo])
        hi = np.array([off[0] + x1, max(ys) + PLATE_MARGIN, z_hi])
        shape = kernel.block(lo, hi)
        cuts = []
        for s in holes_all:
            d = s["d"] + pr.hole_clearance
            cuts.append(kernel.cylinder((lo[0] - 1, s["w"][1], s["w"][2]),
                                        (hi[0] + 1, s["w"][1], s["w"][2]), d / 2))
        shape = shape - cuts
        name = f"{pp.name}-plate-{k + 1}"
        ctx.add(name, shape, "support", pp.name, np.eye(4), wall=2.0)
        ctx.asm.touch(name, "box-floor")
        if hi[1] > ctx.plate_y[0]:
            ctx.through_top.append(name)
        plate_names.append(name)
    ctx.trains[pp.name] = {"axis": pp.axis, "shafts": shafts, "plates": plate_names,
                           "solids": solids}


def _hand_x(ctx, pp) -> tuple[float, float]:
    """World x extent of the hand's hub: at most 4 mm of the component's x extent, round the
    part's s but always inside the hand (an s near or past the hand's face would leave a
    hub, and the hand's bore for it, only a sliver thick)."""
    comp = ctx.toy.component(pp.drives)
    v = np.asarray(comp.shape.vertices, float)
    lo, hi = float(v[:, 0].min()), float(v[:, 0].max())
    half = min(hi - lo, 4.0) / 2
    c = float(np.clip(pp.s, lo + half, hi - half))
    return c - half, c + half


def _build_hub(ctx, pp, train) -> None:
    """The hand's hub on its output shaft (the arbor or tube at the part's centre turning at
    its ratio), and the part's output."""
    pr = ctx.printer
    part = pp.part
    off = ctx.offset(pp)
    want = part.axis_sign * part.ratio
    shaft = next((s for s in train["shafts"] if s["kind"] in ("centre", "tube")
                  and s["turns"] == want), None)
    if shaft is None or "solid" not in shaft:
        raise ValueError(f"{pp.name}: no output shaft turning {want} per axis turn at the "
                         "train's centre")
    x_lo, x_hi = _hand_x(ctx, pp)
    bore = shaft["d"] + pr.hole_clearance
    r = bore / 2 + 2 * 2.4
    h = x_hi - x_lo
    shape = kernel.cylinder((0, 0, -h / 2), (0, 0, h / 2), r) - kernel.cylinder(
        (0, 0, -h), (0, 0, h), bore / 2)
    place = rigid(AXLE, [(x_lo + x_hi) / 2, shaft["w"][1], shaft["w"][2]])
    hub = ctx.add(f"{pp.name}-hub", shape, "hub", pp.name, place, template=shape,
                  pose=shaft["pose"], wall=r - bore / 2)
    ctx.asm.touch(hub.name, shaft["solid"])
    ctx.asm.touch(shaft["solid"], pp.drives)  # it passes through its hand, with the hub
    # the hand is bored for its hub (glued in it): no sliver of the hand round the shaft
    ctx.bores.append((np.array([x_lo, *place[1:3, 3]]), np.array([x_hi, *place[1:3, 3]]),
                      r, hub.name))
    handle = np.asarray(part.point, float) + off
    ctx.outputs[pp.name] = (hub.name, transform(np.linalg.inv(place), handle))


__all__ = ["build_train"]
