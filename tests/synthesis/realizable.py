"""Toys whose target motion is made exactly by known parts, written as specs (the ground truth
the synthesis must recover)."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
import yaml

from cadtoy.mechanisms.registry import PARTS
from cadtoy.rigid import RigidMotion
from cadtoy.spec import load_toy
from cadtoy.synthesis.design import AxisState, Design, PlacedPart
from cadtoy.synthesis.evaluate import Evaluator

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


POLE_S, POLE_Z = 160.0, 80.0


def pole_toy(folder: Path, ox: float = -40.0, block: bool = False):
    """A crank-slider coupler (arm mu = 17 mm across the rod) driving a thin 5 x 40 x 5 pole
    whose edge holds the handle, ``ox`` mm along x from the rod; with ``block``, a fixed
    component the peg passes through on its way. (toy, design, its evaluator)."""
    part = PARTS["crank_slider"](follower="coupler", r=8.0, l=50.0, e=6.0, guide=0.0,
                                 lam=-0.5, mu=17.0, ox=ox).validate()
    points, _ = part_motion(part, POLE_S, POLE_Z, 1, FRAMES)
    rows = [[*map(float, t), 1.0, 0.0, 0.0, 0.0] for t in points - points[0]]
    p0 = points[0]
    comps = [{"name": "pole", "parent": "base", "joint": {"type": "free"},
              "shape": {"box": {"center": [float(p0[0]) + 1.0, float(p0[1]) + 21.0,
                                           float(p0[2]) + 1.0], "size": [5, 40, 5]}},
              "motion": {"frames": rows}}]
    if block:  # on the peg, halfway between the rod and the pole, over the whole stroke
        mid = (points.min(0) + points.max(0)) / 2
        comps.append({"name": "block", "parent": "base", "joint": {"type": "fixed"},
                      "shape": {"box": {"center": [POLE_S + ox / 2, float(mid[1]), float(mid[2])],
                                        "size": [4, 60, 60]}}})
    spec = {"cadtoy": 1, "name": "pole", "frames": FRAMES,
            "box": {"min": [0, 0, 0], "size": BOX.tolist()}, "components": comps,
            "handles": [{"component": "pole", "connection": "translational",
                         "point": [float(c) for c in p0]}]}
    path = folder / "pole.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    toy = load_toy(path)
    axis = AxisState("axis-1", AXIS_Y, POLE_Z, 0.0, float(BOX[0]), Fraction(1), True)
    design = Design((axis,), (PlacedPart("crank_slider-1", part, "axis-1", POLE_S, drives="pole"),))
    return toy, design, Evaluator(toy, {a.name: a.position for a in design.axes})
