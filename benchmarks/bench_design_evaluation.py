"""Design evaluation: seat-port coupling against rebuilding the bus for every design.

One "evaluation" is what an absorber optimiser asks for: the Wk-weighted RMS seat
acceleration of the three seats and the three absorber strokes under the paper's random
road, for one set of absorbers. busctrl's path (:class:`busctrl.design.coupling.SpectralEvaluator`)
couples the absorbers to the seat-port response computed once; the baseline
(``tests/oracles.py``) rebuilds the 13-DOF bus with :func:`busctrl.build_bus`
(``control.interconnect``) and evaluates its
frequency response with :func:`control.frequency_response` on the same grid, with the
same quadrature. Both are timed over the same 12 seeded random designs.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from _timing import best_time

from busctrl.design.coupling import SpectralEvaluator
from busctrl.model.absorber import PAPER_ABSORBERS, Absorber
from busctrl.model.bus import _build

_ROOT = str(Path(__file__).resolve().parent.parent)  # the repository root holds tests/oracles.py
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

from tests.oracles import rebuilt_seat_rms  # noqa: E402

NAME = "design_evaluation"

_KEYS = ("weighted_acceleration_rms_m_s2", "stroke_rms_m")


def _designs(n: int = 12) -> list[dict[str, Absorber]]:
    rng = np.random.default_rng(5)
    out = []
    for _ in range(n):
        out.append({s: Absorber(mass=a.mass, stiffness=a.stiffness * rng.uniform(0.5, 3.0),
                                damping=a.damping * rng.uniform(0.5, 30.0)) for s, a in PAPER_ABSORBERS.items()})
    return out


def run() -> dict:
    evaluator = SpectralEvaluator()
    designs = _designs()

    def fast():
        return [evaluator.rms(d, quantities=_KEYS) for d in designs]

    def rebuilt():
        # build_bus caches its interconnections; clear it so that every design is really rebuilt
        # (repeated timing runs of the same 12 designs would otherwise be served from the cache)
        _build.cache_clear()
        return [rebuilt_seat_rms(evaluator, d, response="control") for d in designs]

    t_fast, r_fast = best_time(fast, repeat=7)
    t_slow, r_slow = best_time(rebuilt, repeat=3)
    diff = max(abs(a[s][q] / b[s][q] - 1.0) for a, b in zip(r_fast, r_slow) for s in a for q in _KEYS)
    n = len(designs)
    return {
        "ratio": t_slow / t_fast,
        "baseline": (f"build_bus (control.interconnect) + control.frequency_response per design, "
                     f"{evaluator.f_hz.size} frequencies; busctrl {n / t_fast:.0f} evaluations/s, "
                     f"baseline {n / t_slow:.1f} evaluations/s"),
        "max_rel_diff": diff,
    }
