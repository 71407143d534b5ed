"""Shared fixtures: paths and a small valid spec to mutate."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

BASE_SPEC = {
    "cadtoy": 1,
    "name": "tiny",
    "frames": 8,
    "box": {"min": [0, 0, 0], "size": [100, 50, 80]},
    "components": [
        {"name": "arm", "parent": "base",
         "joint": {"type": "hinge", "origin": [30, 55, 40], "axis": [0, 0, 1],
                   "limits": [-10, 40]},
         "shape": {"box": {"center": [50, 55, 40], "size": [40, 4, 4]}},
         "motion": {"keyframes": {"interpolation": "linear",
                                  "points": [[0.0, 0], [0.5, 30]]}}},
        {"name": "flag", "parent": "arm", "joint": {"type": "fixed"},
         "shape": {"sphere": {"center": [70, 60, 40], "radius": 5}}},
        {"name": "pad", "parent": "base", "joint": {"type": "free"},
         "shape": {"cylinder": {"center": [85, 52, 40], "axis": [0, 1, 0], "radius": 5,
                                "height": 4}},
         "motion": {"frames": [[0, 0, 0, 1, 0, 0, 0]] + [[0, i, 0, 1, 0, 0, 0]
                                                         for i in range(1, 8)]}},
    ],
    "handles": [
        {"component": "arm", "connection": "slotted", "point": [50, 55, 40]},
        {"component": "pad", "connection": "rigid", "point": [85, 50, 40]},
    ],
}


@pytest.fixture
def base_spec() -> dict:
    return copy.deepcopy(BASE_SPEC)


@pytest.fixture
def write_spec(tmp_path):
    """Write a spec dict (or raw text/bytes) to tmp_path/toy.yaml and return the path."""

    def write(spec, name: str = "toy.yaml") -> Path:
        path = tmp_path / name
        if isinstance(spec, bytes):
            path.write_bytes(spec)
        elif isinstance(spec, str):
            path.write_text(spec)
        else:
            path.write_text(yaml.safe_dump(spec, sort_keys=False))
        return path

    return write
