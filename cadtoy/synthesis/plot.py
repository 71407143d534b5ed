"""trajectories.png: target against simulated motion of every handle (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cadtoy.rigid import RigidMotion
from cadtoy.spec.model import Toy

VIEWS = (("front", 0, 1), ("top", 0, 2), ("side", 2, 1))
AXES = "xyz"
MIN_RANGE = 2.0  # mm: the least y range of a displacement plot


def plot_trajectories(path: Path, toy: Toy, simulated: dict[str, RigidMotion]) -> None:
    """One row per handle: its path in the view where it moves most, and its coordinates and
    its component's rotation angle over the cycle; target dashed, simulated solid."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = toy.times
    fig, axes = plt.subplots(len(toy.handles), 2, figsize=(10, 2.9 * len(toy.handles) + 0.6),
                             squeeze=False)
    for row, h in enumerate(toy.handles):
        comp = toy.component(h.component)
        target = comp.motion.apply(h.point[None])[:, 0]
        sim = simulated[h.component].apply(h.point[None])[:, 0]
        spread = [np.ptp(target[:, i]) + np.ptp(target[:, j]) for _, i, j in VIEWS]
        view, i, j = VIEWS[int(np.argmax(spread))]
        ax = axes[row, 0]
        for traj, style, label in ((target, "r--", "target"), (sim, "b-", "simulated")):
            closed = np.vstack([traj, traj[:1]])
            ax.plot(closed[:, i], closed[:, j], style, lw=1.4, label=label)
            ax.plot(traj[0, i], traj[0, j], style[0] + "o", ms=4)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"{AXES[i]} (mm)")
        ax.set_ylabel(f"{AXES[j]} (mm)")
        ax.set_title(f"{h.component} handle, {view} view", fontsize=9)
        ax.grid(alpha=0.3)
        ax = axes[row, 1]
        for k, colour in enumerate(("tab:red", "tab:green", "tab:blue")):
            ax.plot(t, target[:, k] - target[0, k], "--", color=colour, lw=1.2)
            ax.plot(t, sim[:, k] - sim[0, k], "-", color=colour, lw=1.2, label=f"d{AXES[k]}")
        lo, hi = ax.get_ylim()
        if hi - lo < MIN_RANGE:  # a handle that stays put: no rounding noise blown up
            mid = (lo + hi) / 2
            ax.set_ylim(mid - MIN_RANGE / 2, mid + MIN_RANGE / 2)
        ax.set_xlabel("t (cycles)")
        ax.set_ylabel("displacement (mm)")
        angle_t = np.degrees(comp.motion.rotation_angles())
        if angle_t.max() > 0.5:
            twin = ax.twinx()
            twin.plot(t, angle_t, "--", color="tab:gray", lw=1.2)
            twin.plot(t, np.degrees(simulated[h.component].rotation_angles()), "-",
                      color="tab:gray", lw=1.2)
            twin.set_ylabel("rotation (deg, grey)")
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"{toy.name}: target (dashed) against simulated (solid)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
