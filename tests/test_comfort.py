"""ISO 2631-1 weightings and comfort metrics against the standard's table and closed forms."""

from __future__ import annotations

import re

import control as ct
import numpy as np
import pytest

from busctrl import ParameterError
from busctrl.analysis.comfort import (
    comfort_reaction,
    comfort_reactions,
    crest_factor,
    mtvv,
    running_rms,
    vdv,
    wd_filter,
    wd_weighting,
    weight_signal,
    weighted_rms,
    wk_filter,
    wk_weighting,
)

# ISO 2631-1:1997 Table 3, Wk weighting factors (x1000 in the standard), at the nominal
# one-third-octave frequencies. Checked against the standard's filter formula (Annex A): all agree to < 0.3 %.
WK_TABLE = [(0.1, 0.0312), (0.25, 0.182), (0.5, 0.418), (1.0, 0.482), (1.6, 0.494), (2.0, 0.531),
            (3.15, 0.804), (4.0, 0.967), (5.0, 1.039), (6.3, 1.054), (8.0, 1.036), (10.0, 0.988),
            (12.5, 0.902), (16.0, 0.768), (20.0, 0.636), (25.0, 0.513), (31.5, 0.405), (40.0, 0.314),
            (50.0, 0.246), (63.0, 0.186), (80.0, 0.132), (100.0, 0.0887)]
# Wd factors (same table): 0.5 Hz 0.853, 1 Hz 1.011, 2 Hz 0.890, 4 Hz 0.512
WD_TABLE = [(0.5, 0.853), (1.0, 1.011), (2.0, 0.890), (4.0, 0.512)]


@pytest.mark.parametrize(("f_hz", "factor"), WK_TABLE)
def test_wk_matches_the_standards_table(f_hz, factor):
    # 1 %: the table is rounded to 3 digits and tabulated at nominal band frequencies
    assert abs(wk_weighting(f_hz)) == pytest.approx(factor, rel=0.01)


@pytest.mark.parametrize(("f_hz", "factor"), WD_TABLE)
def test_wd_matches_the_standards_table(f_hz, factor):
    assert abs(wd_weighting(f_hz)) == pytest.approx(factor, rel=0.01)


@pytest.mark.parametrize(("flt", "resp", "order"), [(wk_filter, wk_weighting, 8), (wd_filter, wd_weighting, 6)])
def test_transfer_function_equals_the_formula(flt, resp, order):
    # same rational function, two evaluations: agreement to rounding (1e-12)
    W = flt()
    assert isinstance(W, ct.TransferFunction) and W.ninputs == W.noutputs == 1
    assert len(W.den[0][0]) - 1 == order
    assert np.all(np.real(W.poles()) < 0)
    f = np.logspace(-1, 2.5, 40)
    np.testing.assert_allclose(W(2j * np.pi * f), resp(f), rtol=1e-12)
    assert W.input_labels == ["a"] and W.output_labels == ["a_w"]


def test_periodic_sine_is_weighted_by_the_analogue_gain_and_phase():
    # pad_s = 0 treats the record as one period: a sine with a whole number of periods comes out
    # as |W|·sin(ωt + ∠W) to rounding (1e-12)
    fs, f0 = 500.0, 4.0
    t = np.arange(int(10 * fs)) / fs
    W = wk_weighting(f0)
    aw = weight_signal(np.sin(2 * np.pi * f0 * t), fs, "k", pad_s=0.0)
    np.testing.assert_allclose(aw, abs(W) * np.sin(2 * np.pi * f0 * t + np.angle(W)), rtol=0, atol=1e-12)


def test_record_from_rest_reaches_the_analogue_steady_state():
    # zero padding: the response from rest. After 20 s the analogue transient (e^{-1.78 t}) is
    # gone; what remains (~1e-6) are the sinc tails of the band-limited start, so 1e-5.
    fs, f0 = 1000.0, 6.3
    t = np.arange(int(40 * fs)) / fs
    W = wk_weighting(f0)
    aw = weight_signal(np.sin(2 * np.pi * f0 * t), fs, "k")
    steady = abs(W) * np.sin(2 * np.pi * f0 * t + np.angle(W))
    late = t > 20
    np.testing.assert_allclose(aw[late], steady[late], rtol=0, atol=1e-5)


def test_weighting_agrees_with_forced_response_of_the_analogue_filter(rng):
    # a smooth random signal (sum of sines below 20 Hz, starting from zero) at 2 kHz:
    # forced_response interpolates linearly, error ~ (ωh)²/12 ≈ 1e-4 of the peak; allow 1e-3
    fs = 2000.0
    t = np.arange(int(30 * fs)) / fs
    f = rng.uniform(0.5, 20, 30)
    ph = rng.uniform(0, 2 * np.pi, 30)
    a = np.sum(np.sin(2 * np.pi * f[:, None] * t) * np.cos(ph[:, None]), axis=0) * np.sin(np.pi * t / 30) ** 2
    aw = weight_signal(a, fs, "k")
    ref = np.asarray(ct.forced_response(wk_filter(), t, a).outputs)
    assert np.max(np.abs(aw - ref)) < 1e-3 * np.max(np.abs(ref))


def test_rms_vdv_mtvv_crest_of_a_sine_in_closed_form():
    # a sine of amplitude a over T (whole periods, fs a multiple of 4f): RMS a/√2,
    # VDV = a·(3T/8)^(1/4) (mean of sin⁴ is 3/8), running RMS over 1 s = a/√2 everywhere,
    # crest factor √2 (the samples hit the peak)
    a, f0, fs, T = 0.8, 2.0, 400.0, 30.0
    t = np.arange(int(T * fs)) / fs
    x = a * np.sin(2 * np.pi * f0 * t)
    assert weighted_rms(x, fs, None) == pytest.approx(a / np.sqrt(2), rel=1e-12)
    assert vdv(x, fs, None) == pytest.approx(a * (3 * T / 8) ** 0.25, rel=1e-12)
    assert mtvv(x, fs, None) == pytest.approx(a / np.sqrt(2), rel=1e-12)
    np.testing.assert_allclose(running_rms(x, fs, None), a / np.sqrt(2), rtol=1e-10)
    assert crest_factor(x, fs, None) == pytest.approx(np.sqrt(2), rel=1e-12)


def test_weighted_metrics_of_a_sine_scale_with_the_weighting():
    # periodic record through Wk: every metric scales by |Wk(f)| (phase does not matter)
    a, f0, fs, T = 1.0, 5.0, 500.0, 20.0
    t = np.arange(int(T * fs)) / fs
    x = a * np.sin(2 * np.pi * f0 * t)
    g = abs(wk_weighting(f0))
    aw = weight_signal(x, fs, "k", pad_s=0.0)
    assert weighted_rms(aw, fs, None) == pytest.approx(g * a / np.sqrt(2), rel=1e-10)
    assert vdv(aw, fs, None) == pytest.approx(g * a * (3 * T / 8) ** 0.25, rel=1e-10)


def test_mtvv_finds_a_one_second_burst():
    # 10 s of zeros with a 1 s burst of amplitude 2 (whole periods): the 1 s running RMS peaks
    # at exactly 2/√2 over the burst; the overall RMS is 2/√2·sqrt(1/10)
    fs = 1000.0
    t = np.arange(int(10 * fs)) / fs
    x = np.where((t >= 4) & (t < 5), 2.0 * np.sin(2 * np.pi * 3 * t), 0.0)
    assert mtvv(x, fs, None) == pytest.approx(np.sqrt(2), rel=1e-9)
    assert weighted_rms(x, fs, None) == pytest.approx(np.sqrt(2) * np.sqrt(0.1), rel=1e-9)


def test_metrics_accept_several_signals():
    fs = 200.0
    t = np.arange(int(5 * fs)) / fs
    x = np.vstack([np.sin(2 * np.pi * 2 * t), 3 * np.sin(2 * np.pi * 2 * t)])
    np.testing.assert_allclose(weighted_rms(x, fs, None), [1 / np.sqrt(2), 3 / np.sqrt(2)], rtol=1e-12)
    assert weight_signal(x, fs, "d").shape == x.shape


@pytest.mark.parametrize(
    ("a_w", "label"),
    [
        (0.0, "not uncomfortable"),
        (0.2, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.4, "a little uncomfortable"),
        (0.55, "a little uncomfortable to fairly uncomfortable"),
        (0.7, "fairly uncomfortable"),
        (0.9, "fairly uncomfortable to uncomfortable"),
        (1.1, "uncomfortable"),
        (1.3, "uncomfortable to very uncomfortable"),
        (1.8, "very uncomfortable"),
        (2.2, "very uncomfortable to extremely uncomfortable"),
        (5.0, "extremely uncomfortable"),
    ],
)
def test_comfort_reactions_follow_annex_c(a_w, label):
    assert comfort_reaction(a_w) == label
    assert 1 <= len(comfort_reactions(a_w)) <= 2


def test_bad_inputs_are_rejected():
    x = np.zeros(100)
    with pytest.raises(ParameterError, match="weighting = 'x'"):
        weight_signal(x, 100.0, "x")
    with pytest.raises(ParameterError, match=re.escape("fs = 0.0 Hz")):
        weighted_rms(x, 0.0)
    with pytest.raises(ParameterError, match="must be finite"):
        vdv(np.array([0.0, np.nan, 1.0]), 100.0)
    with pytest.raises(ParameterError, match=re.escape("a_w = -0.1 m/s²")):
        comfort_reaction(-0.1)
    with pytest.raises(ParameterError, match="longer than the record"):
        mtvv(x, 1000.0)
    with pytest.raises(ParameterError, match="identically zero"):
        crest_factor(x, 100.0, None)
    with pytest.raises(ParameterError, match="f_hz"):
        wk_weighting(-1.0)


def _sine_response(fs: float = 400.0, T: float = 12.0) -> tuple[ct.TimeResponseData, np.ndarray, np.ndarray]:
    """python-control's response of two static gains to a 2 Hz sine, on a uniform grid."""
    t = np.arange(int(T * fs)) / fs
    u = np.sin(2 * np.pi * 2.0 * t)
    gains = ct.ss([], [], [], [[0.8], [2.5]], inputs=["u"], outputs=["a_p1", "a_p2"], name="gains")
    return ct.forced_response(gains, t, u), t, u


def test_metrics_take_a_time_response_and_an_output_name():
    resp, t, u = _sine_response()
    fs = 1.0 / (t[1] - t[0])
    a1, a2 = 0.8 * u, 2.5 * u
    # the rate comes from the grid (1/mean step: equal to 1/(t1 - t0) up to rounding)
    assert weighted_rms(resp, "a_p1") == pytest.approx(weighted_rms(a1, fs), rel=1e-12)
    assert vdv(resp, "a_p2") == pytest.approx(vdv(a2, fs), rel=1e-12)
    assert mtvv(resp, "a_p1", None) == pytest.approx(mtvv(a1, fs, None), rel=1e-12)
    assert crest_factor(resp, "a_p2") == pytest.approx(crest_factor(a2, fs), rel=1e-12)
    np.testing.assert_allclose(running_rms(resp, "a_p1", tau_s=0.5), running_rms(a1, fs, tau_s=0.5), rtol=1e-12)
    # several names give one value per name, in the order asked
    np.testing.assert_allclose(weighted_rms(resp, ["a_p2", "a_p1"], None),
                               weighted_rms(np.vstack([a2, a1]), fs, None), rtol=1e-12)
    # the closed form of an unweighted sine: amplitude/√2
    assert weighted_rms(resp, "a_p2", None) == pytest.approx(2.5 / np.sqrt(2), rel=1e-12)


def test_metrics_of_a_simulated_bus_equal_the_array_form():
    from busctrl import build_bus, simulate, synthesize
    from busctrl.road.profiles import paper_road

    t = np.arange(3001) / 1000.0
    resp = simulate(build_bus(), synthesize(paper_road(), t, rng=4))
    a = resp.y[resp.output_labels.index("a_p1")]
    assert weighted_rms(resp, "a_p1") == pytest.approx(weighted_rms(a, 1000.0), rel=1e-12)
    assert vdv(resp, "a_p1") == pytest.approx(vdv(a, 1000.0), rel=1e-12)


def test_a_time_response_needs_a_uniform_grid_and_a_known_output():
    resp, t, u = _sine_response(fs=100.0, T=3.0)
    with pytest.raises(ParameterError, match=r"output\(s\) \['a_p9'\] not in this response"):
        weighted_rms(resp, "a_p9")
    with pytest.raises(ParameterError, match="name the output"):
        weighted_rms(resp)
    t2 = np.concatenate([t[:150], t[150:] + 0.003])  # one step longer than the others
    gains = ct.ss([], [], [], [[1.0]], inputs=["u"], outputs=["a"])
    uneven = ct.TimeResponseData(t2, u[None, :], output_labels=["a"], issiso=False)
    with pytest.raises(ParameterError, match="not uniform"):
        weighted_rms(uneven, "a")
    # one output: its name may be left out
    assert weighted_rms(ct.forced_response(gains, t, u), weighting=None) == pytest.approx(1 / np.sqrt(2), rel=1e-12)
    with pytest.raises(ParameterError, match="sampling rate"):
        weighted_rms(np.zeros(10))
    with pytest.raises(ParameterError, match=r"needs a control\.TimeResponseData"):
        weighted_rms(np.zeros(10), "a_p1")
