"""The strategies' comparison figure: PSDs and time histories of each seat (:meth:`Comparison.plot`)."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from busctrl.controllers.compare import (
    FAMILY_COLORS,
    PSD_BAND_HZ,
    PSD_BANDS_PER_OCTAVE,
    PSD_DECADES,
    REFERENCE,
    band_average,
    family_of,
    shown_strategies,
)
from busctrl.controllers.comparison import Comparison
from busctrl.metrics import WEIGHTED_ACCELERATION_RMS
from busctrl.plots.frequency import add_hz_axis

__all__ = ["plot_comparison", "plot_worst_case"]


def plot_comparison(comp: Comparison, *, window_s: tuple[float, float] | None = None) -> Any:
    """Wk-weighted acceleration PSDs (left) and time histories (right), one row per seat.

    Each row draws the passive reference and the best strategy of each family
    (:func:`shown_strategies`), one colour per family. PSDs: solid lines are Welch
    estimates from the simulation (first road; :func:`band_average`), dashed lines the closed-loop model PSD of
    the linear strategies; frequency in rad/s with Hz on top, density per Hz, the
    :data:`PSD_DECADES` decades below the highest curve.

    Parameters
    ----------
    comp : Comparison
        From :func:`~busctrl.controllers.comparison.compare_strategies` (``comp.plot()`` calls this).
    window_s : (float, float), optional
        Time window of the histories [s]; the last 4 s by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(comp.seats)
    fig, axes = plt.subplots(n, 2, figsize=(15, 3.4 * n + 0.6), squeeze=False,
                             gridspec_kw={"width_ratios": (1.1, 1.0)})
    t0, t1 = window_s if window_s is not None else (max(comp.duration_s - 4.0, 0.0), comp.duration_s)
    lo, hi = PSD_BAND_HZ
    for i, seat in enumerate(comp.seats):
        ax_p, ax_t = axes[i]
        peak = 0.0
        for name in shown_strategies(comp, seat):
            r = comp.results[name]
            fam = family_of(name)
            color = FAMILY_COLORS[fam]
            ref = name == REFERENCE
            label = (f"{name} ({'reference' if ref else fam}): a_w "
                     f"{r.metrics[seat][WEIGHTED_ACCELERATION_RMS]:.3g} m/s²")
            lw, z = (2.0, 1) if ref else (1.3, 2)
            if seat in r.psd:
                f, p = band_average(*r.psd[seat])
                ax_p.loglog(2 * np.pi * f, p, color=color, lw=lw, zorder=z, label=label)
                peak = max(peak, float(np.max(p, initial=0.0)))
            if seat in r.model_psd:
                f, p = r.model_psd[seat]
                ax_p.loglog(2 * np.pi * f, p, color=color, lw=lw, ls="--", zorder=z + 1,
                            label=None if seat in r.psd else label)
                peak = max(peak, float(np.max(p, initial=0.0)))
            if seat in r.history:
                t, aw = r.history[seat]
                sel = (t >= t0) & (t <= t1)
                ax_t.plot(t[sel], aw[sel], color=color, lw=lw if ref else 1.0, zorder=z, alpha=0.9)
        ax_p.set_xlim(2 * np.pi * lo, 2 * np.pi * hi)
        if peak > 0:
            ax_p.set_ylim(peak * 10 ** -PSD_DECADES, peak * 2)
        ax_p.set(xlabel="frequency ω [rad/s]", ylabel="PSD of a_w [(m/s²)²/Hz]")
        ax_p.set_title(f"seat {seat}: Wk-weighted acceleration PSD", fontsize=10)
        add_hz_axis(ax_p)
        ax_p.grid(True, which="both", alpha=0.3)
        handles, labels = ax_p.get_legend_handles_labels()
        ax_t.legend(handles, labels, fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5), frameon=False)
        ax_t.set(xlabel="time [s]", ylabel="a_w [m/s²]")
        ax_t.set_title(f"seat {seat}: the same strategies in time (seed {comp.seeds[0]})", fontsize=10)
        ax_t.grid(True, alpha=0.3)
    styles = [Line2D([], [], color="0.2", lw=1.3, label=f"solid: Welch estimate from the simulation "
                                                        f"(seed {comp.seeds[0]}; 1/{PSD_BANDS_PER_OCTAVE}-octave "
                                                        "band averages)"),
              Line2D([], [], color="0.2", lw=1.3, ls="--", label="dashed: model PSD (linear strategies)")]
    fig.legend(handles=styles, loc="upper center", ncol=2, fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.45 / fig.get_figheight()))
    return fig


def plot_worst_case(wc: Any) -> Any:
    """Wk-weighted RMS seat acceleration against the (first) uncertain parameter, per strategy, one panel per seat.

    Every evaluation of the worst-case search (grid and optimiser) is drawn, joined in order of the
    parameter; the nominal value is a circle, the worst case a star; a grey band marks values
    where the loop is unstable.

    Parameters
    ----------
    wc : WorstCaseComparison
        From :func:`busctrl.controllers.uncertainty.worst_case_comparison` (``wc.plot()`` calls this).

    Returns
    -------
    matplotlib.figure.Figure
    """
    p0 = wc.parameters[0]
    fig, axes = plt.subplots(1, len(wc.seats), figsize=(5.5 * len(wc.seats), 4.0), squeeze=False,
                             layout="constrained")
    for ax, seat in zip(axes[0], wc.seats):
        for k, (name, r) in enumerate(wc.results.items()):
            color = f"C{k}"
            pts = sorted((v[0], pt.aw[seat]) for v, pt in r.evaluations if pt.stable)
            if pts:
                x, y = np.array(pts).T
                ax.plot(x, y, "-", color=color, lw=1.2, label=name)
            ax.plot(p0.nominal, r.nominal.aw[seat], "o", color=color, ms=6)
            v, pt = r.worst[seat]
            if pt.stable:
                ax.plot(v[0], pt.aw[seat], "*", color=color, ms=12)
            for u in r.unstable:
                ax.axvspan(u[0] - 1e-3 * (p0.high - p0.low), u[0] + 1e-3 * (p0.high - p0.low), color="0.8")
        ax.set_xlabel(f"{p0.path} [{p0.unit}]")
        ax.set_ylabel("Wk-weighted RMS acceleration [m/s²]")
        ax.set_title(f"seat {seat}")
        ax.grid(True, alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        handles += [Line2D([], [], ls="", marker="o", color="0.3"), Line2D([], [], ls="", marker="*", ms=10,
                                                                           color="0.3")]
        labels += ["nominal", "worst case"]
        ax.legend(handles, labels, fontsize=8)
    return fig
