"""Shared pieces of the robustness tests: a valid spec that uses every input form (inline and
CSV frames, a mesh file, every primitive, every joint type), a way to run the command line in
process with a hard time limit, and the contract check of TOYSPEC "Bad input"."""

from __future__ import annotations

import copy
import signal
import struct
import warnings
from contextlib import contextmanager
from pathlib import Path

import yaml
from hypothesis import event

from cadtoy.cli import main
from tests.conftest import BASE_SPEC

HARD_LIMIT = 20.0  # s: an in-process run taking longer than this is a hang
MAX_LINE = 600  # characters in one stderr line
MAX_LINES = 101  # problem lines on stderr (the loader reports at most 100 and a summary)


def box_stl(center, size) -> bytes:
    """A binary STL of an axis-aligned box."""
    import trimesh

    m = trimesh.creation.box(extents=size)
    m.apply_translation(center)
    return m.export(file_type="stl")


def binary_stl(triangles, count: int | None = None) -> bytes:
    """A binary STL of ``triangles`` (each 3 points); ``count`` overrides the header count."""
    body = b"".join(struct.pack("<12fH", 0, 0, 0, *[c for v in tri for c in v], 0)
                    for tri in triangles)
    return b"\0" * 80 + struct.pack("<I", len(triangles) if count is None else count) + body


LID_CSV = ("tx,ty,tz,qw,qx,qy,qz\n"
           + "".join(f"0,{0.5 * i:g},0,1,0,0,0\n" for i in range(8))).encode()
LID_STL = None  # built lazily (imports trimesh)


def rich_spec() -> dict:
    """BASE_SPEC plus a slider component whose shape is an STL file and whose motion is a CSV
    file, so that every file-reading path of the loader is reachable by a mutation."""
    spec = copy.deepcopy(BASE_SPEC)
    spec["components"].append({
        "name": "lid", "parent": "base",
        "joint": {"type": "slider", "origin": [20, 52, 20], "axis": [0, 1, 0],
                  "limits": [0, 10]},
        "shape": {"mesh": "lid.stl"},
        "motion": {"frames": "lid.csv"},
    })
    spec["options"] = {"seed": 3, "iterations": 10, "parts": ["ellipse_cam", "gear"],
                       "decompose": ["flag"]}
    spec["printer"] = {"clearance": 0.3, "bed": [220, 220, 250]}
    return spec


def rich_files() -> dict[str, bytes]:
    global LID_STL
    if LID_STL is None:
        LID_STL = box_stl([20, 52, 20], [10, 4, 10])
    return {"lid.stl": LID_STL, "lid.csv": LID_CSV}


def dump(spec: object) -> bytes:
    return yaml.safe_dump(spec, sort_keys=False, allow_unicode=True).encode("utf-8")


class Hang(BaseException):
    """Raised by the alarm: not an Exception, so that the CLI's last line of defence cannot
    turn it into an 'internal error'."""


@contextmanager
def time_limit(seconds: float = HARD_LIMIT, spec: Path | None = None):
    """Raise Hang after ``seconds``. Hypothesis does not shrink a BaseException, so the message
    carries the spec file's text: the reproducer."""
    def on_alarm(signum, frame):
        text = spec.read_bytes()[:2000] if spec is not None and spec.is_file() else b""
        raise Hang(f"no answer after {seconds} s for {spec}:\n{text!r}")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def run_cli(capsys, argv: list[str]) -> tuple[int, str, str]:
    """``cadtoy ARGV`` in process: (exit status, stdout, stderr). Python warnings (numpy
    overflow and the like) would reach a user's terminal, so they count as stderr lines."""
    capsys.readouterr()
    spec = Path(argv[1]) if len(argv) > 1 else None
    with warnings.catch_warnings(record=True) as caught, time_limit(spec=spec):
        warnings.simplefilter("always")
        rc = main(argv)
    out, err = capsys.readouterr()
    stray = [f"{w.filename}:{w.lineno}: {w.category.__name__}: {w.message}" for w in caught
             if not issubclass(w.category, (DeprecationWarning, PendingDeprecationWarning))]
    return rc, out, err + "".join(line + "\n" for line in stray)


def assert_contract(rc: int, err: str, spec: Path, *, valid_ok: bool = True) -> None:
    """TOYSPEC "Bad input": exit 2 with every stderr line ``<spec>: [<field path>: ]<message>``,
    or exit 0 for a valid spec (stderr then holds only ``warning: <spec>: ...`` lines)."""
    assert "Traceback" not in err, err
    assert "internal error" not in err, err
    lines = err.splitlines()
    assert err == "" or err.endswith("\n"), repr(err[-200:])
    prefix = f"{spec}: "
    if rc == 0:
        assert valid_ok, "a bad spec was accepted"
        for line in lines:
            assert line.startswith("warning: " + prefix), line[:MAX_LINE]
        return
    assert rc == 2, f"exit {rc}: {err[:2000]}"
    assert lines, "exit 2 without a message"
    assert len(lines) <= MAX_LINES, f"{len(lines)} lines"
    for line in lines:
        assert line.startswith(prefix) and line[len(prefix):].strip(), line[:MAX_LINE]
        assert len(line) <= MAX_LINE + len(prefix), line[:MAX_LINE] + "..."
        assert line.isprintable(), repr(line[:MAX_LINE])


def write_case(folder: Path, spec: object | bytes, files: dict[str, bytes] | None = None
               ) -> Path:
    for name, data in (files or {}).items():
        (folder / name).write_bytes(data)
    path = folder / "toy.yaml"
    path.write_bytes(spec if isinstance(spec, bytes) else dump(spec))
    return path


def check_and_synth(capsys, folder: Path, spec: Path, *, valid_ok: bool = True) -> int:
    """``cadtoy check``; for a refused spec also ``cadtoy synth --out``, which must refuse it the
    same way and create nothing. Returns the check's exit status."""
    before = sorted(p.name for p in folder.iterdir())
    rc, out, err = run_cli(capsys, ["check", str(spec)])
    assert_contract(rc, err, spec, valid_ok=valid_ok)
    event(f"exit {rc}")
    if rc == 2:  # which kind of problem (shown by pytest --hypothesis-show-statistics)
        first = err.splitlines()[0][len(f"{spec}: "):]
        event("problem: " + " ".join(w for w in first.split()[1:4] if w.isalpha()))
    if rc == 0:
        assert out.startswith(f"{spec}: ok: "), out
        return rc
    assert out == "", out
    out_dir = folder / "out"
    rc2, out2, err2 = run_cli(capsys, ["synth", str(spec), "--out", str(out_dir)])
    assert (rc2, err2) == (rc, err)
    assert not out_dir.exists()
    assert sorted(p.name for p in folder.iterdir()) == before
    return rc
