"""ISO 8041-1 weighting of recorded accelerations: two digital realisations and their tolerance check.

The design goal of each weighting is the ISO 2631-1 Annex A (= ISO 8041-1 Annex B) transfer
function, :func:`busctrl.analysis.comfort.weighting`. A record sampled at ``fs`` is weighted
by one of two digital realisations:

- ``"fft"`` (the default, and the one :func:`busctrl.analysis.simulation.seat_statistics`
  uses for the model's own records): :func:`busctrl.analysis.comfort.weight_signal`, the
  record zero-padded and multiplied by the design-goal response at the DFT frequencies. It
  is a frequency-sampling realisation: at every DFT bin below the Nyquist frequency its
  gain and phase *are* the design goal, so there is no frequency warping at any sample
  rate and the ISO 8041-1 tolerance is met wherever the record has content. It needs the
  whole record in memory (one FFT per channel).
- ``"iir"``: a causal recursive filter, each second-order section of the design goal
  (band-limiting high-pass and low-pass, a-v transition, upward step) mapped by the
  bilinear transform with its own characteristic frequencies pre-warped, so each section's
  corner is exact. Bilinear warping compresses the response towards the Nyquist frequency
  (the low-pass at 100 Hz cannot be realised at all below 200 Hz), so :func:`weighting_sos`
  checks its own response against the tolerances at every band centre up to the record's
  band limit (the nominal range and the 100 Hz transition band, as far as the Nyquist
  frequency allows) and refuses a sample rate at which it would leave them: it is accepted
  from 500 Hz (:data:`MIN_IIR_SAMPLE_RATE_HZ`; at 400 Hz it is 0.787 of the goal at 100 Hz,
  at 256 Hz 0.757 at 80 Hz). At 1 kHz it is within 1.4 % of the goal up to 80 Hz.

Tolerances (:func:`tolerance`) are those of ISO 8041-1 Table 5 for W_k and W_d as used here:
+12 %/−11 % (±1 dB) at the one-third-octave band centres of the nominal range 0.5-80 Hz,
+26 %/−21 % (±2 dB) at the band centres of the transition bands one octave either side
(0.25-0.4 Hz and 100-160 Hz).

Sample rate: the nominal range ends with the 80 Hz band, whose upper edge is
80·10^(1/20) = 89.8 Hz; a record must resolve that band, so :data:`MIN_SAMPLE_RATE_HZ`
= 180 Hz is the lowest rate :func:`weight` accepts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import scipy.signal

from busctrl.analysis.comfort import WEIGHTINGS, weight_signal, weighting
from busctrl.errors import ParameterError

__all__ = [
    "AXIS_WEIGHTING",
    "MIN_IIR_SAMPLE_RATE_HZ",
    "MIN_SAMPLE_RATE_HZ",
    "NOMINAL_RANGE_HZ",
    "REALISATIONS",
    "third_octave_centres",
    "tolerance",
    "weight",
    "weighting_sos",
]

#: The weighting of each axis for a seated person (ISO 2631-1 §7.2, §8.2): Wd on x and y, Wk on z.
AXIS_WEIGHTING: dict[str, str] = {"x": "d", "y": "d", "z": "k"}
#: Nominal frequency range of W_k and W_d [Hz] (ISO 8041-1; ISO 2631-1 §6.4.1: 0.5-80 Hz).
NOMINAL_RANGE_HZ: tuple[float, float] = (0.5, 80.0)
#: Lowest sample rate accepted [Hz]: twice the upper edge (89.8 Hz) of the 80 Hz band.
MIN_SAMPLE_RATE_HZ = 180.0
#: Lowest sample rate at which the recursive realisation keeps the tolerances [Hz] (checked by weighting_sos).
MIN_IIR_SAMPLE_RATE_HZ = 500.0
#: The digital realisations of :func:`weight`.
REALISATIONS: tuple[str, ...] = ("fft", "iir")

_Q_BUTTER = 1.0 / math.sqrt(2.0)


def third_octave_centres(f_lo_hz: float, f_hi_hz: float) -> np.ndarray:
    """Exact one-third-octave band centres ``10^(n/10)`` [Hz] from ``f_lo_hz`` to ``f_hi_hz``.

    The nominal labels (0.5, 0.63, 0.8, 1, 1.25 ... 80 Hz) are these rounded (IEC 61260-1, base 10).
    """
    n = np.arange(math.floor(10 * math.log10(f_lo_hz) + 0.5), math.floor(10 * math.log10(f_hi_hz) + 0.5) + 1)
    return 10.0 ** (n / 10.0)


def tolerance(f_hz: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits of ``|W_digital| / |W_goal|`` [-] at band centres ``f_hz``.

    ``(0.89, 1.12)`` in the nominal range 0.5-80 Hz, ``(0.79, 1.26)`` in the transition bands
    (an octave either side); NaN (no requirement) further out.
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    lo, hi = np.full(f.shape, np.nan), np.full(f.shape, np.nan)
    nominal = (f >= NOMINAL_RANGE_HZ[0] * 0.99) & (f <= NOMINAL_RANGE_HZ[1] * 1.01)
    transition = ~nominal & (f >= NOMINAL_RANGE_HZ[0] / 2 * 0.99) & (f <= NOMINAL_RANGE_HZ[1] * 2 * 1.01)
    lo[nominal], hi[nominal] = 0.89, 1.12
    lo[transition], hi[transition] = 0.79, 1.26
    return lo, hi


def _prewarp(f_hz: float, fs: float) -> float:
    """Analogue angular frequency [rad/s] that the bilinear transform maps onto ``f_hz``."""
    return 2.0 * fs * math.tan(math.pi * f_hz / fs)


def _bilinear_section(b: Sequence[float], a: Sequence[float], fs: float) -> np.ndarray:
    bz, az = scipy.signal.bilinear(b, a, fs)
    bz, az = np.pad(bz, (3 - len(bz), 0)), np.pad(az, (3 - len(az), 0))
    return np.concatenate([bz, az]) / az[0]


def _sections(name: str, fs: float) -> list[np.ndarray]:
    """Second-order sections of weighting ``name`` at ``fs`` [Hz], every corner pre-warped."""
    p = WEIGHTINGS[str(name).lower().removeprefix("w")]
    w = {k: _prewarp(p[k], fs) for k in ("f1", "f2", "f3", "f4", "f5", "f6") if p[k] is not None}
    sos = [
        _bilinear_section([1.0, 0.0, 0.0], [1.0, w["f1"] / _Q_BUTTER, w["f1"] ** 2], fs),
        _bilinear_section([w["f2"] ** 2], [1.0, w["f2"] / _Q_BUTTER, w["f2"] ** 2], fs),
        _bilinear_section([1.0 / w["f3"], 1.0], [1.0 / w["f4"] ** 2, 1.0 / (p["Q4"] * w["f4"]), 1.0], fs),
    ]
    if "f5" in w:
        w5, w6 = w["f5"], w["f6"]
        sos.append(_bilinear_section(np.array([1.0 / w5**2, 1.0 / (p["Q5"] * w5), 1.0]) * (w5 / w6) ** 2,
                                     [1.0 / w6**2, 1.0 / (p["Q6"] * w6), 1.0], fs))
    return sos


def weighting_sos(name: str, fs: float) -> np.ndarray:
    """The recursive realisation of weighting ``name`` ("k" or "d") at ``fs`` [Hz], checked.

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Second-order sections for :func:`scipy.signal.sosfilt`.

    Raises
    ------
    ParameterError
        If at ``fs`` the realisation leaves the :func:`tolerance` at a band centre from 0.25 Hz
        up to the record's band limit: 100 Hz (the band-limiting corner), or lower where the
        band's upper edge (centre·10^(1/20)) passes the Nyquist frequency.
    """
    fs = _check_fs(fs)
    if fs <= 2 * WEIGHTINGS["k"]["f2"]:
        raise ParameterError(f"fs = {fs:g} Hz: the recursive weighting needs a sample rate above 200 Hz "
                             f"(it is accepted from {MIN_IIR_SAMPLE_RATE_HZ:g} Hz); use the 'fft' realisation")
    sos = np.array(_sections(name, fs))
    f = third_octave_centres(NOMINAL_RANGE_HZ[0] / 2, min(WEIGHTINGS["k"]["f2"], fs / 2 / 10 ** 0.05))
    _, h = scipy.signal.sosfreqz(sos, worN=f, fs=fs)
    ratio = np.abs(h) / np.abs(weighting(f, name))
    lo, hi = tolerance(f)
    bad = (ratio < lo) | (ratio > hi)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ParameterError(f"fs = {fs:g} Hz: the recursive W{name} is {ratio[i]:.3f} of the design goal at "
                             f"{f[i]:.3g} Hz, outside the ISO 8041-1 tolerance {lo[i]:.2f}-{hi[i]:.2f}; "
                             f"it is accepted from {MIN_IIR_SAMPLE_RATE_HZ:g} Hz (use the 'fft' realisation)")
    return sos


def _check_fs(fs: float) -> float:
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        fs = float("nan")
    if not (math.isfinite(fs) and fs >= MIN_SAMPLE_RATE_HZ):
        raise ParameterError(f"sample rate = {fs!r} Hz: ISO 2631-1 evaluation needs at least "
                             f"{MIN_SAMPLE_RATE_HZ:g} Hz (the 80 Hz band, up to 89.8 Hz, below the Nyquist frequency)")
    return fs


def weight(acc: np.ndarray, fs: float, name: str, realisation: str = "fft") -> np.ndarray:
    """Weight acceleration records [m/s²] with ``name`` ("k" or "d") by a digital realisation.

    Parameters
    ----------
    acc : ndarray, shape (n_t,) or (n_channels, n_t)
        Unweighted acceleration [m/s²], from rest.
    fs : float
        Sample rate [Hz], at least :data:`MIN_SAMPLE_RATE_HZ`.
    name : {"k", "d"}
    realisation : {"fft", "iir"}

    Returns
    -------
    ndarray, the shape of ``acc``
    """
    fs = _check_fs(fs)
    if realisation == "fft":
        return weight_signal(acc, fs, name)
    if realisation == "iir":
        return scipy.signal.sosfilt(weighting_sos(name, fs), np.asarray(acc, dtype=float), axis=-1)
    raise ParameterError(f"realisation = {realisation!r}: expected one of {list(REALISATIONS)}")
