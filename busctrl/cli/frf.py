"""``busctrl frf``: seat displacement amplitude under the paper's harmonic road."""

from __future__ import annotations

import argparse
import math

import numpy as np

from busctrl.analysis.frequency import HARMONIC_AMPLITUDE, seat_displacement_amplitude
from busctrl.analysis.modes import modal_analysis
from busctrl.cli._common import (
    add_absorbers_argument,
    add_json_argument,
    add_params_argument,
    add_plot_argument,
    add_undamped_argument,
    bus_for,
    check_stable_vehicle,
    load_params,
    parse_omega,
    print_json,
)
from busctrl.design.paper import resonance_grid
from busctrl.errors import ParameterError
from busctrl.plots.frequency import plot_seat_amplitude
from busctrl.road.profiles import PAPER_SPEED


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "frf", help="seat displacement amplitude under the harmonic road",
        description="Seat displacement amplitude [m] under the paper's harmonic road: 2 cm at every wheel, "
                    "left and right in phase, each axle delayed by its distance behind the front axle over the "
                    "speed (80 km/h by default).")
    parser.add_argument("--omega", required=True, metavar="LIST|START:STOP:STEP",
                        help="frequencies, e.g. 1,2,5 or 0:30:0.01 (rad/s; Hz with --hz)")
    parser.add_argument("--hz", action="store_true", help="--omega is in Hz (and so is the plot's axis)")
    add_undamped_argument(parser)
    add_absorbers_argument(parser)
    add_params_argument(parser)
    parser.add_argument("--speed-kmh", type=float, default=PAPER_SPEED * 3.6,
                        help=f"forward speed [km/h], which sets the axles' delays (default {PAPER_SPEED * 3.6:g})")
    add_plot_argument(parser, help="save a plot of the amplitudes")
    add_json_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    omega = parse_omega(args.omega, hz=args.hz)
    speed = args.speed_kmh / 3.6
    if not (math.isfinite(speed) and speed > 0):
        raise ParameterError(f"--speed-kmh {args.speed_kmh!r} km/h: must be a positive finite number")
    bus = bus_for(args, load_params(args))
    check_stable_vehicle(bus)
    amp = seat_displacement_amplitude(bus, omega, speed=speed, amplitude=HARMONIC_AMPLITUDE)
    peaks = _peaks(omega, bus, speed=speed)
    if args.plot:
        label = ("undamped" if args.undamped else "damped") + (", with absorbers" if bus.absorbers else "")
        fig = plot_seat_amplitude(omega, {label: amp}, hz=args.hz,
                                  natural_frequencies=modal_analysis(bus).omega_rad_s,
                                  title=f"Seat displacement amplitude, 2 cm harmonic road, {args.speed_kmh:g} km/h")
        fig.savefig(args.plot, dpi=120)
    if args.json:
        print_json({"omega_rad_s": omega, "seats": {s: {"displacement_m": a} for s, a in amp.items()},
                    "peaks": peaks})
    else:
        unit = "f [Hz]" if args.hz else "omega [rad/s]"
        print(f"{unit:>14}  " + "  ".join(f"{s + ' [m]':>12}" for s in amp))
        scale = 1 / (2 * 3.141592653589793) if args.hz else 1.0
        for i, w in enumerate(omega):
            print(f"{w * scale:>14.4f}  " + "  ".join(f"{a[i]:>12.5g}" for a in amp.values()))
        lo, hi = float(omega.min()), float(omega.max())
        print(f"peaks between {lo:g} and {hi:g} rad/s (on a grid through every resonance, not only the rows above):")
        for seat, pk in peaks.items():
            print(f"  {seat}: {pk['displacement_m']:.4g} m at {pk['omega_rad_s']:.3f} rad/s "
                  f"({pk['omega_rad_s'] / (2 * math.pi):.3f} Hz)")
        if args.plot:
            print(f"wrote {args.plot}")
    return 0


def _peaks(omega, bus, *, speed: float) -> dict[str, dict[str, float]]:
    """Each seat's largest amplitude within the range of ``omega`` [rad/s], on a pole-resolving grid."""
    lo, hi = float(omega.min()), float(omega.max())
    poles = modal_analysis(bus).poles
    fine = np.union1d(omega, resonance_grid(poles, (lo, hi))) if hi > lo else omega
    amp = seat_displacement_amplitude(bus, fine, speed=speed, amplitude=HARMONIC_AMPLITUDE)
    return {seat: dict(zip(("displacement_m", "omega_rad_s"), amp.peak(seat), strict=True)) for seat in amp}
