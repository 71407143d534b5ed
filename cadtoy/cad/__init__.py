"""The CAD assembly layer: a synthesized design -> build123d solids -> STEP, STL, 3MF and a GIF
preview, with the fabrication and kinematic-agreement checks (docs/cad.md, "Assembly").

This is the only package of cadtoy that imports build123d, and it does so lazily: importing
``cadtoy.cad`` is instant; ``build_outputs`` imports the kernel (seconds) when it is called.
"""

from __future__ import annotations

__all__ = ["build_assembly", "build_outputs"]


def build_outputs(toy, design, sim, folder) -> dict:
    """Build every solid of ``design`` for ``toy`` at frame 0, write ``assembly.step``,
    ``stl/<part>.stl``, ``toy.3mf`` and ``preview.gif`` into ``folder`` and return the checks
    (a plain dict for report.json "cad"). ``sim`` is the design's ``Simulation``."""
    from cadtoy.cad.build import build_outputs as _build_outputs

    return _build_outputs(toy, design, sim, folder)


def build_assembly(toy, design, sim):
    """Every solid of the toy posed per frame, without writing files: (``Assembly``, the
    build context, the check meshes by solid name, the parts that could not be built)."""
    from cadtoy.cad.build import build_assembly as _build_assembly

    return _build_assembly(toy, design, sim)
