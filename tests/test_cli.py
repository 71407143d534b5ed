"""The command line as a user runs it: real processes, exit statuses, no CAD import."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.conftest import EXAMPLES

CROC = EXAMPLES / "crocodile-feeding" / "toy.yaml"
CAD_MODULES = ("build123d", "cadquery", "OCP")


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cadtoy", *args], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("command", [["check"], ["analyze"], ["analyze", "--json"]])
def test_check_and_analyze_never_import_cad(command):
    code = ("import sys; from cadtoy.cli import main; rc = main(sys.argv[1:]); "
            f"bad = [m for m in {CAD_MODULES!r} if m in sys.modules]; "
            "sys.stderr.write(repr(bad)); sys.exit(rc)")
    run = subprocess.run([sys.executable, "-c", code, command[0], str(CROC), *command[1:]],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stderr.endswith("[]"), run.stderr


def test_analyze_json_and_table():
    run = _run("analyze", str(CROC), "--json")
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    cats = {h["name"]: h["category"] for h in data["handles"]}
    assert cats == {"plate": "rotary_xz", "boy": "linear_y", "jaw": "oscillating_xy"}
    assert [a["main"] for a in data["axes"]] == [True]
    table = _run("analyze", str(CROC)).stdout
    assert "rotary_xz" in table and "axis-1" in table


def test_check_prints_ok():
    run = _run("check", str(CROC))
    assert run.returncode == 0 and "ok: crocodile-feeding" in run.stdout


def test_usage_error_is_exit_2():
    run = _run("frobnicate")
    assert run.returncode == 2 and "Traceback" not in run.stderr
