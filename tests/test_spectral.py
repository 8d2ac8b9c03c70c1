"""Frequency-domain random-road statistics, seat RMS by three methods, PSD plots."""

from __future__ import annotations

import itertools
import math

import control as ct
import numpy as np
import pytest
import scipy.integrate
from _cli import assert_same_json

from busctrl import PAPER_ABSORBERS, Bus, BusParameters, ParameterError, build_bus
from busctrl.analysis.comfort import wk_weighting
from busctrl.analysis.frequency import harmonic_road_phasors
from busctrl.analysis.methodcomparison import compare_methods
from busctrl.analysis.montecarlo import harmonics_for
from busctrl.analysis.psd import response_psd, track_transfer
from busctrl.analysis.quadrature import Quadrature, frequency_grid
from busctrl.analysis.seatrms import SEAT_STATISTICS, seat_rms
from busctrl.analysis.simulation import simulate
from busctrl.analysis.spectral import spectral_rms, spectral_statistics
from busctrl.model.bus import road_inputs
from busctrl.model.parameters import SEAT_NAMES
from busctrl.model.vehicle_io import paper_bus
from busctrl.plots.psd import plot_seat_psd
from busctrl.road.profiles import paper_road, synthesize


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


WHEELBASE = BusParameters().wheelbase
ROAD = paper_road()
DELAY_S = WHEELBASE / ROAD.speed


def _road_passthrough() -> ct.StateSpace:
    """A static system with the bus's road inputs: outputs r_fl and r_fl + r_rl."""
    D = np.zeros((2, 8))
    D[0, 0] = 1.0
    D[1, 0] = D[1, 2] = 1.0
    return ct.ss(np.zeros((0, 0)), np.zeros((0, 8)), np.zeros((2, 0)), D, inputs=road_inputs(),
                 outputs=["r_fl", "r_fl_plus_rl"], name="passthrough")


def test_track_transfer_reproduces_the_harmonic_road():
    # Left and right in phase with unit amplitude is the harmonic road of busctrl.analysis.frequency:
    # its response must be H_left + H_right (same delay, same jω rate convention).
    bus = build_bus(absorbers=PAPER_ABSORBERS)
    f = np.geomspace(0.5, 50, 40)
    outs = ["z_driver", "a_p1", "travel_p2", "deflection_tyre_rear_left"]
    H = track_transfer(bus, f, outs, speed=ROAD.speed)
    ref = harmonic_road_phasors(bus, 2 * np.pi * f, outs, speed=ROAD.speed, amplitude=1.0)
    np.testing.assert_allclose(H.sum(axis=1), ref, rtol=1e-10, atol=1e-14)


def test_road_itself_integrates_to_its_mean_square():
    sys = _road_passthrough()
    stats = spectral_statistics(sys, ["r_fl", "r_fl_plus_rl"], ROAD, vehicle=paper_bus(), rtol=1e-6,
                                max_refinements=8)
    # one wheel: exactly the road's band integral (eq. 23 has a closed form)
    assert stats.rms["r_fl"] ** 2 == pytest.approx(ROAD.mean_square(), rel=1e-6)
    # front + rear of one track: |1 + e^{-jωT}|² Φ = 2(1 + cos ωT) Φ, by adaptive quadrature
    lo, hi = ROAD.band_hz
    quad = scipy.integrate.quad(lambda f: 2 * (1 + np.cos(2 * np.pi * f * DELAY_S)) * ROAD.psd(f), lo, hi,
                                limit=500, epsrel=1e-10)[0]
    assert stats.rms["r_fl_plus_rl"] ** 2 == pytest.approx(quad, rel=1e-6)


def test_response_psd_sums_tracks_and_applies_wk():
    bus = build_bus()
    f = np.array([0.7, 1.3, 3.4, 8.0, 20.0])
    S = response_psd(bus, f, ["a_p1", "aw_p1"], ROAD)
    H = track_transfer(bus, f, ["a_p1"], speed=ROAD.speed)[0]
    expected = (np.abs(H[0]) ** 2 + np.abs(H[1]) ** 2) * ROAD.psd(f)
    np.testing.assert_allclose(S[0], expected, rtol=1e-12)
    np.testing.assert_allclose(S[1], np.abs(wk_weighting(f)) ** 2 * expected, rtol=1e-12)
    # outside the band the road PSD, hence the response PSD, is zero
    assert np.all(response_psd(bus, [0.2, 60.0], ["z_p1"], ROAD).values == 0)


@pytest.mark.parametrize("suspension_damping", [True, False], ids=["damped", "undamped"])
def test_integral_is_converged(suspension_damping):
    """The default rtol (0.1 %) result agrees with a 1e-5-converged one to < 0.05 %."""
    bus = _model(Bus(), suspension_damping).system
    names = [f"{q}_{s}" for s in SEAT_NAMES for q in SEAT_STATISTICS.values()]
    coarse = spectral_statistics(bus, names, ROAD)
    fine = spectral_statistics(bus, names, ROAD, rtol=1e-5, max_refinements=10)
    assert coarse.relative_change < 1e-3
    for name in names:
        # trapezoid error falls ~4x per doubling, so the last change (< 0.1 % in variance)
        # bounds the remaining variance error; RMS error is half of it
        assert coarse.rms[name] == pytest.approx(fine.rms[name], rel=5e-4), name


def _lorentzian_error(q: Quadrature) -> float:
    # ∫ df / (1 + f²) = atan(f_max) − atan(f_min)
    exact = math.atan(q.f_hz[-1]) - math.atan(q.f_hz[0])
    return abs(float(q.integrate(1.0 / (1.0 + q.f_hz**2))) / exact - 1.0)


def test_log_simpson_is_fourth_order_and_equals_scipy(rng):
    band = (0.5, 50.0)
    errors = [_lorentzian_error(Quadrature.log_simpson(band, n)) for n in (101, 201, 401)]
    # composite Simpson: the error falls 16-fold per halving of the step
    for coarse, fine in itertools.pairwise(errors):
        assert 14.0 < coarse / fine < 18.0, errors
    q = Quadrature.log_simpson(band, 100)  # made odd
    assert q.n_points == 101 and q.rule == "log-simpson"
    y = rng.normal(size=q.n_points)
    expected = scipy.integrate.simpson(y * q.f_hz, x=np.log(q.f_hz))  # ∫ y df = ∫ y·f d(ln f)
    assert float(q.integrate(y)) == pytest.approx(expected, rel=1e-12)  # round-off


def test_trapezoid_is_second_order_and_equals_numpy(rng):
    f = np.sort(rng.uniform(0.5, 50.0, 300))
    y = rng.normal(size=(2, 3, f.size))
    np.testing.assert_allclose(Quadrature.trapezoid(f).integrate(y), np.trapezoid(y, f, axis=-1), rtol=1e-12)
    errors = [_lorentzian_error(Quadrature.trapezoid(np.geomspace(0.5, 50.0, n))) for n in (101, 201, 401)]
    for coarse, fine in itertools.pairwise(errors):  # the error falls 4-fold per halving of the step
        assert 3.6 < coarse / fine < 4.4, errors


def test_resolving_quadrature_is_the_trapezoid_on_the_pole_grid():
    bus = build_bus()
    q = Quadrature.resolving(bus, ROAD.band_hz, density=2)
    # exact: resolving() makes its nodes by this same call (eigenvalues of the same A: the same operations)
    np.testing.assert_array_equal(q.f_hz, frequency_grid(bus, ROAD.band_hz, density=2))
    assert q.rule == "trapezoid"
    # the weights sum to the band width exactly (the rule integrates a constant exactly)
    assert q.weights.sum() == pytest.approx(ROAD.band_hz[1] - ROAD.band_hz[0], rel=1e-13)


def test_quadrature_refuses_bad_nodes_and_values():
    with pytest.raises(ParameterError, match="increasing"):
        Quadrature([1.0, 0.5, 2.0], [1.0, 1.0, 1.0], "trapezoid")
    with pytest.raises(ParameterError, match="same length"):
        Quadrature([1.0, 2.0], [1.0], "trapezoid")
    with pytest.raises(ParameterError, match="band_hz"):
        Quadrature.log_simpson((5.0, 1.0), 11)
    with pytest.raises(ParameterError, match="n_points"):
        Quadrature.log_simpson((1.0, 5.0), 2)
    with pytest.raises(ParameterError, match="last axis"):
        Quadrature.log_simpson((1.0, 5.0), 11).integrate(np.ones(10))
    nodes = np.array([1.0, 2.0, 4.0])
    Quadrature.trapezoid(nodes)
    nodes[0] = 0.0  # the quadrature keeps its own frozen copy
    q = Quadrature.trapezoid([1.0, 2.0, 4.0])
    assert q.f_hz[0] == 1.0 and not q.f_hz.flags.writeable


def test_grid_resolves_every_lightly_damped_mode():
    bus = Bus().undamped().system
    f = frequency_grid(bus, ROAD.band_hz)
    lam = np.linalg.eigvals(bus.A)
    for p in lam[(lam.imag > 0)]:
        f_d, half_bw = p.imag / (2 * np.pi), -p.real / (2 * np.pi)
        if ROAD.band_hz[0] < f_d < ROAD.band_hz[1] and -p.real / abs(p) < 0.3:
            inside = np.count_nonzero(np.abs(f - f_d) <= half_bw)
            # cluster spacing is a quarter of the half-power half-width: 7 to 9 points inside
            assert inside >= 7, (f_d, half_bw, inside)


def test_mean_square_is_deterministic_sum_for_given_phases():
    """Over one whole period of the synthesized road, mean square = Σ over harmonics.

    With Δf = 1/T the cross terms between harmonics average to zero exactly, so the
    simulated mean square is Σ_i (|H_L|² + |H_R|² + 2 Re(H_L H_R* e^{j(α_i−β_i)})) A_i²/2 for
    the drawn phases: a check of the simulation that has no statistical error at all.
    """
    bus = build_bus()
    duration, fs = 200.0, 200.0
    outs = ["z_driver", "a_p1", "travel_p2"]
    t = np.arange(round((20 + duration) * fs)) / fs
    prof = synthesize(ROAD, t, rng=7, n_harmonics=harmonics_for(duration, ROAD.band_hz))
    y = simulate(bus, prof, outputs=outs).outputs[:, round(20 * fs):]
    H = track_transfer(bus, prof.f_hz, outs, speed=ROAD.speed)
    cross = 2 * np.real(H[:, 0] * np.conj(H[:, 1]) * np.exp(1j * (prof.phases[0] - prof.phases[1])))
    ms = np.sum((np.abs(H[:, 0]) ** 2 + np.abs(H[:, 1]) ** 2 + cross) * prof.amplitude**2 / 2, axis=1)
    # 0.3 %: first-order-hold sampling at 200 Hz attenuates the highest harmonics
    # (measured 0.1 % on acceleration); the start-up transient is gone after 20 s
    np.testing.assert_allclose(np.mean(y**2, axis=1), ms, rtol=3e-3)


def test_simulation_agrees_with_spectral(rng):
    """Spectral vs simulation within 5 % for every seat and statistic (damped bus, no absorbers).

    400 s at 200 Hz, the road one period long (19 800 harmonics, see harmonics_for): the only
    scatter is the random left/right phase coherence; over 200 seeds it is 1.0-1.6 % (1σ) and
    at most 4.7 % for any statistic, so 5 % is a > 3σ bound that a correct simulation meets.
    """
    seed = int(rng.integers(2**31))
    cmp = compare_methods(Bus(), ROAD, methods=("spectral", "simulation"), duration_s=400.0, sample_rate_hz=200.0,
                          seed=seed)
    for seat in SEAT_NAMES:
        for stat in SEAT_STATISTICS:
            assert abs(cmp.relative_difference("simulation", seat, stat)) < 0.05, (seat, stat)
    assert all(cmp.results["simulation"][s]["vdv_m_s1_75"] > 0 for s in SEAT_NAMES)


def test_seat_rms_is_the_spectral_integral():
    bus = build_bus(absorbers=PAPER_ABSORBERS)
    direct = spectral_rms(bus, ["z_p2", "a_p2", "aw_p2", "travel_p2"], ROAD)
    table = seat_rms(Bus(absorbers=PAPER_ABSORBERS), ROAD)
    assert set(table) == set(SEAT_NAMES)
    # the same integral, the table's over every seat's outputs, this one over p2's only (other matrix
    # shapes for the BLAS products): round-off, 1e-12
    assert_same_json(dict(table["p2"]), {
        "displacement_rms_m": direct["z_p2"], "acceleration_rms_m_s2": direct["a_p2"],
        "weighted_acceleration_rms_m_s2": direct["aw_p2"], "travel_rms_m": direct["travel_p2"]}, rel=1e-12)


def test_paper_absorbers_change_damped_bus_only_a_little():
    # Where the paper stops: on the damped bus the eq. 24 absorbers cut seat acceleration by a
    # few per cent only. Measured: -3.5 % driver, -3.3 % p1, -4.2 % p2 (Wk-weighted -2.6 to -3.8 %).
    without = seat_rms()
    with_abs = seat_rms(Bus(absorbers=PAPER_ABSORBERS))
    for seat in SEAT_NAMES:
        ratio = with_abs[seat]["acceleration_rms_m_s2"] / without[seat]["acceleration_rms_m_s2"]
        assert 0.9 < ratio < 1.0, (seat, ratio)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"method": "monte-carlo"}, "method = 'monte-carlo'"),
        ({"bus": 3.0}, "expected a busctrl.Vehicle"),
        ({"road": object()}, "missing .psd"),
        ({"method": "simulation", "duration_s": -1.0}, "duration_s = -1.0 s"),
        ({"method": "simulation", "sample_rate_hz": 60.0}, "twice the road's upper band edge"),
        ({"road": dict(PAPER_ABSORBERS)}, "takes the absorbers in the bus"),  # the old seat_rms(v, absorbers)
    ],
)
def test_bad_input_rejected(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        seat_rms(**kwargs)


def test_bad_outputs_and_frequencies_rejected():
    bus = build_bus()
    with pytest.raises(ParameterError, match="not in system"):
        response_psd(bus, [1.0], ["aw_nobody"], ROAD)
    with pytest.raises(ParameterError, match="finite and >= 0 Hz"):
        response_psd(bus, [-1.0], ["z_p1"], ROAD)
    with pytest.raises(ParameterError, match="vehicle"):
        response_psd(bus, [1.0], ["z_p1"], ROAD, vehicle=3.0)
    with pytest.raises(ParameterError, match="rtol"):
        spectral_statistics(bus, ["z_p1"], ROAD, rtol=0.0)
    with pytest.raises(ParameterError, match="not converged"):
        spectral_statistics(Bus().undamped().system, ["z_p1"], ROAD,
                            rtol=1e-12, max_refinements=1)
    with pytest.raises(TypeError, match="unexpected keyword"):
        compare_methods(durration_s=3.0)


def test_seat_psd_plot(tmp_path):
    ax = plot_seat_psd(Bus(), label_prefix="none: ")
    ax = plot_seat_psd(Bus(absorbers=PAPER_ABSORBERS), ax=ax, label_prefix="eq. 24: ", linestyle="--")
    assert len(ax.get_lines()) == 6
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    path = tmp_path / "psd.png"
    ax.figure.savefig(path)
    assert path.stat().st_size > 0
    with pytest.raises(ParameterError, match="quantity"):
        plot_seat_psd(quantity="jerk")
