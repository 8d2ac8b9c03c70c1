"""IRI (ASTM E1926): closed forms for sinusoids and ramps, linearity, and two independent golden cars."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from busctrl.errors import ParameterError
from busctrl.road.iri import iri, iri_segments, rectified_slope
from busctrl.road.measured import MeasuredProfile

# ASTM E1926, the golden car per unit sprung mass, typed again here from the standard (not imported)
K1, K2, C, MU = 653.0, 63.3, 6.0, 0.15
V = 80.0 / 3.6  # m/s
BASE = 0.25  # m, the moving average


def _golden_car_state_space():
    """The quarter car's equations of motion, sprung mass 1 and unsprung mass μ, in state-space form."""
    # z_s'' = -k2 (z_s - z_u) - c (z_s' - z_u');  μ z_u'' = k2 (z_s - z_u) + c (z_s' - z_u') - k1 (z_u - r)
    a = np.zeros((4, 4))
    a[0, 1] = a[2, 3] = 1.0
    a[1] = [-K2, -C, K2, C]
    a[3] = np.array([K2, C, -(K1 + K2), -C]) / MU
    b = np.array([0.0, 0.0, 0.0, K1 / MU])
    return a, b


def _closed_form_sinusoid(amplitude_m, wavelength_m, dx_m):
    """IRI [m/km] of ``A sin(2πx/λ)`` from the golden car's frequency response.

    The car is linear, so in steady state ``(ż_s − ż_u)/V`` is a sinusoid; the mean of its magnitude is
    ``2/π`` of its amplitude. Its amplitude is the slope amplitude ``Aκ`` times the moving average's gain
    ``sinc(κB/2)``, the standard's constant slope over each step (a zero-order hold, gain ``sinc(κ dx/2)``),
    and the car's gain ``|H(jω)|`` from slope to ``Z1 − Z3`` at ``ω = κV``.
    """
    a, b = _golden_car_state_space()
    kappa = 2 * np.pi / wavelength_m
    h = np.array([1.0, 0, -1, 0]) @ np.linalg.solve(1j * kappa * V * np.eye(4) - a, b)
    base = max(1, round(BASE / dx_m)) * dx_m
    gain = np.sinc(kappa * base / 2 / np.pi) * np.sinc(kappa * dx_m / 2 / np.pi) * abs(h)  # np.sinc(x) = sin(πx)/πx
    return 1000.0 * 2 / np.pi * amplitude_m * kappa * abs(gain)


@pytest.mark.parametrize("wavelength_m", [1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0])
def test_sinusoid_matches_the_frequency_response(wavelength_m):
    dx = 0.01
    x = np.arange(round(wavelength_m * np.ceil(3000 / wavelength_m) / dx) + 1) * dx  # whole periods, ≥ 3 km
    y = 2e-3 * np.sin(2 * np.pi * x / wavelength_m)
    expected = _closed_form_sinusoid(2e-3, wavelength_m, dx)
    # 0.5 % (the bound): the start-up transient (the car starts on the first 11 m's slope, not in
    # the sinusoid's steady state) decays over ~7 m of 3 km, and the mean of |.| over 100+ samples per
    # period differs from 2/π by < 1e-4; measured ≤ 0.17 %
    assert iri(y, dx) == pytest.approx(expected, rel=5e-3)


def test_ramp_gives_zero():
    # a constant slope is the car's equilibrium (Z1 = Z3 = slope, from the 11 m initialisation on):
    # the rectified slope is rounding only, ~1e-16 of the slope 0.03, times 1000 for m/km
    x = np.arange(4001) * 0.05
    assert iri(0.03 * x + 1.0, 0.05) < 1e-10


def test_linear_in_amplitude():
    rng = np.random.default_rng(11)
    y = np.cumsum(rng.normal(0, 5e-4, 4000))
    # a linear filter of a scaled input: equal to a few roundings (1e-12 relative)
    assert iri(3.7 * y, 0.05) == pytest.approx(3.7 * iri(y, 0.05), rel=1e-12)
    assert iri(-y, 0.05) == pytest.approx(iri(y, 0.05), rel=1e-12)


def _standard_recursion(y, dx):
    """ASTM E1926's published algorithm, sample by sample: ST = e^{A dt}, PR = A⁻¹(ST − I)B."""
    a, b = _golden_car_state_space()
    st = scipy.linalg.expm(a * dx / V)
    pr = np.linalg.solve(a, st - np.eye(4)) @ b
    k = max(1, round(BASE / dx))
    i11 = round(11.0 / dx)
    z = np.array([1.0, 0.0, 1.0, 0.0]) * (y[i11] - y[0]) / 11.0
    rs = np.empty(y.size - k)
    for i in range(y.size - k):
        z = st @ z + pr * (y[i + k] - y[i]) / (k * dx)
        rs[i] = abs(z[0] - z[2])
    return rs


def _random_profile(n, dx, seed):
    """A rough road: white slope (elevation PSD ∝ n⁻²) plus a 40 m swell."""
    rng = np.random.default_rng(seed)
    x = np.arange(n) * dx
    return x, np.cumsum(rng.normal(0, 3e-3 * np.sqrt(dx), n)) + 0.02 * np.sin(2 * np.pi * x / 40.0)


@pytest.mark.parametrize("dx", [0.05, 0.25, 0.3])
def test_agrees_with_the_standards_recursion(dx):
    _, y = _random_profile(round(300 / dx), dx, seed=5)
    rs = rectified_slope(y, dx)
    ref = _standard_recursion(y, dx)
    # the same recursion diagonalised: rounding in the eigen-decomposition, ~1e-12 of the signal's scale
    np.testing.assert_allclose(rs, ref, rtol=0, atol=1e-9 * np.max(ref))
    assert iri(y, dx) == pytest.approx(1000 * np.mean(ref), rel=1e-9)


def test_agrees_with_a_continuous_simulation():
    # independent of the discretisation: the golden car as an ODE in distance, dZ/dx = (A Z + B u)/V, integrated
    # by DOP853 over a random profile given as a sum of 150 sinusoids (wavelengths 0.5-60 m, amplitudes ∝ λ
    # as on an ISO 8608 road, random phases); u is the moving average's exact slope, (y(x + B) − y(x))/B
    rng = np.random.default_rng(8)
    kappa = 2 * np.pi / np.geomspace(0.5, 60.0, 150)
    amp = 2e-4 / kappa * rng.uniform(0.5, 1.5, kappa.size)
    phase = rng.uniform(0, 2 * np.pi, kappa.size)
    a, b = _golden_car_state_space()

    def profile(s):
        return np.sin(np.multiply.outer(s, kappa) + phase) @ amp

    def slope(s):
        return (profile(s + BASE) - profile(s)) / BASE

    dx, length = 0.05, 200.0
    z0 = np.array([1.0, 0.0, 1.0, 0.0]) * (profile(11.0) - profile(0.0)) / 11.0
    end = length - BASE
    sol = solve_ivp(lambda s, z: (a @ z + b * slope(s)) / V, (0.0, end), z0, method="DOP853",
                    rtol=1e-8, atol=1e-11, dense_output=True)
    s = np.linspace(0.0, end, 40001)
    zs = sol.sol(s)
    reference = 1000 * np.trapezoid(np.abs(zs[0] - zs[2]), s) / end
    # 1 % (the bound): the standard holds the slope constant over each 5 cm step (a zero-order hold,
    # gain sinc(κ dx/2) ≥ 0.99 at 0.5 m) where the ODE sees it vary; measured 0.04 %
    assert iri(profile(np.arange(round(length / dx) + 1) * dx), dx) == pytest.approx(reference, rel=1e-2)


def test_segments_and_tracks():
    _, y = _random_profile(4401, 0.05, seed=2)  # 220 m
    start, end, values = iri_segments(y, 0.05, 100.0)
    assert np.allclose(start, [0, 100, 200]) and np.allclose(end[:2], [100, 200])
    # the covered part ends (k − 1)·dx before the last sample: 220 − 0.2 m
    assert end[-1] == pytest.approx(219.8, abs=1e-9)
    whole = iri(y, 0.05)
    # the profile's IRI is the length-weighted mean of its segments' (1e-12: summation order)
    assert np.sum(values * (end - start)) / (end[-1] - start[0]) == pytest.approx(whole, rel=1e-12)
    p = MeasuredProfile(dx_m=0.05, left_m=y, right_m=2 * y, source="test")
    by_track = iri(p)
    assert by_track["left"] == pytest.approx(whole, rel=1e-14)
    assert by_track["right"] == pytest.approx(2 * whole, rel=1e-12)
    np.testing.assert_allclose(iri(p, segment_m=100.0)["left"], values, rtol=1e-14)


def test_refusals():
    with pytest.raises(ParameterError, match="more than 11 m"):
        iri(np.zeros(200), 0.05)
    with pytest.raises(ParameterError, match=r"dx_m = -0\.1"):
        iri(np.zeros(2000), -0.1)
    with pytest.raises(ParameterError, match="dx_m = None"):
        iri(np.zeros(2000))
    with pytest.raises(ParameterError, match="segment_m = 0"):
        iri(np.zeros(2000), 0.05, segment_m=0)
    with pytest.raises(ParameterError, match="finite"):
        iri(np.r_[np.zeros(2000), np.nan], 0.05)
