"""Proposal moves of paper 5.4: shape (with 5.5's constrained sampling and per-part adaptive
Gaussians), layout (an axis in yz, a part along its axis) and topology (type change)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from cadtoy.mechanisms.base import Part
from cadtoy.mechanisms.fitting import candidates_for, fit_part
from cadtoy.spec.model import Toy
from cadtoy.synthesis.design import Design, PlacedPart
from cadtoy.synthesis.initialize import part_target

ANGLE_STEP = np.radians(15.0)  # δ_s for angles (paper 5.4)
LENGTH_STEP = 1.0 / 20.0  # δ_s for lengths, of the box diagonal
REFIT_EVALS = 40  # optimiser iterations of one constrained-sampling refit


def _key(p: PlacedPart) -> tuple[str, str, str]:
    """Adaptive step sizes belong to a part of one type and follower."""
    return (p.name, p.part.TYPE, p.part.follower)


@dataclass
class Proposals:
    """Move generator for one toy; ``sigma`` holds the adaptive per-part, per-parameter
    standard deviations (paper 5.5), ``history`` the samples they are estimated from."""

    toy: Toy
    categories: dict[str, str]
    slot_targets: dict[str, np.ndarray]  # component -> (N, 3) drive line of a slotted handle
    rng: np.random.Generator
    constrained: bool = True
    sigma: dict[tuple, np.ndarray] = field(default_factory=dict)
    history: dict[tuple, list[tuple[np.ndarray, float]]] = field(default_factory=dict)
    _specs: dict[tuple, tuple] = field(default_factory=dict)

    @property
    def diag(self) -> float:
        return self.toy.box.diagonal

    def specs(self, part: Part) -> tuple:
        """The continuous parameters' specs of a part type and follower (cached)."""
        key = (part.TYPE, part.follower)
        if key not in self._specs:
            self._specs[key] = part.param_specs(self.toy.box.size)[:len(part.names())]
        return self._specs[key]

    def default_sigma(self, part: Part) -> np.ndarray:
        return np.array([ANGLE_STEP if s.kind == "angle" else LENGTH_STEP * self.diag
                         for s in self.specs(part)])

    def target(self, design: Design, p: PlacedPart) -> np.ndarray:
        """(N, 3) where the part's handle should go, local frame: the target motion of the
        current attachment point (paper 5.5 uses the actual, not the initial handle); for a
        slotted handle, the drive line found at initialisation."""
        if p.drives in self.slot_targets:
            return self.slot_targets[p.drives] - design.offset(p)
        theta = design.axis(p.axis).angles(self.toy.times)
        point = p.part.handle(theta[:1])[0] + design.offset(p)
        handle = next(h for h in self.toy.handles if h.component == p.drives)
        return part_target(self.toy, handle, point) - design.offset(p)

    # --- shape ----------------------------------------------------------------------------
    def shape(self, design: Design, p: PlacedPart, refit: bool = True) -> PlacedPart | None:
        """Change one parameter by a Gaussian step, then (``refit`` and constrained sampling
        on) refit the others with it fixed; None when the result is infeasible."""
        part = p.part
        names = part.names()
        if not names:
            return None
        specs = self.specs(part)
        i = int(self.rng.integers(len(names)))
        sigma = self.sigma.get(_key(p), self.default_sigma(part))[i]
        v = part.vector()
        v[i] = float(np.clip(v[i] + self.rng.normal(0.0, sigma), specs[i].lo, specs[i].hi))
        new = part.with_vector(v)
        slotted = p.drives is not None and self._connection(p) == "slotted"
        if refit and self.constrained and p.drives is not None and not slotted:
            theta = design.axis(p.axis).angles(self.toy.times)
            fit = fit_part(part.TYPE, part.follower, self.target(design, p), theta,
                           self.toy.box.size, self.rng, fixed={names[i]: v[i]}, init=new,
                           starts=1, max_evals=REFIT_EVALS)
            new = fit.part
        if new.violations():
            return None
        return p.replace(part=new)

    def _connection(self, p: PlacedPart) -> str:
        return next(h.connection for h in self.toy.handles if h.component == p.drives)

    def record(self, p: PlacedPart, cost: float) -> None:
        self.history.setdefault(_key(p), []).append((p.part.vector(), cost))

    def adapt(self) -> None:
        """Re-estimate each part's step sizes from its best 30% samples (paper 5.5)."""
        for key, samples in self.history.items():
            if len(samples) < 6:
                continue
            samples.sort(key=lambda s: s[1])
            top = np.array([s[0] for s in samples[:max(3, int(0.3 * len(samples)))]])
            if top.ndim != 2 or top.shape[1] == 0:
                continue
            floor = 1e-3 * LENGTH_STEP * self.diag
            self.sigma[key] = np.maximum(top.std(0), floor)
        self.history.clear()

    # --- layout ---------------------------------------------------------------------------
    def layout(self, design: Design) -> Design | None:
        """Slide one axis in yz, or one part along its axis (equal odds)."""
        step = LENGTH_STEP * self.diag
        lo, hi = self.toy.box.min, self.toy.box.max
        if self.rng.random() < 0.5:
            a = design.axes[int(self.rng.integers(len(design.axes)))]
            y, z = np.array([a.y, a.z]) + self.rng.normal(0.0, step, 2)
            margin = 0.1 * self.toy.box.size
            if not (lo[1] + margin[1] < y < hi[1] - margin[1]
                    and lo[2] + margin[2] < z < hi[2] - margin[2]):
                return None
            return design.with_axis(dataclasses.replace(a, y=float(y), z=float(z)))
        p = design.parts[int(self.rng.integers(len(design.parts)))]
        a = design.axis(p.axis)
        s = p.s + float(self.rng.normal(0.0, step))
        ext = p.part.x_extent()
        if not (a.x_lo <= s + ext[0] and s + ext[1] <= a.x_hi):
            return None
        return design.with_part(p.replace(s=s))

    # --- topology -------------------------------------------------------------------------
    def type_change(self, design: Design) -> PlacedPart | None:
        """Replace a part by another type (or follower) that makes the same motion category,
        fitted afresh (the caller then runs the delayed-rejection shape moves)."""
        driving = [p for p in design.parts if p.drives is not None]
        if not driving:
            return None
        p = driving[int(self.rng.integers(len(driving)))]
        category = self.categories[p.drives]
        options = [c for c in candidates_for(category) if c[0] in self.toy.options.parts
                   and c != (p.part.TYPE, p.part.follower)]
        if not options:
            return None
        part_type, follower = options[int(self.rng.integers(len(options)))]
        theta = design.axis(p.axis).angles(self.toy.times)
        try:
            fit = fit_part(part_type, follower, self.target(design, p), theta,
                           self.toy.box.size, self.rng, starts=1)
        except ValueError:
            return None
        if not fit.feasible:
            return None
        return p.replace(part=fit.part)
