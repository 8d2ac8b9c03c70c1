"""Classical absorber optima on an undamped single-DOF primary: closed forms against the optimisers."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl.design.den_hartog import (
    den_hartog_harmonic,
    h2_white_noise_force,
    nishihara_asami_harmonic,
    optimize_sdof_h2,
    optimize_sdof_hinf,
)
from busctrl.errors import ParameterError


def test_hinf_optimiser_reproduces_den_hartog_to_one_percent():
    # Den Hartog: f = 1/(1+μ), ζ = sqrt(3μ/(8(1+μ)³)). His ζ is an approximation whose error
    # grows like μ (relative), so the 1 % check is made at μ = 0.005 (error ~0.5 %).
    mu = 0.005
    result = optimize_sdof_hinf(mu)
    f, zeta = den_hartog_harmonic(mu)
    assert result.f == pytest.approx(f, rel=0.01)
    assert result.zeta == pytest.approx(zeta, rel=0.01)


@pytest.mark.parametrize("mu", [0.05, 0.1, 0.2])
def test_hinf_optimiser_reproduces_exact_minimax(mu):
    # Nishihara & Asami (2002) is the exact minimax optimum; the optimiser uses the exact
    # H-infinity norm (control.linfnorm), Nelder-Mead xatol 1e-9 in ln f, ln ζ: 1e-5 is loose.
    result = optimize_sdof_hinf(mu)
    f, zeta = nishihara_asami_harmonic(mu)
    assert result.f == pytest.approx(f, rel=1e-5)
    assert result.zeta == pytest.approx(zeta, rel=1e-5)
    # Den Hartog's tuning is still within 0.02 % of the exact one ...
    assert den_hartog_harmonic(mu)[0] == pytest.approx(f, rel=2e-4)


def test_den_hartog_damping_underestimates_exact_optimum():
    # ... but his damping ratio is about μ relative below the exact one (10 % at μ = 0.1)
    dh, exact = den_hartog_harmonic(0.1)[1], nishihara_asami_harmonic(0.1)[1]
    assert exact / dh - 1 == pytest.approx(0.105, abs=0.002)


@pytest.mark.parametrize("mu", [0.005, 0.05, 0.1, 0.2])
def test_h2_optimiser_reproduces_closed_form(mu):
    # white-noise force: f = sqrt(1+μ/2)/(1+μ), ζ = sqrt(μ(1+3μ/4)/(4(1+μ)(1+μ/2))), exact;
    # the variance is exact (control.lyap), so only the optimiser tolerance remains (1e-5 loose)
    result = optimize_sdof_h2(mu)
    f, zeta = h2_white_noise_force(mu)
    assert result.f == pytest.approx(f, rel=1e-5)
    assert result.zeta == pytest.approx(zeta, rel=1e-5)


def test_equal_peaks_at_the_exact_optimum():
    # the minimax optimum has two equal peaks of height sqrt(1 + 2/μ) to first order (Den Hartog)
    mu = 0.05
    result = optimize_sdof_hinf(mu)
    assert result.objective == pytest.approx(np.sqrt(1 + 2 / mu), rel=0.01)  # first-order formula


@pytest.mark.parametrize("bad", [0.0, -0.1, float("nan"), float("inf")])
def test_bad_mass_ratio_rejected(bad):
    with pytest.raises(ParameterError, match="mu"):
        den_hartog_harmonic(bad)
