"""The ``foam`` command line: one entry point, subcommands found through entry points.

foammesh never imports the layers above it; ``solvers`` and ``analysis``
register their subcommands in the ``foammesh.commands`` entry-point group and
their benchmarks in ``foammesh.bench``. Each entry point is a function
``register(subparsers)`` adding subparsers with ``set_defaults(func=f)``, where
``f(args)`` returns the exit code.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from importlib.metadata import entry_points
from pathlib import Path

from . import __version__


def _load_group(group: str, subparsers: argparse._SubParsersAction) -> None:
    for ep in sorted(entry_points(group=group), key=lambda e: e.name):
        ep.load()(subparsers)


def build_parser() -> argparse.ArgumentParser:
    """The full ``foam`` parser, with every registered subcommand and benchmark."""
    parser = argparse.ArgumentParser(
        prog="foam", description="Two-dimensional foams: build, simulate, reconstruct, analyse."
    )
    parser.add_argument("--version", action="version", version=f"foammesh {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    bench = sub.add_parser("bench", help="benchmarks; each prints figures, its last line one JSON object")
    bench_sub = bench.add_subparsers(dest="benchmark", metavar="NAME")
    bench.set_defaults(func=lambda args: _usage(bench))
    _load_group("foammesh.bench", bench_sub)
    _load_group("foammesh.commands", sub)
    return parser


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``foam`` with ``argv`` (default: the process arguments); returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        return _usage(parser)
    try:
        return int(args.func(args) or 0)
    except (FileNotFoundError, IsADirectoryError, PermissionError) as e:
        print(f"foam {args.command}: {e.strerror}: {e.filename}", file=sys.stderr)
        return 1
    except ValueError as e:
        # foammesh's own errors are ValueErrors whose message names the element.
        print(f"foam {args.command}: {e}", file=sys.stderr)
        return 1


def register_export(subparsers: argparse._SubParsersAction) -> None:
    """``foam export MESH --vtk [--out FILE]``: a saved mesh to ParaView's .vtu."""
    p = subparsers.add_parser("export", help="convert a saved mesh (.npz) to VTK for ParaView")
    p.add_argument("mesh", type=Path, help="a mesh saved with foammesh.save")
    p.add_argument("--vtk", action="store_true", required=True, help="write a .vtu file")
    p.add_argument("--out", type=Path, default=None, help="output file (default: MESH with .vtu)")
    p.set_defaults(func=_export)


def _export(args: argparse.Namespace) -> int:
    from .io import load
    from .vtk import write_vtk

    mesh = load(args.mesh)
    out = args.out or args.mesh.with_suffix(".vtu")
    write_vtk(mesh, out)
    print(f"wrote {out} ({mesh.n_bubbles} bubbles, {mesh.n_films} films)")
    return 0


if __name__ == "__main__":  # `python -m foammesh.cli ...`, the same as `foam ...`
    sys.exit(main())
