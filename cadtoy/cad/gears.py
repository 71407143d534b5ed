"""The gear system (bevel pair to a vertical shaft, optional spur chain, turntable) and the
belt-pulley in CAD, from the templates' cached involute gears and V-groove pulleys.

The bevel pair's common apex is the part's local origin, as in the mechanism; vertical shafts
turn at the exact tooth ratios, and every gear's tooth phase follows its mesh, so the gears
stay in mesh at every frame (the checks measure it).
"""

from __future__ import annotations

import numpy as np

from cadtoy.cad import kernel
from cadtoy.cad.cams import FLAT, bevel_place, tolerance
from cadtoy.cad.context import Guide, Shaft
from cadtoy.cad.model import AXLE, Probe, frame, rigid, rotations, transform
from cadtoy.mechanisms.base import FAB
from cadtoy.mechanisms.belt_pulley import GROOVE_ANGLE, LAND
from part_templates import CrankDisc, Pulley, bevel_pair, spur_pair
from part_templates._geometry import mount_on_axle
from part_templates.axles import Axle
from part_templates.gears import SpurGear


def location_matrix(loc) -> np.ndarray:
    """(4, 4) of a build123d ``Location``."""
    trsf = loc.wrapped.Transformation()
    return np.array([[trsf.Value(r, c) for c in range(1, 5)] for r in range(1, 4)]
                    + [[0.0, 0.0, 0.0, 1.0]])


def _vertical(flat_dir, origin) -> np.ndarray:
    """Template frame for a part turning about local +y: Z up, its +Y (the bore's flat) along
    the horizontal ``flat_dir``."""
    f = np.asarray(flat_dir, float)
    f = f - f[1] * np.array([0, 1.0, 0])
    f /= np.linalg.norm(f)
    return frame(np.cross(f, [0, 1.0, 0]), (0, 1.0, 0), origin)


def build_gear(ctx, pp) -> None:
    part = pp.part
    pr = ctx.printer
    off = ctx.offset(pp)
    theta = ctx.theta[pp.axis]
    z1, z2 = (int(z) for z in part.bevel)
    m, side = float(part.module), int(part.side)
    ad = ctx.axle_d[pp.axis]  # the vertical shafts match the driving axle
    cone = m * np.hypot(z1, z2) / 2  # cone distance, mm
    fw = float(min(6.0, cone / 3 - 0.01))
    pair = bevel_pair(z1, z2, m, face_width=fw, axle_diameter=ad, axle_flat=FLAT, printer=pr)
    place, flip = bevel_place(pair, side)
    if side > 0 and z1 % 2:
        ctx.note(f"{pp.name}: the driving bevel has an odd tooth count; its bore's flat is "
                 "turned half a turn from the axle's")
    if pp.shares is None:
        g1 = ctx.add(f"{pp.name}-bevel-1", pair.gear1, "gear", pp.name,
                     rigid(t=off) @ place @ flip, template=pair.gear1, pose=ctx.spin(pp.axis))
        box = g1.shape.bounding_box()
        ctx.key(pp.axis, g1.name, box.min.X, box.max.X)
    else:
        g1 = ctx.asm.solid(f"{pp.shares}-bevel-1")
        ctx.note(f"{pp.name}: shares {pp.shares}'s driving bevel gear")
    P2 = location_matrix(pair.placement)
    omega = [-side * z1 / z2]
    for a, b in zip(part.spur[:-1], part.spur[1:], strict=False):
        omega.append(-a / b * omega[-1])
    if abs(omega[-1] - float(part.ratio)) > 1e-12:
        raise AssertionError(f"{pp.name}: gear chain ratio {omega[-1]} != {part.ratio}")

    def vpose(k, x, z):
        return ctx.world(pp, rotations([0, 1.0, 0], omega[k] * theta, (x, 0.0, z)),
                         carried=False)

    g2_place = rigid(t=off) @ place
    g2 = ctx.add(f"{pp.name}-bevel-2", pair.gear2, "gear", pp.name, g2_place, pose=vpose(0, 0, 0),
                 wall=g1.wall)
    ctx.asm.meshing.append((g1.name, g2.name))
    ctx.asm.touch(g1.name, g2.name)
    R2 = (place @ P2)[:3, :3]
    flat0 = R2 @ np.array([0, 1.0, 0])
    gamma2 = np.arctan2(z2, z1)
    apex2 = transform(place @ P2, [0.0, 0.0, m * z2 / 2 / np.tan(gamma2)])
    apex1 = transform(place, pair.gear1.apex)
    axis2 = R2 @ [0, 0, 1.0]

    def bevel(frames):
        angle = np.degrees(np.arccos(np.clip(abs(axis2 @ [1.0, 0, 0]), 0, 1)))
        dev = max(np.linalg.norm(apex2 - apex1), abs(90 - angle) * np.pi / 180 * 10)
        return np.full(len(frames), dev)

    ctx.asm.probes.append(Probe("gear_mesh", f"{pp.name}: bevel apexes meet at 90 deg", bevel,
                                TOL_GEAR, "distance between the pitch cones' apexes, mm (or "
                                "the axis angle error as mm at 10 mm)"))
    g2_box = g2.shape.bounding_box()
    y_bottom = g2_box.min.Y - off[1]
    # the spur chain along `heading`, at spur_height
    d = np.array([np.cos(part.heading), 0.0, np.sin(part.heading)])
    shafts = [(np.zeros(3), flat0)]
    gears = [g2]
    if part.spur:
        h = part.spur_height
        thick = FAB.plate
        at = 0.0
        alpha = None
        base = frame(d, (0, 1.0, 0))
        prev = None
        for i, z in enumerate(part.spur):
            if i:
                sp = spur_pair(part.spur[i - 1], z, m, thickness=thick, axle_diameter=ad,
                               axle_flat=FLAT, printer=pr)
                M = location_matrix(sp.placement)
                beta = np.arctan2(M[1, 0], M[0, 0])
                at += sp.centre_distance
                alpha = beta - part.spur[i - 1] / z * alpha
                want = part.centre_distances[i - 1]

                def spur_cd(frames, got=sp.centre_distance, want=want):
                    return np.full(len(frames), got - want)

                ctx.asm.probes.append(Probe(
                    "gear_mesh", f"{pp.name}: spur {i - 1}-{i} centre distance", spur_cd,
                    TOL_GEAR, "template centre distance minus the mechanism's m (z1 + z2) / 2, "
                    "mm (backlash is cut into the teeth)"))
            else:
                f_t = base[:3, :3].T @ flat0  # shaft 0's flat in the chain frame
                alpha = float(np.arctan2(-f_t[0], f_t[1]))
            c = at * d + [0.0, h, 0.0]
            gear_t = SpurGear(z, m, thick, backlash=0.1, axle_diameter=ad, axle_flat=FLAT,
                              printer=pr)
            gplace = rigid(t=off) @ rigid(base[:3, :3], c) @ rotations([0, 0, 1.0], [alpha])[0]
            g = ctx.add(f"{pp.name}-spur-{i}", gear_t, "gear", pp.name, gplace,
                        template=gear_t, pose=vpose(i, c[0], c[2]))
            if prev is not None:
                ctx.asm.meshing.append((prev.name, g.name))
                ctx.asm.touch(prev.name, g.name)
            prev = g
            gears.append(g)
            if i:
                shafts.append((c * [1, 0, 1], gplace[:3, :3] @ [0, 1.0, 0]))
        if any(abs(s) > 1e-9 for s in part.shifts):
            ctx.note(f"{pp.name}: the gears' own profile shifts {part.shifts} are replaced by "
                     "the templates' (balanced, none at 18+ teeth)")
    # turntable on the last shaft, its top face at `height`
    last = len(shafts) - 1
    cx, cz = shafts[-1][0][0], shafts[-1][0][2]
    rt = float(part.radius + FAB.hub)
    disc = kernel.cylinder((0, 0, -FAB.plate / 2), (0, 0, FAB.plate / 2), rt)
    table_t = mount_on_axle(disc, FAB.plate, ad, FLAT, 0.0, pr)
    tplace = rigid(t=off) @ _vertical(shafts[-1][1], (cx, part.height - FAB.plate / 2, cz))
    table = ctx.add(f"{pp.name}-turntable", table_t, "turntable", pp.name, tplace,
                    template=table_t, pose=ctx.world(pp, rotations(
                        [0, 1.0, 0], omega[last] * theta, (cx, 0.0, cz))),
                    wall=rt - (ad + pr.hole_clearance) / 2)
    handle = part.handle(theta)[0] + off
    ctx.outputs[pp.name] = (table.name, transform(np.linalg.inv(tplace), handle))
    # vertical shafts: from below their gear up into the top plate (a bushing) or the table
    plate_lo, plate_hi = ctx.plate_y[0] - off[1], ctx.plate_y[1] - off[1]
    table_lo, table_hi = part.height - FAB.plate, part.height
    for k, (c, flat) in enumerate(shafts):
        lo = y_bottom if k == 0 else part.spur_height - FAB.plate / 2 - 1.0
        top = max(plate_hi, table_hi) if k == last else plate_hi
        if k == last and table_lo >= plate_hi:
            top = table_hi
        shaft_t = Axle(ad, top - lo, FLAT, pr)
        splace = rigid(t=off) @ _vertical(flat, (c[0], lo, c[2]))
        s = ctx.add(f"{pp.name}-shaft-{k}", shaft_t, "shaft", pp.name, splace,
                    template=shaft_t, pose=vpose(k, c[0], c[2]))
        ctx.asm.touch(s.name, gears[k].name)
        if k == last:
            ctx.asm.touch(s.name, table.name)
        crosses_table = k == last and table_hi > plate_lo and table_lo < plate_hi
        if top >= plate_lo:
            highest = max([gg.shape.bounding_box().max.Y for gg in gears] + (
                [table.shape.bounding_box().max.Y] if not crosses_table and table_hi < plate_lo
                else []))
            w = transform(splace, [0.0, 0.0, 0.0])
            if crosses_table:
                ctx.guides.append(Guide(float(w[0]), float(w[2]), "hole", 2 * rt,
                                        table.name, 0.0))
                ctx.guides.append(Guide(float(w[0]), float(w[2]), "hole", ad, s.name, 0.0))
                ctx.note(f"{pp.name}: the turntable sits in the top plate's hole (flush)")
            else:
                ctx.guides.append(Guide(float(w[0]), float(w[2]), "bushing", ad, s.name,
                                        ctx.plate_y[0] - highest))


TOL_GEAR = 0.05  # mm


def build_belt(ctx, pp) -> None:
    part = pp.part
    pr = ctx.printer
    off = ctx.offset(pp)
    theta = ctx.theta[pp.axis]
    d1, d2 = int(part.d1), int(part.d2)
    cord = part.cord
    if pp.to_axis is not None:
        to = ctx.design.axis(pp.to_axis)
        here = ctx.design.axis(pp.axis)
        c = np.array([0.0, to.y - here.y, to.z - here.z])
        ad2 = ctx.axle_d[pp.to_axis]
        theta2 = ctx.theta[pp.to_axis]
    else:
        c = part.dist * np.array([0.0, np.cos(part.heading), np.sin(part.heading)])
        ad2 = 6.0 if d2 >= 16 else 4.0
        theta2 = float(part.ratio) * theta
    p1 = _pulley(ctx, pp, d1, cord, ctx.axle_d[pp.axis])
    p2 = _pulley(ctx, pp, d2, cord, ad2)
    s1 = ctx.add(f"{pp.name}-pulley-1", p1, "pulley", pp.name, rigid(AXLE, off), template=p1,
                 pose=ctx.spin(pp.axis))
    ctx.key(pp.axis, s1.name, off[0] - p1.width / 2, off[0] + p1.width / 2)
    c_world = off + c
    spin2 = rotations([1.0, 0, 0], theta2, c_world)
    s2 = ctx.add(f"{pp.name}-pulley-2", p2, "pulley", pp.name, rigid(AXLE, c_world), template=p2,
                 pose=spin2)
    tol = tolerance(ctx)
    if pp.to_axis is not None:
        ctx.key(pp.to_axis, s2.name, c_world[0] - p2.width / 2, c_world[0] + p2.width / 2)
        k = float(ctx.design.axis(pp.to_axis).turns / ctx.design.axis(pp.axis).turns)

        def ratio(frames, k=k):
            return np.full(len(frames), abs(k - float(part.ratio)) * 360.0)

        ctx.asm.probes.append(Probe("belt", f"{pp.name}: belt ratio = axis speed ratio", ratio,
                                    0.5, "turn error of the driven axis per turn, degrees"))
    dist = float(np.linalg.norm(c))

    def centres(frames, dist=dist):
        return np.full(len(frames), dist - part.dist)

    ctx.asm.probes.append(Probe("belt", f"{pp.name}: pulley centre distance", centres, tol,
                                "built minus mechanism centre distance, mm"))
    _belt(ctx, pp, s1, s2, off, c, d1, d2, cord)
    if pp.drives is None:
        ctx.outputs[pp.name] = (s2.name, np.zeros(3))
        return
    # the driven crank on a short axle of its own
    ox = float(part.ox)
    handle = part.handle(theta)[0] + off
    w2 = p2.width
    x_c = ox - WEB - PIN_L
    lo_x, hi_x = min(-w2 / 2, x_c - WEB / 2) - 4.0, max(w2 / 2, x_c + WEB / 2) + 4.0
    if part.radius >= 6.5:
        try:
            crank_t = CrankDisc(radius=part.radius, pin_diameter=4.0, pin_length=PIN_L,
                                thickness=WEB, axle_diameter=ad2, axle_flat=FLAT,
                                phase=float(np.degrees(part.phase)), printer=pr)
        except ValueError as exc:
            crank_t = None
            ctx.note(f"{pp.name}: no crank on the driven axle ({exc})")
    else:
        crank_t = None
        ctx.note(f"{pp.name}: the crank radius {part.radius:.1f} mm is too small for a printed "
                 "crank pin; the handle is fixed to the driven pulley's face")
    if crank_t is not None:
        cplace = rigid(AXLE, off + [x_c, c[1], c[2]])
        crank = ctx.add(f"{pp.name}-crank", crank_t, "crank", pp.name, cplace,
                        template=crank_t, pose=spin2)
        ctx.outputs[pp.name] = (crank.name, transform(np.linalg.inv(cplace), handle))
        if -w2 / 2 - 0.3 < ox < w2 / 2 + WEB + PIN_L + 0.3:
            ctx.note(f"{pp.name}: the crank at x = {ox:.1f} mm from the pulley crowds it")
    else:
        ctx.outputs[pp.name] = (s2.name, transform(np.linalg.inv(s2.place), handle))
    ctx.shafts.append(Shaft(f"{pp.name}-shaft", float(c_world[1]), float(c_world[2]),
                            float(off[0] + lo_x), float(off[0] + hi_x), ad2, pp.name, spin2))


WEB = 5.0
PIN_L = 6.0


def _pulley(ctx, pp, d: int, cord: float, axle: float):
    for cord_d, angle in ((cord, GROOVE_ANGLE), (2.0, 60.0), (1.5, 60.0)):  # fallbacks: narrower
        try:
            return Pulley(pitch_diameter=float(d), cord_diameter=cord_d, groove_angle=angle,
                          land=LAND, axle_diameter=axle, axle_flat=FLAT, printer=ctx.printer)
        except ValueError as exc:
            last = exc
    raise ValueError(f"{pp.name}: a {d} mm pulley cannot be printed on a {axle:g} mm axle "
                     f"({last})")


def _belt(ctx, pp, s1, s2, off, c, d1, d2, cord) -> None:
    """The round belt (an O-ring, bought, not printed) on the two pitch circles: a swept
    circle along the open belt's path; crossed belts are listed but not drawn."""
    part = pp.part
    if part.crossed:
        ctx.note(f"{pp.name}: crossed O-ring belt, pitch length {part.belt_length:.1f} mm "
                 "(not drawn)")
        return
    try:
        from build123d import Circle, Line, Plane, ThreePointArc, Wire, sweep

        r1, r2 = d1 / 2, d2 / 2
        L = float(np.linalg.norm(c))
        e = c[1:] / L
        nrm = np.array([-e[1], e[0]])
        s = (r1 - r2) / L
        cs = np.sqrt(max(1 - s * s, 0.0))
        t_side = [s * e + cs * nrm, s * e - cs * nrm]  # outward normals at tangency
        a1, a2 = (r1 * t for t in t_side)
        b1, b2 = (c[1:] + r2 * t for t in t_side)

        def P(q):
            return (0.0, float(q[0]), float(q[1]))

        path = Wire([Line(P(a1), P(b1)), ThreePointArc(P(b1), P(c[1:] + r2 * e), P(b2)),
                     Line(P(b2), P(a2)), ThreePointArc(P(a2), P(-r1 * e), P(a1))])
        start = np.array(P(a1))
        tangent = np.array(P(b1)) - start
        profile = Plane(origin=tuple(start), z_dir=tuple(tangent)) * Circle(cord / 2)
        belt = sweep(profile, path=path)
        solid = ctx.add(f"{pp.name}-belt", belt, "belt", pp.name, rigid(t=off),
                        printable=False, wall=cord)
        ctx.asm.touch(solid.name, s1.name)
        ctx.asm.touch(solid.name, s2.name)
        if not solid.shape.is_valid or solid.shape.volume <= 0:
            raise ValueError("invalid sweep")
        ctx.note(f"{pp.name}: O-ring belt, cord {cord:g} mm, pitch length "
                 f"{part.belt_length:.1f} mm (buy one 5-10 % shorter)")
    except Exception as exc:  # the belt is a picture of a bought part: never fail on it
        if any(s.name == f"{pp.name}-belt" for s in ctx.asm.solids):
            ctx.asm.solids.remove(ctx.asm.solid(f"{pp.name}-belt"))
        ctx.note(f"{pp.name}: belt not drawn ({type(exc).__name__}: {exc}); pitch length "
                 f"{part.belt_length:.1f} mm")
