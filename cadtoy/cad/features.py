"""Feature components as solids (primitives rebuilt exactly, meshes sewn from their triangles),
slotted connectors with their pins, channels for follower rods through static features, and
the probes that compare every part's CAD handle with the simulated feature motion."""

from __future__ import annotations

import numpy as np

from cadtoy.cad import kernel
from cadtoy.cad.cams import tolerance
from cadtoy.cad.context import CONNECTOR
from cadtoy.cad.model import FEATURE_COLOURS, Probe, frame, from_motion, transform
from cadtoy.mechanisms.proxies import DIRECTIONS_26
from part_templates import SlottedConnector
from part_templates.axles import Axle

MAX_TRIANGLES = 20000  # larger feature meshes are replaced by their convex hull in the STEP


def _moves(motion) -> bool:
    return bool(np.abs(motion.R - np.eye(3)).max() > 1e-9 or np.abs(motion.t).max() > 1e-9)


def shape_solid(shape, note=None):
    """A build123d solid of a component's frame-0 ``Shape`` (world, mm)."""
    from build123d import Box

    p = shape.params
    if shape.kind == "box":
        return kernel.located(Box(*map(float, p["size"])), _at(p["center"]))
    if shape.kind == "sphere":
        return kernel.located(closed_sphere(float(p["radius"])), _at(p["center"]))
    if shape.kind == "cylinder":
        c, a, h = (np.asarray(p["center"], float), np.asarray(p["axis"], float),
                   float(p["height"]))
        a = a / np.linalg.norm(a)
        return kernel.cylinder(c - a * h / 2, c + a * h / 2, float(p["radius"]))
    vertices, faces = shape.vertices, shape.faces
    if len(faces) > MAX_TRIANGLES:
        import trimesh

        hull = trimesh.Trimesh(vertices, faces).convex_hull
        vertices, faces = hull.vertices, hull.faces
        if note:
            note(f"a feature mesh has more than {MAX_TRIANGLES} triangles: its convex hull "
                 "stands in for it")
    return mesh_solid(vertices, faces)


def closed_sphere(radius: float):
    """A sphere that tessellates into a closed mesh with true wall measures: a solid sewn from
    a 1280-triangle icosphere (vertices on the sphere, faces within 0.4% of the radius of it).
    OCCT's one-face sphere leaves a sliver open along its seam from pole to pole in the STL
    (not watertight), and one fused from two hemispheres is watertight but its pole fans
    mislead the inward-ray wall measure (0.5 mm walls on a 16 mm ball)."""
    import trimesh

    ico = trimesh.creation.icosphere(subdivisions=3, radius=radius)
    return mesh_solid(np.asarray(ico.vertices, float), np.asarray(ico.faces, int))


def _at(centre):
    from cadtoy.cad.model import rigid

    return rigid(t=np.asarray(centre, float))


def mesh_solid(vertices: np.ndarray, faces: np.ndarray):
    """A solid sewn from a closed triangle mesh (one planar face per triangle)."""
    from build123d import Solid
    from OCP.BRepBuilderAPI import (
        BRepBuilderAPI_MakeFace,
        BRepBuilderAPI_MakePolygon,
        BRepBuilderAPI_MakeSolid,
        BRepBuilderAPI_Sewing,
    )
    from OCP.gp import gp_Pnt
    from OCP.TopAbs import TopAbs_SHELL
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    sew = BRepBuilderAPI_Sewing(1e-6)
    pts = [gp_Pnt(*map(float, v)) for v in vertices]

    for a, b, c in faces:
        if len({int(a), int(b), int(c)}) < 3:
            continue
        poly = BRepBuilderAPI_MakePolygon(pts[a], pts[b], pts[c], True)
        if not poly.IsDone():
            continue
        face = BRepBuilderAPI_MakeFace(poly.Wire(), True)
        if face.IsDone():
            sew.Add(face.Face())
    sew.Perform()
    maker = BRepBuilderAPI_MakeSolid()
    explorer = TopExp_Explorer(sew.SewedShape(), TopAbs_SHELL)
    while explorer.More():
        maker.Add(TopoDS.Shell_s(explorer.Current()))
        explorer.Next()
    solid = Solid(maker.Solid())
    if solid.volume < 0:
        solid = Solid(solid.wrapped.Reversed())
    return solid.clean()  # merge coplanar triangles into faces


def build_features(ctx) -> dict:
    """Every component as a solid (its name, or feature-<name> if a mechanism solid has that
    name); returns component -> solid name."""
    names = {s.name for s in ctx.asm.solids}
    out = {}
    for i, comp in enumerate(ctx.toy.components):
        name = comp.name if comp.name not in names else f"feature-{comp.name}"
        m = ctx.sim.motions[comp.name]
        pose = from_motion(m.R, m.t) if _moves(m) else None
        ctx.add(name, shape_solid(comp.shape, ctx.note), "feature", comp.name, np.eye(4),
                pose=pose, colour=FEATURE_COLOURS[i % len(FEATURE_COLOURS)])
        out[comp.name] = name
    _drill(ctx, out)
    for comp in ctx.toy.components:
        if comp.parent == "base":
            ctx.asm.touch(out[comp.name], "top-plate")
        else:
            ctx.asm.touch(out[comp.name], out[comp.parent])
    return out


def _drill(ctx, features: dict) -> None:
    """Bore the features for the shafts passing through them (``ctx.bores``: world (p0, p1,
    radius) cylinders along a shaft's axis; a feature turning about that axis, as a hand on
    its shaft, keeps the hole where it is)."""
    for fname in features.values():
        f = ctx.asm.solid(fname)
        box = f.shape.bounding_box()
        lo = np.array([box.min.X, box.min.Y, box.min.Z])
        hi = np.array([box.max.X, box.max.Y, box.max.Z])
        cuts = []
        for p0, p1, r, what in ctx.bores:
            p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
            u = (p1 - p0) / np.linalg.norm(p1 - p0)
            pad = r * np.sqrt(np.clip(1 - u * u, 0.0, 1.0))  # none along the bore's axis
            a, b = np.minimum(p0, p1) - pad, np.maximum(p0, p1) + pad
            if np.all(a < hi) and np.all(b > lo):
                cuts.append(kernel.cylinder(p0, p1, r))
                ctx.note(f"{fname}: bored for {what}")
        if cuts:
            drilled = f.shape - cuts
            if drilled.is_valid and drilled.volume > 0:
                f.shape = drilled


def connect(ctx, features: dict) -> None:
    """Connectors, touching pairs and handle probes between each part and its component."""
    tol = tolerance(ctx)
    for pp in ctx.design.parts:
        if pp.drives is None or pp.name not in ctx.outputs:
            continue
        comp = pp.drives
        solid_name, handle_t = ctx.outputs[pp.name]
        out = ctx.asm.solid(solid_name)
        ctx.asm.touch(solid_name, features[comp])
        if comp in ctx.decomposed:
            ctx.asm.touch(solid_name, features[ctx.toy.component(comp).parent])
        for s in ctx.asm.solids:  # every moving piece of the part may touch its component
            if s.owner == pp.name and s.pose is not None and s.name != solid_name:
                if out.pose is not None and np.allclose(s.pose, out.pose):
                    ctx.asm.touch(s.name, features[comp])
        handle = next(h for h in ctx.toy.handles if h.component == comp)
        if handle.connection == "slotted":
            _slotted(ctx, pp, out, handle_t, features)
            continue
        motion = ctx.sim.motions[comp]
        attach = np.asarray(ctx.sim.inputs[comp].points[0], float)
        target = motion.apply(attach[None])[:, 0]

        def agree(frames, out=out, handle_t=handle_t, target=target):
            return np.linalg.norm(out.world(handle_t, frames) - target[frames], axis=1)

        ctx.asm.probes.append(Probe("handle", f"{pp.name}: handle on {comp}", agree, tol,
                                    "distance between the part's CAD handle and the "
                                    "simulated attachment point on the component, mm"))
        peg = ctx.pegs.get(pp.name)
        if peg is not None and peg.solid == solid_name:
            _peg_bearing(ctx, pp, out, peg, features[comp])
        if handle.connection == "rigid":
            R_sim = motion.R

            def turn(frames, out=out, R_sim=R_sim):
                R = out.at(frames)[:, :3, :3]
                rel = np.einsum("fji,fjk->fik", R_sim[frames], R)
                c = (np.trace(rel, axis1=1, axis2=2) - 1) / 2
                return np.degrees(np.arccos(np.clip(c, -1, 1)))

            ctx.asm.probes.append(Probe("handle", f"{pp.name}: {comp} turns with the part",
                                        turn, 0.5, "angle between the part's output and the "
                                        "component's simulated rotation, degrees"))


BEARING = 6.0  # length of a peg's bearing block along the peg, mm
BEARING_REACH = 6.0  # how far from the bore the block reaches over the component's face, mm


def _peg_bearing(ctx, pp, out, peg, fname) -> None:
    """A translational handle's peg (``ctx.pegs``) turning in a bearing block glued to the
    component's face nearest the part: the component only translates and the part's output
    turns about the peg, so the peg ends a clearance short of the component, in a bore
    (peg + ``clearance``) through a block (the hull of a ``min_wall`` ring round the bore and
    the component's face within ``BEARING_REACH`` of it, ``BEARING`` long), printed apart and
    glued on. Carving the component for a peg along its edge leaves slivers; a ring of
    ``min_wall`` round a peg on a thin component does not fit inside it. Where no block fits
    (the component reaches the part, or its face does not come near the peg) the peg runs to
    the handle as before, and the component is carved for it."""
    import trimesh
    from build123d import Cylinder
    from scipy.spatial import ConvexHull

    from cadtoy.cad.context import _surface_points
    from part_templates._geometry import prism

    pr = ctx.printer
    p0 = transform(out.place, peg.start)
    p1 = transform(out.place, peg.end)
    u = (p1 - p0) / np.linalg.norm(p1 - p0)
    bore = peg.radius + pr.clearance / 2
    ring = bore + pr.min_wall + 0.2  # margin over the tessellated wall measure
    comp = ctx.toy.component(pp.drives)
    V, F = np.asarray(comp.shape.vertices, float), np.asarray(comp.shape.faces, int)
    q = _surface_points(V, F) - p0
    t = q @ u
    lateral = np.linalg.norm(q - t[:, None] * u, axis=1)
    near = lateral < ring + BEARING_REACH + 2.0
    whole = kernel.cylinder(p0, p1, peg.radius)  # the peg as before, to the handle
    if not near.any():
        ctx.note(f"{pp.name}: {comp.name} does not come near its peg; the peg runs to the "
                 "handle")
        out.shape = out.shape + whole
        return
    face = float(t[near].min())
    length = min(BEARING, face - peg.inset - 2 * pr.clearance)
    if length < 2.0:
        ctx.note(f"{pp.name}: no room for a bearing block between the part and {comp.name}; "
                 "the peg runs to the handle (the component is carved for it)")
        out.shape = out.shape + whole
        return
    e1 = np.cross(u, [1.0, 0, 0]) if abs(u[0]) < 0.9 else np.cross(u, [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    # the component's section just inside its face, near the peg's axis
    mesh = trimesh.Trimesh(V, F, process=False)
    seg = trimesh.intersections.mesh_plane(mesh, u, p0 + u * (face + 0.3))
    pts = []
    for a, b in seg.reshape(-1, 2, 3):
        k = max(2, int(np.ceil(np.linalg.norm(b - a) / 0.25)) + 1)
        pts.append(a + np.linspace(0, 1, k)[:, None] * (b - a))
    pts = np.concatenate(pts) - p0 if pts else np.zeros((0, 3))
    pts = pts[np.linalg.norm(pts - (pts @ u)[:, None] * u, axis=1) <= ring + BEARING_REACH]
    if len(pts) < 3:
        ctx.note(f"{pp.name}: {comp.name}'s face does not come near its peg for a bearing "
                 "block; the peg runs to the handle (the component is carved for it)")
        out.shape = out.shape + whole
        return
    ang = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    section = np.concatenate([np.column_stack([pts @ e1, pts @ e2]),
                              ring * np.column_stack([np.cos(ang), np.sin(ang)])])
    section = section[ConvexHull(section).vertices]
    body = prism(section, length) - Cylinder(bore, length + 2)
    centre = p0 + u * (face - length / 2)
    place = frame(e1, u, centre)
    m = ctx.sim.motions[comp.name]
    block = ctx.add(f"{pp.name}-bearing", body, "connector", pp.name, place,
                    pose=from_motion(m.R, m.t), wall=pr.min_wall)
    ctx.asm.touch(block.name, fname)
    ctx.asm.touch(block.name, out.name)
    out.shape = out.shape + kernel.cylinder(p0, p0 + u * (face - pr.clearance), peg.radius)
    ctx.note(f"{pp.name}: its peg turns in {block.name}, a bearing block glued on "
             f"{comp.name}'s face (bore {2 * bore:.1f} mm)")
    axis_t = transform(np.linalg.inv(out.place), centre)
    centre_t = np.zeros(3)

    def in_bore(frames):
        a = out.world(axis_t, frames)
        b = block.world(centre_t, frames)
        d = a - b
        w = np.einsum("fij,j->fi", block.at(frames)[:, :3, :3], u)
        return np.linalg.norm(d - np.einsum("fi,fi->f", d, w)[:, None] * w, axis=1)

    ctx.asm.probes.append(Probe("pin_in_hole", f"{pp.name}: peg in its bearing on "
                                f"{comp.name}", in_bore, tolerance(ctx),
                                "distance between the peg's axis and its bearing's bore "
                                "axis, mm"))


def _slotted(ctx, pp, out, handle_t, features) -> None:
    """A slotted connector fixed to the component, and the handle's pin sliding in it."""
    pr = ctx.printer
    comp = pp.drives
    slot = ctx.sim.slots.get(comp)
    if slot is None:
        ctx.note(f"{pp.name}: no slot was simulated for {comp}; no connector")
        return
    from cadtoy.kinematics import feature_chains

    chain = feature_chains(ctx.toy).chain_of(comp)
    axis = np.asarray(chain.joints[0].axis, float)
    axis /= np.linalg.norm(axis)
    d = np.asarray(slot.direction, float)
    pin_d, thick = CONNECTOR["pin_diameter"], CONNECTOR["thickness"]
    conn_t = SlottedConnector(travel=max(slot.travel, 0.5), printer=pr, **CONNECTOR)
    pin_world = out.world(handle_t, [0])[0]
    around = ctx.slotted.get(pp.name)
    if around is not None:  # mounted on the component's side; the rod's post beside it
        a = around["axis"]
        centre = np.asarray(slot.point, float) + d * (slot.lo + slot.hi) / 2 + a * (
            around["far"] + thick / 2)
        pin_at = pin_world + a * around["post"]
        pin_end = pin_world + a * (around["far"] + 0.3)
        length = float(np.linalg.norm(pin_at - pin_end))
        pin_dir = -a
        probe_point = pin_world + a * (around["far"] + thick / 2)
    else:  # beside the rod, through the component (which is carved for it)
        half = getattr(out.template, "rod_width", getattr(out.template, "rod_diameter", 6.0)) / 2
        a, reach = axis, half
        near = ctx.near_pin.get(pp.name)
        if near is not None:  # a follower's rod and arm round the pin (an arm puts the rod off
            # it, and the arm's end corners reach past it): the side they reach less far
            to_template = out.place[:3, :3].T

            def reach_to(n: np.ndarray) -> float:
                return float(((near - handle_t) @ (to_template @ n)).max())

            a = axis if reach_to(axis) <= reach_to(-axis) else -axis
            reach = reach_to(a)
        side = max(reach, 0.0) + pr.clearance + thick / 2
        centre = np.asarray(slot.point, float) + d * (slot.lo + slot.hi) / 2 + a * side
        pin_at, pin_dir = pin_world, a
        length = side + thick / 2 + 1.5
        probe_point = pin_world
    place = frame(d, axis, centre)
    m = ctx.sim.motions[comp]
    conn = ctx.add(f"{pp.name}-connector", conn_t, "connector", pp.name, place,
                   template=conn_t, pose=from_motion(m.R, m.t))
    ctx.asm.touch(conn.name, features[comp])
    pin_t = Axle(pin_d, length, 0.3, pr)
    helper = np.cross(pin_dir, [1.0, 0, 0]) if abs(pin_dir[0]) < 0.9 else np.cross(
        pin_dir, [0, 1.0, 0])
    pin_place = frame(helper, pin_dir, pin_at)
    pin = ctx.add(f"{pp.name}-slot-pin", pin_t, "pin", pp.name, pin_place, template=pin_t,
                  pose=out.pose)
    ctx.asm.touch(pin.name, out.name)
    ctx.asm.touch(pin.name, conn.name)
    ctx.asm.touch(out.name, features[comp])
    probe_t = transform(np.linalg.inv(out.place), probe_point)
    tol = tolerance(ctx)
    half = (slot.travel + pr.clearance) / 2  # the pin centre's room along the slot

    def in_slot(frames):
        p = out.world(probe_t, frames)
        M = conn.at(frames) @ conn.place
        q = np.einsum("fji,fj->fi", M[:, :3, :3], p - M[:, :3, 3])
        return np.abs(q[:, 1]) + np.maximum(np.abs(q[:, 0]) - half, 0.0)

    ctx.asm.probes.append(Probe("pin_in_slot", f"{pp.name}: pin in {comp}'s slot", in_slot,
                                tol, "how far the handle's pin leaves the connector slot's "
                                "centre line or its ends, mm"))


def hull_mesh(points: np.ndarray, grow: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, outward triangles) of the convex hull of ``points`` (P, 3), grown by about
    ``grow`` mm (the hull of the points pushed along 26 directions)."""
    from scipy.spatial import ConvexHull

    pts = np.asarray(points, float)
    pts = pts[ConvexHull(pts).vertices]
    if grow > 0:
        pts = (pts[:, None, :] + grow * DIRECTIONS_26[None]).reshape(-1, 3)
    hull = ConvexHull(pts)
    keep = np.unique(hull.simplices)
    index = -np.ones(len(pts), int)
    index[keep] = np.arange(len(keep))
    V = pts[keep]
    F = index[hull.simplices]
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    flip = np.einsum("ij,ij->i", n, hull.equations[:, :3]) < 0
    F[flip] = F[flip][:, ::-1]
    return V, F


CARVERS = ("follower", "pin", "connector", "rod", "lever", "slider", "roller")


EDGE_MARGIN = 0.2  # mm over min_wall: the tessellated wall measure's slack


def _to_near_faces(pts: np.ndarray, lo: np.ndarray, hi: np.ndarray, wall: float
                   ) -> tuple[np.ndarray, bool]:
    """A cutter's hull points ``pts`` (M, 3) with copies pushed 1 mm past every face of the
    feature's box ``lo``, ``hi`` (3,) that they come within ``wall`` of from inside (the
    carve opens to that face, a notch, instead of leaving a wall too thin to print), and
    whether any was."""
    out = [pts]
    p_lo, p_hi = pts.min(0), pts.max(0)
    for d in range(3):
        for inside, face in ((lo[d] < p_lo[d] < lo[d] + wall, lo[d] - 1.0),
                             (hi[d] - wall < p_hi[d] < hi[d], hi[d] + 1.0)):
            if inside:
                moved = pts.copy()
                moved[:, d] = face
                out.append(moved)
    return (np.concatenate(out), True) if len(out) > 1 else (pts, False)


def channels(ctx, meshes: dict, features: dict) -> list[str]:
    """Carve every feature where a moving mechanism piece passes through it: the piece's
    sweep relative to the feature over the frames where they meet (hulls of consecutive
    poses, grown by 2 clearances) is cut out; a rod through a static body gets a channel, a pin
    sliding under its lever a groove. Pieces mounted on the feature (no relative motion, meant
    to touch) are left alone. Returns the features cut."""
    from cadtoy.cad.checks import _manifold

    pr = ctx.printer
    changed = []
    frames = np.arange(ctx.n)
    for fname in features.values():
        f = ctx.asm.solid(fname)
        fV, fF = meshes[fname]
        f_lo, f_hi = fV.min(0), fV.max(0)
        f_man = _manifold(fV, fF)
        cutters = []
        for s in ctx.asm.solids:
            if s.kind not in CARVERS or s.pose is None or s.name not in meshes:
                continue
            rel = np.linalg.inv(f.at(frames)) @ s.at(frames)
            still = np.abs(rel - rel[0]).max() < 1e-3
            if still and frozenset((s.name, fname)) in ctx.asm.touching:
                continue
            V, F = meshes[s.name]
            s_man = _manifold(V, F)
            hits = set()
            for j, M in enumerate(rel):
                P = V @ M[:3, :3].T + M[:3, 3]
                if np.any(P.min(0) > f_hi) or np.any(P.max(0) < f_lo):
                    continue
                if (s_man.transform(M[:3]) ^ f_man).volume() > 0.05:
                    hits.add(j)
            if not hits:
                continue
            notched = False
            # the piece's box in its own frame, swept over runs of frames where it meets f
            local = transform(np.linalg.inv(s.place), V)
            lo, hi = local.min(0) - 2 * pr.clearance, local.max(0) + 2 * pr.clearance
            box = transform(s.place, np.array([[x, y, z] for x in (lo[0], hi[0])
                                               for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]))
            n = len(frames)
            run = []
            for j in [*range(n), n]:
                if j < n and (j in hits or (j + 1) % n in hits):
                    run.append(j)
                    turn = np.abs(rel[run[0]][:3, :3] - rel[j][:3, :3]).max()
                    if turn < 0.1 and j < n - 1:
                        continue
                if run:
                    pts = np.concatenate([transform(rel[k % n], box)
                                          for k in [*run, run[-1] + 1]])
                    pts, opened = _to_near_faces(pts, f_lo, f_hi, pr.min_wall + EDGE_MARGIN)
                    cutters.append(_manifold(*hull_mesh(pts)))
                    run = []
                    notched = notched or opened
            ctx.note(f"{fname}: carved where {s.name} passes through it"
                     + (" (to its edge where the wall left would be under "
                        f"{pr.min_wall:g} mm)" if notched else ""))
        if cutters:  # carved as meshes (robust), then sewn back into a faceted solid
            import manifold3d

            union = manifold3d.Manifold.batch_boolean(cutters, manifold3d.OpType.Add) \
                if len(cutters) > 1 else cutters[0]
            m = (f_man - union).to_mesh()
            carved = mesh_solid(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts))
            if not carved.is_valid:
                carved = carved.fix()
            if not carved.is_valid or carved.volume <= 0:
                ctx.note(f"{fname}: carving it left an invalid solid; it is kept whole (what "
                         "passes through it shows in the interference check)")
                continue
            f.shape = carved
            changed.append(fname)
    return changed
