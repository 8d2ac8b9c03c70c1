"""The ``busctrl`` command line.

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``.
Subcommand modules are discovered automatically, in alphabetical order.

Options shared by several subcommands are added and read by :mod:`busctrl.cli._common`.

Errors in user input (:class:`~busctrl.ParameterError`, unreadable files, bad
arguments) end the program with exit status 2 and one line on stderr, never a traceback.

Every module here imports what it uses at its top, and none inside a function: importing
``busctrl.cli`` runs ``import busctrl`` first, which loads the model, the roads, the
analyses, the designs, the controllers, python-control, SciPy and pyplot (nearly all of the
start-up time), and what it leaves (``busctrl.plots``, ``busctrl.report``, tqdm) costs under
0.1 s more. Plotting commands select the file backend (``matplotlib.use("Agg")``) only when
they draw.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import warnings
from collections.abc import Sequence

from busctrl import __version__
from busctrl.errors import ParameterError

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line on stderr and exit status 2.

    Abbreviated options (``--dur`` for ``--duration``) are refused: an abbreviation that
    matches today may match two options tomorrow, or silently the wrong one.
    """

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every discovered subcommand."""
    parser = _Parser(prog="busctrl", description="Ride-vibration analysis and control of an intercity bus.",
                     epilog="Run 'busctrl COMMAND --help' for a command's options.")
    parser.add_argument("--version", action="version", version=f"busctrl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    package = importlib.import_module(__name__)
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        if hasattr(module, "register"):
            module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    as_program, argv = argv is None, (sys.argv[1:] if argv is None else list(argv))
    if sys.stdout is None:  # started with stdout closed (`busctrl modes >&-`): every answer would be lost
        print("busctrl: error: standard output is closed; nothing could be printed", file=sys.stderr)
        return 2
    if not argv:  # bare `busctrl`: the usage line and the commands, on stderr (a usage error)
        parser.print_help(sys.stderr)
        return 2
    args = parser.parse_args(argv)
    status = _run(args)
    if as_program and status == 130:  # interrupted, its outputs written: skip seconds of interpreter teardown
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    return status


def _run(args: argparse.Namespace) -> int:
    """``args.func(args)``, with user errors as one line and exit status 2, warnings as one line each."""

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        print(f"busctrl {args.command}: warning: {message}", file=sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.showwarning = show
            return int(args.func(args) or 0)
    except BrokenPipeError:  # e.g. `busctrl frf ... | head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (ParameterError, ValueError, OSError) as exc:
        print(f"busctrl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError:  # a size no estimate caught (busctrl.limits checks the known ones first)
        print(f"busctrl {args.command}: error: not enough memory for this request; ask for a shorter record, "
              "fewer frequencies or fewer points", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"busctrl {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
