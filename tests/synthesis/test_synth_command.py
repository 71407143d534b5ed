"""``cadtoy synth`` as a user runs it: outputs, reproducibility, and no CAD import."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from tests.conftest import EXAMPLES

FLAG = EXAMPLES / "waving-flag" / "toy.yaml"


def _synth(out, *extra: str) -> subprocess.CompletedProcess:
    code = ("import sys; from cadtoy.cli import main; rc = main(sys.argv[1:]); "
            "sys.stderr.write('CAD:' + repr([m for m in ('build123d', 'cadquery', 'OCP') "
            "if m in sys.modules])); sys.exit(rc)")
    return subprocess.run([sys.executable, "-c", code, "synth", str(FLAG), "--out", str(out),
                           "--no-cad", "--iterations", "60", *extra],
                          capture_output=True, text=True, timeout=300)


def test_outputs_reproducible_and_no_cad_import(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    run = _synth(a)
    assert run.returncode == 0, run.stderr
    assert run.stderr.endswith("CAD:[]")
    assert _synth(b).returncode == 0
    names = sorted(p.relative_to(a).as_posix() for p in a.rglob("*") if p.is_file())
    assert names == ["mechanism.json", "motion/arm.csv", "motion/flag.csv", "motion/pad.csv",
                     "report.json", "trajectories.png"]
    assert (a / "mechanism.json").read_bytes() == (b / "mechanism.json").read_bytes()
    for name in ("arm", "flag", "pad"):
        assert (a / "motion" / f"{name}.csv").read_bytes() == \
            (b / "motion" / f"{name}.csv").read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b"]  # no temporary folder left


def test_report_follows_the_contract(tmp_path):
    out = tmp_path / "o"
    assert _synth(out, "--seed", "3").returncode == 0
    report = json.loads((out / "report.json").read_text())
    for key in ("cadtoy", "spec", "seed", "iterations", "seconds", "cost", "collisions",
                "components", "parts", "axes", "warnings"):
        assert key in report
    assert report["seed"] == 3 and report["iterations"] == 60 and report["collisions"] == 0
    assert set(report["cost"]) == {"total", "motion", "layout", "topology"}
    assert set(report["components"]) == {"arm", "flag", "pad"}
    assert {p["drives"] for p in report["parts"]} == {"arm", "pad"}
    assert report["axes"][0]["main"] is True
    text = (out / "motion" / "arm.csv").read_text().splitlines()
    assert text[0] == "tx,ty,tz,qw,qx,qy,qz"
    rows = np.loadtxt(text[1:], delimiter=",")
    assert rows.shape == (40, 7)
    np.testing.assert_allclose(rows[0], [0, 0, 0, 1, 0, 0, 0], atol=1e-6)


def test_seed_changes_the_design(tmp_path):
    assert _synth(tmp_path / "a", "--seed", "1").returncode == 0
    assert _synth(tmp_path / "b", "--seed", "2").returncode == 0
    assert (tmp_path / "a" / "mechanism.json").read_bytes() != \
        (tmp_path / "b" / "mechanism.json").read_bytes()


def test_out_of_reach_handle_ends_with_exit_3_and_a_report(tmp_path):
    import shutil

    import yaml

    spec = yaml.safe_load(FLAG.read_text())
    spec["components"][2]["shape"] = {"cylinder": {"center": [160, 1075, 60], "axis": [0, 1, 0],
                                                   "radius": 10, "height": 6}}
    spec["handles"][1] = {"component": "pad", "connection": "rigid", "point": [160, 1072, 60]}
    shutil.copy(FLAG.parent / "pad.csv", tmp_path / "pad.csv")
    (tmp_path / "toy.yaml").write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "cadtoy.cli", "synth", str(tmp_path / "toy.yaml"),
                          "--out", str(out), "--no-cad", "--iterations", "30"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 3, run.stderr
    assert "Traceback" not in run.stderr and "pad" in run.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["feasible"] is False and any("pad" in w for w in report["warnings"])


def test_a_failed_cad_check_is_a_warning(tmp_path, monkeypatch, capsys):
    import cadtoy.cad
    from cadtoy.spec import load_toy
    from cadtoy.synthesis.run import run_synth

    def build_outputs(toy, design, sim, folder):  # a CAD run whose walls check failed
        return {"checks": {"failures": ["walls"]}}

    monkeypatch.setattr(cadtoy.cad, "build_outputs", build_outputs)
    rc = run_synth(load_toy(FLAG), tmp_path / "out", None, 60, False, 1)
    err = capsys.readouterr().err
    assert rc == 0  # the design is feasible: the failed check is reported, not an error
    assert "warning: CAD check walls failed (see report.json cad.checks.walls)" in err
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["cad"]["checks"]["failures"] == ["walls"]
