"""``cadtoy build``: the CAD again from a mechanism.json, without synthesis.

The mechanism file names its toy spec (``spec_path``, absolute or relative to the file); older
files only hold the toy's name, so the spec is then looked for beside the file and in the
bundled examples. The toy is decomposed as the synthesis left it (``decompose``) and the design
re-simulated with the synthesis' own evaluator, so the CAD sees the same motions. Nothing here
imports build123d: ``build_outputs`` does, when it is called.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from cadtoy.errors import SpecError


def spec_candidates(mechanism: Path, data: dict) -> list[Path]:
    """Where the toy spec of a mechanism file may be, best first."""
    folder = mechanism.resolve().parent
    out = []
    if isinstance(data.get("spec_path"), str):
        p = Path(data["spec_path"])
        out.append(p if p.is_absolute() else folder / p)
    name = data.get("spec")
    if isinstance(name, str) and name:
        root = Path(__file__).resolve().parents[2]
        out += [folder / "toy.yaml", folder / f"{name}.yaml", folder.parent / f"{name}.yaml",
                Path.cwd() / "examples" / name / "toy.yaml", root / "examples" / name / "toy.yaml"]
    return out


def load(mechanism) -> tuple:
    """(toy, design, evaluation) of a mechanism file; SpecError (exit 2) for a bad file."""
    from cadtoy.kinematics import decompose
    from cadtoy.spec import load_toy
    from cadtoy.synthesis import mechanism_file
    from cadtoy.synthesis.evaluate import Evaluator, ignored_pairs

    mechanism = Path(mechanism)
    design, data = mechanism_file.read(mechanism)
    if not design.parts or not design.axes:
        raise SpecError([f"{mechanism}: parts: the mechanism has no parts or no axes"])
    spec = next((p for p in spec_candidates(mechanism, data) if p.is_file()), None)
    if spec is None:
        raise SpecError([f"{mechanism}: spec_path: cannot find the toy spec "
                         f"{data.get('spec_path') or data.get('spec')!r} (give spec_path, "
                         "absolute or relative to the mechanism file)"])
    toy = load_toy(spec)
    if toy.name != data.get("spec"):
        raise SpecError([f"{mechanism}: spec: the mechanism is for {data.get('spec')!r} but "
                         f"{spec} is {toy.name!r}"])
    decomposed = data.get("decompose", [])
    if not isinstance(decomposed, list):
        raise SpecError([f"{mechanism}: decompose: expected a list of component names"])
    try:
        for name in decomposed:
            toy = decompose(toy, name).toy
        components = {c.name for c in toy.components}
        for i, p in enumerate(design.parts):
            if p.drives is not None and p.drives not in components:
                raise SpecError([f"{mechanism}: parts[{i}].drives: unknown component "
                                 f"{p.drives!r}"])
            for field in ("axis", "to_axis"):
                value = getattr(p, field)
                if value is not None and value not in {a.name for a in design.axes}:
                    raise SpecError([f"{mechanism}: parts[{i}].{field}: unknown axis {value!r}"])
        evaluator = Evaluator(toy, {a.name: a.position for a in design.axes},
                              ignored_pairs(toy, design))
        evaluation = evaluator.evaluate(design)
    except (KeyError, ValueError) as exc:
        raise SpecError([f"{mechanism}: does not fit {spec} ({type(exc).__name__}: {exc})"]
                        ) from None
    if evaluation.sim is None:
        raise SpecError([f"{mechanism}: parts: {'; '.join(evaluation.problems)}"])
    return toy, design, evaluation


def build(mechanism, out=None) -> tuple[dict, Path]:
    """Load, re-simulate and write the CAD outputs into ``out`` (default: the mechanism's
    folder) atomically; an existing folder's other files are kept. Returns (cad dict, out)."""
    import json

    from cadtoy.cad import build_outputs
    from cadtoy.synthesis.outputs import atomic_folder, write_json

    mechanism = Path(mechanism)
    toy, design, evaluation = load(mechanism)
    out = Path(out) if out is not None else mechanism.resolve().parent
    with atomic_folder(out) as tmp:
        if out.is_dir():
            for item in out.iterdir():
                target = tmp / item.name
                if item.name in ("stl",) or item.name.startswith("."):
                    continue
                if item.is_dir():
                    shutil.copytree(item, target)
                else:
                    shutil.copy2(item, target)
        if not (tmp / "mechanism.json").exists():
            shutil.copy2(mechanism, tmp / "mechanism.json")
        cad = build_outputs(toy, design, evaluation.sim, tmp)
        report = tmp / "report.json"
        data = json.loads(report.read_text()) if report.exists() else {
            "spec": toy.name, "collisions": evaluation.collisions,
            "feasible": evaluation.feasible}
        data["cad"] = cad
        seconds = data.setdefault("seconds", {})
        if isinstance(seconds, dict):
            seconds["cad"] = cad["seconds"]["total"]
        write_json(report, data)
    return cad, out
