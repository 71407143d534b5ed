"""Parametric build123d templates of cadtoy's mechanical parts, with fabrication tolerances.

Every template is a ``build123d.BasePartObject`` (a ``Part``) built in its own frame (see each
module), sized by a printer profile (``Printer``, the one a toy spec's loader builds). Names are
loaded lazily, so ``import part_templates`` is instant and build123d (4-6 s) is imported by the
first template used. ``part_templates.cq`` wraps the same shapes for CadQuery.
"""

from __future__ import annotations

from part_templates.catalogue import MODULE_OF, resolve

__all__ = sorted(MODULE_OF)


def __getattr__(name: str):
    try:
        return resolve(name)
    except AttributeError:
        raise AttributeError(f"module 'part_templates' has no attribute {name!r}") from None


def __dir__():
    return __all__
