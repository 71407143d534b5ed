"""Writes toy.yaml: the paper's Construction Site toy (Figures 5 and 11 right, Table 2), 7 chains,
11 components, 100 frames, three periods. Run from anywhere:
python examples/construction-site/make_toy.py

Front line (z = 135), period 1: a worker swings his hammer (a lever about z through a slot: an
ellipse cam), a worker lifts (linear y: an ellipse cam), a worker pushes his barrow to and fro
with a slow push and a quick pull back (linear z: a quick-return).

Second line (z = 55): a trolley runs round an elliptical loop (elliptical yz: a crank-slider's
coupler), a worker heaves a load with a big and a small lift (two unequal lifts per turn: a
double cam) and a worker waves (a lever about z: an ellipse cam), all three at period 1/2; on
the scaffold a boom luffs once per cycle (a lever about z: an ellipse cam) while the pad in the
scaffold rises four times (period 1/4, linear y: an ellipse cam).

Target analysis clusters the handles into the two lines, one driving axis each, and splits the
back one by period into three: the period-1/4 axis keeps its place, the 1/2 and 1 axes move up;
all three are partial. Three belt-pulleys drive them from the cranked front axis (x4) and from
each other (x1/2, x1/4).
"""

from pathlib import Path

import numpy as np
import yaml

from cadtoy.mechanisms.ellipse_cam import support  # flat-face lift of an ellipse cam

FRAMES = 100
HERE = Path(__file__).resolve().parent
T = np.arange(FRAMES) / FRAMES
TOP = 120.0  # y of the top plate (box.min y + box.size y); tall enough that the split
# axes sit far enough apart for exact belt ratios (1/2: 12 and 24 mm pulleys 20 mm apart)
FRONT, BACK = 135.0, 55.0  # z of the two lines


def rounded(values) -> list:
    return [round(float(v), 6) + 0.0 for v in values]  # + 0.0: no -0.0


def ellipse_lift(lift: float, k: int) -> np.ndarray:
    """An ellipse cam's near-sinusoidal lift, 0 .. ``lift`` .. 0 mm, ``k`` times per cycle, from
    the bottom of the lift (an ellipse 14 x 12 mm, 8 mm off the axle, scaled: 16 mm of lift)."""
    a, b, e = np.array([14.0, 12.0, 8.0]) * lift / 16.0
    h = support(a, b, e, 2 * np.pi * k * T + np.pi)
    return h - h[0]


def double_lift(k: int) -> np.ndarray:
    """A double cam's lift, ``k`` times per cycle: the union of two ellipses turned half a turn
    apart (semi-axes 18 x 9 mm, 9 mm off the axle; 13 x 9 mm, 4 mm off), so an 18 mm and an 8 mm
    lift per turn with the follower down between them; from the low point before the big lift."""
    psi = 2 * np.pi * k * T - np.pi / 2
    h = np.maximum(support(18, 9, 9, psi), support(13, 9, 4, psi + np.pi))
    return h - h[0]


def slot_swing(hinge, point, dy: np.ndarray) -> list[float]:
    """Angles (deg, about +z) of a lever hinged at ``hinge`` (x, y) whose slot, from the hinge
    through ``point`` (x, y), is pushed by a follower rising ``dy`` mm straight up at point's x:
    the lever turns exactly as a cam lift ``dy`` makes it turn through the slot."""
    hx, hy = hinge
    px, py = point
    turn = np.arctan2(py + dy - hy, px - hx) - np.arctan2(py - hy, px - hx)
    return rounded(np.degrees(np.angle(np.exp(1j * turn))))  # wrapped to +-180


def quick_return(stroke: float, ratio: float = 0.5) -> np.ndarray:
    """z of a slider driven through a quick-return lever's slot (DESIGN.md 2): crank r, pivot at
    d = r / ratio, z proportional to r sin(theta) / (d + r cos(theta)), ``stroke`` mm end to end
    (2:1 push to return time at ratio 0.5)."""
    th = 2 * np.pi * T
    shape = ratio * np.sin(th) / (1 + ratio * np.cos(th))
    return stroke / 2 * shape / (ratio / np.sqrt(1 - ratio**2))


def loop_rows(dz: float, dy: float, k: int) -> list[list]:
    """World frames of a body translating round an ellipse in the yz plane (semi-axes ``dz``,
    ``dy`` mm), ``k`` times per cycle, starting at the top of the loop."""
    phi = 2 * np.pi * k * T
    ty, tz = dy * (np.cos(phi) - 1), dz * np.sin(phi)
    return [rounded([0, y, z, 1, 0, 0, 0]) for y, z in zip(ty, tz, strict=True)]


def box(center, size) -> dict:
    return {"box": {"center": list(center), "size": list(size)}}


def rigid(component: str, point, half=(6, 6)) -> dict:
    x, y, z = point
    return {"component": component, "connection": "rigid", "point": [x, y, z],
            "region": {"min": [x - half[0], y, z - half[1]], "max": [x + half[0], y, z + half[1]]}}


spec = {
    "cadtoy": 1,
    "name": "construction-site",
    "frames": FRAMES,
    "box": {"min": [0, 0, 0], "size": [300, TOP, 180]},
    "components": [
        # --- front line, period 1
        {   # the hammering worker stands still ...
            "name": "hammer-worker", "parent": "base", "joint": {"type": "fixed"},
            "shape": box([50, TOP + 25, FRONT], [20, 50, 16]),
        },
        {   # ... and swings his hammer arm up and down about the shoulder
            "name": "hammer-arm", "parent": "hammer-worker",
            "joint": {"type": "hinge", "origin": [60, TOP + 42, FRONT], "axis": [0, 0, 1],
                      "limits": [-5, 40]},
            "shape": box([78, TOP + 42, FRONT], [36, 5, 5]),
            "motion": {"joint": slot_swing([60, TOP + 42], [80, TOP + 39.5],
                                           ellipse_lift(14, 1))},
        },
        {   # the lifting worker rises and sinks
            "name": "lift-worker", "parent": "base",
            "joint": {"type": "slider", "origin": [150, TOP + 4, FRONT], "axis": [0, 1, 0],
                      "limits": [0, 16]},
            "shape": box([150, TOP + 26, FRONT], [20, 44, 16]),
            "motion": {"joint": rounded(ellipse_lift(14, 1))},
        },
        {   # the barrow worker pushes forward slowly and pulls back quickly
            "name": "barrow-worker", "parent": "base",
            "joint": {"type": "slider", "origin": [250, TOP + 2, FRONT], "axis": [0, 0, 1],
                      "limits": [-18, 18]},
            "shape": box([250, TOP + 18, FRONT], [30, 32, 20]),
            "motion": {"joint": rounded(quick_return(30))},
        },
        # --- second line, period 1/2
        {   # the trolley runs round an elliptical loop (12 x 8 mm), twice per cycle, from its top
            "name": "trolley", "parent": "base", "joint": {"type": "free"},
            "shape": box([40, TOP + 26, BACK], [30, 16, 20]),
            "motion": {"frames": loop_rows(12, 8, 2)},
        },
        {   # the heaving worker: a big and a small lift every half cycle
            "name": "heave-worker", "parent": "base",
            "joint": {"type": "slider", "origin": [100, TOP + 5, BACK], "axis": [0, 1, 0],
                      "limits": [0, 20]},
            "shape": box([100, TOP + 27, BACK], [18, 44, 16]),
            "motion": {"joint": rounded(double_lift(2))},
        },
        {   # the waving worker stands still ...
            "name": "wave-worker", "parent": "base", "joint": {"type": "fixed"},
            "shape": box([160, TOP + 25, BACK], [18, 50, 16]),
        },
        {   # ... and waves his arm twice per cycle
            "name": "wave-arm", "parent": "wave-worker",
            "joint": {"type": "hinge", "origin": [151, TOP + 44, BACK], "axis": [0, 0, 1],
                      "limits": [-35, 5]},
            "shape": box([139, TOP + 44, BACK], [24, 4, 4]),
            "motion": {"joint": slot_swing([151, TOP + 44], [137, TOP + 42],
                                           ellipse_lift(8, 2))},
        },
        # --- the scaffold: its boom luffs once per cycle, its pad rises four times
        {   # the scaffold's mast
            "name": "scaffold", "parent": "base", "joint": {"type": "fixed"},
            "shape": box([295, TOP + 55, BACK], [8, 110, 24]),
        },
        {   # the hoist boom, hinged on the mast, raised and lowered (negative angles raise it)
            "name": "boom", "parent": "scaffold",
            "joint": {"type": "hinge", "origin": [290, TOP + 35, BACK], "axis": [0, 0, 1],
                      "limits": [-25, 5]},
            "shape": box([260, TOP + 35, BACK], [60, 5, 5]),
            "motion": {"joint": slot_swing([290, TOP + 35], [240, TOP + 32.5],
                                           ellipse_lift(18, 1))},
        },
        {   # the pad rising in the scaffold, four times per cycle
            "name": "pad", "parent": "scaffold", "joint": {"type": "free"},
            "shape": box([272, TOP + 6, BACK], [30, 4, 20]),
            "motion": {"frames": [rounded([0, y, 0, 1, 0, 0, 0]) for y in ellipse_lift(15, 4)]},
        },
    ],
    "handles": [
        {"component": "hammer-arm", "connection": "slotted", "point": [80, TOP + 39.5, FRONT]},
        rigid("lift-worker", [150, TOP + 4, FRONT]),
        rigid("barrow-worker", [250, TOP + 2, FRONT], half=(8, 4)),
        {"component": "trolley", "connection": "translational", "point": [40, TOP + 18, BACK],
         "region": {"min": [32, TOP + 18, BACK - 6], "max": [48, TOP + 18, BACK + 6]}},
        rigid("heave-worker", [100, TOP + 5, BACK]),
        {"component": "wave-arm", "connection": "slotted", "point": [137, TOP + 42, BACK]},
        {"component": "boom", "connection": "slotted", "point": [240, TOP + 32.5, BACK]},
        rigid("pad", [272, TOP + 4, BACK]),
    ],
    "options": {"seed": 0, "iterations": 3000},
}

header = "# Generated by make_toy.py: the paper's Construction Site toy (Figures 5, 11, Table 2).\n"
(HERE / "toy.yaml").write_text(header + yaml.safe_dump(spec, sort_keys=False,
                                                       default_flow_style=None, width=100))
