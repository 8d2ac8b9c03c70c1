"""Seat RMS on the random road by one of three methods: busctrl's one entry point, :func:`seat_rms`.

The four seat statistics of the contracts (displacement, absolute acceleration, Wk-weighted
acceleration, seat travel; :data:`SEAT_STATISTICS`) of every seat, by

- ``"spectral"``: the response PSD integrated over the road band, every axle's delay exact
  (:mod:`busctrl.analysis.spectral`, converged to 0.1 %);
- ``"covariance"``: the Lyapunov covariance of the bus behind a fitted road shaping filter
  and Padé delays, restricted to the road band (:mod:`busctrl.analysis.covariance`);
- ``"simulation"``: a synthesized road and a time simulation, which adds VDV
  (:mod:`busctrl.analysis.montecarlo`).

:func:`busctrl.analysis.methodcomparison.compare_methods` tabulates their agreement.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from busctrl.analysis.covariance import covariance_seat_rms
from busctrl.analysis.montecarlo import DEFAULT_DURATION_S, simulation_seat_statistics
from busctrl.analysis.seatstats import SeatStatistics
from busctrl.analysis.spectral import spectral_rms
from busctrl.errors import ParameterError
from busctrl.metrics import (
    ACCELERATION_RMS,
    DISPLACEMENT_RMS,
    TRAVEL_RMS,
    WEIGHTED_ACCELERATION_RMS,
    output_prefix,
)
from busctrl.model.bus import BusLike, as_bus
from busctrl.road.profiles import paper_road
from busctrl.road.shaping import check_road

__all__ = ["METHODS", "SEAT_STATISTICS", "check_method", "seat_rms"]

#: The methods of :func:`seat_rms`.
METHODS: tuple[str, ...] = ("spectral", "covariance", "simulation")
#: Keys of each seat's statistics and the bus output each comes from (``aw`` = Wk-weighted).
SEAT_STATISTICS: dict[str, str] = {
    key: output_prefix(key) for key in (DISPLACEMENT_RMS, ACCELERATION_RMS, WEIGHTED_ACCELERATION_RMS, TRAVEL_RMS)
}


def _seat_outputs(seats: Sequence[str]) -> list[str]:
    return [f"{q}_{s}" for s in seats for q in SEAT_STATISTICS.values()]


def _seat_table(values: Mapping[str, float], seats: Sequence[str]) -> dict[str, dict[str, float]]:
    return {s: {key: values[f"{q}_{s}"] for key, q in SEAT_STATISTICS.items()} for s in seats}


def check_method(method: str) -> str:
    """Return ``method`` if it is one of :data:`METHODS`.

    Parameters
    ----------
    method : str
        ``"spectral"``, ``"covariance"`` or ``"simulation"``.

    Returns
    -------
    str

    Raises
    ------
    ParameterError
        For any other name.
    """
    if method not in METHODS:
        raise ParameterError(f"method = {method!r}: expected one of {list(METHODS)}")
    return method


def seat_rms(
    bus: BusLike = None,
    road: object | None = None,
    *,
    method: str = "spectral",
    duration_s: float = DEFAULT_DURATION_S,
    sample_rate_hz: float = 200.0,
    seed: int | np.random.Generator = 0,
    pade_order: int | None = None,
) -> SeatStatistics:
    """RMS seat response of the bus on a random road, by one of three methods: busctrl's one entry point.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus with its absorbers, damped or not (:class:`~busctrl.Bus`, e.g.
        ``Bus(paper_bus(), PAPER_ABSORBERS)``, ``bus.undamped()`` for the paper's "undamped
        model"); a vehicle is built into one (no absorbers); the paper's bus by default.
    road : road object, optional
        :func:`busctrl.road.profiles.paper_road` (80 km/h) by default.
    method : {"spectral", "covariance", "simulation"}
        ``"spectral"``: integral of the response PSD over the road band, exact delay
        (:func:`busctrl.analysis.spectral.spectral_statistics`, converged to 0.1 %).
        ``"covariance"``: Lyapunov covariance of
        :func:`busctrl.analysis.covariance.road_driven_system` restricted to the road band
        (fitted shaping filter, Padé delay). ``"simulation"``: a synthesized road and a time
        simulation (:func:`busctrl.analysis.montecarlo.simulation_seat_statistics`), which
        adds VDV.
    duration_s, sample_rate_hz, seed :
        Simulation only: analysed record length [s] (default 400 s, one period of the
        synthesized road, see :func:`busctrl.analysis.montecarlo.harmonics_for`), sampling
        rate [Hz], random-phase seed.
    pade_order : int, optional
        Covariance only: Padé order of the wheelbase delay (default
        :func:`busctrl.road.shaping.pade_order_for`).

    Returns
    -------
    SeatStatistics
        An immutable mapping ``{seat: {"displacement_rms_m", "acceleration_rms_m_s2",
        "weighted_acceleration_rms_m_s2", "travel_rms_m"}}`` for every seat of the vehicle
        [m, m/s², m/s², m]; the simulation method adds ``"vdv_m_s1_75"`` [m/s^1.75]. Its
        ``method``, ``band_hz`` (the road's band, which every method integrates), ``road``
        and ``speed_m_s`` state how it was obtained; ``.as_json()``, ``.to_frame()`` and
        ``.plot()`` (:class:`busctrl.analysis.seatstats.SeatStatistics`).

    Examples
    --------
    >>> from busctrl import Bus, PAPER_ABSORBERS, paper_road, seat_rms
    >>> r = seat_rms(Bus(absorbers=PAPER_ABSORBERS), paper_road())
    >>> sorted(r["driver"])
    ['acceleration_rms_m_s2', 'displacement_rms_m', 'travel_rms_m', 'weighted_acceleration_rms_m_s2']
    """
    check_method(method)
    if isinstance(road, Mapping):
        raise ParameterError("road = a mapping: seat_rms(bus, road) takes the absorbers in the bus, "
                             "e.g. seat_rms(Bus(vehicle, absorbers), road)")
    road = paper_road() if road is None else road
    band = check_road(road)
    bus = as_bus(bus).system
    seats = list(bus.vehicle.seat_names)
    if method == "spectral":
        rms = spectral_rms(bus, _seat_outputs(seats), road)
        return SeatStatistics(_seat_table(rms, seats), method=method, band_hz=band, road=road)
    if method == "covariance":
        return covariance_seat_rms(bus, road, pade_order=pade_order)
    return simulation_seat_statistics(bus, road, duration_s=duration_s, sample_rate_hz=sample_rate_hz, seed=seed)
