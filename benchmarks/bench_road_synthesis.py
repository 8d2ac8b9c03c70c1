"""Road synthesis by FFT (chirp-z) against the direct cosine sum of eq. 19.

The paper's road (eq. 23), N = 2000 harmonics, 2^17 samples at 1 kHz, both tracks and
rear wheels, displacement and velocity (8 rows). ``max_rel_diff`` is the largest
difference relative to each row's peak.
"""

from __future__ import annotations

import numpy as np
from _timing import best_time

from busctrl.road.profiles import paper_road, synthesize

NAME = "road_synthesis"


def run() -> dict:
    road = paper_road()
    t = np.arange(2**17) * 1e-3

    def fast():
        return synthesize(road, t, rng=7, n_harmonics=2000, method="fft").as_inputs()

    def direct():
        return synthesize(road, t, rng=7, n_harmonics=2000, method="direct").as_inputs()

    fast()
    t_fast, y_fast = best_time(fast, repeat=7)
    t_ref, y_ref = best_time(direct, repeat=1, min_total=0.0)
    rel = np.max(np.abs(y_fast - y_ref), axis=1) / np.max(np.abs(y_ref), axis=1)
    return {
        "ratio": t_ref / t_fast,
        "baseline": "direct cosine sum (eq. 19), N = 2000, 2^17 samples, 4 wheels x (displacement, velocity)",
        "max_rel_diff": float(np.max(rel)),
        "seconds": t_fast,
        "baseline_seconds": t_ref,
    }
