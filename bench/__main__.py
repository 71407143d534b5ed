"""``make bench``: run every benchmark module and print one table per module."""

from __future__ import annotations

import importlib
import sys
import time

MODULES = [
    ("mechanisms", "handle() per part type, 100 frames", "us"),
    ("kinematics", "feature-chain IK", "ms"),
    ("synthesis", "synthesis per example", "s"),
    ("cad", "CAD per toy", "s"),
    ("scaling", "synthesis time against toy size", "s"),
]


def main(argv: list[str]) -> int:
    wanted = set(argv) or {m for m, *_ in MODULES}
    for name, title, unit in MODULES:
        if name not in wanted:
            continue
        try:
            module = importlib.import_module(f"bench.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"bench.{name}":
                raise
            print(f"\n## {title}: not built yet\n")
            continue
        start = time.perf_counter()
        rows = module.run()
        print(f"\n## {title} ({time.perf_counter() - start:.1f} s)\n")
        if rows and isinstance(rows[0], dict):
            _print_dicts(rows)
        else:
            width = max(len(r[0]) for r in rows)
            print(f"| {'case':<{width}} | {unit:>10} |\n|{'-' * (width + 2)}|{'-' * 12}|")
            for label, value in rows:
                print(f"| {label:<{width}} | {value:>10.2f} |")
    return 0


def _print_dicts(rows: list[dict]) -> None:
    keys = list(rows[0])
    cells = [[_fmt(r.get(k)) for k in keys] for r in rows]
    widths = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
    print("| " + " | ".join(k.ljust(w) for k, w in zip(keys, widths, strict=True)) + " |")
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for c in cells:
        print("| " + " | ".join(v.ljust(w) for v, w in zip(c, widths, strict=True)) + " |")


def _fmt(v) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
