"""Field readers that collect problems instead of raising: every bad field is reported once.

Each reader takes the raw YAML value and its field path (``components[2].shape.box.size``) and
returns the parsed value, or ``None`` after recording a problem.
"""

from __future__ import annotations

import math
import os
import stat
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MAX_REPORTED = 100  # problem lines shown; the rest are counted in one last line
MAX_LINE = 500  # characters of one problem line after the file name
BIG_INT = 10**100  # integers above this are shown abbreviated in messages
MAX_MAGNITUDE = 1e6  # of any number: mm (a kilometre), degrees, cycles; beyond it float
#                      precision and overflow (1e200 squared is inf) make the geometry meaningless


@dataclass
class Problems:
    """Problems found in one spec file, in the order they were found.

    ``lines`` holds every problem (the spec's size caps bound how many there can be);
    ``report()`` is what the user sees: the first MAX_REPORTED and a count of the rest."""

    file: str
    lines: list[str] = field(default_factory=list)

    def add(self, path: str, message: str) -> None:
        text = f"{path}: {message}" if path else message
        self.lines.append(f"{self.file}: {one_line(text, MAX_LINE)}")

    def report(self) -> list[str]:
        if len(self.lines) <= MAX_REPORTED:
            return list(self.lines)
        more = len(self.lines) - MAX_REPORTED
        return self.lines[:MAX_REPORTED] + [f"{self.file}: ... and {more} more problems"]


def one_line(text: str, limit: int) -> str:
    """``text`` as one printable line (newlines and other control characters escaped) of at
    most ``limit`` characters, so that every problem is exactly one line of standard error."""
    if not text.isprintable():
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def describe(value: object) -> str:
    """A short description of a bad value for a message: its repr, cut at 40 characters.

    Built lazily, piece by piece, so that a YAML alias bomb (a list that shares itself a billion
    times), a recursive list or a megabyte string costs no more than a short one."""
    text = ""
    for piece in _repr_pieces(value, set()):
        text += piece
        if len(text) > 40:
            break
    text = one_line(text, 10**6)
    return text if len(text) <= 40 else text[:37] + "..."


def _repr_pieces(value: object, active: set[int]) -> Iterator[str]:
    if isinstance(value, (list, tuple, dict, set, frozenset)):
        if isinstance(value, (set, frozenset)) and not value:
            yield f"{type(value).__name__}()"
            return
        opening, closing = {list: "[]", tuple: "()", dict: "{}"}.get(type(value), "{}")
        if id(value) in active:  # a recursive structure, as repr shows it
            yield opening + "..." + closing
            return
        active.add(id(value))
        yield opening
        items = value.items() if isinstance(value, dict) else value
        for i, item in enumerate(items):
            if i:
                yield ", "
            if isinstance(value, dict):
                yield from _repr_pieces(item[0], active)
                yield ": "
                yield from _repr_pieces(item[1], active)
            else:
                yield from _repr_pieces(item, active)
        if isinstance(value, tuple) and len(value) == 1:
            yield ","
        yield closing
        active.discard(id(value))
    elif isinstance(value, (str, bytes)) and len(value) > 100:
        yield repr(value[:100])[:-1]  # the opening of the repr, without its closing quote
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > BIG_INT:
        yield f"{'-' if value < 0 else ''}an integer of {_digits(value)} digits"
    else:
        yield repr(value)


def _digits(value: int) -> int:
    """Decimal digits of a (possibly huge) integer, without converting it to text."""
    n = max(1, int(abs(value).bit_length() * math.log10(2)))
    return n + 1 if abs(value) >= 10**n else n


def show(value: object) -> str:
    """A value in a message: ``{value}`` for ordinary numbers, abbreviated when huge."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > BIG_INT:
        return describe(value)
    return str(value)


def key_text(key: object) -> str:
    """A mapping key as a segment of a field path: as written when it is a short printable
    string, otherwise its (short) repr."""
    if isinstance(key, str) and key.isprintable() and 0 < len(key) <= 40:
        return key
    if isinstance(key, (int, float, type(None))) and not isinstance(key, bool) \
            and not (isinstance(key, int) and abs(key) > BIG_INT):
        return str(key)
    return describe(key)


def name_text(name: str) -> str:
    """A file name from the spec in a message: as written when short and printable."""
    return name if name.isprintable() and 0 < len(name) <= 100 else describe(name)


def file_problem(file: Path, max_bytes: int) -> str | None:
    """Why ``file`` cannot be read as an input file, or None. Only regular files are read: a
    FIFO would block and /dev/zero never ends. Follows symlinks."""
    try:
        info = file.stat()
    except (FileNotFoundError, NotADirectoryError):
        return "file not found"
    except ValueError:  # an embedded NUL
        return "not a valid file name"
    except OSError as exc:
        return f"cannot read ({exc.strerror or type(exc).__name__})"
    if stat.S_ISDIR(info.st_mode):
        return "is a folder, not a file"
    if not stat.S_ISREG(info.st_mode):
        return "not a regular file"
    if info.st_size > max_bytes:
        return (f"the file is {info.st_size / 1e6:.1f} MB, over the limit of "
                f"{max_bytes / 1e6:g} MB")
    if not os.access(file, os.R_OK):
        return "cannot read (Permission denied)"
    return None


def read_limited(file: Path, max_bytes: int) -> bytes:
    """At most ``max_bytes`` + 1 bytes of ``file`` (the caller refuses a longer file)."""
    with open(file, "rb") as f:
        return f.read(max_bytes + 1)


def finite_float(value: object) -> float | None:
    """``value`` (int or float, not bool) as a finite float, or None (non-finite, or an
    integer too large for a float)."""
    try:
        v = float(value)
    except OverflowError:
        return None
    return v if math.isfinite(v) else None


def number(p: Problems, value: object, path: str, *, gt: float | None = None,
           ge: float | None = None, le: float | None = None) -> float | None:
    """A finite real number (not a bool) of size at most MAX_MAGNITUDE, optionally > gt,
    >= ge, <= le."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        p.add(path, f"expected a number, got {describe(value)}")
        return None
    v = finite_float(value)
    if v is None:
        p.add(path, f"expected a finite number, got {show(value)}")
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
    if abs(v) > MAX_MAGNITUDE:
        p.add(path, f"must be between {-MAX_MAGNITUDE:g} and {MAX_MAGNITUDE:g}, got {v:g}")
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
        p.add(path, f"must be >= {ge}, got {show(value)}")
        return None
    if le is not None and value > le:
        p.add(path, f"must be <= {le}, got {show(value)}")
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
        p.add(path, f"unknown value {describe(value)}, expected one of {', '.join(choices)}")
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
            p.add(join(path, key_text(key)), f"unknown field (allowed: {allowed})")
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
