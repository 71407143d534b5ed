"""Writes toy.yaml: the paper's Robot DJ toy (Figure 11 left, Table 2), 5 chains, 7 components,
50 frames. Run from anywhere: python examples/robot-dj/make_toy.py

Front row (z = 110): a robot DJ scratches a record with one arm (a lever about z, lifted through a
slot: an ellipse cam) while the record turns on its turntable (rotary xz: a gear system). Back
row (z = 50): two bottles bob up and down (linear y: ellipse cams) on either side of a stand with
two notes that rises while it turns (helical y: an ellipse cam whose follower rod also turns).
The two rows' handles form two z clusters, so two driving axes: the back one, with three handles
spread over the box, is the cranked main axis, and a belt-pulley drives the front one.
"""

from pathlib import Path

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from cadtoy.mechanisms.ellipse_cam import support  # flat-face lift of an ellipse cam

FRAMES = 50
HERE = Path(__file__).resolve().parent
T = np.arange(FRAMES) / FRAMES
TOP = 90.0  # y of the top plate (box.min y + box.size y)
FRONT, BACK = 110.0, 50.0  # z of the two rows


def rounded(values) -> list:
    return [round(float(v), 6) + 0.0 for v in values]  # + 0.0: no -0.0


def ellipse_lift(lift: float, start: str = "bottom") -> np.ndarray:
    """An ellipse cam's near-sinusoidal lift of ``lift`` mm once per cycle, relative to frame 0,
    from the bottom (0 .. lift) or the top (0 .. -lift) of the lift (an ellipse 14 x 12 mm, 8 mm
    off the axle, scaled: 16 mm of lift)."""
    a, b, e = np.array([14.0, 12.0, 8.0]) * lift / 16.0
    h = support(a, b, e, 2 * np.pi * T + (np.pi if start == "bottom" else 0.0))
    return h - h[0]


def slot_swing(hinge, point, dy: np.ndarray) -> list[float]:
    """Angles (deg, about +z) of a lever hinged at ``hinge`` (x, y) whose slot, from the hinge
    through ``point`` (x, y), is pushed by a follower moving ``dy`` mm straight up at point's x:
    the lever turns exactly as a cam lift ``dy`` makes it turn through the slot."""
    hx, hy = hinge
    px, py = point
    turn = np.arctan2(py + dy - hy, px - hx) - np.arctan2(py - hy, px - hx)
    return rounded(np.degrees(np.angle(np.exp(1j * turn))))  # wrapped to +-180


def helical_rows(center: list[float], lift: np.ndarray, turn_deg: np.ndarray) -> list[list]:
    """World frames (tx, ty, tz, qw, qx, qy, qz) of a rigid body turning by ``turn_deg`` about the
    vertical line through ``center`` while rising by ``lift`` mm."""
    c = np.asarray(center, float)
    rot = Rotation.from_rotvec(np.outer(np.radians(turn_deg), [0, 1, 0]))
    t = c - rot.apply(c) + np.outer(lift, [0, 1, 0])
    q = rot.as_quat()  # x, y, z, w
    return [rounded([*ti, qi[3], qi[0], qi[1], qi[2]]) for ti, qi in zip(t, q, strict=True)]


bob = ellipse_lift(12.0)                         # 0 .. 12 .. 0 mm, one ellipse-cam lift
stand_lift = ellipse_lift(10.0)                  # 0 .. 10 mm
stand_turn = 360.0 * np.arange(FRAMES) / FRAMES  # one full turn per cycle while it rises and
                                                 # falls: a closed helical motion

spec = {
    "cadtoy": 1,
    "name": "robot-dj",
    "frames": FRAMES,
    "box": {"min": [0, 0, 0], "size": [240, TOP, 160]},
    "components": [
        {   # the DJ's body stands on the top plate
            "name": "dj-body", "parent": "base", "joint": {"type": "fixed"},
            "shape": {"box": {"center": [165, TOP + 30, FRONT], "size": [30, 60, 24]}},
        },
        {   # its arm, hinged at the shoulder, swings down onto the record and back (scratching)
            "name": "dj-arm", "parent": "dj-body",
            "joint": {"type": "hinge", "origin": [150, TOP + 50, FRONT], "axis": [0, 0, 1],
                      "limits": [-5, 30]},
            "shape": {"box": {"center": [125, TOP + 50, FRONT], "size": [50, 6, 6]}},
            # (the cam's follower drops 11 mm under the slot and rises back: 0 .. 20 deg)
            "motion": {"joint": slot_swing([150, TOP + 50], [120, TOP + 47],
                                           ellipse_lift(11.0, start="top"))},
        },
        {   # the record: one full turn per cycle about a vertical axis (a turntable)
            "name": "record", "parent": "base",
            "joint": {"type": "hinge", "origin": [75, TOP + 3, FRONT], "axis": [0, 1, 0]},
            "shape": {"cylinder": {"center": [75, TOP + 4, FRONT], "axis": [0, 1, 0],
                                   "radius": 28, "height": 4}},
            "motion": {"joint": rounded(360.0 * T)},
        },
        {   # a bottle bobbing up and down on the left
            "name": "bottle-left", "parent": "base",
            "joint": {"type": "slider", "origin": [40, TOP + 2, BACK], "axis": [0, 1, 0],
                      "limits": [0, 15]},
            "shape": {"cylinder": {"center": [40, TOP + 20, BACK], "axis": [0, 1, 0],
                                   "radius": 9, "height": 36}},
            "motion": {"joint": rounded(bob)},
        },
        {   # the stand rises while turning about its vertical axis (a helical motion)
            "name": "stand", "parent": "base", "joint": {"type": "free"},
            "shape": {"cylinder": {"center": [120, TOP + 22, BACK], "axis": [0, 1, 0],
                                   "radius": 5, "height": 40}},
            "motion": {"frames": helical_rows([120, TOP + 2, BACK], stand_lift, stand_turn)},
        },
        {   # the two notes on top of the stand
            "name": "notes", "parent": "stand", "joint": {"type": "fixed"},
            "shape": {"box": {"center": [120, TOP + 50, BACK], "size": [36, 16, 4]}},
        },
        {   # a bottle bobbing on the right, half a cycle behind the left one: at the top of
            # its lift at frame 0
            "name": "bottle-right", "parent": "base",
            "joint": {"type": "slider", "origin": [200, TOP + 14, BACK], "axis": [0, 1, 0],
                      "limits": [-15, 0]},
            "shape": {"cylinder": {"center": [200, TOP + 32, BACK], "axis": [0, 1, 0],
                                   "radius": 9, "height": 36}},
            "motion": {"joint": rounded(-bob)},
        },
    ],
    "handles": [
        {"component": "dj-arm", "connection": "slotted", "point": [120, TOP + 47, FRONT]},
        {"component": "record", "connection": "rigid", "point": [75, TOP + 2, FRONT],
         "region": {"min": [67, TOP + 2, FRONT - 8], "max": [83, TOP + 2, FRONT + 8]}},
        {"component": "bottle-left", "connection": "rigid", "point": [40, TOP + 2, BACK],
         "region": {"min": [34, TOP + 2, BACK - 6], "max": [46, TOP + 2, BACK + 6]}},
        {"component": "stand", "connection": "rigid", "point": [120, TOP + 2, BACK],
         "region": {"min": [116, TOP + 2, BACK - 4], "max": [124, TOP + 2, BACK + 4]}},
        {"component": "bottle-right", "connection": "rigid", "point": [200, TOP + 14, BACK],
         "region": {"min": [194, TOP + 14, BACK - 6], "max": [206, TOP + 14, BACK + 6]}},
    ],
    "options": {"seed": 0, "iterations": 3000},
}

header = "# Generated by make_toy.py: the paper's Robot DJ toy (Figure 11, Table 2).\n"
(HERE / "toy.yaml").write_text(header + yaml.safe_dump(spec, sort_keys=False,
                                                       default_flow_style=None, width=100))
