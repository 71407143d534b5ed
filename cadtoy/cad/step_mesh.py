"""Reading a STEP feature shape into a triangle mesh (the spec loader's one use of the CAD
kernel; imported only when a spec names a STEP file)."""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from build123d import import_step


def read_step(file: Path) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) vertices and (F, 3) triangles of the shape in ``file``; ValueError (with what
    OCCT said) when the file holds no shape."""
    with _fd1_captured() as said:
        shape = import_step(str(file))
    if shape is None or shape.is_null or not shape.faces():
        why = said()
        raise ValueError(f"no shape in the file{' (' + why + ')' if why else ''}")
    verts, tris = shape.tessellate(0.05)
    return np.array([[v.X, v.Y, v.Z] for v in verts], float), np.asarray(tris, int)


@contextlib.contextmanager
def _fd1_captured() -> Iterator:
    """OCCT's STEP reader prints its parse errors, in colour, on file descriptor 1 (standard
    output): catch them, so that the problem line can say what OCCT said instead."""
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile() as out:
        os.dup2(out.fileno(), 1)
        text: list[str] = []
        try:
            yield lambda: " ".join(text)
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            out.seek(0)
            said = re.sub(r"\x1b\[[0-9;]*m|\*{4}|ERR StepFile : ", "",
                          out.read(2000).decode("utf-8", "replace"))
            text.append(" ".join(said.split()))
