"""Evaluate a design: forward kinematics of every part, IK of the feature chains, the cost terms
of paper 5.3 and the collisions. Results of parts that did not change are reused."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cadtoy.kinematics import HandleMotion, Simulation, simulate
from cadtoy.mechanisms.proxies import Proxy
from cadtoy.spec.model import Toy
from cadtoy.synthesis import cost
from cadtoy.synthesis.collision import Body, CollisionWorld
from cadtoy.synthesis.design import Design, PlacedPart

BOX = "box"  # the collision body of the box's floor and side walls
WALL = 3.0  # mm, the panels' thickness (part_templates.box)
AXIS_TOL = 0.5  # mm a decomposed handle may sit off its parent's hinge axis
SEARCH_FRAMES = 12  # the search tests collisions on 12 to 23 frames (all of a shorter cycle)
UNSCORED = cost.CostTerms(np.inf, np.inf, np.inf)  # a design that breaks a hard constraint


def box_body(toy: Toy, frames: int | None = None) -> Body:
    """The floor and the four side walls as static boxes over ``frames`` (default every frame
    of the toy); the top plate is left out: follower rods, shafts and levers pass through it
    where they drive the features."""
    lo, size = toy.box.min, toy.box.size
    hi = lo + size
    n = toy.frames if frames is None else frames
    slabs = [(lo, np.array([hi[0], lo[1] + WALL, hi[2]]))]
    for axis in (0, 2):
        for side in (0, 1):
            a, b = lo.copy(), hi.copy()
            if side == 0:
                b[axis] = lo[axis] + WALL
            else:
                a[axis] = hi[axis] - WALL
            slabs.append((a, b))
    I = np.broadcast_to(np.eye(3), (n, 3, 3))
    proxies = [Proxy(f"wall-{i}", "box", tuple(b - a), I, np.broadcast_to((a + b) / 2, (n, 3)),
                     static=True) for i, (a, b) in enumerate(slabs)]
    return Body(proxies, np.zeros(3))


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

    @property
    def collisions(self) -> int:
        return len(self.depths)

    @property
    def feasible(self) -> bool:
        """No collision and every chain IK-feasible: the paper's hard constraints."""
        return not self.depths and not self.problems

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
        self.ignored = ignored_pairs
        self.handles = {h.component: h for h in toy.handles}
        self.p_star = {h.component: h.point for h in toy.handles}
        self.target_handle = np.stack([h.target(toy) for h in toy.handles])
        self.box_body = box_body(toy, len(range(0, toy.frames, stride)))
        self.full_box_body = self.box_body if stride == 1 else box_body(toy)
        self.t_target = np.stack([c.motion.t for c in toy.components])
        self.R_target = np.stack([c.motion.R for c in toy.components])
        self._theta: dict[tuple, np.ndarray] = {}

    def theta(self, design: Design, axis: str) -> np.ndarray:
        a = design.axis(axis)
        key = (a.name, a.turns)
        if key not in self._theta:
            self._theta[key] = a.angles(self.times)
        return self._theta[key]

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
        theta = self.theta(design, p.axis)
        if previous is not None and p.name in previous.world.bodies:
            q = previous.design.part(p.name)
            if q.part is p.part and self.theta(previous.design, q.axis) is theta:
                return previous.world.bodies[p.name].moved(design.offset(p))
        return Body(p.part.proxies(theta[::stride or self.stride]), design.offset(p))

    def rescored(self, e: Evaluation) -> Evaluation:
        """``e`` with its collisions and layout cost measured on every frame (its motions and
        IK kept): the check of a design found with ``stride`` > 1."""
        world = CollisionWorld(ignored=self.ignored)
        world.set(BOX, self.full_box_body)
        for p in e.design.parts:
            world.set(p.name, self.body(e.design, p, stride=1))
        depths = world.depths(e.design.merged_pairs | ignored_pairs(self.toy, e.design))
        terms = self.terms(e.design, e.sim, e.motions, depths, world)
        return Evaluation(e.design, e.motions, e.sim, terms, depths, world, e.problems, e.excess)

    def evaluate(self, design: Design, previous: Evaluation | None = None,
                 feasible_only: bool = False) -> Evaluation:
        """Score ``design``, reusing the motions, IK and collision tests of ``previous`` for the
        parts that are the same objects on unmoved axes. With ``feasible_only``, a design that
        breaks a region or IK constraint is returned unscored (infinite terms, no collision
        test, ``world`` None): the caller only wants feasible designs."""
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
            region = self.handles[p.drives].region
            point = motions[p.drives].point
            if not region.contains(point, tol=self.region_tol):
                problems.append(f"{p.name}: the handle left the region of {p.drives}")
                local = np.abs(region.axes @ (point - region.center)) - region.half
                excess += float(np.linalg.norm(np.maximum(local, 0.0)))
            off = self.off_parent_axis(p.drives, point)
            if off > AXIS_TOL:
                problems.append(f"{p.name}: {p.drives} is decomposed, so its handle must "
                                f"sit on its parent's hinge axis ({off:.2f} mm off)")
                excess += off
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
        for name in list(world.bodies):
            if name != BOX and name not in {p.name for p in design.parts}:
                world.remove(name)
        for p in design.parts:
            if p.name not in same:
                world.set(p.name, self.body(design, p, previous))
        depths = world.depths(design.merged_pairs | ignored_pairs(self.toy, design))
        terms = self.terms(design, sim, motions, depths, world)
        return Evaluation(design, motions, sim, terms, depths, world, tuple(problems), excess)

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

    def terms(self, design: Design, sim: Simulation | None, motions: dict[str, HandleMotion],
              depths: dict, world: CollisionWorld) -> cost.CostTerms:
        comps = self.toy.components
        if sim is None:
            motion = float("inf")
        else:
            handle_sim = np.stack([sim.motions[h.component].apply(h.point[None])[:, 0]
                                   for h in self.toy.handles])
            motion = cost.motion_cost(
                handle_sim, self.target_handle,
                np.stack([sim.motions[c.name].t for c in comps]), self.t_target,
                np.stack([sim.motions[c.name].R for c in comps]), self.R_target)
        shift = np.array([a.position - self.initial_axes[a.name] for a in design.axes])
        per_axis = 0.0
        for a in design.axes:
            on = design.on_axis(a.name)
            if not on:
                continue
            ext = np.array([world.bodies[p.name].swept[:, 0] for p in on])
            per_axis += cost.axis_layout_cost(ext.mean(1), ext[:, 0], ext[:, 1],
                                              (a.x_lo, a.x_hi), self.delta)
        handle_shift = np.array([motions[c].point - self.p_star[c] for c in motions]
                                ).reshape(-1, 3)
        layout = cost.layout_cost(shift, per_axis, handle_shift)
        topology = cost.topology_cost([p.type for p in design.parts if p.shares is None])
        return cost.CostTerms(motion, layout, topology,
                              cost.collision_cost(list(depths.values())))
