"""``busctrl road``: a random road profile pair (front and rear, left and right) and its PSD (Fig. 4)."""

from __future__ import annotations

import argparse

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from busctrl.cli._common import (
    add_json_argument,
    add_params_argument,
    add_plot_argument,
    add_road_arguments,
    load_params,
    make_road,
    print_json,
    seed_type,
    time_grid,
)
from busctrl.errors import ParameterError
from busctrl.limits import BYTES_PER_HARMONIC, check_memory
from busctrl.plots.road import plot_road_profile, profile_psd
from busctrl.road.profiles import ISO8608Road, JohannessonRoad, synthesize

__all__ = ["register", "run", "road_summary"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "road", help="synthesize a random road profile and compare its PSD with eq. 23 (Fig. 4)",
        description="Random road by eqs 19-22: N harmonics with random phases, independent left and right "
                    "tracks, rear wheels l/V later (exact phase shift). Prints the profile RMS and peaks and "
                    "the model's RMS; --plot draws the profile pair and the PSD against eq. 23.")
    add_road_arguments(parser)
    parser.add_argument("--seed", type=seed_type, default=0, help="random-phase seed (default 0)")
    parser.add_argument("--duration", type=float, default=120.0, metavar="S", help="record length [s] (default 120)")
    parser.add_argument("--sample-rate-hz", type=float, default=1000.0, help="sampling rate [Hz] (default 1000)")
    parser.add_argument("--n-harmonics", type=int, default=2000, help="N in eq. 19 (default 2000)")
    add_params_argument(parser)
    add_plot_argument(parser, help="save the Fig. 4 style plot")
    add_json_argument(parser)
    parser.set_defaults(func=run)


def _road_name(road) -> str:
    if isinstance(road, ISO8608Road):
        return f"iso-{road.road_class}"
    return "johannesson" if isinstance(road, JohannessonRoad) else type(road).__name__


def road_summary(profile) -> dict:
    """Summary numbers of a :class:`~busctrl.road.profiles.RoadProfile` (what ``busctrl road --json`` prints)."""
    road = profile.road
    f, p = profile_psd(profile)
    lo, hi = road.band_hz
    band = (f >= lo) & (f <= hi)
    ratio = p[:, band] / road.psd(f[band])[None, :]
    return {
        "road": _road_name(road),
        "speed_m_s": road.speed,
        "band_hz": list(road.band_hz),
        "n_harmonics": int(profile.f_hz.size),
        "duration_s": float(profile.t[-1] - profile.t[0]),
        "delays_s": dict(profile.delays),
        "model_rms_m": road.rms(),
        "harmonic_rms_m": float(np.sqrt(profile.mean_square_exact())),
        "wheels": {
            w: {"rms_m": float(np.sqrt(np.mean(profile.displacement[i] ** 2))),
                "peak_m": float(np.max(np.abs(profile.displacement[i]))),
                "velocity_rms_m_s": float(np.sqrt(np.mean(profile.velocity[i] ** 2)))}
            for i, w in enumerate(profile.wheels)
        },
        # Welch estimate over eq. 23, averaged over the band's frequency bins, per track (1 = perfect;
        # the arithmetic mean, because the periodogram's log is biased low)
        "psd_ratio_mean": {"left": float(np.mean(ratio[0])), "right": float(np.mean(ratio[1]))},
    }


def run(args: argparse.Namespace) -> int:
    road = make_road(args.road, args.speed_kmh)
    params = load_params(args)
    check_memory(f"--n-harmonics {args.n_harmonics}", args.n_harmonics, BYTES_PER_HARMONIC,
                 hint="2000 harmonics (the default) already resolve the road's PSD")
    t = time_grid(args.duration, args.sample_rate_hz)
    if not args.sample_rate_hz > 2 * road.band_hz[1]:  # sampling: no aliasing of the road's highest frequency
        raise ParameterError(f"--sample-rate-hz {args.sample_rate_hz:g} Hz: must exceed twice the road's upper band "
                             f"edge ({2 * road.band_hz[1]:g} Hz), or the sampled road is aliased")
    profile = synthesize(road, t, vehicle=params, rng=args.seed, n_harmonics=args.n_harmonics)
    summary = road_summary(profile)
    summary["seed"] = args.seed
    if args.plot:
        matplotlib.use("Agg")  # drawn into a file: no display needed
        fig = plot_road_profile(profile)
        fig.savefig(args.plot, dpi=120)
        plt.close(fig)
    if args.json:
        print_json(summary)
        return 0
    print(f"road {summary['road']} at {road.speed * 3.6:g} km/h, band {road.band_hz[0]:g}-{road.band_hz[1]:g} Hz, "
          f"N = {summary['n_harmonics']}, seed {args.seed}, {summary['duration_s']:g} s")
    print(f"model RMS {1e3 * summary['model_rms_m']:.3f} mm; harmonics RMS {1e3 * summary['harmonic_rms_m']:.3f} mm; "
          "axle delays " + ", ".join(f"{w} {d:.4f} s" for w, d in summary["delays_s"].items() if w.endswith("_left")))
    print(f"{'wheel':>12} {'RMS [mm]':>10} {'peak [mm]':>10} {'vel. RMS [m/s]':>15}")
    for w, s in summary["wheels"].items():
        print(f"{w:>12} {1e3 * s['rms_m']:>10.3f} {1e3 * s['peak_m']:>10.3f} {s['velocity_rms_m_s']:>15.4f}")
    g = summary["psd_ratio_mean"]
    print(f"Welch PSD / eq. 23 (mean over the band): left {g['left']:.3f}, right {g['right']:.3f}")
    return 0
