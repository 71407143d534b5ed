"""The assembly graph: breadth-first axis angles, exact ratios through belts and gear chains
(a 9-gear clock at exactly 12:1), world handles and poses, and layout checks."""

from fractions import Fraction

import numpy as np
import pytest

from cadtoy.mechanisms import (
    AssemblyGraph,
    Axis,
    BeltPulley,
    CrankSlider,
    Edge,
    EllipseCam,
    Gear,
    Mount,
)

TIMES = np.arange(50) / 50


def toy_graph():
    main = Axis("main", 45.0, 80.0, 0.0, 240.0, Fraction(1), main=True)
    upper = Axis("upper", 45.0 + 40.0, 80.0, 0.0, 120.0, phase=0.4)
    back = Axis("back", 45.0, 20.0, 0.0, 240.0, Fraction(-1, 2))
    cam = EllipseCam(follower="translating_flat", a=25, b=18, e=5, rod=60)
    slider = CrankSlider(follower="pin", r=15)
    turntable = Gear(bevel=(36, 24), side=-1)
    return AssemblyGraph(
        axes=(main, upper, back),
        mounts=(Mount("cam", cam, "main", 60.0), Mount("crank", slider, "upper", 50.0),
                Mount("table", turntable, "back", 120.0)),
        edges=(Edge.belt("main", "upper", 48, 24, s=5.0),
               Edge.belt("main", "back", 24, 48, crossed=True, s=230.0)))


def test_turns_are_exact_fractions_breadth_first():
    g = toy_graph()
    turns = g.turns()
    assert turns == {"main": Fraction(1), "upper": Fraction(2), "back": Fraction(-1, 2)}
    assert all(isinstance(t, Fraction) for t in turns.values())
    assert [name for name, _ in g.order()] == ["main", "upper", "back"]
    ang = g.axis_angles(TIMES)
    np.testing.assert_allclose(ang["upper"], 2 * np.pi * 2 * TIMES + 0.4)
    np.testing.assert_allclose(ang["back"], -np.pi * TIMES)
    assert g.violations() == []


def test_handles_are_local_plus_mount_offset():
    g = toy_graph()
    h = g.handles(TIMES)
    ang = g.axis_angles(TIMES)
    for m in g.mounts:
        a = g.axis(m.axis)
        np.testing.assert_allclose(h[m.name], m.part.handle(ang[m.axis]) + [m.s, a.y, a.z])
    poses = g.poses(TIMES)
    np.testing.assert_allclose(poses["table"][0], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(poses["cam"], np.broadcast_to(np.eye(3), (50, 3, 3)))
    # the turntable turns -side * 36/24 = 3/2 per turn of an axis turning -1/2: -3/4 per cycle
    turned = np.arctan2(poses["table"][:, 0, 2], poses["table"][:, 2, 2])
    np.testing.assert_allclose(np.unwrap(turned), 2 * np.pi * (-3 / 4) * TIMES, atol=1e-9)


def test_belt_pulley_part_matches_its_edge():
    b = BeltPulley(d1=48, d2=24, dist=40.0, heading=0.0, radius=10.0, ox=0.0)
    e = Edge.belt("main", "upper", 48, 24)
    assert b.ratio == e.ratio == Fraction(2)
    g = toy_graph()
    ang = g.axis_angles(TIMES)
    np.testing.assert_allclose(ang["upper"] - 0.4, float(b.ratio) * ang["main"])


def test_clock_with_nine_gears_keeps_hands_at_exactly_twelve_to_one():
    """Crank -> idler -> minute wheel (3 gears); motion work minute -> 1/3 -> 1/4 to the
    hour pipe (4 gears); two more idlers carry the crank to a second (seconds-style) dial."""
    m = 2.0
    axes = (Axis("crank", 0.0, 0.0, 0, 20, Fraction(1), main=True),
            Axis("idler", 0.0, m * (40 + 20) / 2, 0, 20),
            Axis("minute", 0.0, m * (40 + 20) / 2 + m * (20 + 40) / 2, 0, 20),
            Axis("work", m * (18 + 54) / 2, m * (40 + 20) / 2 + m * (20 + 40) / 2, 0, 20),
            Axis("hour", 0.0, m * (40 + 20) / 2 + m * (20 + 40) / 2, 0, 20),
            Axis("idler2", m * (40 + 30) / 2, 0.0, 0, 20),
            Axis("dial", m * (40 + 30) / 2 + m * (30 + 20) / 2, 0.0, 0, 20))
    edges = (Edge.gear("crank", "idler", 40, 20, module=m),  # gears 1, 2
             Edge.gear("idler", "minute", 20, 40, module=m),  # gear 3
             Edge.gear("minute", "work", 18, 54, module=m),  # gears 4, 5
             Edge.gear("work", "hour", 18, 72, module=1.6),  # gears 6, 7 (same centres)
             Edge.gear("crank", "idler2", 40, 30, module=m),  # gear 8 (crank's 40 shared)
             Edge.gear("idler2", "dial", 30, 20, module=m))  # gear 9
    gears = {(e.source, e.teeth[0]) for e in edges} | {(e.target, e.teeth[1]) for e in edges}
    assert len(gears) == 9
    g = AssemblyGraph(axes=axes, edges=edges)
    turns = g.turns()
    assert turns["minute"] / turns["hour"] == Fraction(12)
    assert turns["minute"] == Fraction(1) and turns["hour"] == Fraction(1, 12)
    assert turns["dial"] == Fraction(2)
    ang = g.axis_angles(np.linspace(0, 12, 1201))
    assert ang["hour"][-1] - ang["hour"][0] == pytest.approx(2 * np.pi)
    assert g.violations() == []  # every mesh at its centre distance, hour pipe on the minute
    moved = AssemblyGraph(axes=axes, edges=edges[:3] + (Edge.gear("work", "hour", 18, 72),)
                          + edges[4:])
    assert moved.turns()["hour"] == Fraction(1, 12)
    assert "work->hour: axes are 72.00 mm apart, the mesh needs 90.00" in moved.violations()[0]


def test_layout_violations_say_what_to_change():
    main = Axis("main", 0.0, 0.0, 0.0, 100.0, Fraction(1), main=True)
    near = Axis("near", 0.0, 20.0, 0.0, 100.0, Fraction(3))
    g = AssemblyGraph(axes=(main, near),
                      mounts=(Mount("cam", EllipseCam(), "main", 99.0),),
                      edges=(Edge.belt("main", "near", 36, 24),))
    text = "\n".join(g.violations())
    assert "turns 3/2 per cycle, wanted 3" in text and "change the belt or gear" in text
    assert "beyond axis main" in text and "move s or extend the axis" in text
    assert "pulleys need" in text and "move the axes apart" in text


@pytest.mark.parametrize(("make", "words"), [
    (lambda: AssemblyGraph(axes=(Axis("a", 0, 0, 0, 1), Axis("b", 0, 9, 0, 1))),
     ["exactly one main axis"]),
    (lambda: AssemblyGraph(axes=(Axis("a", 0, 0, 0, 1, main=True), Axis("b", 0, 9, 0, 1))),
     ["not driven from the main axis", "add a belt or gear edge"]),
    (lambda: AssemblyGraph(axes=(Axis("a", 0, 0, 0, 1, main=True),),
                           mounts=(Mount("p", EllipseCam(), "zz", 0.0),)), ["unknown axis 'zz'"]),
    (lambda: AssemblyGraph(axes=(Axis("a", 0, 0, 0, 1, main=True), Axis("b", 0, 40, 0, 1)),
                           edges=(Edge.belt("a", "b", 24, 24), Edge.belt("a", "b", 24, 12))),
     ["contradicts", "change one of the ratios"]),
    (lambda: Edge("chain", "a", "b", Fraction(1)), ["kind 'chain'"]),
    (lambda: Edge("belt", "a", "b", 0.5), ["fractions.Fraction"]),
    (lambda: Edge.belt("a", "b", 25, 24), ["pulley diameter 25"]),
])
def test_bad_graphs_are_refused(make, words):
    with pytest.raises(ValueError) as err:
        make()
    for w in words:
        assert w in str(err.value)
