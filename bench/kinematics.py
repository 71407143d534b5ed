"""Kinematics benchmarks: IK of feature chains and whole-toy simulation (milliseconds, best of
several runs). ``run()`` returns (name, ms) rows; ``python bench/kinematics.py`` prints them."""

from __future__ import annotations

import time

import numpy as np

from cadtoy.kinematics import (
    HandleMotion,
    component_errors,
    feature_chains,
    handle_targets,
    simulate,
    solve_chain,
)
from cadtoy.rigid import RigidMotion
from cadtoy.spec.model import Box, Component, Handle, Joint, Options, Printer, Region, Shape, Toy

FRAMES = 100
_UNIT = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], float) - 0.5


def _component(name, parent, joint, center, size, values, parent_motion, motion=None):
    shape = Shape("box", np.asarray(center, float) + _UNIT * size, np.zeros((0, 3), int))
    if motion is None:
        own = joint.motion(values) if joint.dof else RigidMotion.identity(FRAMES)
        motion = own if parent_motion is None else parent_motion.compose(own)
    return Component(name, parent, joint, shape, motion, values, True)


def _hinge(origin, axis=(0, 0, 1)):
    return Joint("hinge", np.asarray(origin, float), np.asarray(axis, float) / np.linalg.norm(axis))


def _toy(components, handles) -> Toy:
    shapes = {c.name: c.shape for c in components}
    hs = tuple(Handle(c, kind, np.asarray(p, float), Region.from_aabb(*shapes[c].bounds))
               for c, kind, p in handles)
    return Toy("bench", FRAMES, Box(np.zeros(3), np.array([240.0, 100, 160])), tuple(components),
               hs, Options(), Printer())


def _wave(k: float, amp: float, phase: float = 0.0) -> np.ndarray:
    return amp * np.sin(2 * np.pi * k * np.arange(FRAMES) / FRAMES + phase)


def three_link_toy(x: float = 40.0, z: float = 100.0, tag: str = "") -> Toy | list:
    """Three hinges in a plane; the last link is driven rigidly."""
    o = [np.array([x, 100, z]), np.array([x + 40, 100, z]), np.array([x + 70, 120, z])]
    v = [_wave(1, 0.3), 0.2 * np.cos(2 * np.pi * np.arange(FRAMES) / FRAMES) - 0.2, _wave(2, 0.2)]
    l1 = _component(f"l1{tag}", "base", _hinge(o[0]), (x + 20, 100, z), (40, 6, 6), v[0], None)
    l2 = _component(f"l2{tag}", l1.name, _hinge(o[1]), (x + 55, 110, z), (30, 20, 6), v[1],
                    l1.motion)
    l3 = _component(f"l3{tag}", l2.name, _hinge(o[2]), (x + 85, 125, z), (30, 10, 6), v[2],
                    l2.motion)
    return [l1, l2, l3], [(l3.name, "rigid", (x + 100, 125, z))]


def _mechanism_motion(chain, values) -> HandleMotion:
    """A rigid handle motion a mechanism might produce: the chain at ``values`` (N, dof)."""
    m = chain.forward(values)[-1]
    return HandleMotion(m.apply(chain.handles[0].point[None])[:, 0], m.R)


def twenty_chain_toy() -> Toy:
    """10 slotted levers, 4 three-link rigid arms, 4 free pads, 2 sliders: 20 chains."""
    comps, handles = [], []
    for i in range(10):
        o = (20 + 20 * i, 100, 20)
        comps.append(_component(f"lever{i}", "base", _hinge(o), (o[0] + 8, 100, 20), (16, 4, 4),
                                _wave(1 + i % 3, 0.3), None))
        handles.append((f"lever{i}", "slotted", (o[0] + 12, 100, 20)))
    for i in range(4):
        c, h = three_link_toy(x=10 + 55 * i, z=60 + 10 * i, tag=f"-{i}")
        comps += c
        handles += h
    for i in range(4):
        p = np.array([30 + 50 * i, 102, 140])
        lift = RigidMotion.about_axis(p, np.array([1.0, 0, 0]), _wave(1, 0.1))
        lift = RigidMotion(lift.R, lift.t + np.outer(_wave(2, 5, 1.0), [0, 1, 0]))
        comps.append(_component(f"pad{i}", "base", Joint("free"), p + [0, 3, 0], (16, 6, 16), None,
                                None, lift))
        handles.append((f"pad{i}", "rigid", p))
    for i in range(2):
        axis = np.array([0.0, 1, 0])
        comps.append(_component(f"rod{i}", "base", Joint("slider", np.zeros(3), axis),
                                (200 + 20 * i, 110, 100), (4, 20, 4), _wave(1, 8), None))
        handles.append((f"rod{i}", "translational", (200 + 20 * i, 120, 100)))
    return _toy(comps, handles)


def _best(fn, repeats: int = 7) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * min(times)


def run() -> list[tuple[str, float]]:
    rows = []
    toy = _toy(*three_link_toy())
    chain = feature_chains(toy).chains[0]
    off = chain.target_values + np.column_stack([_wave(1, 0.05, i) for i in range(3)])
    motion = _mechanism_motion(chain, off)
    rows.append(("IK 3-link chain, 100 frames",
                 _best(lambda: solve_chain(chain, (motion,), start=chain.target_values))))
    rows.append(("IK 3-link chain, 100 frames, frame by frame (reference)",
                 _best(lambda: solve_chain(chain, (motion,)), repeats=2)))
    big = twenty_chain_toy()
    lever = feature_chains(big).chain_of("lever0")
    drive = HandleMotion(handle_targets(big)["lever0"].points)
    rows.append(("IK slotted lever, 100 frames (closed form)",
                 _best(lambda: solve_chain(lever, (drive,)))))
    motions = handle_targets(big)
    rows.append(("simulate 20 chains, 100 frames", _best(lambda: simulate(big, motions))))
    first = simulate(big, motions)
    arm = next(c for c in feature_chains(big).chains if c.name == "l3-0")
    moved = {**motions, "l3-0": _mechanism_motion(arm, arm.target_values * 1.05)}
    rows.append(("simulate 20 chains, 1 multi-DOF handle changed",
                 _best(lambda: simulate(big, moved, previous=first))))
    lever_moved = {**motions, "lever3": HandleMotion(motions["lever3"].points * 1.0001)}
    rows.append(("simulate 20 chains, 1 lever handle changed",
                 _best(lambda: simulate(big, lever_moved, previous=first))))
    rows.append(("TOYSPEC errors, 40 components, 100 frames",
                 _best(lambda: component_errors(big, first.motions))))
    return rows


if __name__ == "__main__":
    for name, ms in run():
        print(f"{name:<60} {ms:9.3f} ms")
