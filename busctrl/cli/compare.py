"""``busctrl compare``: passive, absorber, semi-active, LQR and LQG seats on the same roads."""

from __future__ import annotations

import argparse

from busctrl.cli._common import add_json_argument, print_json
from busctrl.errors import ParameterError
from busctrl.parameters import SEAT_NAMES, check_seat_name

__all__ = ["register"]


def _seats(text: str) -> tuple[str, ...]:
    seats = tuple(s.strip() for s in text.split(",") if s.strip())
    if not seats:
        raise ParameterError(f"--seats {text!r}: expected a comma-separated list of {', '.join(SEAT_NAMES)}")
    for s in seats:
        check_seat_name(s)
    return seats


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "compare", help="compare seat strategies (passive ... LQG) on the same roads",
        description="Per seat and strategy: Wk-weighted RMS acceleration, RMS acceleration, travel RMS, "
                    "actuator force RMS, mean absorbed power and VDV. Linear strategies by covariance, "
                    "semi-active by simulation on the same synthesized roads (VDV always by simulation).")
    p.add_argument("--seats", default=",".join(SEAT_NAMES), metavar="driver,p1,p2",
                   help="seats that get the devices/actuators and are reported (default: all)")
    p.add_argument("--seeds", type=int, default=3, metavar="N", help="number of road realisations (default 3)")
    p.add_argument("--duration", type=float, default=16.0, metavar="S", help="record length [s] (default 16)")
    p.add_argument("--strategies", default=None, metavar="LIST",
                   help="comma-separated subset of the strategies (default: all but semi_active_absorber)")
    p.add_argument("--plot", metavar="FILE.png", default=None, help="save PSDs and time histories")
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from busctrl.controllers.compare import format_table, plot_comparison
    from busctrl.controllers.strategies import compare_strategies

    seats = _seats(args.seats)
    if args.seeds < 1:
        raise ParameterError(f"--seeds {args.seeds}: need at least 1")
    if not args.duration > 4.0:
        raise ParameterError(f"--duration {args.duration} s: must exceed 4 s (2 s settling are dropped)")
    if args.plot is not None and not args.plot.endswith(".png"):
        raise ParameterError(f"--plot {args.plot!r}: expected a .png file name")
    kw = {}
    if args.strategies is not None:
        kw["strategies"] = tuple(s.strip() for s in args.strategies.split(",") if s.strip())
    comp = compare_strategies(seats, seeds=tuple(range(1, args.seeds + 1)), duration_s=args.duration, **kw)
    if args.plot is not None:
        fig = plot_comparison(comp)
        fig.savefig(args.plot, dpi=110)
    if args.json:
        print_json(comp.as_json())
    else:
        print(format_table(comp))
    return 0
