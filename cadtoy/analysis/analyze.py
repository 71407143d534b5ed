"""Target analysis entry point (paper 5.2): per-handle period, PCA, primitive fits and Table 1
category, then the driving axes."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from cadtoy.analysis.axes import DrivingAxis, driving_axes
from cadtoy.analysis.classify import CANDIDATES, Category, categorize, choose
from cadtoy.analysis.pca import Pca, pca
from cadtoy.analysis.period import peak_k, turns_k
from cadtoy.analysis.primitives import Fit, fit_circle, fit_ellipse, fit_helix, fit_line
from cadtoy.analysis.tolerance import DEFAULT, Tolerance
from cadtoy.spec.model import Box


@dataclass(frozen=True, eq=False)
class HandleProbe:
    """A handle given by its point and its component's motion, so that a handle sitting on a
    rotation centre can be classified from a perturbed point (paper 5.2).

    ``point``: (3,) frame-0 world position, mm. ``trajectory_of``: maps any frame-0 world point
    (3,) to its (N, 3) trajectory under the component's target motion, e.g.
    ``lambda p: motion.apply(p[None])[:, 0]``.

    Use a probe for a rigid connection, where the part drives the component's orientation too.
    A translational or slotted connection drives the point only (the component's rotation
    comes from its parent or its hinge): pass its plain trajectory. The crocodile's boy, sliding
    up and down on the turning plate through the plate's centre, is linear y as a trajectory but
    a tilted ellipse as a probe.
    """

    point: np.ndarray
    trajectory_of: Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True, eq=False)
class HandleAnalysis:
    """What target analysis found for one handle.

    Attributes:
        name: the handle's name.
        points: (N, 3) the analysed trajectory, mm (the perturbed point's when ``offset`` is set).
        center: (3,) m_i, the mean of the handle's own (unperturbed) trajectory, mm.
        k: repetitions per cycle (period 1/k, :func:`~cadtoy.analysis.period.turns_k`); 0 when
            static.
        k_peak: the paper's FFT frequency of maximum modulus (0 when static); equals ``k`` unless
            weaker frequencies that are not its harmonics are present.
        pca: principal axes, dimension (point / line / planar / space) and world plane; the
            ``planar`` and ``plane`` properties are its verdict.
        fits: every primitive fitted, each with its ``rms`` orthogonal residual, mm: the line;
            circle (or arc) and ellipse unless the points are collinear; the helix unless they
            are coplanar (all within ``tol.static`` x scale). The choice among them is by
            residual with a preference for the simpler (:func:`~cadtoy.analysis.classify.choose`),
            so a nearly planar helix segment is still a helix when the helix fits clearly better.
        primitive: the chosen primitive: "point" (static), "line", "circle", "arc", "ellipse" or
            "helix".
        category: Table 1 category, "static" or "unsupported".
        nearest: the Table 1 category closest to the motion (== category when supported; None
            when static).
        candidates: part types of ``nearest`` (Table 1).
        reason: why the category is unsupported, else "".
        offset: (3,) the perturbation added to the handle point before classifying (the handle
            sat on a rotation centre), else None.
    """

    name: str
    points: np.ndarray
    center: np.ndarray
    k: int
    k_peak: int
    pca: Pca
    fits: tuple[Fit, ...]
    primitive: str
    category: str
    nearest: str | None
    candidates: tuple[str, ...]
    reason: str
    offset: np.ndarray | None

    @property
    def period(self) -> Fraction | None:
        """Period as a fraction of the cycle, 1/k; None when static."""
        return Fraction(1, self.k) if self.k else None

    @property
    def planar(self) -> bool:
        return self.pca.planar

    @property
    def plane(self) -> str | None:
        return self.pca.plane

    def fit(self, kind: str) -> Fit | None:
        """The fit of ``kind`` ("line", "circle" or "arc", "ellipse", "helix"), None if absent."""
        return next((f for f in self.fits if f.kind == kind), None)

    @property
    def best(self) -> Fit | None:
        """The fit of the chosen primitive (None when static)."""
        return self.fit(self.primitive)


@dataclass(frozen=True, eq=False)
class Analysis:
    """Result of :func:`analyze`: ``handles`` in input order, ``axes`` main axis first."""

    handles: tuple[HandleAnalysis, ...]
    axes: tuple[DrivingAxis, ...]
    box: Box
    tol: Tolerance

    def handle(self, name: str) -> HandleAnalysis:
        for h in self.handles:
            if h.name == name:
                return h
        raise KeyError(name)

    def axis(self, name: str) -> DrivingAxis:
        for a in self.axes:
            if a.name == name:
                return a
        raise KeyError(name)

    @property
    def main(self) -> DrivingAxis | None:
        return next((a for a in self.axes if a.main), None)

    def axis_of(self, handle: str) -> DrivingAxis | None:
        """The axis driving ``handle`` (None for a static handle)."""
        return next((a for a in self.axes if handle in a.handles), None)


def _trajectory(name: str, points) -> np.ndarray:
    p = np.array(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 4:
        raise ValueError(
            f"handle {name!r}: the trajectory must be (N, 3) with N >= 4 frames; got {p.shape}"
        )
    if not np.all(np.isfinite(p)):
        raise ValueError(f"handle {name!r}: the trajectory has NaN or infinite values")
    p.setflags(write=False)
    return p


def _classify(points: np.ndarray, scale: float, tol: Tolerance) -> dict:
    """Period, PCA, fits, chosen primitive and category of one (N, 3) trajectory."""
    p = pca(points, scale, tol)
    flat = tol.static * scale  # spreads at most this are exactly collinear / coplanar
    fits: list[Fit | None] = []
    if p.dim >= 1:
        fits.append(fit_line(points, p))
    if p.sigma[1] > flat:
        fits += [fit_circle(points, p), fit_ellipse(points, p)]
    if p.sigma[2] > flat:
        fits.append(fit_helix(points, p))
    fits = tuple(f for f in fits if f is not None)
    best = choose(fits, p, len(points), tol)
    cat = categorize(best, p, tol)
    primitive = "point" if best is None else best.kind
    if cat.name == "unsupported" and primitive != "helix" and _on_y_cylinder(points, p, tol):
        primitive = "helix"
        cat = Category("helical_y", "helical_y", CANDIDATES["helical_y"])
    return dict(
        points=points, k=turns_k(points, scale, tol), k_peak=peak_k(points, scale, tol), pca=p,
        fits=fits, primitive=primitive, category=cat.name,
        nearest=cat.nearest, candidates=cat.candidates, reason=cat.reason,
    )


def _on_y_cylinder(points: np.ndarray, p: Pca, tol: Tolerance) -> bool:
    """A closed helical motion (paper Table 1, helical (y)): the points turn about a vertical
    axis on a circle in xz, by at least a quarter turn, while y rises and falls (a follower
    rod that lifts and spins). A true helix cannot close over a cycle, so this curve on a
    cylinder is what a periodic helical handle traces."""
    xz = points[:, [0, 2]]
    A = np.column_stack([2 * xz, np.ones(len(xz))])
    sol, *_ = np.linalg.lstsq(A, (xz**2).sum(1), rcond=None)
    c = sol[:2]
    r = float(np.sqrt(max(sol[2] + c @ c, 0.0)))
    d = np.linalg.norm(xz - c, axis=1)
    if r <= 0 or float(np.sqrt(np.mean((d - r) ** 2))) > tol.fit * p.extent:
        return False
    angles = np.unwrap(np.arctan2(xz[:, 1] - c[1], xz[:, 0] - c[0]))
    swing = float(angles.max() - angles.min())
    rise = float(np.ptp(points[:, 1]))
    return swing >= np.pi / 2 and rise > tol.fit * p.extent and r > tol.fit * p.extent


def _rotation_offset(
    name: str, probe: HandleProbe, points: np.ndarray, scale: float, tol: Tolerance
) -> np.ndarray | None:
    """The offset (3,) along the world axis that best reveals the component's rotation about the
    handle point, or None when the component does not rotate: the perturbed trajectory is then
    the handle's own ``points`` translated, within ``tol.planar`` x the offset (about 3 deg)."""
    delta = tol.perturb * scale
    best, best_dev = None, tol.planar * delta
    for e in np.eye(3):
        moved = _trajectory(name, probe.trajectory_of(probe.point + delta * e))
        dev = float(np.sqrt(np.mean(((moved - points - delta * e) ** 2).sum(axis=1))))
        if dev > best_dev:
            best, best_dev = delta * e, dev
    return best


def analyze_handle(
    name: str, source: np.ndarray | HandleProbe, scale: float, tol: Tolerance = DEFAULT
) -> HandleAnalysis:
    """Analyse one handle: ``source`` is its (N, 3) trajectory, mm, or a :class:`HandleProbe`;
    ``scale`` mm (the box diagonal) sets the static threshold and the perturbation.

    With a probe, a handle whose trajectory is static or a line while its component rotates
    about it (a turntable's centre, a turning rod's axis) is classified from the point moved by
    ``tol.perturb`` x ``scale`` along the world axis that shows the rotation best.
    """
    probe = source if isinstance(source, HandleProbe) else None
    own = _trajectory(name, source.trajectory_of(source.point) if probe else source)
    center = own.mean(axis=0)
    center.setflags(write=False)
    result = _classify(own, scale, tol)
    offset = None
    if probe is not None and result["primitive"] in ("point", "line"):
        offset = _rotation_offset(name, probe, own, scale, tol)
        if offset is not None:
            offset.setflags(write=False)
            moved = _trajectory(name, probe.trajectory_of(probe.point + offset))
            result = _classify(moved, scale, tol)
    return HandleAnalysis(name=name, center=center, offset=offset, **result)


def analyze(
    handles: Mapping[str, np.ndarray | HandleProbe], box: Box, tol: Tolerance = DEFAULT
) -> Analysis:
    """Paper 5.2 target analysis of every handle and the driving-axis initialisation.

    Args:
        handles: name -> (N, 3) trajectory over one cycle (t_j = j / N), mm, or a
            :class:`HandleProbe` (enables the rotation-centre perturbation).
        box: the assembly box; its diagonal scales the static threshold, the mean-shift radius
            and the perturbation.
        tol: thresholds.

    Raises:
        ValueError: a trajectory that is not (N, 3), N >= 4, finite.
    """
    scale = box.diagonal
    results = tuple(analyze_handle(n, s, scale, tol) for n, s in handles.items())
    axes = driving_axes([(h.name, h.center, h.k) for h in results], box, tol)
    return Analysis(results, axes, box, tol)
