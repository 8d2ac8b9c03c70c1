"""Plots of random-road response PSDs (matplotlib).

:func:`plot_response_psd` draws the one-sided PSD of named outputs of any system with the
bus's road inputs; :func:`plot_seat_psd` draws, for the bus as configured, the PSD of one
seat statistic (displacement, acceleration, Wk-weighted acceleration or travel) for all
three seats. Both return the :class:`matplotlib.axes.Axes` they drew on, so curves for
several configurations can share one figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from busctrl.analysis.psd import response_psd
from busctrl.errors import ParameterError
from busctrl.metrics import key_for, output_prefix, psd_unit
from busctrl.metrics import unit as metric_unit
from busctrl.model.bus import BusLike, as_bus
from busctrl.plots.frequency import add_hz_axis
from busctrl.road.profiles import paper_road
from busctrl.road.shaping import check_road

__all__ = ["draw_psds", "plot_response_psd", "plot_seat_psd", "SEAT_QUANTITIES"]

#: Seat quantities of :func:`plot_seat_psd`: output prefix and PSD unit.
SEAT_QUANTITIES: dict[str, tuple[str, str]] = {
    q: (output_prefix(key_for(q)), psd_unit(metric_unit(key_for(q))))
    for q in ("displacement", "acceleration", "weighted_acceleration", "travel")
}


def draw_psds(f_hz: np.ndarray, names: Sequence[str], values: np.ndarray, *, unit: str, ax=None,
              label_prefix: str = "", **line_kw: object):
    """Log-log PSD curves against frequency: rad/s at the bottom, Hz on top, densities per Hz.

    Parameters
    ----------
    f_hz : ndarray, shape (n_f,)
        Frequencies [Hz] (any order).
    names : sequence of str, length n_out
    values : ndarray, shape (n_out, n_f)
        One-sided PSDs [unit per Hz].
    unit : str
        Shown on the y axis.
    ax, label_prefix, **line_kw :
        Axes to draw on (a new figure by default), a prefix of each label, and
        :meth:`matplotlib.axes.Axes.loglog` options.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5))
    f = np.asarray(f_hz, dtype=float)
    order = np.argsort(f)
    for name, row in zip(names, np.asarray(values), strict=True):
        ax.loglog(2 * np.pi * f[order], row[order], label=f"{label_prefix}{name}", **line_kw)
    ax.set_xlabel("frequency ω [rad/s]")
    ax.set_ylabel(f"one-sided PSD [{unit}] (per Hz)")
    add_hz_axis(ax)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax


def plot_response_psd(sys: BusLike | ct.StateSpace, outputs: Sequence[str], road: object, *, vehicle: Any = None,
                      f_hz: np.ndarray | None = None, ax=None, label_prefix: str = "",
                      unit: str = "unit²/Hz", **line_kw: object):
    """Log-log plot of the one-sided response PSD of ``outputs`` (:func:`busctrl.analysis.psd.response_psd`).

    Like every busctrl figure, the frequency axis is rad/s with Hz on top; the density
    stays per Hz (its integral over f in Hz is the variance).

    Parameters
    ----------
    sys : Bus, Vehicle, BusParameters, file or example name, control.StateSpace, optional
        The bus (a vehicle is built into one, ``None`` is the paper's), or any system with
        its road inputs.
    outputs : sequence of str
        Output names (``aw_<seat>`` for Wk-weighted seat accelerations).
    road : road object
        See :mod:`busctrl.road.profiles`.
    vehicle : Vehicle, optional
        Where the axles are; by default the vehicle ``sys`` was built from.
    f_hz : ndarray, optional
        Frequencies [Hz]; 2000 log-spaced points across the road band by default.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure by default.
    label_prefix : str
        Prepended to each curve's label (the output name).
    unit : str
        Unit shown on the y axis.
    **line_kw
        Passed to :meth:`matplotlib.axes.Axes.loglog`.

    Returns
    -------
    matplotlib.axes.Axes
    """
    lo, hi = check_road(road)
    f = np.geomspace(lo, hi, 2000) if f_hz is None else np.asarray(f_hz, dtype=float)
    S = response_psd(sys, f, outputs, road, vehicle=vehicle)
    return draw_psds(f, list(outputs), S, unit=unit, ax=ax, label_prefix=label_prefix, **line_kw)


def plot_seat_psd(bus: BusLike = None, road: object | None = None, *,
                  quantity: str = "weighted_acceleration", seats: Sequence[str] | None = None,
                  f_hz: np.ndarray | None = None, ax=None, label_prefix: str = "", **line_kw: object):
    """PSD of one seat quantity for the seats of the bus as configured, on the random road.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus with its absorbers, damped or not; a vehicle is built into one; the paper's
        bus by default.
    road : road object, optional
        :func:`busctrl.road.profiles.paper_road` by default.
    quantity : {"displacement", "acceleration", "weighted_acceleration", "travel"}
        Which seat signal.
    seats : sequence of str
        Seat names.
    f_hz, ax, label_prefix, **line_kw :
        As :func:`plot_response_psd`.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from busctrl import Bus, PAPER_ABSORBERS
    >>> from busctrl.plots.psd import plot_seat_psd
    >>> ax = plot_seat_psd(Bus(), label_prefix="no absorbers: ")
    >>> ax = plot_seat_psd(Bus(absorbers=PAPER_ABSORBERS), ax=ax, label_prefix="eq. 24: ", linestyle="--")
    """

    if quantity not in SEAT_QUANTITIES:
        raise ParameterError(f"quantity = {quantity!r}: expected one of {list(SEAT_QUANTITIES)}")
    road = paper_road() if road is None else road
    prefix, unit = SEAT_QUANTITIES[quantity]
    bus = as_bus(bus).system
    seats = bus.vehicle.check_seats(seats)
    ax = plot_response_psd(bus, [f"{prefix}_{s}" for s in seats], road, f_hz=f_hz,
                           ax=ax, label_prefix=label_prefix, unit=unit, **line_kw)
    ax.set_title(f"seat {quantity.replace('_', ' ')} PSD on the random road", pad=24)
    top = max(line.get_ydata().max() for line in ax.get_lines())
    ax.set_ylim(top / 1e6, top * 3)  # six decades: the resonances, not the roll-off
    return ax
