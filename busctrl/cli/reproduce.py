"""``busctrl reproduce``: regenerate the paper's tables and figures into one report folder.

Exit status (:data:`EXIT_STATUS`, also in ``busctrl reproduce --help``):

- 0: the report was written, complete;
- 1: the report was written, but some sections could not be computed: each says why in
  its place, and stderr has one line per section (``busctrl reproduce: section 'X' could
  not be computed: REASON; the other sections were written to DIR``);
- 2: a usage error or a refused argument (a bad ``--seed``, ``--jobs`` or ``--params``,
  an ``--out`` that is not an earlier report): nothing was written;
- 130: interrupted (Ctrl-C); 143: stopped by ``SIGTERM``. Nothing was written, and an
  earlier report at ``--out`` is left untouched.
"""

from __future__ import annotations

import argparse
import sys
import textwrap

from busctrl.cli._common import add_json_argument, add_params_argument, load_params, print_json
from busctrl.errors import ParameterError
from busctrl.model.parameters import BusParameters
from busctrl.parallel import SIGTERM_EXIT_STATUS
from busctrl.report import build as report_build  # its build_report looked up at each run (tests replace it)

__all__ = ["EXIT_STATUS", "register", "run"]

#: Exit statuses of ``busctrl reproduce`` and what they mean (shown at the end of ``--help``).
EXIT_STATUS: dict[int, str] = {
    0: "the report was written, complete",
    1: "the report was written, but some sections could not be computed (each says why in the report, and "
       "stderr names them)",
    2: "usage error or refused argument (e.g. --out is not an earlier report): nothing written",
    130: "interrupted (Ctrl-C): nothing written",
    SIGTERM_EXIT_STATUS: "stopped by SIGTERM: nothing written",
}


def register(subparsers: argparse._SubParsersAction) -> None:
    description = (
        "Write the paper's Table 4, Figures 4-13, eq. 24 beside the reproduced optimum, tables of peak and RMS "
        "seat response with and without absorbers, the errata, and the sections beyond the paper, as PNG files "
        "plus report.md and a self-contained report.html. The folder is written to a temporary place first and "
        "moved into position only when every section has run; an existing folder is replaced only if it is an "
        "earlier busctrl report holding no file it did not write. A section that cannot be computed does not "
        "stop the others: the report says in its place why, stderr names it, and the exit status is 1. SIGTERM "
        "stops it cleanly (exit status 143), leaving no temporary folder or process behind.")
    epilog = "exit status:\n" + "\n".join(
        textwrap.fill(text, 79, initial_indent=f"  {code:<5}", subsequent_indent=" " * 7)
        for code, text in EXIT_STATUS.items())
    parser = subparsers.add_parser(
        "reproduce", help="regenerate every table and figure of the paper into a report folder",
        description=textwrap.fill(description, 79), epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter)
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
    """Build the report; return the exit status (:data:`EXIT_STATUS`).

    Every section that could not be computed is one line on stderr; the report is written
    all the same, and the status is then 1.
    """
    # every argument is checked before any work (a bad one is one line and exit status 2, from busctrl.cli.main)
    if args.seed < 0:
        raise ParameterError(f"--seed = {args.seed}: must be a whole number >= 0")
    if args.jobs is not None and args.jobs < 1:
        raise ParameterError(f"--jobs = {args.jobs}: must be a whole number >= 1")
    params = BusParameters.from_vehicle(load_params(args))
    try:
        result = report_build.build_report(args.out, params=params, seed=args.seed,
                                           progress=not args.no_progress, jobs=args.jobs)
    except report_build.ReportStopped:
        print("busctrl reproduce: stopped by SIGTERM; no report written", file=sys.stderr)
        return SIGTERM_EXIT_STATUS
    if args.json:  # a short summary of what was written (every number is in numbers.json)
        print_json({"out": str(result.path), "report_html": str(result.path / "report.html"),
                    "report_md": str(result.path / "report.md"), "numbers_json": str(result.path / "numbers.json"),
                    "figures": list(result.figures), "seconds": round(result.seconds, 3),
                    "not_computed": dict(result.not_computed)})
    else:
        print(f"wrote {result.path / 'report.html'} and report.md with {len(result.figures)} figures "
              f"in {result.seconds:.1f} s" + (f"; {len(result.not_computed)} section(s) could not be computed"
                                                if result.not_computed else ""))
    sys.stdout.flush()
    for name, reason in result.not_computed.items():
        print(f"busctrl reproduce: section {name!r} could not be computed: {reason}; the other sections were "
              f"written to {result.path}", file=sys.stderr)
    return 1 if result.not_computed else 0
