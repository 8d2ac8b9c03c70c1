"""``busctrl simulate``: seat displacement and acceleration on a random road (Figs 5, 12, 13)."""

from __future__ import annotations

import argparse
import math

import control as ct
import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from busctrl.analysis.simulation import seat_statistics, simulate
from busctrl.cli._common import (
    add_absorbers_argument,
    add_json_argument,
    add_params_argument,
    add_plot_argument,
    add_road_arguments,
    add_undamped_argument,
    check_has_seats,
    check_stable_vehicle,
    load_absorbers_for,
    load_params,
    make_road,
    print_json,
    seed_type,
    time_grid,
    warn_outside_linear_range,
)
from busctrl.errors import ParameterError
from busctrl.metrics import MTVV
from busctrl.model.bus import build_bus
from busctrl.plots.road import plot_seat_time_histories
from busctrl.road.profiles import synthesize

__all__ = ["register", "run", "simulate_seats"]

_PROGRESS_SAMPLES = 500_000  # show a progress bar from this record length on
#: Default settling time [s] simulated before the analysed record: the slowest mode of the damped bus,
#: with or without the paper's absorbers, decays by more than e^-10 within it (as for ``rms --method
#: simulation``).
DEFAULT_SETTLE_S = 20.0
_MIN_ANALYSED_SAMPLES = 16


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate", help="seat time histories on a synthesized random road (Figs 5, 12, 13)",
        description="Time simulation of the bus on a random road (eqs 19-23; left and right independent, rear "
                    "wheels l/V later, tyre damping sees the road velocity), by exact discretisation. Prints per "
                    "seat RMS and peak displacement and acceleration, Wk-weighted RMS, VDV, MTVV and the "
                    "ISO 2631-1 comfort label.")
    add_absorbers_argument(parser)
    add_params_argument(parser)
    add_undamped_argument(parser)
    add_road_arguments(parser)
    parser.add_argument("--seed", type=seed_type, default=0, help="random-phase seed (default 0)")
    parser.add_argument("--duration", type=float, default=20.0, metavar="S",
                        help="analysed record length [s] (default 20)")
    parser.add_argument("--sample-rate-hz", type=float, default=1000.0,
                        help="sampling rate [Hz], more than twice the road's upper band edge (default 1000)")
    parser.add_argument("--settle", type=float, default=DEFAULT_SETTLE_S, metavar="S",
                        help="simulate S seconds before the analysed record and leave them out of the statistics "
                             f"and the plot (default {DEFAULT_SETTLE_S:g}; 0 analyses the start from rest)")
    parser.add_argument("--compare", action="store_true",
                        help="also simulate without absorbers on the same road and plot both (Figs 12, 13)")
    add_plot_argument(parser, help="save the seat time histories (the analysed record)")
    add_json_argument(parser)
    parser.set_defaults(func=run)


def simulate_seats(params, absorbers, *, suspension_damping: bool, road, t, seed: int, progress: bool = False):
    """Simulate the seat outputs of one configuration; returns ``(profile, TimeResponseData)``."""
    profile = synthesize(road, t, vehicle=params, rng=seed)
    bus = build_bus(params, absorbers, suspension_damping=suspension_damping)
    outputs = [f"{q}_{s}" for s in bus.vehicle.seat_names for q in ("z", "a", "travel")]
    return profile, simulate(bus, profile, outputs=outputs, progress=progress)


def _after(resp, settle_s: float):
    """The part of a TimeResponseData from ``t0 + settle_s`` on (for the plot)."""
    t = np.asarray(resp.time)
    keep = t >= t[0] + settle_s - 1e-9
    return ct.TimeResponseData(t[keep], np.asarray(resp.outputs)[:, keep], output_labels=resp.output_labels,
                               sysname=resp.sysname, issiso=False)


def run(args: argparse.Namespace) -> int:
    params = load_params(args)
    absorbers = load_absorbers_for(args, params)
    check_has_seats(params, "busctrl simulate")
    road = make_road(args.road, args.speed_kmh)
    if not (math.isfinite(args.settle) and args.settle >= 0):
        raise ParameterError(f"--settle {args.settle!r} s: must be a finite number >= 0")
    nyquist = 2 * road.band_hz[1]
    if not args.sample_rate_hz > nyquist:
        raise ParameterError(f"--sample-rate-hz {args.sample_rate_hz:g} Hz: must exceed twice the road's upper band "
                             f"edge ({nyquist:g} Hz), or the road and the seat response are aliased")
    t = time_grid(args.duration, args.sample_rate_hz, settle_s=args.settle)
    if round(args.duration * args.sample_rate_hz) < _MIN_ANALYSED_SAMPLES:
        raise ParameterError(f"--duration {args.duration:g} s at {args.sample_rate_hz:g} Hz: the analysed record "
                             f"must hold at least {_MIN_ANALYSED_SAMPLES} samples")
    progress = t.size >= _PROGRESS_SAMPLES
    damping = not args.undamped
    check_stable_vehicle(params, absorbers, suspension_damping=damping)
    warn_outside_linear_range(params, absorbers, suspension_damping=damping, road=road)  # the linear model's range
    settle = float(t[round(args.settle * args.sample_rate_hz)])
    _, resp = simulate_seats(params, absorbers, suspension_damping=damping, road=road, t=t, seed=args.seed,
                             progress=progress)
    runs = {("with absorbers" if absorbers else "without absorbers"): resp}
    if args.compare and absorbers:
        _, runs["without absorbers"] = simulate_seats(params, {}, suspension_damping=damping, road=road, t=t,
                                                      seed=args.seed, progress=progress)
    stats = {label: seat_statistics(r, settle_s=settle) for label, r in runs.items()}
    if args.plot:
        matplotlib.use("Agg")  # drawn into a file: no display needed
        fig = plot_seat_time_histories({label: _after(r, settle) for label, r in reversed(list(runs.items()))})
        model = "undamped" if args.undamped else "damped"
        fig.suptitle(f"Seats on the random road ({args.road}, {args.speed_kmh:g} km/h, seed {args.seed}), "
                     f"{model} model", y=1.02)
        fig.savefig(args.plot, dpi=120, bbox_inches="tight")
        plt.close(fig)
    main_label = next(iter(runs))
    if args.json:
        out = {"absorbers": args.absorbers, "undamped": bool(args.undamped), "road": args.road,
               "speed_m_s": road.speed, "seed": args.seed, "duration_s": float(t[-1] - settle),
               "sample_rate_hz": args.sample_rate_hz, "settle_s": settle, "band_hz": list(road.band_hz),
               "seats": stats[main_label]}
        if len(stats) > 1:
            out["seats_without_absorbers"] = stats["without absorbers"]
        print_json(out)
        return 0
    for label, st in stats.items():
        start = f"after {settle:g} s of settling (left out)" if settle else "from rest (start-up transient included)"
        print(f"{label} ({'undamped' if args.undamped else 'damped'} model), {t[-1] - settle:g} s at "
              f"{args.sample_rate_hz:g} Hz {start}, seed {args.seed}:")
        print(f"{'seat':>7} {'z RMS [mm]':>11} {'z peak [mm]':>12} {'a RMS':>8} {'a peak':>8} {'a_w RMS':>8} "
              f"{'VDV':>7} {'MTVV':>7}  comfort (ISO 2631-1)")
        for seat, s in st.items():
            mt = "-" if s[MTVV] is None else f"{s['mtvv_m_s2']:.3f}"
            print(f"{seat:>7} {1e3 * s['displacement_rms_m']:>11.3f} {1e3 * s['displacement_peak_m']:>12.3f} "
                  f"{s['acceleration_rms_m_s2']:>8.3f} {s['acceleration_peak_m_s2']:>8.3f} "
                  f"{s['weighted_acceleration_rms_m_s2']:>8.3f} {s['vdv_m_s1_75']:>7.3f} {mt:>7}  "
                  f"{s['comfort_reaction']}")
    print("accelerations in m/s², VDV in m/s^1.75")
    return 0
