"""The toy spec (TOYSPEC.md): the typed model and its loader."""

from cadtoy.spec.load import load_toy
from cadtoy.spec.model import Toy

__all__ = ["Toy", "load_toy"]
