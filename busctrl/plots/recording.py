"""The figures of recordings: the ISO 2631-1 evaluation (:meth:`busctrl.recordings.Evaluation.plot`) and a calibration.

The evaluation's figure has three rows: the weighted time histories with their 1 s running RMS, the one-third-octave
band spectra (unweighted dashed, weighted solid), and a per-point summary of ``a_w`` per
axis with the comfort ranges of ISO 2631-1 Annex C marked. The calibration's has one panel
per channel: the measured PSD against the model's before and after the fit.
"""

from __future__ import annotations

import math
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from busctrl.analysis.comfort import COMFORT_REACTIONS, running_rms
from busctrl.plots.frequency import add_hz_axis
from busctrl.recordings.evaluate import BAND_CENTRES_HZ, Evaluation

__all__ = ["plot_calibration", "plot_evaluation"]

_MAX_POINTS_DRAWN = 4_000  # samples per time history drawn (min/max decimated beyond)


def _decimated(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    step = max(1, x.size // _MAX_POINTS_DRAWN)
    return t[::step], x[::step]


def _time_panel(ax: Any, ev: Evaluation) -> None:
    for name, aw in ev.weighted.items():
        t = np.arange(aw.size) / ev.fs_hz
        line, = ax.plot(*_decimated(t, aw), lw=0.5, alpha=0.5)
        if aw.size >= round(ev.fs_hz):
            rr = running_rms(aw, ev.fs_hz, None)
            ax.plot(*_decimated(t[round(ev.fs_hz) - 1:], rr), lw=1.5, color=line.get_color(), label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("weighted acceleration [m/s²]")
    ax.set_title("weighted acceleration and its 1 s running RMS", fontsize=9)
    ax.legend(fontsize=7, ncol=4)


def _band_panel(ax: Any, ev: Evaluation) -> None:
    omega = 2 * np.pi * BAND_CENTRES_HZ
    for p in ev.points.values():
        for a in p.axes.values():
            line, = ax.loglog(omega, a.bands_weighted_m_s2, "o-", ms=3, label=f"{a.channel} (W{a.weighting})")
            ax.loglog(omega, a.bands_unweighted_m_s2, "--", color=line.get_color(), lw=0.8)
    ax.set_xlabel("band centre ω [rad/s]")
    ax.set_ylabel("band RMS [m/s²]")
    ax.set_title("one-third-octave bands: weighted (solid), unweighted (dashed)", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    add_hz_axis(ax)


def _summary_panel(ax: Any, ev: Evaluation) -> None:
    labels, values = [], []
    for p in ev.points.values():
        for a in p.axes.values():
            labels.append(a.channel)
            values.append(a.a_w_m_s2)
        labels.append(f"{p.point} a_v")
        values.append(p.a_v_comfort_m_s2)
    ax.barh(labels, values, color="tab:blue")
    marks = [(lo, label) for lo, _, label in COMFORT_REACTIONS[1:] if lo <= 1.2 * max(values, default=0.0)]
    for lo, _ in marks:
        ax.axvline(lo, color="grey", lw=0.8, ls=":")
    top = ax.secondary_xaxis("top")  # the range names above the bars, never over them
    top.set_xticks([lo for lo, _ in marks], [label for _, label in marks], rotation=25, ha="left", fontsize=7)
    top.set_xlabel("comfort ranges of ISO 2631-1 Annex C (dotted)", fontsize=8)
    ax.set_xlabel("weighted RMS a_w, vector sum a_v (k = 1) [m/s²]")
    ax.invert_yaxis()


def plot_evaluation(ev: Evaluation, path: str | None = None) -> Any:
    """Draw :class:`Evaluation` ``ev``; save to ``path`` (PNG) when given. Returns the figure."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 11))
    _time_panel(axes[0], ev)
    _band_panel(axes[1], ev)
    _summary_panel(axes[2], ev)
    fig.suptitle(f"ISO 2631-1 evaluation of {ev.source}", fontsize=10)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def plot_calibration(cal: Any, path: str | None = None) -> Any:
    """Measured PSDs (Welch) against the model before and after a calibration, one panel per channel.

    ``cal`` is a :class:`busctrl.recordings.calibrate.Calibration`; the fitted band is shaded, and
    the frequency axis ends an octave above it.
    """
    names = list(cal.channels)
    ncol = 2 if len(names) > 1 else 1
    nrow = math.ceil(len(names) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6 * ncol, 3.2 * nrow), squeeze=False)
    f = cal.spectra.f_hz
    keep = (f > 0) & (f <= 2 * cal.band_hz[1])  # the fitted band and an octave above it
    omega = 2 * np.pi * f[keep]
    for k, name in enumerate(names):
        ax = axes.flat[k]
        ax.loglog(omega, cal.spectra.psd[name][keep], color="k", lw=0.8, label="measured (Welch)")
        for S, style, color, label in ((cal.model_before[k], "--", "tab:grey", "model, start"),
                                       (cal.model_after[k], "-", "tab:red", "model, calibrated")):
            S = S[keep]
            ax.loglog(omega, np.where(S > 0, S, np.nan), style, color=color, label=label)  # zero outside the road band
        ax.axvspan(*(2 * np.pi * b for b in cal.band_hz), color="tab:blue", alpha=0.08)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("ω [rad/s]")
        ax.set_ylabel("PSD [(m/s²)²/Hz]")
        add_hz_axis(ax)
    for ax in axes.flat[len(names):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7)
    # fixed margins: tight_layout's measuring of the log axes and their Hz axes took seconds
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.07, top=0.93, hspace=0.75, wspace=0.25)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
