"""Benchmark ``paper_sweep``: one design of the paper's sweep, against the obvious way.

busctrl: :func:`busctrl.design.paper.peak_seat_amplitude` (M, C, K from
``busctrl.matrices.assemble`` in first-order form, busctrl's frequency-response engine
:func:`busctrl.frequency.harmonic_road_response` on a pole-resolved grid, zoom on the
peaks). Baseline: build the 13-DOF bus with
``control.interconnect`` (``busctrl.build_bus``) and evaluate its seat response with
``control.frequency_response`` on the same frequencies busctrl ends up sampling, then
take the maximum. ``max_rel_diff``: the seats' peak amplitudes of the two.
"""

from __future__ import annotations

import control as ct
import numpy as np
from _timing import best_time

from busctrl.design.paper import PAPER_BAND_RAD_S, PAPER_SEATS, peak_seat_amplitude, resonance_grid
from busctrl.frequency import HARMONIC_AMPLITUDE, PAPER_SPEED
from busctrl.model import build_bus
from busctrl.modes import modal_analysis
from busctrl.parameters import Absorber
from busctrl.road_input import harmonic_road_input, road_inputs
from busctrl.vehicle import paper_bus

NAME = "paper_sweep"


def run() -> dict:
    p = paper_bus()
    absorbers = {s: Absorber(10.0, 620.0, 10.0) for s in PAPER_SEATS}

    def ours():
        return peak_seat_amplitude(p, absorbers, suspension_damping=False)

    t_ours, peaks = best_time(ours)
    # the baseline samples the resonance grid plus the frequencies where busctrl found the peaks
    grid = resonance_grid(modal_analysis(p, absorbers, suspension_damping=False).poles, PAPER_BAND_RAD_S)
    omega = np.unique(np.concatenate([grid, [pk.omega_rad_s for pk in peaks.values()]]))

    def baseline():
        bus = build_bus(p, absorbers, suspension_damping=False)
        inputs = road_inputs(p)
        resp = ct.frequency_response(bus[[f"z_{s}" for s in PAPER_SEATS], inputs], omega)
        H = np.asarray(resp.complex).reshape(len(PAPER_SEATS), len(inputs), omega.size)
        u = harmonic_road_input(omega, p, speed=PAPER_SPEED, amplitude=HARMONIC_AMPLITUDE)
        return np.abs(np.einsum("ijk,jk->ik", H, u)).max(axis=1)

    t_base, base = best_time(baseline, repeat=3)
    ours_arr = np.array([peaks[s].amplitude_m for s in PAPER_SEATS])
    return {"ratio": t_base / t_ours,
            "baseline": "build_bus (control.interconnect) + control.frequency_response per design",
            "max_rel_diff": float(np.max(np.abs(ours_arr - base) / base))}


if __name__ == "__main__":
    print(run())
