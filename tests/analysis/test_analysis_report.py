"""The readable table and the JSON form of an analysis."""

import json

import numpy as np

from cadtoy.analysis import HandleProbe, analyze
from cadtoy.analysis.report import format_table, to_json
from cadtoy.rigid import RigidMotion


def _analysis(curves, box):
    t = curves.times()
    spin = RigidMotion.about_axis(np.array([200.0, 100, 40]), np.array([0.0, 1, 0]), 2 * np.pi * t)
    return analyze(
        {
            "wheel": curves.circle(center=(40, 120, 40), plane="yz", k=2),
            "head": curves.line(center=(120, 120, 42), direction=(0, 1, 0)),
            "tail": curves.circle(center=(160, 120, 120), plane="xy"),
            "plate": HandleProbe(np.array([200.0, 100, 40]), lambda p: spin.apply(p[None])[:, 0]),
            "sign": np.tile([60.0, 130.0, 100.0], (50, 1)),
        },
        box,
    )


def test_table_has_a_row_per_handle_and_axis(curves, box):
    a = _analysis(curves, box)
    lines = format_table(a).splitlines()
    for h in a.handles:
        assert sum(line.startswith(h.name + " ") for line in lines) == 1
    for ax in a.axes:
        assert sum(line.startswith(ax.name + " ") for line in lines) == 1
    text = "\n".join(lines)
    assert "unsupported (rotary_xz)" in text and "tail: circle normal" in text
    assert "plate *" in text and "perturbed" in text
    assert "crank" in text and "axis-1 x2" in text  # the k = 2 axis turns twice per main turn


def test_json_is_plain(curves, box):
    a = _analysis(curves, box)
    data = json.loads(json.dumps(to_json(a)))
    assert [h["name"] for h in data["handles"]] == ["wheel", "head", "tail", "plate", "sign"]
    wheel = data["handles"][0]
    assert (wheel["k"], wheel["period"], wheel["category"]) == (2, "1/2", "rotary_yz")
    assert wheel["candidates"] == ["crank_slider", "belt_pulley"]
    assert {f["kind"] for f in wheel["fits"]} >= {"line", "circle", "ellipse"}
    assert data["handles"][4]["period"] is None and data["handles"][4]["primitive"] == "point"
    assert data["handles"][3]["offset"] is not None
    main = [ax for ax in data["axes"] if ax["main"]]
    assert len(main) == 1 and main[0]["x_lo"] == 0.0 and main[0]["x_hi"] == 240.0
    assert sorted(str(ax["ratio"]) for ax in data["axes"]) == ["1", "2", "None"]
