"""Interrupted and failing runs leave the output folder as it was, with nothing half-written."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from cadtoy.synthesis.outputs import atomic_folder
from tests.conftest import EXAMPLES

FLAG = EXAMPLES / "waving-flag" / "toy.yaml"


def _leftovers(parent):
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_during_synthesis_keeps_the_old_folder(sig, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.json").write_text("old")
    proc = subprocess.Popen([sys.executable, "-m", "cadtoy.cli", "synth", str(FLAG), "--out",
                             str(out), "--no-cad", "--iterations", "1000000"],
                            stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert "Traceback" not in err
    assert (out / "report.json").read_text() == "old"
    assert sorted(p.name for p in out.iterdir()) == ["report.json"]
    assert _leftovers(tmp_path) == []


def test_failure_while_writing_keeps_the_old_folder(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    with pytest.raises(RuntimeError), atomic_folder(out) as tmp:
        (tmp / "report.json").write_text("new")
        raise RuntimeError("the CAD kernel failed")
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert _leftovers(tmp_path) == []


def test_success_replaces_the_old_folder(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "stale.txt").write_text("old")
    with atomic_folder(out) as tmp:
        (tmp / "report.json").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == ["report.json"]
    assert _leftovers(tmp_path) == []


def test_out_naming_a_file_is_bad_input(tmp_path):
    target = tmp_path / "afile"
    target.write_text("x")
    run = subprocess.run([sys.executable, "-m", "cadtoy.cli", "synth", str(FLAG), "--out",
                          str(target), "--no-cad"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and "--out" in run.stderr and "Traceback" not in run.stderr
    assert target.read_text() == "x"
