"""ISO 8608 class of a profile: class limits, synthetic roads of each class, the stated scatter by Monte Carlo."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl.errors import ParameterError
from busctrl.road.iso8608_fit import class_limits, fit_iso8608, iso8608_class
from busctrl.road.profiles import iso8608_road, synthesize

# ISO 8608 Table (classes A-E): geometric mean of G_d(n0) [1e-6 m³], each class from half to twice it
ISO_TABLE = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096}


def spatial_road(gd_n0_m3, waviness, length_m, dx_m, rng):
    """A Gaussian random profile of one-sided PSD G_d(n0)(n/0.1)^−w [m³], by FFT (written for the tests).

    Each rFFT bin k (n_k = k/L) gets a complex Gaussian coefficient with E|c_k|² = G(n_k)·Δn/2, so that
    the real profile's variance per bin, 2E|c_k|², is the one-sided G(n_k)·Δn.
    """
    n_samples = round(length_m / dx_m)
    n = np.fft.rfftfreq(n_samples, dx_m)
    g = np.zeros_like(n)
    g[1:] = gd_n0_m3 * (n[1:] / 0.1) ** -waviness
    c = (rng.normal(size=n.size) + 1j * rng.normal(size=n.size)) * np.sqrt(g * n[1] / 4)
    return np.fft.irfft(c, n_samples) * n_samples


def test_class_limits_are_iso_8608s():
    limits = class_limits()
    assert limits["A"] == (0.0, pytest.approx(32e-6, rel=1e-14))
    assert limits["B"] == (pytest.approx(32e-6, rel=1e-14), pytest.approx(128e-6, rel=1e-14))
    assert limits["H"] == (pytest.approx(131072e-6, rel=1e-14), np.inf)
    assert iso8608_class(31.9e-6) == "A" and iso8608_class(32.1e-6) == "B" and iso8608_class(1.0) == "H"
    with pytest.raises(ParameterError, match="gd_n0_m3"):
        iso8608_class(0.0)


@pytest.mark.parametrize("road_class", list(ISO_TABLE))
def test_synthetic_class_is_recognised(road_class):
    gd = ISO_TABLE[road_class] * 1e-6
    y = spatial_road(gd, 2.0, 200.0, 0.05, np.random.default_rng(list(ISO_TABLE).index(road_class)))
    fit = fit_iso8608(y, 0.05)
    assert fit.road_class == road_class
    # within the stated scatter: 3 standard deviations of ln G_d(n0) (one profile; Monte Carlo below)
    assert abs(np.log(fit.gd_n0_m3 / gd)) < 3 * fit.gd_n0_rel_std
    assert 0.1 < fit.gd_n0_rel_std < 0.3  # 200 m: 7 Welch averages of 50 m, bands from 0.08 cycle/m
    assert fit.band_cpm == (pytest.approx(0.08), 2.83)


def test_waviness_of_a_w2_road():
    fit = fit_iso8608(spatial_road(256e-6, 2.0, 1000.0, 0.05, np.random.default_rng(42)), 0.05)
    assert abs(fit.waviness - 2.0) < 0.1  # the bound; the stated σ_w of 1 km is ~0.026
    assert abs(fit.waviness - 2.0) < 3 * fit.waviness_std


def test_stated_scatter_matches_monte_carlo():
    # 200 seeded 200 m class C roads (w = 2.5: not the nominal 2, to exercise the leakage model)
    rng = np.random.default_rng(2026)
    fits = [fit_iso8608(spatial_road(256e-6, 2.5, 200.0, 0.05, rng), 0.05) for _ in range(200)]
    log_ratio = np.log([f.gd_n0_m3 / 256e-6 for f in fits])
    waviness = np.array([f.waviness for f in fits])
    stated = fits[0].gd_n0_rel_std
    # the stated σ of ln G_d(n0) from the Welch degrees of freedom: the sample σ of 200 fits has a
    # sampling error of 1/sqrt(400) = 5 %; 15 % allows that three times
    assert np.std(log_ratio) == pytest.approx(stated, rel=0.15)
    assert np.std(waviness) == pytest.approx(fits[0].waviness_std, rel=0.15)
    # unbiased to a small part of the scatter: 0.25 σ (the mean's own error is 0.07 σ)
    assert abs(np.mean(log_ratio)) < 0.25 * stated
    assert abs(np.mean(waviness) - 2.5) < 0.25 * fits[0].waviness_std
    # the departure of a true power law is its statistical scatter (RMS over the fits within 15 %)
    departure = np.sqrt(np.mean([f.departure_log10**2 for f in fits]))
    assert departure == pytest.approx(fits[0].departure_expected_log10, rel=0.15)


def test_departure_of_a_road_that_is_no_power_law():
    rng = np.random.default_rng(5)
    # a swell (w = 1) under short-wave roughness (w = 3) crossing over at 0.3 cycle/m: a bent spectrum
    y = spatial_road(256e-6, 1.0, 1000.0, 0.05, rng) + spatial_road(256e-6 * 9, 3.0, 1000.0, 0.05, rng)
    fit = fit_iso8608(y, 0.05)
    assert fit.departure_log10 > 3 * fit.departure_expected_log10


def test_busctrls_own_synthesis_is_classed_c():
    # busctrl's temporal synthesis (eqs 19-22) at 80 km/h, read along the road, x = V t: 0.5-50 Hz is
    # 0.0225-2.25 cycle/m, so the fit's band is kept inside it
    road = iso8608_road("C", 80 / 3.6)
    dx = 0.05
    t = np.arange(round(300 / dx)) * dx / road.speed
    y = synthesize(road, t, rng=3).wheel("front_left")
    fit = fit_iso8608(y, dx, band_cpm=(0.0225, 2.0))
    assert fit.road_class == "C"
    assert abs(np.log(fit.gd_n0_m3 / 256e-6)) < 3 * fit.gd_n0_rel_std
    assert abs(fit.waviness - 2.0) < 3 * fit.waviness_std


def test_refusals():
    with pytest.raises(ParameterError, match="fewer than 3 third-octave bands"):
        fit_iso8608(np.random.default_rng(0).normal(size=100), 2.0)  # 198 m at 2 m: 0.08-0.125 cycle/m
    with pytest.raises(ParameterError, match="more than an octave above n0"):
        fit_iso8608(np.random.default_rng(0).normal(size=100), 0.5)  # 49.5 m: segments of 12 m, from 0.32
    with pytest.raises(ParameterError, match="PSD is zero"):
        fit_iso8608(0.01 * np.arange(4000.0), 0.05)
    with pytest.raises(ParameterError, match="segment_m"):
        fit_iso8608(np.zeros(4000), 0.05, segment_m=1000.0)
