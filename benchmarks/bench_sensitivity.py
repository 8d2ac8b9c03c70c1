"""Sensitivities of a three-axle coach's comfort: the analytic (adjoint) form against finite differences.

busctrl: :func:`busctrl.design.sensitivity.weighted_acceleration_sensitivity`, one batched
solve for the responses and the adjoints, then per parameter only the few matrix rows and
columns it changes. The obvious alternative is central differences of the full-model
a_w (:func:`busctrl.design.sensitivity.finite_difference_sensitivity`: two solves of the
whole M, C, K per parameter), on the same grid and quadrature. Both on 30 parameter paths
of the coach (54 seats), every seat reported; the entry also gives busctrl's seconds for
all of the coach's paths.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import best_time

from busctrl.design.coupling import SpectralEvaluator
from busctrl.design.sensitivity import (
    finite_difference_sensitivity,
    sensitivity_parameters,
    weighted_acceleration_sensitivity,
)
from busctrl.model.vehicle_io import example_vehicle

NAME = "sensitivity"


def run() -> dict:
    coach = example_vehicle("coach-3axle")
    ev = SpectralEvaluator(coach, ports=())
    every = sensitivity_parameters(coach, None)
    paths = list(every[:: max(1, len(every) // 30)][:30])  # body, axles and seats alike

    def analytic():
        return weighted_acceleration_sensitivity(evaluator=ev, parameters=paths)

    def differences():
        return [finite_difference_sensitivity(ev, name) for name in paths]

    t_fast, fast = best_time(analytic, repeat=3)
    t_slow, slow = best_time(differences, repeat=1, min_total=0.0)
    ref = np.array([[row[s] for s in fast.seats] for row in slow])
    scale = np.abs(ref).max()
    diff = float(np.max(np.abs(fast.sensitivity - ref)) / scale)
    start = time.perf_counter()
    weighted_acceleration_sensitivity(evaluator=ev)
    t_all = time.perf_counter() - start
    return {
        "ratio": t_slow / t_fast,
        "baseline": (f"central differences of the full-model a_w (finite_difference_sensitivity), "
                     f"{len(paths)} paths x {len(fast.seats)} seats of the coach, {ev.f_hz.size} frequencies; "
                     f"all {len(every)} paths by busctrl in {t_all:.1f} s"),
        # relative to the largest sensitivity; the differences' own truncation error is ~1e-8
        "max_rel_diff": diff,
        "seconds_all_paths": t_all,
    }
