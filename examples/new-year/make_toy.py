"""Writes toy.yaml: the paper's New Year toy (Figure 7, Table 2), 12 chains, 26 components,
50 frames. Run from anywhere: python examples/new-year/make_toy.py

Front row (z = 135), period 1: a drummer raises his stick slowly and strikes (a lever about z
through a slot, slow rise and sudden drop: a snail cam); a rocket climbs slowly and drops back
(linear y, slow rise and sudden drop: a snail cam); a child bobs (linear y: an ellipse cam); a
lion turns on its turntable (rotary xz: a gear system).

Back row (z = 50): the dragon's head and tail poles go round elliptical loops in the yz plane,
half a cycle apart (elliptical yz: two crank-sliders' couplers), and a lantern carousel turns
twice per cycle (rotary xz at period 1/2: a gear system).

Between the rows (z = 92) stand five static decorations (chains without handles): a drum, a
gate, a Fu board, a plum tree and a lamp post.

Target analysis finds two z clusters; the back one holds two periods (1/2 and 1), so its axis is
split: the period-1/2 axis (the carousel's) is driven from the cranked front axis by a belt
(x2) and the dragon's period-1 axis from it by a second belt (x1/2).
"""

from pathlib import Path

import numpy as np
import yaml

FRAMES = 50
HERE = Path(__file__).resolve().parent
T = np.arange(FRAMES) / FRAMES
TOP = 90.0  # y of the top plate (box.min y + box.size y)
FRONT, MIDDLE, BACK = 135.0, 92.0, 50.0  # z of the rows


def rounded(values) -> list:
    return [round(float(v), 6) + 0.0 for v in values]  # + 0.0: no -0.0


def ellipse_lift(lift: float) -> np.ndarray:
    """An ellipse cam's near-sinusoidal lift, 0 .. ``lift`` .. 0 mm once per cycle: the support
    function of an ellipse 14 x 12 mm, 8 mm off the axle, scaled (16 mm of lift), in +y."""
    a, b, e = np.array([14.0, 12.0, 8.0]) * lift / 16.0
    psi = 2 * np.pi * T + np.pi
    h = e * np.cos(psi) + np.sqrt((a * np.cos(psi)) ** 2 + (b * np.sin(psi)) ** 2)
    return h - h[0]


def loop_rows(dz: float, dy: float, phase: float) -> list[list]:
    """World frames of a body translating round an ellipse in the yz plane (semi-axes ``dz``,
    ``dy`` mm) once per cycle, from angle ``phase`` (0: the top of the loop, pi: the bottom); the
    loop's centre has the same z as the frame-0 position for these two phases."""
    phi = 2 * np.pi * T + phase
    ty = dy * (np.cos(phi) - np.cos(phase))
    tz = dz * (np.sin(phi) - np.sin(phase))
    return [rounded([0, y, z, 1, 0, 0, 0]) for y, z in zip(ty, tz, strict=True)]


def box(center, size) -> dict:
    return {"box": {"center": list(center), "size": list(size)}}


def cylinder(center, radius, height) -> dict:
    return {"cylinder": {"center": list(center), "axis": [0, 1, 0], "radius": radius,
                         "height": height}}


def sphere(center, radius) -> dict:
    return {"sphere": {"center": list(center), "radius": radius}}


def fixed(name, parent, shape) -> dict:
    return {"name": name, "parent": parent, "joint": {"type": "fixed"}, "shape": shape}


def rigid(component: str, point, half=6) -> dict:
    x, y, z = point
    return {"component": component, "connection": "rigid", "point": [x, y, z],
            "region": {"min": [x - half, y, z - half], "max": [x + half, y, z + half]}}


spec = {
    "cadtoy": 1,
    "name": "new-year",
    "frames": FRAMES,
    "box": {"min": [0, 0, 0], "size": [300, TOP, 180]},
    "components": [
        # --- front row, period 1
        fixed("drummer", "base", box([22, TOP + 25, FRONT], [18, 50, 16])),
        {   # the drummer's arm: raised slowly over 80% of the cycle, then it strikes the drum
            "name": "drummer-arm", "parent": "drummer",
            "joint": {"type": "hinge", "origin": [31, TOP + 40, FRONT], "axis": [0, 0, 1],
                      "limits": [-5, 35]},
            "shape": box([48, TOP + 40, FRONT], [34, 4, 4]),
            "motion": {"keyframes": {"interpolation": "linear",
                                     "points": [[0.0, 0], [0.8, 30], [0.9, 0]]}},
        },
        fixed("drumstick", "drummer-arm", box([63, TOP + 33, FRONT], [3, 14, 3])),
        {   # the rocket climbs slowly and drops back at once
            "name": "rocket", "parent": "base",
            "joint": {"type": "slider", "origin": [110, TOP + 2, FRONT], "axis": [0, 1, 0],
                      "limits": [0, 25]},
            "shape": box([110, TOP + 20, FRONT], [10, 36, 10]),
            "motion": {"keyframes": {"interpolation": "linear",
                                     "points": [[0.0, 0], [0.85, 20], [0.95, 0]]}},
        },
        fixed("rocket-flame", "rocket", sphere([110, TOP + 43, FRONT], 5)),
        {   # the child bobs up and down
            "name": "child", "parent": "base",
            "joint": {"type": "slider", "origin": [180, TOP + 3, FRONT], "axis": [0, 1, 0],
                      "limits": [0, 15]},
            "shape": box([180, TOP + 18, FRONT], [16, 30, 12]),
            "motion": {"joint": rounded(ellipse_lift(12))},
        },
        fixed("child-head", "child", sphere([180, TOP + 40, FRONT], 7)),
        {   # the lion's turntable: one full turn per cycle
            "name": "lion-turntable", "parent": "base",
            "joint": {"type": "hinge", "origin": [250, TOP + 3, FRONT], "axis": [0, 1, 0]},
            "shape": cylinder([250, TOP + 3, FRONT], 26, 4),
            "motion": {"joint": rounded(360.0 * T)},
        },
        fixed("lion-body", "lion-turntable", box([250, TOP + 17, FRONT], [40, 24, 16])),
        fixed("lion-head", "lion-body", sphere([268, TOP + 34, FRONT], 10)),
        # --- back row: the dragon (period 1) and the lantern carousel (period 1/2)
        {   # the pole under the dragon's head: starts at the top of its loop
            "name": "head-pole", "parent": "base", "joint": {"type": "free"},
            "shape": box([60, TOP + 38, BACK], [5, 40, 5]),
            "motion": {"frames": loop_rows(12, 8, 0.0)},
        },
        fixed("dragon-head", "head-pole", box([60, TOP + 66, BACK], [30, 16, 14])),
        {   # the pole under the dragon's tail: half a cycle behind, at the bottom of its loop
            "name": "tail-pole", "parent": "base", "joint": {"type": "free"},
            "shape": box([130, TOP + 22, BACK], [5, 40, 5]),
            "motion": {"frames": loop_rows(12, 8, np.pi)},
        },
        fixed("dragon-tail", "tail-pole", box([130, TOP + 48, BACK], [30, 12, 12])),
        {   # the lantern carousel: two full turns per cycle
            "name": "lantern-turntable", "parent": "base",
            "joint": {"type": "hinge", "origin": [230, TOP + 3, BACK], "axis": [0, 1, 0]},
            "shape": cylinder([230, TOP + 3, BACK], 24, 4),
            "motion": {"joint": rounded(720.0 * T)},
        },
        fixed("lantern-pole", "lantern-turntable", cylinder([230, TOP + 30, BACK], 3, 50)),
        fixed("lantern-left", "lantern-pole", sphere([215, TOP + 45, BACK], 7)),
        fixed("lantern-right", "lantern-pole", sphere([245, TOP + 45, BACK], 7)),
        # --- static decorations between the rows
        fixed("drum", "base", cylinder([63, TOP + 10, FRONT], 10, 20)),
        fixed("gate-left", "base", box([120, TOP + 35, MIDDLE], [8, 70, 8])),
        fixed("gate-lintel", "gate-left", box([150, TOP + 74, MIDDLE], [76, 8, 10])),
        fixed("gate-right", "gate-lintel", box([180, TOP + 35, MIDDLE], [8, 70, 8])),
        fixed("fu-board", "base", box([150, TOP + 15, MIDDLE], [24, 30, 3])),
        fixed("plum-trunk", "base", cylinder([35, TOP + 20, MIDDLE], 4, 40)),
        fixed("plum-blossom", "plum-trunk", sphere([35, TOP + 48, MIDDLE], 14)),
        fixed("lamp-post", "base", cylinder([285, TOP + 30, MIDDLE], 4, 60)),
    ],
    "handles": [
        {"component": "drummer-arm", "connection": "slotted", "point": [45, TOP + 38, FRONT]},
        rigid("rocket", [110, TOP + 2, FRONT], half=4),
        rigid("child", [180, TOP + 3, FRONT]),
        rigid("lion-turntable", [250, TOP + 1, FRONT], half=8),
        {"component": "head-pole", "connection": "translational", "point": [60, TOP + 18, BACK],
         "region": {"min": [56, TOP + 18, BACK - 2], "max": [64, TOP + 18, BACK + 2]}},
        {"component": "tail-pole", "connection": "translational", "point": [130, TOP + 2, BACK],
         "region": {"min": [126, TOP + 2, BACK - 2], "max": [134, TOP + 2, BACK + 2]}},
        rigid("lantern-turntable", [230, TOP + 1, BACK], half=8),
    ],
    "options": {"seed": 0, "iterations": 3000},
}

header = "# Generated by make_toy.py: the paper's New Year toy (Figure 7, Table 2).\n"
(HERE / "toy.yaml").write_text(header + yaml.safe_dump(spec, sort_keys=False,
                                                       default_flow_style=None, width=100))
