"""Shock and transient metrics of seat acceleration records: an ISO 2631-5 style dose, and peak/VDV/MTVV/crest.

What is implemented, and what is not
------------------------------------
ISO 2631-5 evaluates multiple shocks in three steps: (1) the response of the lumbar spine to
the vertical seat acceleration, (2) counting the peaks of that response, (3) a sixth-power
dose of the peaks (Palmgren-Miner fatigue), converted to a compressive stress and compared
with the spine's ultimate strength. busctrl implements steps (2) and (3) exactly as written
below and checks them against hand computations on synthetic shock trains
(tests/test_shock.py). It does **not** implement the standard's spine response model of
step (1): the 2004 edition used a recurrent neural network for the vertical axis, and the
2018 edition (second edition, corrected 2022) replaced it with a model whose coefficients
could not be obtained for this work. By default the peaks are counted on the seat
acceleration itself (``response=None``); any spine model can be passed as a callable. The
numbers are therefore an ISO 2631-5 *dose chain* applied to the seat acceleration, not a
certified ISO 2631-5:2018 assessment: use them to compare speeds and designs, not as a
health verdict.

The formulas (those of the 2004 edition for the vertical axis; whether the 2018 edition
kept the constants has not been verified):

- peaks ``A_i``: the largest positive value (compression: seat pushed up into the occupant)
  between successive upward zero crossings of the response [m/s²];
- acceleration dose ``D_z = (Σ A_i⁶)^(1/6)`` [m/s²];
- daily dose ``D_zd = D_z · (t_d / t_m)^(1/6)`` for a daily exposure ``t_d`` to records of
  length ``t_m`` [s];
- daily equivalent static compression dose ``S_ed = m_z · D_zd`` with ``m_z = 0.032 MPa/(m/s²)``;
- risk factor ``R = (Σ_{i=1}^{n} (S_ed · N^(1/6) / (S_ui − c))⁶)^(1/6)`` over ``n`` years
  of ``N`` exposure days each, with the ultimate strength ``S_ui = 6.75 − 0.066 (b + i)`` MPa
  at age ``b + i`` and the static stress ``c = 0.25`` MPa. ``R < 0.8`` is read as a low
  probability of an adverse health effect and ``R > 1.2`` as a high one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from busctrl.analysis.seatstats import SeatStatistics
from busctrl.analysis.simulation import seat_statistics
from busctrl.errors import ParameterError
from busctrl.metrics import (
    ACCELERATION_DOSE,
    COMPRESSION_DOSE,
    CREST_FACTOR,
    CREST_FACTOR_ABOVE_9,
    RISK_FACTOR,
)
from busctrl.plain import plain

__all__ = ["M_Z_MPA_PER_M_S2", "ShockDose", "count_peaks", "crest_factor_note", "shock_dose", "transient_metrics"]

#: ``m_z``: compressive stress per m/s² of vertical dose [MPa/(m/s²)] (ISO 2631-5:2004, vertical axis).
M_Z_MPA_PER_M_S2 = 0.032
#: Static compressive stress of the seated spine ``c`` [MPa].
STATIC_STRESS_MPA = 0.25
#: The crest factor above which ISO 2631-1 (6.2.1) asks for VDV or MTVV alongside a_w.
CREST_FACTOR_LIMIT = 9.0


def count_peaks(response: np.ndarray) -> np.ndarray:
    """The positive peaks of ``response``: the largest value between successive upward zero crossings.

    Parameters
    ----------
    response : ndarray, shape (n_t,)
        The (spine or seat) vertical acceleration [m/s²], positive in compression.

    Returns
    -------
    ndarray
        One peak per positive excursion [m/s²], in time order (an excursion still open at the
        end of the record counts).
    """
    r = np.asarray(response, dtype=float)
    positive = r > 0
    if not positive.any():
        return np.zeros(0)
    # label each positive run; the peak of a run is its maximum
    starts = np.flatnonzero(positive & ~np.concatenate([[False], positive[:-1]]))
    run_id = np.cumsum(positive & ~np.concatenate([[False], positive[:-1]])) - 1
    peaks = np.full(starts.size, -np.inf)
    np.maximum.at(peaks, run_id[positive], r[positive])
    return peaks


@dataclass(frozen=True)
class ShockDose:
    """The dose chain of one seat record (see the module notes for what it is and is not).

    Attributes
    ----------
    peaks : int
        Number of counted peaks.
    acceleration_dose_m_s2 : float
        ``D_z`` of the record [m/s²].
    daily_dose_m_s2 : float
        ``D_zd`` for the daily exposure [m/s²].
    compression_dose_MPa : float
        ``S_ed`` [MPa].
    risk_factor : float
        ``R`` [-].
    method : str
        What was computed, in words.
    """

    peaks: int
    acceleration_dose_m_s2: float
    daily_dose_m_s2: float
    compression_dose_MPa: float
    risk_factor: float
    method: str

    def as_json(self) -> dict:
        """JSON-ready dict."""
        return plain(asdict(self))


def risk_factor(s_ed_mpa: float, *, days_per_year: float = 240.0, years: int = 1, start_age: float = 20.0) -> float:
    """``R = (Σ_{i=1}^{n} (S_ed N^(1/6) / (S_ui − c))⁶)^(1/6)``, ``S_ui = 6.75 − 0.066 (b + i)`` MPa."""
    i = np.arange(1, int(years) + 1)
    s_ui = 6.75 - 0.066 * (start_age + i)
    return float(np.sum((s_ed_mpa * days_per_year ** (1 / 6) / (s_ui - STATIC_STRESS_MPA)) ** 6) ** (1 / 6))


def shock_dose(acc: Sequence[float] | np.ndarray, fs: float, *, daily_exposure_s: float = 8 * 3600.0,
               days_per_year: float = 240.0, years: int = 1, start_age: float = 20.0,
               response: Callable[[np.ndarray, float], np.ndarray] | None = None) -> ShockDose:
    """The ISO 2631-5 dose chain (peaks, D_z, D_zd, S_ed, R) of a vertical seat acceleration record.

    Parameters
    ----------
    acc : array_like, shape (n_t,)
        Unweighted vertical seat acceleration [m/s²], positive up.
    fs : float
        Sample rate [Hz].
    daily_exposure_s : float
        Daily exposure ``t_d`` to this kind of record [s] (8 h by default).
    days_per_year, years, start_age : float, int, float
        ``N`` exposure days a year, ``n`` years, age ``b`` at the start [years].
    response : callable, optional
        ``response(acc, fs) -> spine acceleration`` (the standard's step 1); ``None`` counts
        the seat acceleration itself (see the module notes).

    Returns
    -------
    ShockDose
    """
    a = np.asarray(acc, dtype=float).reshape(-1)
    if not (math.isfinite(fs) and fs > 0) or a.size < 2:
        raise ParameterError(f"fs = {fs!r} Hz with {a.size} samples: expected a positive rate and a record")
    if not (math.isfinite(daily_exposure_s) and daily_exposure_s > 0):
        raise ParameterError(f"daily_exposure_s = {daily_exposure_s!r} s: must be positive")
    r = a if response is None else np.asarray(response(a, fs), dtype=float)
    peaks = count_peaks(r)
    d_z = float(np.sum(peaks**6) ** (1 / 6)) if peaks.size else 0.0
    d_zd = d_z * (daily_exposure_s / (a.size / fs)) ** (1 / 6)
    s_ed = M_Z_MPA_PER_M_S2 * d_zd
    method = ("ISO 2631-5 dose chain (peak counting, sixth-power dose, S_ed = 0.032 MPa/(m/s²)·D_zd, R) on the "
              + ("seat acceleration itself: not the standard's spine response model" if response is None
                 else "given spine response"))
    return ShockDose(int(peaks.size), d_z, d_zd, s_ed,
                     risk_factor(s_ed, days_per_year=days_per_year, years=years, start_age=start_age), method)


def crest_factor_note(crest: float | None) -> str | None:
    """The sentence ISO 2631-1 calls for when the crest factor exceeds 9, else None."""
    if crest is not None and crest > CREST_FACTOR_LIMIT:
        return (f"crest factor {crest:.1f} exceeds 9: ISO 2631-1 requires VDV or MTVV to be reported "
                "alongside a_w for this record")
    return None


def transient_metrics(response: object, seats: Sequence[str] | None = None, *, settle_s: float = 0.0,
                      **dose: float) -> SeatStatistics:
    """Per seat: peak, RMS, a_w, VDV, MTVV, crest factor (:func:`~busctrl.analysis.simulation.seat_statistics`)
    and the dose chain of :func:`shock_dose`, with the crest-factor flag.

    Parameters
    ----------
    response : control.TimeResponseData
        With the outputs ``z_<seat>`` and ``a_<seat>``.
    seats : sequence of str, optional
        All seats in the response by default.
    settle_s : float
        Leave the first ``settle_s`` seconds out [s].
    **dose
        Keyword arguments of :func:`shock_dose` (``daily_exposure_s`` ...).
    """
    record = seat_statistics(response, seats, settle_s=settle_s)  # type: ignore[arg-type]
    stats = record.as_dict()
    labels = list(response.output_labels)  # type: ignore[attr-defined]
    t = np.asarray(response.time)  # type: ignore[attr-defined]
    fs = (t.size - 1) / (t[-1] - t[0])
    keep = t >= t[0] + settle_s - 1e-9 / fs
    for seat, entry in stats.items():
        a = np.asarray(response.outputs)[labels.index(f"a_{seat}")][keep]  # type: ignore[attr-defined]
        d = shock_dose(a, fs, **dose)
        entry[ACCELERATION_DOSE] = d.acceleration_dose_m_s2
        entry[COMPRESSION_DOSE] = d.compression_dose_MPa
        entry[RISK_FACTOR] = d.risk_factor
        entry[CREST_FACTOR_ABOVE_9] = crest_factor_note(entry.get(CREST_FACTOR)) is not None  # type: ignore[arg-type]
    return SeatStatistics(stats, method=record.method, band_hz=record.band_hz)
