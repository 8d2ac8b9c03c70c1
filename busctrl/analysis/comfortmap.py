"""The comfort map: ride comfort at every seat and over the whole floor, on a random road.

:func:`comfort_map` answers a ride engineer's first question about a vehicle: which seats
are worst, and where on the floor. It returns the four seat statistics of every seat
(displacement, absolute and Wk-weighted acceleration, travel) and the Wk-weighted RMS
vertical acceleration ``a_w`` of the floor on a grid of body points, by the spectral
method (the response PSD integrated over the road's band, :func:`busctrl.analysis.quadrature.integrate_psd`).

Method. The body-to-seat engine (:class:`busctrl.analysis.bodyseat.BodyToSeat`) on the
whole interconnected vehicle (:func:`busctrl.build_bus`): one modal frequency response gives
the body's heave, roll and pitch per unit profile of each road track, every axle's delay
exact; every floor point's motion is then exact algebra, ``z + y·φ − x·θ``, and so is every
seat (its chain's transmissibility times its base point's displacement). The grid is refined
until every variance has converged (:func:`busctrl.analysis.quadrature.integrate_psd`); the
tests check the result against the seat outputs of :func:`busctrl.build_bus` through
:func:`control.frequency_response`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from busctrl.analysis.bodyseat import BODY_DOFS, STATISTICS, BodyToSeat, body_points
from busctrl.analysis.frequency import ModalResponse
from busctrl.analysis.quadrature import integrate_psd
from busctrl.analysis.seatstats import SeatStatistics
from busctrl.errors import ParameterError
from busctrl.metrics import WEIGHTED_ACCELERATION_RMS
from busctrl.model.absorber import Absorber
from busctrl.model.bus import BusLike, as_bus
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import road_inputs
from busctrl.road.profiles import paper_road
from busctrl.road.shaping import check_road

__all__ = ["ComfortMap", "comfort_map", "ISO2631_COMFORT_BOUNDS_M_S2"]

#: Bounds of ISO 2631-1 Annex C's (overlapping) comfort ranges [m/s²].
ISO2631_COMFORT_BOUNDS_M_S2: tuple[float, ...] = (0.315, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5)



@dataclass(frozen=True)
class ComfortMap:
    """Result of :func:`comfort_map`.

    Attributes
    ----------
    vehicle : Vehicle
        As analysed (undamped if so).
    absorbers : dict of str to Absorber
    road : road object
    seats : SeatStatistics
        ``{seat: {"weighted_acceleration_rms_m_s2", "acceleration_rms_m_s2",
        "displacement_rms_m", "travel_rms_m"}}`` [m/s², m/s², m, m], method ``"spectral"``
        (its own ``.to_frame()`` and ``.plot()``).
    x_m : ndarray, shape (nx,)
        Floor grid positions forward of the centre of gravity [m].
    y_m : ndarray, shape (ny,)
        Floor grid positions left of the centre line [m].
    floor_weighted_acceleration_rms_m_s2 : ndarray, shape (ny, nx)
        Wk-weighted RMS vertical acceleration of the body point ``(x_m[j], y_m[i])`` [m/s²].
    band_hz : (float, float)
        The integration band (the road's) [Hz].
    n_points : int
        Frequencies in the converged grid.
    """

    vehicle: Vehicle
    absorbers: dict[str, Absorber]
    road: Any
    seats: SeatStatistics
    x_m: np.ndarray
    y_m: np.ndarray
    floor_weighted_acceleration_rms_m_s2: np.ndarray
    band_hz: tuple[float, float]
    n_points: int = field(default=0)

    def worst_seats(self, n: int = 5) -> list[tuple[str, float]]:
        """The ``n`` seats with the highest ``a_w``, worst first: ``[(seat, a_w [m/s²]), ...]``."""
        ranked = sorted(self.seats.items(), key=lambda kv: -kv[1][WEIGHTED_ACCELERATION_RMS])
        return [(s, v[WEIGHTED_ACCELERATION_RMS]) for s, v in ranked[: max(0, int(n))]]

    def as_json(self) -> dict[str, Any]:
        """What ``busctrl map --json`` prints."""
        return {
            "seats": self.seats.as_dict(),
            "floor": {"x_m": self.x_m.tolist(), "y_m": self.y_m.tolist(),
                      WEIGHTED_ACCELERATION_RMS: self.floor_weighted_acceleration_rms_m_s2.tolist()},
        }

    def plot(self, ax: Any = None, *, labels: bool = True) -> Any:
        """Top view of the vehicle: the floor's ``a_w`` as a heat map, seats as markers, axles drawn.

        Each seat's marker is coloured by its own (seat-mass) ``a_w`` on the same scale as the
        floor; the colour bar marks the bounds of ISO 2631-1's comfort ranges
        (:func:`busctrl.plots.comfortmap.plot_comfort_map`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure sized to the vehicle by default.
        labels : bool
            Write each seat's name by its marker.

        Returns
        -------
        matplotlib.axes.Axes
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.comfortmap import plot_comfort_map

        return plot_comfort_map(self, ax, labels=labels)


def floor_grid(vehicle: Vehicle, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    """``nx`` × ``ny`` body points over the box that holds the seats and the axles' tyres [m]."""
    for name, n in (("nx", nx), ("ny", ny)):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 2 <= n <= 2000:
            raise ParameterError(f"{name} = {n!r}: expected a whole number of grid points from 2 to 2000")
    xs = [a.x for a in vehicle.axles] + [s.x for s in vehicle.seats]
    ys = [a.tyre_half_track for a in vehicle.axles] + [abs(s.y) for s in vehicle.seats]
    half = max(ys)
    return np.linspace(min(xs), max(xs), int(nx)), np.linspace(-half, half, int(ny))


def comfort_map(
    bus: BusLike = None,
    road: Any = None,
    *,
    nx: int = 20,
    ny: int = 5,
    rtol: float = 1e-3,
) -> ComfortMap:
    """Ride comfort at every seat and on a grid over the floor, on a random road.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus with its absorbers, damped or not (:class:`~busctrl.Bus`); a vehicle is built
        into one; the paper's bus by default.
    road : road object, optional
        :func:`busctrl.road.profiles.paper_road` (80 km/h) by default; a measured road
        (:class:`~busctrl.road.driven.MeasuredRoad`, e.g. ``make_road("profile.csv", speed)``)
        through its track spectral matrix, the cross-spectrum between its tracks included.
    nx, ny : int
        Floor grid points along x and y (over the box holding the seats and axles).
    rtol : float
        Convergence of every variance (:func:`busctrl.analysis.quadrature.integrate_psd`).

    Returns
    -------
    ComfortMap

    Examples
    --------
    >>> from busctrl import Bus, comfort_map, paper_road
    >>> m = comfort_map(Bus(), paper_road())
    >>> m.worst_seats(1)[0][0]
    'p2'
    >>> m.floor_weighted_acceleration_rms_m_s2.shape
    (5, 20)
    """
    road = paper_road() if road is None else road
    band = check_road(road)
    bus = as_bus(bus).system
    v = bus.vehicle
    fitted = bus.absorbers
    x_m, y_m = floor_grid(v, nx, ny)
    fx, fy = np.meshgrid(x_m, y_m)  # (ny, nx)
    points = body_points(fx.ravel(), fy.ravel())  # (n_floor, 3): z + yφ − xθ
    seats = list(v.seat_names)
    response = ModalResponse(bus, inputs=road_inputs(v), outputs=list(BODY_DOFS))  # diagonalised once

    def psd(f: np.ndarray) -> np.ndarray:
        engine = BodyToSeat(response, v, fitted, seats, f)  # on the road: a measured one's cross-spectrum included
        return np.concatenate([engine.point_psd(road.speed, points, road=road),
                               engine.seat_psd(road.speed, road=road).reshape(-1, f.size)])

    variance, n_points, _ = integrate_psd(psd, bus, band, rtol=rtol)
    rms = np.sqrt(np.maximum(variance, 0.0))
    n_floor, n_s = fx.size, len(seats)
    floor_aw = rms[:n_floor].reshape(fx.shape)
    stats = rms[n_floor:].reshape(4, n_s) if n_s else np.zeros((4, 0))
    table = {s: {key: float(stats[k, i]) for k, key in enumerate(STATISTICS)} for i, s in enumerate(seats)}
    return ComfortMap(vehicle=v, absorbers=dict(fitted), road=road,
                      seats=SeatStatistics(table, method="spectral", band_hz=band, road=road), x_m=x_m, y_m=y_m,
                      floor_weighted_acceleration_rms_m_s2=floor_aw, band_hz=band, n_points=n_points)
