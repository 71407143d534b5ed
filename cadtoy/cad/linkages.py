"""Crank-slider and quick-return in CAD.

The crank is a crankshaft: the ``CrankDisc`` (web 1) at the part's x, the rod or slotted
lever in the next plane (+x), and a second web keyed on the axle beyond it; the axle is
interrupted between the webs, so the rod or lever can sweep across the axis. Sliders run in a
``SliderGuide`` beyond the second web with their pin reaching back into the rod's eye or the
lever's slot; guides and pivots stand on posts.

Along the part's local x: web 1 at 0, rod / lever at ``X_ROD``, web 2 at ``X_WEB2``.
"""

from __future__ import annotations

import numpy as np
from build123d import Cylinder, Pos
from scipy.spatial import ConvexHull

from cadtoy.cad import kernel
from cadtoy.cad.cams import FLAT, tolerance
from cadtoy.cad.model import AXLE, Probe, frame, rigid, rotations, transform, translations
from cadtoy.mechanisms.base import LINK
from part_templates import ConnectingRod, CrankDisc, SliderBlock, SliderGuide, SlottedLever
from part_templates._geometry import bar as flat_bar
from part_templates._geometry import mount_on_axle, prism, slot
from part_templates.axles import Axle

# the sizes the mechanisms' collision proxies assume (cadtoy.mechanisms.base.LINK)
WEB_T = LINK.web  # crank web thickness, mm
ROD_T = LINK.rod  # rod / lever thickness, mm
PIN = LINK.pin  # crank and slider pin diameter, mm
PIVOT = LINK.pivot  # lever pivot pin diameter, mm
BLOCK = LINK.block  # slider block length, width, height, mm
GUIDE_WALL = LINK.guide_wall


def _layout(printer):
    c = printer.clearance
    x_rod = WEB_T / 2 + c + ROD_T / 2
    x_web2 = x_rod + ROD_T / 2 + c + WEB_T / 2
    return x_rod, x_web2


def _yz_frame(direction, origin_x, origin_yz) -> np.ndarray:
    """A template frame with Z along local +x and X along the yz ``direction`` (2,)."""
    d = np.array([0.0, direction[0], direction[1]])
    return frame(d, (1.0, 0, 0), (origin_x, origin_yz[0], origin_yz[1]))


def crankshaft(ctx, pp, r: float, phase: float):
    """Web 1 (a ``CrankDisc`` with the crank pin reaching through web 2) and web 2, keyed on
    the axle, which is cut between them. Returns (web1, web2, x_rod, x_web2)."""
    pr = ctx.printer
    off = ctx.offset(pp)
    ad = ctx.axle_d[pp.axis]
    x_rod, x_web2 = _layout(pr)
    web1_t = CrankDisc(radius=r, pin_diameter=PIN, pin_length=x_web2, thickness=WEB_T,
                       axle_diameter=ad, axle_flat=FLAT, phase=float(np.degrees(phase)),
                       printer=pr)
    spin = ctx.spin(pp.axis)
    web1 = ctx.add(f"{pp.name}-crank", web1_t, "crank", pp.name, rigid(AXLE, off),
                   template=web1_t, pose=spin)
    # web 2: a tapered arm (hull of a hub circle and a circle round the pin), so that it stays
    # clear of a slider pin or lever pivot beyond it
    px, py, _ = web1_t.pin_center
    hub = (ad + pr.hole_clearance) / 2 + pr.min_wall
    tip = (PIN + pr.hole_clearance) / 2 + pr.min_wall
    ring = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    pts = np.concatenate([hub * np.column_stack([np.cos(ring), np.sin(ring)]),
                          [px, py] + tip * np.column_stack([np.cos(ring), np.sin(ring)])])
    body = prism(pts[ConvexHull(pts).vertices], WEB_T) - Pos(px, py, 0) * Cylinder(
        (PIN + pr.hole_clearance / 2) / 2, WEB_T + 2)
    web2_t = mount_on_axle(body, WEB_T, ad, FLAT, 0.0, pr)
    wall = min(pr.min_wall, r - PIN / 2 - (ad + pr.hole_clearance) / 2)
    web2_t.reach = r + tip  # farthest point from the axle, mm
    web2 = ctx.add(f"{pp.name}-crank-web", web2_t, "crank", pp.name,
                   rigid(AXLE, off + [x_web2, 0, 0]), template=web2_t, pose=spin, wall=wall)
    ctx.asm.touch(web1.name, web2.name)  # the crank pin is glued into web 2
    ctx.key(pp.axis, web1.name, off[0] - WEB_T / 2, off[0] + WEB_T / 2)
    ctx.key(pp.axis, web2.name, off[0] + x_web2 - WEB_T / 2, off[0] + x_web2 + WEB_T / 2)
    ctx.gap(pp.axis, off[0] + WEB_T / 2, off[0] + x_web2 - WEB_T / 2)
    return web1, web2, x_rod, x_web2


def _frame_poses(P: np.ndarray, D: np.ndarray, x: float) -> np.ndarray:
    """(N, 4, 4) local motions of a link whose origin runs through P (N, 2) with its X along
    D (N, 2) (yz), relative to frame 0."""
    F = np.stack([_yz_frame(d, x, p) for p, d in zip(P, D, strict=True)])
    return F @ np.linalg.inv(F[0])


def _slider(ctx, pp, name: str, S: np.ndarray, u: np.ndarray, centre: np.ndarray,
            stroke: float, x_lo: float, pin_tip: float, avoid: float):
    """A slider block at S (N, 2) moving along the unit yz direction u (2,) in a guide sleeve
    centred at ``centre`` (2,) of ``stroke``; the block's pin points to -x and ends at
    ``pin_tip``; the sleeve lies beyond local x = ``x_lo``, and beyond the second web when it
    comes within ``avoid`` mm of the axis. Returns (block solid, guide solid, block place)."""
    pr = ctx.printer
    off = ctx.offset(pp)
    half_h = (BLOCK[2] + pr.hole_clearance) / 2 + GUIDE_WALL
    half_w = (BLOCK[1] + pr.hole_clearance) / 2 + GUIDE_WALL
    n = np.array([-u[1], u[0]])
    du = max(abs(centre @ u) - (stroke + BLOCK[0]) / 2, 0.0)
    dn = max(abs(centre @ n) - half_w, 0.0)
    x_b = x_lo + pr.clearance + half_h
    if np.hypot(du, dn) < avoid + pr.clearance:
        x_b = max(x_b, _layout(pr)[1] + WEB_T / 2 + pr.clearance + half_h)
    pin_length = x_b - BLOCK[2] / 2 - pin_tip
    block_t = SliderBlock(*BLOCK, pin_diameter=PIN, pin_length=pin_length, printer=pr)
    guide_t = SliderGuide(block_t, stroke=max(stroke, 1.0), wall=GUIDE_WALL, printer=pr)
    d3 = np.array([0.0, u[0], u[1]])

    def place_at(yz):
        return rigid(t=off) @ frame(d3, (-1.0, 0, 0), (x_b, yz[0], yz[1]))

    local = translations(np.column_stack([np.zeros(len(S)), S - S[0]]))
    block = ctx.add(name, block_t, "slider", pp.name, place_at(S[0]), template=block_t,
                    pose=ctx.world(pp, local))
    guide = ctx.add(f"{pp.name}-guide", guide_t, "guide", pp.name, place_at(centre),
                    template=guide_t)
    ctx.asm.touch(block.name, guide.name)
    # the guide's post: a plate behind the sleeve down to the floor (or the top plate)
    g = guide.shape.bounding_box()
    back = off[0] + x_b + half_h
    y0 = ctx.floor_y if g.min.Y < ctx.plate_y[0] else ctx.plate_y[1]
    post = ctx.add(f"{pp.name}-guide-post",
                   kernel.block((back, min(y0, g.min.Y), g.min.Z),
                                (back + LINK.back, max(g.max.Y, y0 + 2.0), g.max.Z)),
                   "support", pp.name, np.eye(4), wall=3.0)
    ctx.posts.append(post.name)
    ctx.asm.touch(post.name, guide.name)
    tol = tolerance(ctx)
    travel = guide_t.slot_length - guide_t.slot_width  # pin-centre travel the slot allows

    def in_guide(frames):
        c = transform(np.linalg.inv(place_at(centre)), block.world(block_t.pin_top, frames))
        return np.maximum(np.abs(c[:, 0]) - travel / 2, 0.0) + np.abs(c[:, 1])

    ctx.asm.probes.append(Probe("pin_in_slot", f"{pp.name}: slider pin in its guide's slot",
                                in_guide, tol, "how far the slider's pin leaves its guide's "
                                "slot, mm"))
    return block, guide, place_at(S[0]), x_b


def build_crank_slider(ctx, pp) -> None:
    part = pp.part
    pr = ctx.printer
    off = ctx.offset(pp)
    theta = ctx.theta[pp.axis]
    pin, slider, u = (a[0] for a in part._linkage(part.batch(), theta))
    u = u[0]
    follower = part.follower
    handle = part.handle(theta)
    tol = tolerance(ctx)
    if follower == "pin":
        ox = float(part.ox)
        length = max(ox - WEB_T / 2, 6.0)
        crank_t = CrankDisc(radius=part.r, pin_diameter=PIN, pin_length=length,
                            thickness=WEB_T, axle_diameter=ctx.axle_d[pp.axis], axle_flat=FLAT,
                            phase=float(np.degrees(part.phase)), printer=pr)
        crank = ctx.add(f"{pp.name}-crank", crank_t, "crank", pp.name, rigid(AXLE, off),
                        template=crank_t, pose=ctx.spin(pp.axis))
        ctx.key(pp.axis, crank.name, off[0] - WEB_T / 2, off[0] + WEB_T / 2)
        ctx.outputs[pp.name] = (crank.name, transform(np.linalg.inv(crank.place),
                                                      handle[0] + off))
        return
    web1, web2, x_rod, x_web2 = crankshaft(ctx, pp, part.r, part.phase)
    coupler = (part.lam, part.mu) if follower == "coupler" else None
    try:
        rod_t = ConnectingRod(length=part.l, pin_diameter=PIN, width=LINK.rod_width,
                              thickness=ROD_T, coupler=coupler, coupler_hole=3.0, printer=pr)
    except ValueError as exc:
        ctx.note(f"{pp.name}: {exc}; the coupler peg is fused onto the plain rod instead")
        rod_t = ConnectingRod(length=part.l, pin_diameter=PIN, width=LINK.rod_width,
                              thickness=ROD_T, printer=pr)
    D = (slider - pin) / part.l
    rod_place = rigid(t=off) @ _yz_frame(D[0], x_rod, pin[0])
    rod_local = _frame_poses(pin, D, x_rod)
    shape = rod_t
    if rod_t.coupler_point is not None and not 0.0 <= part.lam <= 1.0:
        # the coupler point lies beyond an eye: the rod is carried on to the coupler arm's
        # foot (the template's arm stands on the rod's line at lam l), eyes and hole re-cut
        x_c = float(rod_t.coupler_point[0])
        x_eye = 0.0 if x_c < 0 else float(part.l)
        eye = rod_t.eye_diameters[0 if x_c < 0 else 1]
        ext = Pos(min(x_c, x_eye), 0, 0) * flat_bar(abs(x_c - x_eye), LINK.rod_width, ROD_T)
        shape = shape + ext - [Pos(x_eye, 0, 0) * Cylinder(eye / 2, ROD_T + 2),
                               Pos(x_c, rod_t.coupler_point[1], 0) * Cylinder(
                                   (3.0 + pr.clearance) / 2, ROD_T + 2)]
        ctx.note(f"{pp.name}: the coupler point lies beyond the rod's "
                 f"{'crank' if x_c < 0 else 'slider'} eye; the rod is carried on to it")
    handle_world = handle[0] + off
    h_t = transform(np.linalg.inv(rod_place), handle_world)
    if follower == "coupler" and abs(h_t[2]) > 1:
        # a peg from the rod's coupler point to the handle's x, standing in the coupler hole
        # (filled, so that the peg is one with the rod)
        if rod_t.coupler_point is not None:
            shape = shape + kernel.cylinder((h_t[0], h_t[1], -ROD_T / 2 - 0.01),
                                            (h_t[0], h_t[1], ROD_T / 2 + 0.01),
                                            (3.0 + pr.clearance) / 2 + 0.05)
        shape = ctx.peg(pp, f"{pp.name}-rod", shape, (h_t[0], h_t[1], 0.0), h_t, 1.5,
                        ROD_T / 2)
    rod = ctx.add(f"{pp.name}-rod", shape, "rod", pp.name, rod_place, template=rod_t,
                  pose=ctx.world(pp, rod_local), wall=rod_t.wall)
    ctx.asm.touch(rod.name, web1.name)
    # the slider, its guide and post
    lo, hi = part.stroke
    n = np.array([-u[1], u[0]])
    centre = part.e * n + (lo + hi) / 2 * u
    block, guide, block_place, x_b = _slider(
        ctx, pp, f"{pp.name}-slider", slider, u, centre, hi - lo, x_rod + ROD_T / 2,
        x_rod - ROD_T / 2 + 0.5, web2.template.reach)
    ctx.asm.touch(block.name, rod.name)
    if follower == "slider":  # a link out of the sleeve's end to the handle
        end_t = transform(np.linalg.inv(block_place), handle_world)
        link = kernel.bar((0.0, 0.0, 0.0), (end_t[0], 0.0, 0.0), 6.0, 6.0, (0, 0, 1), pad=3.0)
        if abs(end_t[2]) > 1:
            link = link + kernel.cylinder((end_t[0], 0.0, 0.0), end_t, 3.0)
        ctx.asm.solids.remove(block)
        block = ctx.add(block.name, block.template + link, "slider", pp.name, block_place,
                        template=block.template, pose=block.pose)
        ctx.outputs[pp.name] = (block.name, end_t)
        if abs(part.ext) < (hi - lo) / 2 + BLOCK[0] + 2:
            ctx.note(f"{pp.name}: the handle is {part.ext:.1f} mm from the slider, inside the "
                     "guide's reach: the link may run into the guide's end")
    else:
        ctx.outputs[pp.name] = (rod.name, transform(np.linalg.inv(rod_place), handle_world))
    # probes: the rod's eyes sit on the crank pin and on the slider pin
    pin_mid = np.array([web1.template.pin_center[0], web1.template.pin_center[1], x_rod])

    def crank_eye(frames):
        eye = rod.world((0.0, 0.0, 0.0), frames)
        return np.linalg.norm(eye - web1.world(pin_mid, frames), axis=1)

    def slider_eye(frames):
        eye = rod.world((part.l, 0.0, 0.0), frames)
        tip = block.world(block.template.pin_top, frames)
        d = eye - tip
        return np.linalg.norm(d[:, 1:], axis=1)

    ctx.asm.probes.append(Probe("pin_in_hole", f"{pp.name}: rod eye on the crank pin",
                                crank_eye, tol, "distance between the eye and pin centres, mm"))
    ctx.asm.probes.append(Probe("pin_in_hole", f"{pp.name}: rod eye on the slider pin",
                                slider_eye, tol, "distance between the eye and pin axes, mm"))


def build_quick_return(ctx, pp) -> None:
    part = pp.part
    pr = ctx.printer
    off = ctx.offset(pp)
    theta = ctx.theta[pp.axis]
    psi, P, a, v = part._lever(part.batch(), theta)
    psi, P, a, v = psi[0], P[0, 0], a[0, 0], v[0, 0]
    follower = part.follower
    handle_world = part.handle(theta)[0] + off
    tol = tolerance(ctx)
    web1, web2, x_rod, x_web2 = crankshaft(ctx, pp, part.r, part.phase)
    alpha = np.arctan2(a[1], a[0]) + psi
    d, r = float(part.d), float(part.r)
    guide = float(part.guide) if follower == "slider_z" else None
    slot_w = PIN + pr.clearance
    swing = np.arcsin(r / d)
    try:
        if guide is not None and guide <= d:
            raise ValueError("the slider lies between the pivot and the crank")
        reach = d + r + slot_w / 2 if guide is None else guide / np.cos(swing) + slot_w / 2
        lever_t = SlottedLever(pivot_distance=d, crank_radius=r, pin_diameter=PIN,
                               pivot_diameter=PIVOT, length=reach + pr.min_wall + 2.0,
                               width=LINK.lever_width, thickness=ROD_T, slider_distance=guide,
                               tip_hole=0.0, printer=pr)
        wall = lever_t.wall
    except ValueError as exc:
        ctx.note(f"{pp.name}: SlottedLever cannot place this slider slot ({exc}); the lever "
                 "is built with the same slots by hand")
        lever_t, wall = _lever_by_hand(d, r, guide, swing, pr), 2.0
    lever_place = rigid(t=off) @ _yz_frame((np.cos(alpha[0]), np.sin(alpha[0])), x_rod, P)
    lever_local = rotations([1.0, 0, 0], psi - psi[0], (x_rod, P[0], P[1]))
    shape = lever_t
    if follower == "lever_tip":  # an arm on the lever to the handle, then a peg to its x
        end_t = transform(np.linalg.inv(lever_place), handle_world)
        shape = shape + kernel.bar((0.0, 0.0, 0.0), (end_t[0], end_t[1], 0.0), 8.0, ROD_T,
                                   (0, 0, 1), pad=4.0)  # QuickReturn.proxies "arm"
        if abs(end_t[2]) > 1:
            shape = ctx.peg(pp, f"{pp.name}-lever", shape, (end_t[0], end_t[1], 0.0), end_t,
                            3.0, ROD_T / 2)
    lever = ctx.add(f"{pp.name}-lever", shape, "lever", pp.name, lever_place,
                    template=lever_t, pose=ctx.world(pp, lever_local), wall=wall)
    ctx.asm.touch(lever.name, web1.name)
    # the pivot pin through the lever, out past web 2 into a post (beyond the slider's
    # sleeve and its plate when the post, standing under the pivot, would cross the slider:
    # the part's proxies assume the same, QuickReturn.post_beyond_guide)
    post_x = x_web2 + WEB_T / 2 + pr.clearance
    if follower == "slider_z":
        S = P + guide * a + (guide * np.tan(psi))[:, None] * v
        stroke = 2 * abs(guide) * np.tan(swing)
        block, _, block_place, x_b = _slider(
            ctx, pp, f"{pp.name}-slider", S, v, P + guide * a, stroke, x_web2 + WEB_T / 2,
            x_rod - ROD_T / 2 + 0.5, web2.template.reach)
        ctx.asm.touch(block.name, lever.name)
        if part.post_beyond_guide():
            post_x = x_b + (BLOCK[2] + pr.hole_clearance) / 2 + GUIDE_WALL + LINK.back + \
                pr.clearance
    pin_lo = x_rod - ROD_T / 2 - 1.0
    pin_hi = post_x + LINK.post_pin
    pin_t = Axle(PIVOT, pin_hi - pin_lo, 0.4, pr)
    pin_s = ctx.add(f"{pp.name}-pivot-pin", pin_t, "pin", pp.name,
                    rigid(t=off) @ frame((0, 0, 1.0), (1.0, 0, 0), (pin_lo, P[0], P[1])),
                    template=pin_t)
    ctx.asm.touch(pin_s.name, lever.name)
    post = ctx.post(f"{pp.name}-pivot-post", pp.name, off + [post_x, P[0], P[1]], (1.0, 0, 0),
                    LINK.post_pin, PIVOT)
    ctx.asm.touch(post.name, pin_s.name)
    if follower == "slider_z":
        # a link out of the sleeve's end (along v), across to the handle, then a peg
        end_t = transform(np.linalg.inv(block_place), handle_world)
        out = (stroke + BLOCK[0]) / 2 + BLOCK[0] / 2 + 4.0
        side = 1.0 if end_t[0] >= 0 else -1.0
        corner = (side * out, 0.0, 0.0)
        link = kernel.bar((0.0, 0.0, 0.0), corner, 6.0, 6.0, (0, 0, 1), pad=3.0)
        link = link + kernel.bar(corner, (corner[0], end_t[1], 0.0), 6.0, 6.0, (0, 0, 1),
                                 pad=3.0)
        link = link + kernel.bar((corner[0], end_t[1], 0.0), (end_t[0], end_t[1], 0.0), 6.0,
                                 6.0, (0, 0, 1), pad=3.0)
        if abs(end_t[2]) > 1:
            link = link + kernel.cylinder((end_t[0], end_t[1], 0.0), end_t, 3.0)
        ctx.asm.solids.remove(block)
        block = ctx.add(block.name, block.template + link, "slider", pp.name, block_place,
                        template=block.template, pose=block.pose)
        ctx.outputs[pp.name] = (block.name, end_t)

        slider_slot = getattr(lever_t, "slider_slot", None) or _slots(d, r, guide, swing)[1]

        def slider_pin(frames):
            tip = block.world(block.template.pin_top, frames)
            return _slot_excess(lever, tip, slider_slot, frames)

        ctx.asm.probes.append(Probe("pin_in_slot", f"{pp.name}: slider pin in the lever's "
                                    "slot", slider_pin, tol, "how far the pin leaves the "
                                    "slot's centre line or its ends, mm"))
    else:
        ctx.outputs[pp.name] = (lever.name, transform(np.linalg.inv(lever_place),
                                                      handle_world))
    pin_mid = np.array([web1.template.pin_center[0], web1.template.pin_center[1], x_rod])
    crank_slot = lever_t.crank_slot if hasattr(lever_t, "crank_slot") else (d - r, d + r)

    def crank_pin(frames):
        return _slot_excess(lever, web1.world(pin_mid, frames), crank_slot, frames)

    ctx.asm.probes.append(Probe("pin_in_slot", f"{pp.name}: crank pin in the lever's slot",
                                crank_pin, tol, "how far the pin leaves the slot's centre "
                                "line or its ends, mm"))


def _slot_excess(lever, point, span, frames) -> np.ndarray:
    """How far world points (F, 3) lie off a lever slot along template X over ``span``."""
    out = []
    for j, f in enumerate(frames):
        M = lever.at([f])[0] @ lever.place
        q = transform(np.linalg.inv(M), point[j])
        lo, hi = min(span), max(span)
        out.append(abs(q[1]) + max(lo - q[0], q[0] - hi, 0.0))
    return np.asarray(out)


def _slots(d, r, guide, swing):
    crank = (d - r, d + r)
    if guide is None:
        return crank, None
    ends = (guide, guide / np.cos(swing))
    return crank, (min(ends), max(ends))


def _lever_by_hand(d, r, guide, swing, printer):
    """A slotted lever like ``SlottedLever`` for any slider distance (also between the pivot
    and the crank, or behind the pivot): a bar from the pivot with the pivot hole, the crank
    slot over [d - r, d + r] and the slider slot over [H, H / cos(swing)]."""
    crank, slider = _slots(d, r, guide, swing)
    c = printer.clearance
    slot_w = PIN + c
    # the bar's round ends (radius width / 2) round the end holes' centres leave
    # width / 2 - slot_w / 2 of wall beyond each (QuickReturn.lever_span)
    lo = min(0.0, slider[0] if slider else 0.0)
    hi = max(crank[1], slider[1] if slider else 0.0)
    body = Pos(lo, 0, 0) * flat_bar(hi - lo, LINK.lever_width, ROD_T)
    cuts = [Cylinder((PIVOT + c) / 2, ROD_T + 2),
            slot(crank[1] - crank[0] + c, slot_w, ROD_T + 2, at=((crank[0] + crank[1]) / 2, 0))]
    if slider:
        cuts.append(slot(slider[1] - slider[0] + c, slot_w, ROD_T + 2,
                         at=((slider[0] + slider[1]) / 2, 0)))
    part = body - cuts
    part.crank_slot, part.slider_slot = crank, slider
    return part
