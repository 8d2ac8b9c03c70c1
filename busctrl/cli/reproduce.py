"""``busctrl reproduce``: regenerate the paper's tables and figures into one report folder."""

from __future__ import annotations

import argparse
import signal
import sys
import traceback

from busctrl.cli._common import add_json_argument, add_params_argument, load_params, print_json
from busctrl.errors import ParameterError
from busctrl.model.parameters import BusParameters

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "reproduce", help="regenerate every table and figure of the paper into a report folder",
        description="Write the paper's Table 4, Figures 4-13, eq. 24 beside the reproduced optimum, tables of "
                    "peak and RMS seat response with and without absorbers, the errata, and the sections beyond "
                    "the paper, as PNG files plus report.md and a self-contained report.html. The folder is "
                    "written to a temporary place first and moved into position only when complete; an existing "
                    "folder is replaced only if it is an earlier busctrl report holding no file it did not write. "
                    "SIGTERM stops it cleanly (exit status 143), leaving no temporary folder or process behind.")
    parser.add_argument("--out", metavar="DIR", default="busctrl-report",
                        help="report folder (default: busctrl-report)")
    parser.add_argument("--seed", type=int, default=2024,
                        help="seed of the random road realisations (default 2024)")
    parser.add_argument("--no-progress", action="store_true", help="do not show the progress bar")
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help="worker processes for the report's section groups, each with a single-threaded "
                             "BLAS (default: the CPUs available, at most 4)")
    add_params_argument(parser)
    add_json_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from busctrl.report.build import ReportSectionError, ReportStopped, build_report

    # every argument is checked before any work (a bad one is one line and exit status 2, from busctrl.cli.main)
    if args.seed < 0:
        raise ParameterError(f"--seed = {args.seed}: must be a whole number >= 0")
    if args.jobs is not None and args.jobs < 1:
        raise ParameterError(f"--jobs = {args.jobs}: must be a whole number >= 1")
    params = BusParameters.from_vehicle(load_params(args))
    try:
        result = build_report(args.out, params=params, seed=args.seed, progress=not args.no_progress,
                              jobs=args.jobs)
    except ReportSectionError as exc:
        traceback.print_exception(exc.__cause__ or exc, file=sys.stderr)
        print(f"busctrl reproduce: error: {exc}; no report written", file=sys.stderr)
        return 1
    except ReportStopped:
        print("busctrl reproduce: stopped by SIGTERM; no report written", file=sys.stderr)
        return 128 + signal.SIGTERM
    if args.json:  # a short summary of what was written (every number is in numbers.json)
        print_json({"out": str(result.path), "report_html": str(result.path / "report.html"),
                    "report_md": str(result.path / "report.md"), "numbers_json": str(result.path / "numbers.json"),
                    "figures": list(result.figures), "seconds": round(result.seconds, 3),
                    "not_computed": dict(result.not_computed)})
        return 0
    print(f"wrote {result.path / 'report.html'} and report.md with {len(result.figures)} figures "
          f"in {result.seconds:.1f} s")
    if result.not_computed:
        print(f"{len(result.not_computed)} section(s) could not be computed with these bus parameters "
              f"({', '.join(result.not_computed)}); the report says why")
    return 0
