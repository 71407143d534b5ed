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


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_during_synthesis_keeps_the_old_folder(sig, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.json").write_text("old")
    # a run started from a shell's background job has SIGINT ignored: a user's run does not
    proc = subprocess.Popen([sys.executable, "-m", "cadtoy.cli", "synth", str(FLAG), "--out",
                             str(out), "--no-cad", "--iterations", "1000000"],
                            stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint)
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


SWALLOWING = '''import os, signal, time
try:  # as trimesh's optional imports do
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.2)
except BaseException:
    pass
'''


@pytest.mark.parametrize("held", [True, False])
def test_an_interrupt_during_an_import_that_swallows_it_is_kept(tmp_path, monkeypatch, held):
    from cadtoy.cli import _import_holding_interrupts

    (tmp_path / f"swallowing_{held}.py").write_text(SWALLOWING)
    monkeypatch.syspath_prepend(str(tmp_path))
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a user's run
    try:
        if held:
            with pytest.raises(KeyboardInterrupt):
                _import_holding_interrupts(f"swallowing_{held}")
        else:  # what happened before: the import swallows the interrupt and the run goes on
            __import__(f"swallowing_{held}")
    finally:
        signal.signal(signal.SIGINT, previous)
