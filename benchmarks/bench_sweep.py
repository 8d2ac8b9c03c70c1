"""A comfort sweep of the paper's bus (2040 points) against calling the public seat_rms once per point.

The sweep: the paper's bus with its absorbers, 5 speeds × 4 roads × 102 vehicles (the nominal one
and 101 Latin-hypercube samples of 6 parameters), every seat's four statistics. It is timed with
local worker processes (as many as CPUs) and serially.

Baseline: ``busctrl.seat_rms(Bus(vehicle, absorbers), road)`` (spectral) for each point. It takes
about 0.1-0.2 s a point, so it is timed on 24 points spread over the grid and extrapolated per
point to the whole sweep.

Accuracy: ``max_rel_diff`` compares the sweep, on those 24 points, with the same integration done
the obvious way: the bus built by ``build_bus`` (``control.interconnect``), the public
``response_psd`` on the same grid (``frequency_grid(bus, band, density=4)``) and the trapezoidal
rule. ``seat_rms_max_rel_diff`` is the difference from seat_rms itself, which stops refining once
every variance changes by less than 0.1 %.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from busctrl import PAPER_ABSORBERS, Bus, build_bus, paper_bus, seat_rms
from busctrl.analysis.bodyseat import STATISTICS
from busctrl.analysis.psd import response_psd
from busctrl.analysis.quadrature import frequency_grid
from busctrl.analysis.seatrms import SEAT_STATISTICS
from busctrl.analysis.sweep import comfort_sweep
from busctrl.analysis.sweepgrid import DEFAULT_DENSITY, make_sweep_road

NAME = "sweep"

_GRID = dict(speeds_kmh=[40, 60, 80, 100, 120], roads=["johannesson", "iso-A", "iso-B", "iso-C"], loads=["full"],
             vary="body.mass=0.1,body.pitch_inertia=0.2,axles.*.suspension_damping=0.2,seats.p1.damping=0.3,"
                  "seats.p2.stiffness=0.2",
             samples=101, seed=2026)
_SUBSET = 24


def _obvious(vehicle, road):
    """The four statistics of every seat: build_bus, response_psd on the sweep's grid, trapezoid."""
    bus = build_bus(vehicle, PAPER_ABSORBERS)
    f = frequency_grid(bus, road.band_hz, density=DEFAULT_DENSITY)
    seats = vehicle.seat_names
    outputs = [f"{SEAT_STATISTICS[k]}_{s}" for s in seats for k in STATISTICS]
    rms = np.sqrt(np.trapezoid(response_psd(bus, f, outputs, road), f, axis=1))
    return rms.reshape(len(seats), len(STATISTICS))


def run() -> dict:
    nominal = paper_bus()
    start = time.perf_counter()
    local = comfort_sweep(Bus(nominal, PAPER_ABSORBERS), executor="local", **_GRID)
    t_local = time.perf_counter() - start
    start = time.perf_counter()
    serial = comfort_sweep(Bus(nominal, PAPER_ABSORBERS), executor="serial", **_GRID)
    t_serial = time.perf_counter() - start
    n_points = local.n_points
    rows = local.rows
    n_seats = len(local.seats)
    ours = rows[list(STATISTICS)].to_numpy().reshape(n_points, n_seats, len(STATISTICS))
    serial_diff = float(np.max(np.abs(serial.rows[list(STATISTICS)].to_numpy() - rows[list(STATISTICS)].to_numpy())
                               / rows[list(STATISTICS)].to_numpy()))

    picks = np.linspace(0, n_points - 1, _SUBSET).round().astype(int)
    points = []
    for p in picks:
        row = rows.iloc[p * n_seats]
        vehicle = nominal.with_values({k: float(row[k]) for k in local.vary}).with_load(row["load"])
        points.append((p, vehicle, make_sweep_road(row["road"], row["speed_kmh"] / 3.6)))
    start = time.perf_counter()
    reference = [seat_rms(Bus(v, PAPER_ABSORBERS), road) for _, v, road in points]
    t_baseline_point = (time.perf_counter() - start) / len(points)
    worst_obvious, worst_seat_rms = 0.0, 0.0
    for (p, vehicle, road), ref in zip(points, reference):
        obvious = _obvious(vehicle, road)
        worst_obvious = max(worst_obvious, float(np.max(np.abs(ours[p] - obvious) / obvious)))
        ref_table = np.array([[ref[s][k] for k in STATISTICS] for s in local.seats])
        worst_seat_rms = max(worst_seat_rms, float(np.max(np.abs(ours[p] - ref_table) / ref_table)))
    t_baseline = t_baseline_point * n_points
    return {
        "ratio": t_baseline / t_local,
        "baseline": (f"public seat_rms (spectral) once per point, timed on {_SUBSET} points and extrapolated per "
                     "point; max_rel_diff against build_bus + response_psd + trapezoid on the same grid"),
        "max_rel_diff": worst_obvious,
        "seat_rms_max_rel_diff": worst_seat_rms,
        "serial_vs_local_max_rel_diff": serial_diff,
        "points": n_points,
        "workers": os.cpu_count(),
        "points_per_s_local": n_points / t_local,
        "points_per_s_serial": n_points / t_serial,
        "points_per_s_seat_rms": 1.0 / t_baseline_point,
        "ratio_serial": t_baseline / t_serial,
        "sweep_local_s": t_local,
        "sweep_serial_s": t_serial,
        "seat_rms_s_per_point": t_baseline_point,
    }


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run(), indent=2))
