"""Figures of the design studies: sensitivities (:meth:`busctrl.design.sensitivity.SensitivityResult.plot`)
and the mass trade study (:meth:`busctrl.design.trade.MassTradeStudy.plot`)."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from busctrl.design.sensitivity import SensitivityResult
from busctrl.design.trade import MassTradeStudy

__all__ = ["plot_sensitivity", "plot_mass_trade"]


def plot_sensitivity(result: SensitivityResult, ax: Any = None, *, top: int = 15) -> Any:
    """Grouped horizontal bars of the ``top`` parameters' normalised sensitivities, one bar per seat.

    Parameters
    ----------
    result : SensitivityResult
        From :func:`busctrl.weighted_acceleration_sensitivity`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure by default.
    top : int
        How many parameters (largest ``|S|`` first).

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows = result.sorted_rows()[:top][::-1]
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.5, 0.35 * len(rows) + 1.5))
    else:
        fig = ax.figure
    y = np.arange(len(rows))
    n = len(result.seats)
    height = 0.8 / n
    for j, seat in enumerate(result.seats):
        ax.barh(y + (j - (n - 1) / 2) * height, [r[1][seat] for r in rows], height=height, label=seat)
    ax.set_yticks(y, [r[0] for r in rows], fontsize=8)
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlabel("normalised sensitivity d ln(a_w) / d ln(p) [-]")
    ax.set_title("Sensitivity of Wk-weighted RMS seat acceleration (random road)")
    if n <= 12:
        ax.legend(title="seat", fontsize=8)
    fig.tight_layout()
    return fig


def plot_mass_trade(result: MassTradeStudy, ax: Any = None) -> Any:
    """Reduction of the objective against absorber mass, one line per seat.

    Parameters
    ----------
    result : MassTradeStudy
        From :func:`busctrl.mass_trade_study`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.5, 4.0))
    else:
        fig = ax.figure
    for seat in result.reduction_percent:
        ax.plot(result.masses_kg, result.reduction_percent[seat], marker=".", label=seat)
    d = result.designs[0]
    ax.set_xlabel("absorber mass under each seat [kg]")
    ax.set_ylabel(f"reduction of RMS {d.objective.replace('_', ' ')} [%]")
    ax.set_title(f"H2-optimal absorbers: reduction against mass ({d.vehicle.name}, random road)")
    ax.grid(True, alpha=0.3)
    ax.legend(title="seat")
    fig.tight_layout()
    return fig
