"""The worst case of one strategy over one uncertain mass: the search against a grid of full comparisons.

The strategy: a continuous active seat device at p1 (a filtered sky damper, fixed: nothing is
redesigned per mass), over ``seats.p1.mass=50:120``. The search
(:func:`busctrl.controllers.uncertainty.worst_case`: a 7-point grid, then a bounded scalar
optimisation, covariance on the reference plant) against the obvious alternative: 200 full
comparisons (:func:`busctrl.controllers.compare_strategies`, one 5 s road) on a 200-point grid
of masses, their worst Wk-weighted RMS acceleration. ``ratio`` = grid time / search time;
``max_rel_diff`` = the relative difference of the two worst cases (the issue asks ≤ 0.5 %).
"""

from __future__ import annotations

import time

import control as ct
import numpy as np

from busctrl.controllers import compare_strategies
from busctrl.controllers.uncertainty import worst_case_comparison
from busctrl.model.vehicle_io import paper_bus

NAME = "worst_case"
AW = "weighted_acceleration_rms_m_s2"


def _device() -> ct.StateSpace:
    return ct.ss([[-100.0]], [[100.0]], [[-1500.0]], [[0.0]], inputs=["v_p1"], outputs=["force_p1"])


def run(n_grid: int = 200) -> dict:
    start = time.perf_counter()
    wc = worst_case_comparison(["p1"], vary="seats.p1.mass=50:120", strategies={"sky": _device()}, seeds=(1,),
                               duration_s=5.0)
    t_search = time.perf_counter() - start
    values, pt = wc.results["sky"].worst["p1"]
    start = time.perf_counter()
    v = paper_bus()
    grid = []
    for m in np.linspace(50.0, 120.0, n_grid):
        comp = compare_strategies(["p1"], vehicle=v.with_values({"seats.p1.mass": float(m)}),
                                  strategies={"sky": _device()}, seeds=(1,), duration_s=5.0)
        grid.append(comp.results["sky"].metrics["p1"][AW])
    t_grid = time.perf_counter() - start
    worst_grid = float(np.max(grid))
    return {
        "ratio": t_grid / t_search,
        "baseline": f"{n_grid} full comparisons on a grid of masses (one 5 s road each)",
        "max_rel_diff": float(abs(pt.aw["p1"] / worst_grid - 1)),
        "search_seconds": t_search, "grid_seconds": t_grid,
        "worst_mass_kg": float(values[0]), "worst_aw_m_s2": float(pt.aw["p1"]), "grid_worst_aw_m_s2": worst_grid,
        "evaluations": len(wc.results["sky"].evaluations),
    }


if __name__ == "__main__":
    print(run())
