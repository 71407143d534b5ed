"""Benchmarks printed by ``make bench``: each module has ``run() -> list[tuple[str, float]]``."""
