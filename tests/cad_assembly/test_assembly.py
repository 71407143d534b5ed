"""The CAD assembly layer (cadtoy.cad): every part type builds, exports and passes the checks;
the STEP keeps every part's label and colour; ``cadtoy build`` rebuilds a synthesized folder;
bad mechanism files are refused before any CAD work."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from cadtoy.cli import main
from tests.cad_assembly.designs import design
from tests.conftest import EXAMPLES, ROOT

FLAG = EXAMPLES / "waving-flag" / "toy.yaml"
_BUILT: dict = {}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """build(kind) -> (cad dict, folder, design), each kind built once per module."""

    def build(kind: str):
        if kind not in _BUILT:
            from cadtoy.cad import build_outputs

            folder = tmp_path_factory.mktemp(kind)
            toy, d, evaluation = design(kind, folder)
            assert evaluation.feasible, evaluation.problems
            out = folder / "out"
            _BUILT[kind] = (build_outputs(toy, d, evaluation.sim, out), out, d)
        return _BUILT[kind]

    return build


# --- fast ------------------------------------------------------------------------------------

def test_cad_package_imports_no_kernel():
    code = ("import sys, cadtoy.cad, cadtoy.cad.rebuild, cadtoy.cad.model; "
            "print([m for m in ('build123d', 'OCP', 'cadquery') if m in sys.modules])")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"


def test_pose_matrices():
    from cadtoy.cad.model import AXLE, conjugate, frame, rotations, transform

    R = rotations([1.0, 0, 0], [0.0, np.pi / 2], (0.0, 10.0, 0.0))
    np.testing.assert_allclose(transform(R, [0.0, 20.0, 0.0])[1], [0, 10, 10], atol=1e-12)
    F = frame([1.0, 1.0, 0], [0, 0, 2.0], (1, 2, 3))
    np.testing.assert_allclose(F[:3, :3].T @ F[:3, :3], np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(F[:3, :3]), 1.0)
    assert np.isclose(np.linalg.det(AXLE), 1.0)
    np.testing.assert_allclose(AXLE @ [0, 0, 1.0], [1, 0, 0])  # template Z -> local x
    T = conjugate(rotations([0, 0, 1.0], [np.pi]), (5.0, 0, 0))
    np.testing.assert_allclose(transform(T, [6.0, 0, 0])[0], [4, 0, 0], atol=1e-12)


def test_mechanism_file_names_its_spec(tmp_path):
    from cadtoy.cad.rebuild import spec_candidates
    from cadtoy.synthesis import mechanism_file
    from cadtoy.synthesis.design import Design

    data = mechanism_file.to_json(Design((), ()), "waving-flag", 0, (), spec_path=FLAG)
    assert data["spec_path"] == str(FLAG.resolve())
    assert mechanism_file.to_json(Design((), ()), "x", 0, ()).get("spec_path") is None
    (tmp_path / "m").mkdir()
    found = spec_candidates(tmp_path / "m" / "mechanism.json",
                            {"spec": "waving-flag", "spec_path": "../toy.yaml"})
    assert found[0] == tmp_path / "m" / ".." / "toy.yaml"
    assert any(p.is_file() for p in spec_candidates(tmp_path / "mechanism.json",
                                                    {"spec": "waving-flag"}))


@pytest.mark.parametrize("content, field", [
    (None, "no such mechanism file"),
    ("{not json", "cannot read a mechanism"),
    ({"spec": "waving-flag", "axes": [], "parts": []}, "parts"),
    ({"spec": "waving-flag", "axes": [{"name": "a", "y": 1, "z": 1, "x_lo": 0, "x_hi": 1,
                                       "turns_per_cycle": "1", "main": True, "parent": None}],
      "parts": [{"name": "p", "type": "wheel", "axis": "a", "s": 0, "drives": None,
                 "to_axis": None, "params": {}}]}, "parts[0].type"),
    ({"spec": "no-such-toy", "axes": [{"name": "a", "y": 1, "z": 1, "x_lo": 0, "x_hi": 1,
                                       "turns_per_cycle": "1", "main": True, "parent": None}],
      "parts": [{"name": "p", "type": "gear", "axis": "a", "s": 0, "drives": None,
                 "to_axis": None, "params": {}}]}, "spec_path"),
])
def test_build_refuses_a_bad_mechanism_file(tmp_path, capsys, content, field):
    path = tmp_path / "mechanism.json"
    if content is not None:
        path.write_text(content if isinstance(content, str) else json.dumps(content))
    assert main(["build", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == (["mechanism.json"] if content
                                                          is not None else [])


# --- slow: real CAD ----------------------------------------------------------------------------

EXPECT = {  # kind -> (part types, probe kinds that must be present)
    "cams": ({"ellipse_cam", "snail_cam", "double_cam"}, {"cam_contact", "handle"}),
    "linkages": ({"crank_slider", "quick_return"}, {"pin_in_slot", "pin_in_hole", "handle"}),
    "rockers": ({"ellipse_cam", "snail_cam"}, {"cam_contact", "handle"}),
    "belt": ({"belt_pulley", "ellipse_cam"}, {"belt", "cam_contact"}),
    "gear": ({"gear"}, {"gear_mesh", "handle"}),
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(EXPECT))
def test_every_part_type_builds_exports_and_passes_the_checks(built, kind):
    cad, out, d = built(kind)
    checks = cad["checks"]
    assert cad["ok"], (checks["failures"], {k: checks[k] for k in checks["failures"]
                                            if k in checks}, cad["notes"])
    for key in ("valid", "watertight", "walls", "interference", "gear_overlap", "kinematics"):
        assert checks[key]["ok"], key
    types, kinds = EXPECT[kind]
    assert {p.type for p in d.parts} == types
    assert kinds <= {p["kind"] for p in checks["kinematics"]["probes"].values()}
    for name in ("assembly.step", "toy.3mf", "preview.gif"):
        assert (out / name).stat().st_size > 0
    stls = sorted((out / "stl").glob("*.stl"))
    assert len(stls) == cad["printable"] == checks["watertight"]["stls"]
    owners = {f.stem.rsplit("-", 1)[0] for f in stls}
    assert all(any(o.startswith(p.name) for o in owners) for p in d.parts)
    from PIL import Image

    with Image.open(out / "preview.gif") as gif:
        assert 12 <= gif.n_frames <= 24


@pytest.mark.slow
def test_step_keeps_every_part_with_its_label_and_colour(built):
    from build123d import import_step

    from cadtoy.cad.model import COLOURS

    cad, out, _ = built("linkages")
    step = import_step(out / "assembly.step")
    solids = {c.label: c for c in step.children}
    assert len(solids) == cad["solids"]
    expected = {f.stem for f in (out / "stl").glob("*.stl")}
    assert expected <= set(solids)
    for label, kind in (("crank_slider-1-rod", "rod"), ("quick_return-2-lever", "lever"),
                        ("box-left", "panel"), ("top-plate-1", "top")):
        rgba = tuple(solids[label].color)
        assert np.allclose(rgba[:3], COLOURS[kind], atol=2e-3), (label, rgba)
        assert solids[label].volume > 0


@pytest.mark.slow
def test_cadtoy_build_rebuilds_a_synthesized_folder(tmp_path):
    out = tmp_path / "flag"
    cadtoy = [sys.executable, "-m", "cadtoy.cli"]
    run = subprocess.run([*cadtoy, "synth", str(FLAG), "--out", str(out), "--no-cad",
                          "--iterations", "40"], capture_output=True, text=True, cwd=ROOT,
                         timeout=300)
    assert run.returncode == 0, run.stderr
    before = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    run = subprocess.run([*cadtoy, "build", str(out / "mechanism.json")], capture_output=True,
                         text=True, cwd=tmp_path, timeout=300)
    assert run.returncode == 0, run.stderr
    after = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert set(before) <= set(after)  # the synth outputs are kept
    for name in ("assembly.step", "toy.3mf", "preview.gif"):
        assert name in after
    assert any(n.startswith("stl/") for n in after)
    report = json.loads((out / "report.json").read_text())
    assert report["spec"] == "waving-flag"
    assert report["cad"]["files"] and report["cad"]["checks"]["failed"] == len(
        report["cad"]["checks"]["failures"])
    assert report["seconds"]["cad"] == report["cad"]["seconds"]["total"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flag"]  # no temporary folder left
