"""Snail cam: ``lobes`` slow rises of ``h`` from base radius ``r0``, each ending in a steep but
finite drop on the trailing side (the cam turns toward +psi; turning it backwards jams it).

The roller centre's path (pitch curve) is the smooth sawtooth, in the follower's view

    r(psi) = r0 + h G(n psi),  G(x) = (asin k - w(x)) / (2 asin k),
    w(x) = atan2(k sin x, 1 - k cos x) = sum_m k^m sin(m x) / m,

which rises almost linearly over the lobe and drops over about 2 acos(k) / n of the turn;
``k`` in (0, 1) sets how sudden the drop is (k -> 1 is the paper's r0 + h frac(n psi / 2 pi)).
The printed profile is the pitch curve offset inward by the roller radius. The profile is not
convex, so rockers ride a roller push rod (ball tip under the lever) instead of the cam.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms.base import FAB, ParamSpec
from cadtoy.mechanisms.followers import TRANSLATING_PRESSURE, Cam, unit_circle

LOBE = np.linspace(0.0, 2 * np.pi, 240, endpoint=False)  # one lobe, where margins are checked
LOBE_COS, LOBE_SIN = np.cos(LOBE), np.sin(LOBE)
K_RANGE = (0.5, 0.95)  # sharpness k: the spec bounds
K_GRID = np.linspace(*K_RANGE, 10)


def sawtooth(k, x):
    """G(x) in [0, 1]."""
    asin = np.arcsin(k)
    return (asin - np.arctan2(k * np.sin(x), 1 - k * np.cos(x))) / (2 * asin)


def sawtooth_derivs(k, x):
    """G(x) and its first two derivatives in x."""
    return sawtooth_derivs_cs(k, np.cos(x), np.sin(x))


def sawtooth_derivs_cs(k, c, s):
    """``sawtooth_derivs`` from cos x and sin x."""
    kc, kk = k * c, k * k
    D = 1 - 2 * kc + kk
    asin = np.arcsin(k)
    norm = 2 * asin
    w = np.arctan2(k * s, 1 - kc)
    w1 = (kc - kk) / D
    w2 = -k * (1 - kk) * s / (D * D)
    return (asin - w) / norm, -w1 / norm, -w2 / norm


@dataclass(frozen=True, kw_only=True)
class SnailCam(Cam):
    """Snail cam (mm, rad); follower fields in ``Cam``."""

    TYPE: ClassVar[str] = "snail_cam"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("translating_roller", "rocker_z", "rocker_x")
    PROFILE: ClassVar[tuple[str, ...]] = ("r0", "h", "k")
    PUSHROD: ClassVar[bool] = True

    follower: str = "translating_roller"
    r0: float = 20.0
    h: float = 10.0
    k: float = 0.85
    lobes: int = 1

    MESSAGES: ClassVar[dict[str, str]] = {
        "hub": "the profile's base radius r0 - roller = {p.r0:.1f} - {p.roller:.1f} mm leaves "
        "{m:.1f} mm too little material at the axle: raise r0",
        "curvature": "the pitch curve bends {m:.1f} mm tighter than 2.5 roller radii (at the "
        "drop): lower k = {p.k:.2f}, use a smaller roller, or raise r0",
        "pressure": "the rise's pressure angle exceeds 30° by {m:.1f}°: raise r0, lower h, or "
        "use fewer lobes",
        **Cam.FOLLOWER_MESSAGES,
    }

    def __post_init__(self):
        super().__post_init__()
        if not (isinstance(self.lobes, int | np.integer) and 1 <= self.lobes <= 4):
            raise ValueError(f"snail_cam.lobes = {self.lobes!r}; use an integer 1..4")

    def _specs(self, box):
        D = min(box[1], box[2])
        return [ParamSpec("r0", FAB.hub + 4, 0.3 * D), ParamSpec("h", 2.0, 0.2 * D),
                ParamSpec("k", *K_RANGE), ParamSpec("lobes", 1, 4, "int"),
                *self._follower_specs(box)]

    def _lift(self, p, psi):
        return p["r0"] + p["h"] * sawtooth(p["k"], self.lobes * psi)

    def _lift_mid(self, p):
        return p["r0"] + p["h"] / 2

    def _r_max(self, p):
        return (p["r0"] + p["h"])[:, 0]

    def _margins(self, p):
        n = self.lobes
        # the curvature and pressure depend on the profile alone: computed once per distinct
        # profile (settle's grid repeats each r0 over the rollers)
        first, inv = _distinct_rows(p["r0"], p["h"], p["k"])
        r0, h, k = p["r0"][first], p["h"][first], p["k"][first]
        if len(k) > 1 and (k == k[0]).all():  # one profile shape (settling r0)
            k = k[:1]
        G, G1, G2 = sawtooth_derivs_cs(k, LOBE_COS, LOBE_SIN)
        r = r0 + h * G
        r1, r2 = h * n * G1, h * n * n * G2
        rr, qq = r * r, r1 * r1
        rho = (rr + qq) ** 1.5 / np.abs(rr + 2 * qq - r * r2)
        rise = np.degrees(np.arctan2(np.maximum(r1, 0), r))
        roller = p["roller"][:, 0]
        out = {
            "hub": p["r0"][:, 0] - roller - FAB.hub,
            "curvature": rho.min(1)[inv] - 2.5 * roller,
            "pressure": TRANSLATING_PRESSURE - rise.max(1)[inv],
        }
        out.update(self._follower_margins(p))
        return out

    @property
    def pitch_curve(self) -> np.ndarray:
        """(64 lobes, 2) roller centre path in the cam frame (y, z), mm."""
        a = np.linspace(0, 2 * np.pi, 64 * self.lobes, endpoint=False)
        r = self.r0 + self.h * sawtooth(self.k, -self.lobes * a)
        return np.column_stack([r * np.cos(a), r * np.sin(a)])

    def outline(self, m: int | None = None) -> np.ndarray:
        m = m or 64 * self.lobes
        a = np.linspace(0, 2 * np.pi, m, endpoint=False)
        G, G1, _ = sawtooth_derivs(self.k, -self.lobes * a)
        r, dr = self.r0 + self.h * G, -self.h * self.lobes * G1
        c, s = unit_circle(m)
        er, et = np.empty((m, 2)), np.empty((m, 2))
        er[:, 0], er[:, 1], et[:, 0], et[:, 1] = c, s, -s, c
        normal = r[:, None] * er - dr[:, None] * et
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        return r[:, None] * er - self.roller * normal

    def _fit_lift(self, theta, values, mode):
        """Grid over lobes, k and phase (the lift is linear in h [and an offset] given those),
        then Gauss-Newton on (k, phase) with the linear part solved at every step."""
        best = []
        for n in range(1, 5):
            phi, G = _grid(np.asarray(theta, float).tobytes(), n)
            res = _linear_part(G, values, mode)[-1]
            for i in np.argsort(res, axis=None)[:2]:
                ki, pi = np.unravel_index(i, res.shape)
                best.append((res[ki, pi], n, K_GRID[ki], phi[pi]))
        best.sort(key=lambda b: b[0])
        out = []
        for _, n, k, phi in best[:3]:
            k, phi = _refine(theta, values, mode, n, k, phi)
            h, off, res = _linear_part(sawtooth(k, n * (theta + phi)), values, mode)
            if not h > 0:
                continue
            d = {"h": float(h), "k": float(k), "phase": float(phi), "lobes": n,
                 "rms": float(np.sqrt(res))}
            if mode == "offset":  # off = rod + r0: keep this cam's r0 for now (settle moves it)
                d["offset"], d["r0"] = float(off) - self.r0, self.r0
            out.append(d)
        return sorted(out, key=lambda d: d["rms"])

    def _free_grid(self, box, keep):
        """The base radius (with the rod making up for it on a translating roller) and the
        roller leave the motion unchanged."""
        names, specs = self.names(), {s.name: s for s in self._specs(box)}
        axes = {n: np.linspace(specs[n].lo, specs[n].hi, count)
                for n, count in (("r0", 24), ("roller", 7)) if n not in keep}
        if "rod" in names and "rod" in keep:
            axes.pop("r0", None)
        V = self._grid(axes)
        if V is not None and "rod" in names and "r0" in axes:
            V[:, names.index("rod")] = self.rod + self.r0 - V[:, names.index("r0")]
        return V


def _distinct_rows(*cols):
    """Rows of the (B, 1) columns ``cols`` that differ bit for bit: the indices of one of each,
    and each row's index among those (slices when B = 1)."""
    if len(cols[0]) == 1:
        return slice(None), slice(None)
    rows = np.column_stack(cols)
    key = rows.view(np.dtype((np.void, rows.itemsize * len(cols))))[:, 0]
    _, first, inv = np.unique(key, return_index=True, return_inverse=True)
    return first, inv


@lru_cache(maxsize=16)
def _grid(theta: bytes, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The phases phi (P,) of `SnailCam._fit_lift`'s grid for ``n`` lobes and G (K, P, N) at
    them, for every ``K_GRID`` k, at the axis angles ``theta`` (N,) float64, as bytes: the same
    for every motion fitted on one axis (read-only)."""
    phi = np.linspace(0, 2 * np.pi / n, 72, endpoint=False)
    G = sawtooth(K_GRID[:, None, None], n * (np.frombuffer(theta) + phi[:, None]))
    phi.flags.writeable = G.flags.writeable = False
    return phi, G


def _linear_part(G, values, mode):
    """Least-squares h (and offset) of values = h G + offset (mode "offset") or h (G - 1/2)
    ("centred") over the last axis: (h, offset, mean squared residual)."""
    if mode == "centred":
        A = G - 0.5
        h = (A * values).sum(-1) / (A * A).sum(-1)
        return h, np.zeros_like(h), ((h[..., None] * A - values) ** 2).mean(-1)
    Gm, vm = G.mean(-1, keepdims=True), values.mean()
    A = G - Gm
    h = (A * (values - vm)).sum(-1) / (A * A).sum(-1)
    off = vm - h * Gm[..., 0]
    return h, off, ((h[..., None] * G + off[..., None] - values) ** 2).mean(-1)


def _refine(theta, values, mode, n, k, phi, iters: int = 8):
    """Gauss-Newton on (k, phi) of the variable-projection residual, k kept in K_RANGE."""
    step = 1e-6

    def resid(kk, pp):
        """(R, N) residuals at the R rows of ``kk`` and ``pp`` (R, 1)."""
        G = sawtooth(kk, n * (theta + pp))
        h, off, _ = _linear_part(G, values, mode)
        base = off if mode == "offset" else -h / 2
        return h[:, None] * G + base[:, None] - values

    for _ in range(iters):
        # the residual and its steps in k and in phi, in one evaluation
        r, rk, rp = resid(np.array([[k], [k + step], [k]]), np.array([[phi], [phi], [phi + step]]))
        J = np.column_stack([(rk - r) / step, (rp - r) / step])
        dx, *_ = np.linalg.lstsq(J, -r, rcond=None)
        k, phi = float(np.clip(k + dx[0], *K_RANGE)), phi + dx[1]
        if np.abs(dx).max() < 1e-12:
            break
    return k, phi
