"""The gear_train extension (docs/gear_train.md): parsing and every validation rule."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from cadtoy.spec.fields import Problems
from cadtoy.spec.gear_train import GearTrain, read_gear_train
from tests.conftest import EXAMPLES

NAMES = {"face", "hour-hand", "minute-hand"}
GOOD = {
    "gears": 9,
    "driven": {"hour-hand": 1, "minute-hand": 12},
    "center": [150, 60],
    "stroke": [[40, 100], [90, 90], [150, 60]],
    "module": 2,
}


def read(raw, names=NAMES):
    p = Problems("toy.yaml")
    return read_gear_train(p, raw, "gear_train", names), p.lines


def bad(**changes):
    raw = copy.deepcopy(GOOD)
    for key, value in changes.items():
        if value is ...:
            del raw[key]
        else:
            raw[key] = value
    train, lines = read(raw)
    assert train is None
    assert lines
    return lines


def test_good_gear_train_parses():
    train, lines = read(GOOD)
    assert lines == []
    assert isinstance(train, GearTrain)
    assert train.gears == 9
    assert train.driven == (("hour-hand", 1), ("minute-hand", 12))
    assert train.turns("minute-hand") == 12 and train.turns("hour-hand") == 1
    np.testing.assert_array_equal(train.center, [150, 60])
    assert train.center.shape == (2,) and train.stroke.shape == (3, 2)
    assert train.module == 2.0 and isinstance(train.module, float)
    with pytest.raises(KeyError):
        train.turns("face")


def test_arrays_are_read_only_and_record_frozen():
    train, _ = read(GOOD)
    with pytest.raises(ValueError):
        train.center[0] = 1
    with pytest.raises(ValueError):
        train.stroke[0, 0] = 1
    with pytest.raises(AttributeError):
        train.gears = 3


def test_defaults_module_and_no_stroke():
    raw = {k: v for k, v in GOOD.items() if k not in ("module", "stroke")}
    train, lines = read(raw)
    assert lines == []
    assert train.module == 2.0
    assert train.stroke.shape == (0, 2)


def test_negative_turns_and_integral_floats_are_accepted():
    train, lines = read({**GOOD, "gears": 9.0, "driven": {"hour-hand": -1, "minute-hand": 12.0}})
    assert lines == []
    assert train.gears == 9 and train.driven == (("hour-hand", -1), ("minute-hand", 12))


def test_not_a_mapping():
    train, lines = read([1, 2])
    assert train is None
    assert lines == ["toy.yaml: gear_train: expected a mapping, got [1, 2]"]


def test_missing_and_unknown_fields():
    lines = bad(gears=..., center=..., teeth=[10, 20])
    assert "toy.yaml: gear_train.gears: required field is missing" in lines
    assert "toy.yaml: gear_train.center: required field is missing" in lines
    assert any(line.startswith("toy.yaml: gear_train.teeth: unknown field") for line in lines)


def test_missing_driven():
    assert bad(driven=...) == ["toy.yaml: gear_train.driven: required field is missing"]


@pytest.mark.parametrize("value, message", [
    (2, "must be >= 3, got 2"),
    (0, "must be >= 3, got 0"),
    (101, "must be <= 100, got 101"),
    (8.5, "expected an integer, got 8.5"),
    (True, "expected an integer, got True"),
    ("nine", "expected an integer, got 'nine'"),
])
def test_gears_must_be_an_integer_from_3_to_100(value, message):
    assert bad(gears=value) == [f"toy.yaml: gear_train.gears: {message}"]


def test_gears_must_cover_every_driven_component():
    names = NAMES | {"second-hand"}
    raw = {**GOOD, "gears": 3, "driven": {"hour-hand": 1, "minute-hand": 12, "second-hand": 720}}
    train, lines = read(raw, names)
    assert train is None
    assert len(lines) == 1 and lines[0].startswith("toy.yaml: gear_train.gears: 3 gears cannot "
                                                   "drive 3 components: need at least 4")


def test_driven_names_must_exist():
    lines = bad(driven={"hour-hand": 1, "second-hand": 720})
    assert lines == ["toy.yaml: gear_train.driven.second-hand: unknown component 'second-hand'"]


@pytest.mark.parametrize("turns, message", [
    (0, "turns per cycle must be a nonzero integer"),
    (1.5, "expected an integer, got 1.5"),
    ("12", "expected an integer, got '12'"),
    (None, "expected an integer, got None"),
])
def test_driven_turns_must_be_nonzero_integers(turns, message):
    lines = bad(driven={"hour-hand": 1, "minute-hand": turns})
    assert len(lines) == 1
    assert lines[0].startswith(f"toy.yaml: gear_train.driven.minute-hand: {message}")


@pytest.mark.parametrize("value", [{}, [["hour-hand", 1]], "hour-hand", None])
def test_driven_must_be_a_non_empty_mapping(value):
    lines = bad(driven=value)
    assert len(lines) == 1
    assert lines[0].startswith("toy.yaml: gear_train.driven: expected a non-empty mapping")


def test_driven_keys_must_be_names():
    lines = bad(driven={"hour-hand": 1, 7: 12})
    assert lines == ["toy.yaml: gear_train.driven: expected component names as keys, got 7"]


@pytest.mark.parametrize("value", [[150], [150, 60, 0], "middle", [150, float("nan")]])
def test_center_is_a_yz_point(value):
    lines = bad(center=value)
    assert len(lines) == 1 and lines[0].startswith("toy.yaml: gear_train.center")


@pytest.mark.parametrize("value, where", [
    ([[40, 100]], "gear_train.stroke: expected a list of at least 2 [y, z] points, got 1 point"),
    ([], "gear_train.stroke: expected a list of at least 2 [y, z] points, got 0 points"),
    ("line", "gear_train.stroke: expected a list of at least 2 [y, z] points, got 'line'"),
    ([[40, 100], [90, 90, 3]], "gear_train.stroke[1]: expected a list of 2 numbers"),
    ([[40, 100], [90, "x"]], "gear_train.stroke[1][1]: expected a number, got 'x'"),
    ([[40, 100], [40, 100]], "gear_train.stroke: the stroke has zero length"),
])
def test_stroke_rules(value, where):
    lines = bad(stroke=value)
    assert len(lines) == 1 and lines[0].startswith(f"toy.yaml: {where}")


@pytest.mark.parametrize("value, message", [
    (1, "must be >= 1.5, got 1"),
    (1.49, "must be >= 1.5, got 1.49"),
    ("2", "expected a number, got '2'"),
    (float("inf"), "expected a finite number, got inf"),
])
def test_module_at_least_1_5(value, message):
    assert bad(module=value) == [f"toy.yaml: gear_train.module: {message}"]


def test_module_1_5_is_allowed():
    train, lines = read({**GOOD, "module": 1.5})
    assert lines == [] and train.module == 1.5


def test_every_problem_is_reported_at_once():
    raw = {"gears": 1, "driven": {"nobody": 0}, "center": [1], "stroke": [[0, 0]], "module": 1}
    train, lines = read(raw)
    assert train is None
    fields = [line.split(": ")[1] for line in lines]
    assert fields == ["gear_train.gears", "gear_train.driven.nobody", "gear_train.driven.nobody",
                      "gear_train.center", "gear_train.stroke", "gear_train.module"]


def test_clock_example_gear_train_is_valid():
    raw = yaml.safe_load((EXAMPLES / "clock" / "toy.yaml").read_text())
    names = {c["name"] for c in raw["components"]}
    train, lines = read(raw["gear_train"], names)
    assert lines == []
    assert train.gears == 9 and dict(train.driven) == {"hour-hand": 1, "minute-hand": 12}
    assert train.turns("minute-hand") / train.turns("hour-hand") == 12
