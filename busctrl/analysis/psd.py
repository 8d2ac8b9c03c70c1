"""The response PSD of the bus on the random road: per-track transfers, one-sided PSDs, the named result.

Road model: the left and right tracks are independent, each with the one-sided temporal
PSD ``Φ(f)`` of the road (:mod:`busctrl.road.profiles`, [m²/Hz]); each axle's wheel on a track sees
the front axle's profile ``τ_a = (x_front − x_a)/V`` later, and the tyre damper sees the
road velocity, ``road_rate = jω·road`` (:mod:`busctrl.road.inputs`). For an output ``y`` of
the bus the transfer from a track's profile (:func:`track_transfer`) is

.. math::

    H_{track}(j\\omega) = \\sum_{a} \\big(H_{r_a} + j\\omega H_{\\dot r_a}\\big)\\, e^{-j\\omega \\tau_a}

over the axles' wheels on that track (the delays exact), and the one-sided response PSD
(:func:`psd_values`, :func:`response_psd`) sums the two independent tracks:

.. math::

    S_y(f) = \\big(|H_{left}|^2 + |H_{right}|^2\\big)\\, \\Phi(f).

Wk-weighted seat accelerations are named ``aw_<seat>``: ``S_aw = |Wk(j2πf)|² S_a``
(:func:`busctrl.analysis.comfort.wk_weighting`). The variance, ``∫ S_y df`` over the road
band, is :mod:`busctrl.analysis.spectral`'s.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import control as ct
import numpy as np

from busctrl.analysis.comfort import wk_weighting
from busctrl.analysis.frequency import ModalResponse
from busctrl.analysis.quadrature import Quadrature
from busctrl.errors import ParameterError
from busctrl.metrics import psd_unit
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import road_inputs, track_phasors, track_power, vehicle_of
from busctrl.road.inputs import track_transfer as _combine_tracks
from busctrl.road.shaping import check_road
from busctrl.signals import signal_unit

__all__ = ["ResponsePSD", "track_transfer", "psd_values", "response_psd"]


def _check_f(f_hz: Sequence[float] | np.ndarray) -> np.ndarray:
    """Return ``f_hz`` as a 1-D float array of finite, non-negative frequencies [Hz]."""
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or f.size == 0:
        raise ParameterError(f"f_hz: expected a non-empty 1-D array of frequencies [Hz], got shape {f.shape}")
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ParameterError("f_hz: frequencies must be finite and >= 0 Hz")
    return f


class ResponsePSD:
    """One-sided power spectral densities of named outputs, with their frequencies and units.

    Returned by :func:`response_psd`. It also behaves like its array of
    values where busctrl's earlier bare array was used: ``np.asarray(psd)``, ``psd[0]``
    (a row), iteration over rows, ``np.trapezoid(psd, psd.f_hz, axis=1)``; ``psd["a_p1"]``
    is the row of that output.

    Parameters
    ----------
    f_hz : array_like, shape (n_f,)
        Frequencies [Hz].
    names : sequence of str
        Output names, one per row.
    values : array_like, shape (n_out, n_f)
        One-sided PSDs [output unit²/Hz]: the variance is ``∫ values df`` over f in Hz.

    Attributes
    ----------
    f_hz, names, values
    units : tuple of str
        Each output's PSD unit, e.g. ``"(m/s²)²/Hz"`` (``"unit²/Hz"`` when unknown).
    """

    def __init__(self, f_hz: Sequence[float] | np.ndarray, names: Sequence[str], values: np.ndarray) -> None:
        self.f_hz = np.asarray(f_hz, dtype=float)
        self.names: tuple[str, ...] = (names,) if isinstance(names, str) else tuple(names)
        self.values = np.asarray(values, dtype=float)
        if self.values.shape != (len(self.names), self.f_hz.size):
            raise ParameterError(f"values: expected shape (n_names, n_f) = {(len(self.names), self.f_hz.size)}, "
                                 f"got {self.values.shape}")
        self.units: tuple[str, ...] = tuple(psd_unit(signal_unit(n)) for n in self.names)

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of :attr:`values`, ``(n_out, n_f)``."""
        return self.values.shape

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        return self.values if dtype is None else self.values.astype(dtype)

    def __len__(self) -> int:
        return len(self.names)

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter(self.values)

    def __getitem__(self, key: str | int | slice | tuple) -> np.ndarray:
        if isinstance(key, str):
            if key not in self.names:
                raise ParameterError(f"output {key!r} not in this PSD; available: {list(self.names)}")
            return self.values[self.names.index(key)]
        return self.values[key]

    def __repr__(self) -> str:
        return (f"ResponsePSD({list(self.names)}, {self.f_hz.size} frequencies "
                f"{self.f_hz.min():g}-{self.f_hz.max():g} Hz)")

    def variance(self) -> dict[str, float]:
        """``∫ PSD df`` of each output by the trapezoidal rule on :attr:`f_hz` [output unit²].

        (:meth:`busctrl.analysis.quadrature.Quadrature.trapezoid`; for a converged figure use
        :func:`busctrl.seat_rms`, which refines its grid.)
        """
        order = np.argsort(self.f_hz)
        v = Quadrature.trapezoid(self.f_hz[order]).integrate(self.values[:, order])
        return {n: float(x) for n, x in zip(self.names, v)}

    def plot(self, ax: Any = None, *, label_prefix: str = "", **line_kw: object) -> Any:
        """Log-log plot of every PSD against frequency: rad/s at the bottom, Hz on top, densities per Hz.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure by default.
        label_prefix : str
            Prepended to each curve's label (the output name).
        **line_kw
            Passed to :meth:`matplotlib.axes.Axes.loglog`.

        Returns
        -------
        matplotlib.axes.Axes
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.psd import draw_psds

        return draw_psds(self.f_hz, self.names, self.values, unit=", ".join(sorted(set(self.units))), ax=ax,
                         label_prefix=label_prefix, **line_kw)


def _split_outputs(sys: ct.StateSpace, outputs: Sequence[str]) -> tuple[list[str], list[str | None]]:
    """Bus outputs needed, and for each requested output the seat whose Wk it takes (or None)."""
    if isinstance(outputs, str):
        outputs = [outputs]
    labels = list(sys.output_labels)
    needed: list[str] = []
    weighted: list[str | None] = []
    for name in outputs:
        if name in labels:
            base, seat = name, None
        elif name.startswith("aw_") and f"a_{name[3:]}" in labels:
            base, seat = f"a_{name[3:]}", name[3:]
        else:
            raise ParameterError(f"output {name!r} not in system {sys.name!r} (nor aw_<seat> for an a_<seat> "
                                 f"output); available: {labels}")
        needed.append(base)
        weighted.append(seat)
    return needed, weighted


def track_transfer(sys: ct.StateSpace, f_hz: Sequence[float] | np.ndarray, outputs: Sequence[str], *,
                   speed: float, vehicle: Vehicle | None = None) -> np.ndarray:
    """Transfer from each track's road profile to ``outputs``, every axle's delay exact.

    Parameters
    ----------
    sys : control.StateSpace
        With inputs ``road_<wheel>`` and ``road_rate_<wheel>`` (:func:`busctrl.build_bus`).
    f_hz : array_like, shape (n_f,)
        Frequencies [Hz].
    outputs : sequence of str
        Output names of ``sys``.
    speed : float
        Forward speed [m/s].
    vehicle : Vehicle, optional
        Where the axles are; by default the vehicle ``sys`` was built from.

    Returns
    -------
    ndarray of complex, shape (n_out, 2, n_f)
        ``[:, 0]`` the left track, ``[:, 1]`` the right [output unit per m of road].
    """
    f = _check_f(f_hz)
    w = 2 * np.pi * f
    v = vehicle_of(sys, vehicle)
    H = ModalResponse(sys, inputs=road_inputs(v), outputs=list(outputs))(w)
    return _combine_tracks(H, track_phasors(w, v, speed))


def response_psd(sys: ct.StateSpace, f_hz: Sequence[float] | np.ndarray, outputs: Sequence[str], road: object, *,
                 vehicle: Vehicle | None = None) -> ResponsePSD:
    """One-sided PSD of ``outputs`` under the random road, both tracks summed, as a named result.

    Parameters as for :func:`psd_values`. Returns a :class:`ResponsePSD`
    (``.f_hz``, ``.names``, ``.values`` of shape (n_out, n_f) [output unit²/Hz], ``.units``,
    ``.plot()``); it also indexes and converts like the array of values.

    Examples
    --------
    >>> import numpy as np
    >>> from busctrl import build_bus
    >>> from busctrl.road.profiles import paper_road
    >>> from busctrl.analysis.psd import response_psd
    >>> S = response_psd(build_bus(), np.array([1.0, 3.4]), ["a_p1", "aw_p1"], paper_road())
    >>> S.names, S.units, S.values.shape
    (('a_p1', 'aw_p1'), ('(m/s²)²/Hz', '(m/s²)²/Hz'), (2, 2))
    """
    f = _check_f(f_hz)
    names = [outputs] if isinstance(outputs, str) else list(outputs)
    return ResponsePSD(f, names, psd_values(sys, f, names, road, vehicle=vehicle))


def psd_values(sys: ct.StateSpace, f_hz: Sequence[float] | np.ndarray, outputs: Sequence[str], road: object, *,
               vehicle: Vehicle | None = None) -> np.ndarray:
    """One-sided PSD of ``outputs`` under the random road, both tracks summed, as a bare array.

    Parameters
    ----------
    sys : control.StateSpace
        The bus (:func:`busctrl.build_bus`) or any system with its road inputs.
    f_hz : array_like, shape (n_f,)
        Frequencies [Hz]; the PSD is zero where the road's is (outside its band).
    outputs : sequence of str
        Output names of ``sys``; ``aw_<seat>`` gives the Wk-weighted ``a_<seat>``.
    road : road object
        ``.psd(f_hz)`` [m²/Hz], ``.band_hz``, ``.speed`` [m/s] (:mod:`busctrl.road.profiles`).
    vehicle : Vehicle, optional
        Where the axles are; by default the vehicle ``sys`` was built from.

    Returns
    -------
    ndarray, shape (n_out, n_f)
        [output unit²/Hz].

    Examples
    --------
    >>> import numpy as np
    >>> from busctrl import build_bus
    >>> from busctrl.road.profiles import paper_road
    >>> from busctrl.analysis.psd import psd_values
    >>> psd_values(build_bus(), np.array([1.0, 3.4]), ["a_p1", "aw_p1"], paper_road()).shape
    (2, 2)
    """
    check_road(road)
    f = _check_f(f_hz)
    needed, weighted = _split_outputs(sys, outputs)
    H = track_transfer(sys, f, needed, speed=float(road.speed), vehicle=vehicle)  # type: ignore[attr-defined]
    S = track_power(H, road, f)
    if any(seat is not None for seat in weighted):
        wk2 = np.abs(wk_weighting(f)) ** 2
        for k, seat in enumerate(weighted):
            if seat is not None:
                S[k] *= wk2
    return S
