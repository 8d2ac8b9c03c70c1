"""ISO 8041-1 weightings of busctrl.recordings: a sine at every one-third-octave band centre through `evaluate`.

Expected values: the design-goal transfer functions of ISO 8041-1 Annex B (= ISO 2631-1 Annex A,
Table A.1 parameters), written out here from the standard's formulas, independently of
busctrl.analysis.comfort. Tolerances: ISO 8041-1 Table 5 (+12 %/−11 % at the band centres of the
nominal range 0.5-80 Hz).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal

from busctrl.errors import ParameterError
from busctrl.recordings import Recording, evaluate
from busctrl.recordings.weighting import MIN_SAMPLE_RATE_HZ, third_octave_centres, tolerance, weight, weighting_sos

# ISO 2631-1 Table A.1 / ISO 8041-1 Table B.1: f1, f2, f3, f4, Q4, f5, Q5, f6, Q6 [Hz, -]
_TABLE = {"k": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
          "d": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None)}
CENTRES = third_octave_centres(0.5, 80.0)


def design_goal(f_hz: np.ndarray, name: str) -> np.ndarray:
    """|H_h·H_l·H_t·H_s| of ISO 2631-1 eqs (A.1)-(A.4) at ``f_hz``."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = _TABLE[name]
    s = 2j * np.pi * np.asarray(f_hz)
    w = {k: 2 * np.pi * v for k, v in (("1", f1), ("2", f2), ("3", f3), ("4", f4))}
    h = 1 / (1 + math.sqrt(2) * w["1"] / s + (w["1"] / s) ** 2)           # (A.1) high-pass
    h = h / (1 + math.sqrt(2) * s / w["2"] + (s / w["2"]) ** 2)          # (A.2) low-pass
    h = h * (1 + s / w["3"]) / (1 + s / (q4 * w["4"]) + (s / w["4"]) ** 2)  # (A.3) a-v transition
    if f5 is not None:                                                   # (A.4) upward step
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        h = h * (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2) * (w5 / w6) ** 2
    return np.abs(h)


def _sine_ratios(fs: float, realisation: str = "fft") -> tuple[np.ndarray, np.ndarray]:
    """a_w / a_rms of a unit sine at every band centre, z (Wk) and x (Wd), through `evaluate`."""
    duration_s = 100.0  # 50 periods at 0.5 Hz: the start-up transient of the 0.4 Hz high-pass is < 0.4 % of a_w
    t = np.arange(round(duration_s * fs)) / fs
    chans = {}
    for i, f in enumerate(CENTRES):
        chans[f"s{i}_z"] = np.sin(2 * np.pi * f * t)
        chans[f"s{i}_x"] = np.sin(2 * np.pi * f * t)
    ev = evaluate(Recording(chans, fs), realisation=realisation)
    a_rms = 1 / math.sqrt(2)
    rz = np.array([ev.points[f"s{i}"].axes["z"].a_w_m_s2 / a_rms for i in range(CENTRES.size)])
    rx = np.array([ev.points[f"s{i}"].axes["x"].a_w_m_s2 / a_rms for i in range(CENTRES.size)])
    return rz / design_goal(CENTRES, "k"), rx / design_goal(CENTRES, "d")


@pytest.mark.parametrize("fs", [200.0, 256.0, 500.0, 1000.0])
def test_sine_at_every_band_centre_within_iso8041_tolerance(fs):
    rz, rx = _sine_ratios(fs)
    lo, hi = tolerance(CENTRES)
    # ISO 8041-1 Table 5: +12 % / -11 % at the band centres of the nominal range
    assert np.all((rz >= lo) & (rz <= hi)), rz
    assert np.all((rx >= lo) & (rx <= hi)), rx
    # the frequency-sampled realisation has no warping: its error is the record's start-up
    # transient only (measured: largest 0.26 % (Wk) and 0.32 % (Wd), at 0.5 Hz), within 1 % at every rate
    assert np.max(np.abs(rz - 1)) < 0.01
    assert np.max(np.abs(rx - 1)) < 0.01


def test_sine_through_the_recursive_weighting_at_1khz_within_1_percent():
    rz, rx = _sine_ratios(1000.0, "iir")
    # bilinear warping at 80 Hz, 1 kHz: measured 0.986 of the goal; the 1 % is met below
    # 63 Hz, and the Table 5 tolerance everywhere
    lo, hi = tolerance(CENTRES)
    assert np.all((rz >= lo) & (rz <= hi)) and np.all((rx >= lo) & (rx <= hi))
    below = CENTRES < 60
    assert np.max(np.abs(rz[below] - 1)) < 0.01 and np.max(np.abs(rx[below] - 1)) < 0.01


@pytest.mark.parametrize("fs", [500.0, 1000.0, 2000.0])
@pytest.mark.parametrize("name", ["k", "d"])
def test_recursive_weighting_response_within_tolerance(fs, name):
    sos = weighting_sos(name, fs)
    f = third_octave_centres(0.25, 100.0)
    _, h = scipy.signal.sosfreqz(sos, worN=f, fs=fs)
    ratio = np.abs(h) / design_goal(f, name)
    lo, hi = tolerance(f)
    assert np.all((ratio >= lo) & (ratio <= hi)), ratio


@pytest.mark.parametrize("fs", [200.0, 256.0, 400.0])
def test_recursive_weighting_refused_where_it_leaves_the_tolerance(fs):
    # bilinear warping near Nyquist: at 256 Hz the recursive Wk is 0.76 of the goal at 80 Hz
    with pytest.raises(ParameterError, match="fft"):
        weighting_sos("k", fs)


def test_lowest_sample_rate_refused():
    assert MIN_SAMPLE_RATE_HZ == pytest.approx(2 * 80 * 10**0.05, abs=0.5)  # the 80 Hz band's upper edge, twice
    x = np.zeros((1, 2000))
    with pytest.raises(ParameterError, match="180 Hz"):
        weight(x, 150.0, "k")
    t = np.arange(2000) / 150.0
    with pytest.raises(ParameterError, match="sample rate"):
        evaluate(Recording({"driver_z": np.sin(t)}, 150.0))
