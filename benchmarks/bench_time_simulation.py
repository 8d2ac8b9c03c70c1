"""busctrl.analysis.simulation.simulate against control.forced_response: 13-DOF bus, 100 s at 1 kHz.

Both integrate the same sampled inputs (the paper's random road under all four wheels,
linear between samples) for every output of ``build_bus(absorbers=PAPER_ABSORBERS)``.
``max_rel_diff`` is the largest difference of any output relative to that output's peak.
"""

from __future__ import annotations

import control as ct
import numpy as np
from _timing import best_time

from busctrl import PAPER_ABSORBERS, BusParameters, build_bus
from busctrl.analysis.simulation import simulate
from busctrl.road.profiles import paper_road, synthesize

NAME = "time_simulation"


def run() -> dict:
    params = BusParameters()
    bus = build_bus(params, PAPER_ABSORBERS)
    t = np.arange(100_001) * 1e-3  # 100 s at 1 kHz
    profile = synthesize(paper_road(), t, vehicle=params, rng=2026)
    simulate(bus, profile)  # warm-up (eigen-decomposition caches, thread pool)
    t_fast, fast = best_time(lambda: simulate(bus, profile), repeat=7)
    u = np.asarray(fast.inputs)
    t_ref, ref = best_time(lambda: ct.forced_response(bus, t, u), repeat=3)
    y_fast, y_ref = np.asarray(fast.outputs), np.asarray(ref.outputs)
    peak = np.max(np.abs(y_ref), axis=1)
    rel = np.max(np.abs(y_fast - y_ref), axis=1) / peak
    # the everyday call: the nine seat outputs (z, a, travel) only
    seats = [f"{q}_{s}" for s in ("driver", "p1", "p2") for q in ("z", "a", "travel")]
    t_seats, _ = best_time(lambda: simulate(bus, profile, outputs=seats), repeat=7)
    return {
        "ratio": t_ref / t_fast,
        "baseline": f"control.forced_response, 13-DOF bus, all {bus.noutputs} outputs, 100 s at 1 kHz",
        "max_rel_diff": float(np.max(rel)),
        "seconds": t_fast,
        "baseline_seconds": t_ref,
        "ratio_seat_outputs": t_ref / t_seats,
    }
