"""The annealer's starting point (paper 5.2): driving axes from the target analysis, the best
fitting part for every handle, belt-pulleys between split axes, and motion decomposition."""

from __future__ import annotations

import dataclasses
import itertools
from collections import Counter
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from cadtoy.analysis import Analysis, analyze_toy
from cadtoy.kinematics import decompose, needs_decomposition, slot_drive, target_motion
from cadtoy.mechanisms.base import FAB, Part
from cadtoy.mechanisms.fitting import BAD, FitResult, candidates_for, fit_part
from cadtoy.spec.model import Handle, Toy
from cadtoy.synthesis.collision import Body, pair_depth, proxy_aabbs
from cadtoy.synthesis.design import AxisState, Design, PlacedPart
from cadtoy.synthesis.evaluate import COLLAR_W, WALL, box_body, top_body

TRAIN_SETBACK = 15.0  # mm from the front hand's hinge back to the gear train's front layer
TRAIN_FACE = 6.0  # mm face width of a train gear's collision proxy
CLASH_PENALTY = 0.01  # of the box diagonal, added to the rms of a fit that hits the box
SETTLE_RMS = 0.005  # of the box diagonal: how much worse a start's fit may get to fit the box
SETTLE_WEIGHTS = (1.0, 3.0, 10.0)  # penalties per mm² a proxy pokes out of the box (vs error mm²)
SETTLE_EVALS = 400  # nlopt evaluations of one settle, at most
SETTLE_FTOL = 1e-4  # a settle stops when a step gains less than this of its cost
REFIT_FRAMES = 25  # at most about this many frames enter a refit (a settle, a proposal's)
BELT_END = 8.0  # mm from the end of the shared stretch of two axes to the belt's plane: a
# box wall (3), half the widest pulley (3.9) and 1 mm clearance
BELT_REACH = 30.0  # mm a driven axis may be lengthened to give its belt room beside its parts
MOUNT_SHIFTS = (0.0, -0.1, 0.1, -0.2, 0.2)  # of the box length, tried in this order
AXLE_REACH = 5.0  # mm beyond an axis' x range where a handle counts as over its axle
BELT_ROOM = 4.0  # mm kept round a belt's pulleys and run from what does not turn with it
PLATE_GAP = 1.0  # mm a stacked axis is lowered by beyond what its start part pokes into the plate
LOWER_ROUNDS = 3  # an axis is lowered (and its parts refitted) at most this often
SLOT_DRIVES = {"linear_y": np.array([0.0, 1.0, 0.0]), "linear_z": np.array([0.0, 0.0, 1.0])}


@dataclass(frozen=True, eq=False)
class Initial:
    """The start of the search: the toy (decomposition may add handles and ``options.decompose``
    entries), its analysis, the design, every handle's part target and fit, and warnings."""

    toy: Toy
    analysis: Analysis
    design: Design
    targets: dict[str, np.ndarray]  # component -> (N, 3) target of its part's handle
    categories: dict[str, str]  # component -> motion category its part makes
    fits: dict[str, FitResult]
    warnings: tuple[str, ...]


def axes_from(analysis: Analysis) -> tuple[AxisState, ...]:
    return tuple(AxisState(a.name, a.y, a.z, a.x_lo, a.x_hi, Fraction(a.k or 1), a.main,
                           a.parent) for a in analysis.axes)


def part_target(toy: Toy, handle: Handle, point: np.ndarray) -> np.ndarray:
    """(N, 3) trajectory of ``point`` (frame 0) carried by the handle component's target motion:
    world, or the parent's frame-0 coordinates for a decomposed component."""
    return target_motion(toy, handle).apply(np.asarray(point, float)[None])[:, 0]


def _options(toy: Toy, handle: Handle, analysis: Analysis) -> list[tuple[str, np.ndarray]]:
    """(category, target (N, 3)) pairs the handle's part may be fitted to."""
    h = analysis.handle(handle.name)
    if handle.connection == "slotted":
        out = []
        for category, direction in SLOT_DRIVES.items():
            try:
                out.append((category, slot_drive(toy, handle.component, direction)))
            except ValueError:
                continue
        return out
    point = handle.point + (h.offset if h.offset is not None else 0.0)
    category = h.category if h.category in _categories() else h.nearest
    if category is None:  # a static handle: any linear part standing still will do
        category = "linear_y"
    return [(category, part_target(toy, handle, point))]


def _categories() -> tuple[str, ...]:
    from cadtoy.mechanisms.fitting import CANDIDATES

    return tuple(CANDIDATES)


def fit_handle(toy: Toy, handle: Handle, axis: AxisState, options: list[tuple[str, np.ndarray]],
               rng: np.random.Generator) -> tuple[str, np.ndarray, float, FitResult] | None:
    """The best (category, target, mount x, fit) over the handle's candidate parts: feasible
    first, then attached inside the handle's region, then the smallest error, a part that hits
    the box's floor or walls counting as ``CLASH_PENALTY`` of the box diagonal worse (the
    annealer can often move it clear). A fit that pokes out of the box (or into the top plate)
    is replaced by a twin making the same motion in another layout (``twins``) that pokes out
    less; the one chosen, if it still pokes out, is refitted into the box (`settle_in_box`)."""
    theta = axis.angles(toy.times)
    good = 1e-3 * toy.box.diagonal
    box, top = box_body(toy), top_body(toy)
    offset = np.array([0.0, axis.y, axis.z])
    best = None
    for category, target in options:
        centre = float(target[:, 0].mean())
        for part_type, follower in candidates_for(category):
            if part_type not in toy.options.parts:
                continue
            # mount under the handle first (the nearest point of the axis when the handle
            # lies beyond its end); a part whose output sits off its mount (a gear system's
            # turntable beside its bevel pair) also tries mounts along the axis
            mounts = [centre + shift * toy.box.size[0] for shift in MOUNT_SHIFTS]
            mounts[0] = float(np.clip(mounts[0], axis.x_lo, axis.x_hi))
            first = None  # (mount x, fit) of the first feasible fit
            for s in dict.fromkeys(m for m in mounts if axis.x_lo <= m <= axis.x_hi):
                local = target - np.array([s, axis.y, axis.z])
                fit = None if first is None else shifted_fit(first[1], first[0] - s, local,
                                                             theta, toy.box.size)
                if fit is None:
                    try:
                        fit = fit_part(part_type, follower, local, theta, toy.box.size, rng)
                    except ValueError:
                        continue
                    if first is None and fit.feasible:
                        first = (s, fit)
                mount = offset + [s, 0, 0]
                fit, depth = _fitting_twin(fit, local, theta, mount, toy, box, top)
                clash = depth[0] > 0
                outside = not handle.region.contains(fit.part.handle(theta[:1])[0] + mount,
                                                     tol=0.01 * toy.box.diagonal)
                # errors below ``good`` tie, and a tie keeps the earlier mount
                key = (not fit.feasible, outside,
                       max(fit.rms_mm, good) + clash * CLASH_PENALTY * toy.box.diagonal)
                if best is None or key < best[0]:
                    best = (key, (category, target, s, fit), (local, mount, depth))
                if fit.feasible and not clash and not outside and fit.rms_mm <= good:
                    break
    if best is None:
        return None
    (category, target, s, fit), (local, mount, depth) = best[1], best[2]
    if sum(depth):  # still poking out: refit it into the box where the error allows
        fit = _settled(fit, local, theta, mount, toy, box, top, depth)
    return category, target, s, fit


def _stacked(analysis: Analysis) -> set[str]:
    """The axes of z clusters split by period: their heights are the analysis' stacking, a
    spacing apart in the box's upper half (the top one a spacing under the box's top: 17 mm
    under construction-site's plate), which knows nothing of the parts, so `initialize` lowers
    one whose start part pokes into the top plate. (Every other axis is at half the box
    height, as paper 5.2 puts it; the annealer takes out what a start part of its pokes.)"""
    count = Counter(a.cluster for a in analysis.axes)
    return {a.name for a in analysis.axes if count[a.cluster] > 1}


def _belted(axes: tuple[AxisState, ...], name: str, stacked: set[str]) -> tuple[str, ...]:
    """Axis ``name`` and the ``stacked`` axes belted to it, directly or through one another,
    in ``axes`` order: lowered together, their belts keep their lengths (and so their
    ratios)."""
    group, grown = {name}, True
    while grown:
        more = {a.name for a in axes if a.name in stacked and (a.parent in group or any(
            b.name in group and b.parent == a.name for b in axes))}
        grown = not more <= group
        group |= more
    return tuple(a.name for a in axes if a.name in group)


def _dropped(drops: dict[tuple[str, tuple[str, ...]], list[float]], name: str) -> float:
    """mm axis ``name`` was lowered by, with every group it is in."""
    return sum(sum(mm) for (_, group), mm in drops.items() if name in group)


def _keeps_belts(axes: tuple[AxisState, ...], names: tuple[str, ...], drop: float, inexact: int,
                 box) -> bool:
    """Whether the belts of ``axes`` (before `belts`) still give as many axes their exact
    speeds with the axes ``names`` ``drop`` mm lower (``inexact``: the belts' warnings
    before)."""
    lowered = tuple(dataclasses.replace(a, y=a.y - drop) if a.name in names else a
                    for a in axes)
    return len(belts(lowered, belt_room(box))[2]) <= inexact


def _lowering(toy: Toy, part: Part, axis: AxisState, rounds: int) -> float:
    """mm to lower ``axis`` by so that its start ``part`` keeps ``PLATE_GAP`` under the top
    plate with what must stay below it (its rods and links pass the plate); 0 when it does
    already, after ``LOWER_ROUNDS`` lowerings, or where the axle would come within its collar of
    the floor."""
    from cadtoy.synthesis.evaluate import THROUGH_TOP

    if rounds >= LOWER_ROUNDS:
        return 0.0
    plate = float(toy.box.max[1] - axis.y)
    proxies = [p for p in part.placed_proxies(axis.angles(toy.times), plate)
               if p.name not in THROUGH_TOP]
    if not proxies:
        return 0.0
    top = float(proxy_aabbs(proxies)[:, :, 1, 1].max()) + axis.y
    excess = top - (float(toy.box.max[1]) - WALL)
    if excess <= 0.0:
        return 0.0
    drop = excess + PLATE_GAP
    lowest = float(toy.box.min[1]) + WALL + COLLAR_W  # the axle's collar stays off the floor
    return drop if axis.y - drop >= lowest else 0.0


def shifted_fit(fit: FitResult, dx: float, local: np.ndarray, theta: np.ndarray,
                box_size) -> FitResult | None:
    """``fit`` for a mount ``dx`` mm further along the axis: the same part with its handle's
    x offset ``ox`` moved by ``dx`` (every other parameter, so the motion, unchanged), when the
    part has one, it stays in bounds and feasible, and the handle moves exactly so; None
    otherwise (fit afresh)."""
    part = fit.part
    names = part.names()
    if "ox" not in names:
        return None
    i = names.index("ox")
    v = part.vector()
    v[i] += dx
    spec = part.param_specs(box_size)[i]
    if not spec.lo <= v[i] <= spec.hi:
        return None
    moved = part.with_vector(v)
    handle = moved.handle(theta)
    if moved.violations() or not np.allclose(handle - [dx, 0.0, 0.0], part.handle(theta),
                                             rtol=0, atol=1e-9):
        return None
    rms = float(np.sqrt(((handle - local) ** 2).sum(1).mean()))
    return dataclasses.replace(fit, part=moved, rms_mm=rms, evaluations=0,
                               stop=f"{fit.stop}, shifted {dx:+.1f} mm")


def _fitting_twin(fit: FitResult, local: np.ndarray, theta: np.ndarray, mount: np.ndarray,
                  toy: Toy, box: Body, top: Body) -> tuple[FitResult, tuple[float, float]]:
    """``fit``, or the feasible twin of its part (the same motion within its error, another
    layout) that pokes least out of the box and into the top plate, and its (box, plate)
    depths, mm."""

    def depth(part):
        body = Body(part.proxies(theta), mount)
        return pair_depth(body, box), pair_depth(body, top)

    d = depth(fit.part)
    if not sum(d):
        return fit, d
    for twin in getattr(fit.part, "twins", lambda _: [])(toy.box.size):
        rms = float(np.sqrt(((twin.handle(theta) - local) ** 2).sum(1).mean()))
        if twin.violations() or rms > fit.rms_mm + 1e-3 * toy.box.diagonal:
            continue
        dt = depth(twin)
        if sum(dt) < sum(d):
            fit, d = dataclasses.replace(fit, part=twin, rms_mm=rms), dt
    return fit, d


def _settled(fit: FitResult, local: np.ndarray, theta: np.ndarray, mount: np.ndarray,
             toy: Toy, box: Body, top: Body, d: tuple[float, float]) -> FitResult:
    """``fit`` or the `settle_in_box` refit (one per penalty weight in ``SETTLE_WEIGHTS``: the
    optimiser's end is sensitive to it) that pokes out of the box least, by less than ``d``
    (box, plate depths before), with its error grown by at most ``SETTLE_RMS`` of the
    diagonal."""
    best, key = fit, (sum(d), fit.rms_mm)
    for weight in SETTLE_WEIGHTS:
        inside = settle_in_box(fit.part, local, theta, mount, toy, weight)
        rms = float(np.sqrt(((inside.handle(theta) - local) ** 2).sum(1).mean()))
        if rms > fit.rms_mm + SETTLE_RMS * toy.box.diagonal:
            continue
        body = Body(inside.proxies(theta), mount)
        k = (pair_depth(body, box) + pair_depth(body, top), rms)
        if k < key:
            best, key = dataclasses.replace(fit, part=inside, rms_mm=rms), k
    return best


def settle_in_box(part: Part, local: np.ndarray, theta: np.ndarray, mount: np.ndarray,
                  toy: Toy, weight: float, evals: int = SETTLE_EVALS) -> Part:
    """``part`` refitted (nlopt LN_BOBYQA from its parameters) to its handle target ``local``
    (N, 3) with how far its proxies' boxes poke out of the box's interior (the floor, the
    walls, and the top plate for what must stay under it) as a penalty, ``weight`` per mm²
    against the squared handle error: the start's parts then need not be untangled from the
    box by the annealer. mm, rad."""
    import nlopt

    from cadtoy.synthesis.evaluate import THROUGH_TOP

    inner_lo = toy.box.min + WALL
    inner_hi = toy.box.min + toy.box.size - WALL
    specs = part.param_specs(toy.box.size)[:len(part.names())]
    lo, hi = np.array([sp.lo for sp in specs]), np.array([sp.hi for sp in specs])
    v0 = np.clip(part.vector(), lo, hi)
    step = max(1, len(theta) // REFIT_FRAMES)
    th, goal = theta[::step], local[::step]

    def cost(v, grad):
        try:
            q = part.with_vector(v)
        except ValueError:
            return BAD
        if q.violations():
            return BAD
        err = float(((q.handle(th) - goal) ** 2).sum(1).mean())
        proxies = q.proxies(th)
        aabb = proxy_aabbs(proxies) + mount  # (P, N, 2, 3)
        low = np.maximum(inner_lo - aabb[:, :, 0], 0.0)
        high = np.maximum(aabb[:, :, 1] - inner_hi, 0.0)
        # what passes the top plate's guides and cut-outs may reach above it
        high[[p.name in THROUGH_TOP for p in proxies], :, 1] = 0.0
        return err + weight * float((low * low).sum() + (high * high).sum()) / len(th)

    opt = nlopt.opt(nlopt.LN_BOBYQA, len(v0))
    opt.set_lower_bounds(lo)
    opt.set_upper_bounds(hi)
    opt.set_min_objective(cost)
    opt.set_maxeval(evals)
    opt.set_ftol_rel(SETTLE_FTOL)
    nlopt.srand(0)
    try:
        v = opt.optimize(v0)
    except (nlopt.RoundoffLimited, ValueError):
        return part
    return part.with_vector(v) if cost(v, None) < cost(v0, None) else part


def default_axis(toy: Toy) -> AxisState:
    """A main axis through the middle of the box, for a toy whose handles all hang from a gear
    train (the analysis then has no handle to place axes by)."""
    lo, size = toy.box.min, toy.box.size
    return AxisState("axis-1", float(lo[1] + size[1] / 2), float(lo[2] + size[2] / 2),
                     float(lo[0]), float(lo[0] + size[0]), Fraction(1), main=True)


def train_speed(toy: Toy, main: AxisState) -> int:
    """Turns per cycle of the main axis carrying a gear train: its own speed when other parts
    set it, else the fastest driven component's (the train then only reduces)."""
    others = {h.component for h in toy.handles} - {n for n, _ in toy.gear_train.driven}
    return int(main.turns) if others else max(abs(k) for _, k in toy.gear_train.driven)


def train_parts(toy: Toy, main: AxisState, rng: np.random.Generator) -> list[PlacedPart]:
    """Solve the spec's gear train (paper Figure 8) on the main axis: one part per driven
    component, turning it at exactly its requested speed by tooth counts."""
    from cadtoy.mechanisms.train_hand import TrainHand
    from cadtoy.synthesis.gear_train import solve_gear_train

    train = toy.gear_train
    hinge_x = {n: int(np.sign(toy.component(n).joint.axis[0]) or 1) for n, _ in train.driven}
    front = min(toy.component(n).joint.origin[0] for n, _ in train.driven) - TRAIN_SETBACK
    inside = np.array([0.0, WALL, WALL])  # keep the gears off the floor, front and back walls
    result = solve_gear_train(train, main.position, int(main.turns), toy.box.min + inside,
                              toy.box.size - 2 * inside, rng, hinge_x=hinge_x, x_front=front)
    if not result.feasible:
        raise ValueError(f"gear_train: no layout found ({'; '.join(result.problems)})")
    origin = np.array([0.0, main.y, main.z])
    out = []
    for i, (name, _) in enumerate(train.driven):
        comp = toy.component(name)
        handle = next(h for h in toy.handles if h.component == name)
        s = float(comp.joint.origin[0])
        local = origin + [s, 0.0, 0.0]
        gears = tuple((g.x - s, g.centre[0] - main.y, g.centre[1] - main.z, g.tip_radius,
                       TRAIN_FACE, g.teeth, g.module, g.shift, g.phase, g.turns / main.turns)
                      for g in result.gears) if i == 0 else ()
        part = TrainHand(centre=tuple(np.asarray(train.center, float) - local[1:]),
                         axis_sign=hinge_x[name], ratio=result.turns(name) / main.turns,
                         point=tuple(handle.point - local), gears=gears)
        out.append(PlacedPart(f"gear_train-{i + 1}", part, main.name, s, drives=name))
    return out


def keep_previous(init: Initial, previous: Design, tol: float) -> Initial:
    """Motion editing (paper Figure 10): start from a previous design where it still fits. A
    previous part is kept for a handle when it drives the same component from an axis turning at
    the same speed and, put in place of the fresh one, moves that component within ``tol`` mm
    rms of its new target (the TOYSPEC measure, through the feature chains)."""
    from cadtoy.synthesis.evaluate import Evaluator

    design = init.design
    evaluator = Evaluator(init.toy, {a.name: a.position for a in design.axes})
    kept = []
    for p in previous.parts:
        if p.drives is None or p.drives not in init.targets:
            continue
        fresh = next(q for q in design.parts if q.drives == p.drives)
        try:
            same_speed = previous.axis(p.axis).turns == design.axis(fresh.axis).turns
        except KeyError:
            continue
        if not same_speed:
            continue
        trial = design.with_part(fresh.replace(part=p.part, s=p.s))
        sim = evaluator.evaluate(trial).sim
        if sim is not None and sim.feasible and sim.errors()[p.drives].rms_error_mm <= tol:
            design = trial
            kept.append(p.drives)
    note = (f"motion edit: kept the previous parts driving {', '.join(kept)}" if kept
            else "motion edit: no previous part fits the new motions")
    return dataclasses.replace(init, design=design, warnings=init.warnings + (note,))


def initialize(toy: Toy, rng: np.random.Generator) -> Initial:
    """Analyse, build axes, fit a part to every handle; decompose chains whose single part fits
    worse than N·δ_f (paper 5.2) and start again on the decomposed toy."""
    warnings: list[str] = []
    drops: dict[tuple[str, tuple[str, ...]], list[float]] = {}  # (axis, with it) -> mm, per round
    fitted: dict[tuple[str, AxisState], tuple | None] = {}  # `fit_handle` by component, axis
    while True:
        trained = frozenset(n for n, _ in toy.gear_train.driven) if toy.gear_train else frozenset()
        analysis = analyze_toy(toy, trained)
        axes = restack(reparent(axes_from(analysis), toy.box), analysis) or (default_axis(toy),)
        planned = tuple(dataclasses.replace(a, y=a.y - _dropped(drops, a.name)) for a in axes)
        stacked = _stacked(analysis)
        axes, transmission, belt_warnings = belts(planned, belt_room(toy.box))
        main = next(a for a in axes if a.main)
        parts, targets, cats, fits = [], {}, {}, {}
        if toy.gear_train is not None:
            main = dataclasses.replace(main, turns=Fraction(train_speed(toy, main)))
            axes = tuple(main if a.main else a for a in axes)
            parts += train_parts(toy, main, rng)
            cats.update({c: "gear_train" for c in trained})
        redo, lowered, unfit = None, False, []
        for handle in (h for h in toy.handles if h.component not in trained):
            a_an = analysis.axis_of(handle.name)
            axis = next(a for a in axes if a.name == a_an.name) if a_an is not None else main
            key = (handle.component, axis)  # a lowering refits only the lowered axes' handles
            if key not in fitted:
                fitted[key] = fit_handle(toy, handle, axis, _options(toy, handle, analysis), rng)
            found = fitted[key]
            if found is None:
                raise ValueError(f"{handle.component}: no allowed part type can make its motion "
                                 f"(options.parts = {list(toy.options.parts)})")
            category, target, s, fit = found
            sqrt_e = fit.rms_mm * np.sqrt(toy.frames)
            if (handle.component not in toy.options.decompose
                    and needs_decomposition(sqrt_e, toy, handle.component)):
                redo = handle.component
                break
            if axis.name in stacked:
                group = _belted(planned, axis.name, stacked)
                drop = _lowering(toy, fit.part, axis, len(drops.get((axis.name, group), ())))
                if drop and _keeps_belts(planned, group, drop, len(belt_warnings), toy.box):
                    drops.setdefault((axis.name, group), []).append(drop)
                    lowered = True  # again: the lowered axes' handles are fitted afresh
                    break
            if not fit.feasible:
                unfit.append(f"{handle.component}: the best part ({fit.part.TYPE}) breaks "
                             f"its constraints: {'; '.join(fit.violations)}")
            n = sum(p.type == fit.part.TYPE for p in parts) + 1
            parts.append(PlacedPart(f"{fit.part.TYPE}-{n}", fit.part, axis.name, s,
                                    drives=handle.component))
            targets[handle.component], cats[handle.component] = target, category
            fits[handle.component] = fit
        if lowered:
            continue
        if redo is None:
            warnings += unfit
            break
        warnings.append(f"{redo}: one part cannot make its motion, so it is decomposed into its "
                        "parent's motion and its own relative to the parent")
        toy = decompose(toy, redo).toy
        fitted.clear()  # a new analysis: its axes start where it puts them
        drops.clear()
    design = place_belts(Design(axes, tuple(parts) + transmission))
    warnings += belt_warnings
    for (name, group), mm in drops.items():
        also = [n for n in group if n != name]
        warnings.append(f"{', '.join((name, *also))}: lowered {sum(mm):.1f} mm so that the "
                        f"parts of {name} fit under the top plate"
                        + (f" ({', '.join(also)} with it, for the belts)" if also else ""))
    return Initial(toy, analysis, design, targets, cats, fits, tuple(warnings))


def place_belts(design: Design) -> Design:
    """Slide each belt-pulley along the stretch its two axes share to where it keeps farthest
    (in x) from what it could hit: the other parts on those axes, the x range of any other axis
    whose axle runs through the belt's plane within reach of its pulleys and run (the start
    the annealer would otherwise have to untangle)."""
    for belt in [p for p in design.parts if p.to_axis is not None]:
        a, b = design.axis(belt.axis), design.axis(belt.to_axis)
        lo, hi = max(a.x_lo, b.x_lo) + BELT_END, min(a.x_hi, b.x_hi) - BELT_END
        others = [p for p in design.parts if p is not belt
                  and {p.axis, p.to_axis} & {belt.axis, belt.to_axis}]
        spans = [np.array(p.part.x_extent()) + p.s for p in others]
        spans += [np.array([c.x_lo, c.x_hi]) for c in design.axes
                  if c.name not in (a.name, b.name) and _crosses(belt.part, a, b, c)]
        spans = np.array(spans).reshape(-1, 2)
        own = np.array(belt.part.x_extent())
        xs = np.linspace(lo, hi, max(2, int((hi - lo) / 2.0) + 1)) if hi > lo else [belt.s]
        gaps = [np.maximum(spans[:, 0] - (x + own[1]), (x + own[0]) - spans[:, 1]).min()
                for x in xs]
        best = xs[int(np.argmax(gaps))]
        if max(gaps) < FAB.clearance:  # no room on the shared stretch: lengthen the driven axis
            design, best = _beside(design, belt, spans, own, best)
        design = design.with_part(belt.replace(s=float(best)))
    return design


def _beside(design: Design, belt: PlacedPart, spans: np.ndarray, own: np.ndarray,
            best: float) -> tuple[Design, float]:
    """Where ``belt`` clears ``spans`` (k, 2) world x by ``FAB.clearance`` if its driven axis
    is lengthened (by at most ``BELT_REACH``) while the belt stays in its driving axis' range:
    the least lengthening, then the widest gap. Returns (design with the axis lengthened, belt
    x); ``best`` is kept when there is no such place."""
    a, b = design.axis(belt.axis), design.axis(belt.to_axis)
    xs = np.arange(a.x_lo + BELT_END, a.x_hi - BELT_END + 1e-9, 1.0)
    gaps = np.maximum(spans[None, :, 0] - (xs[:, None] + own[1]),
                      (xs[:, None] + own[0]) - spans[None, :, 1]).min(1)
    longer = np.maximum.reduce([np.zeros_like(xs), b.x_lo - (xs - BELT_END),
                                xs + BELT_END - b.x_hi])
    ok = (gaps >= FAB.clearance) & (longer <= BELT_REACH)
    if not ok.any():
        return design, best
    k = min(np.flatnonzero(ok), key=lambda k: (longer[k], -gaps[k]))
    x = float(xs[k])
    axis = dataclasses.replace(b, x_lo=min(b.x_lo, x - BELT_END), x_hi=max(b.x_hi, x + BELT_END))
    return design.with_axis(axis), x


def _crosses(belt, a: AxisState, b: AxisState, c: AxisState) -> bool:
    """True when axis ``c``'s axle (and collar) passes within reach of the pulleys and run of
    ``belt`` from axis ``a`` to ``b`` in their yz plane."""
    p, q, m = a.position, b.position, c.position
    t = float(np.clip((m - p) @ (q - p) / max(float((q - p) @ (q - p)), 1e-9), 0.0, 1.0))
    reach = max(belt.d1, belt.d2) / 2 + BELT_ROOM + COLLAR_W
    return float(np.linalg.norm(m - (p + t * (q - p)))) < reach


def belt_room(box) -> tuple[float, float]:
    """(y lo, y hi) the belts' pulleys must stay between: the floor's top, the top plate's
    underside, mm."""
    return float(box.min[1]) + WALL, float(box.max[1]) - WALL


def reparent(axes: tuple[AxisState, ...], box) -> tuple[AxisState, ...]:
    """Drive each belt-driven axis that does not meet its parent in x from an earlier axis it
    does meet (the main axis spans the box, so there is one), rather than stretching it over
    the parent's range, where its axle would run through other parts: the exact printable
    speed ratio first, then the nearest; only one whose belt's pulleys fit ``box``'s height."""
    from cadtoy.mechanisms.belt_pulley import BeltPulley

    room = belt_room(box)
    out = list(axes)
    for i, a in enumerate(out):
        if a.parent is None:
            continue
        parent = next(p for p in out if p.name == a.parent)
        if _overlap(a, parent) >= 2 * BELT_END:
            continue
        belts = {p.name: BeltPulley.for_ratio(a.turns / p.turns, p.position, a.position, room)
                 for p in out[:i] if _overlap(a, p) >= 2 * BELT_END}
        # both pulleys between the floor and the top plate
        meet = [p for p in out[:i] if p.name in belts and not belts[p.name].outside(
            p.y, a.y, room)]
        if meet:
            best = min(meet, key=lambda p, a=a, belts=belts: (
                belts[p.name].ratio != a.turns / p.turns,
                float(np.linalg.norm(p.position - a.position))))
            out[i] = dataclasses.replace(a, parent=best.name)
    return tuple(out)


def _overlap(a: AxisState, b: AxisState) -> float:
    return min(a.x_hi, b.x_hi) - max(a.x_lo, b.x_lo)


def _blocked(group: list[AxisState], ys, xs: dict[str, list[float]]) -> int:
    """How many handles of ``group``'s axes, at heights ``ys``, sit over a higher axis' axle."""
    n = 0
    for (a, ya), (b, yb) in itertools.permutations(zip(group, ys, strict=True), 2):
        if ya < yb:
            n += sum(b.x_lo - AXLE_REACH <= x <= b.x_hi + AXLE_REACH for x in xs.get(a.name, ()))
    return n


def restack(axes: tuple[AxisState, ...], analysis: Analysis) -> tuple[AxisState, ...]:
    """Reorder the heights of the axes one z cluster was split into (paper 5.2 stacks them by
    period) so that as few handles as possible sit over the axle of an axis above their own
    (a follower rod from below would run through it); ties keep the most axes where they
    were, then the analysis' order."""
    cluster = {a.name: a.cluster for a in analysis.axes}
    xs = {a.name: [float(analysis.handle(h).center[0]) for h in a.handles]
          for a in analysis.axes}
    out = {a.name: a for a in axes}
    for c in sorted({cluster.get(a.name) for a in axes} - {None}):
        group = [a for a in axes if cluster.get(a.name) == c]
        if len(group) < 2 or len(group) > 5:
            continue
        levels = [a.y for a in group]
        best = min(itertools.permutations(levels),
                   key=lambda ys, group=group: (_blocked(group, ys, xs),
                                                sum(y != a.y for y, a in zip(ys, group,
                                                                             strict=True))))
        for a, y in zip(group, best, strict=True):
            out[a.name] = dataclasses.replace(a, y=float(y))
    return tuple(out[a.name] for a in axes)


def belts(axes: tuple[AxisState, ...], room: tuple[float, float]
          ) -> tuple[tuple[AxisState, ...], tuple[PlacedPart, ...], list[str]]:
    """A belt-pulley from each belt-driven axis's parent to it (paper 5.2), near one end of
    the stretch where both axes run (a driven axis that does not reach its parent's
    x range is extended into it). The axes come back with those extents and the turns the belts
    really give (the nearest printable pulley pair when the ratio is not exact, with a
    warning). ``room``: the heights the pulleys stay between (`belt_room`)."""
    from cadtoy.mechanisms.belt_pulley import BeltPulley

    out, turns, warnings = [], {a.name: a.turns for a in axes}, []
    axes = list(axes)
    for i, a in enumerate(axes):  # parents come before their children
        if a.parent is None:
            continue
        parent = next(p for p in axes if p.name == a.parent)
        lo, hi = max(a.x_lo, parent.x_lo), min(a.x_hi, parent.x_hi)
        if hi - lo < 2 * BELT_END:  # the axes do not meet in x: extend the driven one
            if a.x_hi < parent.x_hi:
                a = dataclasses.replace(a, x_hi=parent.x_lo + 2 * BELT_END)
            else:
                a = dataclasses.replace(a, x_lo=parent.x_hi - 2 * BELT_END)
            axes[i] = a
            lo, hi = max(a.x_lo, parent.x_lo), min(a.x_hi, parent.x_hi)
        pulley = BeltPulley.for_ratio(a.turns / parent.turns, parent.position, a.position, room)
        turns[a.name] = turns[parent.name] * pulley.ratio
        if turns[a.name] != a.turns:
            warnings.append(f"{a.name}: no printable pulley pair gives {a.turns / parent.turns}"
                            f" between axes {pulley.dist:.0f} mm apart; it turns "
                            f"{turns[a.name]} times per cycle instead of {a.turns} (a taller box "
                            "gives the belt room)")
        x = lo + BELT_END if abs(lo - a.x_lo) < 1e-6 else hi - BELT_END
        out.append(PlacedPart(f"belt_pulley-{len(out) + 1}", pulley, parent.name, float(x),
                              to_axis=a.name))
    axes = tuple(dataclasses.replace(a, turns=turns[a.name]) for a in axes)
    return axes, tuple(out), warnings

