"""The box and what holds the mechanism: axles (cut at crankshafts) with collars, the crank
handle on the main axle, the walls with their axle holes and bearing bosses, auxiliary walls for
partial axes and short shafts, and the top plate with guides and pass-through cut-outs."""

from __future__ import annotations

import numpy as np
import trimesh

from cadtoy.cad import kernel
from cadtoy.cad.cams import FLAT
from cadtoy.cad.model import AXLE, frame, rigid
from part_templates import AuxiliaryWall, BoxWall, Collar, CrankHandle, TopPlate
from part_templates.axles import Axle, AxleCoupling
from part_templates.box import Cutout

COLLAR_W = 6.0
BOSS = 3.0
HANDLE_T = 6.0
AUX_FOOT = 16.0
COUPLING_L = 20.0  # mm, a coupling sleeve joining two lengths of an axle


def _free(intervals, lo, hi, margin) -> bool:
    return all(hi + margin <= a or lo - margin >= b for a, b, *_ in intervals)


def build_axles(ctx) -> list[dict]:
    """Axles, collars, the crank handle, walls and auxiliary walls. Returns the x-parallel
    axles as dicts (y, z, d, x0, x1, name) for drilling posts."""
    pr, t = ctx.printer, ctx.wall_t
    bmin, bmax = ctx.box_min, ctx.box_max
    lo_in, hi_in = bmin[0] + t, bmax[0] - t
    wall_holes = {"left": [], "right": []}
    wall_ends = {"left": [], "right": []}  # (axis, occupied intervals) for bosses and collars
    aux: list[tuple[float, list]] = []
    runs = []  # (name, y, z, d, x0, x1, pose, keyed intervals, gaps, main)
    for a in ctx.design.axes:
        keyed = list(ctx.keyed.get(a.name, []))
        for pp in ctx.design.parts:
            if pp.axis == a.name:
                lo, hi = pp.part.x_extent()
                keyed.append((pp.s + lo, pp.s + hi, pp.name))
        if not keyed:
            ctx.note(f"{a.name}: no part sits on it; no axle is built")
            continue
        runs.append((f"{a.name}-axle", a.y, a.z, ctx.axle_d[a.name], a.x_lo, a.x_hi,
                     ctx.spin(a.name), keyed, ctx.gaps.get(a.name, []), a.main))
    for s in ctx.shafts:
        keyed = [k for k in _keyed_on(ctx, s)]
        runs.append((s.name, s.y, s.z, s.diameter, s.x0, s.x1, s.pose, keyed, [], False))
    axles = []
    for name, y, z, d, x_lo, x_hi, pose, keyed, gaps, main in runs:
        ext_lo = min(k[0] for k in keyed)
        ext_hi = max(k[1] for k in keyed)
        ends = {}
        for side, reach, ext in (("left", x_lo, ext_lo), ("right", x_hi, ext_hi)):
            near = ext - lo_in if side == "left" else hi_in - ext  # room to the wall, mm
            at_wall = near < 2 * t + AUX_FOOT or (
                reach <= lo_in + t if side == "left" else reach >= hi_in - t)
            if at_wall:
                wall_holes[side].append((y, z, d))
                wall_ends[side].append(keyed)
                ends[side] = (bmin[0] if side == "left" else bmax[0],
                              lo_in if side == "left" else hi_in, "wall")
            else:
                xw = ext - pr.clearance - t / 2 - 1.0 if side == "left" else (
                    ext + pr.clearance + t / 2 + 1.0)
                xw = float(np.clip(xw, lo_in + AUX_FOOT / 2, hi_in - AUX_FOOT / 2))
                aux.append((xw, [(y, z, d)]))
                ends[side] = (xw - t / 2 if side == "left" else xw + t / 2,
                              xw + t / 2 if side == "left" else xw - t / 2, "aux")
        x0, x1 = ends["left"][0], ends["right"][0]
        handle_side = None
        if main:
            handle_side = "right" if ends["right"][2] == "wall" else (
                "left" if ends["left"][2] == "wall" else None)
            if handle_side is None:
                ctx.note(f"{name}: the main axle reaches no box wall; it has no crank handle")
            elif handle_side == "right":
                x1 = bmax[0] + pr.clearance + HANDLE_T
            else:
                x0 = bmin[0] - pr.clearance - HANDLE_T
        axles.append({"name": name, "y": y, "z": z, "d": d, "x0": x0, "x1": x1, "pose": pose,
                      "keyed": keyed, "gaps": sorted(gaps), "ends": ends,
                      "handle": handle_side})
    # bosses on a side wall where every axle end has room for boss + collar
    boss = {}
    for side in ("left", "right"):
        ok = True
        for (inner, keyed) in ((lo_in if side == "left" else hi_in, k) for k in wall_ends[side]):
            lo, hi = (inner, inner + BOSS + COLLAR_W + 2 * pr.clearance) if side == "left" \
                else (inner - BOSS - COLLAR_W - 2 * pr.clearance, inner)
            ok &= _free(keyed, lo, hi, 0.0)
        boss[side] = BOSS if ok and wall_ends[side] else 0.0
    for ax in axles:
        _axle_solids(ctx, ax, boss, aux)
    # walls
    size = bmax - bmin
    for side in ("floor", "left", "right", "back", "front"):
        wall_t = BoxWall(side, bmin, size, t, wall_holes.get(side, ()),
                         boss.get(side, 0.0), printer=pr)
        ctx.add(f"box-{side}", wall_t, "panel", "box", np.eye(4), template=wall_t)
    _aux_walls(ctx, aux, axles)
    return axles


def _keyed_on(ctx, shaft):
    out = []
    for solid in ctx.asm.solids:
        if solid.owner == shaft.owner and solid.kind in ("pulley", "crank"):
            box = solid.shape.bounding_box()
            c = np.array([box.center().Y, box.center().Z])
            if np.hypot(*(c - [shaft.y, shaft.z])) < 1.0:
                out.append((box.min.X, box.max.X, solid.name))
    return out or [(shaft.x0, shaft.x1, shaft.owner)]


def _fits_bed(length: float, width: float, height: float, bed) -> bool:
    """A length x width footprint, ``height`` tall, fits the bed at some rotation about z."""
    from part_templates.export import footprint_fit

    hull = np.array([[0, 0], [length, 0], [length, width], [0, width]], float)
    return footprint_fit(hull, height, bed)["fits"]


def _coupled(ctx, ax, xa: float, xb: float, busy) -> tuple[list, list]:
    """An axle stretch [xa, xb] cut into lengths that fit the bed (diagonally if need be),
    joined by couplings where nothing else sits on the axle: ([(x0, x1)], [coupling x])."""
    pr, d = ctx.printer, ax["d"]
    bed = pr.bed

    def fits(a, b):
        return _fits_bed(b - a, d, d - FLAT, bed)

    if fits(xa, xb):
        return [(xa, xb)], []
    half = COUPLING_L / 2 + pr.clearance
    candidates = [x for x in np.arange(xa + COUPLING_L, xb - COUPLING_L, 0.5)
                  if _free(busy, x - half, x + half, 0.0) and fits(xa, x - pr.clearance / 2)]
    both = [x for x in candidates if fits(x + pr.clearance / 2, xb)]
    if both:
        xc = min(both, key=lambda x: abs(x - (xa + xb) / 2))
    elif candidates:
        xc = max(candidates)
    else:
        ctx.note(f"{ax['name']}: longer than the bed, and no free place on it for a coupling; "
                 "use a bought rod")
        return [(xa, xb)], []
    rest, joints = _coupled(ctx, ax, xc + pr.clearance / 2, xb, busy)
    return [(xa, xc - pr.clearance / 2)] + rest, [float(xc)] + joints


def _busy(ctx, ax, boss, aux) -> list[tuple[float, float]]:
    """x intervals along an axle where a coupling cannot go: parts keyed on it, its supports
    with their bosses and collars, auxiliary walls and posts it passes through."""
    pr, t = ctx.printer, ctx.wall_t
    out = [(lo - pr.clearance, hi + pr.clearance) for lo, hi, *_ in ax["keyed"]]
    out += [(lo, hi) for lo, hi in ax["gaps"]]
    reach = BOSS + COLLAR_W + 3 * pr.clearance
    for side in ("left", "right"):
        outer, inner, _ = ax["ends"][side]
        lo, hi = sorted((outer, inner + (reach if side == "left" else -reach)))
        out.append((lo - t, hi + t))
    out += [(x - t, x + t) for x, _ in aux]
    for name in ctx.posts:
        box = ctx.asm.solid(name).shape.bounding_box()
        if (box.min.Y - ax["d"] < ax["y"] < box.max.Y + ax["d"]
                and box.min.Z - ax["d"] < ax["z"] < box.max.Z + ax["d"]):
            out.append((box.min.X - pr.clearance, box.max.X + pr.clearance))
    return out


def _axle_solids(ctx, ax, boss, aux=()) -> None:
    pr = ctx.printer
    busy = _busy(ctx, ax, boss, aux)
    name, y, z, d = ax["name"], ax["y"], ax["z"], ax["d"]
    cuts = [(lo, hi) for lo, hi in ax["gaps"] if ax["x0"] < lo < hi < ax["x1"]]
    edges = [ax["x0"]] + [v for c in cuts for v in c] + [ax["x1"]]
    pieces, couplings = [], []
    for xa, xb in zip(edges[0::2], edges[1::2], strict=True):
        more, joints = _coupled(ctx, ax, xa, xb, busy)
        pieces += more
        couplings += joints
    for i, (xa, xb) in enumerate(pieces):
        axle_t = Axle(d, xb - xa, FLAT, pr)
        ctx.add(name if len(pieces) == 1 else f"{name}-{i + 1}", axle_t, "axle", name,
                rigid(AXLE, (xa, y, z)), template=axle_t, pose=ax["pose"])
    for k, xc in enumerate(couplings):
        coupling_t = AxleCoupling(d, FLAT, COUPLING_L, printer=pr)
        cname = f"{name}-coupling-{k + 1}"
        ctx.add(cname, coupling_t, "collar", name, rigid(AXLE, (xc, y, z)),
                template=coupling_t, pose=ax["pose"])
        for i, (xa, xb) in enumerate(pieces):
            if xa - 1.0 <= xc + COUPLING_L / 2 and xc - COUPLING_L / 2 <= xb + 1.0:
                ctx.asm.touch(cname, f"{name}-{i + 1}")
        ctx.note(f"{name}: longer than the bed even diagonally; printed in lengths joined by "
                 f"{cname} at x = {xc:.1f}")
    # collars inside the supports
    for side in ("left", "right"):
        inner = ax["ends"][side][1]
        extra = boss.get(side, 0.0) if ax["ends"][side][2] == "wall" else 0.0
        sign = 1.0 if side == "left" else -1.0
        xc = inner + sign * (extra + pr.clearance + COLLAR_W / 2)
        lo, hi = xc - COLLAR_W / 2, xc + COLLAR_W / 2
        if not _free(ax["keyed"], lo, hi, pr.clearance) or not _free(cuts, lo, hi, 0.0):
            ctx.note(f"{name}: no room for a collar at its {side} support; parts on it hold it "
                     "in place along x")
            continue
        collar_t = Collar(d, COLLAR_W, set_screw=2.5, printer=pr)
        ctx.add(f"{name}-collar-{side}", collar_t, "collar", name, rigid(AXLE, (xc, y, z)),
                template=collar_t, pose=ax["pose"])
    if ax["handle"]:
        flat = FLAT if ax["handle"] == "right" else 0.0
        handle_t = CrankHandle(arm_length=30.0, thickness=HANDLE_T, knob_diameter=8.0,
                               knob_length=20.0, axle_diameter=d, axle_flat=flat, printer=pr)
        if ax["handle"] == "right":
            place = rigid(AXLE, (ctx.box_max[0] + pr.clearance + HANDLE_T / 2, y, z))
        else:
            place = frame((0, 1.0, 0), (-1.0, 0, 0),
                          (ctx.box_min[0] - pr.clearance - HANDLE_T / 2, y, z))
            ctx.note(f"{name}: the crank handle is on the left wall, on a round bore (glue or "
                     "pin it)")
        ctx.add("crank-handle", handle_t, "handle", name, place, template=handle_t,
                pose=ax["pose"])


def _aux_walls(ctx, aux, axles) -> None:
    """Auxiliary walls (merged when at the same x), drilled for every axle through them."""
    pr, t = ctx.printer, ctx.wall_t
    merged: list[list] = []
    for x, holes in sorted(aux, key=lambda a: a[0]):
        if merged and abs(merged[-1][0] - x) < t + 1.0:
            merged[-1][1].extend(holes)
        else:
            merged.append([x, list(holes)])
    size = ctx.box_max - ctx.box_min
    for i, (x, holes) in enumerate(merged):
        holes = list(dict.fromkeys((round(y, 6), round(z, 6), d) for y, z, d in holes))
        wall = None
        for _ in range(3):
            try:
                wall = AuxiliaryWall(x, holes, ctx.box_min, size, t, margin=8.0, foot=AUX_FOOT,
                                     printer=pr)
            except ValueError as exc:
                ctx.note(f"aux-wall-{i + 1}: {exc}")
                wall = None
                break
            (lo, hi) = np.asarray(wall.extent[0]), np.asarray(wall.extent[1])
            more = [(ax["y"], ax["z"], ax["d"]) for ax in axles
                    if ax["x0"] < x < ax["x1"] and lo[1] <= ax["y"] <= hi[1]
                    and lo[2] <= ax["z"] <= hi[2]
                    and (round(ax["y"], 6), round(ax["z"], 6), ax["d"]) not in holes]
            if not more:
                break
            holes += [(round(y, 6), round(z, 6), d) for y, z, d in more]
        if wall is not None:
            ctx.add(f"aux-wall-{i + 1}", wall, "support", "box", np.eye(4), template=wall)


def drill_posts(ctx, axles) -> None:
    """Holes in x-normal posts (guide and pivot posts) for the axles that pass through them."""
    pr = ctx.printer
    for name in ctx.posts:
        post = ctx.asm.solid(name)
        box = post.shape.bounding_box()
        cuts = [kernel.cylinder((box.min.X - 1, ax["y"], ax["z"]),
                                (box.max.X + 1, ax["y"], ax["z"]),
                                (ax["d"] + pr.hole_clearance) / 2)
                for ax in axles
                if ax["x0"] < box.center().X < ax["x1"]
                and box.min.Y - ax["d"] < ax["y"] < box.max.Y + ax["d"]
                and box.min.Z - ax["d"] < ax["z"] < box.max.Z + ax["d"]]
        if cuts:
            post.shape = post.shape - cuts
            ctx.note(f"{name}: drilled for the axle passing through it (a bearing)")


def build_top_plate(ctx, meshes: dict) -> None:
    """The top plate: bushings for the guided rods and shafts, and cut-outs (the swept
    section of every other moving solid that passes the plate, grown by 2 clearances)."""
    pr, t = ctx.printer, ctx.wall_t
    guides = []
    for g in sorted(ctx.guides, key=lambda g: -g.size):
        if all(np.hypot(g.x - h.x, g.z - h.z) > 1.0 for h in guides):
            guides.append(g)
    tubes = [g.room - pr.clearance for g in guides if g.kind != "hole"]
    length = float(np.clip(min(tubes), 3.0, 10.0)) if tubes else 10.0
    cutouts = []
    for g in guides:
        kind = g.kind
        if kind != "hole" and g.room - pr.clearance < length:
            kind = "hole" if g.kind == "bushing" else "rect"
            ctx.note(f"{g.solid}: no room for a guide tube under the top plate; it passes a "
                     "plain hole")
        size = (g.size, g.size) if kind == "rect" else g.size
        if kind == "hole":
            size = g.size + (pr.hole_clearance if g.kind != "hole" else 0.0)
        cutouts.append(Cutout(g.x, g.z, kind, size))
    guided = {g.solid for g in ctx.guides}
    sections = {}  # id(cut-out) -> (solid, its swept section points)
    notches = []
    y_lo, y_hi = ctx.plate_y
    for s in ctx.asm.solids:
        if s.pose is None or s.kind in ("feature", "handle") or s.name in guided or (
                s.name not in meshes):
            continue
        pts = _slab_section(meshes[s.name], s.pose, y_lo, y_hi)
        if pts is not None:  # only what passes within the plate
            lo, hi = ctx.box_min[[0, 2]], ctx.box_max[[0, 2]]
            pts = pts[np.all((pts >= lo) & (pts <= hi), axis=1)]
        if pts is None or len(pts) < 3:
            continue
        cutouts.append(_fit_cutout(pts))
        sections[id(cutouts[-1])] = (s.name, pts)
        ctx.note(f"top plate: a {cutouts[-1].kind} cut-out lets {s.name} through")
    cutouts = _merged(cutouts, sections, ctx)
    lo, hi = ctx.box_min[[0, 2]], ctx.box_max[[0, 2]]
    kept = []
    for c in cutouts:  # TopPlate refuses a cut-out within min_wall of its edge
        size = c.size if isinstance(c.size, tuple) else (c.size, c.size)
        radius = float(np.hypot(*size)) / 2 + 2 * pr.clearance + 2.4
        edge = min(c.x - lo[0], hi[0] - c.x, c.z - lo[1], hi[1] - c.z) - radius
        if edge < pr.min_wall and id(c) in sections:  # cut it from the plate after all
            name, pts = sections[id(c)]
            g = 2 * pr.clearance
            notches.append([np.array([pts[:, 0].min() - g, y_lo - 1.0, pts[:, 1].min() - g]),
                            np.array([pts[:, 0].max() + g, y_hi + 1.0, pts[:, 1].max() + g])])
            ctx.note(f"top plate: notched (to its edge) where {name} passes")
            continue
        if edge < pr.min_wall:
            ctx.note(f"top plate: no {c.kind} cut-out at (x={c.x:.1f}, z={c.z:.1f}): it would "
                     "reach the plate's edge (what passes there hits the plate)")
            continue
        kept.append(c)
    plate = TopPlate(ctx.box_min, ctx.box_max - ctx.box_min, t, kept, bushing_length=length,
                     printer=pr)
    top = ctx.add("top-plate", plate, "top", "box", np.eye(4), template=plate, wall=plate.wall)
    names = {s.name for s in ctx.asm.solids}
    slots = list(notches)
    for name in ctx.through_top:  # static supports standing through the plate: slots for them
        if name not in names:
            continue
        box = ctx.asm.solid(name).shape.bounding_box()
        c = pr.clearance
        slots.append([np.array([box.min.X - c, y_lo - 1.0, box.min.Z - c]),
                      np.array([box.max.X + c, y_hi + 1.0, box.max.Z + c])])
        ctx.note(f"top plate: slotted for {name}, which stands through it")
    if slots:
        top.shape = top.shape - [kernel.block(lo, hi) for lo, hi in _bridged(slots, pr)]


def _bridged(boxes: list, pr) -> list:
    """Axis-aligned cutter boxes [lo, hi] with every gap thinner than 2 min_wall between two
    of them (in x or z, where they face each other) closed, so no sliver of plate is left."""
    limit = 2 * pr.min_wall
    for _ in range(3):
        for a in boxes:
            for b in boxes:
                if a is b:
                    continue
                for k, o in ((0, 2), (2, 0)):  # gap along k, facing along o
                    if a[0][o] >= b[1][o] or b[0][o] >= a[1][o]:
                        continue
                    gap = b[0][k] - a[1][k]
                    if 0 <= gap < limit:
                        a[1][k] = b[0][k] + 1e-3
    return boxes


def _merged(cutouts: list[Cutout], sections: dict, ctx) -> list[Cutout]:
    """``cutouts`` with every two swept-section cut-outs (``sections``: id -> (solid, points))
    that would leave less than 2 min_wall of plate between them replaced by one fitted to both
    sections (updating ``sections``): such a sliver cannot be printed."""
    pr = ctx.printer
    out = list(cutouts)
    merging = True
    while merging:
        merging = False
        swept = [c for c in out if id(c) in sections]
        for i, a in enumerate(swept):
            b = next((b for b in swept[i + 1:]
                      if _cut_gap(a, b, pr.clearance) < 2 * pr.min_wall), None)
            if b is None:
                continue
            (na, pa), (nb, pb) = sections.pop(id(a)), sections.pop(id(b))
            both = _fit_cutout(np.concatenate([pa, pb]))
            sections[id(both)] = (f"{na} and {nb}", np.concatenate([pa, pb]))
            out = [both if c is a else c for c in out if c is not b]
            ctx.note(f"top plate: one cut-out lets {na} and {nb} through (two would leave a "
                     "sliver of plate between them)")
            merging = True
            break
    return out


def _cut_gap(a: Cutout, b: Cutout, grow: float) -> float:
    """mm of plate between two hole or slot cut-outs as TopPlate cuts them (grown by
    ``grow`` all round); negative where they overlap."""
    (a0, a1, ra), (b0, b1, rb) = _stadium(a, grow), _stadium(b, grow)
    return _segment_distance(a0, a1, b0, b1) - ra - rb


def _stadium(c: Cutout, grow: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(one end, the other end, radius) of a hole's or slot's stadium in x, z, mm."""
    p = np.array([c.x, c.z])
    if c.kind != "slot":
        return p, p, float(c.size) / 2 + grow
    length, width = c.size
    u = np.array([np.cos(np.radians(c.angle)), np.sin(np.radians(c.angle))])
    half = max(length - width, 0.0) / 2
    return p - half * u, p + half * u, width / 2 + grow


def _segment_distance(a0, a1, b0, b1) -> float:
    """Distance between the 2-D segments a0-a1 and b0-b1 (0 where they cross)."""
    def point(p, q0, q1):
        d = q1 - q0
        t = 0.0 if not d @ d else float(np.clip((p - q0) @ d / (d @ d), 0.0, 1.0))
        return float(np.linalg.norm(p - (q0 + t * d)))

    def side(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    if (side(a0, a1, b0) * side(a0, a1, b1) < 0) and (side(b0, b1, a0) * side(b0, b1, a1) < 0):
        return 0.0
    return min(point(a0, b0, b1), point(a1, b0, b1), point(b0, a0, a1), point(b1, a0, a1))


def _fit_cutout(pts: np.ndarray) -> Cutout:
    """The TopPlate cut-out covering the swept section points (P, 2) of x, z: a round hole
    when the section is about as wide as long, else a slot along its principal direction
    (TopPlate adds the clearance all round)."""
    c = (pts.min(0) + pts.max(0)) / 2
    d = pts - c
    _, _, vt = np.linalg.svd(d - d.mean(0), full_matrices=False)
    u = vt[0]
    along, across = d @ u, d @ np.array([-u[1], u[0]])
    length, width = float(np.ptp(along)), float(np.ptp(across))
    if length < 1.3 * width:
        centre = c
        return Cutout(float(centre[0]), float(centre[1]), "hole",
                      float(2 * np.linalg.norm(pts - centre, axis=1).max()))
    centre = c + u * (along.max() + along.min()) / 2 + np.array([-u[1], u[0]]) * (
        across.max() + across.min()) / 2
    angle = float(np.degrees(np.arctan2(u[1], u[0])))
    return Cutout(float(centre[0]), float(centre[1]), "slot", (length + width, width), angle)


def _slab_section(mesh, pose, y_lo, y_hi):
    """(P, 2) x, z points of a posed mesh's sections in the slab y_lo..y_hi over all frames,
    or None when it never enters it."""
    V, F = mesh
    out = []
    for M in pose:
        W = V @ M[:3, :3].T + M[:3, 3]
        if W[:, 1].max() < y_lo or W[:, 1].min() > y_hi:
            continue
        m = trimesh.Trimesh(W, F, process=False)
        for y in np.linspace(y_lo + 0.05, y_hi - 0.05, 4):
            seg = trimesh.intersections.mesh_plane(m, (0, 1.0, 0), (0, y, 0))
            if len(seg):
                out.append(seg.reshape(-1, 3)[:, [0, 2]])
        inside = W[(W[:, 1] >= y_lo) & (W[:, 1] <= y_hi)]
        if len(inside):
            out.append(inside[:, [0, 2]])
    if not out:
        return None
    return np.concatenate(out)


# --- panels larger than the bed ------------------------------------------------------------

SPLIT_MARGIN = 14.0  # mm a panel piece leaves on the bed (the plates keep 6 mm edges)
TAB_SPACING = 60.0  # mm of cut per dovetail (at least two on a cut)
TAB_EDGE = 6.0  # mm a dovetail keeps from the panel's edges (where other panels meet it)


def _dirty(V, F, normal: int) -> np.ndarray:
    """(D, 3, 2) world (min, max) boxes of the triangles that are not on the panel's flat
    faces or its outer edge faces: the walls of holes, slots, tubes, bosses."""
    T = V[F]
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    flat = np.abs(n[:, normal]) > 0.999
    lo, hi = V.min(0), V.max(0)
    edge = np.zeros(len(T), bool)
    for a in range(3):
        if a == normal:
            continue
        edge |= np.all(np.abs(T[:, :, a] - lo[a]) < 1e-3, axis=1)
        edge |= np.all(np.abs(T[:, :, a] - hi[a]) < 1e-3, axis=1)
    keep = ~flat & ~edge
    return np.stack([T[keep].min(1), T[keep].max(1)], axis=-1)


def _covered(intervals, lo: float, hi: float) -> float:
    """Length of [lo, hi] covered by the union of ``intervals`` (K, 2)."""
    total, end = 0.0, lo
    for a, b in sorted((max(a, lo), min(b, hi)) for a, b in intervals if b > lo and a < hi):
        if b > end:
            total += b - max(a, end)
            end = b
    return total


def plan_cuts(V, F, normal: int, bed, printer, extra_dirty=()) -> list:
    """Where to cut a flat panel (mesh V (N, 3), F (M, 3), world) into pieces that fit the
    bed: ``Cut`` records across its longer in-plane axis (both axes when neither fits), each
    placed away from holes, slots and tubes where possible, with dovetails where the panel
    is plain. Empty when it fits already."""
    from part_templates.box import JOINT_DEPTH, JOINT_HEAD, Cut

    lo, hi = V.min(0), V.max(0)
    plane = [a for a in range(3) if a != normal]
    size = {a: float(hi[a] - lo[a]) for a in plane}
    small, large = sorted(float(v) for v in bed[:2])
    first = max(plane, key=lambda a: size[a])
    second = plane[0] if first == plane[1] else plane[1]
    if size[second] <= small - SPLIT_MARGIN:
        limits = {first: large - SPLIT_MARGIN}
    elif size[second] <= large - SPLIT_MARGIN:
        limits = {first: small - SPLIT_MARGIN}
    else:
        limits = {first: small - SPLIT_MARGIN, second: small - SPLIT_MARGIN}
    dirty = _dirty(np.asarray(V, float), np.asarray(F), normal)
    m = printer.min_wall + 1.0
    plans = {}
    for axis, usable in limits.items():
        if size[axis] <= usable:
            continue
        other = 3 - axis - normal
        n = 2
        while size[axis] > (n - 1) * (usable - JOINT_DEPTH) + usable - 10.0:
            n += 1
        cuts, prev = [], float(lo[axis])
        for k in range(1, n):
            ideal = lo[axis] + k * (size[axis] + JOINT_DEPTH) / n - JOINT_DEPTH
            c_lo = hi[axis] - usable - (n - k - 1) * (usable - JOINT_DEPTH)
            c_hi = prev + usable - JOINT_DEPTH
            best = None
            for c in np.arange(np.ceil(c_lo), np.floor(c_hi) + 0.5, 1.0):
                line = dirty[(dirty[:, axis, 1] > c - m) & (dirty[:, axis, 0] < c + m)]
                crossed = _covered(line[:, other], lo[other], hi[other])
                band = dirty[(dirty[:, axis, 1] > c - m)
                             & (dirty[:, axis, 0] < c + JOINT_DEPTH + m)][:, other]
                tabs = _tabs(band, float(lo[other]), float(hi[other]), JOINT_HEAD / 2 + m,
                             extra_dirty)
                score = (round(crossed, 1), -len(tabs), abs(c - ideal))
                if best is None or score < best[0]:
                    best = (score, c, tabs)
            _, c, tabs = best
            cuts.append(Cut(axis, float(c), tuple(tabs)))
            prev = float(c)
        plans[axis] = cuts
    return [c for cuts in plans.values() for c in cuts]


def _tabs(band, lo: float, hi: float, half: float, extra=()) -> list[float]:
    """Dovetail centres along a cut from ``lo`` to ``hi``: about one per TAB_SPACING (at least
    two), each where the band across the cut holds no hole within ``half``."""
    count = max(2, int((hi - lo) // TAB_SPACING))
    blocked = np.vstack([np.reshape(band, (-1, 2)), np.reshape(np.asarray(extra, float),
                                                               (-1, 2))])
    t = np.arange(lo + TAB_EDGE + half, hi - TAB_EDGE - half + 1e-9, 0.5)
    hit = (blocked[None, :, 1] > t[:, None] - half) & (blocked[None, :, 0] < t[:, None] + half)
    free = t[~np.any(hit, axis=1)].tolist()
    chosen: list[float] = []
    for j in range(count):
        ideal = lo + (hi - lo) * (j + 0.5) / count
        options = [t for t in free if all(abs(t - u) >= 2 * half + 4.0 for u in chosen)]
        if options:
            chosen.append(float(min(options, key=lambda t: abs(t - ideal))))
    return sorted(chosen)


def split_panels(ctx, meshes: dict) -> None:
    """Cut every static panel (walls, floor, top plate, supports) larger than the bed into
    dovetailed pieces named ``<panel>-1``, ``-2``, ... (``plan_cuts``, ``split_panel``); the
    pieces take the panel's place in the assembly, its meshes and its touching pairs."""
    import dataclasses

    from part_templates.box import split_panel
    from part_templates.export import footprint_fit

    pr, asm = ctx.printer, ctx.asm
    for s in list(asm.solids):
        if s.kind not in ("panel", "top", "support") or s.moving or not s.printable or (
                s.name not in meshes):
            continue
        V, F = meshes[s.name]
        normal = int(np.argmin(np.ptp(V, axis=0)))
        plane = [a for a in range(3) if a != normal]
        if footprint_fit(V[:, plane], float(np.ptp(V[:, normal])), pr.bed)["fits"]:
            continue
        cuts = plan_cuts(V, F, normal, pr.bed, pr)
        if not cuts:
            continue
        pieces = split_panel(s.shape, cuts, normal, pr)
        names = [f"{s.name}-{k + 1}" for k in range(len(pieces))]
        at = asm.solids.index(s)
        asm.solids[at:at + 1] = [dataclasses.replace(s, name=n, shape=p)
                                 for n, p in zip(names, pieces, strict=True)]
        del meshes[s.name]
        for n, p in zip(names, pieces, strict=True):
            meshes[n] = kernel.mesh(p, 0.05)
        for pair in [p for p in asm.touching if s.name in p]:
            asm.touching.discard(pair)
            (other,) = pair - {s.name} or {s.name}
            for n in names:
                asm.touch(n, other)
        axis = "xyz"
        where = ", ".join(f"{axis[c.axis]} = {c.at:.1f} ({len(c.tabs)} dovetails)"
                          for c in cuts)
        ctx.note(f"{s.name}: larger than the bed; printed in {len(pieces)} pieces cut at "
                 f"{where}, glued")


__all__ = ["build_axles", "build_top_plate", "drill_posts", "plan_cuts", "split_panels"]
