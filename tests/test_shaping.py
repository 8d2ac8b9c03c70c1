"""Road shaping filter (fit to eq. 23) and Padé wheelbase delay."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
import scipy.integrate

from busctrl import BusParameters, ParameterError, build_bus
from busctrl.analysis.seatrms import SEAT_STATISTICS
from busctrl.analysis.spectral import spectral_rms
from busctrl.road.profiles import iso8608_road, paper_road
from busctrl.road.shaping import (
    DEFAULT_PADE_FREQUENCY_HZ,
    MAX_PADE_SECTION_ORDER,
    check_road,
    delay_phase_error_deg,
    fit_road_psd,
    pade_order_for,
    road_shaping_filter,
    wheelbase_delay,
)

DELAY_S = BusParameters().wheelbase / paper_road().speed  # 0.254 s at 80 km/h


class _Road:
    """A minimal stand-in following the road protocol, for bad-input tests."""

    def __init__(self, band_hz=(0.5, 50.0), speed=22.0, value=1e-6):
        self.band_hz, self.speed, self._value = band_hz, speed, value

    def psd(self, f_hz):
        return np.full(np.shape(f_hz), self._value, dtype=float)


@pytest.mark.parametrize("road", [paper_road(), iso8608_road("C", 60 / 3.6), paper_road(120 / 3.6)])
def test_default_fit_error_is_small(road):
    fit = fit_road_psd(road)
    # Measured 0.015 dB for the paper's road (0.3 % in PSD); 0.05 dB (1.2 % in PSD,
    # 0.6 % in RMS at worst) keeps the spectral/covariance agreement far inside 2 %.
    assert fit.max_error_db < 0.05
    assert fit.rms_error_db <= fit.max_error_db


def test_fit_error_falls_with_order():
    errors = [fit_road_psd(paper_road(), order=n).max_error_db for n in (3, 4, 6)]
    # each extra pole-zero pair must help (measured 0.61, 0.12, 0.015 dB)
    assert errors[0] > errors[1] > errors[2]


def test_filter_realisation_matches_fit_and_rate_is_exact():
    road = paper_road()
    G = road_shaping_filter(road)
    f = np.geomspace(0.1, 200.0, 50)
    H = ct.frequency_response(G, 2 * np.pi * f).complex  # (2, 1, n_f)
    fit = G.shaping_fit
    # the cascade realisation is the fitted rational function, to rounding
    np.testing.assert_allclose(H[0, 0], fit.response(f), rtol=1e-10)
    # road_rate = jω · road exactly (C_rate = C A, no feedthrough)
    np.testing.assert_allclose(H[1, 0], 2j * np.pi * f * H[0, 0], rtol=1e-10)
    # in the band the one-sided PSD 2|G|² matches eq. 23 to the reported fit error
    f_band = np.geomspace(*road.band_hz, 300)
    err_db = 10 * np.log10(fit.psd(f_band) / road.psd(f_band))
    assert np.max(np.abs(err_db)) <= fit.max_error_db + 1e-9


def test_filter_is_strictly_stable_and_strictly_proper():
    G = road_shaping_filter(paper_road())
    assert np.max(np.linalg.eigvals(G.A).real) < 0
    assert np.all(G.D == 0)
    # finite H2 norm for both outputs (displacement and rate): the rate has finite variance
    for out in ("road", "road_rate"):
        assert np.isfinite(ct.system_norm(G[out, "noise"], p=2))


def test_filter_variance_is_integral_of_its_psd():
    # Unit-intensity noise: var = ∫ 2|G(j2πf)|² df over 0..∞ (one-sided), = C X Cᵀ.
    G = road_shaping_filter(paper_road())
    fit = G.shaping_fit
    X = ct.lyap(G.A, G.B @ G.B.T)
    var_lyap = (G.C[0] @ X @ G.C[0]).item()
    var_quad = sum(scipy.integrate.quad(lambda f: fit.psd(np.array([f]))[0], a, b, limit=200)[0]
                   for a, b in ((0, 0.5), (0.5, 50), (50, np.inf)))
    # quad on a smooth rational integrand: 1e-7 relative is well above its error
    assert var_lyap == pytest.approx(var_quad, rel=1e-7)


def test_pade_is_all_pass_and_accurate_over_the_seat_band():
    order = pade_order_for(DELAY_S)
    # Measured: order 18 (two sections of 9) at 80 km/h for 1° up to 15 Hz.
    assert order == 18
    f = np.linspace(0, DEFAULT_PADE_FREQUENCY_HZ, 300)
    assert np.max(np.abs(delay_phase_error_deg(DELAY_S, order, f))) <= 1.0
    D = wheelbase_delay(DELAY_S, order=order)
    assert D.nstates == order
    H = ct.frequency_response(D, 2 * np.pi * np.geomspace(0.1, 100, 100)).complex.ravel()
    np.testing.assert_allclose(np.abs(H), 1.0, atol=1e-9)  # all-pass to rounding
    assert np.max(np.linalg.eigvals(D.A).real) < 0


def test_pade_order_covers_the_seat_energy():
    """99.9 % of every seat statistic's variance lies below the Padé accuracy frequency."""
    road = paper_road()
    bus = build_bus()
    names = [f"{q}_{s}" for s in ("driver", "p1", "p2") for q in SEAT_STATISTICS.values()]
    full = spectral_rms(bus, names, road, vehicle=BusParameters())

    class Truncated:
        speed, band_hz = road.speed, (road.band_hz[0], DEFAULT_PADE_FREQUENCY_HZ)
        psd = staticmethod(road.psd)

    low = spectral_rms(bus, names, Truncated(), vehicle=BusParameters())
    for name in names:
        # variance above 15 Hz < 0.1 % (measured: all below 12.2 Hz hold 99.9 %)
        assert low[name] ** 2 >= 0.999 * full[name] ** 2, name


def test_a_too_low_pade_order_is_visibly_wrong():
    # order 6 is accurate only to ~4 Hz at this delay: 150° off at 10 Hz
    assert abs(delay_phase_error_deg(DELAY_S, 6, [10.0])[0]) > 30.0


def test_high_orders_are_cascades_of_sections():
    D = wheelbase_delay(DELAY_S, order=25)
    assert D.nstates == 25
    assert -(-25 // MAX_PADE_SECTION_ORDER) == 3
    err = delay_phase_error_deg(DELAY_S, 25, [5.0, 10.0])
    assert np.max(np.abs(err)) < 0.01


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"order": 1}, "integer number of poles >= 2"),
        ({"order": 2.5}, "integer number of poles"),
        ({"order": True}, "integer number of poles"),
    ],
)
def test_bad_filter_order_rejected(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        road_shaping_filter(paper_road(), **kwargs)


@pytest.mark.parametrize(
    ("road", "match"),
    [
        (object(), "missing .psd"),
        (_Road(band_hz=(50.0, 0.5)), "need 0 < f_min < f_max"),
        (_Road(band_hz=(0.5, 0.5)), "need 0 < f_min < f_max"),
        (_Road(band_hz=(0.0, 50.0)), "need 0 < f_min < f_max"),
        (_Road(speed=0.0), "road.speed = 0.0 m/s"),
        (_Road(speed=-5.0), "must be a positive finite number"),
        (_Road(value=np.nan), "must be finite and > 0"),
        (_Road(value=0.0), "must be finite and > 0"),
    ],
)
def test_bad_road_rejected(road, match):
    with pytest.raises(ParameterError, match=match):
        check_road(road)


@pytest.mark.parametrize(
    ("delay", "order", "match"),
    [
        (0.0, 4, "delay_s = 0.0 s"),
        (-0.1, 4, "must be a positive finite number"),
        (np.inf, 4, "must be a positive finite number"),
        (0.25, 0, "Padé order must be an integer >= 1"),
        (0.25, 3.0, "Padé order must be an integer"),
    ],
)
def test_bad_delay_rejected(delay, order, match):
    with pytest.raises(ParameterError, match=match):
        wheelbase_delay(delay, order=order)


def test_unreachable_pade_accuracy_is_an_error():
    with pytest.raises(ParameterError, match="no Padé order <= 5"):
        pade_order_for(DELAY_S, f_max_hz=15.0, max_order=5)
