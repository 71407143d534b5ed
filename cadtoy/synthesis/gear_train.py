"""Gear-train synthesis for the ``gear_train:`` extension: the paper's long chains (section 6,
"Long Chains", Figure 8: the clock's 9-gear chain from the crank to the hour and minute hands).

Every gear turns on an axle parallel to x, so the train is a layout of circles in the yz plane,
stacked in x on integer layers. The topology follows from the request (docs/gear_train.md, "How
cadtoy lays out the train"):

- drive chain: G1 on the main axis -> idlers I1, I2, ... -> B at ``center`` (the fastest driven
  component's gear). When the mesh count would turn B the wrong way, one idler shaft carries a
  compound pair (``I<j>a`` meshing the gear before it, ``I<j>b`` the gear after it), which
  keeps the gear count and removes one reversal;
- motion work (two driven components): pinion E on B's shaft -> wheel F; pinion G on F's shaft
  (the arbor) -> wheel A at ``center`` on a tube round B's shaft, with z_E + z_F = z_G + z_A so
  that both pairs have the same centre distance.

Tooth counts are integers chosen from exact enumerations, so every driven component's turns per
cycle is an exact ``Fraction``; a move never leaves that set. Positions are solved, never
fitted: the drive chain is parameterised by the absolute directions of its shafts and closed at
B by a two-circle intersection, and the arbor by its direction from ``center``, so every meshing
pair sits exactly at m (z1 + z2) / 2 + backlash. Simulated annealing (the paper: pick a gear,
sample a new radius or position, constrained sampling to keep contact) minimises the squared
distances of the free gear centres to the designer's stroke, under hard no-overlap and
inside-the-region constraints. numpy only; the same ``rng`` state gives the same train.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from cadtoy.mechanisms.base import FAB, undercut_free
from cadtoy.mechanisms.gear import gear_train_ratio
from cadtoy.spec.gear_train import GearTrain

BACKLASH = 0.2  # mm added to every mesh's centre distance (DESIGN.md section 4)
MIN_TEETH = FAB.min_teeth  # 18: fewest teeth without undercut at 20 degrees, no shift
MIN_SHIFTED_TEETH = 12  # motion-work pinions may go this low, with a profile shift
MAX_TEETH = 100
FACE = FAB.plate  # gear thickness along x, mm
LAYER_PITCH = FACE + FAB.clearance  # x step between layers, mm
PLATE_ROOM = FAB.plate + FAB.clearance  # extra x gap between motion work and drive chain
CLEAR = FAB.clearance  # between non-meshing gears and from a gear to the region's edge, mm
SHAFT_KEEP = FAB.hub  # radius kept free round a shaft that passes another gear's layer, mm
T0, T1 = 300.0, 0.01  # temperature (cost units), geometric from T0 to T1 over each run
RESTARTS = 2  # independent runs from fresh rough starts, sharing the iterations
W_SHIFT = 1.0  # cost per module of profile shift (prefers unshifted pinions)
W_VIOLATION = 100.0  # cost per mm of overlap while escaping an infeasible start
INIT_TRIES = 64
TEETH_STEP = 3.0  # typical tooth-count change of one move
SIGMA0, SIGMA_MIN = 0.6, 0.02  # rad: angle step at T0, and its floor
JUMP = 0.1  # share of position moves that sample a direction afresh
VIOLATION_TOL = 1e-9  # mm: total overlap below this is rounding, not a collision


@dataclass(frozen=True, eq=False)
class TrainGear:
    """One gear of a solved train (mm, rad; about +x).

    Attributes:
        name: G1, I1 (I2a / I2b for a compound idler), B, E, F, G, A.
        role: "crank", "idler", "output", "pinion" (E, G) or "wheel" (F).
        teeth: integer tooth count.
        module: mm; pitch radius = module x teeth / 2.
        shift: profile shift in modules (0 unless a pinion has fewer than 18 teeth; its mate
            carries the opposite shift, so the centre distance is unchanged).
        centre: (2,) [y, z] mm, world.
        layer: 0 is the front (nearest ``x_front``), counting back.
        x: mid-plane x of the gear, mm, world.
        shaft: id of the shaft it is fixed to (gears on one shaft turn together).
        turns: turns per cycle about +x, exact.
        phase: angle of a tooth centreline at t = 0 from +y toward +z, rad, so that every pair
            meshes (a tooth of the driver faces a gap of the driven gear).
        drives: the driven component turned by this gear's shaft, or None.
    """

    name: str
    role: str
    teeth: int
    module: float
    shift: float
    centre: np.ndarray
    layer: int
    x: float
    shaft: str
    turns: Fraction
    phase: float
    drives: str | None

    @property
    def pitch_radius(self) -> float:
        return self.module * self.teeth / 2

    @property
    def tip_radius(self) -> float:
        """Addendum radius, mm: m (z / 2 + 1 + shift)."""
        return self.module * (self.teeth / 2 + 1 + self.shift)

    def angles(self, times: np.ndarray) -> np.ndarray:
        """(N,) rotation about +x at ``times`` (N,) cycles, rad (phase included)."""
        return self.phase + 2 * np.pi * float(self.turns) * np.asarray(times, float)


@dataclass(frozen=True)
class TrainShaft:
    """A shaft (axle, arbor or tube) parallel to x at ``centre`` (2,) [y, z], passing the
    layers ``layers`` (lo, hi) inclusive; ``gears`` are the gears fixed to it."""

    name: str
    centre: tuple[float, float]
    layers: tuple[int, int]
    gears: tuple[str, ...]


@dataclass(frozen=True)
class TrainTerms:
    """Energy terms of a layout: ``stroke`` sum of squared distances of the free gear centres
    to the stroke, mm^2; ``shift`` sum of |profile shift| of the pinions, modules;
    ``violation`` total overlap and region excess, mm (0 when feasible); ``total`` the cost
    stroke / delta^2 + W_SHIFT shift (delta = 1% of the box diagonal)."""

    stroke: float
    shift: float
    violation: float
    total: float


@dataclass(frozen=True, eq=False)
class GearTrainResult:
    """A solved gear train.

    Attributes:
        gears: every gear, drive chain first (G1 .. B), then the motion work (E, F, G, A).
        shafts: every shaft with the layers it passes.
        meshes: (driver, driven, centre distance mm) in the order motion propagates.
        outputs: driven component -> name of the gear on its shaft.
        senses: driven component -> +1 / -1, the x direction of its hinge axis.
        requested: driven component -> turns per cycle asked for (``GearTrain.driven``).
        k_main: turns per cycle of the main axis (about +x).
        terms, initial: energy terms of the result and of the start.
        feasible: no overlaps, everything inside the region.
        problems: what is violated when not feasible.
        iterations, evaluations, accepted: search counts.
        ratio_error: largest relative error of a driven component's speed, computed in floats
            through the chain, against the request (the tooth counts make it exact).
        history: (iterations,) best feasible cost after each iteration (inf before one).
        stroke: (M, 2) the polyline the layout was drawn to.
        region: (y_lo, y_hi, z_lo, z_hi) the yz region the gears had to stay in.
        stop: why the search stopped.
    """

    gears: tuple[TrainGear, ...]
    shafts: tuple[TrainShaft, ...]
    meshes: tuple[tuple[str, str, float], ...]
    outputs: dict[str, str]
    senses: dict[str, int]
    requested: dict[str, int]
    k_main: int
    terms: TrainTerms
    initial: TrainTerms
    feasible: bool
    problems: tuple[str, ...]
    iterations: int
    evaluations: int
    accepted: int
    ratio_error: float
    history: np.ndarray
    stroke: np.ndarray
    region: tuple[float, float, float, float]
    stop: str

    def gear(self, name: str) -> TrainGear:
        for g in self.gears:
            if g.name == name:
                return g
        raise KeyError(name)

    def turns(self, component: str) -> Fraction:
        """Turns per cycle of a driven component in its own joint sense (right-handed about its
        hinge axis), from the tooth counts: equal to the request when the train is right."""
        return self.gear(self.outputs[component]).turns * self.senses[component]

    def hand_angles(self, component: str, times: np.ndarray) -> np.ndarray:
        """(N,) joint angle of a driven component at ``times`` (N,) cycles, rad: zero at
        t = 0, turning ``turns(component)`` times per cycle about its hinge axis."""
        return 2 * np.pi * float(self.turns(component)) * np.asarray(times, float)


def solve_gear_train(train: GearTrain, axis_yz, k_main: int, box_min, box_size,
                     rng: np.random.Generator, iterations: int = 2000, *,
                     hinge_x: Mapping[str, int] | None = None,
                     x_front: float | None = None) -> GearTrainResult:
    """Choose tooth counts and a layout for ``train`` by simulated annealing.

    Args:
        train: the request (cadtoy.spec.gear_train.GearTrain).
        axis_yz: (2,) [y, z] mm of the main driving axis, which carries G1.
        k_main: nonzero integer, turns per cycle of the main axis, right-handed about +x.
        box_min, box_size: (3,) the toy's box, mm. The gears stay in its yz section, extended
            upward to ``center`` y + the largest tip radius + clearance.
        rng: the only source of randomness.
        iterations: annealing proposals.
        hinge_x: component -> +1 when its hinge axis is +x, -1 when it is -x, for at least
            every driven component (others are ignored); None: +x for all. A ``driven`` count
            is in the component's joint sense; the clock's hands hinge about -x: pass -1.
        x_front: mid-plane x of layer 0 (default: the box's +x end less clearance and half a
            face); the clock needs the plane behind its tower board.

    Returns:
        GearTrainResult; ``feasible`` says whether the hard constraints hold.

    Raises:
        ValueError: a request no train of this shape can realise, with what to change.
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}: use "
                        "numpy.random.default_rng(seed)")
    if isinstance(iterations, bool) or int(iterations) != iterations or iterations < 0:
        raise ValueError(f"iterations = {iterations!r}: give a whole number >= 0")
    p = _Problem(train, axis_yz, k_main, box_min, box_size, hinge_x, x_front)
    iterations = int(iterations)
    start = best = p.evaluate(p.initial(rng))
    evaluations, accepted, i = INIT_TRIES, 0, 0
    history = np.full(iterations, np.inf)
    for run, length in enumerate(len(r) for r in np.array_split(range(iterations), RESTARTS)):
        if run:  # each further run begins at a fresh rough start
            cur = p.evaluate(p.initial(rng))
            evaluations += INIT_TRIES
        else:
            cur = start
        for j in range(length):
            T = T0 * (T1 / T0) ** (j / max(length - 1, 1))
            state = p.propose(cur.state, rng, T)
            if state is not None:
                new = p.evaluate(state)
                evaluations += 1
                if new is not None and _accept(new, cur, T, rng):
                    cur = new
                    accepted += 1
            if _key(cur) < _key(best):
                best = cur
            history[i] = best.total if best.violation == 0 else np.inf
            i += 1
    stop = "iterations done" if best.violation == 0 else "no feasible layout found"
    return p.result(best, start, iterations, evaluations, accepted, history, stop)


# --- internals ------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class _State:
    teeth: np.ndarray  # (n,) int
    ang: np.ndarray  # (s - 1,) absolute directions of idler shafts 1 .. s-1 from the previous
    branch: int  # which intersection closes the chain at the last idler shaft
    psi: float  # direction of the arbor from center (nan without motion work)


@dataclass(frozen=True, eq=False)
class _Eval:
    state: _State
    centres: np.ndarray  # (n, 2)
    shafts: np.ndarray  # (S, 2)
    tips: np.ndarray  # (n,)
    shifts: np.ndarray  # (n,)
    stroke: float
    shift: float
    violation: float
    total: float


def _key(e: _Eval) -> tuple:
    return (e.violation > 0, e.violation, e.total)


def _accept(new: _Eval, cur: _Eval, T: float, rng: np.random.Generator) -> bool:
    """Metropolis; once feasible, an overlapping or escaping state is never accepted."""
    if cur.violation == 0:
        if new.violation > 0:
            return False
        d = new.total - cur.total
    else:
        d = (new.total + W_VIOLATION * new.violation) - (cur.total + W_VIOLATION * cur.violation)
    return d <= 0 or rng.random() < math.exp(-d / T)


def _int(value, label: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer | Fraction | float) \
            or value != int(value):
        raise ValueError(f"{label} = {value!r}: give a nonzero whole number")
    return int(value)


def _vec(value, n: int, label: str) -> np.ndarray:
    a = np.asarray(value, float)
    if a.shape != (n,) or not np.isfinite(a).all():
        raise ValueError(f"{label} = {value!r}: give {n} finite numbers")
    return a


def _polyline_d2(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """(K,) squared distance of ``points`` (K, 2) to the polyline ``line`` (M, 2)."""
    a, b = line[:-1], line[1:]
    ab = b - a
    L2 = (ab ** 2).sum(1)
    ap = points[:, None, :] - a[None]
    t = np.clip((ap * ab[None]).sum(2) / np.where(L2 > 0, L2, 1.0)[None], 0.0, 1.0)
    d = ap - t[..., None] * ab[None]
    return (d ** 2).sum(2).min(1)


def _shift_for(z: int) -> float:
    """Smallest profile shift (modules) that keeps a 20-degree pinion of ``z`` teeth free of
    undercut: (17 - z) / 17, or 0 at 18 teeth and more."""
    return max(0.0, (17 - z) / 17)


def _mate_ok(z: np.ndarray, pinion_shift: np.ndarray) -> np.ndarray:
    """The wheel of a pinion shifted by x carries -x (same centre distance): no undercut when
    -x >= (17 - z) / 17, the rule of cadtoy.mechanisms.base.undercut_free for any sign."""
    return -pinion_shift >= (17 - z) / 17 - 1e-12


class _Problem:
    """The fixed part of a request: topology, tooth-count sets, region, checks."""

    def __init__(self, train, axis_yz, k_main, box_min, box_size, hinge_x, x_front):
        if not isinstance(train, GearTrain):
            raise ValueError(f"train must be a GearTrain (cadtoy.spec.gear_train), got "
                             f"{type(train).__name__}")
        self.train = train
        self.m = float(train.module)
        self.axis = _vec(axis_yz, 2, "axis_yz")
        self.k_main = _int(k_main, "k_main")
        if self.k_main == 0:
            raise ValueError("k_main = 0: the main axis must turn; give its turns per cycle")
        lo = _vec(box_min, 3, "box_min")
        size = _vec(box_size, 3, "box_size")
        if (size <= 0).any():
            raise ValueError(f"box_size = {size.tolist()}: every size must be > 0")
        self.center = np.asarray(train.center, float)
        self.stroke = (np.asarray(train.stroke, float) if len(train.stroke) >= 2
                       else np.array([self.axis, self.center]))
        self.delta2 = (0.01 * float(np.linalg.norm(size))) ** 2
        self.ylo, self.zlo = lo[1], lo[2]
        self.ybox, self.zhi = lo[1] + size[1], lo[2] + size[2]
        self.x_front = (lo[0] + size[0] - CLEAR - FACE / 2 if x_front is None
                        else float(x_front))
        y, z = self.axis
        if not (self.ylo < y < self.ybox and self.zlo < z < self.zhi):
            raise ValueError(f"axis_yz = {self.axis.tolist()} is outside the box's yz section "
                             f"(y {self.ylo:g} .. {self.ybox:g}, z {self.zlo:g} .. "
                             f"{self.zhi:g}): give the main axis position from the analysis")
        cy, cz = self.center
        if not (cy > self.ylo and self.zlo < cz < self.zhi):
            raise ValueError(f"gear_train.center = {self.center.tolist()} is outside the train's "
                             f"region (z {self.zlo:g} .. {self.zhi:g}, y above {self.ylo:g}): "
                             "move the centre over the box")
        if float(np.hypot(*(self.center - self.axis))) < 1e-6:
            raise ValueError("gear_train.center is on the main axis: no chain is needed there; "
                             "drive the components from the axis directly")
        self._senses(hinge_x)
        self._topology()
        self._teeth_sets()
        self._pairs()

    # --- topology ----------------------------------------------------------------------------
    def _senses(self, hinge_x):
        driven = self.train.driven
        if len(driven) > 2:
            raise ValueError(f"gear_train.driven has {len(driven)} components: cadtoy's trains "
                             "drive one component (a chain) or two coaxial ones (chain plus "
                             "motion work); split the request")
        if hinge_x is None:
            hinge_x = {n: 1 for n, _ in driven}
        missing = [n for n, _ in driven if n not in hinge_x]
        if missing:
            raise ValueError(f"hinge_x gives no direction for {missing}: give +1 or -1 for "
                             "every driven component (or no hinge_x for all +x)")
        self.senses = {}
        for name, _ in driven:
            s = hinge_x[name]
            if s not in (1, -1):
                raise ValueError(f"hinge_x[{name!r}] = {s!r}: give +1 (hinge axis +x) or -1 "
                                 "(hinge axis -x)")
            self.senses[name] = int(s)
        # turns about +x; B is the fastest driven component
        self.tx = {n: self.senses[n] * k for n, k in driven}
        order = sorted(driven, key=lambda nk: -abs(nk[1]))
        self.b_comp = order[0][0]
        self.a_comp = order[1][0] if len(order) > 1 else None
        self.q = Fraction(self.tx[self.b_comp], self.k_main)  # drive-chain ratio, signed
        self.r = (Fraction(self.tx[self.a_comp], self.tx[self.b_comp])
                  if self.a_comp else None)
        if self.r is not None and self.r < 0:
            raise ValueError(f"{self.a_comp} and {self.b_comp} would turn opposite ways about "
                             "x, but the motion work (two external meshes) turns both the same "
                             "way: give both driven counts the same sign (with their hinge "
                             "axes' directions)")

    def _topology(self):
        n = self.train.gears
        motion = self.a_comp is not None
        nd = n - 4 if motion else n  # drive chain gears, G1 .. B
        odd = self.q < 0  # an odd number of external meshes reverses
        need = 4 if odd else 3  # fewest drive gears: G1, one or two idlers, B
        if nd < need:
            extra = 4 if motion else 0
            parts = ("G1, " + ("two idlers" if odd else "one idler") + " and B"
                     + (", plus E, F, G and A for the motion work" if motion else ""))
            way = ("against the main axis: an odd" if odd else "with the main axis: an even")
            raise ValueError(
                f"gear_train.gears = {n} is too few for driven {dict(self.train.driven)} with "
                f"the main axis turning {self.k_main} times per cycle: B must turn {way} "
                f"number of meshes, so the train needs at least {need + extra} gears ({parts}); "
                f"set gears: {need + extra} or more")
        compound = (nd - 1) % 2 != (1 if odd else 0)
        s = nd - 2 - (1 if compound else 0)  # idler shafts
        self.s, self.compound = s, (s if compound else 0)  # the compound is the last idler
        lb = 2 if motion else 0  # B's layer
        lmax = lb + (1 if compound else 0)
        names, roles, shaft, layer, drives = [], [], [], [], []

        def add(name, role, sh, lay, comp=None):
            names.append(name)
            roles.append(role)
            shaft.append(sh)
            layer.append(lay)
            drives.append(comp)
            return len(names) - 1

        back = lb + (1 if compound else 0)  # layer of the gears before the compound
        out, inn = [add("G1", "crank", 0, back)], []
        for j in range(1, s + 1):
            if j == self.compound:
                inn.append(add(f"I{j}a", "idler", j, back))
                out.append(add(f"I{j}b", "idler", j, lb))
            else:
                g = add(f"I{j}", "idler", j, lb if j > self.compound and compound else back)
                inn.append(g)
                out.append(g)
        b = add("B", "output", s + 1, lb, self.b_comp)
        inn.append(b)
        shaft_names = ["main"] + [f"idler-{j}" for j in range(1, s + 1)] + [self.b_comp]
        spans = [(0, lmax)] + [(lb, lmax)] * s + [(0, lmax)]
        meshes = list(zip(out, inn, strict=True))
        self.motion = None
        if motion:
            e = add("E", "pinion", s + 1, 1, self.b_comp)
            f = add("F", "wheel", s + 3, 1)
            g = add("G", "pinion", s + 3, 0)
            a = add("A", "output", s + 2, 0, self.a_comp)
            shaft_names += [self.a_comp, "motion-work"]
            spans += [(0, lmax), (0, 1)]
            meshes += [(e, f), (g, a)]
            self.motion = (e, f, g, a)
        self.names, self.roles, self.drives = tuple(names), tuple(roles), tuple(drives)
        self.shaft = np.array(shaft)
        self.layer = np.array(layer)
        self.shaft_names, self.spans = tuple(shaft_names), np.array(spans)
        self.meshes = tuple(meshes)
        self.chain_out, self.chain_in = tuple(out), tuple(inn)
        self.n = len(names)
        centre_shafts = {s + 1, s + 2} if motion else {s + 1}
        self.centre_shafts = centre_shafts
        self.fixed = np.array([sh == 0 or sh in centre_shafts for sh in shaft])
        self.free = np.flatnonzero(~self.fixed)
        self.drive_group = ((out[0],) + ((inn[self.compound - 1], out[self.compound])
                                         if compound else ()) + (b,))
        self.outputs = {self.b_comp: b} | ({self.a_comp: self.motion[3]} if motion else {})

    # --- tooth counts ------------------------------------------------------------------------
    def _zmax(self, room: float) -> int:
        """Most teeth whose tip circle (+ clearance) fits within ``room`` mm of the centre."""
        return int(min(MAX_TEETH, math.floor(2 * ((room - CLEAR) / self.m - 1) + 1e-9)))

    def _teeth_sets(self):
        m = self.m
        ay, az = self.axis
        cy, cz = self.center
        zmax_axis = self._zmax(min(ay - self.ylo, az - self.zlo, self.zhi - az))
        zmax_centre = self._zmax(min(cy - self.ylo, cz - self.zlo, self.zhi - cz))
        zmax_free = self._zmax(min(self.zhi - self.zlo, max(self.ybox, cy) - self.ylo) / 2)
        if min(zmax_axis, zmax_centre, zmax_free) < MIN_TEETH:
            raise ValueError(f"no {MIN_TEETH}-tooth gear of module {m:g} fits the region round "
                             "the main axis or the centre: use a smaller module (>= 1.5) or "
                             "move the axis or the centre away from the box walls")
        self.zlo_g = np.full(self.n, MIN_TEETH)
        self.zhi_g = np.full(self.n, zmax_free)
        self.zhi_g[self.shaft == 0] = zmax_axis
        self.zhi_g[self.fixed & (self.shaft != 0)] = zmax_centre
        groups = [(self.drive_group, self._drive_combos())]
        if self.motion is not None:
            e, _, g, _ = self.motion
            self.zlo_g[[e, g]] = MIN_SHIFTED_TEETH
            groups.append((self.motion, self._motion_combos()))
        self.groups = []
        self.group_of = {}
        for gi, (members, combos) in enumerate(groups):
            index = []
            for c in range(len(members)):
                col = combos[:, c]
                index.append({int(v): np.flatnonzero(col == v) for v in np.unique(col)})
            self.groups.append((members, combos, index))
            for c, g in enumerate(members):
                self.group_of[g] = (gi, c)

    def _drive_combos(self) -> np.ndarray:
        q = abs(self.q)
        num, den = q.numerator, q.denominator
        lo, hi = self.zlo_g, self.zhi_g
        g1, b = self.drive_group[0], self.drive_group[-1]
        z1 = np.arange(lo[g1], hi[g1] + 1)
        if len(self.drive_group) == 2:  # z1 / zB = q
            zb = z1 * den
            ok = (zb % num == 0)
            zb = zb // num
            ok &= (zb >= lo[b]) & (zb <= hi[b])
            combos = np.stack([z1[ok], zb[ok]], 1)
        else:  # z1 zCb / (zCa zB) = q
            ca, cb = self.drive_group[1], self.drive_group[2]
            Z1, Ca, Cb = np.meshgrid(z1, np.arange(lo[ca], hi[ca] + 1),
                                     np.arange(lo[cb], hi[cb] + 1), indexing="ij")
            top, bottom = Z1 * Cb * den, Ca * num
            ok = top % bottom == 0
            zb = top // bottom
            ok &= (zb >= lo[b]) & (zb <= hi[b])
            combos = np.stack([Z1[ok], Ca[ok], Cb[ok], zb[ok]], 1)
        if not len(combos):
            raise ValueError(f"no tooth counts in {MIN_TEETH} .. {int(hi.max())} give the drive "
                             f"chain its ratio {q} (B's turns / the main axis's): use a smaller "
                             "module, a larger box, or a main axis speed closer to B's")
        return combos

    def _motion_combos(self) -> np.ndarray:
        """(K, 4) (z_E, z_F, z_G, z_A) with z_E z_G / (z_F z_A) = r and z_E + z_F = z_G + z_A."""
        e, f, g, a = self.motion
        lo, hi = self.zlo_g, self.zhi_g
        r = self.r
        num, den = r.numerator, r.denominator
        ZE, ZF = np.meshgrid(np.arange(lo[e], hi[e] + 1), np.arange(lo[f], hi[f] + 1),
                             indexing="ij")
        S = ZE + ZF
        top, bottom = ZE * den * S, ZE * den + num * ZF
        ok = top % bottom == 0
        ZA = top // bottom
        ZG = S - ZA
        ok &= (ZA >= lo[a]) & (ZA <= hi[a]) & (ZG >= lo[g]) & (ZG <= hi[g])
        xe = np.maximum(0.0, (17 - ZE) / 17)
        xg = np.maximum(0.0, (17 - ZG) / 17)
        ok &= _mate_ok(ZF, xe) & _mate_ok(ZA, xg)
        combos = np.stack([ZE[ok], ZF[ok], ZG[ok], ZA[ok]], 1)
        if not len(combos):
            raise ValueError(f"no motion work with tooth counts in {MIN_SHIFTED_TEETH} .. "
                             f"{int(hi.max())} gives {self.a_comp} / {self.b_comp} = {r} with "
                             "equal centre distances: use a smaller module or a larger box")
        return combos

    # --- checks ------------------------------------------------------------------------------
    def _pairs(self):
        n = self.n
        mesh = {frozenset(mm) for mm in self.meshes}
        coax = {frozenset(self.centre_shafts)} if len(self.centre_shafts) > 1 else set()

        def together(si, sj):
            return si == sj or frozenset((si, sj)) in coax

        pi, pj = [], []
        for i in range(n):
            for j in range(i + 1, n):
                if self.layer[i] == self.layer[j] and frozenset((i, j)) not in mesh \
                        and not together(self.shaft[i], self.shaft[j]):
                    pi.append(i)
                    pj.append(j)
        self.pi, self.pj = np.array(pi, int), np.array(pj, int)
        gi, sk = [], []
        for i in range(n):
            for k in range(len(self.shaft_names)):
                lo, hi = self.spans[k]
                if not together(self.shaft[i], k) and lo <= self.layer[i] <= hi:
                    gi.append(i)
                    sk.append(k)
        self.gi, self.sk = np.array(gi, int), np.array(sk, int)
        self.pinions = (np.array([self.motion[0], self.motion[2]]) if self.motion
                        else np.zeros(0, int))
        self.mates = (np.array([self.motion[1], self.motion[3]]) if self.motion
                      else np.zeros(0, int))

    def distance(self, z1, z2) -> float:
        return self.m * (int(z1) + int(z2)) / 2 + BACKLASH

    def layout(self, st: _State) -> np.ndarray | None:
        """(S, 2) shaft centres, or None when the chain cannot close at B."""
        z = st.teeth
        s = self.s
        P = np.empty((len(self.shaft_names), 2))
        P[0] = self.axis
        d = [self.distance(z[o], z[i]) for o, i in zip(self.chain_out, self.chain_in,
                                                         strict=True)]
        for j in range(1, s):
            a = st.ang[j - 1]
            P[j] = P[j - 1] + d[j - 1] * np.array([math.cos(a), math.sin(a)])
        p, r1, r2 = P[s - 1], d[s - 1], d[s]
        u = self.center - p
        D = math.hypot(*u)
        if D > r1 + r2 or D < abs(r1 - r2) or D == 0:
            return None
        u = u / D
        a = (r1 * r1 - r2 * r2 + D * D) / (2 * D)
        h = math.sqrt(max(r1 * r1 - a * a, 0.0))
        P[s] = p + a * u + st.branch * h * np.array([-u[1], u[0]])
        P[s + 1] = self.center
        if self.motion is not None:
            e, f, _, _ = self.motion
            P[s + 2] = self.center
            P[s + 3] = self.center + self.distance(z[e], z[f]) * np.array(
                [math.cos(st.psi), math.sin(st.psi)])
        return P

    def shifts(self, z: np.ndarray) -> np.ndarray:
        x = np.zeros(self.n)
        for p, w in zip(self.pinions, self.mates, strict=True):
            x[p] = _shift_for(int(z[p]))
            x[w] = -x[p]
        return x

    def evaluate(self, st: _State) -> _Eval | None:
        P = self.layout(st)
        if P is None:
            return None
        z = st.teeth.astype(float)
        x = self.shifts(st.teeth)
        tips = self.m * (z / 2 + 1 + x)
        C = P[self.shaft]
        v = self._overlaps(C, P, tips)
        v += self._region(C, tips).sum()
        v = v if v > VIOLATION_TOL else 0.0  # rounding in the closure is not an overlap
        stroke = float(_polyline_d2(C[self.free], self.stroke).sum())
        shift = float(np.abs(x).sum()) / 2  # each pinion's shift counted once
        return _Eval(st, C, P, tips, x, stroke, shift, float(v),
                     stroke / self.delta2 + W_SHIFT * shift)

    def _overlaps(self, C, P, tips) -> float:
        d = np.linalg.norm(C[self.pi] - C[self.pj], axis=1)
        v = np.maximum(0.0, tips[self.pi] + tips[self.pj] + CLEAR - d).sum()
        d = np.linalg.norm(C[self.gi] - P[self.sk], axis=1)
        return float(v + np.maximum(0.0, tips[self.gi] + SHAFT_KEEP - d).sum())

    def region(self, tips) -> tuple[float, float, float, float]:
        top = max(self.ybox, self.center[0] + float(tips.max()) + CLEAR)
        return (float(self.ylo), float(top), float(self.zlo), float(self.zhi))

    def _region(self, C, tips) -> np.ndarray:
        """(n,) how far each gear's tip circle (+ clearance) leaves the region, mm."""
        ylo, yhi, zlo, zhi = self.region(tips)
        r = tips + CLEAR
        out = np.stack([r - (C[:, 0] - ylo), r - (yhi - C[:, 0]), r - (C[:, 1] - zlo),
                        r - (zhi - C[:, 1])], 1)
        return np.maximum(out, 0.0).sum(1)

    # --- sampling ----------------------------------------------------------------------------
    def initial(self, rng: np.random.Generator) -> _State:
        """A rough start that ignores the stroke: random exact tooth counts, shafts heading
        roughly from the axis to the centre; the least overlapping of INIT_TRIES closing ones."""
        toward = math.atan2(*(self.center - self.axis)[::-1])
        best = None
        for _ in range(INIT_TRIES):
            z = np.zeros(self.n, int)
            for members, combos, _ in self.groups:
                z[list(members)] = combos[int(rng.integers(len(combos)))]
            for g in range(self.n):
                if g not in self.group_of:
                    z[g] = int(rng.integers(self.zlo_g[g], min(self.zhi_g[g], 40) + 1))
            st = _State(z, toward + rng.normal(0.0, 0.6, self.s - 1),
                        int(rng.choice((-1, 1))),
                        float(rng.uniform(-np.pi, np.pi)) if self.motion else math.nan)
            e = self.evaluate(st)
            if e is not None and (best is None or (e.violation, e.total)
                                  < (best.violation, best.total)):
                best = e
        if best is None:
            reach = sum(self.distance(self.zhi_g[o], self.zhi_g[i])
                        for o, i in zip(self.chain_out, self.chain_in, strict=True))
            dist = float(np.hypot(*(self.center - self.axis)))
            raise ValueError(f"the chain of {self.train.gears} gears could not be closed from "
                             f"the main axis to the centre ({dist:.1f} mm apart; at most "
                             f"{reach:.1f} mm within the tooth limits): add gears, or move the "
                             "centre nearer the main axis")
        return best.state

    def propose(self, st: _State, rng: np.random.Generator, T: float) -> _State | None:
        """Pick a gear; sample new teeth (keeping every ratio exact) or a new position (the
        chain re-closes at B in ``layout``)."""
        g = int(rng.integers(self.n))
        sigma = max(SIGMA_MIN, SIGMA0 * math.sqrt(T / T0))
        if not self.fixed[g] and rng.random() < 0.5:
            k = int(self.shaft[g])
            ang, branch, psi = st.ang.copy(), st.branch, st.psi
            jump = rng.random() < JUMP  # a fresh direction: hops between layout basins
            if k == len(self.shaft_names) - 1 and self.motion is not None:
                psi = rng.uniform(-np.pi, np.pi) if jump else psi + rng.normal(0.0, sigma)
            elif k < self.s:
                ang[k - 1] = rng.uniform(-np.pi, np.pi) if jump else \
                    ang[k - 1] + rng.normal(0.0, sigma)
            elif self.s >= 2 and rng.random() < 0.5:
                ang[self.s - 2] = rng.uniform(-np.pi, np.pi) if jump else \
                    ang[self.s - 2] + rng.normal(0.0, sigma)
            else:
                branch = -branch
            return _State(st.teeth, ang, branch, psi)
        z = st.teeth.copy()
        if g in self.group_of:
            gi, c = self.group_of[g]
            members, combos, index = self.groups[gi]
            values = np.array(list(index[c]))
            values = values[values != z[g]]
            if not len(values):
                return None
            w = np.exp(-np.abs(values - z[g]) / TEETH_STEP)
            v = int(values[rng.choice(len(values), p=w / w.sum())])
            rows = index[c][v]
            cur = z[list(members)]
            z[list(members)] = combos[rows[int(np.argmin(np.abs(combos[rows] - cur).sum(1)))]]
        else:
            step = int(round(rng.normal(0.0, TEETH_STEP))) or int(rng.choice((-1, 1)))
            v = int(np.clip(z[g] + step, self.zlo_g[g], self.zhi_g[g]))
            if v == z[g]:
                return None
            z[g] = v
        return _State(z, st.ang, st.branch, st.psi)

    # --- result ------------------------------------------------------------------------------
    def turns(self, z) -> list[Fraction]:
        """Exact turns per cycle about +x of every shaft."""
        w = [Fraction(0)] * len(self.shaft_names)
        w[0] = Fraction(self.k_main)
        for i, j in self.meshes:
            w[self.shaft[j]] = w[self.shaft[i]] * gear_train_ratio([(z[i], z[j])])
        return w

    def ratio_error(self, z) -> float:
        """Largest relative error of a driven component's speed, in floats through the chain
        (and of the hand-period ratio when there are two)."""
        w = np.zeros(len(self.shaft_names))
        w[0] = float(self.k_main)
        for i, j in self.meshes:
            w[self.shaft[j]] = -w[self.shaft[i]] * float(z[i]) / float(z[j])
        speed = {c: w[self.shaft[g]] * self.senses[c] for c, g in self.outputs.items()}
        err = [abs(speed[c] - k) / abs(k) for c, k in self.train.driven]
        if self.a_comp:
            want = self.train.turns(self.b_comp) / self.train.turns(self.a_comp)
            err.append(abs(speed[self.b_comp] / speed[self.a_comp] - want) / abs(want))
        return float(max(err))

    def phases(self, z, C) -> np.ndarray:
        """(n,) tooth phases so that every mesh interlocks (a driver's tooth faces a gap)."""
        ph = np.full(self.n, np.nan)
        ph[self.chain_out[0]] = 0.0
        for i, j in self.meshes:
            if np.isnan(ph[i]):
                ph[i] = 0.0
            a = math.atan2(C[j, 1] - C[i, 1], C[j, 0] - C[i, 0])
            ph[j] = (a + np.pi - z[i] / z[j] * (ph[i] - a) + np.pi / z[j]) % (2 * np.pi / z[j])
        return np.nan_to_num(ph)

    def problems(self, e: _Eval) -> tuple[str, ...]:
        out = []
        C, P, tips = e.centres, e.shafts, e.tips
        d = np.linalg.norm(C[self.pi] - C[self.pj], axis=1)
        for i, j, over in zip(self.pi, self.pj, tips[self.pi] + tips[self.pj] + CLEAR - d,
                              strict=True):
            if over > VIOLATION_TOL:
                out.append(f"gears {self.names[i]} and {self.names[j]} (layer "
                           f"{self.layer[i]}) overlap by {over:.2f} mm")
        d = np.linalg.norm(C[self.gi] - P[self.sk], axis=1)
        for i, k, over in zip(self.gi, self.sk, tips[self.gi] + SHAFT_KEEP - d, strict=True):
            if over > VIOLATION_TOL:
                out.append(f"gear {self.names[i]} reaches {over:.2f} mm into the room of shaft "
                           f"{self.shaft_names[k]}")
        for i, over in enumerate(self._region(C, tips)):
            if over > VIOLATION_TOL:
                out.append(f"gear {self.names[i]} leaves the region by {over:.2f} mm")
        return tuple(out)

    def _terms(self, e: _Eval) -> TrainTerms:
        return TrainTerms(e.stroke, e.shift, e.violation, e.total)

    def result(self, best: _Eval, start: _Eval, iterations, evaluations, accepted, history,
               stop) -> GearTrainResult:
        z = [int(v) for v in best.state.teeth]
        C, P = best.centres, best.shafts
        w = self.turns(z)
        ph = self.phases(z, C)
        offset = PLATE_ROOM if self.motion is not None else 0.0
        gears = []
        for i in range(self.n):
            lay = int(self.layer[i])
            x = self.x_front - lay * LAYER_PITCH - (offset if lay >= 2 else 0.0)
            gears.append(TrainGear(self.names[i], self.roles[i], z[i], self.m,
                                   float(best.shifts[i]) + 0.0, C[i].copy(), lay, x,
                                   self.shaft_names[self.shaft[i]], w[self.shaft[i]],
                                   float(ph[i]), self.drives[i]))
            gears[-1].centre.setflags(write=False)
        shafts = tuple(TrainShaft(nm, (float(P[k, 0]), float(P[k, 1])),
                                  (int(self.spans[k][0]), int(self.spans[k][1])),
                                  tuple(self.names[i] for i in range(self.n)
                                        if self.shaft[i] == k))
                       for k, nm in enumerate(self.shaft_names))
        meshes = tuple((self.names[i], self.names[j], self.distance(z[i], z[j]))
                       for i, j in self.meshes)
        for g in gears:  # the profile-shift rule of cadtoy.mechanisms.base
            assert undercut_free(g.teeth, g.shift), g
        history.setflags(write=False)
        stroke = self.stroke.copy()
        stroke.setflags(write=False)
        return GearTrainResult(
            tuple(gears), shafts, meshes, {c: self.names[g] for c, g in self.outputs.items()},
            dict(self.senses), dict(self.train.driven), self.k_main, self._terms(best),
            self._terms(start), best.violation == 0, self.problems(best), iterations,
            evaluations, accepted, self.ratio_error(z), history, stroke,
            self.region(best.tips), stop)
