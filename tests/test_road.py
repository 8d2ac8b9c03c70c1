"""Random road: eq. 23, ISO 8608 classes, synthesis by eqs 19-22 (FFT against the direct sum)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.integrate import quad

from busctrl import BusParameters, ParameterError
from busctrl.model.bus import road_inputs
from busctrl.road.profiles import (
    ISO8608_CLASSES,
    PAPER_SPEED,
    JohannessonRoad,
    PowerLawRoad,
    harmonic_sum,
    iso8608_road,
    paper_road,
    road_harmonics,
    synthesize,
)

L = BusParameters().wheelbase


def test_paper_psd_is_eq23():
    # eq. 23 at 1 Hz: V^(w-1)·Φ0·(ν0/1)^w = V^1.2 · 1.3e-6
    road = paper_road()
    assert road.psd(1.0) == pytest.approx(PAPER_SPEED**1.2 * 1.3e-6, rel=1e-14)
    f = np.array([0.5, 2.0, 10.0, 50.0])
    np.testing.assert_allclose(road.psd(f), PAPER_SPEED**1.2 * 1.3e-6 * f**-2.2, rtol=1e-14)
    # band-limited: zero outside 0.5-50 Hz
    np.testing.assert_array_equal(road.psd([0.0, 0.49, 50.01]), 0.0)


def test_paper_road_is_about_one_centimetre_rms():
    # the paper's Φ0 read as 1.3 cm³ = 1.3e-6 m³ gives about 1 cm RMS
    assert 0.009 < paper_road().rms() < 0.011


@pytest.mark.parametrize("road", [paper_road(), iso8608_road("C", 15.0), JohannessonRoad(waviness=1.0)])
def test_mean_square_is_the_band_integral(road):
    # closed form against adaptive quadrature (1e-10: quad's own tolerance)
    lo, hi = road.band_hz
    numeric, _ = quad(road.psd, lo, hi, epsrel=1e-12, limit=200)
    assert road.mean_square() == pytest.approx(numeric, rel=1e-10)


def test_temporal_psd_is_spatial_psd_seen_at_speed():
    # Φ(Ω) = Φ_s(Ω/V)/V for every power-law road
    for road in (paper_road(12.0), iso8608_road("E", 30.0)):
        n = np.array([0.05, 0.2, 1.0])
        f = road.speed * n
        inside = (f >= road.band_hz[0]) & (f <= road.band_hz[1])
        np.testing.assert_allclose(road.psd(f)[inside] * road.speed, road.spatial_psd(n)[inside], rtol=1e-13)


@pytest.mark.parametrize(("cls", "gd_1e6"), [("A", 16), ("B", 64), ("C", 256), ("D", 1024), ("E", 4096),
                                             ("F", 16384), ("G", 65536), ("H", 262144)])
def test_iso8608_class_values(cls, gd_1e6):
    # ISO 8608 Table: geometric-mean Gd(n0) [1e-6 m³] at n0 = 0.1 cycle/m, waviness 2
    road = iso8608_road(cls, speed=20.0)
    assert road.spatial_psd(0.1) == pytest.approx(gd_1e6 * 1e-6, rel=1e-14)
    assert road.waviness == 2.0 and road.road_class == cls
    # temporal: Gd(n0)·n0²·V/f² [m²/Hz]
    assert road.psd(4.0) == pytest.approx(gd_1e6 * 1e-6 * 0.01 * 20.0 / 16.0, rel=1e-14)
    assert iso8608_road(f"iso-{cls.lower()}", 20.0) == road


def test_harmonics_are_eqs_20_to_22():
    road = paper_road()
    f, amp = road_harmonics(road, 4)
    df = (50.0 - 0.5) / 4
    np.testing.assert_allclose(f, 0.5 + (np.arange(1, 5) - 0.5) * df, rtol=1e-15)
    np.testing.assert_allclose(amp, np.sqrt(2 * road.psd(f) * df), rtol=1e-15)


def test_sum_of_squares_approximates_psd_integral_by_the_midpoint_rule():
    # Σ A_i²/2 = Σ Φ(Ω_i)ΔΩ is the midpoint rule; its error is (ΔΩ²/24)(Φ'(Ω_u) − Φ'(Ω_l)) + O(ΔΩ⁴)
    road = paper_road()
    f, amp = road_harmonics(road, 2000)
    df = f[1] - f[0]
    lo, hi = road.band_hz
    dphi = lambda x: -road.waviness * road.coefficient * x ** (-road.waviness - 1)  # noqa: E731
    predicted = -(df**2 / 24) * (dphi(hi) - dphi(lo))
    err = np.sum(amp**2) / 2 - road.mean_square()
    assert err == pytest.approx(predicted, rel=0.02)  # next term is O(ΔΩ²) smaller relative to this one
    assert abs(err) / road.mean_square() < 5e-4


def test_mean_square_over_a_full_period_is_exactly_sum_of_a_squared_over_two():
    # Band 0.5-50.5 Hz, N = 100: Ω_i = 0.25·(2i+1) Hz, so the profile is 4 s periodic; sampled
    # 4096 times per period (no harmonic at DC or Nyquist) the discrete mean of every cos² is ½
    # and every cross term vanishes: the identity holds to rounding.
    road = JohannessonRoad(band_hz=(0.5, 50.5))
    t = np.arange(4096) * (4.0 / 4096)
    prof = synthesize(road, t, rng=3, n_harmonics=100)
    ms = np.mean(prof.displacement**2, axis=1)
    np.testing.assert_allclose(ms, prof.mean_square_exact(), rtol=1e-12)
    # velocity: Σ (2πΩ_i A_i)²/2
    np.testing.assert_allclose(np.mean(prof.velocity**2, axis=1),
                               np.sum((2 * np.pi * prof.f_hz * prof.amplitude) ** 2) / 2, rtol=1e-12)


def test_long_record_mean_square_matches_psd(rng):
    # 2^17 samples (131 s) of the paper road: the sample mean square of one random realisation
    # differs from Σ A²/2 by the cross terms, O(1/(T·ΔΩ)) ~ a few %; 10% is a loose, seeded bound
    t = np.arange(2**17) * 1e-3
    prof = synthesize(paper_road(), t, rng=rng)
    np.testing.assert_allclose(np.mean(prof.displacement**2, axis=1), paper_road().mean_square(), rtol=0.10)


@pytest.mark.parametrize(
    ("road", "t", "n"),
    [
        (paper_road(), np.arange(6_000) * 1e-3, 2000),  # general grid: chirp-z (Bluestein)
        (paper_road(), 3.7 + np.arange(5_000) * 7e-4, 300),  # offset start, odd step
        (JohannessonRoad(band_hz=(0.5, 50.5)), np.arange(5_000) * 1e-3, 100),  # aligned: ΔΩ·dt = 1/2000
        (paper_road(), np.arange(1_000) * 1e-3, 2000),  # fewer samples than harmonics
    ],
)
def test_fft_equals_direct_sum(road, t, n):
    # both evaluate the same eq. 19 sum; 1e-9 relative to each row's peak is the contract,
    # the FFT path reaches ~1e-12 (the direct sum's own phase rounding at 2π·50·t)
    fast = synthesize(road, t, rng=11, n_harmonics=n, method="fft").as_inputs()
    ref = synthesize(road, t, rng=11, n_harmonics=n, method="direct").as_inputs()
    err = np.max(np.abs(fast - ref), axis=1) / np.max(np.abs(ref), axis=1)
    assert np.all(err < 1e-9)


def test_non_uniform_time_uses_the_direct_sum(rng):
    t = np.sort(rng.uniform(0, 3, 500))
    prof = synthesize(paper_road(), t, rng=5, n_harmonics=50)
    coeff = prof.amplitude * np.exp(1j * prof.phases[0])
    np.testing.assert_allclose(prof.displacement[0], harmonic_sum(coeff, prof.f_hz, t, method="direct")[0],
                               rtol=0, atol=1e-15)
    with pytest.raises(ParameterError, match="uniform time grid"):
        harmonic_sum(coeff, prof.f_hz, t, method="fft")


def test_seeds_are_reproducible():
    t = np.arange(2000) * 1e-3
    a = synthesize(paper_road(), t, rng=42)
    b = synthesize(paper_road(), t, rng=np.random.default_rng(42))
    c = synthesize(paper_road(), t, rng=43)
    np.testing.assert_array_equal(a.displacement, b.displacement)  # exact: the same draws through the same FFTs
    assert not np.allclose(a.displacement, c.displacement)


def test_left_and_right_tracks_have_their_own_phases():
    # Over a full period (see above) the cross term is exact: mean(ξ_L·ξ_R) = Σ A_i² cos(α_Li − α_Ri)/2,
    # which is zero in expectation because the left and right phases are independent draws.
    road = JohannessonRoad(band_hz=(0.5, 50.5))
    t = np.arange(4096) * (4.0 / 4096)
    prof = synthesize(road, t, rng=8, n_harmonics=100)
    assert not np.allclose(prof.phases[0], prof.phases[1])
    cross = np.sum(prof.amplitude**2 * np.cos(prof.phases[0] - prof.phases[1])) / 2
    assert np.mean(prof.wheel("front_left") * prof.wheel("front_right")) == pytest.approx(cross, rel=1e-10, abs=1e-18)
    # the phases are the generator's first 2N uniforms on [0, 2π), left row first
    expected = np.random.default_rng(8).uniform(0, 2 * np.pi, size=(2, 100))
    np.testing.assert_array_equal(prof.phases, expected)


def test_rear_wheels_repeat_the_front_exactly_l_over_v_later():
    # delay l/V = 0.2543 s is not a multiple of dt: evaluating the front on t − l/V (same seed)
    # must give the rear to rounding (phase shift, not sample shifting)
    road = paper_road()
    t = np.arange(5000) * 1e-3
    prof = synthesize(road, t, rng=9)
    assert prof.delays["rear_left"] == pytest.approx(L / road.speed, rel=1e-15)
    shifted = synthesize(road, t - prof.delays["rear_left"], rng=9)
    peak = np.abs(prof.displacement).max()
    np.testing.assert_allclose(prof.wheel("rear_left"), shifted.wheel("front_left"), rtol=0, atol=1e-11 * peak)
    np.testing.assert_allclose(prof.wheel("rear_right"), shifted.wheel("front_right"), rtol=0, atol=1e-11 * peak)
    np.testing.assert_allclose(prof.velocity[2], shifted.velocity[0], rtol=0,
                               atol=1e-11 * np.abs(prof.velocity).max())


def test_velocity_is_the_exact_derivative():
    # central difference with h = 1e-6 s: truncation h²·|ξ'''|/6 and rounding eps·|ξ|/h, both
    # below 1e-6 of the velocity peak
    road, h = paper_road(), 1e-6
    t = np.linspace(0.0, 2.0, 401)
    prof = synthesize(road, t, rng=4, n_harmonics=500)
    plus = synthesize(road, t + h, rng=4, n_harmonics=500)
    minus = synthesize(road, t - h, rng=4, n_harmonics=500)
    fd = (plus.displacement - minus.displacement) / (2 * h)
    np.testing.assert_allclose(prof.velocity, fd, rtol=0, atol=1e-6 * np.abs(prof.velocity).max())


def test_as_inputs_follows_build_bus_road_inputs():
    prof = synthesize(paper_road(), np.arange(10) * 1e-3, rng=1)
    u = prof.as_inputs()
    assert u.shape == (8, 10)
    assert road_inputs() == [f"road_{w}" for w in prof.wheels] + [f"road_rate_{w}" for w in prof.wheels]
    np.testing.assert_array_equal(u[:4], prof.displacement)
    np.testing.assert_array_equal(u[4:], prof.velocity)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": 0.0}, "speed = 0.0 m/s"),
        ({"speed": -5.0}, "speed = -5.0 m/s"),
        ({"speed": float("nan")}, "speed = nan m/s"),
        ({"band_hz": (50.0, 0.5)}, "empty or inverted band"),
        ({"band_hz": (5.0, 5.0)}, "empty or inverted band"),
        ({"band_hz": (0.0, 5.0)}, "f_min > 0"),
        ({"phi0": float("inf")}, "phi0 = inf m³"),
        ({"phi0": -1e-6}, "phi0"),
        ({"waviness": float("nan")}, "waviness = nan"),
        ({"nu0": 0.0}, "nu0 = 0.0 cycle/m"),
    ],
)
def test_bad_road_parameters_are_rejected(kwargs, match):
    with pytest.raises(ParameterError, match=re.escape(match)):
        JohannessonRoad(**kwargs)


def test_bad_synthesis_inputs_are_rejected():
    t = np.arange(10) * 1e-3
    with pytest.raises(ParameterError, match="n_harmonics = 0: must be an integer >= 1"):
        synthesize(paper_road(), t, rng=1, n_harmonics=0)
    with pytest.raises(ParameterError, match="n_harmonics"):
        synthesize(paper_road(), t, rng=1, n_harmonics=2.5)
    with pytest.raises(ParameterError, match="unknown ISO 8608 class"):
        iso8608_road("Z", 20.0)
    with pytest.raises(ParameterError, match="speed = -1 m/s"):
        iso8608_road("A", -1)
    with pytest.raises(ParameterError, match=r"expected a busctrl\.Vehicle"):
        synthesize(paper_road(), t, vehicle=-1.0, rng=1)
    with pytest.raises(ParameterError, match=re.escape("numpy.random.Generator")):
        synthesize(paper_road(), t, rng=None)
    with pytest.raises(ParameterError, match="PowerLawRoad"):
        synthesize("paper", t, rng=1)
    with pytest.raises(ParameterError, match="times must be finite"):
        synthesize(paper_road(), [0.0, np.nan], rng=1)
    with pytest.raises(ParameterError, match="f_hz"):
        paper_road().psd([-1.0])
    assert isinstance(paper_road(), PowerLawRoad)
    assert ISO8608_CLASSES["B"] == 4 * ISO8608_CLASSES["A"]


def test_long_records_are_synthesized_in_blocks(monkeypatch):
    # blocks restart the chirp-z at their own t0: identical to one transform (1e-11 of the peak)
    import busctrl.road.profiles as road_module

    t = 2.0 + np.arange(9000) * 1e-3
    whole = synthesize(paper_road(), t, rng=12).as_inputs()
    monkeypatch.setattr(road_module, "_FFT_BLOCK", 2500)
    blocked = synthesize(paper_road(), t, rng=12).as_inputs()
    np.testing.assert_allclose(blocked, whole, rtol=0, atol=1e-11 * np.abs(whole).max())


def test_cli_road_json_matches_the_library(capsys, tmp_path):
    import json

    from busctrl.cli import main

    png = tmp_path / "road.png"
    assert main(["road", "--json", "--seed", "3", "--duration", "20", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert png.stat().st_size > 0
    t = np.arange(20_001) / 1000.0
    prof = synthesize(paper_road(), t, rng=3)
    for i, w in enumerate(prof.wheels):
        assert out["wheels"][w]["rms_m"] == pytest.approx(np.sqrt(np.mean(prof.displacement[i] ** 2)), rel=1e-12)
        assert out["wheels"][w]["peak_m"] == pytest.approx(np.max(np.abs(prof.displacement[i])), rel=1e-12)
    assert out["model_rms_m"] == pytest.approx(paper_road().rms(), rel=1e-14)
    assert out["delays_s"]["rear_left"] == pytest.approx(L / PAPER_SPEED, rel=1e-14)
    assert out["delays_s"]["front_right"] == 0.0  # exact: (x_front − x_front)/V
    assert out["road"] == "johannesson" and out["seed"] == 3
    # the Welch estimate scatters around eq. 23; averaged over ~2000 bins its ratio is within 10 % of 1
    assert 0.9 < out["psd_ratio_mean"]["left"] < 1.1
    assert 0.9 < out["psd_ratio_mean"]["right"] < 1.1


def test_cli_road_rejects_bad_input(capsys):
    from busctrl.cli import main

    assert main(["road", "--road", "iso-Q"]) == 2
    assert "unknown ISO 8608 class" in capsys.readouterr().err
    assert main(["road", "--speed-kmh", "0"]) == 2
    assert main(["road", "--n-harmonics", "0"]) == 2
    assert "n_harmonics = 0" in capsys.readouterr().err
