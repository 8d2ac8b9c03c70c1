"""The paper's three-panel seat figures (driver, p1, p2), as the report draws them."""

from __future__ import annotations

import textwrap
from collections.abc import Iterable

import matplotlib.pyplot as plt

from busctrl.model.parameters import SEAT_NAMES
from busctrl.plots.frequency import add_hz_axis

__all__ = ["SEAT_LABELS", "add_hz_axis", "mark_frequencies", "seat_figure"]

#: Panel labels as in the paper's figures.
SEAT_LABELS: dict[str, str] = {
    "driver": "(a) driver's seat",
    "p1": "(b) passenger's seat P1 (middle)",
    "p2": "(c) passenger's seat P2 (rear overhang)",
}


def seat_figure(title: str, *, height: float = 8.0, sharex: bool = True):
    """A figure with three stacked panels (driver, p1, p2) and ``title`` on top.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : dict of str to matplotlib.axes.Axes
        Keyed by seat name.
    """

    fig, axs = plt.subplots(3, 1, figsize=(8.0, height), sharex=sharex, constrained_layout=True)
    fig.suptitle(textwrap.fill(title, 95) if "\n" not in title else title, fontsize=10.5)
    axes = dict(zip(SEAT_NAMES, axs, strict=True))
    for seat, ax in axes.items():
        ax.set_title(SEAT_LABELS[seat], fontsize=9, loc="left")
        ax.grid(True, which="both", alpha=0.3)
    return fig, axes


def mark_frequencies(ax, omega: Iterable[float], *, label: str, **style) -> None:
    """Vertical lines at ``omega`` [rad/s], one legend entry ``label``."""
    style = {"color": "0.5", "lw": 0.7, "ls": ":", **style}
    for i, w in enumerate(omega):
        ax.axvline(w, label=label if i == 0 else None, **style)
