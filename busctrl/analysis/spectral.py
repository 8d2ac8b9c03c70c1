"""RMS by the spectral method: the response PSD on the random road integrated over the road band.

:func:`spectral_statistics` integrates the one-sided response PSD
(:func:`busctrl.analysis.psd.psd_values`: both tracks, every axle's delay exact; ``aw_<seat>``
Wk-weighted) over the road's band with busctrl's one spectral integrator,
:func:`busctrl.analysis.quadrature.integrate_psd`: the trapezoidal rule on a grid that
resolves the system's lightly damped poles, refined (density doubled) until no variance
changes by more than ``rtol`` (default 0.1 %), so the reported RMS is converged to better
than about 0.05 %. :func:`spectral_rms` is its RMS alone. The seat statistics by this and
the two other methods are :func:`busctrl.seat_rms`'s (:mod:`busctrl.analysis.seatrms`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control as ct

from busctrl.analysis.psd import psd_values
from busctrl.analysis.quadrature import integrate_psd
from busctrl.errors import ParameterError
from busctrl.model.bus import BusLike, bus_system
from busctrl.model.vehicle import Vehicle
from busctrl.road.shaping import check_road

__all__ = ["SpectralStatistics", "spectral_statistics", "spectral_rms"]


@dataclass(frozen=True)
class SpectralStatistics:
    """Result of :func:`spectral_statistics`.

    Attributes
    ----------
    rms : dict of str to float
        RMS of each output [its unit].
    n_points : int
        Size of the final frequency grid.
    relative_change : float
        Largest relative change of a variance in the last refinement (< ``rtol``).
    """

    rms: dict[str, float]
    n_points: int
    relative_change: float


def spectral_statistics(sys: BusLike | ct.StateSpace, outputs: Sequence[str], road: object, *,
                        vehicle: Vehicle | None = None, rtol: float = 1e-3,
                        max_refinements: int = 6) -> SpectralStatistics:
    """RMS of ``outputs`` by integrating the response PSD over the road band, to convergence.

    The PSD is :func:`busctrl.analysis.psd.psd_values`; see
    :func:`busctrl.analysis.quadrature.integrate_psd` for the grid and its refinement.

    Parameters
    ----------
    sys : Bus, Vehicle, BusParameters, file or example name, control.StateSpace, optional
        The bus (:class:`~busctrl.Bus`; a vehicle is built into one, ``None`` is the paper's
        bus) or any system with its road inputs (a closed loop).
    outputs : sequence of str
        Output names of ``sys``; ``aw_<seat>`` gives the Wk-weighted ``a_<seat>``.
    road : road object
        ``.psd(f_hz)`` [m²/Hz], ``.band_hz`` [Hz], ``.speed`` [m/s] (:mod:`busctrl.road.profiles`).
    vehicle : Vehicle, optional
        Where the axles are; by default the vehicle ``sys`` was built from.
    rtol : float
        Convergence tolerance on every variance [-].
    max_refinements : int
        Grid doublings allowed.

    Returns
    -------
    SpectralStatistics

    Raises
    ------
    ParameterError
        If the integral has not converged after ``max_refinements`` doublings.
    """
    if isinstance(outputs, str):
        outputs = [outputs]
    outputs = list(outputs)
    if not outputs:
        raise ParameterError("outputs = []: name at least one output of the system, e.g. 'a_p1'")
    band = check_road(road)
    sys = bus_system(sys)
    variance, n_points, change = integrate_psd(lambda f: psd_values(sys, f, outputs, road, vehicle=vehicle),
                                               sys, band, rtol=rtol, max_refinements=max_refinements)
    rms = {name: float(math.sqrt(max(v, 0.0))) for name, v in zip(outputs, variance, strict=True)}
    return SpectralStatistics(rms=rms, n_points=n_points, relative_change=change)


def spectral_rms(sys: BusLike | ct.StateSpace, outputs: Sequence[str], road: object, *,
                 vehicle: Vehicle | None = None, rtol: float = 1e-3) -> dict[str, float]:
    """RMS of any named ``outputs`` [their units] from the response PSD over the road band.

    The seats' statistics are :func:`busctrl.seat_rms`'s (this method, or two others); this
    is the RMS of any output of the bus, or of a closed loop. Shorthand for
    ``spectral_statistics(...).rms``; see :func:`spectral_statistics`.

    Examples
    --------
    >>> from busctrl import Bus, PAPER_ABSORBERS, paper_road, spectral_rms
    >>> rms = spectral_rms(Bus(absorbers=PAPER_ABSORBERS), ["stroke_p1", "aw_p1"], paper_road())
    >>> sorted(rms)
    ['aw_p1', 'stroke_p1']
    """
    return spectral_statistics(sys, outputs, road, vehicle=vehicle, rtol=rtol).rms
