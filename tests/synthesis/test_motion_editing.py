"""Motion editing (paper Figure 10): ``--from`` keeps the parts that still fit."""

from __future__ import annotations

import json
import shutil

import numpy as np

from cadtoy.cli import main
from tests.conftest import EXAMPLES


def test_from_keeps_the_parts_that_still_fit(tmp_path, capsys):
    src = tmp_path / "toy"
    shutil.copytree(EXAMPLES / "waving-flag", src)
    first = tmp_path / "first"
    assert main(["synth", str(src / "toy.yaml"), "--out", str(first), "--no-cad",
                 "--iterations", "40"]) == 0
    # the designer makes the pad rise twice as high; the arm's motion is unchanged
    rows = np.loadtxt(src / "pad.csv", delimiter=",", skiprows=1)
    rows[:, 1] *= 2.0
    np.savetxt(src / "pad.csv", rows, delimiter=",", header="tx,ty,tz,qw,qx,qy,qz",
               comments="", fmt="%.6f")
    second = tmp_path / "second"
    assert main(["synth", str(src / "toy.yaml"), "--out", str(second), "--no-cad",
                 "--iterations", "0", "--from", str(first / "mechanism.json")]) == 0
    report = json.loads((second / "report.json").read_text())
    assert any("kept the previous parts driving arm" in w for w in report["warnings"])
    old = {p["drives"]: p for p in json.loads((first / "mechanism.json").read_text())["parts"]}
    new = {p["drives"]: p for p in json.loads((second / "mechanism.json").read_text())["parts"]}
    assert new["arm"]["params"] == old["arm"]["params"]
    assert new["pad"]["params"] != old["pad"]["params"]
    assert report["components"]["pad"]["rms_error_mm"] < 0.5


def test_from_a_missing_file_is_bad_input(tmp_path, capsys):
    assert main(["synth", str(EXAMPLES / "waving-flag" / "toy.yaml"), "--out",
                 str(tmp_path / "o"), "--from", str(tmp_path / "none.json")]) == 2
    assert "--from" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
