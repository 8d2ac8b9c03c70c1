"""``busctrl compare`` as the command runs it: every default strategy, three seeds, 16 s roads.

There is no previous implementation kept to time against, so ``ratio`` is the 10 s budget
over the measured wall-clock time (above 1: within budget). ``cpu_seconds`` is the process
CPU time of the same run (less sensitive to other load on the machine than the wall clock).
``max_rel_diff`` compares the LQR's covariance figures with its simulation on the same
roads (Wk-weighted RMS acceleration at each seat): the two evaluations of one loop.
"""

from __future__ import annotations

import time

from busctrl.controllers import compare_strategies

NAME = "compare"
BUDGET_S = 10.0


def run() -> dict:
    start, cpu = time.perf_counter(), time.process_time()
    comp = compare_strategies(seeds=(1, 2, 3))
    seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu
    r = comp.results["lqr"]
    key = "weighted_acceleration_rms_m_s2"
    diff = max(abs(r.simulation[s][key] / r.covariance[s][key] - 1) for s in comp.seats)
    return {
        "ratio": BUDGET_S / seconds,
        "baseline": f"the {BUDGET_S:g} s budget for busctrl compare (all default strategies, 3 seeds x 16 s)",
        "max_rel_diff": float(diff),
        "seconds": seconds,
        "cpu_seconds": cpu_seconds,
    }


if __name__ == "__main__":
    print(run())
