"""The ISO 2631-5 dose chain against hand computations on synthetic shock trains whose peaks are known."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl.analysis.shock import count_peaks, crest_factor_note, risk_factor, shock_dose

FS = 1000.0


def shock_train(peaks, *, rebound=0.4, width_s=0.05, gap_s=0.45):
    """Half-sine pulses up (the given peaks) each followed by a smaller half-sine down, then rest."""
    tau = np.arange(0.0, width_s, 1 / FS)
    pulse = np.sin(np.pi * (tau + 0.5 / FS) / width_s)  # samples at the half-step: the crest sits between two
    parts = []
    for p in peaks:
        parts += [p * pulse, -rebound * p * pulse, np.zeros(int(gap_s * FS))]
    return np.concatenate(parts)


def test_peaks_are_the_positive_half_cycles():
    a = shock_train([2.0, 5.0, 3.0])
    # one peak per upward pulse (the downward rebounds are not counted); the samples sit at (k + 1/2)/fs,
    # so the sampled crest of sin(π t / 50 ms) is sin(π·24.5/50) = cos(π/100)
    assert count_peaks(a) == pytest.approx(np.array([2.0, 5.0, 3.0]) * np.cos(np.pi / 100), rel=1e-12)


def test_dose_chain_by_hand():
    peaks = [2.0, 5.0, 3.0, 4.0]
    a = shock_train(peaks)
    sampled = count_peaks(a)
    t_m = a.size / FS
    d = shock_dose(a, FS, daily_exposure_s=8 * 3600.0, days_per_year=240, years=1, start_age=20)
    d_z = np.sum(sampled**6) ** (1 / 6)  # ISO 2631-5: D = (Σ A_i⁶)^(1/6)
    assert d.peaks == 4
    assert d.acceleration_dose_m_s2 == pytest.approx(d_z, rel=1e-12)
    # and it is within the sampling of the crest of the exact (5⁶ + 4⁶ + 3⁶ + 2⁶)^(1/6) = 5.4897 m/s²
    assert d.acceleration_dose_m_s2 == pytest.approx((5**6 + 4**6 + 3**6 + 2**6) ** (1 / 6), rel=2e-3)
    d_zd = d_z * (8 * 3600.0 / t_m) ** (1 / 6)
    assert d.daily_dose_m_s2 == pytest.approx(d_zd, rel=1e-12)
    assert d.compression_dose_MPa == pytest.approx(0.032 * d_zd, rel=1e-12)
    s_ui = 6.75 - 0.066 * (20 + 1)  # MPa, at age b + i with i = 1
    assert d.risk_factor == pytest.approx(0.032 * d_zd * 240 ** (1 / 6) / (s_ui - 0.25), rel=1e-12)


def test_risk_factor_sums_the_years():
    s_ed = 0.5
    years = np.arange(1, 11)
    hand = np.sum((s_ed * 240 ** (1 / 6) / (6.75 - 0.066 * (30 + years) - 0.25)) ** 6) ** (1 / 6)
    assert risk_factor(s_ed, years=10, start_age=30) == pytest.approx(hand, rel=1e-12)


def test_no_positive_peak_no_dose():
    d = shock_dose(-np.abs(np.sin(np.arange(1000) / 50)), FS)
    assert d.peaks == 0 and d.acceleration_dose_m_s2 == 0.0 and d.risk_factor == 0.0


def test_crest_factor_note():
    assert crest_factor_note(8.9) is None and crest_factor_note(None) is None
    assert "VDV or MTVV" in crest_factor_note(9.5)
