"""The contract every mechanism part follows: parameters, bounds, feasibility, kinematics, proxies.

A part lives in its own local frame: the driving axis is the x axis through the origin and the
part sits at x = 0; world = local + (s, y_axis, z_axis). Angles in the yz plane are measured from
+y toward +z, so turning the axis by θ (right-handed about +x) adds θ to every such angle.

Kinematics are written once, batched: ``_handles(p, theta)`` takes ``p`` mapping each continuous
parameter name to a (B, 1) array and ``theta`` (N,), and returns (B, N, 3). ``handle(theta)`` is
the B = 1 case; the fitter evaluates finite-difference stencils in one call.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache, cached_property
from typing import ClassVar, Self

import numpy as np

from cadtoy.mechanisms.proxies import Proxy
from cadtoy.rigid import identities

PARAM_KINDS = ("length", "angle", "int", "choice")


@dataclass(frozen=True)
class ParamSpec:
    """One shape parameter: ``kind`` length (mm), angle (rad), int (inclusive ``lo``..``hi``) or
    choice (one of ``choices``; ``lo``/``hi`` unused)."""

    name: str
    lo: float
    hi: float
    kind: str = "length"
    choices: tuple = ()

    def __post_init__(self):
        if self.kind not in PARAM_KINDS:
            raise ValueError(f"{self.name}: kind {self.kind!r}; use one of {PARAM_KINDS}")
        if self.kind != "choice" and not self.lo <= self.hi:
            raise ValueError(f"{self.name}: bounds [{self.lo}, {self.hi}] are reversed")


@dataclass(frozen=True)
class Fab:
    """Fabrication sizes the models build in (FDM PLA, DESIGN.md section 4), mm."""

    hub: float = 5.0  # material a turning part needs around its axle (3 mm axle + wall)
    clearance: float = 1.0  # gap kept between solids that move against each other
    plate: float = 6.0  # thickness of cams, cranks, levers and pulleys along their axle
    bar: float = 6.0  # width of rods, levers and links
    ball: float = 3.0  # tip radius of a push rod under a lever
    min_teeth: int = 18  # fewest teeth without undercut at 20° pressure angle (or shift)
    min_module: float = 1.5


FAB = Fab()
SETTLE_MARGIN = 2.0  # mm: a margin settle calls comfortable for a part with a free scale


@dataclass(frozen=True)
class Linkage:
    """What the CAD builds crank-sliders and quick-returns from (``cadtoy/cad/linkages.py``
    reads these), so that the collision proxies cover the same solids: webs, rod or lever,
    slider block in its guide sleeve, the sleeve's post and the lever's pivot post, mm. Gaps
    are the default printer's (``clearance`` 0.3, ``hole_clearance`` 0.2, ``min_wall`` 1.2);
    the proxies add ``pad`` all round for a printer that needs a little more."""

    web: float = 5.0  # crank web thickness
    rod: float = 4.0  # connecting rod / slotted lever thickness
    rod_width: float = 8.0  # connecting rod width
    lever_width: float = 10.0  # slotted lever width
    pin: float = 4.0  # crank and slider pin diameter
    pivot: float = 4.0  # lever pivot pin diameter
    block: tuple[float, float, float] = (16.0, 10.0, 10.0)  # slider block along, across, x
    guide_wall: float = 2.4  # slider sleeve wall
    gap: float = 0.3  # printer clearance between moving solids
    hole: float = 0.2  # printer hole clearance
    wall: float = 1.2  # printer minimum wall
    post_margin: float = 5.0  # material of a pivot post around its pin
    post_pin: float = 6.0  # pivot pin length in its post
    back: float = 3.0  # thickness of the plate holding a slider sleeve
    link: float = 6.0  # section of a slider's link to its handle
    peg: float = 3.0  # radius of a peg out to the handle's x
    pad: float = 0.5  # proxies' extra size all round
    top: float = 3.0  # top plate thickness (a slider's sleeve stays under it)

    @property
    def x_rod(self) -> float:
        """Local x of the rod / lever mid-plane (web 1 at x = 0)."""
        return self.web / 2 + self.gap + self.rod / 2

    @property
    def x_web2(self) -> float:
        """Local x of the second crank web's mid-plane."""
        return self.x_rod + self.rod / 2 + self.gap + self.web / 2

    @property
    def sleeve(self) -> float:
        """Half the slider sleeve's outer section (across the guide and along x)."""
        return (self.block[2] + self.hole) / 2 + self.guide_wall

    def web2_reach(self, r: float) -> float:
        """Farthest point of the second web from the axle (it wraps the crank pin)."""
        return r + (self.pin + self.hole) / 2 + self.wall


LINK = Linkage()


def undercut_free(teeth: int, shift: float = 0.0) -> bool:
    """True when a 20° involute gear of ``teeth`` with profile ``shift`` (in modules) is not
    undercut: at least 18 teeth, or shift >= (17 - z) / 17."""
    return teeth >= FAB.min_teeth or shift >= (17 - teeth) / 17 - 1e-12


def check_choice(label: str, value, allowed) -> None:
    """Raise ValueError naming the allowed values when ``value`` is not one of them."""
    if value not in allowed:
        raise ValueError(f"{label} = {value!r} is not supported; use one of {tuple(allowed)}")


@cache
def _field_names(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls))


def wrap(a):
    """Angles to [-π, π)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


class Part:
    """Base of every part dataclass (frozen, keyword-only fields).

    Subclasses set ``TYPE`` (a report type), ``FOLLOWERS`` (the output variants; the field
    ``follower`` names the one in use) and ``MESSAGES`` (margin name -> fix-it message, formatted
    with ``p`` = the part and ``m`` = how far the margin is violated), and implement ``names``,
    ``_specs``, ``_handles``, ``_margins``, ``proxies`` and the ``guesses`` used by fitting.
    """

    TYPE: ClassVar[str]
    FOLLOWERS: ClassVar[tuple[str, ...]]
    MESSAGES: ClassVar[dict[str, str]]
    # followers whose output reaches a translational handle by a peg (its "peg" proxy) that
    # the CAD ends in a bearing block glued to the component (cadtoy/cad/features.py)
    BEARING_PEGS: ClassVar[tuple[str, ...]] = ()
    follower: str

    def __post_init__(self):
        check_choice(f"{self.TYPE}.follower", self.follower, self.FOLLOWERS)

    @property
    def output(self) -> str:
        """Alias of ``follower``: the output variant."""
        return self.follower

    # --- parameters -----------------------------------------------------------------------
    def names(self) -> tuple[str, ...]:
        """Continuous parameter names in vector order (depends on the follower)."""
        raise NotImplementedError

    def _specs(self, box: np.ndarray) -> list[ParamSpec]:
        raise NotImplementedError

    def param_specs(self, box_size) -> tuple[ParamSpec, ...]:
        """Bounds for the assembly box ``box_size`` (3,) mm: first the ``vector()`` entries in
        order, then the discrete fields (kind int or choice)."""
        specs = self._specs(np.asarray(box_size, float))
        order = {n: i for i, n in enumerate(self.names())}
        cont = sorted((s for s in specs if s.name in order), key=lambda s: order[s.name])
        if [s.name for s in cont] != list(order):
            raise AssertionError(f"{self.TYPE}: specs do not cover {self.names()}")
        return tuple(cont) + tuple(s for s in specs if s.kind in ("int", "choice"))

    def vector(self) -> np.ndarray:
        """(P,) float continuous parameters in ``names()`` order (a copy the caller may change)."""
        return self._vector.copy()

    @cached_property
    def _vector(self) -> np.ndarray:
        return np.array([getattr(self, n) for n in self.names()], float)

    def with_vector(self, v) -> Self:
        """A copy with the continuous parameters replaced by ``v`` (P,)."""
        v = np.asarray(v, float)
        names = self.names()
        if v.shape != (len(names),):
            raise ValueError(f"{self.TYPE}: vector has shape {v.shape}, expected ({len(names)},)"
                             f" for {names}")
        # dataclasses.replace without re-running __init__: only continuous values change, and
        # the checks in __post_init__ are of the discrete fields (the annealer's inner loop)
        new = object.__new__(type(self))
        state = new.__dict__
        for f in _field_names(type(self)):
            state[f] = self.__dict__[f]
        state.update(zip(names, v.tolist(), strict=True))
        state["_vector"] = v.copy()  # the same floats
        return new

    def batch(self, V: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Parameters as (B, 1) arrays: rows of ``V`` (B, P), or this part's own values (B = 1,
        one read-only dict per part: do not change it)."""
        if V is None:
            return self._batch
        # rows of V.T made contiguous: numpy's small operations on strided views cost twice
        return dict(zip(self.names(), np.ascontiguousarray(V.T)[:, :, None], strict=True))

    @cached_property
    def _batch(self) -> dict[str, np.ndarray]:
        V = self.vector()[None]
        V.setflags(write=False)
        return dict(zip(self.names(), V.T[:, :, None], strict=True))

    # --- kinematics -----------------------------------------------------------------------
    def _handles(self, p: dict[str, np.ndarray], theta: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _rotations(self, p: dict[str, np.ndarray], theta: np.ndarray) -> np.ndarray | None:
        """(B, N, 3, 3) absolute rotation of the output link, or None for pure translation."""
        return None

    def handle(self, theta) -> np.ndarray:
        """Handle positions (N, 3) mm, local frame, for axis angles ``theta`` (N,) rad."""
        return self._handles(self.batch(), np.asarray(theta, float))[0]

    def orientation(self, theta) -> np.ndarray:
        """(N, 3, 3) rotation of the output link from its reference orientation (the one it has
        at a zero link angle); identity for parts whose output only translates."""
        theta = np.asarray(theta, float)
        R = self._rotations(self.batch(), theta)
        if R is None:
            return np.broadcast_to(np.eye(3), (len(theta), 3, 3)).copy()
        return R[0]

    def pose(self, theta) -> np.ndarray:
        """(N, 3, 3) rotation of the output link relative to its orientation at ``theta[0]``:
        ``R @ R[0].T`` of `orientation`'s R, which for an output that only translates is R
        itself (`cadtoy.rigid.identities`, read-only), returned without the product."""
        theta = np.asarray(theta, float)
        R = self._rotations(self.batch(), theta)
        if R is None:
            return identities(len(theta))
        return R[0] @ R[0, 0].T

    def shifted(self, dy: float, dz: float) -> Self | None:
        """The same motion moved by (``dy``, ``dz``) mm in the local yz: the part refitted
        exactly to a mount moved the other way, when parameters that only offset the handle do
        that; None when none do (the caller refits)."""
        return None

    # --- feasibility ----------------------------------------------------------------------
    def _margins(self, p: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Margin name -> (B,) values, >= 0 when satisfied (mm, or degrees for angles)."""
        raise NotImplementedError

    def violations(self) -> list[str]:
        """Every broken constraint as a message that says what to change; empty when feasible."""
        out = []
        for key, value in self._margins(self.batch()).items():
            v = float(value[0])
            if not v >= -1e-9:
                m = -v if np.isfinite(v) else float("nan")
                msg = self.MESSAGES[key].format(p=self, m=m)
                out.append(f"{self.TYPE}/{self.follower}: {msg}")
        return out

    def settle(self, box_size, keep=()) -> Self:
        """The same motion with the values it leaves free (a roller riding the pitch curve, a
        bevel module, a snail's base radius, a quick-return's scale) chosen for the widest
        smallest margin, within the bounds for ``box_size``; ``keep`` names fields not to
        touch."""
        V = self._free_grid(np.asarray(box_size, float), set(keep))
        if V is None:
            return self
        specs = self.param_specs(box_size)[:len(self.names())]
        lo, hi = np.array([s.lo for s in specs]), np.array([s.hi for s in specs])
        V = np.vstack([self.vector()[None], V])
        V = V[((V >= lo) & (V <= hi)).all(1)]
        if not len(V):
            return self
        m = np.nan_to_num(np.column_stack(list(self._margins(self.batch(V)).values())),
                          nan=-1e9).min(1)
        if self.COMPACT is not None:  # the smallest part with a comfortable margin
            ok = np.flatnonzero(m >= SETTLE_MARGIN)
            if len(ok):
                k = self.names().index(self.COMPACT)
                return self.with_vector(V[ok[int(np.argmin(V[ok, k]))]])
        return self.with_vector(V[int(np.argmax(m))])

    COMPACT: ClassVar[str | None] = None  # settle: minimise this field (a free scale)

    def _free_grid(self, box: np.ndarray, keep: set) -> np.ndarray | None:
        """(B, P) vectors with the same motion as this part's, or None when nothing is free."""
        return None

    def _grid(self, axes: dict[str, np.ndarray]) -> np.ndarray | None:
        """This part's vector repeated over the product of ``axes`` (name -> values)."""
        if not axes:
            return None
        names = self.names()
        values = [a.ravel() for a in np.meshgrid(*axes.values(), indexing="ij")]
        V = np.repeat(self.vector()[None], len(values[0]), 0)
        for n, v in zip(axes, values, strict=True):
            V[:, names.index(n)] = v
        return V

    def validate(self) -> Self:
        """Raise ValueError with every violation; return the part when feasible."""
        problems = self.violations()
        if problems:
            raise ValueError("\n".join(problems))
        return self

    # --- envelope -------------------------------------------------------------------------
    def proxies(self, theta) -> list[Proxy]:
        """Collision proxies per frame, local frame, for ``theta`` (N,)."""
        raise NotImplementedError

    def placed_proxies(self, theta, plate: float) -> list[Proxy]:
        """``proxies`` of the part mounted ``plate`` mm under the box's top (local y): a part
        whose solids stand up through the top plate (a gear system's vertical shafts) adds
        them here."""
        return self.proxies(theta)

    def x_span(self) -> tuple[float, float] | None:
        """(lo, hi) local x, mm, that ``placed_proxies`` span on any frames (the same on each),
        found without building them: what the search's cost check needs of a part (Eq. 6's
        per-axis terms) before its collision test; None where the part cannot tell."""
        return None

    def period_turns(self) -> int:
        """Axis turns after which the part's motion repeats (an output turning at a ratio
        p/q repeats after q turns)."""
        return 1

    def x_extent(self) -> tuple[float, float]:
        """(lo, hi) extent of the part along the axis over its whole motion, local x, mm
        (proxies sampled every 2° of axis turn, padded by 0.1 mm)."""
        return self._x_extent

    @cached_property
    def _x_extent(self) -> tuple[float, float]:
        turns = self.period_turns()
        theta = np.linspace(0, 2 * np.pi * turns, min(180 * turns, 8192), endpoint=False)
        boxes = np.concatenate([p.aabb() for p in self.proxies(theta)], axis=0)
        return float(boxes[:, 0, 0].min()) - 0.1, float(boxes[:, 1, 0].max()) + 0.1

    # --- sampling and fitting -------------------------------------------------------------
    @classmethod
    def random(cls, rng: np.random.Generator, box_size, follower: str | None = None,
               tries: int = 5000, **fields) -> Self:
        """A feasible part with parameters drawn uniformly within ``param_specs(box_size)``;
        ``fields`` pins any field (continuous or discrete)."""
        proto = cls(follower=follower or cls.FOLLOWERS[0], **fields)
        specs = proto.param_specs(box_size)
        for _ in range(tries):
            values = {}
            for s in specs:
                if s.name in fields:
                    continue
                if s.kind == "choice":
                    values[s.name] = s.choices[rng.integers(len(s.choices))]
                elif s.kind == "int":
                    values[s.name] = int(rng.integers(int(s.lo), int(s.hi) + 1))
                else:
                    values[s.name] = float(rng.uniform(s.lo, s.hi))
            part = dataclasses.replace(proto, **values)
            if not part.violations():
                return part
        raise ValueError(f"{cls.TYPE}/{proto.follower}: no feasible draw in {tries} tries; "
                         f"widen the box {tuple(box_size)} or relax the pinned {sorted(fields)}")

    @classmethod
    def guesses(cls, follower: str, target: np.ndarray, theta: np.ndarray,
                box_size) -> list[Self]:
        """Starting parts for fitting ``target`` (N, 3) at ``theta`` (N,), best first."""
        raise NotImplementedError
