"""Readable and machine forms of an :class:`~cadtoy.analysis.analyze.Analysis`."""

from __future__ import annotations

from dataclasses import fields
from fractions import Fraction

import numpy as np

from cadtoy.analysis.analyze import Analysis, HandleAnalysis
from cadtoy.analysis.axes import DrivingAxis
from cadtoy.analysis.primitives import Fit


def _frac(f: Fraction | None) -> str:
    return "-" if f is None else str(f)


def format_table(analysis: Analysis) -> str:
    """A fixed-width table: one row per handle, then one row per driving axis."""
    rows = [("handle", "period", "k_peak", "dim", "plane", "primitive", "rms mm", "category",
             "candidates")]
    for h in analysis.handles:
        best = h.best
        cat = h.category if h.category != "unsupported" else f"unsupported ({h.nearest})"
        name = h.name + (" *" if h.offset is not None else "")
        rows.append((
            name, _frac(h.period), str(h.k_peak), str(h.pca.dim), h.plane or "-", h.primitive,
            "-" if best is None else f"{best.rms:.3g}", cat, ", ".join(h.candidates) or "-",
        ))
    lines = _columns(rows)
    if any(h.offset is not None for h in analysis.handles):
        lines.append("* classified from a perturbed point (the handle sits on a rotation centre)")
    for h in analysis.handles:
        if h.reason:
            lines.append(f"{h.name}: {h.reason}")
    axis_rows = [("axis", "period", "y", "z", "x from", "x to", "main", "driven by", "handles")]
    for a in analysis.axes:
        driven = "crank" if a.main else f"{a.parent} x{a.ratio}"
        axis_rows.append((
            a.name, _frac(a.period), f"{a.y:.1f}", f"{a.z:.1f}", f"{a.x_lo:.1f}", f"{a.x_hi:.1f}",
            "yes" if a.main else "", driven, ", ".join(a.handles),
        ))
    return "\n".join([*lines, "", *_columns(axis_rows)])


def _columns(rows: list[tuple[str, ...]]) -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]


def _plain(value):
    """numpy arrays and scalars, Fractions and tuples -> JSON-serialisable values."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Fraction):
        return str(value)
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def _fit_json(fit: Fit) -> dict:
    out = {f.name: _plain(getattr(fit, f.name)) for f in fields(fit) if f.name != "theta"}
    if hasattr(fit, "theta"):
        out["theta_range"] = [float(fit.theta.min()), float(fit.theta.max())]
    return out


def _handle_json(h: HandleAnalysis) -> dict:
    return {
        "name": h.name,
        "k": h.k,
        "k_peak": h.k_peak,
        "period": _frac(h.period) if h.period else None,
        "center": _plain(h.center),
        "dim": h.pca.dim,
        "planar": h.planar,
        "plane": h.plane,
        "normal": _plain(h.pca.normal),
        "extent": h.pca.extent,
        "primitive": h.primitive,
        "rms": None if h.best is None else h.best.rms,
        "category": h.category,
        "nearest": h.nearest,
        "candidates": list(h.candidates),
        "reason": h.reason,
        "offset": _plain(h.offset),
        "fits": [_fit_json(f) for f in h.fits],
    }


def _axis_json(a: DrivingAxis) -> dict:
    out = {f.name: _plain(getattr(a, f.name)) for f in fields(a)}
    out["period"] = str(a.period)
    return out


def to_json(analysis: Analysis) -> dict:
    """The analysis as plain JSON values: numbers, strings, lists, dicts, None. Fractions (periods,
    speed ratios) are strings "1/2"; fit angle arrays are reduced to ``theta_range``."""
    return {
        "box": {"min": _plain(analysis.box.min), "size": _plain(analysis.box.size)},
        "handles": [_handle_json(h) for h in analysis.handles],
        "axes": [_axis_json(a) for a in analysis.axes],
    }
