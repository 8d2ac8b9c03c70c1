"""H-infinity absorbers (peak refinement against the paper module) and seat design."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl.design.coupling import SeatPortModel, SpectralEvaluator
from busctrl.design.hinf import design_poles, hinf_absorbers, seat_peaks
from busctrl.design.seat import seat_design
from busctrl.errors import ParameterError
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES, BusParameters
from busctrl.model.seat_chain import seat_elements


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


@pytest.mark.parametrize("damped", [True, False])
def test_seat_peaks_equal_paper_module(damped):
    from busctrl.design.paper import peak_seat_amplitude

    # an independent peak finder (modal responses, pole-sampled grid, zoom) (busctrl.design.paper)
    bus = _model(Bus(absorbers=PAPER_ABSORBERS), damped)
    reference = peak_seat_amplitude(bus, band=(0.1, 30.0))
    # a coarse grid (0.1 rad/s, 25 times the undamped body modes' half-power half-width): the
    # design's poles add points across each resonance, the zoom does the rest
    model = SeatPortModel(_model(Bus(), damped), np.linspace(0.1, 30.0, 300))
    poles = design_poles(_model(Bus(BusParameters(), PAPER_ABSORBERS), damped))
    ours = seat_peaks(model, seat_elements(None, PAPER_ABSORBERS), poles=poles)
    for i, s in enumerate(SEAT_NAMES):
        # both refine to < 1e-6 of the bracket; the peaks' curvature makes the heights agree closer
        assert ours[i] == pytest.approx(reference[s].amplitude_m, rel=1e-6)


def test_hinf_reduces_the_peak_on_the_damped_bus():
    d = hinf_absorbers(masses={"p1": 10.0}, seats=["p1"], n_starts=0, step_rad_s=0.05)
    assert d.after["p1"] < 0.8 * d.before["p1"]  # a tuned 10 kg absorber cuts the seat-resonance peak
    assert d.objective_after == pytest.approx(d.after["p1"], rel=1e-12)
    assert d.as_json()["objective_unit"] == "m"


def test_hinf_rejects_bad_band():
    with pytest.raises(ParameterError, match="band_rad_s"):
        hinf_absorbers(band_rad_s=(0.0, 30.0))
    with pytest.raises(ParameterError, match="objective"):
        hinf_absorbers(objective="weighted_acceleration")


@pytest.fixture(scope="module")
def evaluator() -> SpectralEvaluator:
    return SpectralEvaluator(n_freq=1001)


def test_seat_design_within_bounds_and_better(evaluator):
    bounds_k, bounds_c = (30000.0, 60000.0), (100.0, 1000.0)
    d = seat_design(evaluator=evaluator, seats=["p1"], stiffness_bounds=bounds_k, damping_bounds=bounds_c,
                    n_starts=0)
    s = d.vehicle.seat("p1")
    assert bounds_k[0] * (1 - 1e-12) <= s.stiffness <= bounds_k[1] * (1 + 1e-12)
    assert bounds_c[0] * (1 - 1e-12) <= s.damping <= bounds_c[1] * (1 + 1e-12)
    assert d.after["p1"] < d.before["p1"]
    # the bus without the design is unchanged for the other seats' cushions
    assert d.vehicle.seat("p2") == evaluator.vehicle.seat("p2")
    # the designed seat, evaluated as a rebuilt bus parameter set, gives the same objective
    check = SpectralEvaluator(d.vehicle, n_freq=1001).rms(None)["p1"]["weighted_acceleration_rms_m_s2"]
    assert check == pytest.approx(d.after["p1"], rel=1e-9)


def test_seat_with_absorber_does_at_least_as_well(evaluator):
    alone = seat_design(evaluator=evaluator, seats=["p1"], n_starts=0)
    both = seat_design(evaluator=evaluator, seats=["p1"], masses={"p1": 10.0}, with_absorbers=True, n_starts=0)
    assert set(both.absorbers) == {"p1"}
    assert both.after["p1"] <= alone.after["p1"] * (1 + 1e-6)  # the joint problem contains the seat-alone one


def test_seat_design_stroke_bound_needs_absorbers(evaluator):
    with pytest.raises(ParameterError, match="stroke"):
        seat_design(evaluator=evaluator, max_stroke_rms_m=0.01)


def test_hinf_result_is_a_local_optimum():
    from busctrl.design.h2 import _absorber_variables

    d = hinf_absorbers(masses={"p1": 10.0}, seats=["p1"], n_starts=0, step_rad_s=0.05)
    model = SeatPortModel(omega=np.linspace(0.1, 30.0, int(np.ceil(29.9 / 0.05)) + 1))
    base = seat_elements(None, None)

    def peak(absorber):
        chains = dict(base)
        c = base["p1"]
        chains["p1"] = type(c)(c.mass, c.stiffness, c.damping, absorber)
        poles = design_poles(Bus(BusParameters(), {"p1": absorber}))
        return seat_peaks(model, chains, poles=poles)[SEAT_NAMES.index("p1")]

    best = peak(d.absorbers["p1"])
    assert best == pytest.approx(d.after["p1"], rel=1e-9)
    x = np.array(_absorber_variables(d.absorbers["p1"]))
    for j in range(2):
        for step in (-0.01, 0.01):  # ±1 % in f_a or ζ_a
            y = x.copy()
            y[j] += step
            omega = 2 * np.pi * np.exp(y[0])
            trial = type(d.absorbers["p1"])(10.0, 10.0 * omega**2, 2 * np.exp(y[1]) * 10.0 * omega)
            # Nelder-Mead stops within ~1e-6 in ln f, ln ζ: a 1 % step cannot improve the peak
            assert peak(trial) >= best * (1 - 1e-7), (j, step)
