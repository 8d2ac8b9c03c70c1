"""Road-driven state-space bus, Lyapunov covariance, band-limited Gramian, H2 norm."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import scipy.integrate

from busctrl import PAPER_ABSORBERS, Bus, BusParameters, ParameterError, build_bus
from busctrl.analysis.covariance import (
    NOISE_INPUTS,
    check_stable,
    covariance_seat_rms,
    h2_norm,
    output_covariance,
    output_rms,
    road_driven_system,
    stationary_covariance,
)
from busctrl.analysis.methodcomparison import compare_methods
from busctrl.analysis.seatrms import SEAT_STATISTICS
from busctrl.model.parameters import SEAT_NAMES
from busctrl.road.profiles import paper_road

WHEELBASE = BusParameters().wheelbase

# Single-DOF oscillator under base acceleration: relative coordinate x = z − z_base,
#   x'' + 2ζω_n x' + ω_n² x = −a_b(t),   a_b = sqrt(S0)·w,  w unit-intensity white noise
# (E[a_b(t) a_b(t+τ)] = S0 δ(τ), i.e. two-sided PSD S0/(2π) per rad/s). With
# H(jω) = 1/(ω_n² − ω² + 2jζω_nω) and ∫_{-∞}^{∞} |H|² dω = π/(2ζω_n³):
#   σ_x² = S0/(2π) · π/(2ζω_n³) = S0/(4ζω_n³),   σ_v² = ω² weighting → S0/(4ζω_n).
# (In the form with a two-sided PSD S0' per rad/s, σ_x² = π S0'/(2ζω_n³).)
OMEGA_N, ZETA, S0 = 2 * np.pi * 3.4, 0.06, 0.7


def _oscillator() -> ct.StateSpace:
    A = np.array([[0.0, 1.0], [-OMEGA_N**2, -2 * ZETA * OMEGA_N]])
    B = np.array([[0.0], [-math.sqrt(S0)]])
    return ct.ss(A, B, np.eye(2), np.zeros((2, 1)), inputs=["noise"], outputs=["x", "v"], name="sdof")


def test_lyapunov_matches_closed_form_for_oscillator():
    sdof = _oscillator()
    X = stationary_covariance(sdof, inputs=["noise"])
    # rounding only: lyap of a 2x2 system
    assert X[0, 0] == pytest.approx(S0 / (4 * ZETA * OMEGA_N**3), rel=1e-10)
    assert X[1, 1] == pytest.approx(S0 / (4 * ZETA * OMEGA_N), rel=1e-10)
    assert X[0, 1] == pytest.approx(0.0, abs=1e-12 * X[0, 0])  # stationary: E[x v] = d/dt E[x²]/2 = 0
    assert h2_norm(sdof, inputs=["noise"], outputs=["x"]) == pytest.approx(math.sqrt(S0 / (4 * ZETA * OMEGA_N**3)),
                                                                           rel=1e-10)


def test_band_limited_covariance_matches_quadrature():
    sdof = _oscillator()
    lo, hi = 1.0, 6.0  # Hz, around the 3.4 Hz resonance

    def psd_one_sided(f):  # 2 |H|² S0 [m²/Hz] with f in Hz
        w = 2 * np.pi * f
        return 2 * S0 / ((OMEGA_N**2 - w**2) ** 2 + (2 * ZETA * OMEGA_N * w) ** 2)

    exact = scipy.integrate.quad(psd_one_sided, lo, hi, points=[3.4], limit=400, epsabs=0, epsrel=1e-12)[0]
    X = stationary_covariance(sdof, inputs=["noise"], band_hz=(lo, hi))
    # logm-based frequency-limited Gramian against adaptive quadrature: both ~1e-12
    assert X[0, 0] == pytest.approx(exact, rel=1e-9)
    # the band from 0 to ∞ is the full covariance
    X_all = stationary_covariance(sdof, inputs=["noise"], band_hz=(0.0, 1e7))
    assert X_all[0, 0] == pytest.approx(stationary_covariance(sdof, inputs=["noise"])[0, 0], rel=1e-6)


@pytest.fixture(scope="module")
def road_bus():
    return road_driven_system(build_bus(), paper_road())


def test_road_driven_system_signals(road_bus):
    bus = build_bus()
    assert road_bus.input_labels == [*NOISE_INPUTS, "force_driver", "force_p1", "force_p2"]
    for name in [*bus.output_labels, "aw_driver", "aw_p1", "aw_p2", "road_front_left", "road_rate_rear_right"]:
        assert name in road_bus.output_labels
    assert road_bus.pade_order == {"rear": 18}
    assert road_bus.shaping_fit.max_error_db < 0.05
    # states named once, after their block (no doubled names such as road_left_road_left_x1)
    assert "road_left_x1" in road_bus.state_labels and "delay_rear_left_x1" in road_bus.state_labels
    assert "wk_p1_x1" in road_bus.state_labels and "z_body" in road_bus.state_labels
    check_stable(road_bus)
    # white noise never reaches an output directly (all variances finite)
    noise = [road_bus.input_labels.index(u) for u in NOISE_INPUTS]
    assert np.all(road_bus.D[:, noise] == 0)


def test_road_outputs_reproduce_the_shaping_spectrum(road_bus):
    road = paper_road()
    C = output_covariance(road_bus, ["road_front_left", "road_rear_left", "road_front_right"], band_hz=road.band_hz)
    # each wheel sees the fitted eq. 23 over the band: within the 0.015 dB fit (0.2 % RMS)
    np.testing.assert_allclose(np.sqrt(np.diag(C)), road.rms(), rtol=2e-3)
    assert abs(C[0, 2]) < 1e-12 * C[0, 0]  # left and right tracks independent


@pytest.mark.parametrize("absorbers", [None, PAPER_ABSORBERS], ids=["no_absorbers", "paper_absorbers"])
def test_covariance_agrees_with_spectral_integral(absorbers):
    cmp = compare_methods(Bus(BusParameters(), absorbers or {}), methods=("spectral", "covariance"))
    for seat in SEAT_NAMES:
        for stat in SEAT_STATISTICS:
            diff = abs(cmp.relative_difference("covariance", seat, stat))
            # acceptance: 2 %. Measured at most 0.013 % (fit error 0.015 dB, Padé < 1° up
            # to 15 Hz); 0.1 % catches a regression long before the acceptance fails.
            assert diff < 0.02, (seat, stat, diff)
            assert diff < 1e-3, (seat, stat, diff)
    assert cmp.table().count("\n") == 12  # header + 3 seats x 4 statistics


def test_full_spectrum_exceeds_band_limited():
    bus = build_bus()
    band = covariance_seat_rms(bus, paper_road())
    full = covariance_seat_rms(bus, paper_road(), band_limited=False)
    for seat in SEAT_NAMES:
        for stat in SEAT_STATISTICS:
            assert full[seat][stat] >= band[seat][stat] * (1 - 1e-9)
        # below 0.5 Hz the bus follows the road: the filter's low-frequency tail adds a lot
        # of displacement, but (ω⁴ weighting) almost no acceleration (< 1 %, measured 0.2 %)
        assert full[seat]["displacement_rms_m"] > 1.2 * band[seat]["displacement_rms_m"]
        assert full[seat]["acceleration_rms_m_s2"] < 1.01 * band[seat]["acceleration_rms_m_s2"]


def test_h2_norm_cross_checks_control_system_norm(road_bus):
    sub = road_bus[["aw_driver", "z_p1"], list(NOISE_INPUTS)]
    ours = h2_norm(road_bus, inputs=list(NOISE_INPUTS), outputs=["aw_driver", "z_p1"])
    theirs = ct.system_norm(sub, p=2)
    # two Lyapunov solvers on the same 92-state system: agreement to ~1e-8
    assert ours == pytest.approx(theirs, rel=1e-6)
    # H2² is the sum of the output variances under unit-intensity noise
    rms = output_rms(road_bus, ["aw_driver", "z_p1"], band_hz=None)  # the full spectrum, as the norm
    assert ours**2 == pytest.approx(rms["aw_driver"] ** 2 + rms["z_p1"] ** 2, rel=1e-12)


def test_covariance_is_symmetric_positive_semidefinite(road_bus):
    X = stationary_covariance(road_bus, band_hz=(0.5, 50.0))
    np.testing.assert_array_equal(X, X.T)  # exact: symmetrised, then scaled by powers of two
    eig = np.linalg.eigvalsh(X)
    assert eig.min() > -1e-9 * eig.max()


def test_marginal_unstable_and_feedthrough_systems_are_rejected():
    integrator = ct.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]], name="integrator")
    with pytest.raises(ParameterError, match="marginally stable"):
        h2_norm(integrator, inputs=["u[0]"])
    unstable = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], name="unstable")
    with pytest.raises(ParameterError, match="unstable"):
        stationary_covariance(unstable)
    feedthrough = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[1.0]], name="direct")
    with pytest.raises(ParameterError, match="direct feedthrough"):
        h2_norm(feedthrough, inputs=["u[0]"])
    # python-control only warns and returns inf here; we raise instead
    with pytest.warns(UserWarning):
        assert ct.system_norm(feedthrough, p=2) == np.inf


def test_bad_arguments_rejected(road_bus):
    with pytest.raises(ParameterError, match="not in system"):
        output_rms(road_bus, ["a_nowhere"])
    with pytest.raises(ParameterError, match="band_hz"):
        stationary_covariance(road_bus, band_hz=(50.0, 0.5))
    with pytest.raises(ParameterError, match="does not carry its vehicle"):
        road_driven_system(build_bus()[:, :], paper_road())
    with pytest.raises(ParameterError, match="expected a continuous-time"):
        road_driven_system(ct.tf([1], [1, 1]), paper_road())
