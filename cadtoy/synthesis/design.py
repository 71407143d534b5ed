"""The state the annealer walks: driving axes and the parts placed on them (paper 4.2, 5.1)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from cadtoy.mechanisms.base import Part


@dataclass(frozen=True)
class AxisState:
    """A driving axis parallel to x through (y, z), from x_lo to x_hi, mm, turning ``turns``
    times per cycle; every axis but the main one is belt-driven from ``parent``."""

    name: str
    y: float
    z: float
    x_lo: float
    x_hi: float
    turns: Fraction
    main: bool = False
    parent: str | None = None

    def angles(self, times: np.ndarray) -> np.ndarray:
        """(N,) axis angle θ(t) = 2π k t, rad, at ``times`` (N,) cycles."""
        return 2.0 * np.pi * float(self.turns) * np.asarray(times, float)

    @property
    def position(self) -> np.ndarray:
        return np.array([self.y, self.z])


@dataclass(frozen=True, eq=False)
class PlacedPart:
    """A part mounted at x = ``s`` on ``axis``. ``drives`` is the component whose handle it
    moves (None for parts that only transmit motion); ``to_axis`` is the driven axis of a
    belt-pulley. The handle's attachment point on the component is where the part's handle is at
    frame 0, so moving or reshaping the part moves it (paper 5.4, kept within the region).
    A gear system that ``shares`` another's driving bevel gear (paper 5.4 merge: two gear pairs
    become one gear driving two) sits at the same x and is not counted as a part of its own."""

    name: str
    part: Part
    axis: str
    s: float
    drives: str | None = None
    to_axis: str | None = None
    shares: str | None = None  # a gear system merged with this one: one driving bevel for both

    @property
    def type(self) -> str:
        return self.part.TYPE

    def replace(self, **changes) -> PlacedPart:
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True, eq=False)
class Design:
    """Axes (the main one first) and parts."""

    axes: tuple[AxisState, ...]
    parts: tuple[PlacedPart, ...]

    def axis(self, name: str) -> AxisState:
        for a in self.axes:
            if a.name == name:
                return a
        raise KeyError(name)

    def part(self, name: str) -> PlacedPart:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(name)

    def offset(self, p: PlacedPart) -> np.ndarray:
        """(3,) world position of the part's local origin."""
        a = self.axis(p.axis)
        return np.array([p.s, a.y, a.z])

    def with_part(self, new: PlacedPart, old: str | None = None) -> Design:
        """A copy with part ``old`` (default: the one named like ``new``) replaced by ``new``."""
        old = new.name if old is None else old
        return Design(self.axes, tuple(new if p.name == old else p for p in self.parts))

    def with_axis(self, new: AxisState) -> Design:
        return Design(tuple(new if a.name == new.name else a for a in self.axes), self.parts)

    @property
    def merged_pairs(self) -> frozenset[tuple[str, str]]:
        return frozenset(tuple(sorted((p.name, p.shares))) for p in self.parts if p.shares)

    def on_axis(self, name: str) -> list[PlacedPart]:
        return [p for p in self.parts if p.axis == name or p.to_axis == name]
