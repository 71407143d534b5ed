"""trajectories.png: target against simulated handle trajectories (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_trajectories(path: Path, title: str, targets: dict[str, np.ndarray],
                      simulated: dict[str, np.ndarray]) -> None:
    """One row per handle: front view (x, y) and side view (z, y). Arrays are (N, 3) mm."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(targets)
    fig, axes = plt.subplots(len(names), 2, figsize=(8, 2.8 * len(names) + 0.6), squeeze=False)
    for row, name in enumerate(names):
        for col, (i, label) in enumerate(((0, "x"), (2, "z"))):
            ax = axes[row, col]
            for traj, style, what in ((targets[name], "r--", "target"),
                                      (simulated.get(name), "b-", "simulated")):
                if traj is None:
                    continue
                closed = np.vstack([traj, traj[:1]])
                ax.plot(closed[:, i], closed[:, 1], style, lw=1.4, label=what)
                ax.plot(traj[0, i], traj[0, 1], style[0] + "o", ms=4)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel(f"{label} (mm)")
            ax.set_ylabel("y (mm)")
            ax.set_title(f"{name}: {'front' if col == 0 else 'side'} view", fontsize=9)
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
