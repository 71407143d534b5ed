"""Field readers that collect problems instead of raising: every bad field is reported once.

Each reader takes the raw YAML value and its field path (``components[2].shape.box.size``) and
returns the parsed value, or ``None`` after recording a problem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Problems:
    """Problems found in one spec file, in the order they were found."""

    file: str
    lines: list[str] = field(default_factory=list)

    def add(self, path: str, message: str) -> None:
        self.lines.append(f"{self.file}: {path}: {message}" if path else f"{self.file}: {message}")


def describe(value: object) -> str:
    """A short description of a bad value for a message."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def number(p: Problems, value: object, path: str, *, gt: float | None = None,
           ge: float | None = None, le: float | None = None) -> float | None:
    """A finite real number (not a bool), optionally > gt, >= ge, <= le."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        p.add(path, f"expected a number, got {describe(value)}")
        return None
    v = float(value)
    if not math.isfinite(v):
        p.add(path, f"expected a finite number, got {value}")
        return None
    if gt is not None and not v > gt:
        p.add(path, f"must be > {gt:g}, got {v:g}")
        return None
    if ge is not None and not v >= ge:
        p.add(path, f"must be >= {ge:g}, got {v:g}")
        return None
    if le is not None and not v <= le:
        p.add(path, f"must be <= {le:g}, got {v:g}")
        return None
    return v


def integer(p: Problems, value: object, path: str, *, ge: int | None = None,
            le: int | None = None) -> int | None:
    """An integer (not a bool); a float with an integral value is accepted."""
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        p.add(path, f"expected an integer, got {describe(value)}")
        return None
    if ge is not None and value < ge:
        p.add(path, f"must be >= {ge}, got {value}")
        return None
    if le is not None and value > le:
        p.add(path, f"must be <= {le}, got {value}")
        return None
    return value


def vector(p: Problems, value: object, path: str, n: int = 3, *, gt: float | None = None,
           nonzero: bool = False) -> np.ndarray | None:
    """A list of ``n`` finite numbers, each > gt if given; ``nonzero`` refuses the zero vector."""
    if not isinstance(value, (list, tuple)) or len(value) != n:
        p.add(path, f"expected a list of {n} numbers, got {describe(value)}")
        return None
    before = len(p.lines)
    items = [number(p, v, f"{path}[{i}]", gt=gt) for i, v in enumerate(value)]
    if len(p.lines) > before:
        return None
    out = np.array(items, float)
    if nonzero and not np.linalg.norm(out) > 1e-12:
        p.add(path, "must not be the zero vector")
        return None
    return out


def string(p: Problems, value: object, path: str, choices: tuple[str, ...] | None = None
           ) -> str | None:
    if not isinstance(value, str):
        p.add(path, f"expected a string, got {describe(value)}")
        return None
    if choices is not None and value not in choices:
        p.add(path, f"unknown value {value!r}, expected one of {', '.join(choices)}")
        return None
    return value


def mapping(p: Problems, value: object, path: str, *, required: tuple[str, ...] = (),
            optional: tuple[str, ...] = ()) -> dict | None:
    """A mapping; unknown and missing keys are recorded, the mapping is still returned so its
    other fields get checked (callers skip the missing ones)."""
    if not isinstance(value, dict):
        p.add(path, f"expected a mapping, got {describe(value)}")
        return None
    for key in value:
        if key not in required and key not in optional:
            allowed = ", ".join(required + optional)
            p.add(join(path, str(key)), f"unknown field (allowed: {allowed})")
    for key in required:
        if key not in value:
            p.add(join(path, key), "required field is missing")
    return value


def one_of(p: Problems, value: dict, path: str, keys: tuple[str, ...]) -> str | None:
    """The single key of ``keys`` present in ``value``."""
    present = [k for k in keys if k in value]
    if len(present) != 1:
        got = ", ".join(present) if present else "none"
        p.add(path, f"needs exactly one of {', '.join(keys)} (got {got})")
        return None
    return present[0]


def join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key
