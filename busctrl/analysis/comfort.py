"""ISO 2631-1 whole-body vibration: frequency weightings Wk, Wd and the comfort metrics.

Weightings (ISO 2631-1:1997 Annex A) are products of

- band limiting: second-order Butterworth high-pass at ``f1`` and low-pass at ``f2``;
- the acceleration-velocity transition ``(1 + s/ω3) / (1 + s/(Q4·ω4) + s²/ω4²)``;
- for Wk only, the upward step ``(1 + s/(Q5ω5) + s²/ω5²)/(1 + s/(Q6ω6) + s²/ω6²)·(ω5/ω6)²``.

======  =====  =====  =====  =====  =====  =====  =====  =====  =====
weight  f1     f2     f3     f4     Q4     f5     Q5     f6     Q6
======  =====  =====  =====  =====  =====  =====  =====  =====  =====
Wk      0.4    100    12.5   12.5   0.63   2.37   0.91   3.35   0.91
Wd      0.4    100    2.0    2.0    0.63   --     --     --     --
======  =====  =====  =====  =====  =====  =====  =====  =====  =====

(frequencies in Hz). Wk is for vertical (z) seat acceleration, Wd for the horizontal axes.

Time series are weighted in the frequency domain (:func:`weight_signal`): the record,
zero-padded by ``pad_s`` seconds, is multiplied by the analogue response ``W(j2πf)`` at
the FFT frequencies, so there is no frequency warping anywhere below the Nyquist
frequency (unlike a bilinear discretisation). Agreement with the analogue filter
(``tests/test_comfort.py``):

- ``pad_s = 0`` treats the record as one period of a periodic signal: a sine with a whole
  number of periods comes out with the analogue gain and phase to ~1e-13.
- With padding (default 20 s) the result is the response from rest. The band-limited
  (sinc) interpretation of the record's abrupt start and end leaves tails decaying like
  ``1/(π·fs·Δt)``: a sine reaches its analogue steady state to ~1e-6-3e-5 of its
  amplitude in the record's interior (1 kHz sampling, 0.7-40 Hz).
- Against :func:`control.forced_response` of :func:`wk_filter`, which interpolates the
  input linearly, the difference is that interpolation error, ~(ωh)²/12 (1e-4 of the
  peak for content up to 20 Hz at 2 kHz).

Metrics (ISO 2631-1 §6): weighted RMS ``a_w``, the running-RMS maximum MTVV (linear
integration over ``τ = 1 s``), the fourth-power vibration dose value VDV and the crest
factor ``max|a_w|/a_w``. :func:`comfort_reaction` gives the standard's (overlapping)
comfort labels.

Every metric takes either an array and its sampling rate, ``weighted_rms(a, fs)``, or a
:class:`control.TimeResponseData` (e.g. from :func:`busctrl.simulate` or
:func:`control.forced_response`) and an output name, ``weighted_rms(resp, "a_p1")`` (or a
list of names); the sampling rate is then that of the response's time grid, which must be
uniform.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control as ct
import numpy as np
import scipy.fft

from busctrl.errors import ParameterError

__all__ = [
    "COMFORT_REACTIONS",
    "WEIGHTINGS",
    "comfort_reaction",
    "comfort_reactions",
    "crest_factor",
    "mtvv",
    "response_series",
    "running_rms",
    "vdv",
    "wd_filter",
    "wd_weighting",
    "weight_signal",
    "weighted_rms",
    "weighting",
    "weighting_filter",
    "wk_filter",
    "wk_weighting",
]

#: Parameters of the ISO 2631-1 weightings [Hz and dimensionless Q]; ``None`` = no upward step.
WEIGHTINGS: dict[str, dict[str, float | None]] = {
    "k": {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63, "f5": 2.37, "Q5": 0.91, "f6": 3.35,
          "Q6": 0.91},
    "d": {"f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63, "f5": None, "Q5": None, "f6": None,
          "Q6": None},
}

#: ISO 2631-1 Annex C comfort reactions: ``(lower, upper, label)`` in m/s²; the ranges overlap.
COMFORT_REACTIONS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)

_Q_BUTTER = 1.0 / math.sqrt(2.0)


def _params(name: str) -> dict[str, float | None]:
    key = str(name).lower().removeprefix("w")
    if key not in WEIGHTINGS:
        raise ParameterError(f"weighting = {name!r}: expected 'k' (Wk, vertical) or 'd' (Wd, horizontal)")
    return WEIGHTINGS[key]


def weighting(f_hz: Sequence[float] | np.ndarray | float, name: str = "k") -> np.ndarray:
    """Complex ISO 2631-1 weighting ``W(j2πf)`` [-] of ``name`` ("k" or "d") at ``f_hz`` [Hz].

    Returns
    -------
    ndarray of complex, the shape of ``f_hz``
    """
    p = _params(name)
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise ParameterError("f_hz: frequencies must be finite and >= 0 Hz")
    s = 2j * np.pi * f
    w1, w2, w3, w4 = (2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4"))
    high = s**2 / (s**2 + s * w1 / _Q_BUTTER + w1**2)
    low = w2**2 / (s**2 + s * w2 / _Q_BUTTER + w2**2)
    transition = (1 + s / w3) / (1 + s / (p["Q4"] * w4) + (s / w4) ** 2)
    out = high * low * transition
    if p["f5"] is not None:
        w5, w6 = 2 * np.pi * p["f5"], 2 * np.pi * p["f6"]
        out = out * (1 + s / (p["Q5"] * w5) + (s / w5) ** 2) / (1 + s / (p["Q6"] * w6) + (s / w6) ** 2) * (w5 / w6) ** 2
    return out


def wk_weighting(f_hz: Sequence[float] | np.ndarray | float) -> np.ndarray:
    """Complex ISO 2631-1 Wk (vertical, seated) at ``f_hz`` [Hz]; ``|Wk(1 Hz)| ≈ 0.482``.

    Examples
    --------
    >>> from busctrl.analysis.comfort import wk_weighting
    >>> round(float(abs(wk_weighting(6.3))), 3)
    1.054
    """
    return weighting(f_hz, "k")


def wd_weighting(f_hz: Sequence[float] | np.ndarray | float) -> np.ndarray:
    """Complex ISO 2631-1 Wd (horizontal) at ``f_hz`` [Hz]; ``|Wd(1 Hz)| ≈ 1.011``."""
    return weighting(f_hz, "d")


def weighting_filter(name: str = "k", *, inputs: str = "a", outputs: str = "a_w",
                     name_sys: str | None = None) -> ct.TransferFunction:
    """The analogue weighting ``name`` ("k" or "d") as a :class:`control.TransferFunction`.

    Parameters
    ----------
    name : {"k", "d"}
        Wk (vertical) or Wd (horizontal).
    inputs, outputs : str
        Signal names (unweighted acceleration in, weighted acceleration out) [m/s²].
    name_sys : str, optional
        System name; ``"W<name>"`` by default.

    Returns
    -------
    control.TransferFunction
        Strictly proper, stable, SISO; order 8 (Wk) or 6 (Wd).
    """
    p = _params(name)
    w1, w2, w3, w4 = (2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4"))
    num = np.polymul([1.0, 0.0, 0.0], [w2**2])
    den = np.polymul([1.0, w1 / _Q_BUTTER, w1**2], [1.0, w2 / _Q_BUTTER, w2**2])
    num = np.polymul(num, [1.0 / w3, 1.0])
    den = np.polymul(den, [1.0 / w4**2, 1.0 / (p["Q4"] * w4), 1.0])
    if p["f5"] is not None:
        w5, w6 = 2 * np.pi * p["f5"], 2 * np.pi * p["f6"]
        num = np.polymul(num, np.array([1.0 / w5**2, 1.0 / (p["Q5"] * w5), 1.0]) * (w5 / w6) ** 2)
        den = np.polymul(den, [1.0 / w6**2, 1.0 / (p["Q6"] * w6), 1.0])
    # normalise the leading denominator coefficient to 1 for conditioning
    num, den = num / den[0], den / den[0]
    key = str(name).lower().removeprefix("w")
    return ct.tf(num, den, inputs=inputs, outputs=outputs, name=name_sys or f"W{key}")


def wk_filter(*, inputs: str = "a", outputs: str = "a_w", name: str = "Wk") -> ct.TransferFunction:
    """ISO 2631-1 Wk as an analogue :class:`control.TransferFunction` (8th order).

    Examples
    --------
    >>> import numpy as np
    >>> from busctrl.analysis.comfort import wk_filter
    >>> W = wk_filter()
    >>> round(float(abs(W(2j * np.pi * 1.0))), 3)
    0.482
    """
    return weighting_filter("k", inputs=inputs, outputs=outputs, name_sys=name)


def wd_filter(*, inputs: str = "a", outputs: str = "a_w", name: str = "Wd") -> ct.TransferFunction:
    """ISO 2631-1 Wd (horizontal) as an analogue :class:`control.TransferFunction` (6th order)."""
    return weighting_filter("d", inputs=inputs, outputs=outputs, name_sys=name)


#: Relative spread of a time grid's steps still counted as uniform.
_UNIFORM_GRID_RTOL = 1e-6

#: An acceleration record: samples with their rate, or a TimeResponseData with an output name.
Record = Sequence[float] | np.ndarray | ct.TimeResponseData


def response_series(response: ct.TimeResponseData, outputs: str | Sequence[str] | None
                    ) -> tuple[np.ndarray, float]:
    """Samples of ``outputs`` of a :class:`control.TimeResponseData` and its sampling rate [Hz].

    Parameters
    ----------
    response : control.TimeResponseData
        One trace, on a uniform time grid (steps equal to 1e-6 relative).
    outputs : str or sequence of str
        Output name (result shape (n_t,)) or names (shape (n_outputs, n_t)); may be omitted
        for a response with one output.

    Returns
    -------
    samples : ndarray
    fs : float
        ``1/Δt`` [Hz].
    """
    labels = list(response.output_labels)
    if outputs is None:
        if len(labels) != 1:
            raise ParameterError(f"output: name the output of this response to use, one of {labels}")
        outputs = labels[0]
    names = [outputs] if isinstance(outputs, str) else list(outputs)
    if not names or not all(isinstance(n, str) for n in names):
        raise ParameterError(f"output = {outputs!r}: expected an output name or a list of names of the response")
    missing = [n for n in names if n not in labels]
    if missing:
        shown = labels if len(labels) <= 20 else [*labels[:20], "..."]
        raise ParameterError(f"output(s) {missing} not in this response; available: {shown}")
    y = np.asarray(response.y, dtype=float)
    if y.ndim != 2:
        raise ParameterError(f"response: expected one trace (outputs of shape (n_outputs, n_t)), got shape {y.shape}")
    t = np.asarray(response.time, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ParameterError(f"response: expected a time grid of at least 2 samples, got shape {t.shape}")
    dt = np.diff(t)
    step = float(np.mean(dt))
    if not (step > 0 and np.all(np.abs(dt - step) <= _UNIFORM_GRID_RTOL * step)):
        raise ParameterError(f"response: its time grid is not uniform (steps {dt.min():.6g} to {dt.max():.6g} s); "
                             "the metrics need a fixed sampling rate")
    rows = y[[labels.index(n) for n in names]]
    return (rows[0] if isinstance(outputs, str) else rows), 1.0 / step


def _record(acc: Record, fs: float | str | Sequence[str] | None) -> tuple[np.ndarray, float]:
    """``(samples, fs)`` from either form of a record."""
    if isinstance(acc, ct.TimeResponseData):
        return response_series(acc, fs)  # type: ignore[arg-type]
    if fs is None:
        raise ParameterError("fs: give the sampling rate [Hz] of the samples (or pass a control.TimeResponseData)")
    if isinstance(fs, str) or (isinstance(fs, Sequence) and not isinstance(fs, (bytes, bytearray))):
        raise ParameterError(f"fs = {fs!r}: an output name needs a control.TimeResponseData; "
                             "with an array, give the sampling rate [Hz]")
    return _check_series(acc, fs)


def _check_series(acc: Sequence[float] | np.ndarray, fs: float) -> tuple[np.ndarray, float]:
    a = np.asarray(acc, dtype=float)
    if a.ndim not in (1, 2) or a.shape[-1] < 2:
        raise ParameterError(f"acc: expected shape (n_t,) or (n_signals, n_t) with n_t >= 2, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError("acc: accelerations must be finite [m/s²]")
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        fs = float("nan")
    if not (math.isfinite(fs) and fs > 0):
        raise ParameterError(f"fs = {fs!r} Hz: sampling rate must be a positive finite number")
    return a, fs


def weight_signal(acc: Sequence[float] | np.ndarray, fs: float, weighting_name: str = "k", *,
                  pad_s: float = 20.0) -> np.ndarray:
    """Frequency-weight an acceleration record with the analogue ISO 2631-1 response.

    ``a_w = IFFT(FFT(a_padded) · W(j2πf_k))``, the record zero-padded by ``pad_s``
    seconds so the filter's response decays before it would wrap around (the Wk impulse
    response decays like ``exp(−2π·0.4·t/√2)``: below 1e-21 after 20 s).

    Parameters
    ----------
    acc : array_like, shape (n_t,) or (n_signals, n_t)
        Unweighted acceleration [m/s²], sampled at ``fs``, starting from rest.
    fs : float
        Sampling rate [Hz].
    weighting_name : {"k", "d"}
        Wk or Wd.
    pad_s : float
        Zero padding [s], >= 0.

    Returns
    -------
    ndarray, the shape of ``acc``
        Weighted acceleration [m/s²].
    """
    a, fs = _check_series(acc, fs)
    if not (math.isfinite(pad_s) and pad_s >= 0):
        raise ParameterError(f"pad_s = {pad_s!r} s: must be finite and >= 0")
    n = a.shape[-1]
    n_fft = scipy.fft.next_fast_len(n + math.ceil(pad_s * fs), real=True)
    spec = scipy.fft.rfft(a, n=n_fft, axis=-1)
    W = weighting(scipy.fft.rfftfreq(n_fft, d=1.0 / fs), weighting_name)
    if n_fft % 2 == 0:
        W[-1] = W[-1].real  # the Nyquist bin of a real signal must stay real
    return scipy.fft.irfft(spec * W, n=n_fft, axis=-1)[..., :n]


def _maybe_weight(acc: Record, fs: float | str | Sequence[str] | None,
                  weighting_name: str | None) -> tuple[np.ndarray, float]:
    a, fs = _record(acc, fs)
    a, fs = _check_series(a, fs)
    if weighting_name is None:
        return a, fs
    return weight_signal(a, fs, weighting_name), fs


def weighted_rms(acc: Record, fs: float | str | Sequence[str] | None = None,
                 weighting: str | None = "k") -> np.ndarray | float:
    """Frequency-weighted RMS acceleration ``a_w = sqrt(mean(a_w(t)²))`` [m/s²].

    Parameters
    ----------
    acc : array_like, shape (n_t,) or (n_signals, n_t), or control.TimeResponseData
        Acceleration [m/s²] sampled at ``fs``; or a response whose output(s) ``fs`` names.
    fs : float, or str or sequence of str
        Sampling rate [Hz] of an array; for a response, the output name(s) (optional if it
        has one output), its rate being that of its uniform time grid.
    weighting : {"k", "d"} or None
        Weighting to apply first; None if ``acc`` is already weighted (or for plain RMS).

    Returns
    -------
    float, or ndarray of shape (n_signals,)
    """
    aw, _ = _maybe_weight(acc, fs, weighting)
    out = np.sqrt(np.mean(aw**2, axis=-1))
    return float(out) if out.ndim == 0 else out


def vdv(acc: Record, fs: float | str | Sequence[str] | None = None, weighting: str | None = "k"
        ) -> np.ndarray | float:
    """Vibration dose value ``VDV = (∫ a_w(t)⁴ dt)^(1/4)`` [m/s^1.75].

    The integral is the rectangle sum ``Σ a_w⁴ / fs``. For a sine of amplitude ``a``
    over a whole number of periods ``T`` it is ``a·(3T/8)^(1/4)``. ``acc``, ``fs`` and
    ``weighting`` as for :func:`weighted_rms` (an array and its rate, or a
    :class:`control.TimeResponseData` and an output name).
    """
    aw, fs = _maybe_weight(acc, fs, weighting)
    out = (np.sum(aw**4, axis=-1) / fs) ** 0.25
    return float(out) if out.ndim == 0 else out


def running_rms(acc: Record, fs: float | str | Sequence[str] | None = None, weighting: str | None = "k", *,
                tau_s: float = 1.0) -> np.ndarray:
    """Running RMS with linear integration over ``tau_s`` seconds (ISO 2631-1 eq. 2) [m/s²].

    ``a_w(t0) = sqrt((1/τ) ∫_{t0−τ}^{t0} a_w² dt)``, evaluated at every sample from
    ``t0 = τ`` on (shape (..., n_t − n_τ + 1), ``n_τ = round(τ·fs)``). ``acc``, ``fs`` and
    ``weighting`` as for :func:`weighted_rms`.
    """
    aw, fs = _maybe_weight(acc, fs, weighting)
    n_tau = round(tau_s * fs)
    if not (math.isfinite(tau_s) and tau_s > 0) or n_tau < 1:
        raise ParameterError(f"tau_s = {tau_s!r} s: must be positive and at least one sample at fs = {fs} Hz")
    if n_tau > aw.shape[-1]:
        raise ParameterError(f"tau_s = {tau_s} s: longer than the record ({aw.shape[-1] / fs:.3g} s)")
    c = np.cumsum(np.concatenate([np.zeros((*aw.shape[:-1], 1)), aw**2], axis=-1), axis=-1)
    ms = (c[..., n_tau:] - c[..., :-n_tau]) / n_tau
    return np.sqrt(np.maximum(ms, 0.0))


def mtvv(acc: Record, fs: float | str | Sequence[str] | None = None, weighting: str | None = "k", *,
         tau_s: float = 1.0) -> np.ndarray | float:
    """Maximum transient vibration value: the maximum of :func:`running_rms` (τ = 1 s) [m/s²].

    ``acc``, ``fs`` and ``weighting`` as for :func:`weighted_rms`.
    """
    out = np.max(running_rms(acc, fs, weighting, tau_s=tau_s), axis=-1)
    return float(out) if np.ndim(out) == 0 else out


def crest_factor(acc: Record, fs: float | str | Sequence[str] | None = None, weighting: str | None = "k"
                 ) -> np.ndarray | float:
    """Crest factor ``max|a_w(t)| / a_w`` [-] of the weighted signal (√2 for a sine).

    ``acc``, ``fs`` and ``weighting`` as for :func:`weighted_rms`.
    """
    aw, _ = _maybe_weight(acc, fs, weighting)
    rms = np.sqrt(np.mean(aw**2, axis=-1))
    if np.any(rms == 0):
        raise ParameterError("acc: the weighted signal is identically zero; its crest factor is undefined")
    out = np.max(np.abs(aw), axis=-1) / rms
    return float(out) if out.ndim == 0 else out


def comfort_reactions(a_w: float) -> tuple[str, ...]:
    """Every ISO 2631-1 Annex C comfort label whose range contains ``a_w`` [m/s²] (1 or 2 labels).

    The standard's ranges overlap (0.5-0.63, 0.8-1.0, 1.25-1.6, 2.0-2.5 m/s²); a value in an
    overlap belongs to both neighbouring labels. Each range includes its lower bound and
    excludes its upper bound.
    """
    try:
        a = float(a_w)
    except (TypeError, ValueError):
        a = float("nan")
    if not (math.isfinite(a) and a >= 0):
        raise ParameterError(f"a_w = {a_w!r} m/s²: must be a finite number >= 0")
    return tuple(label for lo, hi, label in COMFORT_REACTIONS if lo <= a < hi)


def comfort_reaction(a_w: float) -> str:
    """The ISO 2631-1 comfort label for a weighted RMS ``a_w`` [m/s²] (public transport).

    In the standard's overlapping ranges both labels are returned, joined by " to "
    (e.g. 0.55 m/s² gives ``"a little uncomfortable to fairly uncomfortable"``).

    Examples
    --------
    >>> from busctrl.analysis.comfort import comfort_reaction
    >>> comfort_reaction(0.2)
    'not uncomfortable'
    >>> comfort_reaction(0.9)
    'fairly uncomfortable to uncomfortable'
    """
    return " to ".join(comfort_reactions(a_w))
