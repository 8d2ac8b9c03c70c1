"""IRI (ASTM E1926) of 10 km of profile at 0.05 m spacing against the standard's per-sample recursion.

busctrl runs the golden car as modal recursive filters (:mod:`busctrl.road.iri`); the baseline is the
standard's algorithm written the obvious way, one sample at a time in Python: ``Z = ST·Z + PR·u`` with
``ST = e^{A dt}``, ``PR = A⁻¹(ST − I)B``. ``max_rel_diff`` is the relative difference of the two IRIs
(the issue asks ≤ 1e-9); the largest difference of the per-step rectified slopes, relative to their
peak, is reported as ``max_rel_diff_per_step``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from _timing import best_time

from busctrl.road.iri import (
    IRI_BASE_M,
    IRI_INIT_M,
    IRI_SPEED_M_S,
    golden_car_matrices,
    rectified_slope,
)

NAME = "iri"


def _per_sample_loop(y: np.ndarray, dx: float) -> np.ndarray:
    a, b = golden_car_matrices()
    st = scipy.linalg.expm(a * dx / IRI_SPEED_M_S)
    pr = np.linalg.solve(a, st - np.eye(4)) @ b
    k = max(1, round(IRI_BASE_M / dx))
    s0 = (y[round(IRI_INIT_M / dx)] - y[0]) / IRI_INIT_M
    z = np.array([s0, 0.0, s0, 0.0])
    out = np.empty(y.size - k)
    for i in range(y.size - k):
        z = st @ z + pr * ((y[i + k] - y[i]) / (k * dx))
        out[i] = abs(z[0] - z[2])
    return out


def run() -> dict:
    dx = 0.05
    rng = np.random.default_rng(19)
    n = round(10_000 / dx) + 1
    y = np.cumsum(rng.normal(0.0, 2e-3 * np.sqrt(dx), n))  # a rough road: white slope, elevation PSD ∝ n⁻²

    def fast():
        return rectified_slope(y, dx)

    fast()
    t_fast, rs_fast = best_time(fast, repeat=7)
    t_ref, rs_ref = best_time(lambda: _per_sample_loop(y, dx), repeat=1, min_total=0.0)
    iri_fast, iri_ref = 1000 * np.mean(rs_fast), 1000 * np.mean(rs_ref)
    return {
        "ratio": t_ref / t_fast,
        "baseline": "ASTM E1926 recursion sample by sample in Python (numpy 4x4 per step), 10 km at 0.05 m",
        "max_rel_diff": float(abs(iri_fast - iri_ref) / iri_ref),
        "max_rel_diff_per_step": float(np.max(np.abs(rs_fast - rs_ref)) / np.max(rs_ref)),
        "iri_m_km": float(iri_fast),
        "seconds": t_fast,
        "baseline_seconds": t_ref,
    }
