"""The comfort map's figure: a top view of the floor's a_w and the seats (:meth:`busctrl.ComfortMap.plot`)."""

from __future__ import annotations

from typing import Any

import matplotlib.patheffects as path_effects
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import Normalize

from busctrl.analysis.comfort import COMFORT_REACTIONS
from busctrl.analysis.comfortmap import ComfortMap
from busctrl.metrics import WEIGHTED_ACCELERATION_RMS

__all__ = ["plot_comfort_map"]


def plot_comfort_map(result: ComfortMap, ax: Any = None, *, labels: bool = True) -> Any:
    """Top view of the vehicle: the floor's ``a_w`` as a heat map, seats as markers, axles drawn.

    Each seat's marker is coloured by its own (seat-mass) ``a_w`` on the same scale as the
    floor; the colour bar marks the bounds of ISO 2631-1's comfort ranges.

    Parameters
    ----------
    result : ComfortMap
        From :func:`busctrl.comfort_map`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure sized to the vehicle by default.
    labels : bool
        Write each seat's name by its marker.

    Returns
    -------
    matplotlib.axes.Axes
        x forward of the centre of gravity [m], y to the left [m]; colours a_w [m/s²].
    """
    if ax is None:
        length = float(np.ptp(result.x_m)) or 1.0
        width = float(np.ptp(result.y_m)) or 1.0
        _, ax = plt.subplots(figsize=(min(16.0, 3.0 + 0.9 * length), 2.2 + 1.1 * width), constrained_layout=True)
    floor = result.floor_weighted_acceleration_rms_m_s2
    seat_aw = np.array([v[WEIGHTED_ACCELERATION_RMS] for v in result.seats.values()])
    values = np.concatenate([floor.ravel(), seat_aw])
    norm = Normalize(vmin=0.0, vmax=float(values.max()) * 1.05 if values.size else 1.0)
    mesh = ax.pcolormesh(result.x_m, result.y_m, floor, shading="gouraud", cmap="viridis", norm=norm)
    for axle in result.vehicle.axles:
        ax.plot([axle.x, axle.x], [-axle.tyre_half_track, axle.tyre_half_track], color="0.15", lw=2.5)
        for y in (-axle.tyre_half_track, axle.tyre_half_track):
            ax.add_patch(plt.Rectangle((axle.x - 0.5, y - 0.12), 1.0, 0.24, color="0.15"))
        ax.annotate(f"{axle.name} axle", (axle.x, -axle.tyre_half_track - 0.2), ha="center", va="top",
                    fontsize=7)
    if result.seats:
        xs = [result.vehicle.seat(s).x for s in result.seats]
        ys = [result.vehicle.seat(s).y for s in result.seats]
        ax.scatter(xs, ys, c=seat_aw, cmap="viridis", norm=norm, s=70, marker="s", edgecolors="white",
                   linewidths=1.0, zorder=3)
        if labels:
            small = 6 if len(result.seats) > 20 else 8
            for name, x, y in zip(result.seats, xs, ys):
                # white with a dark outline: readable on the floor's colours and on the white margin alike
                ax.annotate(name, (x, y), xytext=(0, 7), textcoords="offset points", ha="center",
                            fontsize=small, color="white", zorder=4,
                            path_effects=[path_effects.withStroke(linewidth=1.5, foreground="0.15")])
    bar = ax.figure.colorbar(mesh, ax=ax, pad=0.01)
    top = norm.vmax
    for lo, hi, label in COMFORT_REACTIONS:
        if lo < top:
            bar.ax.axhline(lo, color="white", lw=0.8)
            mid = min((lo + min(hi, top)) / 2, top)
            # the range's name right of the tick labels (offset in points, whatever the bar's width)
            bar.ax.annotate(label, (1.0, mid), xycoords=bar.ax.get_yaxis_transform(), xytext=(34, 0),
                            textcoords="offset points", fontsize=6, va="center")
    # the bar's label beyond the longest range name ("a little uncomfortable" at 6 pt: about 65 pt)
    bar.set_label("Wk-weighted RMS acceleration a_w [m/s²]", labelpad=76)
    # every seat and wheel inside the frame (the floor grid alone may end at the outermost seats)
    xs_all = [*np.ravel(result.x_m), *(result.vehicle.seat(s).x for s in result.seats),
              *(a.x + d for a in result.vehicle.axles for d in (-0.5, 0.5))]
    ys_all = [*np.ravel(result.y_m), *(result.vehicle.seat(s).y for s in result.seats),
              *(a.tyre_half_track * d for a in result.vehicle.axles for d in (-1.2, 1.2))]
    ax.set_xlim(min(xs_all) - 0.3, max(xs_all) + 0.3)
    ax.set_ylim(min(ys_all) - 0.35, max(ys_all) + 0.25)
    ax.set_aspect("equal")
    ax.set_xlabel("x, forward of the centre of gravity [m] (front to the right)")
    ax.set_ylabel("y, left [m]")
    ax.set_title(f"{result.vehicle.name}: ride comfort on the floor and at the seats "
                 f"({result.road.speed * 3.6:.0f} km/h)", fontsize=10)
    return ax
