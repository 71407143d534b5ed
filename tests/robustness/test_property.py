"""Property: whatever is done to a valid spec, ``cadtoy check`` and ``cadtoy synth --out DIR``
answer in bounded time with exit 0 (still valid) or exit 2 and one ``<spec>: <field>: <message>``
line per problem; never a traceback, an internal error, a stray warning or an output folder."""

from __future__ import annotations

import tempfile
from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from cadtoy.spec import load_toy
from tests.robustness.helpers import (
    check_and_synth,
    dump,
    rich_files,
    rich_spec,
    run_cli,
    write_case,
)
from tests.robustness.strategies import (
    csv_files,
    file_names,
    mesh_files,
    mutated_specs,
    raw_spec_texts,
)

# Bounded and reproducible: the same 500 examples on every run, about 25 s for this module on
# a 2-core machine. The deadline is per example (a spec loads in ~10-50 ms, check and synth
# both run for a refused one); a real hang is caught by the hard alarm in helpers.run_cli.
ROBUST = settings(
    derandomize=True,
    database=None,
    deadline=timedelta(seconds=3),
    print_blob=False,
    # no "explain" phase: its line tracing slows a megabyte of pure-Python YAML parsing into a
    # false hang
    phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink],
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                           HealthCheck.data_too_large, HealthCheck.large_base_example],
)


@pytest.fixture(scope="module", autouse=True)
def _warm(tmp_path_factory):
    """Import trimesh and scipy once, so that the first example does not pay for it."""
    folder = tmp_path_factory.mktemp("warm")
    load_toy(write_case(folder, rich_spec(), rich_files()))


def assert_finite_toy(spec: Path) -> None:
    """A spec the loader accepts gives a Toy with finite numbers everywhere."""
    toy = load_toy(spec)
    assert np.isfinite(toy.box.min).all() and np.isfinite(toy.box.size).all()
    assert np.isfinite(toy.box.diagonal)
    for c in toy.components:
        assert np.isfinite(c.shape.vertices).all() and len(c.shape.faces), c.name
        assert np.isfinite(c.motion.R).all() and np.isfinite(c.motion.t).all(), c.name
        if c.joint_values is not None:
            assert np.isfinite(c.joint_values).all(), c.name
    for h in toy.handles:
        assert np.isfinite(h.point).all()
        assert np.isfinite(h.region.center).all() and np.isfinite(h.region.half).all()


def test_the_rich_spec_is_valid(tmp_path, capsys):
    spec = write_case(tmp_path, rich_spec(), rich_files())
    rc, out, err = run_cli(capsys, ["check", str(spec)])
    assert (rc, err) == (0, ""), err
    assert "4 components, 2 handles, 8 frames" in out


@settings(ROBUST, max_examples=140)
@given(spec=mutated_specs())
def test_mutated_specs(spec, tmp_path, capsys):
    with tempfile.TemporaryDirectory(dir=tmp_path) as d:
        folder = Path(d)
        path = write_case(folder, spec, rich_files())
        if check_and_synth(capsys, folder, path) == 0:
            assert_finite_toy(path)


@settings(ROBUST, max_examples=50)
@given(spec=mutated_specs(ops=("tweak",)))
def test_plausible_edits(spec, tmp_path, capsys):
    """Small changes to numbers: often still valid, and then the Toy must be finite."""
    with tempfile.TemporaryDirectory(dir=tmp_path) as d:
        folder = Path(d)
        path = write_case(folder, spec, rich_files())
        if check_and_synth(capsys, folder, path) == 0:
            assert_finite_toy(path)


@settings(ROBUST, max_examples=180)
@given(text=raw_spec_texts())
def test_malformed_spec_text(text, tmp_path, capsys):
    with tempfile.TemporaryDirectory(dir=tmp_path) as d:
        folder = Path(d)
        path = write_case(folder, text, rich_files())
        if check_and_synth(capsys, folder, path) == 0:
            assert_finite_toy(path)


@settings(ROBUST, max_examples=130)
@given(mesh=st.none() | mesh_files, csv=st.none() | csv_files(),
       mesh_name=st.one_of(st.none(), st.none(), file_names),
       csv_name=st.one_of(st.none(), st.none(), file_names))
def test_bad_mesh_and_csv_files(mesh, csv, mesh_name, csv_name, tmp_path, capsys):
    spec = rich_spec()
    lid = spec["components"][3]
    files = rich_files()
    if mesh is not None:
        suffix, data = mesh
        files[f"lid-mesh.{suffix}"] = data
        lid["shape"]["mesh"] = f"lid-mesh.{suffix}"
    if csv is not None:
        files["lid-motion.csv"] = csv
        lid["motion"]["frames"] = "lid-motion.csv"
    if mesh_name is not None:
        lid["shape"]["mesh"] = mesh_name
    if csv_name is not None:
        lid["motion"]["frames"] = csv_name
    with tempfile.TemporaryDirectory(dir=tmp_path) as d:
        folder = Path(d)
        (folder / "sub").mkdir()
        path = write_case(folder, spec, files)
        if check_and_synth(capsys, folder, path) == 0:
            assert_finite_toy(path)


def test_dump_round_trips_the_rich_spec():
    import yaml

    assert yaml.safe_load(dump(rich_spec())) == rich_spec()
