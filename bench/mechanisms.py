"""Handle evaluation time per part type and follower: one ``handle(theta)`` call on 100 frames.

``run()`` returns (type/follower, microseconds per call), the best of 5 repeats of 200 calls.
"""

from __future__ import annotations

import time

import numpy as np

from cadtoy.mechanisms import PARTS

BOX = np.array([240.0, 90.0, 160.0])
FRAMES = 100


def run() -> list[tuple[str, float]]:
    theta = np.linspace(0.0, 2 * np.pi, FRAMES, endpoint=False)
    rng = np.random.default_rng(0)
    out = []
    for kind, cls in PARTS.items():
        for follower in cls.FOLLOWERS:
            part = cls.random(rng, BOX, follower=follower)
            part.handle(theta)
            best = np.inf
            for _ in range(5):
                t0 = time.perf_counter()
                for _ in range(200):
                    part.handle(theta)
                best = min(best, (time.perf_counter() - t0) / 200)
            out.append((f"{kind}/{follower}", best * 1e6))
    return out


if __name__ == "__main__":
    print(f"handle() for {FRAMES} frames, microseconds")
    for name, us in run():
        print(f"  {name:32s} {us:8.1f}")
