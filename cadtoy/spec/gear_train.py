"""The ``gear_train:`` spec extension (docs/gear_train.md): a long gear chain from the main
driving axis to components that turn at exact whole-number speeds (paper 6, "Long Chains",
Figure 8: the clock's 9-gear chain to its hour and minute hands).

``read_gear_train`` parses and validates the raw YAML value, recording every problem in a
``Problems`` with its field path, and returns a frozen ``GearTrain`` (None after a problem).
The loader calls it with the names of the spec's components.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cadtoy.spec.fields import Problems, describe, integer, join, mapping, number, vector

MIN_GEARS = 3
MAX_GEARS = 100  # a longer chain fits no printable toy
MIN_MODULE = 1.5  # mm: the smallest tooth that prints reliably with a 0.4 mm nozzle
DEFAULT_MODULE = 2.0
REQUIRED = ("gears", "driven", "center")
OPTIONAL = ("stroke", "module")


@dataclass(frozen=True, eq=False)
class GearTrain:
    """A requested gear chain, every gear on an axle parallel to x (a chain in a yz plane).

    Attributes:
        gears: number of gears in the chain, 3 .. 100 (the paper's clock: 9).
        driven: (component name, turns per cycle) pairs in spec order; a positive count turns
            the component counter-clockwise seen from +x (right-handed about +x), a negative
            one clockwise. Their ratios are exact: 12 and 1 give exactly 12:1.
        center: (2,) [y, z] mm, world: the common rotation centre of the driven components,
            where the coaxial output gears (the paper's gears A and B) sit.
        stroke: (M, 2) [y, z] mm, world: a polyline the other gears' centres are drawn to
            (M >= 2), or (0, 2) when the spec gives none (layout unguided).
        module: tooth module, mm (pitch diameter = module x teeth), >= 1.5.
    """

    gears: int
    driven: tuple[tuple[str, int], ...]
    center: np.ndarray
    stroke: np.ndarray
    module: float

    def turns(self, name: str) -> int:
        """Turns per cycle requested for the driven component ``name`` (KeyError if absent)."""
        for n, k in self.driven:
            if n == name:
                return k
        raise KeyError(name)


def read_gear_train(p: Problems, raw: object, path: str, component_names: set[str]
                    ) -> GearTrain | None:
    """Parse the ``gear_train`` mapping ``raw`` found at field path ``path`` (normally
    "gear_train"); ``component_names`` are the spec's component names. Every problem is
    recorded in ``p``; returns None if there was any."""
    before = len(p.lines)
    raw = mapping(p, raw, path, required=REQUIRED, optional=OPTIONAL)
    if raw is None:
        return None
    gears = integer(p, raw["gears"], join(path, "gears"), ge=MIN_GEARS, le=MAX_GEARS) \
        if "gears" in raw else None
    driven = _driven(p, raw["driven"], join(path, "driven"), component_names) \
        if "driven" in raw else None
    if gears is not None and driven and gears < len(driven) + 1:
        p.add(join(path, "gears"), f"{gears} gears cannot drive {len(driven)} components: "
              f"need at least {len(driven) + 1} (one driving gear and one per driven component)")
    center = vector(p, raw["center"], join(path, "center"), n=2) if "center" in raw else None
    stroke = (_stroke(p, raw["stroke"], join(path, "stroke")) if "stroke" in raw
              else np.zeros((0, 2)))
    module = number(p, raw.get("module", DEFAULT_MODULE), join(path, "module"), ge=MIN_MODULE)
    if len(p.lines) > before or gears is None or driven is None or center is None \
            or stroke is None or module is None:
        return None
    for a in (center, stroke):
        a.setflags(write=False)
    return GearTrain(gears, driven, center, stroke, module)


def _driven(p: Problems, raw: object, path: str, names: set[str]
            ) -> tuple[tuple[str, int], ...] | None:
    if not isinstance(raw, dict) or not raw:
        p.add(path, "expected a non-empty mapping of component name to turns per cycle, "
              f"got {describe(raw)}")
        return None
    before = len(p.lines)
    out = []
    for name, turns in raw.items():
        sub = join(path, str(name))
        if not isinstance(name, str):
            p.add(path, f"expected component names as keys, got {describe(name)}")
            continue
        if name not in names:
            p.add(sub, f"unknown component {name!r}")
        k = integer(p, turns, sub)
        if k is not None and k == 0:
            p.add(sub, "turns per cycle must be a nonzero integer (a component that does not "
                  "turn needs no gear train)")
        elif k is not None:
            out.append((name, k))
    return None if len(p.lines) > before else tuple(out)


def _stroke(p: Problems, raw: object, path: str) -> np.ndarray | None:
    if not isinstance(raw, list) or len(raw) < 2:
        n = (f"{len(raw)} point{'' if len(raw) == 1 else 's'}" if isinstance(raw, list)
             else describe(raw))
        p.add(path, f"expected a list of at least 2 [y, z] points, got {n}")
        return None
    before = len(p.lines)
    points = [vector(p, v, f"{path}[{i}]", n=2) for i, v in enumerate(raw)]
    if len(p.lines) > before:
        return None
    out = np.array(points, float)
    if not np.linalg.norm(np.diff(out, axis=0), axis=1).sum() > 0.0:
        p.add(path, "the stroke has zero length (all its points coincide)")
        return None
    return out
