"""H∞ seat controller: generalized plant, design on a reduced model, check on the full plant."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
import scipy.optimize

from busctrl.analysis.covariance import check_stable, road_driven_system
from busctrl.controllers import compare_strategies
from busctrl.controllers.devices import SeatDevice, equip, seat_port_bus
from busctrl.controllers.hinf import (
    HinfWeights,
    _gamma_iteration,
    central_controller,
    generalized_plant,
    hinf_closed_loop,
    hinf_design,
    hinf_norm,
    reduce_plant,
    seat_device,
)
from busctrl.controllers.lqg import SensorNoise
from busctrl.controllers.plants import _reported
from busctrl.controllers.registry import REGISTRY
from busctrl.errors import ParameterError
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.profiles import paper_road

SEAT = "p1"


@pytest.fixture(scope="module")
def bus() -> ct.StateSpace:
    v = as_vehicle(None)
    return _reported(seat_port_bus(v), (SEAT,), v)


@pytest.fixture(scope="module")
def full_plant(bus) -> ct.StateSpace:
    return road_driven_system(bus, paper_road())


@pytest.fixture(scope="module")
def design(bus, full_plant):
    return hinf_design(bus, SEAT, full_plant=full_plant, cross_check=True)


def test_generalized_plant_partition_and_D22(bus):
    v = as_vehicle(None)
    noise = SensorNoise()
    w = HinfWeights()
    P = generalized_plant(road_driven_system(bus, paper_road(), pade_order=2), SEAT,
                          measurements=("a", "travel", "travel_rate"), noise=noise,
                          noise_std={"travel_rate": 0.003})
    assert (P.nmeas, P.ncon, P.nexo, P.nperf) == (3, 1, 5, 3)
    assert P.input_labels == ["noise_left", "noise_right", "sensor_noise_a_p1", "sensor_noise_travel_p1",
                              "sensor_noise_travel_rate_p1", "force_p1"]
    assert P.output_labels == ["perf_aw_p1", "perf_travel_p1", "perf_force_p1", "a_p1", "travel_p1",
                               "travel_rate_p1"]
    D = np.asarray(P.D)
    # the force acts on the seat mass: a = ... + f/m_seat; travel and its rate have no feedthrough
    np.testing.assert_allclose(P.D22[:, 0], [1.0 / v.seat(SEAT).mass, 0.0, 0.0], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(D[3:, 5:], P.D22)  # exact: the same block, stored twice
    # D12: only the force weight; D11 = 0 (shaping and Wk filters strictly proper)
    np.testing.assert_allclose(D[:3, 5], [0.0, 0.0, w.force], rtol=1e-12, atol=0)
    assert np.all(D[:3, :5] == 0)
    # D21: sensor noise intensity std·√dt on the diagonal, no road feedthrough
    dt = noise.dt
    np.testing.assert_allclose(np.diag(D[3:, 2:5]),
                               np.sqrt(dt) * np.array([noise.seat_accelerometer_m_s2, noise.travel_m, 0.003]),
                               rtol=1e-12)
    assert np.all(D[3:, :2] == 0)


def test_reduced_plant_keeps_signal_names(bus):
    P = generalized_plant(road_driven_system(bus, paper_road(), pade_order=2), SEAT)
    R, err = reduce_plant(P, 20)
    assert R.nstates == 20 and R.input_labels == P.input_labels and R.output_labels == P.output_labels
    # truncation keeps D, but D goes into the dimensionless channels and back (x·su/sy/su·sy: four
    # correctly rounded operations per entry, a few ulps): 1e-15; the zero rows stay exactly zero
    np.testing.assert_allclose(R.D22, P.D22, rtol=1e-15, atol=0)
    assert (R.nmeas, R.ncon, R.nexo, R.nperf) == (P.nmeas, P.ncon, P.nexo, P.nperf)
    assert np.isfinite(err) and err > 0
    with pytest.raises(ParameterError, match="order"):
        reduce_plant(P, P.nstates)


def test_generalized_plant_refuses_bad_input(bus):
    plant = road_driven_system(bus, paper_road(), pade_order=2)
    with pytest.raises(ParameterError, match="measurements"):
        generalized_plant(plant, SEAT, measurements=("jerk",))
    with pytest.raises(ParameterError, match="noise_std"):
        generalized_plant(plant, SEAT, measurements=("a", "travel_rate"))  # no velocity sensor noise given
    with pytest.raises(ParameterError, match="aw_p2"):
        generalized_plant(plant, "p2", measurements=("a",))  # the plant reports seat p1 only
    with pytest.raises(ParameterError, match=r"HinfWeights\.force"):
        HinfWeights(force=0.0)


def test_central_controller_first_order_closed_form():
    # x' = -x + w1 + u, z = [x; u], y = x + w2 (normalised form). Both Riccati equations reduce to
    # c X² + 2 X − 1 = 0 with c = 1 − 1/γ² (stabilising root X = (√(1 + c) − 1)/c), Y = X, and γ is
    # achievable iff X ≥ 0 exists and X·Y < γ²: γ_opt solves X(γ) = γ.
    P = ct.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
              [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    P.seat, P.nmeas, P.ncon, P.nexo, P.nperf, P.D22 = "s", 1, 1, 2, 2, np.zeros((1, 1))

    def x_of(g: float) -> float:
        c = 1 - 1 / g ** 2
        return 0.5 if abs(c) < 1e-15 else (np.sqrt(1 + c) - 1) / c

    gamma_opt = scipy.optimize.brentq(lambda g: x_of(g) - g, 1 / np.sqrt(2) + 1e-12, 5.0)
    assert _gamma_iteration(P) == pytest.approx(gamma_opt, rel=3e-3)
    assert central_controller(P, 0.99 * gamma_opt) is None
    for gamma in (1.01 * gamma_opt, 1.5, 3.0):
        K = central_controller(P, gamma)
        cl = hinf_closed_loop(P, K)
        check_stable(cl)
        norm = float(ct.linfnorm(cl)[0])
        assert gamma_opt * (1 - 1e-6) <= norm <= gamma * (1 + 1e-9)


def test_hinf_norm_against_closed_form():
    # a lightly damped oscillator: peak |H| = 1/(2ζ√(1−ζ²)) / ω² ... for H = ω²/(s² + 2ζω s + ω²)
    zeta, wn = 0.02, 7.0
    sys = ct.ss(ct.tf([wn ** 2], [1, 2 * zeta * wn, wn ** 2]))
    norm, w = hinf_norm(sys)
    assert norm == pytest.approx(1 / (2 * zeta * np.sqrt(1 - zeta ** 2)), rel=1e-9)
    assert w == pytest.approx(wn * np.sqrt(1 - 2 * zeta ** 2), rel=1e-6)


def test_design_stable_on_full_plant_and_gamma_achieved(design, full_plant):
    assert design.stable and design.max_pole_real_rad_s < 0
    assert design.reduced_order == 30 and design.full_order == full_plant.nstates
    # balanced truncation keeps the Padé-6 model to well under γ in every scaled channel
    assert 0 < design.truncation_error < 0.2 * design.gamma
    # the reduced design's γ and the H∞ norm of the loop on the full plant (Padé 18, no reduction)
    assert design.achieved_norm == pytest.approx(design.gamma, rel=0.05)
    # the sweep against SLICOT's ab13dd on the same loop
    assert design.achieved_norm == pytest.approx(design.achieved_norm_linfnorm, rel=1e-4)
    # the full closed loop, built independently of hinf_closed_loop: the equipped bus of the comparison
    eq = equip({SEAT: SeatDevice(seat_device(design))})
    loop = road_driven_system(_reported(eq, (SEAT,), eq.vehicle, name="equipped"), paper_road(),
                              vehicle=eq.vehicle)
    check_stable(loop)
    P = generalized_plant(full_plant, SEAT)
    cl = hinf_closed_loop(P, design.controller)
    omega = 2 * np.pi * np.array([0.7, 1.0, 1.5, 4.0, 9.0])
    h_lft = ct.frequency_response(cl["perf_aw_p1", "noise_left"], omega).complex
    h_eq = ct.frequency_response(loop["aw_p1", "noise_left"], omega).complex
    # agreement to rounding: the controller's gains are ~1e5 larger than the plant's (it reads
    # signals in units of their noise), which costs about that factor of eps in each evaluation
    np.testing.assert_allclose(h_lft, HinfWeights().weighted_acceleration * h_eq, rtol=1e-5)


def test_hinf_strategy_in_comparison():
    assert "hinf" in REGISTRY and not REGISTRY["hinf"].default
    comp = compare_strategies([SEAT], strategies=["passive", "hinf"], seeds=[1], duration_s=3.0, settle_s=1.0)
    r = comp.results["hinf"]
    assert r.stable and r.linear
    d = r.details[SEAT]
    assert d["gamma"] > 0 and d["reduced_order"] == 30
    assert d["achieved_hinf_norm"] == pytest.approx(d["gamma"], rel=0.05)
    # an active seat lowers the Wk-weighted acceleration well below the passive seat's
    assert r.metrics[SEAT]["weighted_acceleration_rms_m_s2"] < 0.5 * comp.results["passive"].metrics[SEAT][
        "weighted_acceleration_rms_m_s2"]
    assert comp.as_json()["details"]["hinf"][SEAT]["reduced_order"] == 30
