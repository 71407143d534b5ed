"""Evaluate a design: forward kinematics of every part, IK of the feature chains, the cost terms
of paper 5.3 and the collisions. Results of parts that did not change are reused."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from cadtoy.kinematics import HandleMotion, Simulation, simulate
from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.proxies import Proxy
from cadtoy.spec.model import Toy
from cadtoy.synthesis import cost
from cadtoy.synthesis.collision import Body, CollisionWorld
from cadtoy.synthesis.design import AxisState, Design, PlacedPart

BOX = "box"  # the collision body of the box's floor and side walls
TOP = "top-plate"  # the top plate's slab, which only follower rods, links, shafts may pass
SUPPORT = "support:"  # + axis name: the axis' axle, its collars and auxiliary walls
FEATURE = "feature:"  # + component name: the component's shape on its target motion
ROOM = "room:"  # + component name: the same grown by PEG_ROOM, kept clear by a peg's part
# a peg's bearing block (cadtoy/cad/features.py) is at least 2 mm long and ends 2 clearances
# short of the part: the part stays this far from a thin component it drives by such a peg, mm
PEG_ROOM = 3.0
PEG_D = 3.0  # mm, the pegs' diameter (cadtoy/cad/linkages.py)
WALL = 3.0  # mm, the panels' thickness (part_templates.box)
# what cadtoy/cad/layout.py builds to hold the axles (COLLAR_W, BOSS, AUX_FOOT there)
COLLAR_W, BOSS, AUX_FOOT, AUX_MARGIN = 6.0, 3.0, 16.0, 8.0
AXLE_D, SMALL_AXLE_D = 6.0, 4.0  # mm, cadtoy/cad/build.py: 4 where a 12 mm pulley sits
# proxies on the route from a part up to its feature: they may pass through the top plate
# (its guides, bushings and cut-outs); every other proxy must stay below the plate
THROUGH_TOP = frozenset({"rod", "link", "link0", "link1", "link2", "arm", "peg", "pin",
                         "turntable", "shaft"} | {f"shaft_{i}" for i in range(8)})
AXIS_TOL = 0.5  # mm a decomposed handle may sit off its parent's hinge axis
SEARCH_FRAMES = 12  # the search tests collisions on at least this many frames a turn
SHARES_KEPT = 4  # objects per key whose measures `Evaluator._share` remembers
SPAN_MARGIN = 1e-6  # of the cost: how far Eq. 6 from parts' x spans may be off their bodies'
UNSCORED = cost.CostTerms(np.inf, np.inf, np.inf)  # a design that breaks a hard constraint


def box_body(toy: Toy, frames: int | None = None) -> Body:
    """The floor and the four side walls as static boxes over ``frames`` (default every frame
    of the toy), each reaching ``_outside`` mm outward; the top plate is `top_body`."""
    lo, size = toy.box.min, toy.box.size
    hi = lo + size
    n = toy.frames if frames is None else frames
    out = _outside(toy)
    slabs = [(lo - out, np.array([hi[0] + out, lo[1] + WALL, hi[2] + out]))]
    for axis in (0, 2):
        for side in (0, 1):
            a, b = lo - out, hi + out
            b[1] = hi[1]
            if side == 0:
                b[axis] = lo[axis] + WALL
            else:
                a[axis] = hi[axis] - WALL
            slabs.append((a, b))
    I = np.broadcast_to(np.eye(3), (n, 3, 3))
    proxies = [Proxy(f"wall-{i}", "box", tuple(b - a), I, np.broadcast_to((a + b) / 2, (n, 3)),
                     static=True) for i, (a, b) in enumerate(slabs)]
    return Body(proxies, np.zeros(3), fixed=True)


def _outside(toy: Toy) -> float:
    """mm the box's slabs reach outward (the box diagonal), so that a part wholly outside the
    box still penetrates them and the soft term pulls it back in."""
    return float(toy.box.diagonal)


def _static_box(name: str, a, b, n: int) -> Proxy:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return Proxy(name, "box", tuple(b - a), np.broadcast_to(np.eye(3), (n, 3, 3)),
                 np.broadcast_to((a + b) / 2, (n, 3)), static=True)


def top_body(toy: Toy, frames: int | None = None) -> Body:
    """The top plate's slab (the box's footprint, ``WALL`` thick under the box's top) over
    ``frames`` (default every frame), tested only against proxies that must stay in the box:
    those named in ``THROUGH_TOP`` pass it (the plate's guides and cut-outs)."""
    lo, hi = toy.box.min, toy.box.min + toy.box.size
    n = toy.frames if frames is None else frames
    out = _outside(toy)
    slab = _static_box("plate", [lo[0] - out, hi[1] - WALL, lo[2] - out], hi + out, n)
    return Body([slab], np.zeros(3), skip=THROUGH_TOP, fixed=True)


def axle_diameter(design: Design, axis: str) -> float:
    """The axle's diameter as ``cadtoy/cad/build.py`` chooses it: 4 mm where a belt pulley of
    12 mm or less sits on it, else 6 mm."""
    for p in design.parts:
        if p.type == "belt_pulley" and (p.axis == axis and p.part.d1 <= 12
                                        or p.to_axis == axis and p.part.d2 <= 12):
            return SMALL_AXLE_D
    return AXLE_D


def support_body(toy: Toy, a: AxisState, ext: tuple[float, float], d: float,
                 frames: int) -> Body:
    """What ``cadtoy/cad/layout.py`` builds to hold axis ``a``'s axle (diameter ``d``) whose
    parts span world x ``ext`` (lo, hi): the axle between its supports, at a side wall its
    collar (and the wall's boss), else an auxiliary wall on its foot just beyond the parts."""
    pr = toy.printer
    t = WALL
    bmin, bmax = toy.box.min, toy.box.min + toy.box.size
    lo_in, hi_in = bmin[0] + t, bmax[0] - t
    floor = bmin[1] + t
    collar_r = (d + pr.hole_clearance) / 2 + max(2 * pr.min_wall, 3.75)
    reach = BOSS + 2 * pr.clearance + COLLAR_W
    out, ends = [], []
    for sign, inner, x_end, e in ((1.0, lo_in, a.x_lo, ext[0]), (-1.0, hi_in, a.x_hi, ext[1])):
        near = sign * (e - inner)
        if near < 2 * t + AUX_FOOT or sign * (x_end - inner) <= t:  # at the side wall
            ends.append(inner)
            x0, x1 = sorted((inner, inner + sign * reach))
            out.append(px.cylinder(f"collar{len(ends)}", [(x0 + x1) / 2, a.y, a.z], [1, 0, 0],
                                   collar_r, x1 - x0, frames))
            continue
        xw = float(np.clip(e - sign * (pr.clearance + t / 2 + 1.0), lo_in + AUX_FOOT / 2,
                           hi_in - AUX_FOOT / 2))
        ends.append(xw - sign * t / 2)
        z0 = max(bmin[2] + t, a.z - AUX_MARGIN)
        z1 = min(bmax[2] - t, a.z + AUX_MARGIN)
        top = min(bmax[1] - t, a.y + AUX_MARGIN)
        out.append(_static_box(f"aux_wall{len(ends)}", [xw - t / 2, floor, z0],
                               [xw + t / 2, top, z1], frames))
        out.append(_static_box(f"aux_foot{len(ends)}", [xw - AUX_FOOT / 2, floor, z0],
                               [xw + AUX_FOOT / 2, floor + t, z1], frames))
    x0, x1 = ends
    if x1 > x0:
        out.append(px.cylinder("axle", [(x0 + x1) / 2, a.y, a.z], [1, 0, 0], d / 2, x1 - x0,
                               frames))
    return Body(out, np.zeros(3), fixed=True)


def thin_pegged(toy: Toy) -> set[str]:
    """Components that a translational handle drives (by a peg along x, for a linkage) and
    that are too thin across x to be carved for the peg: less than the peg, 2 clearances each
    side and ``min_wall`` walls (and 1 mm) across y or z. Their part must leave room for the
    peg's bearing block instead (a 5 mm pole)."""
    pr = toy.printer
    thin = PEG_D + 4 * pr.clearance + 2 * pr.min_wall + 1.0
    out = set()
    for h in toy.handles:
        if h.connection == "translational":
            lo, hi = toy.component(h.component).shape.bounds
            if min(hi[1:] - lo[1:]) < thin:
                out.add(h.component)
    return out


def search_stride(frames: int, design: Design) -> int:
    """Every how many of ``frames`` the search tests collisions: on ``SEARCH_FRAMES`` to twice
    that a turn of the fastest axis turning a part whose proxies move (a gear is the same solid
    on every frame), on every frame of a shorter cycle. (Per cycle, not per turn, a cam on an
    axis turning 4 times was seen 3 times a turn and poked through the top plate between.)"""
    probe = np.array([0.0, 1.0])
    turns = max((math.ceil(a.turns) for a in design.axes
                 if any(not all(x.static for x in p.part.proxies(probe))
                        for p in design.on_axis(a.name))), default=1)
    return max(1, frames // (SEARCH_FRAMES * turns))


def feature_bodies(toy: Toy, stride: int = 1) -> dict[str, Body]:
    """Every feature component as the convex hull of its shape on its target motion, on every
    ``stride``-th frame, by body name (``FEATURE`` + component); and each `thin_pegged`
    component grown by ``PEG_ROOM`` (its hull pushed out along 26 directions; ``ROOM`` +
    component), which ignores the "peg" proxies."""
    pegged = thin_pegged(toy)
    out = {}
    for c in toy.components:
        V = np.asarray(c.shape.vertices, float)
        hull = V[ConvexHull(V).vertices]
        R, t = c.motion.R[::stride], c.motion.t[::stride]
        out[FEATURE + c.name] = Body([Proxy(c.name, "convex", (), R, t, hull)], np.zeros(3),
                                     fixed=True)
        if c.name in pegged:
            grown = (hull[:, None] + PEG_ROOM * px.DIRECTIONS_26).reshape(-1, 3)
            grown = grown[ConvexHull(grown).vertices]
            out[ROOM + c.name] = Body([Proxy(c.name, "convex", (), R, t, grown)], np.zeros(3),
                                      skip=frozenset({"peg"}), fixed=True)
    return out



def ignored_pairs(toy: Toy, design: Design) -> frozenset[tuple[str, str]]:
    """Part pairs whose collisions are ignored: the two parts of a decomposed motion (paper
    5.2), which share the parent's axis by design, and the outputs of one gear train (coaxial
    by design; the train's own layout keeps its gears apart)."""
    by_comp = {p.drives: p.name for p in design.parts if p.drives is not None}
    train = sorted(p.name for p in design.parts if p.type == "gear_train")
    pairs = {(a, b) for i, a in enumerate(train) for b in train[i + 1:]}  # one gear train
    for child in toy.options.decompose:
        parent = toy.component(child).parent
        if child in by_comp and parent in by_comp:
            pairs.add(tuple(sorted((by_comp[child], by_comp[parent]))))
    return frozenset(pairs)


def is_static(name: str) -> bool:
    """A collision body of the box, what holds the axles or a feature component, not a
    part."""
    return name in (BOX, TOP) or name.startswith((SUPPORT, FEATURE, ROOM))


def static_pairs(design: Design) -> frozenset[tuple[str, str]]:
    """Pairs of a part and a static body that are not tested: each axis' supports with the
    parts mounted on it, and a gear train (whose supports stand through the plate) with the
    top plate. (The static bodies are ``fixed``: the collision world does not test them
    against one another; the CAD drills auxiliary walls for every axle through them.)"""
    pairs = set()
    for p in design.parts:
        for axis in (p.axis, p.to_axis):
            if axis is not None:
                pairs.add(tuple(sorted((p.name, SUPPORT + axis))))
        if p.type == "gear_train":
            pairs.add(tuple(sorted((p.name, TOP))))
    return frozenset(pairs)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """One design, simulated and scored. ``motions`` are the handle motions by component;
    ``depths`` the colliding part pairs with their summed penetration depth, mm; ``world`` is
    None for a design left unscored (see `Evaluator.evaluate`)."""

    design: Design
    motions: dict[str, HandleMotion]
    sim: Simulation | None
    terms: cost.CostTerms
    depths: dict[tuple[str, str], float]
    world: CollisionWorld | None
    problems: tuple[str, ...]
    excess: float = 0.0  # how far the problems are from solved: limits, residuals, regions
    tested: bool = True  # False: costlier than the caller's limit, collisions not tested

    @property
    def collisions(self) -> int:
        return len(self.depths)

    @property
    def feasible(self) -> bool:
        """No collision and every chain IK-feasible: the paper's hard constraints (False when
        the collisions were not tested)."""
        return self.tested and not self.depths and not self.problems

    @property
    def violation(self) -> tuple[int, float]:
        """(number of IK and region problems, their summed excess plus the summed collision
        depth): what the escape phase drives to (0, 0)."""
        return (len(self.problems), self.excess + float(sum(self.depths.values())))


class Evaluator:
    """Scores designs of one toy. ``initial_axes`` are the c*_i of Eq. 6, (n, 2) y, z by name.
    Collisions and the parts' extents are measured on every ``stride``-th frame (the motions
    and IK on every frame); `rescored` measures them on every frame."""

    def __init__(self, toy: Toy, initial_axes: dict[str, np.ndarray],
                 ignored_pairs: frozenset[tuple[str, str]] = frozenset(), stride: int = 1):
        self.toy = toy
        self.times = toy.times
        self.stride = stride
        self.delta = 0.01 * toy.box.diagonal
        self.region_tol = 0.01 * toy.box.diagonal  # regions are grown by 1% of the diagonal
        self.initial_axes = initial_axes
        self._initial_yz = {k: tuple(v.tolist()) for k, v in initial_axes.items()}  # floats
        self.ignored = ignored_pairs
        self.handles = {h.component: h for h in toy.handles}
        self.p_star = {h.component: h.point for h in toy.handles}
        self.target_handle = np.stack([h.target(toy) for h in toy.handles])
        self.n_search = len(range(0, toy.frames, stride))
        self.box_body = box_body(toy, self.n_search)
        self.full_box_body = self.box_body if stride == 1 else box_body(toy)
        self.top_body = top_body(toy, self.n_search)
        self.full_top_body = self.top_body if stride == 1 else top_body(toy)
        self.features = feature_bodies(toy, stride)
        self.full_features = self.features if stride == 1 else feature_bodies(toy)
        self._supports: dict[tuple, Body] = {}
        self._untested: dict[tuple, frozenset] = {}  # `untested_pairs` by the parts' roles
        self.t_target = np.stack([c.motion.t for c in toy.components])
        self.R_target = np.stack([c.motion.R for c in toy.components])
        self._theta: dict[tuple, np.ndarray] = {}
        self._shares: dict = {}  # by handle, component, part, axis or "shift": [(what, value)]
        self._lineage = {c.name: tuple(FEATURE + a.name for a in toy.chain(c.name))
                         for c in toy.components}
        self._pegged = thin_pegged(toy)
        self._box_top = toy.box.max[1]  # mm, the box's top (world y)

    def feature_pairs(self, design: Design) -> frozenset[tuple[str, str]]:
        """Part-feature pairs not tested: a part with the component it drives and that
        component's ancestors (its rod or turntable reaches the handle through them; the CAD
        carves them for it, as the crocodile's body for the jaw's rod), and with the ``ROOM``
        of every component but the one it drives by a bearing peg."""
        pairs = set()
        for p in design.parts:
            if p.drives is not None:
                pairs.update(tuple(sorted((p.name, f))) for f in self._lineage[p.drives])
        pegs = {p.drives: p.name for p in design.parts
                if p.drives is not None and p.part.follower in p.part.BEARING_PEGS}
        for comp in self._pegged:  # its room is kept by the part driving it by a peg only
            pairs.update(tuple(sorted((p.name, ROOM + comp))) for p in design.parts
                         if pegs.get(comp) != p.name)
        return frozenset(pairs)

    def untested_pairs(self, design: Design) -> frozenset[tuple[str, str]]:
        """The pairs whose collisions are not tested: ``self.ignored``, merged gear systems,
        `ignored_pairs`, `feature_pairs` and `static_pairs`, found once for the names, types,
        followers, driven components, axes and shares of the parts (all they read)."""
        key = tuple((p.name, p.type, p.part.follower, p.drives, p.axis, p.to_axis, p.shares)
                    for p in design.parts)
        pairs = self._untested.get(key)
        if pairs is None:
            if len(self._untested) > 1024:
                self._untested.clear()
            pairs = self._untested[key] = (self.ignored | design.merged_pairs
                                           | ignored_pairs(self.toy, design)
                                           | self.feature_pairs(design) | static_pairs(design))
        return pairs

    def theta(self, design: Design, axis: str) -> np.ndarray:
        """(N,) the axis' angles, rad: one array per axis name and turns (keyed by the turns'
        integers: a Fraction's hash is slow Python)."""
        a = design.axis(axis)
        key = (a.name, a.turns.numerator, a.turns.denominator)
        theta = self._theta.get(key)
        if theta is None:
            theta = self._theta[key] = a.angles(self.times)
        return theta

    def handle_motion(self, design: Design, p: PlacedPart) -> HandleMotion:
        """The motion the part gives its handle: world, or the parent's frame-0 coordinates for a
        decomposed component (the same numbers at frame 0)."""
        theta = self.theta(design, p.axis)
        points = p.part.handle(theta) + design.offset(p)
        rigid = self.handles[p.drives].connection == "rigid"
        return HandleMotion(points, p.part.pose(theta) if rigid else None, point=points[0])

    def body(self, design: Design, p: PlacedPart, previous: Evaluation | None = None,
             stride: int | None = None) -> Body:
        """The part's collision body on every ``stride``-th frame (default ``self.stride``);
        the proxies of ``previous``'s body are reused when only the part's place changed (the
        same part object on an axis turning alike)."""
        moved = self._moved(design, p, previous)
        if moved is not None:
            return moved
        theta = self.theta(design, p.axis)[::stride or self.stride]
        plate = float(self._box_top - design.axis(p.axis).y)
        return Body(p.part.placed_proxies(theta, plate), design.offset(p))

    def _moved(self, design: Design, p: PlacedPart, previous: Evaluation | None) -> Body | None:
        """``previous``'s body of the part moved to its place in ``design`` when only its place
        changed, else None."""
        if previous is not None and p.name in previous.world.bodies:
            q = previous.design.part(p.name)
            if q.part is p.part and self.theta(previous.design, q.axis) is self.theta(design,
                                                                                      p.axis):
                return previous.world.bodies[p.name].moved(design.offset(p))
        return None

    def rescored(self, e: Evaluation) -> Evaluation:
        """``e`` with its collisions and layout cost measured on every frame (its motions and
        IK kept): the check of a design found with ``stride`` > 1."""
        world = CollisionWorld(ignored=self.ignored)
        world.set(BOX, self.full_box_body)
        world.set(TOP, self.full_top_body)
        for name, body in self.full_features.items():
            world.set(name, body)
        for p in e.design.parts:
            world.set(p.name, self.body(e.design, p, stride=1))
        self.place_supports(e.design, world, self.toy.frames)
        depths = world.depths(self.untested_pairs(e.design))
        terms = _collided(self.terms(e.design, e.sim, e.motions, world), depths)
        return Evaluation(e.design, e.motions, e.sim, terms, depths, world, e.problems, e.excess)

    def evaluate(self, design: Design, previous: Evaluation | None = None,
                 feasible_only: bool = False, limit: float = math.inf) -> Evaluation:
        """Score ``design``, reusing the motions, IK and collision tests of ``previous`` for the
        parts that are the same objects on unmoved axes. With ``feasible_only``, a design that
        breaks a region or IK constraint is returned unscored (infinite terms, no collision
        test, ``world`` None): the caller only wants feasible designs. A design whose cost
        without collisions exceeds ``limit`` (the most the caller accepts) is returned with
        its collisions untested (``tested`` False)."""
        same = set()
        if previous is not None:
            old = {p.name: p for p in previous.design.parts}
            for p in design.parts:
                q = old.get(p.name)
                if q is p and previous.design.axis(p.axis) == design.axis(p.axis) and (
                        p.to_axis is None or
                        previous.design.axis(p.to_axis) == design.axis(p.to_axis)):
                    same.add(p.name)
        motions: dict[str, HandleMotion] = {}
        problems: list[str] = []
        excess = 0.0
        for p in design.parts:
            if p.drives is None:
                continue
            motions[p.drives] = (previous.motions[p.drives] if p.name in same
                                 else self.handle_motion(design, p))
            m = motions[p.drives]
            for problem, amount in self._share(("place", p.name), m,
                                               lambda p=p, m=m: self.place_problems(p, m.point)):
                problems.append(problem)
                excess += amount
        sim = None
        if len(motions) < len(self.handles):
            missing = sorted(set(self.handles) - set(motions))
            problems.append(f"no part drives {', '.join(missing)}")
        elif not (feasible_only and problems):
            sim = simulate(self.toy, motions, previous=previous.sim if previous else None)
            problems += [str(x) for x in sim.problems]
            if sim.problems:
                excess += self.ik_excess(sim)
        if feasible_only and problems:
            return Evaluation(design, motions, sim, UNSCORED, {}, None, tuple(problems), excess)
        if previous is not None:
            world = previous.world.copy()
        else:
            world = CollisionWorld(ignored=self.ignored)
            world.set(BOX, self.box_body)
            world.set(TOP, self.top_body)
            for name, body in self.features.items():
                world.set(name, body)
        names = {p.name for p in design.parts}
        for name in list(world.bodies):
            if not is_static(name) and name not in names:
                world.remove(name)
        spans = {}  # world x (lo, hi) of the new parts whose bodies wait for the cost check
        for p in design.parts:
            if p.name in same:
                continue
            body = self._moved(design, p, previous)
            span = p.part.x_span() if body is None and limit < math.inf else None
            if span is not None:
                x = float(design.offset(p)[0])
                spans[p.name] = (span[0] + x, span[1] + x)
                world.remove(p.name)  # the old part's body
            else:
                world.set(p.name, body or self.body(design, p))
        terms = self.terms(design, sim, motions, world, spans)
        # a design the caller rejects on its cost is not tested (nor, with spans, are its new
        # parts' bodies built: their x spans give Eq. 6 to rounding, hence the margin)
        if terms.total > limit + (SPAN_MARGIN * abs(limit) if spans else 0.0):
            return Evaluation(design, motions, sim, terms, {}, world, tuple(problems), excess,
                              tested=False)
        if spans:
            for name in spans:
                world.set(name, self.body(design, design.part(name)))
            if any(world.bodies[n].swept_floats[::3] != s for n, s in spans.items()):
                terms = self.terms(design, sim, motions, world)  # the bodies' own numbers
            if terms.total > limit:
                return Evaluation(design, motions, sim, terms, {}, world, tuple(problems),
                                  excess, tested=False)
        self.place_supports(design, world, self.n_search)
        depths = world.depths(self.untested_pairs(design))
        return Evaluation(design, motions, sim, _collided(terms, depths), depths, world,
                          tuple(problems), excess)

    def place_problems(self, p: PlacedPart, point: np.ndarray) -> tuple[tuple[str, float], ...]:
        """(problem, excess) of the handle's attachment ``point`` of part ``p``: outside its
        region (by the distance to the grown region), off a decomposed parent's hinge axis."""
        out = []
        region = self.handles[p.drives].region
        if not region.contains(point, tol=self.region_tol):
            local = np.abs(region.axes @ (point - region.center)) - region.half
            out.append((f"{p.name}: the handle left the region of {p.drives}",
                        float(np.linalg.norm(np.maximum(local, 0.0)))))
        off = self.off_parent_axis(p.drives, point)
        if off > AXIS_TOL:
            out.append((f"{p.name}: {p.drives} is decomposed, so its handle must sit on its "
                        f"parent's hinge axis ({off:.2f} mm off)", off))
        return tuple(out)

    def place_supports(self, design: Design, world: CollisionWorld, frames: int) -> None:
        """Set each axis' support body (`support_body`) in ``world`` for the x extent its
        parts' bodies span (rounded out to 0.5 mm), reusing the body built for the same axis
        place, extent and axle; an axis without parts has none (the CAD builds no axle)."""
        for a in design.axes:
            name = SUPPORT + a.name
            on = [world.bodies[p.name].swept_floats for p in design.on_axis(a.name)]
            if not on:
                if name in world.bodies:
                    world.remove(name)
                continue
            ext = (math.floor(2 * min(e[0] for e in on)) / 2,
                   math.ceil(2 * max(e[3] for e in on)) / 2)
            d = axle_diameter(design, a.name)
            key = (a.y, a.z, a.x_lo, a.x_hi, ext, d, frames)  # all `support_body` reads of a
            body = self._supports.get(key)
            if body is None:
                if len(self._supports) > 1024:
                    self._supports.clear()
                body = self._supports[key] = support_body(self.toy, a, ext, d, frames)
            if world.bodies.get(name) is not body:
                world.set(name, body)

    def off_parent_axis(self, component: str, point: np.ndarray) -> float:
        """Distance (mm) of a decomposed component's handle from its parent's hinge axis: a
        part driving it from the fixed axle can only follow the turning parent on that axis
        (paper 5.2: motions along and about one line); 0 when that does not apply."""
        if component not in self.toy.options.decompose:
            return 0.0
        joint = self.toy.component(self.toy.component(component).parent).joint
        if joint.type != "hinge":
            return 0.0
        d = point - joint.origin
        return float(np.linalg.norm(d - (d @ joint.axis) * joint.axis))

    def ik_excess(self, sim: Simulation) -> float:
        """Summed over frames: joint values beyond their limits (rad as mm at the box diagonal)
        and handle residuals beyond the IK tolerance, mm."""
        total = 0.0
        for c in self.toy.components:
            if c.joint.limits is None or c.name not in sim.joint_values:
                continue
            lo, hi = c.joint.limits
            q = sim.joint_values[c.name]
            scale = self.toy.box.diagonal if c.joint.type == "hinge" else 1.0
            total += scale * float(np.sum(np.maximum(lo - q, 0) + np.maximum(q - hi, 0)))
        for r in sim.results.values():
            bound = min((x.bound for x in r.problems if x.kind == "unreachable"), default=None)
            if bound is not None:
                total += float(np.sum(np.maximum(r.residuals - bound, 0)))
        return total

    def motion_cost(self, sim: Simulation) -> float:
        """Eq. 5 (`cost.motion_cost`) as the sum of every handle's and component's share, each
        kept for the motion object it was measured on: a component the move left alone keeps
        its simulated motion object (`simulate` reuses it), so its share is not measured again."""
        total = 0.0
        for i, h in enumerate(self.toy.handles):
            m = sim.motions[h.component]
            total += self._share(("handle", i), m, lambda m=m, i=i, h=h: cost.handle_motion_cost(
                np.einsum("nij,j->ni", m.R, h.point) + m.t, self.target_handle[i]))
        for i, c in enumerate(self.toy.components):
            m = sim.motions[c.name]
            total += self._share(c.name, m, lambda m=m, i=i: cost.component_motion_cost(
                m.t, self.t_target[i], m.R, self.R_target[i]))
        return total

    def axis_layout(self, spans: list[tuple[float, float]], a: AxisState) -> float:
        """`cost.axis_layout_cost` of the parts on axis ``a`` spanning world x ``spans``
        ((lo, hi) each, mm)."""
        lo, hi = [s[0] for s in spans], [s[1] for s in spans]
        return cost.axis_layout_cost([(x + y) / 2 for x, y in zip(lo, hi, strict=True)], lo, hi,
                                     (a.x_lo, a.x_hi), self.delta)

    def _share(self, key, of, measure):
        """``measure()`` of ``of`` (a motion object, or a tuple of bodies or axes), remembered
        for the last few such objects of ``key``: what a move left alone is not measured
        again."""
        kept = self._shares.setdefault(key, [])
        for o, value in kept:
            if o is of or (type(o) is tuple and len(o) == len(of)
                           and all(x is y for x, y in zip(o, of, strict=True))):
                return value
        value = measure()
        kept.insert(0, (of, value))
        del kept[SHARES_KEPT:]
        return value

    def terms(self, design: Design, sim: Simulation | None, motions: dict[str, HandleMotion],
              world: CollisionWorld, spans: dict[str, tuple[float, float]] | None = None
              ) -> cost.CostTerms:
        """C_a, C_l and C_t of paper 5.3 (the collision term is `_collided`'s); ``spans``: the
        world x (lo, hi) of parts whose bodies are not in ``world`` (yet)."""
        motion = float("inf") if sim is None else self.motion_cost(sim)
        shift = self._share("shift", design.axes, lambda: np.array(
            [(a.y - self._initial_yz[a.name][0], a.z - self._initial_yz[a.name][1])
             for a in design.axes]))  # (n, 2) the differences of `AxisState.position`s
        per_axis = 0.0
        for a in design.axes:
            on = design.on_axis(a.name)
            if not on:
                continue
            if spans and any(p.name in spans for p in on):
                per_axis += self.axis_layout([spans.get(p.name) or world.bodies[p.name]
                                              .swept_floats[::3] for p in on], a)
                continue
            bodies = tuple(world.bodies[p.name] for p in on)
            per_axis += self._share(("axis", a.name, a.x_lo, a.x_hi), bodies, lambda bodies=bodies,
                                    a=a: self.axis_layout([b.swept_floats[::3] for b in bodies], a))
        handle_shift = np.array([motions[c].point - self.p_star[c] for c in motions]
                                ).reshape(-1, 3)
        layout = cost.layout_cost(shift, per_axis, handle_shift)
        topology = cost.topology_cost([p.type for p in design.parts if p.shares is None])
        return cost.CostTerms(motion, layout, topology)


def _collided(terms: cost.CostTerms, depths: dict[tuple[str, str], float]) -> cost.CostTerms:
    """``terms`` with the soft collision term of the colliding pairs' ``depths``, mm."""
    if not depths:
        return terms
    return cost.CostTerms(terms.motion, terms.layout, terms.topology,
                          cost.collision_cost(list(depths.values())))
