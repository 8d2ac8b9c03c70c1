"""Per-seat statistics as bars: the figure of :meth:`busctrl.analysis.seatstats.SeatStatistics.plot`.

One group of bars per seat, one bar per result (a method, a design, with and without
absorbers); for the Wk-weighted RMS acceleration ``a_w`` the background shows the comfort
ranges of ISO 2631-1 Annex C (public transport), which overlap as the standard gives them.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from busctrl.analysis.comfort import COMFORT_REACTIONS
from busctrl.analysis.seatstats import SeatStatistics
from busctrl.design.peaks import SeatPeaks
from busctrl.errors import ParameterError
from busctrl.metrics import METRICS, WEIGHTED_ACCELERATION_RMS

__all__ = ["plot_seat_statistics", "plot_seat_peaks", "draw_comfort_ranges"]

_RANGE_COLOURS = ("#2ca02c", "#9acd32", "#ffd700", "#ff8c00", "#e4572e", "#8b0000")


def draw_comfort_ranges(ax: Any, top_m_s2: float) -> None:
    """Shade ISO 2631-1 Annex C's comfort ranges of ``a_w`` [m/s²] up to ``top_m_s2``, each labelled."""
    for (lo, hi, label), colour in zip(COMFORT_REACTIONS, _RANGE_COLOURS, strict=False):
        if lo >= top_m_s2:
            break
        ax.axhspan(lo, min(hi, top_m_s2), color=colour, alpha=0.12, lw=0, zorder=0)
        ax.text(1.01, (lo + min(hi, top_m_s2)) / 2, f"{label} (≥ {lo:g})", transform=ax.get_yaxis_transform(),
                fontsize=7, va="center", ha="left", color="0.25")


def plot_seat_statistics(results: SeatStatistics | Mapping[str, SeatStatistics], ax: Any = None, *,
                         metric: str = WEIGHTED_ACCELERATION_RMS) -> Any:
    """Bars of one metric per seat, one bar per result.

    Parameters
    ----------
    results : SeatStatistics or mapping of str to SeatStatistics
        One result, or several keyed by their legend label (e.g. by method); the seats are
        those of the first.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure by default.
    metric : str
        A metric key (:mod:`busctrl.metrics`) every result has.

    Returns
    -------
    matplotlib.figure.Figure
        Seats on the x axis (named), the metric [its unit] on the y axis.
    """
    if isinstance(results, SeatStatistics):
        results = {results.method: results}
    if not results:
        raise ParameterError("results: give at least one SeatStatistics")
    seats = next(iter(results.values())).seats
    for label, r in results.items():
        missing = [s for s in seats if s not in r or metric not in r[s]]
        if missing:
            raise ParameterError(f"metric = {metric!r}: result {label!r} has no value for seats {missing}")
    if ax is None:
        fig, ax = plt.subplots(figsize=(max(6.5, 0.5 * len(seats) * len(results) + 3.0), 4.0),
                               constrained_layout=True)
    else:
        fig = ax.figure
    x = np.arange(len(seats))
    width = 0.8 / len(results)
    top = 0.0
    for j, (label, r) in enumerate(results.items()):
        v = np.array([np.nan if r[s][metric] is None else float(r[s][metric]) for s in seats])
        ax.bar(x + (j - (len(results) - 1) / 2) * width, v, width=width, label=label, zorder=2)
        top = max(top, float(np.nanmax(v)) if np.isfinite(v).any() else 0.0)
    m = METRICS.get(metric)
    text = m.description if m else metric
    ax.set_ylabel(textwrap.fill(f"{text} [{m.unit}]" if m and m.unit else text, 45), fontsize=8)
    ax.set_xticks(x, list(seats), rotation=90 if len(seats) > 12 else 0)
    ax.set_xlabel("seat")
    top = 1.15 * top if top > 0 else 1.0
    if metric == WEIGHTED_ACCELERATION_RMS:
        top = max(top, 0.4)  # show at least the first two comfort ranges
        draw_comfort_ranges(ax, top)
    ax.set_ylim(0.0, top)
    ax.grid(True, axis="y", alpha=0.3, zorder=1)
    ax.legend(fontsize=8, loc="upper left")
    return fig


def plot_seat_peaks(result: SeatPeaks, ax: Any = None) -> Any:
    """Bars of each seat's largest displacement amplitude under the harmonic road [mm], marked with ω [rad/s].

    Parameters
    ----------
    result : SeatPeaks
        From :func:`busctrl.peak_seat_amplitude`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(max(6.0, 0.8 * len(result) + 2.0), 4.0), constrained_layout=True)
    else:
        fig = ax.figure
    seats = list(result.seats)
    x = np.arange(len(seats))
    mm = np.array([1e3 * result[s].amplitude_m for s in seats])
    bars = ax.bar(x, mm, width=0.6, zorder=2)
    ax.bar_label(bars, labels=[f"{result[s].omega_rad_s:.2f} rad/s" for s in seats], fontsize=8, padding=2)
    ax.set_xticks(x, seats)
    ax.set_xlabel("seat")
    ax.set_ylabel("largest displacement amplitude [mm]")
    lo, hi = result.band_rad_s
    ax.set_title(textwrap.fill(f"Harmonic road ({1e3 * result.road_amplitude_m:g} mm, {3.6 * result.speed_m_s:g} "
                               f"km/h): peak over {lo:g}-{hi:g} rad/s, "
                               f"{'damped' if result.suspension_damping else 'undamped'} model", 60), fontsize=9)
    ax.set_ylim(0.0, 1.2 * float(mm.max()) if mm.size and mm.max() > 0 else 1.0)
    ax.grid(True, axis="y", alpha=0.3, zorder=1)
    return fig
