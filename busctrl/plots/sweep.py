"""The sweep's figure: comfort against speed per seat, one panel per road (:meth:`busctrl.SweepResult.plot`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt

from busctrl.analysis.bodyseat import STATISTICS
from busctrl.analysis.comfort import COMFORT_REACTIONS
from busctrl.analysis.sweepresult import SweepResult
from busctrl.errors import ParameterError
from busctrl.metrics import ACCELERATION_RMS, DISPLACEMENT_RMS, TRAVEL_RMS, WEIGHTED_ACCELERATION_RMS

__all__ = ["plot_sweep"]


def plot_sweep(result: SweepResult, *, statistic: str = WEIGHTED_ACCELERATION_RMS, seats: Sequence[str] | None = None,
               max_seats: int = 6, fig: Any = None) -> Any:
    """Comfort against speed per seat, one panel per road.

    The nominal vehicle as a line (solid: full, dashed: empty), the 5–95 % band of the
    samples shaded, and the lower bounds of ISO 2631-1's comfort ranges (public transport)
    marked when ``statistic`` is a_w.

    Parameters
    ----------
    result : SweepResult
        From :func:`busctrl.comfort_sweep`.
    statistic : str
        One of :data:`~busctrl.analysis.bodyseat.STATISTICS` [m/s² or m].
    seats : sequence of str, optional
        Seats to draw; by default all, or the ``max_seats`` with the highest mean.
    max_seats : int
        At most this many seats when ``seats`` is not given.
    fig : matplotlib.figure.Figure, optional
        Figure to draw on; a new one by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if statistic not in STATISTICS:
        raise ParameterError(f"statistic = {statistic!r}: expected one of {list(STATISTICS)}")
    df = result.rows
    if seats is None:
        means = df.groupby("seat")[statistic].mean()
        chosen = [s for s in result.seats if s in means.index]
        if len(chosen) > max_seats:
            top = set(means.loc[chosen].sort_values(ascending=False).index[:max_seats])
            chosen = [s for s in chosen if s in top]
    else:
        chosen = list(result.vehicle.check_seats(seats))
    roads = [r for r in result.roads if (df["road"] == r).any()]
    if fig is None:
        fig = plt.figure(figsize=(4.2 * max(1, len(roads)) + 1.5, 4.0), constrained_layout=True)
    axes = fig.subplots(1, max(1, len(roads)), sharey=True, squeeze=False)[0]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    styles = {"full": "-", "empty": "--"}
    unit = "m" if statistic.endswith("_m") else "m/s²"
    label = {WEIGHTED_ACCELERATION_RMS: "a_w, Wk-weighted RMS acceleration",
             ACCELERATION_RMS: "RMS acceleration", DISPLACEMENT_RMS: "RMS displacement",
             TRAVEL_RMS: "RMS seat travel"}[statistic]
    top = 0.0
    for ax, road in zip(axes, roads):
        on_road = df[df["road"] == road]
        for k, seat in enumerate(chosen):
            color = colors[k % len(colors)]
            for load in result.loads:
                part = on_road[(on_road["seat"] == seat) & (on_road["load"] == load)]
                if part.empty:
                    continue
                nominal = part[part["sample"] == 0].sort_values("speed_kmh")
                ax.plot(nominal["speed_kmh"], nominal[statistic], styles.get(load, ":"), color=color,
                        marker="o", ms=3, label=f"{seat} ({load})" if len(result.loads) > 1 else seat)
                top = max(top, float(part[statistic].max()))
                drawn = part[part["sample"] > 0]
                if not drawn.empty:
                    q = drawn.groupby("speed_kmh")[statistic].quantile([0.05, 0.95]).unstack()
                    ax.fill_between(q.index.to_numpy(), q[0.05].to_numpy(), q[0.95].to_numpy(),
                                    color=color, alpha=0.15, lw=0)
        ax.set_title(f"road {road}", fontsize=10)
        ax.set_xlabel("speed [km/h]")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(f"{label} [{unit}]")
    if statistic == WEIGHTED_ACCELERATION_RMS and top > 0:
        ylim = 1.1 * top
        for ax in axes:
            ax.set_ylim(0.0, ylim)
            for lo, _hi, text in COMFORT_REACTIONS:
                if 0 < lo < ylim:
                    ax.axhline(lo, color="0.4", lw=0.7, ls=":")
                    ax.text(0.01, lo, f" {text} from {lo:g}", transform=ax.get_yaxis_transform(),
                            fontsize=6, va="bottom", color="0.3")
    axes[-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    band = ", 5–95 % of the samples shaded" if result.samples > 0 else ""
    fig.suptitle(f"{result.vehicle.name}: comfort against speed (nominal vehicle{band})", fontsize=10)
    return fig
