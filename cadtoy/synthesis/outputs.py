"""The output folder of ``cadtoy synth``: written into a temporary folder beside DIR and moved
into place only when the whole run succeeded, so DIR is never half-written (TOYSPEC "Outputs")."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from cadtoy.errors import SpecError


def check_out_dir(out: Path) -> None:
    """Refuse an output path that cannot become a folder, before any work is done."""
    if out.exists() and not out.is_dir():
        raise SpecError([f"--out: {out} is a file, not a folder"])
    parent = out.resolve().parent
    probe = parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise SpecError([f"--out: cannot create {out}: {probe} is not a writable folder"])


@contextlib.contextmanager
def atomic_folder(out: Path) -> Iterator[Path]:
    """Yield a temporary folder beside ``out``; on success it replaces ``out``, on any failure or
    interruption (SIGINT, SIGTERM) it is removed and ``out`` is left as it was."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    previous = signal.getsignal(signal.SIGTERM)

    def on_term(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_term)
    try:
        yield tmp
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old / out.name)
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    finally:
        signal.signal(signal.SIGTERM, previous)
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def write_json(path: Path, data: dict) -> None:
    path.write_text(json.dumps(data, indent=2, sort_keys=False, default=_plain) + "\n")


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def write_motion_csv(path: Path, rows: np.ndarray) -> None:
    """(N, 7) rows tx,ty,tz,qw,qx,qy,qz with a header line (the spec's frames form)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["tx,ty,tz,qw,qx,qy,qz"] + [",".join(f"{v:.6f}" for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
