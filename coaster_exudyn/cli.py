"""Command line interface: ``coaster-exudyn`` and ``python -m coaster_exudyn``.

Each subcommand lives in its own module of :mod:`coaster_exudyn.commands`
and exposes ``add_parser(subparsers)``; the parser it registers sets
``func(args) -> int``. Modules are discovered, so adding a command means
adding a file.
"""
from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from . import __version__
from .errors import CoasterError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="coaster-exudyn",
        description="Roller coaster train dynamics along spatial tracks (Exudyn).")
    parser.add_argument("--version", action="version",
                        version=f"coaster-exudyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    from . import commands
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        if hasattr(module, "add_parser"):
            module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except CoasterError as exc:
        print(f"coaster-exudyn: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:       # a second Ctrl-C (the first one stops cleanly)
        print("coaster-exudyn: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
