"""Parts wedged against each other on their axis get half the part slides, by small steps."""

from __future__ import annotations

import numpy as np

from cadtoy.spec import load_toy
from cadtoy.synthesis import moves
from cadtoy.synthesis.initialize import initialize
from cadtoy.synthesis.moves import Proposals
from tests.conftest import EXAMPLES


def _slides(init, gap: float, n: int = 600) -> np.ndarray:
    """The x moves of the part slides with the two parts ``gap`` mm apart along x."""
    design = init.design
    p, q = design.parts[:2]
    assert p.axis == q.axis
    a = design.axis(p.axis)
    mid = (a.x_lo + a.x_hi) / 2
    extents = {p.name: np.array([mid - 10.0, mid]), q.name: np.array([mid + gap, mid + 20.0])}
    proposals = Proposals(init.toy, init.categories, {}, np.random.default_rng(4))
    out = []
    for _ in range(n):
        new = proposals.layout(design, extents)
        if new is not None and new.axes == design.axes:
            out += [new.part(r.name).s - r.s for r in (p, q) if new.part(r.name).s != r.s]
    return np.array(out)


def test_parts_close_to_a_neighbour_also_take_small_slides():
    init = initialize(load_toy(EXAMPLES / "lazy-drawer-1" / "toy.yaml"),
                      np.random.default_rng(0))
    diag = init.toy.box.diagonal
    delta = moves.NEAR * diag
    wedged = _slides(init, 0.1 * moves.NEAR_GAP * delta)
    free = _slides(init, 2.0 * delta)
    assert len(wedged) > 100 and len(free) > 100
    small = [float(np.mean(np.abs(d) < delta)) for d in (wedged, free)]
    # σ = δ for about half the wedged part's slides (P(|d| < δ) = 0.68 for those), against
    # σ = LENGTH_STEP of the diagonal (P ≈ 0.16) for every slide of a part with room
    assert small[0] > 0.35 > 0.27 > small[1]
