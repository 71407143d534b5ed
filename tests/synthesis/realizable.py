"""Toys whose target motion is made exactly by known parts, written as specs (the ground truth
the synthesis must recover)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from cadtoy.mechanisms.registry import PARTS
from cadtoy.rigid import RigidMotion

BOX = np.array([240.0, 120.0, 160.0])
AXIS_Y = BOX[1] / 2
FRAMES = 40


def part_motion(part, s: float, z: float, turns: int, frames: int = FRAMES):
    """World handle points (N, 3) and the rigid motion (N frames) the part gives a component."""
    theta = 2 * np.pi * turns * np.arange(frames) / frames
    points = part.handle(theta) + np.array([s, AXIS_Y, z])
    R = part.pose(theta)
    t = points - np.einsum("nij,j->ni", R, points[0])
    return points, RigidMotion(R, t)


def component(name: str, point: np.ndarray, motion: RigidMotion) -> tuple[dict, dict]:
    rows = [[round(float(v), 9) for v in r] for r in motion.rows()]
    rows[0] = [0, 0, 0, 1, 0, 0, 0]
    comp = {"name": name, "parent": "base", "joint": {"type": "free"},
            "shape": {"box": {"center": [float(c) for c in point + [0, 5, 0]],
                              "size": [12, 10, 12]}},
            "motion": {"frames": rows}}
    handle = {"component": name, "connection": "rigid", "point": [float(c) for c in point]}
    return comp, handle


def write_toy(path: Path, name: str, parts: list[tuple], frames: int = FRAMES) -> Path:
    """``parts``: (part, s, z, turns) placed on axes at y = AXIS_Y; one free component each."""
    comps, handles = [], []
    for i, (part, s, z, turns) in enumerate(parts):
        points, motion = part_motion(part, s, z, turns, frames)
        c, h = component(f"c{i}", points[0], motion)
        comps.append(c)
        handles.append(h)
    spec = {"cadtoy": 1, "name": name, "frames": frames,
            "box": {"min": [0, 0, 0], "size": BOX.tolist()},
            "components": comps, "handles": handles}
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


KNOWN = {  # one known part of each type, its follower and a few shape values
    "ellipse_cam": dict(follower="translating_flat", a=24.0, b=16.0, e=6.0, rod=60.0),
    "snail_cam": dict(follower="translating_roller", rod=60.0),
    "double_cam": dict(follower="translating_flat", rod=60.0),
    # a short rod: the default one (50 mm) stands the guide through the top plate
    "crank_slider": dict(follower="coupler", l=30.0),
    "quick_return": dict(follower="slider_z", guide=60.0),  # 90 stands through the top
    "gear": dict(follower="turntable"),
    "belt_pulley": dict(follower="crank", dist=30.0, radius=10.0),  # crank disc under the top
}


def known_part(part_type: str):
    return PARTS[part_type](**KNOWN[part_type]).validate()
