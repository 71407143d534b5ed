"""Motion forms of TOYSPEC.md -> joint values or world rigid frames, and joint projection."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from cadtoy.rigid import RigidMotion
from cadtoy.spec.fields import (
    MAX_MAGNITUDE,
    Problems,
    describe,
    file_problem,
    finite_float,
    join,
    mapping,
    name_text,
    number,
    one_of,
    read_limited,
    string,
)
from cadtoy.spec.model import Joint

HEADER = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"]
MAX_CSV_BYTES = 8_000_000  # 2000 frames of 7 numbers need well under 1 MB


@dataclass(frozen=True, eq=False)
class MotionInput:
    """A parsed ``motion``: world frames, or joint values (rad for a hinge, mm for a slider)."""

    world: RigidMotion | None = None
    joint_values: np.ndarray | None = None


def read_motion(p: Problems, raw: object, path: str, joint: Joint | None, frames: int,
                base_dir: Path) -> MotionInput | None:
    raw = mapping(p, raw, path, optional=("frames", "joint", "keyframes"))
    if raw is None:
        return None
    form = one_of(p, raw, path, ("frames", "joint", "keyframes"))
    if form is None:
        return None
    sub = join(path, form)
    if form == "frames":
        rows = _frame_rows(p, raw[form], sub, frames, base_dir)
        return None if rows is None else MotionInput(world=RigidMotion.from_rows(rows))
    if joint is not None and joint.type not in ("hinge", "slider"):
        p.add(sub, f"joint-space motion needs a hinge or slider joint, this one is {joint.type}")
        return None
    values = (_joint_list(p, raw[form], sub, frames) if form == "joint"
              else _keyframes(p, raw[form], sub, frames))
    if values is None or joint is None:
        return None
    if not np.all(np.isfinite(values)):
        p.add(sub, "the motion has non-finite values (keyframes too close together in t?)")
        return None
    if abs(values[0]) > 1e-6:
        p.add(sub, f"the value at frame 0 must be 0 (values are relative to frame 0), "
              f"got {values[0]:g}")
        return None
    if joint.type == "hinge":
        values = np.radians(values)
    if joint.limits is not None:
        lo, hi = joint.limits
        bad = np.flatnonzero((values < lo - 1e-9) | (values > hi + 1e-9))
        if len(bad):
            j = int(bad[0])
            scale = np.degrees if joint.type == "hinge" else (lambda v: v)
            p.add(sub, f"value {scale(values[j]):.4g} at frame {j} is outside the joint limits "
                  f"[{scale(lo):g}, {scale(hi):g}]")
            return None
    return MotionInput(joint_values=values)


def _joint_list(p: Problems, raw: object, path: str, frames: int) -> np.ndarray | None:
    if not isinstance(raw, list) or len(raw) != frames:
        n = len(raw) if isinstance(raw, list) else describe(raw)
        p.add(path, f"expected a list of {frames} numbers (one per frame), got {n}")
        return None
    before = len(p.lines)
    vals = [number(p, v, f"{path}[{i}]") for i, v in enumerate(raw)]
    return None if len(p.lines) > before else np.array(vals, float)


def _keyframes(p: Problems, raw: object, path: str, frames: int) -> np.ndarray | None:
    raw = mapping(p, raw, path, required=("points",), optional=("interpolation",))
    if raw is None or "points" not in raw:
        return None
    kind = string(p, raw.get("interpolation", "cubic"), join(path, "interpolation"),
                  ("linear", "cubic"))
    pts = raw["points"]
    ppath = join(path, "points")
    if not isinstance(pts, list) or len(pts) < 2:
        p.add(ppath, f"expected a list of at least 2 [t, value] pairs, got {describe(pts)}")
        return None
    before = len(p.lines)
    ts, vs = [], []
    for i, pt in enumerate(pts):
        if not isinstance(pt, list) or len(pt) != 2:
            p.add(f"{ppath}[{i}]", f"expected [t, value], got {describe(pt)}")
            continue
        t = number(p, pt[0], f"{ppath}[{i}][0]", ge=0.0)
        v = number(p, pt[1], f"{ppath}[{i}][1]")
        if t is not None and t >= 1.0:
            p.add(f"{ppath}[{i}][0]", f"t must be < 1 (cycles), got {t:g}")
        ts.append(t)
        vs.append(v)
    if len(p.lines) > before or kind is None:
        return None
    t = np.array(ts, float)
    v = np.array(vs, float)
    back = np.flatnonzero(np.diff(t) <= 0)
    if len(back):
        i = int(back[0]) + 1
        p.add(f"{ppath}[{i}][0]", f"t must be strictly increasing, {t[i]:g} follows {t[i - 1]:g}")
        return None
    with np.errstate(all="ignore"):  # keyframes 1e-300 apart overflow the spline's slopes
        try:
            return interpolate_keyframes(t, v, kind, frames)
        except ValueError:
            return np.full(frames, np.nan)  # reported as non-finite by read_motion


def interpolate_keyframes(t: np.ndarray, v: np.ndarray, kind: str, frames: int) -> np.ndarray:
    """Periodic interpolation of keyframes (K,) at t_j = j / frames -> (frames,) values."""
    tt = np.append(t, t[0] + 1.0)
    vv = np.append(v, v[0])
    query = np.arange(frames) / frames
    query = np.where(query < t[0], query + 1.0, query)
    if kind == "linear":
        return np.interp(query, tt, vv)
    return CubicSpline(tt, vv, bc_type="periodic")(query)


def _frame_rows(p: Problems, raw: object, path: str, frames: int, base_dir: Path
                ) -> np.ndarray | None:
    if isinstance(raw, str):
        csv_rows = _read_csv(p, raw, path, base_dir, frames)
        if csv_rows is None:
            return None
        rows, count = csv_rows
        shown = name_text(raw)
        label = lambda i: f"{shown} row {i}"  # noqa: E731
    elif isinstance(raw, list):
        rows, count = raw, len(raw)
        label = lambda i: f"row {i}"  # noqa: E731
    else:
        p.add(path, f"expected a CSV file name or a list of rows, got {describe(raw)}")
        return None
    if count != frames:
        p.add(path, f"has {count} rows, expected {frames} (one per frame)")
        return None
    before = len(p.lines)
    out = np.zeros((frames, 7))
    for i, row in enumerate(rows):
        if not isinstance(row, (list, tuple)) or len(row) != 7:
            n = len(row) if isinstance(row, (list, tuple)) else describe(row)
            p.add(path, f"{label(i)} has {n} values, expected 7 (tx,ty,tz,qw,qx,qy,qz)")
            continue
        for k, v in enumerate(row):
            if isinstance(v, str):
                try:
                    v = float(v)
                except ValueError:
                    p.add(path, f"{label(i)} value {k + 1} is not a number: {describe(v)}")
                    break
            f = None if isinstance(v, bool) or not isinstance(v, (int, float)) \
                else finite_float(v)
            if f is None:
                p.add(path, f"{label(i)} value {k + 1} is not a finite number: {describe(v)}")
                break
            if k < 3 and abs(f) > MAX_MAGNITUDE:
                p.add(path, f"{label(i)} value {k + 1} must be between {-MAX_MAGNITUDE:g} and "
                      f"{MAX_MAGNITUDE:g} mm, got {f:g}")
                break
            out[i, k] = f
        else:
            q = out[i, 3:]
            if np.abs(q).max() * np.linalg.norm(_scaled(q)) < 1e-12:
                p.add(path, f"{label(i)} has a zero quaternion")
    if len(p.lines) > before:
        return None
    q = _scaled(out[:, 3:])  # normalised without overflow (1e200 squared is inf)
    out[:, 3:] = q / np.linalg.norm(q, axis=1, keepdims=True)
    if np.abs(out[0, :3]).max() > 1e-6 or abs(abs(out[0, 3]) - 1.0) > 1e-6:
        p.add(path, f"{label(0)} must be the identity (0,0,0,1,0,0,0), got "
              f"{np.round(out[0], 6).tolist()}")
        return None
    return out


def _scaled(q: np.ndarray) -> np.ndarray:
    """Quaternions divided by their largest component's size, so that squaring cannot
    overflow; a zero quaternion stays zero."""
    m = np.abs(q).max(axis=-1, keepdims=True)
    return q / np.where(m > 0, m, 1.0)


def _read_csv(p: Problems, name: str, path: str, base_dir: Path, frames: int
              ) -> tuple[list[list[str]], int] | None:
    """The first ``frames`` + 1 data rows of a CSV file (without its header) and how many data
    rows it has; None after a problem."""
    file = base_dir / name
    shown = name_text(name)
    problem = file_problem(file, MAX_CSV_BYTES)
    if problem is None:
        try:
            data = read_limited(file, MAX_CSV_BYTES)
        except OSError as exc:
            problem = f"cannot read ({exc.strerror or type(exc).__name__})"
    if problem is not None:
        p.add(path, f"{shown}: {problem}")
        return None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        p.add(path, f"{shown}: not UTF-8 text (byte {exc.start})")
        return None
    rows: list[list[str]] = []
    count = 0
    try:
        for r in csv.reader(io.StringIO(text)):
            if not r or not any(c.strip() for c in r):
                continue
            if count == 0 and not rows and [c.strip().lower() for c in r] == HEADER:
                continue
            count += 1
            if len(rows) <= frames:
                rows.append([c.strip() for c in r])
    except csv.Error as exc:
        p.add(path, f"{shown}: not a valid CSV file ({exc})")
        return None
    return rows, count


def project_onto_joint(joint: Joint, parent: RigidMotion, world: RigidMotion
                       ) -> tuple[np.ndarray, RigidMotion]:
    """World frames of a jointed component -> (joint values (N,), the projected world motion).

    The joint's own motion is ``parent⁻¹ ∘ world``; a hinge keeps its twist about the axis, a
    slider the translation along it, a fixed joint nothing."""
    local = parent.inverse().compose(world)
    if joint.type == "hinge":
        from scipy.spatial.transform import Rotation

        q = Rotation.from_matrix(local.R).as_quat()  # x, y, z, w
        twist = 2.0 * np.arctan2(q[:, :3] @ joint.axis, q[:, 3])
        values = (twist + np.pi) % (2 * np.pi) - np.pi
        values = np.unwrap(values)
        values -= values[0]
    elif joint.type == "slider":
        values = local.t @ joint.axis
        values -= values[0]
    else:
        values = np.zeros(world.frames)
    return values, parent.compose(joint.motion(values))
