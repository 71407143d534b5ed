"""The Makefile's per-toy targets: one per bundled example folder with a toy.yaml, and
``make examples`` runs exactly those (a helper script beside them is not a toy)."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_examples_synthesizes_every_bundled_toy_and_nothing_else():
    run = subprocess.run(["make", "-n", "examples"], cwd=ROOT, capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0, run.stderr
    synths = [line.split() for line in run.stdout.splitlines() if " synth " in line]
    toys = sorted(p.parent.name for p in (ROOT / "examples").glob("*/toy.yaml"))
    assert sorted(cmd[2].split("/")[1] for cmd in synths) == toys
    for cmd in synths:
        toy = cmd[2].split("/")[1]
        assert cmd[2:] == [f"examples/{toy}/toy.yaml", "--out", f"out/{toy}"]
