"""Benchmark ``paper_sweep``: a design of the paper's sweep, against the obvious way.

busctrl: :func:`busctrl.design.paper.paper_optimization` on a short grid (each design: M,
C, K from ``busctrl.model.matrices.assemble`` in first-order form, diagonalised once by
:class:`busctrl.analysis.frequency.ModalResponse` and evaluated by
:class:`busctrl.analysis.frequency.HarmonicRoadResponse` on a pole-resolved grid and the zoom
rounds around the peaks), its time divided by the number of designs it evaluated.
Baseline, per design: build the 13-DOF bus with ``control.interconnect``
(``busctrl.build_bus``, its cache cleared: every design of a sweep is a new bus) and
evaluate its seat response with ``control.frequency_response`` on the frequencies
busctrl samples for one design, then take the maximum. ``max_rel_diff``: the seats' peak
amplitudes of the two for one design (:func:`busctrl.design.paper.peak_seat_amplitude`).
"""

from __future__ import annotations

import control as ct
import numpy as np
from _timing import best_time

from busctrl.analysis.frequency import HARMONIC_AMPLITUDE
from busctrl.analysis.modes import modal_analysis
from busctrl.design.paper import (
    PAPER_BAND_RAD_S,
    PAPER_SEATS,
    paper_optimization,
    peak_seat_amplitude,
    resonance_grid,
)
from busctrl.model import bus as model
from busctrl.model.absorber import Absorber
from busctrl.model.bus import Bus
from busctrl.model.vehicle_io import paper_bus
from busctrl.road.inputs import harmonic_road_input, road_inputs
from busctrl.road.profiles import PAPER_SPEED

NAME = "paper_sweep"


def run() -> dict:
    p = paper_bus()
    absorbers = {s: Absorber(10.0, 620.0, 10.0) for s in PAPER_SEATS}
    count = [0]

    def ours():
        count[0] = 0
        paper_optimization(Bus(p).undamped(), stiffness_grid=np.arange(400.0, 700.0, 30.0), mass_grid=[9.0, 10.0, 11.0],
                           progress=lambda n: count.__setitem__(0, count[0] + n))
        return count[0]

    t_sweep, n_designs = best_time(ours, repeat=5)
    peaks = peak_seat_amplitude(Bus(p, absorbers).undamped())
    # the baseline samples the resonance grid plus the frequencies where busctrl found the peaks
    grid = resonance_grid(modal_analysis(Bus(p, absorbers).undamped()).poles, PAPER_BAND_RAD_S)
    omega = np.unique(np.concatenate([grid, [pk.omega_rad_s for pk in peaks.values()]]))

    def baseline():
        model._build.cache_clear()  # a sweep's designs are all different buses
        bus = build_bus_uncached(p, absorbers)
        inputs = road_inputs(p)
        resp = ct.frequency_response(bus[[f"z_{s}" for s in PAPER_SEATS], inputs], omega)
        H = np.asarray(resp.complex).reshape(len(PAPER_SEATS), len(inputs), omega.size)
        u = harmonic_road_input(omega, p, speed=PAPER_SPEED, amplitude=HARMONIC_AMPLITUDE)
        return np.abs(np.einsum("ijk,jk->ik", H, u)).max(axis=1)

    t_base, base = best_time(baseline, repeat=3)
    ours_arr = np.array([peaks[s].amplitude_m for s in PAPER_SEATS])
    t_design = t_sweep / n_designs
    return {"ratio": t_base / t_design,
            "baseline": (f"build_bus (control.interconnect) + control.frequency_response per design; busctrl "
                         f"{1e3 * t_design:.2f} ms a design ({n_designs} designs), baseline {1e3 * t_base:.1f} ms"),
            "max_rel_diff": float(np.max(np.abs(ours_arr - base) / base))}


def build_bus_uncached(vehicle, absorbers):
    """``busctrl.build_bus`` with its interconnection rebuilt (the cache was just cleared)."""
    return Bus(vehicle, absorbers).undamped().system


if __name__ == "__main__":
    print(run())
