"""Load a toy spec (YAML or JSON) into a validated `Toy`, reporting every problem at once."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import yaml

from cadtoy.errors import SpecError
from cadtoy.rigid import RigidMotion
from cadtoy.spec.fields import (
    Problems,
    describe,
    integer,
    join,
    mapping,
    number,
    read_limited,
    string,
    vector,
)
from cadtoy.spec.gear_train import read_gear_train
from cadtoy.spec.model import (
    CONNECTIONS,
    JOINT_TYPES,
    PART_TYPES,
    Box,
    Component,
    Handle,
    Joint,
    Options,
    Printer,
    Region,
    Shape,
    Toy,
)
from cadtoy.spec.motion import MotionInput, project_onto_joint, read_motion
from cadtoy.spec.shapes import read_shape

NAME = re.compile(r"^[a-z0-9-]+$")
COMPONENT_NAME = re.compile(r"^[a-z0-9_-]+$")
MAX_FRAMES = 2000
MAX_ITERATIONS = 1_000_000
MAX_NAME = 100  # characters: names become folder and file names (out/<name>, stl/<part>.stl)
MAX_SPEC_BYTES = 2_000_000  # long motions belong in CSV files
MAX_YAML_VALUES = 200_000  # scalars, lists and mappings, with YAML aliases expanded
MAX_YAML_DEPTH = 64  # nesting levels
PROJECTION_WARNING = 0.01  # of the box diagonal


def load_toy(path: str | Path) -> Toy:
    """Read, validate and build the toy at ``path``; raises SpecError listing every problem."""
    path = Path(path)
    p = Problems(str(path))
    raw = _read_yaml(p, path)
    if raw is None:
        raise SpecError(p.report())
    toy = _build(p, raw, path)
    if p.lines:
        raise SpecError(p.report())
    return toy


def _read_yaml(p: Problems, path: Path) -> dict | None:
    try:
        data = read_limited(path, MAX_SPEC_BYTES)
    except FileNotFoundError:
        p.add("", "file not found")
        return None
    except OSError as exc:
        p.add("", f"cannot read ({exc.strerror or type(exc).__name__})")
        return None
    except ValueError:  # an embedded NUL in the name
        p.add("", "not a valid file name")
        return None
    if len(data) > MAX_SPEC_BYTES:
        p.add("", f"too large: over {MAX_SPEC_BYTES / 1e6:g} MB (give long motions as CSV "
              "files, see motion.frames)")
        return None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        p.add("", f"not UTF-8 text (byte {exc.start})")
        return None
    try:
        raw = _safe_load(text)
    except _TooLarge as exc:
        p.add("", f"too large: {exc}")
        return None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - text.rfind("\n", 0, exc.position)
        char = chr(exc.character) if isinstance(exc.character, int) else exc.character
        p.add("", f"not valid YAML: {exc.reason} ({describe(char)}) at line {line} "
              f"column {column}")
        return None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1} column {mark.column + 1}" if mark else ""
        what = getattr(exc, "problem", None) or type(exc).__name__
        p.add("", f"not valid YAML: {what}{where}")
        return None
    except RecursionError:
        p.add("", "not valid YAML: nested too deeply")
        return None
    if not isinstance(raw, dict):
        p.add("", f"expected a mapping at the top level, got {describe(raw)}")
        return None
    return raw


class _TooLarge(Exception):
    """The YAML is over a size limit (its message says which)."""


class _SpecLoader(yaml.SafeLoader):
    """yaml.SafeLoader with limits: at most MAX_YAML_DEPTH levels of nesting and
    MAX_YAML_VALUES values, and a value that Python cannot hold (an integer of 5000 digits, the
    date 2020-13-45, ``!!float abc``) is a YAML error at its line rather than a crash."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self._depth = 0
        self._values = 0

    def compose_node(self, parent, index):
        self._depth += 1
        self._values += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f"nested too deeply (more than {MAX_YAML_DEPTH} levels)",
                    self.peek_event().start_mark)
            if self._values > MAX_YAML_VALUES:
                raise _TooLarge(f"more than {MAX_YAML_VALUES} YAML values (give long motions as "
                                "CSV files, see motion.frames)")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except (yaml.YAMLError, RecursionError):
            raise
        except (ValueError, TypeError, KeyError, AttributeError, OverflowError) as exc:
            tag = node.tag.rsplit(":", 1)[-1]
            why = ("too many digits" if "digits" in str(exc)
                   else str(exc)[:60] if isinstance(exc, ValueError) else f"not a valid {tag}")
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read {describe(node.value)} as {tag} ({why})",
                node.start_mark) from None


def _safe_load(text: str) -> object:
    """yaml.safe_load within the limits of _SpecLoader, and with YAML aliases: an alias bomb
    ("billion laughs") or a recursive alias is refused before anything is built from it."""
    loader = _SpecLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        size = _expanded_size(node)
        if size is None:
            raise _TooLarge("a YAML alias refers to a list or mapping that contains it "
                            "(recursive data)")
        if size > MAX_YAML_VALUES:
            raise _TooLarge(f"YAML aliases expand to more than {MAX_YAML_VALUES} values")
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _expanded_size(root: yaml.Node) -> int | None:
    """How many values the YAML node graph stands for with its aliases expanded (capped just
    over MAX_YAML_VALUES), or None when an alias makes it recursive. Iterative, linear in the
    number of distinct nodes."""
    size: dict[int, int] = {}
    busy: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        key = id(node)
        children = _children(node)
        if finished:
            busy.discard(key)
            total = 1 + sum(size[id(c)] for c in children)
            size[key] = min(total, MAX_YAML_VALUES + 1)
        elif key in busy:
            return None  # reached again from below itself: a cycle
        elif key not in size:
            busy.add(key)
            stack.append((node, True))
            stack.extend((c, False) for c in children)
    return size[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return []


def _build(p: Problems, raw: dict, path: Path) -> Toy | None:
    raw = mapping(p, raw, "", required=("cadtoy", "name", "frames", "box", "components",
                                        "handles"), optional=("options", "printer",
                                                              "gear_train"))
    if "cadtoy" in raw and raw["cadtoy"] != 1:
        p.add("cadtoy", f"unsupported spec version {describe(raw['cadtoy'])}, expected 1")
    name = None
    if "name" in raw:
        name = string(p, raw["name"], "name")
        if name is not None and not NAME.match(name):
            p.add("name", f"{describe(name)}: use lower-case letters, digits and '-' only")
            name = None
        elif name is not None and len(name) > MAX_NAME:
            p.add("name", f"{describe(name)}: use at most {MAX_NAME} characters")
            name = None
    frames = integer(p, raw["frames"], "frames", ge=8, le=MAX_FRAMES) if "frames" in raw else None
    box = _box(p, raw["box"]) if "box" in raw else None
    options = _options(p, raw.get("options", {}))
    printer = _printer(p, raw.get("printer", {}))
    if "components" not in raw:
        return None
    components = _components(p, raw["components"], frames, path.parent, box)
    if components is None or "handles" not in raw:
        return None
    handles = _handles(p, raw["handles"], components)
    if options is not None and components:
        _check_decompose(p, options, components)
    train = None
    if "gear_train" in raw:
        train = read_gear_train(p, raw["gear_train"], "gear_train",
                                {c.name for c in components[0]})
    if p.lines or box is None or name is None or options is None or printer is None:
        return None
    comps, warnings = components
    return Toy(name, frames, box, tuple(comps), tuple(handles), options, printer, path,
               tuple(warnings), train)


def _box(p: Problems, raw: object) -> Box | None:
    raw = mapping(p, raw, "box", required=("size",), optional=("min",))
    if raw is None or "size" not in raw:
        return None
    lo = vector(p, raw.get("min", [0, 0, 0]), "box.min")
    size = vector(p, raw["size"], "box.size", gt=0)
    return None if lo is None or size is None else Box(lo, size)


def _options(p: Problems, raw: object) -> Options | None:
    raw = mapping(p, raw, "options", optional=("seed", "iterations", "parts", "decompose"))
    if raw is None:
        return None
    before = len(p.lines)
    seed = integer(p, raw.get("seed", 0), "options.seed", ge=0, le=2**32 - 1)
    iterations = integer(p, raw.get("iterations", 3000), "options.iterations", ge=0,
                         le=MAX_ITERATIONS)
    parts = _name_list(p, raw.get("parts", list(PART_TYPES)), "options.parts", PART_TYPES)
    decompose = _name_list(p, raw.get("decompose", []), "options.decompose", None, empty=True)
    if len(p.lines) > before:
        return None
    return Options(seed, iterations, tuple(parts), tuple(decompose))


def _name_list(p: Problems, raw: object, path: str, choices: tuple[str, ...] | None,
               empty: bool = False) -> list[str] | None:
    if not isinstance(raw, list) or (not raw and not empty):
        p.add(path, f"expected a non-empty list of names, got {describe(raw)}")
        return None
    out = []
    for i, v in enumerate(raw):
        s = string(p, v, f"{path}[{i}]", choices)
        if s is not None and s in out:
            p.add(f"{path}[{i}]", f"{describe(s)} is listed twice")
        elif s is not None:
            out.append(s)
    return out


def _printer(p: Problems, raw: object) -> Printer | None:
    keys = ("clearance", "hole_clearance", "nozzle", "layer", "min_wall", "bed")
    raw = mapping(p, raw, "printer", optional=keys)
    if raw is None:
        return None
    d = Printer()
    before = len(p.lines)
    vals = {k: number(p, raw.get(k, getattr(d, k)), f"printer.{k}",
                      **({"ge": 0.0} if k == "hole_clearance" else {"gt": 0.0}))
            for k in keys[:-1]}
    bed = vector(p, raw.get("bed", list(d.bed)), "printer.bed", gt=0)
    if len(p.lines) > before:
        return None
    return Printer(**vals, bed=tuple(float(b) for b in bed))


def _components(p: Problems, raw: object, frames: int | None, base_dir: Path, box: Box | None
                ) -> tuple[list[Component], list[str]] | None:
    """Components in parent-first order and projection warnings. Without a valid ``frames``
    the motions are not read, so that the rest of the spec is still checked."""
    if not isinstance(raw, list) or not raw:
        p.add("components", f"expected a non-empty list, got {describe(raw)}")
        return None
    parsed: dict[str, tuple[int, str, Joint | None, Shape | None, object]] = {}
    for i, item in enumerate(raw):
        path = f"components[{i}]"
        item = mapping(p, item, path, required=("name", "parent", "joint", "shape"),
                       optional=("motion",))
        if item is None:
            continue
        name = string(p, item["name"], join(path, "name")) if "name" in item else None
        if name is not None:
            if name == "base":
                p.add(join(path, "name"), "'base' is the static top plate, choose another name")
                name = None
            elif not COMPONENT_NAME.match(name):
                p.add(join(path, "name"), f"{describe(name)}: use lower-case letters, digits, "
                      "'-', '_'")
                name = None
            elif len(name) > MAX_NAME:
                p.add(join(path, "name"), f"{describe(name)}: use at most {MAX_NAME} characters")
                name = None
            elif name in parsed:
                p.add(join(path, "name"), f"{name!r} is already used by "
                      f"components[{parsed[name][0]}]")
                name = None
        parent = string(p, item["parent"], join(path, "parent")) if "parent" in item else None
        joint = _joint(p, item["joint"], join(path, "joint")) if "joint" in item else None
        shape = read_shape(p, item["shape"], join(path, "shape"), base_dir) \
            if "shape" in item else None
        if name is not None:
            parsed[name] = (i, parent, joint, shape, item.get("motion"))
    order = _topological(p, parsed)
    if order is None:
        return None
    comps: dict[str, Component] = {}
    warnings: list[str] = []
    for name in order:
        i, parent, joint, shape, motion_raw = parsed[name]
        path = f"components[{i}]"
        motion = None
        if motion_raw is not None and frames is not None:
            motion = read_motion(p, motion_raw, join(path, "motion"), joint, frames, base_dir)
        if joint is None or shape is None or (frames and motion_raw is not None and motion is None):
            continue
        if parent != "base" and parent not in comps:
            continue  # the parent had problems of its own
        parent_motion = (RigidMotion.identity(frames or 1) if parent == "base"
                         else comps[parent].motion)
        comp, warning = _component(name, parent, joint, shape, motion, parent_motion, box)
        comps[name] = comp
        if warning:
            warnings.append(f"{p.file}: {path}.motion.frames: {warning}")
    if len(comps) != len(parsed):
        return None
    return [comps[n] for n in order], warnings


def _component(name: str, parent: str, joint: Joint, shape: Shape, motion: MotionInput | None,
               parent_motion: RigidMotion, box: Box | None) -> tuple[Component, str | None]:
    frames = parent_motion.frames
    if motion is None:
        values = np.zeros(frames) if joint.dof else None
        world = parent_motion.compose(joint.motion(np.zeros(frames)))
        return Component(name, parent, joint, shape, world, values, False), None
    if motion.joint_values is not None:
        world = parent_motion.compose(joint.motion(motion.joint_values))
        return Component(name, parent, joint, shape, world, motion.joint_values, True), None
    if joint.type == "free":
        return Component(name, parent, joint, shape, motion.world, None, True), None
    values, projected = project_onto_joint(joint, parent_motion, motion.world)
    corners = shape.corners
    residual = float(np.abs(projected.apply(corners) - motion.world.apply(corners)).max())
    warning = None
    if box is not None and residual > PROJECTION_WARNING * box.diagonal:
        warning = (f"the frames do not follow the {joint.type} joint: projected onto it with a "
                   f"residual of {residual:.3g} mm")
    return Component(name, parent, joint, shape, projected, values if joint.dof else None,
                     True), warning


def _topological(p: Problems, parsed: dict) -> list[str] | None:
    """Component names ordered parents first; unknown parents and cycles are problems."""
    ok = True
    for i, parent, *_rest in parsed.values():
        if parent is not None and parent != "base" and parent not in parsed:
            p.add(f"components[{i}].parent", f"unknown component {describe(parent)} (use "
                  "'base' or the name of another component)")
            ok = False
    if not ok or any(v[1] is None for v in parsed.values()):
        return None
    order: list[str] = []
    state: dict[str, int] = {}
    for start in parsed:
        chain = []
        name = start
        while name != "base" and state.get(name) is None:
            state[name] = 1
            chain.append(name)
            name = parsed[name][1]
        if name != "base" and state.get(name) == 1:
            cycle = chain[chain.index(name):] if name in chain else [name]
            i = parsed[start][0]
            p.add(f"components[{i}].parent", "parent cycle: " + " -> ".join(cycle + [name]))
            return None
        for n in reversed(chain):
            state[n] = 2
            order.append(n)
    return order


def _joint(p: Problems, raw: object, path: str) -> Joint | None:
    raw = mapping(p, raw, path, required=("type",), optional=("origin", "axis", "limits"))
    if raw is None or "type" not in raw:
        return None
    kind = string(p, raw["type"], join(path, "type"), JOINT_TYPES)
    if kind is None:
        return None
    if kind in ("fixed", "free"):
        extra = [k for k in ("origin", "axis", "limits") if k in raw]
        if extra:
            p.add(join(path, extra[0]), f"a {kind} joint has no {extra[0]}")
            return None
        return Joint(kind)
    before = len(p.lines)
    for key in ("origin", "axis"):
        if key not in raw:
            p.add(join(path, key), f"required for a {kind} joint")
    if len(p.lines) > before:
        return None
    origin = vector(p, raw["origin"], join(path, "origin"))
    axis = vector(p, raw["axis"], join(path, "axis"), nonzero=True)
    limits = None
    if "limits" in raw:
        lim = vector(p, raw["limits"], join(path, "limits"), n=2)
        if lim is not None and not lim[0] <= 0.0 <= lim[1]:
            p.add(join(path, "limits"), f"[{lim[0]:g}, {lim[1]:g}] must contain 0 (limits are "
                  "relative to frame 0) with min <= max")
        elif lim is not None:
            limits = tuple(np.radians(lim)) if kind == "hinge" else (lim[0], lim[1])
    if len(p.lines) > before:
        return None
    return Joint(kind, origin, axis / np.linalg.norm(axis), limits)


def _handles(p: Problems, raw: object, components: tuple[list[Component], list[str]]
             ) -> list[Handle]:
    comps = {c.name: c for c in components[0]}
    if not isinstance(raw, list) or not raw:
        p.add("handles", f"expected a non-empty list, got {describe(raw)}")
        return []
    out: list[Handle] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(raw):
        path = f"handles[{i}]"
        item = mapping(p, item, path, required=("component", "connection", "point"),
                       optional=("region",))
        if item is None or any(k not in item for k in ("component", "connection", "point")):
            continue
        before = len(p.lines)
        comp = string(p, item["component"], join(path, "component"))
        if comp is not None and comp not in comps:
            p.add(join(path, "component"), f"unknown component {describe(comp)}")
        elif comp in seen:
            p.add(join(path, "component"), f"{comp!r} already has a handle (handles[{seen[comp]}])")
        connection = string(p, item["connection"], join(path, "connection"), CONNECTIONS)
        point = vector(p, item["point"], join(path, "point"))
        if len(p.lines) > before:
            continue
        seen[comp] = i
        c = comps[comp]
        if connection == "slotted" and c.joint.type != "hinge":
            p.add(join(path, "connection"), f"slotted needs a component with a hinge joint; "
                  f"{comp!r} has a {c.joint.type} joint (use rigid or translational)")
            continue
        region = _region(p, item.get("region"), join(path, "region"), c, point)
        if region is not None:
            out.append(Handle(comp, connection, point, region))
    return out


def _region(p: Problems, raw: object, path: str, comp: Component, point: np.ndarray
            ) -> Region | None:
    if raw is None:
        region = oriented_bounds(comp.shape)
        if region.contains(point, tol=1e-6 * max(1.0, float(region.half.max()))):
            return region
        lo, hi = comp.shape.bounds  # a point off the component: its AABB grown to reach it
        return Region.from_aabb(np.minimum(lo, point), np.maximum(hi, point))
    raw = mapping(p, raw, path, required=("min", "max"))
    if raw is None or "min" not in raw or "max" not in raw:
        return None
    lo = vector(p, raw["min"], join(path, "min"))
    hi = vector(p, raw["max"], join(path, "max"))
    if lo is None or hi is None:
        return None
    if np.any(lo > hi):
        p.add(path, "min must be <= max on every axis")
        return None
    region = Region.from_aabb(lo, hi)
    if not region.contains(point):
        p.add(path, f"does not contain the handle point {point.tolist()}")
        return None
    return region


def oriented_bounds(shape: Shape) -> Region:
    """The shape's oriented bounding box: trimesh's minimum-volume OBB. A flat shape (a plane
    mesh) gets the minimum-area rectangle in its plane (trimesh's 3D hull of coplanar points
    needs networkx to repair it), and a nearly flat one that trimesh cannot bound the box along
    its principal axes."""
    import trimesh

    pts = shape.vertices
    mean = pts.mean(0)
    _, _, vh = np.linalg.svd(pts - mean, full_matrices=False)
    local = (pts - mean) @ vh.T
    lo, hi = local.min(0), local.max(0)
    if hi[2] - lo[2] <= 1e-9 * (hi[0] - lo[0]):
        to_box, extents = trimesh.bounds.oriented_bounds_2D(local[:, :2])
        T = np.linalg.inv(to_box)  # box frame -> the plane's 2D coordinates
        center = mean + T[:2, 2] @ vh[:2] + (lo[2] + hi[2]) / 2 * vh[2]
        axes = np.vstack([T[:2, :2].T @ vh[:2], vh[2]])
        return Region(center, axes, np.array([extents[0], extents[1], hi[2] - lo[2]]) / 2)
    try:
        to_origin, extents = trimesh.bounds.oriented_bounds(pts)
    except Exception:  # noqa: BLE001 - a degenerate hull can fail anywhere inside trimesh
        return Region(mean + (lo + hi) / 2 @ vh, vh.copy(), (hi - lo) / 2)
    T = np.linalg.inv(to_origin)
    return Region(T[:3, 3].copy(), T[:3, :3].T.copy(), np.asarray(extents) / 2)


def _check_decompose(p: Problems, options: Options,
                     components: tuple[list[Component], list[str]]) -> None:
    comps = {c.name: c for c in components[0]}
    for i, name in enumerate(options.decompose):
        if name not in comps:
            p.add(f"options.decompose[{i}]", f"unknown component {describe(name)}")
        elif comps[name].parent == "base":
            p.add(f"options.decompose[{i}]", f"{name!r} has no parent component to be driven "
                  "in (its parent is base)")
