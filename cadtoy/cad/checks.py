"""The checks run on every build, as a plain dict for report.json "cad".

- ``valid``: every solid is a valid OCCT solid with positive volume.
- ``watertight``: every written STL is a closed mesh (trimesh).
- ``bed``: every printable solid, lying flat as exported, fits the printer's bed at some
  rotation about z (``turned``: the parts that fit only off the bed's axes, such as a long
  axle laid diagonally; ``too_big``: the others, which fail the check). Panels larger than the
  bed are already cut into dovetailed pieces, and long axles into coupled lengths.
- ``walls``: the thinnest wall of every printable solid, measured on the mesh (1st percentile
  of the inward ray "shape diameter", as ``part_templates.checks``) and the template's designed
  value, both >= min_wall (- 0.05 mm of tessellation slack).
- ``interference``: the intersection volume of every pair of solids at sampled frames, posed
  by the kinematics, except the pairs meant to touch (cam and follower, pins in their holes and
  slots, gears in mesh, a connector on its component); meshing gears are measured separately
  (``gear_overlap``: their teeth must not interpenetrate either, backlash is cut into them).
- ``kinematics``: the CAD agrees with the kinematics at every frame: each probe (follower on
  cam, pin in slot, rod eye on pin, gear centre distances and apexes, CAD handle on the
  simulated component) within the printer clearance + 0.05 mm.

A check that fails, or cannot be run, is counted in ``failed`` and listed in ``failures``.
"""

from __future__ import annotations

import time

import numpy as np

from part_templates.checks import mesh_wall_thickness

MIN_VOLUME = 0.5  # mm^3: smaller overlaps are tessellation noise
WALL_TOL = 0.05  # mm


def sample_frames(n: int, count: int = 6) -> np.ndarray:
    return np.unique(np.linspace(0, n, count, endpoint=False).astype(int))


def _manifold(V, F):
    import manifold3d

    mesh = manifold3d.Mesh(vert_properties=np.asarray(V, np.float32),
                           tri_verts=np.asarray(F, np.uint32))
    return manifold3d.Manifold(mesh)


def interference(asm, meshes: dict, frames: np.ndarray) -> tuple[dict, dict]:
    """({"a|b": {"volume", "frame"}} worst overlap of pairs not meant to touch, the same for
    meshing gears), mm^3."""
    names = [s.name for s in asm.solids if s.name in meshes]
    solids = {s.name: s for s in asm.solids}
    man, corners = {}, {}
    for n in names:
        V, F = meshes[n]
        man[n] = _manifold(V, F)
        lo, hi = V.min(0), V.max(0)
        corners[n] = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                               for z in (lo[2], hi[2])])
    meshing = {frozenset(p) for p in asm.meshing}
    worst, gears, ignored, checked = {}, {}, {}, 0
    for k, f in enumerate(frames):
        boxes = {}
        for n in names:
            M = solids[n].at([f])[0]
            c = corners[n] @ M[:3, :3].T + M[:3, 3]
            boxes[n] = (c.min(0), c.max(0))
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                pair = frozenset((a, b))
                if pair in asm.touching and pair not in meshing:
                    continue
                if k > 0 and solids[a].pose is None and solids[b].pose is None:
                    continue
                (la, ha), (lb, hb) = boxes[a], boxes[b]
                if np.any(ha < lb) or np.any(hb < la):
                    continue
                checked += 1
                ma = man[a].transform(solids[a].at([f])[0][:3]) if solids[a].pose is not None \
                    else man[a]
                mb = man[b].transform(solids[b].at([f])[0][:3]) if solids[b].pose is not None \
                    else man[b]
                vol = float((ma ^ mb).volume())
                owners = frozenset((solids[a].owner, solids[b].owner))
                target = gears if pair in meshing else (
                    ignored if owners in asm.ignored else worst)
                key = f"{a}|{b}"
                if vol > target.get(key, {"volume": -1})["volume"]:
                    target[key] = {"volume": round(vol, 3), "frame": int(f)}
    clash = {k: v for k, v in worst.items() if v["volume"] > MIN_VOLUME}
    ignored = {k: v for k, v in ignored.items() if v["volume"] > MIN_VOLUME}
    return clash, gears, ignored, checked


def wall_measure(V, F, samples: int = 300, cap: float = 6.0) -> dict:
    """Shape-diameter thickness of a mesh (see part_templates.checks.wall_thickness), mm."""
    import trimesh

    t = mesh_wall_thickness(trimesh.Trimesh(V, F, process=False), samples, 0, cap)
    return {k: round(v, 3) for k, v in t.items()}


def run_checks(asm, meshes: dict, stls: dict, printer, bed: dict | None = None) -> dict:
    """Every check (module docstring) on a built assembly."""
    from part_templates.checks import check_fits_bed, check_valid, check_watertight

    out: dict = {}
    failures: list[str] = []
    seconds: dict[str, float] = {}

    def run(key, fn):
        t = time.perf_counter()
        try:
            out[key] = fn()
        except Exception as exc:  # a check that cannot run is a failed check
            out[key] = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
        seconds[key] = round(time.perf_counter() - t, 3)
        if not out[key].get("ok", False):
            failures.append(key)

    def valid():
        res = check_valid((s.name, s.shape) for s in asm.solids)
        bad = sorted(k for k, v in res.items() if not v)
        return {"ok": not bad, "solids": len(res), "failed": bad}

    def watertight():
        res = check_watertight(stls)
        bad = sorted(k for k, v in res.items() if not v)
        return {"ok": not bad and len(res) == len(asm.printable), "stls": len(res),
                "failed": bad}

    def fits():
        res = bed if bed is not None else check_fits_bed(
            ((s.name, s.shape) for s in asm.printable), printer)
        big = {k: [round(x, 1) for x in v["size"]] for k, v in res.items() if not v["fits"]}
        turned = {k: round(v["angle"], 1) for k, v in res.items()
                  if v["fits"] and v.get("turned")}
        missing = sorted(s.name for s in asm.printable if s.name not in res)
        return {"ok": not big and not missing, "bed": list(printer.bed), "parts": len(res),
                "too_big": big, "turned": turned, "unchecked": missing}

    def walls():
        bad, measured = {}, {}
        for s in asm.printable:
            if s.name not in meshes:
                bad[s.name] = {"error": "no mesh"}
                continue
            m = wall_measure(*meshes[s.name])
            m["designed"] = None if s.wall is None else round(float(s.wall), 3)
            measured[s.name] = m
            limit = printer.min_wall - WALL_TOL
            if m["p01"] < limit or (s.wall is not None and s.wall < limit):
                bad[s.name] = m
        return {"ok": not bad, "min_wall": printer.min_wall, "failed": bad,
                "thinnest": dict(sorted(measured.items(), key=lambda kv: kv[1]["p01"])[:5])}

    def clash():
        frames = sample_frames(asm.frames)
        pairs, gears, ignored, checked = interference(asm, meshes, frames)
        out["gear_overlap"] = {
            "ok": all(v["volume"] <= MIN_VOLUME for v in gears.values()),
            "pairs": gears, "limit_mm3": MIN_VOLUME}
        if not out["gear_overlap"]["ok"]:
            failures.append("gear_overlap")
        return {"ok": not pairs, "frames": frames.tolist(), "pairs": pairs,
                "checked": checked, "meant_to_touch": len(asm.touching),
                "limit_mm3": MIN_VOLUME, "accepted_by_design": ignored,
                "accepted_note": "clashes between the two parts of a decomposed motion (they "
                "share the parent's axis, paper 5.2) or of merged gear systems, which the "
                "synthesis ignores too"}

    def kinematics():
        frames = np.arange(asm.frames)
        probes, bad = {}, []
        for p in asm.probes:
            try:
                v = np.asarray(p.measure(frames), float)
                worst = float(np.max(np.abs(v))) if len(v) else 0.0
                ok = bool(np.all(np.isfinite(v)) and worst <= p.tol)
                probes[p.name] = {"kind": p.kind, "max": round(worst, 4) if np.isfinite(worst)
                                  else "inf", "tol": p.tol, "ok": ok, "what": p.what}
            except Exception as exc:
                probes[p.name] = {"kind": p.kind, "ok": False,
                                  "error": f"{type(exc).__name__}: {exc}"}
            if not probes[p.name]["ok"]:
                bad.append(p.name)
        return {"ok": not bad, "frames": int(asm.frames), "probes": probes, "failed": bad}

    run("valid", valid)
    run("watertight", watertight)
    run("bed", fits)
    run("walls", walls)
    run("interference", clash)
    run("kinematics", kinematics)
    out["seconds"] = seconds
    out["failed"] = len(failures)
    out["failures"] = failures
    out["ok"] = not failures
    return out
