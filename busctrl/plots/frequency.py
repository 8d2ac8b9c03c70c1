"""Bode plots and seat-amplitude plots of the bus, on :func:`control.bode_plot`.

Road inputs are physical: asking for input ``"road_front_left"`` gives the response to the
road *profile* under the front-left wheel, i.e. the displacement input plus ``jω`` times
the road-rate input ``road_rate_front_left`` (the tyre damper sees road velocity). The pseudo
input ``"harmonic_road"`` is the paper's road: the same unit profile under all four
wheels, the rear ones delayed by ``l/V``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from busctrl.analysis.frequency import HARMONIC_ROAD_INPUT, ModalResponse, check_omega
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import harmonic_road_input, road_inputs, vehicle_of
from busctrl.road.profiles import PAPER_SPEED
from busctrl.signals import signal_unit

__all__ = ["physical_response", "bode", "plot_seat_amplitude", "add_hz_axis"]

def _ratio_unit(output: str, input_: str) -> str:
    out, inp = signal_unit(output), signal_unit(input_)
    if not out or not inp:
        return "-"
    return "-" if out == inp else f"({out})/{inp}" if "/" in out else f"{out}/{inp}"


def add_hz_axis(ax) -> None:
    """A secondary x axis on top of ``ax`` in Hz, for a primary x axis in rad/s.

    busctrl's figures follow one rule: frequency in rad/s on the primary (bottom) axis,
    the same frequency in Hz on a secondary axis on top.
    """
    if getattr(ax, "_busctrl_hz_axis", False):  # drawing twice on the same axes: one Hz axis
        return
    sec = ax.secondary_xaxis("top", functions=(lambda w: w / (2 * np.pi), lambda f: f * 2 * np.pi))
    sec.set_xlabel("frequency [Hz]", fontsize=8)
    sec.tick_params(labelsize=8)
    ax._busctrl_hz_axis = True


def physical_response(
    sys: ct.StateSpace,
    omega: Sequence[float] | np.ndarray,
    inputs: Sequence[str],
    outputs: Sequence[str],
    *,
    vehicle: Vehicle | None = None,
    speed: float = PAPER_SPEED,
) -> ct.FrequencyResponseData:
    """Frequency response with road inputs taken as physical road profiles.

    Parameters
    ----------
    sys : control.StateSpace
        A system built by :func:`busctrl.build_bus` (or with the same input names).
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s].
    inputs : sequence of str
        Input names: any input of ``sys``; ``road_<wheel>`` means the road profile
        under that wheel [per m of road]; ``"harmonic_road"`` the paper's all-wheel
        road with every axle's delay.
    outputs : sequence of str
        Output names of ``sys``.
    vehicle : Vehicle, optional
        For ``"harmonic_road"``: where the axles are; by default the vehicle ``sys`` was
        built from.
    speed : float
        ``V`` [m/s], for ``"harmonic_road"``.

    Returns
    -------
    control.FrequencyResponseData
        Outputs × inputs, with the given names, at ``omega`` [rad/s]. Its ``frdata``
        has shape (n_outputs, n_inputs, n_freq) always; python-control's ``complex``
        property squeezes a single-input single-output response to (n_freq,).
    """
    w = check_omega(omega)
    if isinstance(inputs, str):
        inputs = [inputs]
    if isinstance(outputs, str):
        outputs = [outputs]
    columns = []
    for name in inputs:
        if name == HARMONIC_ROAD_INPUT:
            v = vehicle_of(sys, vehicle)
            H = ModalResponse(sys, inputs=road_inputs(v), outputs=outputs)(w)
            u = harmonic_road_input(w, v, speed=speed, amplitude=1.0)
            columns.append(np.einsum("ijk,jk->ik", H, u))
        elif name.startswith("road_") and not name.startswith("road_rate_") and f"road_rate_{name[5:]}" in \
                sys.input_labels:
            H = ModalResponse(sys, inputs=[name, f"road_rate_{name[5:]}"], outputs=outputs)(w)
            columns.append(H[:, 0] + 1j * w * H[:, 1])
        else:
            columns.append(ModalResponse(sys, inputs=[name], outputs=outputs)(w)[:, 0])
    data = np.stack(columns, axis=1)
    return ct.FrequencyResponseData(data, w, inputs=list(inputs), outputs=list(outputs), name=sys.name)


def _mark(axes: np.ndarray, omega_marks: Sequence[float] | None, hz: bool,
          label: str = "natural frequencies") -> None:
    """Dotted vertical lines at ``omega_marks`` [rad/s]; one legend entry ``label`` per axes."""
    if omega_marks is None:
        return
    scale = 1 / (2 * np.pi) if hz else 1.0
    for ax in np.ravel(axes):
        lo, hi = ax.get_xlim()
        first = True
        for w in omega_marks:
            if lo <= w * scale <= hi:
                ax.axvline(w * scale, color="0.6", lw=0.7, ls=":", zorder=0, label=label if first else None)
                first = False
        ax.set_xlim(lo, hi)


def bode(
    sys: ct.StateSpace,
    inputs: Sequence[str],
    outputs: Sequence[str],
    omega: Sequence[float] | np.ndarray | None = None,
    *,
    hz: bool = False,
    natural_frequencies: Sequence[float] | None = None,
    vehicle: Vehicle | None = None,
    speed: float = PAPER_SPEED,
    **bode_kwargs,
) -> ct.ControlPlot:
    """Bode plot of named inputs to named outputs, drawn by :func:`control.bode_plot`.

    The title names the channels, the magnitude carries the unit of the ratio (e.g.
    ``(m/s²)/m`` for a seat acceleration per metre of road; ``-`` for m/m), the phase is
    wrapped to about ±180°, and for one input with ``hz=False`` a secondary axis on top gives
    the frequency in Hz.

    Parameters
    ----------
    sys, inputs, outputs, vehicle, speed
        As for :func:`physical_response`.
    omega : array_like, optional
        Frequencies [rad/s]; default 0.1–1000 rad/s, logarithmic.
    hz : bool
        Frequency axis in Hz instead of rad/s.
    natural_frequencies : sequence of float, optional
        Frequencies to mark with dotted vertical lines, labelled "natural frequencies"
        [rad/s], e.g. ``modal_analysis().omega_rad_s``.
    **bode_kwargs
        Passed to :func:`control.bode_plot` (e.g. ``dB=True``, ``title=...``,
        ``wrap_phase=False``).

    Returns
    -------
    control.ControlPlot
    """
    if isinstance(inputs, str):
        inputs = [inputs]
    if isinstance(outputs, str):
        outputs = [outputs]
    w = np.logspace(-1, 3, 2000) if omega is None else omega
    frd = physical_response(sys, w, inputs, outputs, vehicle=vehicle, speed=speed)
    units = sorted({_ratio_unit(o, i) for o in outputs for i in inputs})
    single = len(inputs) == 1 and len(outputs) == 1
    bode_kwargs.setdefault("wrap_phase", -179.0)  # [-179°, 181°): a phase of ±180° (numerically either) shows as 180°
    title = "Bode plot: " + ", ".join(inputs) + " → " + ", ".join(outputs)
    if not bode_kwargs.get("dB"):
        if single:
            bode_kwargs.setdefault("magnitude_label", f"magnitude [{units[0]}]")
        else:
            title += " (magnitudes in " + ", ".join(units) + ")"
    bode_kwargs.setdefault("title", title)
    cplt = ct.bode_plot(frd, Hz=hz, **bode_kwargs)
    _mark(cplt.axes, natural_frequencies, hz)
    if natural_frequencies is not None:
        cplt.axes[0, 0].legend(fontsize=8, loc="best")
    if not hz and len(inputs) == 1:  # with several inputs python-control labels the columns on top
        add_hz_axis(cplt.axes[0, 0])
        cplt.figure.subplots_adjust(top=0.84)  # room for the Hz axis under the title
    return cplt


def plot_seat_amplitude(
    omega: np.ndarray,
    curves: Mapping[str, Mapping[str, np.ndarray]],
    *,
    hz: bool = False,
    natural_frequencies: Sequence[float] | None = None,
    title: str | None = None,
    log: bool = True,
) -> plt.Figure:
    """Seat displacement amplitude [m] against frequency, one panel per seat (paper Figs 6, 7, 10, 11).

    The frequency axis is rad/s with Hz on a secondary axis on top (or Hz alone with
    ``hz=True``); the amplitude is in metres, like ``busctrl frf``'s table.

    Parameters
    ----------
    omega : ndarray, shape (n_freq,)
        Frequencies [rad/s]. Use a grid that resolves the resonances (e.g.
        :func:`busctrl.design.paper.resonance_grid`), or lightly damped peaks are under-drawn.
    curves : mapping of label to {seat: amplitude [m]}
        E.g. ``{"undamped": seat_displacement_amplitude(...)}``.
    hz : bool
        Plot against Hz instead of rad/s.
    natural_frequencies : sequence of float, optional
        Dotted vertical lines at these frequencies [rad/s], labelled "natural frequencies".
    title : str, optional
        Figure title.
    log : bool
        Logarithmic amplitude axis (default), as the report's figures.

    Returns
    -------
    matplotlib.figure.Figure
    """
    seats = list(next(iter(curves.values())))
    fig, axes = plt.subplots(len(seats), 1, sharex=True, figsize=(7, 2.4 * len(seats) + 0.4), squeeze=False)
    x = omega / (2 * np.pi) if hz else omega
    for ax, seat in zip(axes[:, 0], seats):
        for label, amp in curves.items():
            ax.plot(x, amp[seat], label=label)
        if log:
            ax.set_yscale("log")
        ax.set_ylabel(f"{seat} seat\namplitude [m]")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlim(x[0], x[-1])
    _mark(axes, natural_frequencies, hz)
    axes[-1, 0].set_xlabel("frequency [Hz]" if hz else "frequency ω [rad/s]")
    if not hz:
        add_hz_axis(axes[0, 0])
    axes[0, 0].legend(loc="upper right", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
