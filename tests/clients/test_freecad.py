"""FreeCAD, as a user opens assembly.step: every part arrives as its own solid with its label
and colour (STEP compound merge off, as the README says), and the picture shows the toy.

Runs FreeCAD 0.20 (Debian ``freecad``) in its GUI under ``xvfb-run``; skipped where either is
missing. The headless ``freecadcmd`` is not used: its ``Import.insert`` crashes on multi-solid
STEP files."""

from __future__ import annotations

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from tests.cad_assembly.designs import design

MACRO = os.path.join(os.path.dirname(__file__), "freecad_import.FCMacro")

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not (shutil.which("freecad") and shutil.which("xvfb-run")),
                                 reason="FreeCAD or xvfb-run is not installed")]


def test_freecad_imports_every_part_with_label_and_colour(tmp_path):
    from build123d import import_step

    from cadtoy.cad import build_outputs

    toy, d, evaluation = design("cams", tmp_path)
    out = tmp_path / "out"
    cad = build_outputs(toy, d, evaluation.sim, out)
    env = dict(os.environ, QTWEBENGINE_DISABLE_SANDBOX="1",
               CADTOY_STEP=str(out / "assembly.step"), CADTOY_JSON=str(tmp_path / "fc.json"),
               CADTOY_PNG=str(tmp_path / "fc.png"), HOME=str(tmp_path))
    run = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad", MACRO],
                         env=env, capture_output=True, text=True, timeout=300)
    assert (tmp_path / "fc.json").exists(), run.stdout[-2000:] + run.stderr[-2000:]
    seen = {s["label"]: s for s in json.loads((tmp_path / "fc.json").read_text())}
    ours = {c.label: c for c in import_step(out / "assembly.step").children}
    assert len(seen) == len(ours) == cad["solids"]
    assert set(seen) == set(ours)
    for label, solid in ours.items():
        got = seen[label]
        assert got["solids"] == 1, label
        assert np.isclose(got["volume"], solid.volume, rtol=1e-3), label
        assert np.allclose(got["colour"], tuple(solid.color)[:3], atol=2e-3), label
    assert (tmp_path / "fc.png").stat().st_size > 10_000
