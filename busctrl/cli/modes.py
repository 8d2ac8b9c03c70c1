"""``busctrl modes``: natural frequencies and dominant degrees of freedom."""

from __future__ import annotations

import argparse

from busctrl.analysis.modes import modal_analysis
from busctrl.cli._common import (
    add_absorbers_argument,
    add_json_argument,
    add_params_argument,
    bus_for,
    load_params,
    print_json,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "modes", help="undamped natural frequencies and mode names",
        description="Undamped natural frequencies [rad/s and Hz] of the bus as configured, with the dominant "
                    "degree of freedom of each mode (largest share of kinetic energy). The paper's Table 4 "
                    "is these frequencies in rad/s (it is labelled Hz in the paper).")
    add_absorbers_argument(parser)
    add_params_argument(parser)
    add_json_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    vehicle = load_params(args)
    modes = modal_analysis(bus_for(args, vehicle))
    if args.json:
        print_json({
            "omega_rad_s": modes.omega_rad_s,
            "f_hz": modes.f_hz,
            "modes": [{"omega_rad_s": w, "f_hz": f, "dominant_dof": d}
                      for w, f, d in zip(modes.omega_rad_s, modes.f_hz, modes.dominant_dof)],
        })
    else:
        print(modes.table())
    return 0
