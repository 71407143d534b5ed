"""The Lazy Drawer toy (paper Figure 9) shared by lazy-drawer-1, -2 and -3: a character on a seat
riding up and down a scaffold mast that slides back and forth in z, so its pencil traces a curve
on the wall; the curve is decomposed (options.decompose) into the scaffold's z stroke, made by a
quick-return, and the seat's y lift inside the scaffold, made by a cam. Each folder's
make_toy.py picks the lift and writes its toy.yaml with `write_toy`."""

from pathlib import Path

import numpy as np
import yaml

from cadtoy.mechanisms.ellipse_cam import support  # flat-face lift of an ellipse cam

TOP = 80.0  # y of the top plate (box.min y + box.size y)
Z0 = 70.0  # the scaffold's mid-stroke z


def theta(frames: int) -> np.ndarray:
    """(frames,) the driving axis angle, one turn per cycle."""
    return 2 * np.pi * np.arange(frames) / frames


def quick_return(frames: int, stroke: float, ratio: float = 0.5) -> np.ndarray:
    """z of a slider driven through the slot of a quick-return lever (DESIGN.md 2): crank r,
    lever pivot at d = r / ratio, z = H tan(psi) = H r sin(theta) / (d + r cos(theta)); H set so
    that the slider travels ``stroke`` mm end to end (2:1 forward to return time at 0.5)."""
    t = theta(frames)
    shape = ratio * np.sin(t) / (1 + ratio * np.cos(t))
    return stroke / 2 * shape / (ratio / np.sqrt(1 - ratio**2))


def ellipse_cam(frames: int, a: float, b: float, e: float, phase: float) -> np.ndarray:
    """Lift of a flat-faced follower on an ellipse cam, relative to frame 0."""
    h = support(a, b, e, theta(frames) + phase)
    return h - h[0]


def rounded(values: np.ndarray) -> list[float]:
    return [round(float(v), 4) + 0.0 for v in values]  # + 0.0: no -0.0


def write_toy(folder: Path, name: str, z: np.ndarray, y: np.ndarray,
              seat_limits: list[float], header: str) -> None:
    """Write ``folder``/toy.yaml: the scaffold's z stroke ``z`` and the seat's lift ``y``
    (frames,) mm, relative to frame 0."""
    spec = {
        "cadtoy": 1,
        "name": name,
        "frames": len(z),
        "box": {"min": [0, 0, 0], "size": [200, TOP, 140]},
        "components": [
            {   # the scaffold: a mast sliding back and forth in z along the top plate
                "name": "scaffold", "parent": "base",
                "joint": {"type": "slider", "origin": [55, TOP, Z0], "axis": [0, 0, 1],
                          "limits": [-22, 22]},
                "shape": {"box": {"center": [55, TOP + 55, Z0], "size": [10, 110, 20]}},
                "motion": {"joint": rounded(z)},
            },
            {   # the seat with the drawing character, riding up and down the mast; its pencil
                # tip (x = 126) touches the wall
                "name": "seat", "parent": "scaffold",
                "joint": {"type": "slider", "origin": [90, TOP + 16, Z0], "axis": [0, 1, 0],
                          "limits": seat_limits},
                "shape": {"box": {"center": [93, TOP + 22, Z0], "size": [66, 12, 14]}},
                "motion": {"joint": rounded(y)},
            },
            {   # the wall the curve is drawn on, facing the character (-x)
                "name": "wall", "parent": "base", "joint": {"type": "fixed"},
                "shape": {"box": {"center": [130, TOP + 55, Z0], "size": [4, 110, 120]}},
            },
        ],
        "handles": [
            # the quick-return's slider pin at the foot of the mast
            {"component": "scaffold", "connection": "rigid", "point": [55, TOP, Z0],
             "region": {"min": [50, TOP, Z0 - 8], "max": [60, TOP, Z0 + 8]}},
            # the cam follower rod rises through the top plate to the seat's underside; it is
            # driven in the scaffold's frame (options.decompose)
            {"component": "seat", "connection": "translational", "point": [90, TOP + 16, Z0],
             "region": {"min": [80, TOP + 16, Z0 - 6], "max": [100, TOP + 16, Z0 + 6]}},
        ],
        "options": {"seed": 0, "iterations": 3000, "decompose": ["seat"]},
    }
    (folder / "toy.yaml").write_text(header + yaml.safe_dump(
        spec, sort_keys=False, default_flow_style=None, width=100))
