"""``busctrl compare``: passive, absorber, semi-active, LQR and LQG seats on the same roads."""

from __future__ import annotations

import argparse

from busctrl.cli._common import add_json_argument, add_params_argument, load_params, print_json
from busctrl.errors import ParameterError
from busctrl.vehicle import as_vehicle

__all__ = ["register"]


def _seats(text: str | None, vehicle) -> tuple[str, ...] | None:
    if text is None:
        return None
    seats = tuple(s.strip() for s in text.split(",") if s.strip())
    if not seats:
        raise ParameterError(f"--seats {text!r}: expected a comma-separated list of seats of "
                             f"{vehicle.name!r}: {', '.join(vehicle.seat_names)}")
    return vehicle.check_seats(seats, what="--seats")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "compare", help="compare seat strategies (passive ... LQG) on the same roads",
        description="Per seat and strategy: Wk-weighted RMS acceleration, RMS acceleration, travel RMS, "
                    "actuator force RMS, mean absorbed power and VDV. Linear strategies by covariance, "
                    "semi-active by simulation on the same synthesized roads (VDV always by simulation).")
    add_params_argument(p)
    p.add_argument("--seats", default=None, metavar="SEAT,SEAT",
                   help="seats that get the devices/actuators and are reported (default: every seat of the vehicle)")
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

    vehicle = as_vehicle(load_params(args))
    seats = _seats(args.seats, vehicle)
    if args.seeds < 1:
        raise ParameterError(f"--seeds {args.seeds}: need at least 1")
    if not args.duration > 4.0:
        raise ParameterError(f"--duration {args.duration} s: must exceed 4 s (2 s settling are dropped)")
    if args.plot is not None and not args.plot.endswith(".png"):
        raise ParameterError(f"--plot {args.plot!r}: expected a .png file name")
    strategies = None
    if args.strategies is not None:
        strategies = tuple(s.strip() for s in args.strategies.split(",") if s.strip())
    comp = compare_strategies(seats, vehicle=vehicle, strategies=strategies, seeds=tuple(range(1, args.seeds + 1)),
                              duration_s=args.duration, progress=True)
    if args.plot is not None:
        fig = plot_comparison(comp)
        fig.savefig(args.plot, dpi=110)
    if args.json:
        print_json(comp.as_json())
    else:
        print(format_table(comp))
    return 0
