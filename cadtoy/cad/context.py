"""What the part builders share while an assembly is built: the toy, design and simulation,
the axis angles, the solids so far, and what the layout must provide for the parts (axle
stretches keyed to parts, crank gaps in an axle, top-plate guides, extra shafts, supports)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cadtoy.cad.kernel import located
from cadtoy.cad.model import Assembly, CadSolid, conjugate, from_motion, rotations

# the slotted connector every slotted handle gets (features._slotted): SlottedConnector sizes
CONNECTOR = {"pin_diameter": 3.0, "width": 8.0, "thickness": 3.0, "mount_length": 10.0,
             "mount_hole": 3.0}


@dataclass
class Guide:
    """A top-plate guide for a rod or shaft at world (x, z): TopPlate cut-out ``kind``
    ("bushing", "square_bushing" or "hole") of ``size`` mm, for solid ``solid``; ``room``: free
    height below the plate over the cycle (for the bushing tube), mm."""

    x: float
    z: float
    kind: str
    size: float
    solid: str
    room: float


@dataclass
class Shaft:
    """A shaft the layout must support: an axle along +x at (y, z) from x0 to x1 (world) that
    turns with ``pose``; ``owner`` the part. Vertical shafts are built by their parts."""

    name: str
    y: float
    z: float
    x0: float
    x1: float
    diameter: float
    owner: str
    pose: np.ndarray


@dataclass
class Peg:
    """A round peg on a part's output solid (template frame of ``solid``) from ``start`` (3,),
    inside the solid, to the handle ``end`` (3,), of ``radius``; ``inset``: mm from ``start``
    to the solid's face along the peg. A translational handle's component only translates
    while the output turns about the peg (a planar linkage), so ``features.connect`` ends the
    peg in a bearing block glued to the component instead of carving the component for it."""

    solid: str
    start: np.ndarray
    end: np.ndarray
    radius: float
    inset: float


@dataclass
class Context:
    toy: object
    design: object
    sim: object
    asm: Assembly
    axle_d: dict = field(default_factory=dict)  # axis name -> axle diameter, mm
    keyed: dict = field(default_factory=dict)  # axis -> [(x_lo, x_hi, solid name)] on the axle
    gaps: dict = field(default_factory=dict)  # axis -> [(x_lo, x_hi)] where the axle is cut
    guides: list = field(default_factory=list)
    shafts: list = field(default_factory=list)  # extra x-parallel shafts (driven pulley axles)
    posts: list = field(default_factory=list)  # names of x-normal brackets to drill for axles
    outputs: dict = field(default_factory=dict)  # part -> (solid, handle point, template frame)
    slotted: dict = field(default_factory=dict)  # part -> side offset of a slotted handle
    near_pin: dict = field(default_factory=dict)  # part -> (K, 3) its follower's corners, template
    trains: dict = field(default_factory=dict)  # gear_train part -> its built shafts, plates
    through_top: list = field(default_factory=list)  # static solids the top plate is cut for
    bores: list = field(default_factory=list)  # (p0, p1, radius, solid) holes in the features
    pegs: dict = field(default_factory=dict)  # part -> Peg for a translational handle

    def __post_init__(self):
        self.printer = self.toy.printer
        self.n = self.toy.frames
        self.times = self.toy.times
        self.theta = {a.name: a.angles(self.times) for a in self.design.axes}
        self.decomposed = set(self.toy.options.decompose)
        box = self.toy.box
        self.box_min, self.box_max = np.asarray(box.min, float), np.asarray(box.max, float)
        self.wall_t = 3.0
        self.plate_y = (self.box_max[1] - self.wall_t, self.box_max[1])  # top plate slab
        self.floor_y = self.box_min[1] + self.wall_t
        for a in self.design.axes:
            self.axle_d.setdefault(a.name, 6.0)

    # --- frames -----------------------------------------------------------------------
    def offset(self, pp) -> np.ndarray:
        return self.design.offset(pp)

    def spin(self, axis: str, ratio: float = 1.0) -> np.ndarray:
        """(N, 4, 4) world rotation of a solid turning with ``axis`` (times ``ratio``)."""
        a = self.design.axis(axis)
        return rotations([1.0, 0, 0], ratio * self.theta[axis], (0.0, a.y, a.z))

    def world(self, pp, local: np.ndarray, carried: bool = True) -> np.ndarray:
        """(N, 4, 4) world motions of a part's element from its motions in the part's local
        frame; an output element of a part driving a decomposed component also rides on the
        parent component (its motion is composed with the parent's)."""
        out = conjugate(local, self.offset(pp))
        carrier = self.carrier(pp) if carried else None
        return out if carrier is None else carrier @ out

    def carrier(self, pp) -> np.ndarray | None:
        if pp.drives is None or pp.drives not in self.decomposed:
            return None
        parent = self.toy.component(pp.drives).parent
        m = self.sim.motions[parent]
        return from_motion(m.R, m.t)

    # --- recording ---------------------------------------------------------------------
    def add(self, name: str, shape, kind: str, owner: str, place: np.ndarray, *,
            template=None, pose=None, printable: bool = True, wall=None,
            colour=None) -> CadSolid:
        """Place ``shape`` (template frame) by ``place`` and record the solid."""
        from cadtoy.cad.model import COLOURS

        solid = CadSolid(name, located(shape, place), kind, owner,
                         colour or COLOURS.get(kind, (0.6, 0.6, 0.6)), printable, template,
                         place, pose, wall if wall is not None else getattr(shape, "wall", None))
        return self.asm.add(solid)

    def key(self, axis: str, solid: str, x_lo: float, x_hi: float) -> None:
        """``solid`` sits on the axle of ``axis`` over world x in [x_lo, x_hi]."""
        self.keyed.setdefault(axis, []).append((float(x_lo), float(x_hi), solid))

    def gap(self, axis: str, x_lo: float, x_hi: float) -> None:
        """The axle of ``axis`` is interrupted over world x in (x_lo, x_hi) (a crankshaft)."""
        self.gaps.setdefault(axis, []).append((float(x_lo), float(x_hi)))

    def note(self, text: str) -> None:
        if text not in self.asm.notes:
            self.asm.notes.append(text)

    def post(self, name: str, owner: str, start, axis, length: float, pin: float):
        """A post holding a pin at world ``start`` (3,) that runs ``length`` along the unit
        ``axis`` (x or z): a block standing on the floor (or on the top plate when the pin is
        above it), drilled for the pin (+ hole_clearance)."""
        from cadtoy.cad import kernel

        start = np.asarray(start, float)
        axis = np.asarray(axis, float)
        end = start + axis * length
        y0 = self.floor_y if start[1] < self.plate_y[0] else self.plate_y[1]
        k = int(np.argmax(np.abs(axis)))
        lo, hi = np.minimum(start, end) - 5.0, np.maximum(start, end) + 5.0
        lo[k], hi[k] = min(start[k], end[k]), max(start[k], end[k])
        top = start[1] + 5.0
        if y0 < self.plate_y[0]:  # standing on the floor: stop under the top plate
            top = min(top, self.plate_y[0] - self.printer.clearance)
        lo[1], hi[1] = y0, max(top, y0 + 2.0)
        shape = kernel.block(lo, hi) - kernel.cylinder(
            start - axis, end + axis, (pin + self.printer.hole_clearance) / 2)
        solid = self.add(name, shape, "support", owner, np.eye(4), wall=2.0)
        if k == 0:
            self.posts.append(solid.name)
        return solid

    def slot_side(self, pp, post: float, back=(0.0, 0.0, 0.0)) -> dict | None:
        """Where a translating rod driving a slotted component passes it: ``axis`` (3,), the
        unit hinge axis toward the component's nearer side; ``far``, mm from the handle point
        to that side's face along it; ``depth``, mm the component reaches below the handle
        over the cycle along the path of an arm from the rod (``back`` (3,) from the handle,
        horizontal) straight to a ``post`` (width) beside the component, and
        ``post`` (the post's centre along the axis). None when the handle is not slotted or
        its hinge axis is vertical."""
        if pp.drives is None:
            return None
        handle = next(h for h in self.toy.handles if h.component == pp.drives)
        if handle.connection != "slotted":
            return None
        from cadtoy.kinematics import feature_chains

        chain = feature_chains(self.toy).chain_of(pp.drives)
        axis = np.asarray(chain.joints[0].axis, float)
        axis /= np.linalg.norm(axis)
        if abs(axis[1]) > 0.5:
            return None
        comp = self.toy.component(pp.drives)
        path = np.asarray(self.sim.inputs[pp.drives].points, float)
        carrier = self.carrier(pp)
        if carrier is not None:
            path = np.einsum("nij,nj->ni", carrier[:, :3, :3], path) + carrier[:, :3, 3]
        p0 = path[0]
        proj = (comp.shape.vertices - p0) @ axis
        side = 1.0 if proj.max() <= -proj.min() else -1.0
        a = side * axis
        far = float(max((side * proj).max(), 0.0))
        centre = far + 3.0 + self.printer.clearance + post / 2
        pts = _surface_points(comp.shape.vertices, comp.shape.faces)
        slot = self.sim.slots.get(pp.drives)
        if slot is not None:  # the connector on that side reaches below the component too
            pts = np.concatenate([pts, _connector_points(slot, a, far, self.printer)])
        motion = self.sim.motions[pp.drives]
        # the arm runs straight from the rod to the post (cams.py builds one bar), not by way
        # of the handle: a connector beside the handle can hang over that line
        corners = [np.asarray(back, float), a * (centre + post / 2)]
        reach = post / 2 + self.printer.clearance + 1.0
        depth = 0.0
        for j in range(self.n):
            q = pts @ motion.R[j].T + motion.t[j] - path[j]
            near = np.zeros(len(q), bool)
            for c0, c1 in zip(corners[:-1], corners[1:], strict=True):
                near |= _near_segment(q[:, [0, 2]], c0[[0, 2]], c1[[0, 2]], reach)
            if near.any():
                depth = max(depth, float(-q[near, 1].min()))
        return {"axis": a, "far": far, "depth": depth, "post": centre}

    def peg(self, pp, solid: str, shape, start, end, radius: float, inset: float):
        """``shape`` (template of ``solid``) with a peg of ``radius`` from ``start`` to ``end``
        (3,) each; for a translational handle the peg is recorded (``Peg``) and built by
        ``features.connect`` with its bearing on the component, and ``shape`` is returned as
        it is."""
        from cadtoy.cad import kernel

        handle = next((h for h in self.toy.handles if h.component == pp.drives), None)
        if handle is not None and handle.connection == "translational":
            self.pegs[pp.name] = Peg(solid, np.asarray(start, float), np.asarray(end, float),
                                     float(radius), float(inset))
            return shape
        return shape + kernel.cylinder(start, end, radius)

    def bushing_room(self, lows: np.ndarray) -> float:
        """Free height between the top plate and the highest of ``lows`` (N,) world y."""
        return float(self.plate_y[0] - np.max(lows))


def _connector_points(slot, a: np.ndarray, far: float, printer) -> np.ndarray:
    """(P, 3) frame-0 world points on the outline of the slotted connector mounted on the
    component's side (features._slotted: centred on the slot's middle, ``far`` + its
    thickness / 2 along ``a``, its X along the slot, mount end on +X)."""
    c = CONNECTOR
    d = np.asarray(slot.direction, float)
    d = d / np.linalg.norm(d)
    n = np.cross(a, d)
    centres = max(slot.travel, 0.5) + printer.clearance
    half = (centres + c["pin_diameter"] + printer.clearance) / 2
    x0, x1 = -centres / 2 - c["width"] / 2, half + c["mount_length"] + c["width"] / 2
    centre = np.asarray(slot.point, float) + d * (slot.lo + slot.hi) / 2
    u = np.linspace(x0, x1, 40)
    out = []
    for k in (far, far + c["thickness"]):
        for v in (-c["width"] / 2, c["width"] / 2):
            out.append(centre + u[:, None] * d + v * n + k * a)
    return np.concatenate(out)


def _surface_points(vertices: np.ndarray, faces: np.ndarray, count: int = 4000) -> np.ndarray:
    """(P, 3) points on a triangle mesh: its vertices and ``count`` area-weighted samples."""
    rng = np.random.default_rng(0)
    tri = vertices[faces]
    area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    pick = rng.choice(len(tri), count, p=area / area.sum())
    u, v = rng.random((2, count))
    flip = u + v > 1
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    t = tri[pick]
    samples = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    return np.concatenate([vertices, samples])


def _near_segment(q: np.ndarray, a: np.ndarray, b: np.ndarray, r: float) -> np.ndarray:
    """(P,) bool: 2-D points q (P, 2) within r of the segment a-b."""
    d = b - a
    t = np.clip(((q - a) @ d) / max(float(d @ d), 1e-12), 0.0, 1.0)
    return np.linalg.norm(q - (a + t[:, None] * d), axis=1) <= r
