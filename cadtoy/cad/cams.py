"""Cams and their followers in CAD: the mechanism's exact profile extruded by ``ProfileCam``,
translating flat, roller (or round-nosed) and helical followers with top-plate guides, and
rockers (plate levers on pivot pins, on the cam or on a push rod).

Every follower is placed from the kinematics' lift at frame 0 and moved by the lift (or the
rocker angle) over the cycle; the probes then measure, on the built solids' own geometry (the
cam's built outline and the follower's contact element, both posed), that they touch.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from cadtoy.cad import kernel
from cadtoy.cad.context import Guide
from cadtoy.cad.model import AXLE, Probe, frame, rigid, rotations, transform, translations
from cadtoy.mechanisms.base import FAB
from cadtoy.mechanisms.followers import FORK_CHEEK
from part_templates import FlatFollower, ProfileCam, RollerFollower, bevel_pair
from part_templates.axles import Axle
from part_templates.gears import BevelGear

CAM_T = FAB.plate  # cam thickness along the axle, mm (the mechanisms' proxies use it)
ROD = 6.0  # follower rod diameter / width, mm
FLAT = 0.5  # D-flat depth of axles and bores, mm
TOL = 0.05  # slack on the printer clearance for the agreement probes, mm
UP = frame((1.0, 0, 0), (0, 1.0, 0))[:3, :3]  # translating follower: template Z -> local +y


def tolerance(ctx) -> float:
    return ctx.printer.clearance + TOL


def build_cam(ctx, pp) -> None:
    part = pp.part
    off = ctx.offset(pp)
    profile = np.asarray(part.profile, float)
    if pp.type == "double_cam":  # a flat face rests on the hull of the two ellipses
        profile = profile[ConvexHull(profile).vertices]
    ad = ctx.axle_d[pp.axis]
    cam_t = ProfileCam(profile, thickness=CAM_T, axle_diameter=ad, axle_flat=FLAT,
                       phase=float(np.degrees(part.phase)), printer=ctx.printer)
    cam = ctx.add(f"{pp.name}-cam", cam_t, "cam", pp.name, rigid(AXLE, off), template=cam_t,
                  pose=ctx.spin(pp.axis))
    ctx.key(pp.axis, cam.name, off[0] - CAM_T / 2, off[0] + CAM_T / 2)
    follower = part.follower
    if follower in ("translating_flat", "translating_roller", "helical"):
        _translating(ctx, pp, cam)
    else:
        _rocker(ctx, pp, cam)


def cam_outline(ctx, pp, cam, frames) -> np.ndarray:
    """(F, M, 2) the built cam's outline in the part's cam plane (local y, z) at ``frames``."""
    pts = np.column_stack([cam.template.profile, np.zeros(len(cam.template.profile))])
    world = transform(cam.at(frames) @ cam.place, pts)
    return world[..., 1:] - ctx.offset(pp)[1:]


def _lift(part, theta) -> np.ndarray:
    return part._lift(part.batch(), (theta + part.phase)[None])[0]


def _segment_distance(q: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from points q (F, 2) to the closed polylines poly (F, M, 2)."""
    a = poly - q[:, None]
    d = np.roll(poly, -1, axis=1) - poly
    t = np.clip(-np.sum(a * d, -1) / np.maximum(np.sum(d * d, -1), 1e-300), 0, 1)
    return np.linalg.norm(a + t[..., None] * d, axis=-1).min(1)


def _inside(q: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """(F,) bool: q (F, 2) inside the closed polylines poly (F, M, 2) (winding number)."""
    rel = poly - q[:, None]
    ang = np.arctan2(rel[..., 1], rel[..., 0])
    turn = np.angle(np.exp(1j * (np.roll(ang, -1, axis=1) - ang))).sum(1)
    return np.abs(turn) > np.pi


def _translating(ctx, pp, cam) -> None:
    part, follower = pp.part, pp.part.follower
    theta = ctx.theta[pp.axis]
    off = ctx.offset(pp)
    lift = _lift(part, theta)
    handle = part.handle(theta)
    arm = np.array([handle[0, 0], 0.0, handle[0, 2]])  # a helical rod's arm turns with it
    if np.hypot(arm[0], arm[2]) < 0.05:  # well inside the handle tolerance: on the rod
        arm = np.zeros(3)
    pr = ctx.printer
    slotted = ctx.slot_side(pp, ROD, -arm) if follower != "helical" else None
    drop = 0.0
    if slotted is not None:  # the rod stops under the component; an arm and a post go round
        drop = slotted["depth"] + pr.clearance  # the arm's top (4 mm thick) clears it
        arm_low = ctx.offset(pp)[1] + lift.min() + float(part.rod) - drop - 4.0
        # a foot rising into the top plate gets the plate cut for the follower's whole sweep
        # (no guide), so an arm passing the plate there is cut for too
        through = ctx.offset(pp)[1] + lift.max() + _body_top(part, pr) > ctx.plate_y[0]
        if part.rod - drop < 3.0 + ROD + 1.0:
            ctx.note(f"{pp.name}: {pp.drives} reaches too far below its slot for a post "
                     "beside it; the rod runs up to the slot (the component is carved)")
            slotted, drop = None, 0.0
        elif arm_low < ctx.plate_y[1] + pr.clearance and not through:
            # no room between the plate and the component: the arm runs under the plate and
            # the post rises through it (its square hole guides the follower)
            under = ctx.offset(pp)[1] + lift.max() + float(part.rod) - (
                ctx.plate_y[0] - pr.clearance)
            if part.rod - under < 3.0 + ROD + 1.0:  # no printable rod under the arm
                ctx.note(f"{pp.name}: {pp.drives} comes too close to the top plate for an arm "
                         "to a post beside it; the rod runs up to the slot (the component is "
                         "carved)")
                slotted, drop = None, 0.0
            else:
                drop = under
                slotted["under"] = True
                ctx.slotted[pp.name] = slotted
                ctx.note(f"{pp.name}: {pp.drives} sits too close to the top plate for an arm "
                         "over it: the arm runs under the plate and its post rises through "
                         "the plate's square hole beside the component")
        else:
            ctx.slotted[pp.name] = slotted
    rod = float(part.rod) - drop
    body_top, radius = 0.0, 0.0
    if follower == "translating_roller":
        radius = float(part.roller)
        template, contact_z = _roller_follower(ctx, pp, radius, rod)
        body_top = getattr(template, "fork_top", 0.0)
        rod_kind, rod_size = "square_bushing", template.rod_width
    else:
        foot = 2 * max(part.foot_radius, _carried_reach(ctx, pp, cam, lift) + 2.0)
        length = max(rod, 3.0 + ROD + 0.5)
        if length > rod + 1e-9:
            ctx.note(f"{pp.name}: the rod ({rod:.1f} mm) is shorter than a printable "
                     f"follower; it is built {length:.1f} mm long (the handle sits higher)")
        template = FlatFollower(rod_diameter=ROD, length=length, foot_diameter=foot,
                                foot_thickness=3.0, printer=pr)
        contact_z, body_top = 0.0, 3.0
        rod_kind, rod_size = "bushing", ROD
    top = template.handle_point[2]  # the rod's top, template z
    length = top + drop  # the handle's height, template z
    # template origin (its contact point) at local (0, lift0 - contact_z, 0)
    place_local = rigid(UP, (0.0, lift[0] - contact_z, 0.0))
    shape = template
    reach = arm + (slotted["axis"] * slotted["post"] if slotted else 0.0)
    # what of the follower stands round the handle: the rod's corners near its top and the arm's
    near = [(x, y, z) for x in (-ROD / 2, ROD / 2) for y in (-ROD / 2, ROD / 2)
            for z in (top - 2 * ROD, top)]
    if np.any(reach):  # a horizontal arm at the rod's top to the handle (or to the post)
        a0 = np.array([0.0, 0.0, top - 2.0])
        a1 = np.array([reach[0], -reach[2], top - 2.0])
        shape = template + kernel.bar(a0, a1, ROD, 4.0, (0, 0, 1), pad=ROD / 2)
        near += kernel.bar_corners(a0, a1, ROD, 4.0, (0, 0, 1), pad=ROD / 2).tolist()
    ctx.near_pin[pp.name] = np.array(near)
    if slotted:  # the post beside the component, up past the slot's line
        shape = shape + kernel.bar((a1[0], a1[1], top - 4.0), (a1[0], a1[1], length + 3.0),
                                   ROD, ROD, (1, 0, 0))
    local = translations(np.column_stack([np.zeros_like(lift), lift - lift[0],
                                          np.zeros_like(lift)]))
    if follower == "helical":
        spin = rotations([0, 1.0, 0], float(part.spin_ratio) * theta)
        local = spin @ local
    pose = ctx.world(pp, local)
    place = rigid(t=off) @ place_local
    fol = ctx.add(f"{pp.name}-follower", shape, "follower", pp.name, place, template=template,
                  pose=pose, wall=template.wall)
    ctx.asm.touch(cam.name, fol.name)
    handle_t = np.array([arm[0], -arm[2], length])
    ctx.outputs[pp.name] = (fol.name, handle_t)
    for name in ("roller", "pin"):
        piece = getattr(template, name, None)
        if piece is not None:
            s = ctx.add(f"{pp.name}-{name if name == 'roller' else 'roller-pin'}", piece,
                        "roller" if name == "roller" else "pin", pp.name, place, pose=pose,
                        wall=getattr(piece, "wall", None))
            ctx.asm.touch(cam.name, s.name)
            ctx.asm.touch(fol.name, s.name)
    if follower == "helical":
        _helical_gears(ctx, pp, cam, fol)
    # the guide: a bushing in the top plate where the rod passes it
    rod_top = lift + top - contact_z + off[1]
    low = lift - contact_z + body_top + off[1]
    if slotted and slotted.get("under"):  # the post, not the rod, passes the plate
        post = transform(place, (a1[0], a1[1], 0.0))
        ctx.guides.append(Guide(float(post[0]), float(post[2]), "square_bushing", ROD,
                                fol.name, ctx.bushing_room(rod_top)))
    elif rod_top.max() > ctx.plate_y[0] and low.min() < ctx.plate_y[1]:
        xz = transform(place, [0.0, 0.0, 0.0])
        carrier = ctx.carrier(pp)
        orbit = carrier is not None and np.abs(
            transform(carrier, xz)[:, [0, 2]] - xz[[0, 2]]).max() > 1
        if orbit:
            ctx.note(f"{pp.name}: its follower rides on {ctx.toy.component(pp.drives).parent} "
                     "(decomposed motion) off that component's axis, so it orbits the "
                     "printed cam: not buildable as one (no top-plate guide)")
        elif low.max() > ctx.plate_y[0]:
            ctx.note(f"{pp.name}: the follower's foot rises into the top plate (the cam is "
                     "too tall for the box); the plate is cut for it, no guide")
        elif np.any(reach) and (rod_top - 4.0).min() < ctx.plate_y[1] and (
                rod_top.max() > ctx.plate_y[0]) and not slotted:
            ctx.note(f"{pp.name}: the follower's arm to its handle passes through the top "
                     "plate; the plate is cut for it, no guide")
        else:
            ctx.guides.append(Guide(float(xz[0]), float(xz[2]), rod_kind, float(rod_size),
                                    fol.name, ctx.bushing_room(low)))
    else:
        ctx.note(f"{pp.name}: the follower does not reach the top plate, so it has no guide "
                 "bushing there; it needs a guide inside the box")
    # probes: the follower's contact element, posed as built (riding on a parent component
    # too), on the built cam's outline
    tol = tolerance(ctx)
    if follower == "translating_roller":
        centre_t = np.asarray(template.roller_center)

        def roller_gap(frames):
            outline = cam_outline(ctx, pp, cam, frames)
            c = fol.world(centre_t, frames) - off
            d = _segment_distance(c[:, 1:], outline)
            gap = np.where(_inside(c[:, 1:], outline), -d - radius, d - radius)
            return np.abs(gap) + np.abs(c[:, 0])  # and the roller stays in the cam's plane

        ctx.asm.probes.append(Probe("cam_contact", f"{pp.name}: roller on cam", roller_gap, tol,
                                    "distance from the roller to the cam outline minus its "
                                    "radius, plus its distance from the cam's plane, mm"))
    else:
        half = template.foot_diameter / 2

        def flat_gap(frames):
            outline = cam_outline(ctx, pp, cam, frames)
            face = fol.world((0.0, 0.0, 0.0), frames) - off
            k = outline[..., 0].argmax(1)
            z_at = outline[np.arange(len(frames)), k, 1]
            gap = face[:, 1] - outline[..., 0].max(1)
            # the contact line's farthest point from the face's centre must lie on the face
            reach = np.hypot(np.abs(face[:, 0]) + CAM_T / 2, z_at - face[:, 2])
            return np.where(reach <= half, gap, np.inf)

        ctx.asm.probes.append(Probe("cam_contact", f"{pp.name}: flat face on cam", flat_gap, tol,
                                    "height of the follower's face over the cam's highest "
                                    "point, mm (inf: the contact leaves the face)"))


def _body_top(part, printer) -> float:
    """Height of a translating follower's foot (flat, ``foot_thickness`` 3) or, at least, of
    its fork or round nose (roller: ``fork_top`` less the contact's depth, >= the radius) over
    the cam contact, mm."""
    if part.follower == "translating_roller":
        return float(part.roller)
    return 3.0


def _carried_reach(ctx, pp, cam, lift) -> float:
    """How far from a flat face's centre the cam's contact goes over the cycle when the
    follower rides on a decomposed parent component (docs/decomposition.md): the parent's
    motion carries the face across the cam (the lazy drawer's seat follower travels with its
    scaffold along z), so the face must cover the contact line (cam width) wherever the carrier
    puts it. 0 when the follower is not carried. mm."""
    carrier = ctx.carrier(pp)
    if carrier is None:
        return 0.0
    off = ctx.offset(pp)
    frames = np.arange(ctx.n)
    # the face centre sits at local (0, lift, 0) and rides the carrier too
    face = np.column_stack([np.zeros_like(lift), lift, np.zeros_like(lift)]) + off
    centre = np.einsum("nij,nj->ni", carrier[:, :3, :3], face) + carrier[:, :3, 3] - off
    outline = cam_outline(ctx, pp, cam, frames)
    k = outline[..., 0].argmax(1)
    z_at = outline[frames, k, 1]
    reach = np.hypot(np.abs(centre[:, 0]) + CAM_T / 2, z_at - centre[:, 2])
    return float(reach.max())


def _roller_follower(ctx, pp, radius: float, rod: float):
    """A RollerFollower for a roller of ``radius``, or a round-nosed rod of the same radius
    where the fork cannot be printed that small. Returns (template, how far its template
    origin, the contact point, lies below the roller centre, mm)."""
    pr = ctx.printer
    length = rod + radius
    shortest = 2 * radius + pr.clearance + FORK_CHEEK + ROD + 0.01  # the fork, then some rod
    for pin in (3.0, 2.5, 2.0, 1.5):
        try:
            t = RollerFollower(rod_width=ROD, length=max(length, shortest),
                               roller_diameter=2 * radius, roller_width=CAM_T, pin_diameter=pin,
                               cheek=FORK_CHEEK, printer=pr)
        except ValueError:
            continue
        t.fork_top = 2 * radius + pr.clearance + FORK_CHEEK
        t.rod_width = ROD
        if length < shortest:
            ctx.note(f"{pp.name}: the rod is built {shortest - length:.1f} mm longer than the "
                     "handle needs (the shortest printable roller follower)")
        return t, radius
    ctx.note(f"{pp.name}: a roller of radius {radius:g} mm is too small for a printed fork; "
             "the follower has a round nose of that radius instead (it slides on the cam)")
    return RoundNose(radius, max(length, 4 * radius + 4.0), pr), radius


class RoundNose:
    """A square rod (side 2 r, at least 2 min_wall) ending in a half-cylinder of radius r and
    the cam's width plus clearance whose axis is X: kinematically the roller it replaces
    (contact at the origin, moves along +Z)."""

    def __new__(cls, radius: float, length: float, printer, width: float | None = None):
        from build123d import Align, Box, Cylinder, Pos, Rot

        width = max(2 * radius if width is None else width, printer.min_wall * 2)
        span = CAM_T + 2 * printer.clearance
        up = (Align.CENTER, Align.CENTER, Align.MIN)
        nose = Pos(0, 0, radius) * Rot(0, 90, 0) * Cylinder(radius, span)
        # the rod starts inside the nose, off the cylinder's seam lines
        rod = Pos(0, 0, 1.5 * radius) * Box(width, width, length - 1.5 * radius, align=up)
        part = (nose + rod).clean()
        part.rod_width = width
        part.roller_center = (0.0, 0.0, radius)
        part.handle_point = (0.0, 0.0, length)
        part.contact_point = (0.0, 0.0, 0.0)
        part.fork_top = 2 * radius
        part.wall = min(width, 2 * radius)
        return part


def _helical_gears(ctx, pp, cam, fol) -> list:
    """The splined bevel pair that turns a helical follower's rod (paper: a rod turned while
    it is lifted)."""
    part = pp.part
    z1, z2 = part.spin_teeth
    m = float(part.spin_module)
    side = int(part.spin_side)
    ad = ctx.axle_d[pp.axis]
    pair = bevel_pair(z1, z2, m, face_width=min(6.0, m * z2 / 2 / 3), axle_diameter=ad,
                      axle_flat=FLAT, printer=ctx.printer)
    rod_gear = BevelGear(z2, z1, m, face_width=min(6.0, m * z2 / 2 / 3),
                         axle_diameter=ROD, axle_flat=0.0, printer=ctx.printer)
    place, flip = bevel_place(pair, side)
    off = ctx.offset(pp)
    g1 = ctx.add(f"{pp.name}-spin-gear", pair.gear1, "gear", pp.name,
                 rigid(t=off) @ place @ flip, template=pair.gear1, pose=ctx.spin(pp.axis))
    ctx.key(pp.axis, g1.name, *_x_range(g1))
    theta = ctx.theta[pp.axis]
    pose = ctx.world(pp, rotations([0, 1.0, 0], float(part.spin_ratio) * theta), carried=False)
    g2 = ctx.add(f"{pp.name}-rod-gear", rod_gear, "gear", pp.name,
                 rigid(t=off) @ place @ _placement_matrix(pair), template=rod_gear, pose=pose)
    ctx.asm.meshing.append((g1.name, g2.name))
    ctx.asm.touch(g1.name, g2.name)
    ctx.asm.touch(g2.name, fol.name)
    ctx.note(f"{pp.name}: the rod's bevel gear is held at its height by a bracket (not "
             "modelled) and turns the round rod by friction or a key (a D-flat rod in a "
             "D-bore gear would print as well)")
    return [g1, g2]


def _placement_matrix(pair) -> np.ndarray:
    from cadtoy.cad.gears import location_matrix

    return location_matrix(pair.placement)


def bevel_place(pair, side: int) -> tuple[np.ndarray, np.ndarray]:
    """(place, flip): the (4, 4) taking a bevel pair's template frame to the part's local frame
    (gear1 on the driving axis at x = side r2, gear2 on the vertical through the origin, the
    common apex at the origin), and the half-turn of gear1 about its axis that brings its
    bore's flat onto the axle's (+z) when side = +1."""
    apex = np.asarray(pair.gear1.apex, float)
    R = np.column_stack([[0.0, 1, 0], [0.0, 0, -side], [-side, 0.0, 0]])
    place = rigid(R) @ rigid(t=-apex)
    flip = np.eye(4) if side < 0 else rotations([0, 0, 1.0], [np.pi])[0]
    return place, flip


def _x_range(solid) -> tuple[float, float]:
    box = solid.shape.bounding_box()
    return box.min.X, box.max.X


# --- rockers -------------------------------------------------------------------------------

PIVOT = 3.0  # pivot pin diameter, mm
BOSS = 5.0  # pivot boss radius, mm


def _rocker(ctx, pp, cam) -> None:
    part = pp.part
    follower = part.follower
    theta = ctx.theta[pp.axis]
    off = ctx.offset(pp)
    pr = ctx.printer
    p = part.batch()
    psi = theta + part.phase
    ang = part._rocker_angle(p, psi[None])[0]
    if follower == "rocker_z":
        axis = np.array([0.0, 0, 1])
        P = np.array([part.pivot_x, part.pivot_y, 0.0])
        axial = float(part.oz)
        span = (-(part.face_halfwidth + ROD / 2), part.face_halfwidth + ROD / 2)
    else:
        axis = np.array([1.0, 0, 0])
        P = np.array([0.0, part.pivot_y, part.pivot_z])
        axial = float(part.ox)
        span = (-(CAM_T / 2 + 1.0), CAM_T / 2 + 1.0)

    def direction(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([c, s, 0.0]) if follower == "rocker_z" else np.array([0.0, c, s])

    d0 = direction(ang[0])
    n0 = np.cross(axis, d0)
    if n0 @ (-P) > 0:  # the lever's body lies on the side away from the cam (the axis)
        n0 = -n0
    push = part.PUSHROD
    ball = FAB.ball
    # how far along the lever the contact goes
    if push:
        lift = _lift(part, theta)
        top = part._push_top(p, psi[None])[0]
        contacts = np.column_stack([np.zeros_like(top), top, np.zeros_like(top)])
    else:
        outline = cam_outline(ctx, pp, cam, np.arange(ctx.n))
        contacts = []
        for j in range(ctx.n):
            if follower == "rocker_z":  # the cam's top in its plane x = 0
                contacts.append([0.0, outline[j][:, 0].max(), 0.0])
                continue
            nn = np.cross(axis, direction(ang[j]))
            nn = -nn if nn @ (-P) > 0 else nn
            q = np.column_stack([np.zeros(len(outline[j])), outline[j]])
            contacts.append(q[int(np.argmax((q - P) @ nn))])  # nearest the lever's face
        contacts = np.asarray(contacts)
    along = np.array([(c - P) @ direction(a) for c, a in zip(contacts, ang, strict=True)])
    reach = float(along.max() + ROD)
    thick = span[1] - span[0]
    mid = (span[0] + span[1]) / 2
    lever = kernel.bar(P + axis * mid + n0 * 3.0, P + axis * mid + n0 * 3.0 + d0 * reach,
                       ROD, thick, axis)
    boss = kernel.cylinder(P + axis * span[0], P + axis * span[1], BOSS)
    shape = lever + boss
    a_arm = ang[0] + part.arm_angle
    arm_end = P + axis * axial + part.arm * direction(a_arm)
    if axial < span[0] - 0.1 or axial > span[1] + 0.1:
        lo, hi = min(axial - 2.0, span[0]), max(axial + 2.0, span[1])
        shape = shape + kernel.cylinder(P + axis * lo, P + axis * hi, BOSS)
        span = (lo, hi)
    shape = shape + kernel.bar(P + axis * axial, arm_end, ROD, 4.0, axis, pad=ROD / 2)
    shape = shape - kernel.cylinder(P + axis * (span[0] - 1), P + axis * (span[1] + 1),
                                    (PIVOT + pr.clearance) / 2)
    local = rotations(axis, ang - ang[0], P)
    pose = ctx.world(pp, local)
    lev = ctx.add(f"{pp.name}-lever", shape, "lever", pp.name, rigid(t=off), pose=pose,
                  wall=min(ROD, BOSS - (PIVOT + pr.clearance) / 2))
    ctx.outputs[pp.name] = (lev.name, arm_end)
    # pivot pin and its post
    pin_lo, pin_hi = span[0] - 0.5, span[1] + 8.0
    pin = Axle(PIVOT, pin_hi - pin_lo, 0.3, pr)
    pin_place = rigid(t=off) @ frame(np.cross(axis, [0, 1.0, 0]) if follower == "rocker_x"
                                     else [1.0, 0, 0], axis, P + axis * pin_lo)
    pin_s = ctx.add(f"{pp.name}-pivot-pin", pin, "pin", pp.name, pin_place, template=pin)
    ctx.asm.touch(pin_s.name, lev.name)
    post_lo = P + axis * (span[1] + pr.clearance)
    post = ctx.post(f"{pp.name}-pivot-post", pp.name, off + post_lo, axis,
                    pin_hi - span[1] - pr.clearance, PIVOT)
    ctx.asm.touch(post.name, pin_s.name)
    ctx.asm.touch(cam.name, lev.name)
    if push:
        rod = _push_rod(ctx, pp, cam, lift, top, ball)
        ctx.asm.touch(rod.name, lev.name)
    tol = tolerance(ctx)
    mech = local  # the lever's motion in the part frame (without any carrier)

    def line(frames):
        base = transform(mech[frames], P)
        dirs = np.stack([direction(a) for a in ang[frames]])
        nn = np.cross(axis, dirs)
        nn = np.where((np.sum(nn * (-base), 1) > 0)[:, None], -nn, nn)
        return base, dirs, nn

    if push:
        def gap(frames):
            base, _, nn = line(frames)
            b = np.column_stack([np.zeros(len(frames)), top[frames], np.zeros(len(frames))])
            return np.sum((b - base) * nn, 1) * -1 - ball

        what = "distance from the lever's underside to the push rod's ball minus its radius, mm"
    else:
        def gap(frames):
            base, _, nn = line(frames)
            outline = cam_outline(ctx, pp, cam, frames)
            q = np.concatenate([np.zeros(outline.shape[:2] + (1,)), outline], -1)
            if follower == "rocker_z":  # the cam plane x = 0 seen in the lever's xy plane
                q = np.stack([np.zeros(outline.shape[:2]), outline[..., 0],
                              np.zeros(outline.shape[:2])], -1)
            s = np.einsum("fmi,fi->fm", q - base[:, None], nn)
            return -s.max(1)

        what = "gap between the lever's face and the cam, mm"
    ctx.asm.probes.append(Probe("cam_contact", f"{pp.name}: lever on "
                                f"{'push rod' if push else 'cam'}", gap, tol, what))


def _push_rod(ctx, pp, cam, lift, top, ball):
    """A round-nosed push rod riding the pitch curve, with a rounded tip of the kinematics'
    ball radius under the lever: a cylinder along the lever's pivot axis (the same contact in
    the lever's plane as a ball, and it prints watertight)."""
    from build123d import Cylinder, Pos, Rot

    part = pp.part
    pr = ctx.printer
    radius = float(part.roller)
    length = float(top[0] - lift[0]) + radius
    nose = RoundNose(radius, max(length, 4 * radius + 2), pr, width=min(2 * radius, 1.6 * ball))
    turn = Rot(90, 0, 0) if part.follower == "rocker_z" else Rot(0, 90, 0)
    shape = (nose + Pos(0, 0, length) * turn * Cylinder(ball, 2 * ball)).clean()
    place = rigid(t=ctx.offset(pp)) @ rigid(UP, (0.0, lift[0] - radius, 0.0))
    local = translations(np.column_stack([np.zeros_like(lift), lift - lift[0],
                                          np.zeros_like(lift)]))
    rod = ctx.add(f"{pp.name}-push-rod", shape, "follower", pp.name, place,
                  pose=ctx.world(pp, local), wall=nose.wall)
    ctx.asm.touch(cam.name, rod.name)
    ctx.note(f"{pp.name}: the push rod needs a guide (a sleeve on a bracket, not modelled)")
    tol = tolerance(ctx)
    centre_t = np.array([0.0, 0.0, radius])

    def gap(frames):
        outline = cam_outline(ctx, pp, cam, frames)
        c = transform(place, centre_t)[1:] - ctx.offset(pp)[1:] + np.column_stack(
            [lift[frames] - lift[0], np.zeros(len(frames))])
        d = _segment_distance(c, outline)
        return np.where(_inside(c, outline), -d - radius, d - radius)

    ctx.asm.probes.append(Probe("cam_contact", f"{pp.name}: push rod on cam", gap, tol,
                                "distance from the push rod's nose to the cam minus its radius"
                                ", mm"))
    return rod
