"""Malformed specs: exit 2, one line per problem naming the file and field, no traceback,
nothing written."""

from __future__ import annotations

import subprocess
import sys

import pytest

from cadtoy.cli import main


def _set(path, value):
    def mutate(spec):
        node = spec
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return mutate


def _delete(path):
    def mutate(spec):
        node = spec
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]
    return mutate


def _append_handle(spec):
    spec["handles"].append({"component": "arm", "connection": "rigid", "point": [40, 55, 40]})


def _cycle(spec):
    spec["components"][0]["parent"] = "flag"


def _bad_row(spec):
    spec["components"][2]["motion"]["frames"][7] = [0, 1, 0, 1, 0, 0]


MUTATIONS = [
    ("version", _set(["cadtoy"], 2), "cadtoy:"),
    ("name-missing", _delete(["name"]), "name: required"),
    ("name-upper", _set(["name"], "Tiny Toy"), "name:"),
    ("frames-few", _set(["frames"], 4), "frames: must be >= 8"),
    ("frames-float", _set(["frames"], 8.5), "frames: expected an integer"),
    ("box-size-neg", _set(["box", "size"], [100, -5, 80]), "box.size[1]"),
    ("box-size-short", _set(["box", "size"], [100, 50]), "box.size"),
    ("box-nan", _set(["box", "min"], [0, float("nan"), 0]), "box.min[1]"),
    ("components-empty", _set(["components"], []), "components:"),
    ("unknown-top", _set(["colour"], "red"), "colour: unknown field"),
    ("dup-name", _set(["components", 1, "name"], "arm"), "components[1].name"),
    ("unknown-parent", _set(["components", 1, "parent"], "ghost"), "components[1].parent"),
    ("parent-cycle", _cycle, "parent cycle"),
    ("joint-type", _set(["components", 0, "joint", "type"], "ball"), "components[0].joint.type"),
    ("hinge-no-axis", _delete(["components", 0, "joint", "axis"]),
     "components[0].joint.axis"),
    ("zero-axis", _set(["components", 0, "joint", "axis"], [0, 0, 0]),
     "components[0].joint.axis"),
    ("limits-no-zero", _set(["components", 0, "joint", "limits"], [5, 40]),
     "components[0].joint.limits"),
    ("two-shapes", _set(["components", 1, "shape", "box"], {"center": [0, 0, 0],
                                                            "size": [1, 1, 1]}),
     "components[1].shape: needs exactly one"),
    ("sphere-radius", _set(["components", 1, "shape", "sphere", "radius"], 0),
     "components[1].shape.sphere.radius"),
    ("mesh-missing", _set(["components", 1, "shape"], {"mesh": "nope.stl"}),
     "components[1].shape.mesh: nope.stl: file not found"),
    ("mesh-type", _set(["components", 1, "shape"], {"mesh": "flag.dxf"}),
     "components[1].shape.mesh"),
    ("row-six", _bad_row, "components[2].motion.frames: row 7 has 6 values, expected 7"),
    ("rows-count", _set(["components", 2, "motion", "frames"], [[0, 0, 0, 1, 0, 0, 0]]),
     "components[2].motion.frames: has 1 rows"),
    ("zero-quat", _set(["components", 2, "motion", "frames", 3], [0, 0, 0, 0, 0, 0, 0]),
     "row 3 has a zero quaternion"),
    ("row0-not-identity", _set(["components", 2, "motion", "frames", 0], [1, 0, 0, 1, 0, 0, 0]),
     "row 0 must be the identity"),
    ("joint-on-free", _set(["components", 2, "motion"], {"joint": [0] * 8}),
     "components[2].motion.joint"),
    ("joint-count", _set(["components", 0, "motion"], {"joint": [0, 1, 2]}),
     "components[0].motion.joint: expected a list of 8"),
    ("keyframe-t", _set(["components", 0, "motion", "keyframes", "points"], [[0, 0], [1.2, 3]]),
     "points[1][0]: t must be < 1"),
    ("keyframe-order", _set(["components", 0, "motion", "keyframes", "points"],
                            [[0, 0], [0.5, 3], [0.4, 1]]), "t must be strictly increasing"),
    ("keyframe-interp", _set(["components", 0, "motion", "keyframes", "interpolation"], "bezier"),
     "keyframes.interpolation"),
    ("out-of-limits", _set(["components", 0, "motion", "keyframes", "points"],
                           [[0, 0], [0.5, 60]]), "outside the joint limits"),
    ("handle-component", _set(["handles", 0, "component"], "ghost"), "handles[0].component"),
    ("handle-connection", _set(["handles", 0, "connection"], "glued"), "handles[0].connection"),
    ("slotted-on-free", _set(["handles", 1, "connection"], "slotted"), "handles[1].connection"),
    ("second-handle", _append_handle, "handles[2].component"),
    ("region-order", _set(["handles", 1, "region"], {"min": [90, 50, 30], "max": [80, 60, 50]}),
     "handles[1].region"),
    ("region-outside", _set(["handles", 1, "region"], {"min": [0, 0, 0], "max": [1, 1, 1]}),
     "handles[1].region: does not contain"),
    ("options-parts", _set(["options"], {"parts": ["ellipse_cam", "spring"]}),
     "options.parts[1]"),
    ("options-seed", _set(["options"], {"seed": -1}), "options.seed"),
    ("decompose-root", _set(["options"], {"decompose": ["arm"]}), "options.decompose[0]"),
    ("printer-clearance", _set(["printer"], {"clearance": "0.3mm"}), "printer.clearance"),
    ("printer-bed", _set(["printer"], {"bed": [220, 0, 250]}), "printer.bed[1]"),
]


@pytest.mark.parametrize("mutate,field", [m[1:] for m in MUTATIONS], ids=[m[0] for m in MUTATIONS])
def test_bad_spec_exits_2_naming_the_field(mutate, field, base_spec, write_spec, tmp_path,
                                           capsys):
    mutate(base_spec)
    spec = write_spec(base_spec)
    out = tmp_path / "out"
    assert main(["synth", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert field in err, err
    assert all(line.startswith(str(spec) + ": ") for line in err.splitlines()), err
    assert "Traceback" not in err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["toy.yaml"]


def test_every_problem_is_reported_not_just_the_first(base_spec, write_spec, capsys):
    base_spec["frames"] = 3
    base_spec["box"]["size"] = [1, 2]
    base_spec["handles"][0]["connection"] = "glued"
    assert main(["check", str(write_spec(base_spec))]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 3 and any("frames" in x for x in lines)
    assert any("box.size" in x for x in lines) and any("handles[0].connection" in x
                                                          for x in lines)


@pytest.mark.parametrize("text,message", [
    (b"cadtoy: 1\nname: [unclosed\n", "not valid YAML"),
    (b"\xff\xfe\x00bad", "not UTF-8"),
    (b"- just\n- a list\n", "expected a mapping at the top level"),
    (b"", "expected a mapping at the top level"),
])
def test_unreadable_files(text, message, write_spec, capsys):
    assert main(["check", str(write_spec(text))]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_missing_spec_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.yaml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_degenerate_and_corrupt_meshes(base_spec, write_spec, tmp_path, capsys):
    (tmp_path / "flat.stl").write_text("solid x\nendsolid x\n")
    (tmp_path / "junk.ply").write_bytes(b"ply\nformat nonsense\n\x00\x01")
    base_spec["components"][1]["shape"] = {"mesh": "flat.stl"}
    base_spec["components"][2]["shape"] = {"mesh": "junk.ply"}
    assert main(["check", str(write_spec(base_spec))]) == 2
    err = capsys.readouterr().err
    assert "components[1].shape.mesh: flat.stl" in err
    assert "components[2].shape.mesh: junk.ply" in err


def test_real_process_exit_status_and_no_traceback(base_spec, write_spec, tmp_path):
    base_spec["components"][2]["motion"]["frames"][7] = [0, 1, 0, 1, 0, 0]
    spec = write_spec(base_spec)
    run = subprocess.run([sys.executable, "-m", "cadtoy.cli", "synth", str(spec), "--out",
                          str(tmp_path / "o")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert run.stderr.strip() == (f"{spec}: components[2].motion.frames: row 7 has 6 values, "
                                  "expected 7 (tx,ty,tz,qw,qx,qy,qz)")
    assert not (tmp_path / "o").exists()
