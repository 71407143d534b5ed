"""The loader's guards, one example each: YAML bombs and deep nesting, size caps on the spec,
mesh and CSV files, non-regular files, degenerate and flat meshes, absurd numbers, and the
number and length of problem lines. Plus a handful of real processes under a memory limit."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

import numpy as np
import pytest

from cadtoy.spec import load, load_toy, motion, shapes
from tests.robustness.helpers import (
    MAX_LINE,
    assert_contract,
    binary_stl,
    dump,
    rich_files,
    rich_spec,
    run_cli,
    write_case,
)
from tests.robustness.strategies import BOX_F, BOX_V, MESHES, _bomb, _obj


def _check(capsys, spec):
    rc, out, err = run_cli(capsys, ["check", str(spec)])
    assert_contract(rc, err, spec)
    return rc, err


def _refused(capsys, spec, *fragments):
    rc, err = _check(capsys, spec)
    assert rc == 2
    for fragment in fragments:
        assert fragment in err, err
    return err


def _case(folder, spec):
    return write_case(folder, spec, rich_files())


def _with_lid(tmp_path, mesh: bytes | None = None, suffix="stl", csv: bytes | None = None,
              **lid):
    spec, files = rich_spec(), rich_files()
    comp = spec["components"][3]
    if mesh is not None:
        files[f"m.{suffix}"] = mesh
        comp["shape"] = {"mesh": f"m.{suffix}"}
    if csv is not None:
        files["m.csv"] = csv
        comp["motion"] = {"frames": "m.csv"}
    comp.update(lid)
    return write_case(tmp_path, spec, files)


# ---------------------------------------------------------------- YAML


@pytest.mark.parametrize("where", ["top", "value"])
def test_billion_laughs_is_refused_at_once(where, tmp_path, capsys):
    spec = write_case(tmp_path, _bomb(10, 9, where))  # 10**10 strings
    assert _refused(capsys, spec, "too large: YAML aliases expand to more than").count("\n") == 1


@pytest.mark.parametrize("text", [b"&a [*a]", b"a: &a {x: [1, *a]}\n"])
def test_recursive_aliases_are_refused(text, tmp_path, capsys):
    _refused(capsys, _case(tmp_path, text), "recursive data")


@pytest.mark.parametrize("text", [b"[" * 100_000, b"{a: " * 5000 + b"1" + b"}" * 5000,
                                  b"x: " + b"[" * 65 + b"]" * 65])
def test_deep_nesting_is_refused(text, tmp_path, capsys):
    _refused(capsys, _case(tmp_path, text), "nested too deeply (more than 64 levels) at line")


def test_moderate_nesting_is_a_plain_field_problem(tmp_path, capsys):
    spec = rich_spec()
    spec["frames"] = [[[[[[[[8]]]]]]]]
    _refused(capsys, _case(tmp_path, spec),
             "frames: expected an integer, got [[[[[[[[8]]]]]]]]")


def test_spec_over_the_size_cap(tmp_path, capsys):
    text = dump(rich_spec()) + b"#" * load.MAX_SPEC_BYTES
    _refused(capsys, _case(tmp_path, text), "too large: over 2 MB")


def test_too_many_yaml_values(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(load, "MAX_YAML_VALUES", 500)
    spec = rich_spec()
    spec["extra"] = list(range(600))
    _refused(capsys, _case(tmp_path, spec), "too large: more than 500 YAML values")


@pytest.mark.parametrize("value,message", [
    (b"1" * 5000, "cannot read '11111"),
    (b"2020-13-45", "cannot read '2020-13-45' as timestamp (month must be in 1..12)"),
    (b"!!float abc", "cannot read 'abc' as float"),
    (b"!!bool maybe", "cannot read 'maybe' as bool"),
    (b"!!python/object:os.system x", "could not determine a constructor"),
])
def test_values_python_cannot_hold_are_yaml_errors(value, message, tmp_path, capsys):
    text = dump(rich_spec()).replace(b"seed: 3", b"seed: " + value)
    err = _refused(capsys, _case(tmp_path, text), message)
    assert "at line" in err and err.count("\n") == 1


def test_reader_errors_name_the_character_and_line(tmp_path, capsys):
    text = dump(rich_spec()).replace(b"seed: 3", b"seed: \x01")
    _refused(capsys, _case(tmp_path, text), "special characters are not allowed ('\\x01') "
             "at line")


def test_huge_integers_from_hex_are_not_a_crash(tmp_path, capsys):
    text = dump(rich_spec()).replace(b"frames: 8", b"frames: 0x" + b"f" * 5000)
    _refused(capsys, _case(tmp_path, text), "frames: must be <= 2000, got an integer of ")
    text = dump(rich_spec()).replace(b"radius: 5", b"radius: " + b"9" * 400)
    _refused(capsys, _case(tmp_path, text), "expected a finite number, got an integer of "
             "400 digits")


def test_spec_path_problems(tmp_path, capsys):
    (tmp_path / "folder.yaml").mkdir()
    _refused(capsys, tmp_path / "folder.yaml", "cannot read (Is a directory)")
    rc, _, err = run_cli(capsys, ["check", str(tmp_path / "a\0b.yaml")])
    assert rc == 2 and "not a valid file name" in err


# ---------------------------------------------------------------- problem lines


def test_problem_lines_are_capped(tmp_path, capsys):
    spec = rich_spec()
    spec["options"]["parts"] = [f"part-{i}" for i in range(500)]
    err = _refused(capsys, _case(tmp_path, spec), "... and 400 more problems")
    assert err.count("\n") == 101


def test_long_and_unprintable_values_stay_one_short_line(tmp_path, capsys):
    spec = rich_spec()
    spec["components"][0]["name"] = "x" * 10**6
    spec["components"][1]["parent"] = "a\nb" * 1000
    spec["printer"]["\u2028" * 10] = 1
    spec["a\nb" + "k" * 1000] = 1
    spec[10**200] = 1
    err = _refused(capsys, _case(tmp_path, spec), "use at most 100 characters",
                   "'a\\nba\\nb", "'\\u2028", "'a\\nbkkk", "an integer of 201 digits: unknown")
    assert max(len(line) for line in err.splitlines()) < MAX_LINE


def test_names_longer_than_a_folder_name_are_refused(tmp_path, capsys):
    spec = rich_spec()
    spec["name"] = "a" * 101
    _refused(capsys, _case(tmp_path, spec), "name: 'aaaa", "use at most 100 characters")


# ---------------------------------------------------------------- numbers


@pytest.mark.parametrize("path,value", [(("box", "size"), [1e300, 50, 80]),
                                        (("printer", "bed"), [2e6, 220, 250])])
def test_absurd_magnitudes_are_refused(path, value, tmp_path, capsys):
    spec = rich_spec()
    spec[path[0]][path[1]] = value
    _refused(capsys, _case(tmp_path, spec), f"{'.'.join(path)}[0]: must be between -1e+06 "
             "and 1e+06")


def test_a_primitive_below_float_precision_is_degenerate(tmp_path, capsys):
    spec = rich_spec()
    spec["components"][1]["shape"] = {"box": {"center": [1e5, 60, 40], "size": [1e-12, 1, 1]}}
    _refused(capsys, _case(tmp_path, spec), "components[1].shape.box: the shape is "
             "degenerate")


def test_huge_quaternions_are_normalised_without_overflow(tmp_path, capsys):
    rows = "".join(f"0,{0.1 * i:g},0,{1e200 if i else 1},0,0,0\n" for i in range(8))
    spec = _with_lid(tmp_path, csv=rows.encode())
    assert _check(capsys, spec)[0] == 0
    lid = load_toy(spec).component("lid")
    assert np.isfinite(lid.motion.R).all() and np.allclose(lid.motion.R, np.eye(3))


def test_cubic_keyframes_too_close_are_refused(tmp_path, capsys):
    spec = rich_spec()
    arm = spec["components"][0]
    arm["joint"].pop("limits")
    arm["motion"] = {"keyframes": {"points": [[0, 0], [5e-324, 1]]}}
    _refused(capsys, _case(tmp_path, spec), "components[0].motion.keyframes: the motion has "
             "non-finite values")


# ---------------------------------------------------------------- mesh files


def test_flat_meshes_are_valid_and_bounded_in_their_plane(tmp_path, capsys):
    """A flat quad (4 coplanar vertices) used to need networkx inside trimesh's OBB."""
    quad = _obj([(15, 52, 15), (25, 52, 15), (25, 52, 25), (15, 52, 25)], [(1, 2, 3), (1, 3, 4)])
    spec = rich_spec()
    spec["components"][3]["shape"] = {"mesh": "quad.obj"}
    spec["handles"].append({"component": "lid", "connection": "translational",
                            "point": [20, 52, 20]})
    path = write_case(tmp_path, spec, {**rich_files(), "quad.obj": quad})
    assert _check(capsys, path)[0] == 0
    region = load_toy(path).handles[2].region
    assert sorted(np.round(2 * region.half, 9)) == [0, 10, 10]
    assert np.allclose(region.center, [20, 52, 20])


@pytest.mark.parametrize("kind,message", [
    ("one-triangle-ascii", None), ("box-ply-binary", None), ("box-obj", None),
    ("collinear-obj", "every triangle has zero area"), ("point-obj", "no triangles"),
    ("nan-stl", "non-finite vertex coordinates"), ("nan-ply", "non-finite"),
    ("inf-obj", "non-finite"), ("huge-coords-obj", "coordinates beyond 1e+06 mm"),
    ("bad-index-obj", "m.obj"), ("empty", "no triangles"),
    ("stl-lying-count", "m.stl"), ("ply-lying-header", "m.ply"),
])
def test_meshes(kind, message, tmp_path, capsys):
    suffix, data = MESHES[kind]
    rc, err = _check(capsys, _with_lid(tmp_path, data, suffix))
    if message is None:
        assert rc == 0, err
    else:
        assert rc == 2 and f"components[3].shape.mesh: m.{suffix}: " in err and message in err


def test_mesh_caps(tmp_path, capsys, monkeypatch):
    box = _obj(BOX_V, BOX_F)
    monkeypatch.setattr(shapes, "MAX_TRIANGLES", 10)
    _refused(capsys, _with_lid(tmp_path, box, "obj"), "has 12 triangles, more than 10")
    monkeypatch.setattr(shapes, "MAX_MESH_BYTES", 100)
    _refused(capsys, _with_lid(tmp_path, binary_stl([[(0, 0, 0), (1, 0, 0), (0, 1, 0)]] * 3)),
             "m.stl: the file is 0.0 MB, over the limit of 0.0001 MB")


def test_mesh_names_that_are_not_files(tmp_path, capsys):
    (tmp_path / "dir.stl").mkdir()
    os.mkfifo(tmp_path / "fifo.stl")
    for name, message in [("dir.stl", "is a folder"), ("fifo.stl", "not a regular file"),
                          ("a\0.stl", "not a valid file name"), ("x" * 300 + ".stl",
                                                                   "File name too long")]:
        spec = rich_spec()
        spec["components"][3]["shape"] = {"mesh": name}
        _refused(capsys, _case(tmp_path, spec), message)


@pytest.mark.slow  # imports build123d (2-6 s)
def test_step_files(tmp_path, capfd):
    """A corrupt STEP file is one problem line, and OCCT's own complaint (which it prints on
    standard output, file descriptor 1: hence capfd) ends up in that line instead of on the
    terminal."""
    from build123d import Box, Pos, export_step

    export_step(Pos(20, 52, 20) * Box(10, 4, 10), str(tmp_path / "good.step"))
    good = (tmp_path / "good.step").read_bytes()
    for data, message in [(good, None), (good[: len(good) // 2], "no shape in the file"),
                          (b"garbage\x00\xff", "Incorrect syntax"), (b"", "no shape")]:
        path = _with_lid(tmp_path, data, "step")
        rc, out, err = run_cli(capfd, ["check", str(path)])
        assert_contract(rc, err, path)
        if message is None:
            assert rc == 0 and out.startswith(f"{path}: ok: ")
        else:
            assert rc == 2 and out == "", out
            assert "components[3].shape.mesh: m.step: cannot read mesh" in err and message in err


# ---------------------------------------------------------------- CSV files


@pytest.mark.parametrize("name,message", [
    ("fifo.csv", "not a regular file"), ("dir.csv", "is a folder, not a file"),
    ("a\0.csv", "not a valid file name"), ("x" * 300 + ".csv", "File name too long"),
    ("/dev/null", "not a regular file"), ("new\nline.csv", "'new\\nline.csv': file not found"),
])
def test_csv_names_that_are_not_files(name, message, tmp_path, capsys):
    """A FIFO would block for ever and /dev/zero never ends: only regular files are read."""
    (tmp_path / "dir.csv").mkdir()
    os.mkfifo(tmp_path / "fifo.csv")
    spec = rich_spec()
    spec["components"][3]["motion"] = {"frames": name}
    _refused(capsys, _case(tmp_path, spec), "components[3].motion.frames: ",
             message)


@pytest.mark.parametrize("data,message", [
    (b"0,0,0,1,0,0,0\n" * 20_000, "has 20000 rows, expected 8"),
    (b"0,0,0,1,0,0,0\n" * 7 + b"1" * 200_000 + b"\n", "m.csv: not a valid CSV file (field larger"),
    (b"\xff\xfe0,0,0,1,0,0,0\n", "m.csv: not UTF-8 text (byte 0)"),
    (b"0,0,0,1,0,0,0\n" * 7 + b"0,1e7,0,1,0,0,0\n", "m.csv row 7 value 2 must be between"),
    (b"0,0,0,1,0,0,0\n" * 7 + b"0," + b"1" * 400 + b",0,1,0,0,0\n",
     "m.csv row 7 value 2 is not a finite number: inf"),
])
def test_bad_csv_contents(data, message, tmp_path, capsys):
    _refused(capsys, _with_lid(tmp_path, csv=data), f"components[3].motion.frames: {message}")


def test_csv_cap(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(motion, "MAX_CSV_BYTES", 50)
    _refused(capsys, _with_lid(tmp_path, csv=rich_files()["lid.csv"]), "over the limit of "
             "5e-05 MB")


# ---------------------------------------------------------------- real processes


def _limited():
    resource.setrlimit(resource.RLIMIT_AS, (1_500_000_000, 1_500_000_000))


@pytest.mark.parametrize("case", ["bomb", "dev-zero", "deep", "not-utf8", "bad-mesh", "valid"])
def test_real_process_under_a_memory_limit(case, tmp_path):
    """Exit status, stderr and no traceback as a user sees them, in 1.5 GB of address space:
    a regression that expands the bomb or reads /dev/zero fails here instead of eating the
    machine."""
    spec, files = rich_spec(), rich_files()
    if case == "bomb":
        text = _bomb(10, 9, "value")
    elif case == "dev-zero":
        spec["components"][3]["motion"] = {"frames": "/dev/zero"}
    elif case == "deep":
        text = b"[" * 1_000_000
    elif case == "not-utf8":
        text = dump(spec).replace(b"tiny", b"t\xe9ny")
    elif case == "bad-mesh":
        files["m.ply"] = MESHES["ply-garbage"][1]
        spec["components"][3]["shape"] = {"mesh": "m.ply"}
    if case in ("dev-zero", "bad-mesh", "valid"):
        text = dump(spec)
    path = write_case(tmp_path, text, files)
    command = ["check"] if case == "valid" else ["synth", "--out", str(tmp_path / "out")]
    run = subprocess.run([sys.executable, "-m", "cadtoy.cli", *command, str(path)],
                         capture_output=True, text=True, timeout=60, preexec_fn=_limited,
                         cwd=tmp_path)
    assert_contract(run.returncode, run.stderr, path, valid_ok=case == "valid")
    assert (run.returncode == 0) == (case == "valid"), run.stderr
    assert not (tmp_path / "out").exists()
