"""Hypothesis strategies that break a valid spec: values of the wrong type, missing and extra
fields, non-finite and absurd numbers, unknown names and parent cycles, malformed YAML text and
bytes, YAML alias bombs, and unreadable or degenerate mesh and CSV files."""

from __future__ import annotations

import copy
import math
import struct

from hypothesis import strategies as st

from tests.robustness.helpers import binary_stl, dump, rich_spec

# ---------------------------------------------------------------- values and keys

NO_SURROGATES = st.characters(blacklist_categories=("Cs",))
NAMES = ["base", "arm", "flag", "pad", "lid", "ghost", "Arm", "", "a b", "base "]

weird_strings = st.one_of(
    st.text(NO_SURROGATES, max_size=12),
    st.sampled_from(NAMES + ["hinge", "slider", "ball", "cubic", "gear", "slotted", "1e3", "nan",
                             ".inf", "0x10", "yes", "~", "a\nb", "tab\there", "\x00", "\u2028",
                             "é", "../../etc/passwd", "meshes/none.stl", "lid.stl", "lid.csv"]),
    st.integers(1, 6).map(lambda k: "x" * 10**k),  # up to a megabyte
)
numbers = st.one_of(
    st.integers(-10, 300),
    st.sampled_from([0, -1, 8, 2000, 2001, 2**31, 2**63, -(2**64), 10**20, 10**400,
                     -(10**400), 0.5, -0.0, 1e-300, 5e-324, 1e300, -1e308, 1.7e308]),
    st.floats(allow_nan=True, allow_infinity=True),
)


def _nest(depth: int, leaf: object) -> object:
    for _ in range(depth):
        leaf = [leaf]
    return leaf


scalars = st.one_of(st.none(), st.booleans(), numbers, weird_strings)
values = st.recursive(
    scalars | st.just([]) | st.just({}),
    lambda inner: st.one_of(st.lists(inner, max_size=8),
                            st.dictionaries(weird_strings | st.integers(), inner, max_size=4)),
    max_leaves=12,
) | st.builds(_nest, st.integers(1, 60), scalars)
keys = st.one_of(st.sampled_from(["colour", "name", "frames", "mesh", "box", "points", "min",
                                  "extra_field"]),
                 weird_strings, st.integers(-3, 3), st.booleans(), st.none())


# ---------------------------------------------------------------- tree walking

def paths(node, prefix=()):
    """Every (path, value) below ``node``; a path is a tuple of keys and indices."""
    items = (node.items() if isinstance(node, dict)
             else enumerate(node) if isinstance(node, list) else ())
    for k, v in items:
        yield prefix + (k,), v
        yield from paths(v, prefix + (k,))


def _parent(spec, path):
    node = spec
    for k in path[:-1]:
        node = node[k]
    return node


def _containers(spec, kind):
    found = [((), spec)] if isinstance(spec, kind) else []
    return found + [(p, v) for p, v in paths(spec) if isinstance(v, kind)]


OPS = ("set", "set", "number", "tweak", "tweak", "delete", "extra", "empty", "dup", "rename",
       "retype")


@st.composite
def mutated_specs(draw, ops: tuple[str, ...] = OPS) -> dict:
    """A rich valid spec after 0-3 mutations drawn from ``ops``."""
    spec = rich_spec()
    for _ in range(draw(st.integers(0, 3))):
        op = draw(st.sampled_from(ops))
        all_paths = [p for p, _ in paths(spec)]
        if op in ("set", "number", "tweak", "delete", "retype") and all_paths:
            if op in ("number", "tweak"):
                numeric = [p for p, v in paths(spec)
                           if isinstance(v, (int, float)) and not isinstance(v, bool)]
                all_paths = numeric or all_paths
            path = draw(st.sampled_from(all_paths))
            parent, key = _parent(spec, path), path[-1]
            if op == "delete":
                del parent[key]
            elif op == "number":
                parent[key] = draw(numbers)
            elif op == "tweak":  # a plausible edit, that often leaves the spec valid
                old = parent[key]
                if isinstance(old, (int, float)) and not isinstance(old, bool):
                    parent[key] = old * draw(st.sampled_from([-1, 0.5, 0.999, 1.001, 2])) \
                        + draw(st.sampled_from([0, 0.1, 1, -3]))
            elif op == "retype":
                old = parent[key]
                parent[key] = draw(st.sampled_from([[old], {"value": old}, str(old), None,
                                                    [old, old]]))
            else:
                parent[key] = draw(values)
        elif op == "extra":
            _, node = draw(st.sampled_from(_containers(spec, dict)))
            node[draw(keys)] = draw(values)
        elif op in ("empty", "dup"):
            lists = _containers(spec, list)
            if lists:
                _, node = draw(st.sampled_from(lists))
                if op == "empty":
                    node.clear()
                elif node:
                    node.append(copy.deepcopy(draw(st.sampled_from(node))))
        elif op == "rename":
            comps = spec.get("components")
            if isinstance(comps, list) and comps:
                item = draw(st.sampled_from(comps))
                if isinstance(item, dict):
                    field = draw(st.sampled_from(["parent", "parent", "name"]))
                    item[field] = draw(st.sampled_from(NAMES) | weird_strings)
    return spec


# ---------------------------------------------------------------- raw spec text

def _bomb(width: int, depth: int, where: str) -> bytes:
    """'Billion laughs': a0 holds 10 strings, a(i) holds ``width`` aliases of a(i-1), so a(depth)
    stands for 10 * width**depth strings. ``value``: the toy's name is the bomb, so that the
    loader reads it (and describes it in a message)."""
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, depth + 1):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    valid = dump(rich_spec()).decode()
    if where == "value":
        valid = valid.replace("name: tiny", f"name: *a{depth}")
    return ("\n".join(lines) + "\n" + valid).encode()


def _edit(text: bytes, edits: list[tuple[int, int, bytes]]) -> bytes:
    for pos, cut, insert in edits:
        pos %= len(text) + 1
        text = text[:pos] + insert + text[pos + cut:]
    return text


VALID_TEXT = None


def _valid_text() -> bytes:
    global VALID_TEXT
    if VALID_TEXT is None:
        VALID_TEXT = dump(rich_spec())
    return VALID_TEXT


evil_snippets = st.sampled_from([
    b"[", b"]", b"{", b"}", b":", b": ", b"- ", b"&a ", b"*a", b"*undefined",
    b"!!python/object:os.system ",
    b"!!float abc", b"!!int abc", b"!!bool maybe", b"!!timestamp xyz", b"2020-13-45",
    b"!!binary %%%", b"!!set ", b"!!omap ", b"<<: *a", b"\t", b"\x00", b"\x01", b"\xff",
    b"\xc3\x28", b"\xef\xbb\xbf", b"\r", b"\n", b"'", b'"', b"\\", b"#", b"%YAML 1.1\n",
    b"---\n", b"...\n", b"? ", b"|", b">", b"0x" + b"f" * 5000, b"1" * 5000, b"0b" + b"1" * 9000,
    b"1" * 400, b"1e999", b".nan", b"-.inf", b"~", b"null",
])


@st.composite
def raw_spec_texts(draw) -> bytes:
    kind = draw(st.sampled_from(["edit", "edit", "edit", "random", "deep", "bomb", "recursive",
                                 "scalar", "encoding"]))
    valid = _valid_text()
    if kind == "edit":
        inserts = st.one_of(evil_snippets, evil_snippets, evil_snippets, st.binary(max_size=8))
        edits = draw(st.lists(st.tuples(st.integers(0, len(valid)), st.integers(0, 30), inserts),
                              min_size=1, max_size=4))
        return _edit(valid, edits)
    if kind == "random":
        return draw(st.binary(max_size=200) | st.text(max_size=200).map(
            lambda s: s.encode("utf-8", "surrogatepass")))
    if kind == "deep":
        depth = draw(st.sampled_from([10, 63, 64, 65, 100, 500, 990, 1000, 5000, 100_000]))
        style = draw(st.sampled_from(["flow-list", "flow-map", "block-list", "block-map", "field"]))
        if style == "flow-list":
            return b"[" * depth + b"]" * depth
        if style == "flow-map":
            return b"{a: " * depth + b"1" + b"}" * depth
        if style in ("block-list", "block-map"):
            depth = min(depth, 300)
            step = "-" if style == "block-list" else "a:"
            return ("".join("  " * i + step + "\n" for i in range(depth)) + "  " * depth
                    + "1\n").encode()
        return valid.replace(b"frames: 8", b"frames: " + b"[" * depth + b"]" * depth)
    if kind == "bomb":
        return _bomb(draw(st.integers(2, 12)), draw(st.integers(1, 12)),
                     draw(st.sampled_from(["top", "value"])))
    if kind == "recursive":
        return draw(st.sampled_from([
            b"&a [*a]", b"&a {x: *a}", b"a: &a [1, *a]\n",
            valid.replace(b"components:", b"components: &c\n- *c\n- ", 1),
            valid.replace(b"name: tiny", b"name: &n [*n]"),
        ]))
    if kind == "scalar":
        big = draw(st.sampled_from([b"1" * 5000, b"0x" + b"f" * 5000, b"0o" + b"7" * 6000,
                                    b"1" * 400, b"1" * 400 + b".5", b"-0b" + b"1" * 20000,
                                    b"1:" * 200 + b"1", b"1e400", b"0x", b"'" + b"x" * 10**6 + b"'",
                                    b"!!float abc", b"2020-02-30", b"!!bool maybe"]))
        field = draw(st.sampled_from([b"frames: 8", b"cadtoy: 1", b"seed: 3", b"radius: 5",
                                      b"name: tiny", b"- 30"]))
        return valid.replace(field, field.split(b":")[0] + b": " + big
                             if b":" in field else b"- " + big, 1)
    text = valid.decode()
    return draw(st.sampled_from([text.encode("utf-16"), text.encode("utf-32"),
                                 b"\xef\xbb\xbf" + valid, text.encode("latin-1") + b"\xe9\xff",
                                 valid.replace(b"tiny", b"t\xe9ny")]))


# ---------------------------------------------------------------- mesh and CSV files

TRI = [(0, 0, 0), (10, 0, 0), (0, 10, 0)]
COLLINEAR = [(0, 0, 0), (1, 1, 1), (2, 2, 2)]
NAN_TRI = [(0, 0, 0), (math.nan, 0, 0), (0, 10, 5)]


def _ascii_stl(tris) -> bytes:
    out = ["solid t"]
    for tri in tris:
        out += ["facet normal 0 0 1", "outer loop", *[f"vertex {x} {y} {z}" for x, y, z in tri],
                "endloop", "endfacet"]
    return ("\n".join(out + ["endsolid t"]) + "\n").encode()


def _obj(verts, faces) -> bytes:
    return ("".join(f"v {x} {y} {z}\n" for x, y, z in verts)
            + "".join("f " + " ".join(str(i) for i in f) + "\n" for f in faces)).encode()


def _ply(verts, faces, n_verts=None, n_faces=None, binary=False) -> bytes:
    head = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0",
            f"element vertex {len(verts) if n_verts is None else n_verts}",
            "property float x", "property float y", "property float z",
            f"element face {len(faces) if n_faces is None else n_faces}",
            "property list uchar int vertex_indices", "end_header"]
    text = ("\n".join(head) + "\n").encode()
    if binary:
        return text + b"".join(struct.pack("<3f", *v) for v in verts) + b"".join(
            struct.pack("<B3i", 3, *f) for f in faces)
    return text + ("".join(f"{x} {y} {z}\n" for x, y, z in verts)
                   + "".join("3 " + " ".join(map(str, f)) + "\n" for f in faces)).encode()


BOX_V = [(15, 50, 15), (25, 50, 15), (25, 54, 15), (15, 54, 15),
         (15, 50, 25), (25, 50, 25), (25, 54, 25), (15, 54, 25)]
BOX_F = [(1, 2, 3), (1, 3, 4), (5, 6, 7), (5, 7, 8), (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6),
         (3, 4, 8), (3, 8, 7), (4, 1, 5), (4, 5, 8)]

MESHES = {
    "empty": ("stl", b""),
    "solid-empty": ("stl", b"solid x\nendsolid x\n"),
    "one-triangle-ascii": ("stl", _ascii_stl([TRI])),
    "one-triangle-binary": ("stl", binary_stl([TRI])),
    "collinear-stl": ("stl", _ascii_stl([COLLINEAR])),
    "collinear-obj": ("obj", _obj(COLLINEAR, [(1, 2, 3)])),
    "point-obj": ("obj", _obj([(1, 1, 1)] * 3, [(1, 2, 3)])),
    "flat-line-obj": ("obj", _obj([(0, 0, 0), (5, 0, 0), (9, 0, 0)], [(1, 2, 3)])),
    "nan-stl": ("stl", _ascii_stl([NAN_TRI, TRI])),
    "nan-binary-stl": ("stl", binary_stl([NAN_TRI])),
    "inf-obj": ("obj", _obj([(0, 0, 0), (math.inf, 0, 0), (0, 1, 1), (1, 1, 1)],
                            [(1, 2, 3), (1, 3, 4)])),
    "nan-ply": ("ply", _ply([(0, 0, 0), (math.nan, 1, 0), (0, 1, 1)], [(0, 1, 2)])),
    "huge-coords-obj": ("obj", _obj([(0, 0, 0), (1e38, 0, 0), (0, 1e38, 0)], [(1, 2, 3)])),
    "bad-index-obj": ("obj", _obj(BOX_V[:3], [(1, 2, 99)])),
    "negative-index-obj": ("obj", _obj(BOX_V[:3], [(-1, -2, -3), (-1, -2, -9)])),
    "two-vertex-face-obj": ("obj", _obj(BOX_V[:3], [(1, 2)])),
    "points-only-obj": ("obj", _obj(BOX_V, [])),
    "box-obj": ("obj", _obj(BOX_V, BOX_F)),
    "box-ply": ("ply", _ply(BOX_V, [tuple(i - 1 for i in f) for f in BOX_F])),
    "box-ply-binary": ("ply", _ply(BOX_V, [tuple(i - 1 for i in f) for f in BOX_F],
                                   binary=True)),
    "ply-lying-header": ("ply", _ply(BOX_V, [], n_verts=10**11, n_faces=10**11)),
    "ply-lying-binary": ("ply", _ply(BOX_V, [(0, 1, 2)], n_verts=10**9, n_faces=5,
                                     binary=True)),
    "ply-bad-index": ("ply", _ply(BOX_V, [(0, 1, 2000000000)])),
    "stl-lying-count": ("stl", binary_stl([TRI], count=10**9)),
    "stl-short": ("stl", binary_stl([TRI])[:100]),
    "ply-garbage": ("ply", b"ply\nformat nonsense\n\x00\x01"),
    "obj-garbage": ("obj", b"v a b c\nf x y z\n\xff\xfe"),
}
mesh_files = st.one_of(
    st.sampled_from(sorted(MESHES)).map(lambda k: MESHES[k]),
    st.tuples(st.sampled_from(["stl", "obj", "ply", "STL"]), st.binary(max_size=300)),
    st.tuples(st.sampled_from(["stl", "obj", "ply"]),
              st.sampled_from([b"solid ", b"ply\n", b"v ", b"\0" * 84]).flatmap(
                  lambda head: st.binary(max_size=200).map(lambda b: head + b))),
)

CELLS = st.one_of(
    st.sampled_from(["0", "1", "0.5", "-2", "nan", "inf", "-inf", "1e999", "", " ", "abc",
                     "0x10", "1_0", "1" * 400, "1" * 5000, '"1"', "1,", "\x00", "\ufeff0",
                     "\u0661"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(NO_SURROGATES, max_size=6),
)
IDENTITY = ["0", "0", "0", "1", "0", "0", "0"]


@st.composite
def csv_files(draw) -> bytes:
    kind = draw(st.sampled_from(["rows", "rows", "rows", "bytes", "special"]))
    if kind == "bytes":
        return draw(st.binary(max_size=300))
    if kind == "special":
        return draw(st.sampled_from([
            b"", b"tx,ty,tz,qw,qx,qy,qz\n", b"\n\n\n", b"\xff\xfe" + b"0,0,0,1,0,0,0\n" * 8,
            b"0,0,0,1,0,0,0\n" * 7 + b"1" * 200_000 + b"\n",
            b"0,0,0,1,0,0,0\n" * 7 + b'"unclosed\n',
            b"0,0,0,1,0,0,0\r\n" * 8, b"0;0;0;1;0;0;0\n" * 8,
            b"0,0,0,1,0,0,0\n" * 8 + b"\x00\n", b"0,0,0,1,0,0,0\n" * 20_000,
            b"0,0,0,0,0,0,0\n" * 8, b"0,0,0,1e200,1e200,0,0\n" * 8,
            b"0,0,0,1,0,0,0\n" + b"0,0,0,1e-200,0,0,0\n" * 7,
            b"0,0,0,1,0,0,0\n" + b"1e308,1e308,1e308,1,0,0,0\n" * 7,
        ]))
    n = draw(st.integers(0, 12))
    rows = [list(IDENTITY)] + [[str(draw(st.integers(0, 3))), "0", "0", "1", "0", "0", "0"]
                               for _ in range(n - 1)]
    for _ in range(draw(st.integers(0, 4))):
        if not rows:
            break
        row = draw(st.sampled_from(rows))
        op = draw(st.sampled_from(["cell", "cell", "drop", "add"]))
        if op == "cell" and row:
            row[draw(st.integers(0, len(row) - 1))] = draw(CELLS)
        elif op == "drop" and row:
            row.pop()
        else:
            row.append(draw(CELLS))
    header = draw(st.sampled_from(["tx,ty,tz,qw,qx,qy,qz\n", "", "TX, ty ,tz,qw,qx,qy,qz\n",
                                   "x,y,z\n", "# comment\n"]))
    return (header + "".join(",".join(r) + "\n" for r in rows)).encode("utf-8")


file_names = st.sampled_from([
    "missing.stl", "missing.csv", ".", "sub", "sub/", "a\x00b.stl", "a\x00b.csv",
    "new\nline.stl", "new\nline.csv", "x" * 300 + ".stl", "x" * 300 + ".csv", "/dev/null",
    "/dev/null.stl", "/proc/self/status", "lid.STL", "lid", "toy.yaml", "", "lid.step.txt",
    "/", "sub/../lid.stl", "../" * 40 + "lid.csv",
])
