"""mechanism.json: every axis and part with its type, parameters, placement and graph edges,
enough to rebuild the CAD (``cadtoy build``) or restart the search (``cadtoy synth --from``)."""

from __future__ import annotations

import dataclasses
import json
from fractions import Fraction
from pathlib import Path

from cadtoy import __version__
from cadtoy.errors import SpecError
from cadtoy.mechanisms.registry import ALL_PARTS
from cadtoy.synthesis.design import AxisState, Design, PlacedPart


def _value(v):
    if isinstance(v, Fraction):
        return {"fraction": str(v)}
    if isinstance(v, tuple):
        return [_value(x) for x in v]
    return v


def _parse(v, default):
    if isinstance(v, dict) and "fraction" in v:
        return Fraction(v["fraction"])
    if isinstance(v, list):
        return tuple(_parse(x, None) for x in v)
    if isinstance(default, float) and isinstance(v, int):
        return float(v)
    return v


def to_json(design: Design, toy_name: str, seed: int, decompose: tuple[str, ...],
            spec_path=None) -> dict:
    """The mechanism file's content; ``spec_path`` (the toy spec, stored absolute) lets
    ``cadtoy build`` find the spec again."""
    axes = [{"name": a.name, "y": a.y, "z": a.z, "x_lo": a.x_lo, "x_hi": a.x_hi,
             "turns_per_cycle": str(a.turns), "main": a.main, "parent": a.parent}
            for a in design.axes]
    parts = []
    for p in design.parts:
        params = {f.name: _value(getattr(p.part, f.name)) for f in dataclasses.fields(p.part)}
        parts.append({"name": p.name, "type": p.type, "follower": p.part.follower,
                      "axis": p.axis, "s": p.s, "drives": p.drives, "to_axis": p.to_axis,
                      "shares": p.shares,
                      "params": params})
    edges = [{"kind": "belt", "from": p.axis, "to": p.to_axis, "part": p.name,
              "ratio": str(design.axis(p.to_axis).turns / design.axis(p.axis).turns)}
             for p in design.parts if p.to_axis is not None]
    out = {"cadtoy": __version__, "spec": toy_name, "seed": seed, "axes": axes,
           "parts": parts, "edges": edges, "decompose": list(decompose)}
    if spec_path is not None:
        out["spec_path"] = str(Path(spec_path).resolve())
    return out


def from_json(data: dict, source: str = "mechanism.json") -> Design:
    """Rebuild a Design; a malformed file is a SpecError naming the field."""
    try:
        axes = tuple(AxisState(a["name"], float(a["y"]), float(a["z"]), float(a["x_lo"]),
                               float(a["x_hi"]), Fraction(a["turns_per_cycle"]), bool(a["main"]),
                               a["parent"]) for a in data["axes"])
        parts = []
        for i, p in enumerate(data["parts"]):
            cls = ALL_PARTS.get(p["type"])
            if cls is None:
                raise SpecError([f"{source}: parts[{i}].type: unknown part type {p['type']!r}"])
            defaults = {f.name: f.default for f in dataclasses.fields(cls)}
            params = {k: _parse(v, defaults.get(k)) for k, v in p["params"].items()}
            parts.append(PlacedPart(p["name"], cls(**params), p["axis"], float(p["s"]),
                                    p["drives"], p["to_axis"], p.get("shares")))
    except (KeyError, TypeError, ValueError) as exc:
        raise SpecError([f"{source}: not a cadtoy mechanism ({type(exc).__name__}: {exc})"]
                        ) from None
    return Design(axes, tuple(parts))


def read(path: Path) -> tuple[Design, dict]:
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SpecError([f"{path}: cannot read a mechanism ({exc})"]) from None
    if not isinstance(data, dict):
        raise SpecError([f"{path}: not a cadtoy mechanism (expected a JSON object)"])
    return from_json(data, str(path)), data
