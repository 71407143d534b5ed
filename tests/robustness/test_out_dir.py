"""``cadtoy synth --out DIR`` with a DIR that cannot become the output folder: one clear line,
exit 2, before any work, nothing created. The spec is valid, so these also show the check runs
before the synthesis (which, should the check regress, is kept short by --iterations 0)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from cadtoy.cli import _check_out
from tests.robustness.helpers import rich_files, rich_spec, run_cli, write_case

FAST = ["--iterations", "0", "--no-cad"]


@pytest.fixture
def spec(tmp_path):
    return write_case(tmp_path, rich_spec(), rich_files())


def _synth(capsys, spec, out) -> str:
    rc, stdout, err = run_cli(capsys, ["synth", str(spec), "--out", str(out), *FAST])
    assert rc == 2, err
    assert err.count("\n") == 1 and err.startswith("--out: "), err
    assert "Traceback" not in err and "internal error" not in err
    return err


def test_out_is_an_existing_file(spec, tmp_path, capsys):
    target = tmp_path / "result"
    target.write_text("keep me")
    assert "is a file, not a folder" in _synth(capsys, spec, target)
    assert target.read_text() == "keep me"


def test_out_below_a_file(spec, tmp_path, capsys):
    (tmp_path / "plain").write_text("x")
    assert "not a writable folder" in _synth(capsys, spec, tmp_path / "plain" / "sub" / "out")


def test_out_under_proc(spec, tmp_path, capsys):
    """/proc looks writable to root (os.access), but nothing can be created in it."""
    err = _synth(capsys, spec, "/proc/cadtoy-out")
    assert "/proc is not a writable folder" in err
    assert not os.path.exists("/proc/cadtoy-out")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_under_a_read_only_folder(spec, tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert "not a writable folder" in _synth(capsys, spec, locked / "out")
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o755)


def test_out_name_too_long(spec, tmp_path, capsys):
    assert "File name too long" in _synth(capsys, spec, tmp_path / ("x" * 300))


def test_a_bad_spec_is_reported_before_the_out_folder(tmp_path, capsys):
    bad = rich_spec()
    bad["frames"] = 3
    spec = write_case(tmp_path, bad, rich_files())
    rc, _, err = run_cli(capsys, ["synth", str(spec), "--out", "/proc/x"])
    assert rc == 2 and err == f"{spec}: frames: must be >= 8, got 3\n"


def test_a_good_out_passes_and_leaves_nothing_behind(tmp_path):
    before = sorted(tmp_path.iterdir())
    _check_out(tmp_path / "new" / "deeper" / "out")
    _check_out(tmp_path)
    assert sorted(tmp_path.iterdir()) == before


def test_real_process_out_under_proc(spec, tmp_path):
    run = subprocess.run([sys.executable, "-m", "cadtoy.cli", "synth", str(spec), "--out",
                          "/proc/cadtoy-out", *FAST], capture_output=True, text=True,
                         timeout=60, cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    assert run.stderr.startswith("--out: ") and run.stderr.count("\n") == 1, run.stderr
