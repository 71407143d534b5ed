"""The ``cadtoy`` command: check, analyze, synth and build (TOYSPEC.md "Commands").

Exit statuses: 0 done, 2 bad input, 3 no feasible design, 1 any other failure. Bad input is
reported one line per problem on standard error, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import signal
import sys
from collections.abc import Sequence

from cadtoy import __version__
from cadtoy.errors import InfeasibleError, SpecError


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="cadtoy", description="Motion-guided mechanical toy "
                                 "modeling: from a designer's animation to a printable toy.")
    ap.add_argument("--version", action="version", version=f"cadtoy {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    check = sub.add_parser("check", help="validate a toy spec")
    check.add_argument("spec")
    analyze = sub.add_parser("analyze", help="target analysis: periods, primitives, part "
                             "candidates, driving axes")
    analyze.add_argument("spec")
    analyze.add_argument("--json", action="store_true", help="print JSON instead of a table")
    synth = sub.add_parser("synth", help="synthesize the mechanism (and its CAD)")
    synth.add_argument("spec")
    synth.add_argument("--out", help="output folder (default out/<name>)")
    synth.add_argument("--seed", type=int, help="random seed (default options.seed)")
    synth.add_argument("--iterations", type=int, help="annealing iterations "
                       "(default options.iterations)")
    synth.add_argument("--no-cad", action="store_true", help="skip CAD and mesh outputs")
    synth.add_argument("--jobs", type=int, default=1, help="seeded restarts run in processes")
    synth.add_argument("--from", dest="start", help="start from a previous mechanism.json")
    build = sub.add_parser("build", help="CAD again from a mechanism.json, without synthesis")
    build.add_argument("mechanism")
    build.add_argument("--out", help="output folder (default: the mechanism's folder)")
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        _import_holding_interrupts("trimesh")
        return _COMMANDS[args.command](args)
    except SpecError as exc:
        for line in exc.problems:
            print(line, file=sys.stderr)
        return 2
    except InfeasibleError as exc:
        print(f"cadtoy: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("cadtoy: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # the last line of defence: one line, no traceback
        if os.environ.get("CADTOY_DEBUG"):
            raise
        print(f"cadtoy: internal error: {type(exc).__name__}: {exc} "
              "(set CADTOY_DEBUG=1 for a traceback)", file=sys.stderr)
        return 1


def _import_holding_interrupts(name: str) -> None:
    """Import ``name`` with SIGINT noted, not raised, until it is done: trimesh's optional
    imports catch BaseException, so a Ctrl-C (or a supervisor's SIGINT) arriving during them
    was swallowed and the run went on; noted, it is raised as soon as the import ends."""
    if name in sys.modules or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        importlib.import_module(name)  # (ignored or handled otherwise: nothing to keep)
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda *_: caught.append(True))
    try:
        importlib.import_module(name)
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _load(path: str):
    from cadtoy.spec import load_toy

    toy = load_toy(path)
    for w in toy.warnings:
        print(f"warning: {w}", file=sys.stderr)
    return toy


def _check(args: argparse.Namespace) -> int:
    toy = _load(args.spec)
    print(f"{args.spec}: ok: {toy.name}, {len(toy.components)} components, "
          f"{len(toy.handles)} handles, {toy.frames} frames")
    return 0


def _analyze(args: argparse.Namespace) -> int:
    from cadtoy.analysis import analyze_toy
    from cadtoy.analysis.report import format_table, to_json

    analysis = analyze_toy(_load(args.spec))
    if args.json:
        print(json.dumps(to_json(analysis), indent=2))
    else:
        print(format_table(analysis))
    return 0


def _synth(args: argparse.Namespace) -> int:
    from pathlib import Path

    toy = _load(args.spec)
    out = Path(args.out or f"out/{toy.name}")
    _check_out(out)
    problems = [f"--{k}: must be >= {lo}, got {v}" for k, v, lo in
                (("seed", args.seed, 0), ("iterations", args.iterations, 0), ("jobs", args.jobs, 1))
                if v is not None and v < lo]
    if problems:
        raise SpecError(problems)
    from cadtoy.synthesis.run import run_synth

    start = Path(args.start) if args.start else None
    if start is not None and not start.is_file():
        raise SpecError([f"--from: {start}: file not found"])
    return run_synth(toy, out, args.seed, args.iterations, args.no_cad, args.jobs, start)


def _check_out(out) -> None:
    """check_out_dir, then a probe: a folder created and removed at once where the output's
    temporary folder will go. check_out_dir reads permission bits, which root ignores; the
    probe also refuses /proc and read-only mounts. Exit 2, before any work."""
    import tempfile

    from cadtoy.synthesis.outputs import check_out_dir

    try:
        check_out_dir(out)
        probe = out.resolve().parent
        while not probe.exists():
            probe = probe.parent
    except (OSError, ValueError) as exc:  # a name too long, an embedded NUL
        raise SpecError([f"--out: cannot use {out}: {getattr(exc, 'strerror', None) or exc}"]
                        ) from None
    try:
        tempfile.TemporaryDirectory(prefix=".cadtoy-probe-", dir=probe).cleanup()
    except OSError as exc:
        raise SpecError([f"--out: cannot create {out}: {probe} is not a writable folder "
                         f"({exc.strerror or type(exc).__name__})"]) from None


def _build(args: argparse.Namespace) -> int:
    """CAD from a mechanism.json: find its spec (``spec_path``, else by name), re-simulate,
    write assembly.step, stl/, toy.3mf, preview.gif and report.json "cad" into --out (default:
    the mechanism's folder) atomically. Exit 2 for a bad mechanism file; failed CAD checks
    are warnings (as in ``synth``): they are listed in report.json "cad"."""
    from pathlib import Path

    mechanism = Path(args.mechanism)
    if not mechanism.is_file():
        raise SpecError([f"{mechanism}: no such mechanism file"])
    out = Path(args.out) if args.out else mechanism.resolve().parent
    _check_out(out)
    from cadtoy.cad.rebuild import build

    cad, folder = build(mechanism, out)
    checks = cad["checks"]
    print(f"{folder}: {cad['solids']} solids ({cad['printable']} printable) in "
          f"{cad['seconds']['total']:.1f} s; checks {'ok' if cad['ok'] else 'failed'}")
    for name in checks["failures"]:
        print(f"warning: CAD check {name} failed (see report.json cad.checks.{name})",
              file=sys.stderr)
    for name, size in checks["bed"].get("too_big", {}).items():
        print(f"warning: {name} ({size[0]:.0f} x {size[1]:.0f} mm) does not fit the bed",
              file=sys.stderr)
    return 0


_COMMANDS = {"check": _check, "analyze": _analyze, "synth": _synth, "build": _build}

if __name__ == "__main__":
    sys.exit(main())
