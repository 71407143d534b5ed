"""Motion category and candidate part types of a fitted trajectory (paper 5.2, Table 1)."""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from cadtoy.analysis.pca import Pca
from cadtoy.analysis.primitives import Fit
from cadtoy.analysis.tolerance import DEFAULT, Tolerance
from cadtoy.mechanisms.fitting import CANDIDATES as PART_OPTIONS

CANDIDATES = MappingProxyType({
    category: tuple(dict.fromkeys(part for part, _ in options))
    for category, options in PART_OPTIONS.items()
})
"""Table 1: motion category -> part types that produce it (the part types of the mechanism
library's (part type, follower) table, in its order)."""

# Per primitive: (category, world axis 0/1/2 = x/y/z) that the primitive's characteristic vector
# (line direction, plane normal, helix axis) must be parallel to.
_RULES = {
    "line": (("linear_y", 1), ("linear_z", 2)),
    "circle": (("rotary_xz", 1), ("rotary_yz", 0)),
    "arc": (("oscillating_xy", 2), ("oscillating_yz", 0)),
    "ellipse": (("elliptical_yz", 0),),
    "helix": (("helical_y", 1),),
}
_ORDER = ("line", "circle", "arc", "ellipse", "helix")  # preference: planar and simple first
_RESOLVED = 3.0  # a shape feature smaller than this x the residual is noise, not shape
PARAMETERS = MappingProxyType({"line": 4, "circle": 6, "arc": 6, "ellipse": 8, "helix": 7})
"""Shape parameters of each primitive in 3D (besides one foot-point parameter per point)."""


@dataclass(frozen=True)
class Category:
    """``name``: a :data:`CANDIDATES` key, "static" (nothing to drive) or "unsupported";
    ``nearest``: the Table 1 category closest to the motion (``name`` itself when supported, None
    when static); ``candidates``: the part types of ``nearest``; ``reason``: why it is unsupported
    ("" otherwise)."""

    name: str
    nearest: str | None
    candidates: tuple[str, ...]
    reason: str = ""


STATIC = Category("static", None, (), "")


def characteristic(fit: Fit) -> np.ndarray:
    """(3,) the unit vector that places a primitive in Table 1: a line's direction, a circle's,
    arc's or ellipse's plane normal, a helix's axis."""
    if fit.kind == "line":
        return fit.direction
    return fit.axis if fit.kind == "helix" else fit.normal


def _eligible(fit: Fit) -> bool:
    """Rule out shapes that fit noise rather than motion: an ellipse whose minor semi-axis, or a
    helix whose radius, is within ``_RESOLVED`` x its residual (the points of a noisy line hop
    between the two sides of a thin ellipse, or round a thin tube); an ellipse the motion does
    not go round; a helix of more than one turn (a tight coil is another tube)."""
    if fit.kind == "ellipse":
        return fit.winding != 0 and fit.b > _RESOLVED * fit.rms
    if fit.kind == "helix":
        return fit.swing < 2 * np.pi and fit.radius > _RESOLVED * fit.rms
    return True


def _evidence(simple: Fit, general: Fit, frames: int) -> float:
    """F statistic of the residual reduction from ``simple`` to the more general ``general``:
    3N residual coordinates less N foot-point parameters leave 2N - p degrees of freedom."""
    dof = 2 * frames - PARAMETERS[general.kind]
    if dof <= 0:
        return 0.0
    rss_s, rss_g = simple.rms**2, general.rms**2
    if rss_g == 0.0:
        return np.inf if rss_s > 0.0 else 0.0
    return (rss_s - rss_g) / (PARAMETERS[general.kind] - PARAMETERS[simple.kind]) / (rss_g / dof)


def choose(fits: tuple[Fit, ...], pca: Pca, frames: int, tol: Tolerance = DEFAULT) -> Fit | None:
    """The best primitive for a trajectory of ``frames`` points: the first in the order line,
    circle/arc, ellipse, helix that is the best fit (smallest RMS), or is within ``tol.exact`` x
    extent, or has fewer parameters than the best fit and is not significantly worse (F statistic
    at most ``tol.evidence``). Degenerate ellipses and helices are not considered
    (:func:`_eligible`). None for a static trajectory (no fits)."""
    pool = [f for f in fits if _eligible(f)]
    if not pool:
        return None
    best = min(pool, key=lambda f: f.rms)

    def acceptable(f: Fit) -> bool:
        if f is best or f.rms <= tol.exact * pca.extent:
            return True
        fewer = PARAMETERS[f.kind] < PARAMETERS[best.kind]
        return fewer and _evidence(f, best, frames) <= tol.evidence

    return min(filter(acceptable, pool), key=lambda f: _ORDER.index(f.kind))


def categorize(fit: Fit | None, pca: Pca, tol: Tolerance = DEFAULT) -> Category:
    """Table 1 category of the chosen primitive ``fit`` (None: static)."""
    if fit is None:
        return STATIC
    v = characteristic(fit)
    name, axis = max(_RULES[fit.kind], key=lambda rule: abs(v[rule[1]]))
    candidates = CANDIDATES[name]
    if fit.rms > tol.fit * pca.extent:
        reason = (
            f"no primitive fits: best {fit.kind} residual {fit.rms:.3g} mm"
            f" > {tol.fit:g} x extent {pca.extent:.3g} mm"
        )
        return Category("unsupported", name, candidates, reason)
    misalign = np.degrees(np.arccos(min(1.0, abs(float(v[axis])))))
    if misalign > np.degrees(tol.angle):
        what = "direction" if fit.kind == "line" else "axis" if fit.kind == "helix" else "normal"
        reason = (
            f"{fit.kind} {what} ({v[0]:.2f}, {v[1]:.2f}, {v[2]:.2f}) is {misalign:.0f} deg"
            f" from {'xyz'[axis]}: not in Table 1"
        )
        return Category("unsupported", name, candidates, reason)
    return Category(name, name, candidates)
