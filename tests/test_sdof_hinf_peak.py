"""The numerical H-infinity absorber optimum of the single-DOF primary, against Nishihara & Asami."""

from __future__ import annotations

import control as ct
import pytest

from busctrl.design.den_hartog import nishihara_asami_harmonic, optimize_sdof_hinf, sdof_peak, sdof_with_absorber


# SLICOT's linfnorm failed ("QR algorithm did not converge") on these five of 200 mass ratios in [0.001, 0.3]
@pytest.mark.parametrize("mu", [0.001294, 0.003147, 0.003239, 0.003333, 0.004439, 0.3])
def test_optimum_matches_the_closed_form(mu):
    result = optimize_sdof_hinf(mu)
    f, zeta = nishihara_asami_harmonic(mu)
    assert result.f == pytest.approx(f, rel=1e-6)
    assert result.zeta == pytest.approx(zeta, rel=1e-6)


@pytest.mark.parametrize("mu, f, zeta", [(0.05, 0.95, 0.1), (0.2, 0.8, 0.05), (0.01, 1.0, 0.3)])
def test_peak_equals_the_exact_hinf_norm(mu, f, zeta):
    # an independent method where SLICOT converges: the Hamiltonian-based H-infinity norm
    assert sdof_peak(mu, f, zeta) == pytest.approx(ct.linfnorm(sdof_with_absorber(mu, f, zeta))[0], rel=1e-9)


def test_undamped_absorber_has_an_infinite_peak():
    assert sdof_peak(0.05, 1.0, 0.0) == float("inf")
