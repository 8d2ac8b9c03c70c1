"""Plots of transient runs: seat shock metrics against speed (the curve behind a speed limit)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np

from busctrl.errors import ParameterError
from busctrl.metrics import ACCELERATION_PEAK, COMPRESSION_DOSE, MTVV, VDV, describe, unit

__all__ = ["plot_metrics_against_speed"]

_DEFAULT = (ACCELERATION_PEAK, VDV, MTVV, COMPRESSION_DOSE)
_MAX_LABELLED = 8  # seats named in the legend; more are drawn thin and grey


def plot_metrics_against_speed(speeds_kmh: Sequence[float], seats: Mapping[str, Sequence[Mapping[str, float | None]]],
                               *, metrics: Sequence[str] = _DEFAULT, title: str | None = None) -> plt.Figure:
    """One panel per metric, one line per seat, against speed.

    Parameters
    ----------
    speeds_kmh : sequence of float
        The speeds [km/h].
    seats : mapping of seat name to a sequence of metric dicts
        Per seat, one dict of metrics per speed (keys of :mod:`busctrl.metrics`).
    metrics : sequence of str
        Metric keys to draw (peak acceleration, VDV, MTVV and S_ed by default).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    speeds = np.asarray(speeds_kmh, dtype=float)
    for seat, rows in seats.items():
        if len(rows) != speeds.size:
            raise ParameterError(f"seat {seat!r}: {len(rows)} results for {speeds.size} speeds")
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.0 * len(metrics), 3.4), squeeze=False)
    names = list(seats)
    labelled = set(names[:_MAX_LABELLED]) if len(names) > _MAX_LABELLED else set(names)
    for ax, key in zip(axes[0], metrics, strict=True):
        for seat in names:
            y = np.array([np.nan if r.get(key) is None else float(r[key]) for r in seats[seat]])
            if seat in labelled:
                ax.plot(speeds, y, marker="o", label=seat)
            else:
                ax.plot(speeds, y, color="0.7", linewidth=0.8)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel(f"{key.split('_m_s')[0].split('_MPa')[0].replace('_', ' ')} [{unit(key)}]")
        ax.set_title(describe(key), fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=7, title=None if len(names) <= _MAX_LABELLED else f"first {_MAX_LABELLED} seats")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
