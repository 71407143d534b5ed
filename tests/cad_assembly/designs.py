"""Small designs built directly from known parts (no synthesis): the toy's target motion is
made exactly by the parts (tests/synthesis/realizable.py), the Design places them, and the
synthesis' own evaluator simulates them."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np

from cadtoy.mechanisms.registry import PARTS
from cadtoy.spec import load_toy
from cadtoy.synthesis.design import AxisState, Design, PlacedPart
from cadtoy.synthesis.evaluate import Evaluator
from tests.synthesis.realizable import AXIS_Y, BOX, write_toy

# (type, fields): parameters chosen so that the parts fit the 240 x 80 x 160 box
PARTS_OF = {
    "cams": [("ellipse_cam", dict(follower="translating_flat", a=24.0, b=16.0, e=6.0, rod=60.0)),
             ("snail_cam", dict(follower="translating_roller", rod=60.0, roller=3.0, k=0.7,
                                r0=15.0, h=8.0)),
             ("double_cam", dict(follower="translating_flat", rod=60.0, a1=22.0, b1=16.0, e1=4.0,
                                 a2=18.0, b2=14.0, e2=4.0))],
    "linkages": [("crank_slider", dict(follower="slider", r=8.0, l=20.0, e=0.0, guide=0.0,
                                       ext=60.0, ox=0.0)),
                 ("quick_return", dict(follower="slider_z", r=10.0, d=35.0, pivot=np.pi / 2,
                                       guide=55.0, ext=0.0, lat=50.0, ox=0.0))],
    "gear": [("gear", dict(follower="turntable", bevel=(18, 18), spur=(18, 24), module=2.0,
                           heading=0.4, radius=15.0, height=80.0))],
    "rockers": [("ellipse_cam", dict(follower="rocker_z", a=22.0, b=18.0, e=4.0, pivot_x=-40.0,
                                     pivot_y=26.0, arm=70.0, arm_angle=1.2)),
                ("snail_cam", dict(follower="rocker_x", r0=15.0, h=8.0, k=0.7, roller=3.0,
                                   pivot_y=33.0, pivot_z=-40.0, arm=70.0, arm_angle=-0.9))],
}
SPOTS = {1: [120.0], 2: [70.0, 170.0], 3: [50.0, 120.0, 190.0]}
Z = 80.0


def design(kind: str, folder: Path):
    """(toy, design, evaluation) of one of ``PARTS_OF`` on one axis, or "belt": a belt from the
    main axis to a partial second one carrying a roller cam."""
    main = AxisState("axis-1", AXIS_Y, Z, 0.0, float(BOX[0]), Fraction(1), True)
    if kind == "belt":
        cam = PARTS["ellipse_cam"](follower="translating_roller", a=24.0, b=20.0, e=4.0,
                                   rod=60.0, roller=5.0).validate()
        belt = PARTS["belt_pulley"](d1=24, d2=24, dist=40.0, heading=np.pi / 2, radius=0.0,
                                    ox=0.0).validate()
        path = write_toy(folder / "belt.yaml", "belt", [(cam, 160.0, Z + 40.0, 1)])
        second = AxisState("axis-2", AXIS_Y, Z + 40.0, 100.0, float(BOX[0]), Fraction(1),
                           False, "axis-1")
        d = Design((main, second), (
            PlacedPart("belt_pulley-1", belt, "axis-1", 120.0, to_axis="axis-2"),
            PlacedPart("ellipse_cam-1", cam, "axis-2", 160.0, drives="c0")))
    else:
        parts = [PARTS[t](**f).validate() for t, f in PARTS_OF[kind]]
        spots = SPOTS[len(parts)]
        path = write_toy(folder / f"{kind}.yaml", kind,
                         [(p, s, Z, 1) for p, s in zip(parts, spots, strict=True)])
        d = Design((main,), tuple(
            PlacedPart(f"{p.TYPE}-{i + 1}", p, "axis-1", s, drives=f"c{i}")
            for i, (p, s) in enumerate(zip(parts, spots, strict=True))))
    toy = load_toy(path)
    evaluation = Evaluator(toy, {a.name: a.position for a in d.axes}).evaluate(d)
    return toy, d, evaluation
