"""The assembly graph (paper 4.2): driving axes, parts mounted along them, belt and gear edges
between parallel axes with exact rational ratios, and breadth-first forward kinematics.

Every axis is parallel to x at (y, z). The main axis turns ``turns`` times per cycle from angle
``phase``; an edge makes its target axis turn ``ratio`` times per source turn (signed), so every
axis turns an exact ``Fraction`` per cycle and its angle is θ(t) = 2π turns t + phase, with
``phase`` its own angle at t = 0 (where the belt or gear was mounted).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from cadtoy.mechanisms.base import FAB, Part
from cadtoy.mechanisms.belt_pulley import DIAMETERS, belt_ratio
from cadtoy.mechanisms.gear import gear_train_ratio

EDGE_KINDS = ("belt", "gear")


@dataclass(frozen=True)
class Axis:
    """A driving axis at (y, z) from x_lo to x_hi, mm. ``turns`` per cycle is required on the
    main axis; on others it is the wanted value (checked by ``violations``) or None."""

    name: str
    y: float
    z: float
    x_lo: float
    x_hi: float
    turns: Fraction | None = None
    phase: float = 0.0
    main: bool = False


@dataclass(frozen=True)
class Mount:
    """``part`` sits at x = ``s`` on ``axis``: world = local + (s, axis.y, axis.z)."""

    name: str
    part: Part
    axis: str
    s: float


@dataclass(frozen=True)
class Edge:
    """Motion from axis ``source`` to axis ``target``: target turns = ``ratio`` x source turns.

    A belt carries pulley ``diameters`` (source, target) and ``crossed``; a gear mesh carries
    ``teeth`` (source, target) and ``module``; ``s`` is where along the axes it sits."""

    kind: str
    source: str
    target: str
    ratio: Fraction
    crossed: bool = False
    teeth: tuple[int, int] | None = None
    diameters: tuple[int, int] | None = None
    module: float | None = None
    s: float = 0.0

    def __post_init__(self):
        if self.kind not in EDGE_KINDS:
            raise ValueError(f"edge {self.source}->{self.target}: kind {self.kind!r}; use one "
                             f"of {EDGE_KINDS}")
        if not isinstance(self.ratio, Fraction) or self.ratio == 0:
            raise ValueError(f"edge {self.source}->{self.target}: ratio {self.ratio!r} must be "
                             "a non-zero fractions.Fraction (use Edge.belt or Edge.gear)")

    @classmethod
    def belt(cls, source: str, target: str, d_source: int, d_target: int,
             crossed: bool = False, s: float = 0.0) -> Edge:
        """A belt between pulleys of pitch diameters in ``DIAMETERS`` mm."""
        for d in (d_source, d_target):
            if d not in DIAMETERS:
                raise ValueError(f"belt {source}->{target}: pulley diameter {d} mm; use one of "
                                 f"{DIAMETERS}")
        return cls("belt", source, target, belt_ratio(d_source, d_target, crossed),
                   crossed=crossed, diameters=(d_source, d_target), s=s)

    @classmethod
    def gear(cls, source: str, target: str, z_source: int, z_target: int,
             module: float = 2.0, s: float = 0.0) -> Edge:
        """An external spur mesh between parallel axes (reverses the direction)."""
        return cls("gear", source, target, gear_train_ratio([(z_source, z_target)]),
                   teeth=(int(z_source), int(z_target)), module=module, s=s)

    @property
    def centre_distance(self) -> float | None:
        """Distance the two axes must be apart for a gear mesh, mm (None for a belt)."""
        if self.kind != "gear":
            return None
        return self.module * sum(self.teeth) / 2


@dataclass(frozen=True, eq=False)
class AssemblyGraph:
    """Axes, mounted parts and edges; checked on construction (names, one main axis, every
    axis reachable from it, consistent ratios around cycles)."""

    axes: tuple[Axis, ...]
    mounts: tuple[Mount, ...] = ()
    edges: tuple[Edge, ...] = ()

    def __post_init__(self):
        names = [a.name for a in self.axes]
        if len(set(names)) != len(names):
            raise ValueError(f"axis names repeat: {names}")
        mains = [a.name for a in self.axes if a.main]
        if len(mains) != 1:
            raise ValueError(f"the graph needs exactly one main axis, has {mains or 'none'}")
        parts = [m.name for m in self.mounts]
        if len(set(parts)) != len(parts):
            raise ValueError(f"mount names repeat: {parts}")
        for m in self.mounts:
            if m.axis not in names:
                raise ValueError(f"mount {m.name}: unknown axis {m.axis!r}; axes are {names}")
        for e in self.edges:
            for end in (e.source, e.target):
                if end not in names:
                    raise ValueError(f"edge {e.source}->{e.target}: unknown axis {end!r}")
        turns = self.turns()
        missing = [n for n in names if n not in turns]
        if missing:
            raise ValueError(f"axes {missing} are not driven from the main axis {mains[0]}: add "
                             "a belt or gear edge to them")

    def axis(self, name: str) -> Axis:
        for a in self.axes:
            if a.name == name:
                return a
        raise KeyError(name)

    @property
    def main(self) -> Axis:
        return next(a for a in self.axes if a.main)

    def order(self) -> list[tuple[str, Edge | None]]:
        """Breadth-first order from the main axis: (axis name, edge that reached it)."""
        out, seen = [(self.main.name, None)], {self.main.name}
        queue = deque([self.main.name])
        while queue:
            a = queue.popleft()
            for e in self.edges:
                if e.source == a and e.target not in seen:
                    seen.add(e.target)
                    out.append((e.target, e))
                    queue.append(e.target)
        return out

    def turns(self) -> dict[str, Fraction]:
        """Signed turns per cycle of every reachable axis, exact; ValueError on an
        inconsistent cycle."""
        t = {self.main.name: self.main.turns if self.main.turns is not None else Fraction(1)}
        for name, e in self.order()[1:]:
            t[name] = t[e.source] * e.ratio
        for e in self.edges:
            if e.source in t and e.target in t and t[e.target] != t[e.source] * e.ratio:
                raise ValueError(f"edge {e.source}->{e.target} (ratio {e.ratio}) contradicts "
                                 f"the turns reached another way ({t[e.target]} vs "
                                 f"{t[e.source] * e.ratio}): change one of the ratios")
        return t

    def axis_angles(self, times) -> dict[str, np.ndarray]:
        """Axis name -> (N,) angle at ``times`` (N,) cycles, rad."""
        times = np.asarray(times, float)
        return {name: 2 * np.pi * float(k) * times + self.axis(name).phase
                for name, k in self.turns().items()}

    def _offset(self, m: Mount) -> np.ndarray:
        a = self.axis(m.axis)
        return np.array([m.s, a.y, a.z])

    def handles(self, times) -> dict[str, np.ndarray]:
        """Mount name -> (N, 3) world handle positions at ``times`` (N,) cycles, mm."""
        ang = self.axis_angles(times)
        return {m.name: m.part.handle(ang[m.axis]) + self._offset(m) for m in self.mounts}

    def poses(self, times) -> dict[str, np.ndarray]:
        """Mount name -> (N, 3, 3) output rotation relative to the first of ``times``."""
        ang = self.axis_angles(times)
        return {m.name: m.part.pose(ang[m.axis]) for m in self.mounts}

    def violations(self) -> list[str]:
        """Layout problems, each saying what to change: parts off their axis, wanted turns not
        realised, pulleys overlapping, gears not at their centre distance."""
        out = []
        turns = self.turns()
        for a in self.axes:
            if a.turns is not None and not a.main and turns[a.name] != a.turns:
                out.append(f"axis {a.name}: turns {turns[a.name]} per cycle, wanted {a.turns}: "
                           "change the belt or gear ratios on the way to it")
        for m in self.mounts:
            a = self.axis(m.axis)
            lo, hi = m.part.x_extent()
            if m.s + lo < a.x_lo - 1e-9 or m.s + hi > a.x_hi + 1e-9:
                out.append(f"mount {m.name}: spans x {m.s + lo:.1f}..{m.s + hi:.1f} beyond axis "
                           f"{a.name} ({a.x_lo:.1f}..{a.x_hi:.1f}): move s or extend the axis")
        for e in self.edges:
            a, b = self.axis(e.source), self.axis(e.target)
            dist = float(np.hypot(a.y - b.y, a.z - b.z))
            if e.kind == "gear" and abs(dist - e.centre_distance) > 0.05:
                out.append(f"gear {e.source}->{e.target}: axes are {dist:.2f} mm apart, the mesh "
                           f"needs {e.centre_distance:.2f}: move an axis or change teeth/module")
            if e.kind == "belt" and dist < sum(e.diameters) / 2 + FAB.clearance:
                out.append(f"belt {e.source}->{e.target}: axes {dist:.1f} mm apart, pulleys need "
                           f"{sum(e.diameters) / 2 + FAB.clearance:.1f}: move the axes apart")
        return out
