"""The printer profile and the package's lazy imports (no build123d needed)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from part_templates.printer import Printer, fits_bed

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("field, value", [("clearance", -0.1), ("min_wall", float("nan")),
                                          ("bed", (220, 0, 250)), ("bed", (220, 220))])
def test_bad_printer_says_what_to_pass(field, value):
    with pytest.raises(ValueError, match=f"Printer.{field}.*pass"):
        Printer(**{field: value})


def test_fits_bed_turns_a_part_but_not_diagonally():
    printer = Printer(bed=(220, 180, 100))
    assert fits_bed((170, 210, 50), printer)
    assert not fits_bed((230, 100, 50), printer)
    assert not fits_bed((100, 100, 120), printer)


def test_importing_the_package_does_not_import_build123d():
    code = ("import sys, part_templates, part_templates.printer; "
            "assert 'build123d' not in sys.modules; "
            "assert 'EllipseCam' in dir(part_templates)")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)
