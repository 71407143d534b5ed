"""preview.gif: the mechanism and the features moving over one cycle, rendered headless with
matplotlib (Agg, Poly3DCollection of coarse meshes posed by the kinematics), animated with
pillow. The front wall is left out and the other panels are drawn see-through."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

LIGHT = np.array([0.4, 0.8, 0.45]) / np.linalg.norm([0.4, 0.8, 0.45])
HIDDEN = ("box-front",)
GLASS = {"panel": 0.12, "top": 0.25, "support": 0.35}


def render(asm, meshes: dict, path: Path, box_min, box_max, frames: int = 16,
           size=(640, 480), fps: int = 8) -> Path:
    """Write the GIF of ``frames`` instants over the cycle; returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    from PIL import Image

    items = [(s, meshes[s.name]) for s in asm.solids if s.name in meshes
             and s.name not in HIDDEN and s.name.rsplit("-", 1)[0] not in HIDDEN]  # pieces
    instants = np.unique(np.linspace(0, asm.frames, frames, endpoint=False).astype(int))
    lo = np.asarray(box_min, float)
    hi = np.asarray(box_max, float)
    feats = [meshes[s.name][0] for s in asm.solids if s.kind == "feature" and s.name in meshes]
    if feats:
        allv = np.concatenate(feats)
        lo, hi = np.minimum(lo, allv.min(0)), np.maximum(hi, allv.max(0))
    pad = 0.05 * (hi - lo)
    lo, hi = lo - pad, hi + pad
    fig = plt.figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1], projection="3d")
    images = []
    for f in instants:
        ax.clear()
        ax.set_axis_off()
        tris, colours = [], []
        for s, (V, F) in items:
            M = s.at([f])[0]
            W = V @ M[:3, :3].T + M[:3, 3]
            T = W[F][:, :, [0, 2, 1]]  # matplotlib z up: world (x, z, y)
            n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
            n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
            shade = 0.45 + 0.55 * np.abs(n @ LIGHT[[0, 2, 1]])
            rgb = np.clip(np.asarray(s.colour[:3])[None] * shade[:, None], 0, 1)
            alpha = GLASS.get(s.kind, 1.0)
            tris.append(T)
            colours.append(np.column_stack([rgb, np.full(len(rgb), alpha)]))
        poly = Poly3DCollection(np.concatenate(tris), facecolors=np.concatenate(colours),
                                edgecolors="none", linewidths=0)
        ax.add_collection3d(poly)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[2], hi[2])
        ax.set_zlim(lo[1], hi[1])
        ax.set_box_aspect((hi[0] - lo[0], hi[2] - lo[2], hi[1] - lo[1]), zoom=1.12)
        ax.view_init(elev=22, azim=-62)
        ax.set_title(f"t = {f / asm.frames:.2f}", y=0.92, fontsize=9)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100)
        images.append(Image.open(io.BytesIO(buf.getvalue())).convert("P", palette=Image.ADAPTIVE))
    plt.close(fig)
    path = Path(path)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps),
                   loop=0, optimize=False)
    return path
