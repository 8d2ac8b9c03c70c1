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

from busctrl.frequency import PAPER_SPEED, check_omega, frequency_response
from busctrl.road_input import harmonic_road_input, road_inputs, vehicle_of
from busctrl.vehicle import Vehicle

__all__ = ["physical_response", "bode", "plot_seat_amplitude"]

HARMONIC_ROAD = "harmonic_road"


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
        if name == HARMONIC_ROAD:
            v = vehicle_of(sys, vehicle)
            H = frequency_response(sys, w, inputs=road_inputs(v), outputs=outputs)
            u = harmonic_road_input(w, v, speed=speed, amplitude=1.0)
            columns.append(np.einsum("ijk,jk->ik", H, u))
        elif name.startswith("road_") and not name.startswith("road_rate_") and f"road_rate_{name[5:]}" in \
                sys.input_labels:
            H = frequency_response(sys, w, inputs=[name, f"road_rate_{name[5:]}"], outputs=outputs)
            columns.append(H[:, 0] + 1j * w * H[:, 1])
        else:
            columns.append(frequency_response(sys, w, inputs=[name], outputs=outputs)[:, 0])
    data = np.stack(columns, axis=1)
    return ct.FrequencyResponseData(data, w, inputs=list(inputs), outputs=list(outputs), name=sys.name)


def _mark(axes: np.ndarray, omega_marks: Sequence[float] | None, hz: bool) -> None:
    if omega_marks is None:
        return
    scale = 1 / (2 * np.pi) if hz else 1.0
    for ax in np.ravel(axes):
        lo, hi = ax.get_xlim()
        for w in omega_marks:
            if lo <= w * scale <= hi:
                ax.axvline(w * scale, color="0.6", lw=0.7, ls=":", zorder=0)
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

    Parameters
    ----------
    sys, inputs, outputs, vehicle, speed
        As for :func:`physical_response`.
    omega : array_like, optional
        Frequencies [rad/s]; default 0.1–1000 rad/s, logarithmic.
    hz : bool
        Frequency axis in Hz instead of rad/s.
    natural_frequencies : sequence of float, optional
        Frequencies to mark with vertical lines [rad/s], e.g.
        ``modal_analysis().omega_rad_s``.
    **bode_kwargs
        Passed to :func:`control.bode_plot` (e.g. ``dB=True``).

    Returns
    -------
    control.ControlPlot
    """
    w = np.logspace(-1, 3, 2000) if omega is None else omega
    frd = physical_response(sys, w, inputs, outputs, vehicle=vehicle, speed=speed)
    cplt = ct.bode_plot(frd, Hz=hz, **bode_kwargs)
    _mark(cplt.axes, natural_frequencies, hz)
    return cplt


def plot_seat_amplitude(
    omega: np.ndarray,
    curves: Mapping[str, Mapping[str, np.ndarray]],
    *,
    hz: bool = False,
    natural_frequencies: Sequence[float] | None = None,
    title: str | None = None,
) -> plt.Figure:
    """Seat displacement amplitude against frequency, one panel per seat (paper Figs 6, 7, 10, 11).

    Parameters
    ----------
    omega : ndarray, shape (n_freq,)
        Frequencies [rad/s].
    curves : mapping of label to {seat: amplitude [m]}
        E.g. ``{"undamped": seat_displacement_amplitude(...)}``.
    hz : bool
        Plot against Hz instead of rad/s.
    natural_frequencies : sequence of float, optional
        Vertical lines at these frequencies [rad/s].
    title : str, optional
        Figure title.
    """
    seats = list(next(iter(curves.values())))
    fig, axes = plt.subplots(len(seats), 1, sharex=True, figsize=(7, 2.4 * len(seats)), squeeze=False)
    x = omega / (2 * np.pi) if hz else omega
    for ax, seat in zip(axes[:, 0], seats):
        for label, amp in curves.items():
            ax.plot(x, 100 * amp[seat], label=label)
        ax.set_ylabel(f"{seat} seat\namplitude [cm]")
        ax.grid(True, alpha=0.3)
    _mark(axes, natural_frequencies, hz)
    axes[-1, 0].set_xlabel("frequency [Hz]" if hz else "frequency ω [rad/s]")
    axes[0, 0].legend(loc="upper right")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
