"""From the body's motion to every seat and floor point: busctrl's one body-to-seat statistics engine.

The comfort map (:func:`busctrl.comfort_map`) and the sweep (:func:`busctrl.comfort_sweep`)
both evaluate many seats and body points of one vehicle on a random road, and both do it
with :class:`BodyToSeat`. One modal frequency response
(:class:`busctrl.analysis.frequency.ModalResponse`) gives the body's heave, roll and pitch
(:data:`BODY_DOFS`) per metre of road under each wheel, with the road rate ``jω·road``
included. A speed only sets the axles' delays (:func:`busctrl.road.inputs.track_phasors`),
so per unit profile of a track the body's motion is the delayed sum over that track's
wheels. Everything else is exact algebra on it:

- a body point ``(x, y)`` moves ``b = z_b + y·φ − x·θ``;
- a seat (and its absorber) sees only its base point, so its displacement is
  ``z = T_s·b`` with the chain's transmissibility ``T_s``
  (:func:`busctrl.model.seat_chain.seat_chain`; the seats' reactions on the body are already
  in the body's response), its acceleration ``−ω² z``, the Wk-weighted acceleration
  ``Wk·(−ω² z)`` and its travel ``z − b``.

The one-sided PSD per unit road PSD sums the two independent tracks; times the road's PSD
and integrated over the band (:mod:`busctrl.analysis.quadrature`) it gives the variances.
Given a road, :meth:`BodyToSeat.seat_psd` and :meth:`BodyToSeat.point_psd` give the PSDs on it
through :func:`busctrl.road.inputs.track_power`: for a measured road
(:class:`~busctrl.road.driven.MeasuredRoad`) with the cross-spectrum between its tracks.
The cost is one small response (3 outputs) plus a few operations per seat and point, so it
grows about linearly with the seats.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import control as ct
import numpy as np

from busctrl.analysis.comfort import wk_weighting
from busctrl.analysis.frequency import ModalResponse
from busctrl.errors import ParameterError
from busctrl.metrics import ACCELERATION_RMS, DISPLACEMENT_RMS, TRAVEL_RMS, WEIGHTED_ACCELERATION_RMS
from busctrl.model.absorber import Absorber
from busctrl.model.seat_chain import SeatElements, seat_chain
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import TRACKS, road_inputs, track_phasors, track_power

__all__ = ["BODY_DOFS", "STATISTICS", "BodyToSeat", "body_points"]

#: The body's outputs the engine starts from: heave [m], roll [rad], pitch [rad].
BODY_DOFS: tuple[str, ...] = ("z_body", "roll_body", "pitch_body")
#: The four seat statistics, in the order of :meth:`BodyToSeat.seat_psd` (the keys of :func:`busctrl.seat_rms`).
STATISTICS: tuple[str, ...] = (
    WEIGHTED_ACCELERATION_RMS,
    ACCELERATION_RMS,
    DISPLACEMENT_RMS,
    TRAVEL_RMS,
)


def body_points(x_m: Sequence[float] | np.ndarray, y_m: Sequence[float] | np.ndarray) -> np.ndarray:
    """Rows ``[1, y, −x]`` that map the body's (heave, roll, pitch) to the heave of points ``(x, y)``.

    Parameters
    ----------
    x_m, y_m : array_like, shape (n,)
        Positions forward of the centre of gravity and left of the centre line [m].

    Returns
    -------
    ndarray, shape (n, 3)
        ``rows @ (z_b, φ, θ) = z_b + y·φ − x·θ`` [m per m, rad].
    """
    x = np.asarray(x_m, dtype=float).reshape(-1)
    y = np.asarray(y_m, dtype=float).reshape(-1)
    return np.stack([np.ones(x.size), y, -x], axis=1).reshape(-1, 3)


class BodyToSeat:
    """The seats' and body points' PSDs per unit road PSD on one frequency grid, from the body's motion.

    Parameters
    ----------
    sys : control.StateSpace or ModalResponse
        A continuous-time model of ``vehicle`` with its road inputs and the outputs
        :data:`BODY_DOFS` (:func:`busctrl.build_bus`, or
        ``busctrl.model.matrices.assemble(...).state_space()``), or a :class:`ModalResponse`
        of one over exactly those inputs and outputs (built once, evaluated on many grids).
    vehicle : Vehicle
        Where the wheels and seats are, and the seats' mass, cushion stiffness [N/m] and
        damping [N·s/m].
    absorbers : mapping of seat name to Absorber
        The absorbers hung under the seat masses (seats not named have none).
    seats : sequence of str
        The seats whose statistics :meth:`seat_psd` gives, in its order.
    f_hz : array_like, shape (n_f,)
        The frequency grid [Hz].

    Attributes
    ----------
    f_hz : ndarray, shape (n_f,)
        The grid [Hz].
    seats : tuple of str
    """

    def __init__(self, sys: ct.StateSpace | ModalResponse, vehicle: Vehicle, absorbers: Mapping[str, Absorber],
                 seats: Sequence[str], f_hz: Sequence[float] | np.ndarray) -> None:
        if isinstance(sys, ModalResponse):
            if sys.input_labels != road_inputs(vehicle) or tuple(sys.output_labels) != BODY_DOFS:
                raise ParameterError(f"sys: this ModalResponse must map road_inputs({vehicle.name!r}) to {BODY_DOFS}")
            response = sys
        else:
            response = ModalResponse(sys, inputs=road_inputs(vehicle), outputs=list(BODY_DOFS))
        self.vehicle = vehicle
        self.f_hz = np.asarray(f_hz, dtype=float)
        self.w = 2 * np.pi * self.f_hz
        self.seats = tuple(seats)
        n_w = len(vehicle.wheels)
        H = response(self.w)
        self.body = H[:, :n_w] + (1j * self.w) * H[:, n_w:]  # (3, n_wheels, n_f) per metre of road at each wheel
        self.bases = body_points([vehicle.seat(s).x for s in self.seats], [vehicle.seat(s).y for s in self.seats])
        fitted = dict(absorbers)
        chains = [SeatElements(vehicle.seat(s).mass, vehicle.seat(s).stiffness, vehicle.seat(s).damping,
                               fitted.get(s)) for s in self.seats]
        self.t_s = seat_chain(self.w, chains)[0] if chains else np.zeros((0, self.w.size), dtype=complex)
        self.sides = [[i for i, wh in enumerate(vehicle.wheels) if wh.side == side] for side in TRACKS]
        w2 = self.w**2
        self.acc2 = w2 * w2  # |−ω²|²: displacement PSD -> acceleration PSD
        self.aw2 = self.acc2 * np.abs(np.asarray(wk_weighting(self.f_hz))) ** 2  # ... -> Wk-weighted acceleration
        self._seat_psd: dict[float, np.ndarray] = {}

    def track_body(self, speed: float) -> list[np.ndarray]:
        """The body's heave, roll and pitch per unit profile of each track, in the order of ``TRACKS``.

        Parameters
        ----------
        speed : float
            Forward speed [m/s].

        Returns
        -------
        list of 2 ndarrays of complex, shape (3, n_f)
            [m, rad, rad per m of the track's profile].
        """
        n_w = len(self.vehicle.wheels)
        phasors = track_phasors(self.w, self.vehicle, speed)[:, :n_w]  # e^{-jωτ} on each track's wheels
        out = []
        for t, wheels in enumerate(self.sides):
            body = self.body[:, wheels[0]] * phasors[t, wheels[0]]
            for i in wheels[1:]:
                body = body + self.body[:, i] * phasors[t, i]
            out.append(body)
        return out

    def seat_psd(self, speed: float, road: Any = None) -> np.ndarray:
        """The seats' PSDs, shape (4, n_seats, n_f), in the order of :data:`STATISTICS`.

        Per unit road PSD of each of two independent tracks, ``[m/s², m/s², m, m]² per m²``
        of road PSD, by default (the last speed's result is kept, for the several roads of one
        speed); with ``road``, the PSDs on that road ``[m/s², m/s², m, m]²/Hz``, its track
        spectral matrix and cross-spectrum included if it has one
        (:func:`busctrl.road.inputs.track_power`).

        Parameters
        ----------
        speed : float
            Forward speed [m/s].
        road : road object, optional
            ``.psd(f_hz)`` or ``.track_psd_matrix(f_hz)`` on this grid, at ``speed``.
        """
        if road is not None:
            bases = [self.bases @ body for body in self.track_body(speed)]  # per unit profile of each track
            z = [self.t_s * base for base in bases]
            sz = self._on_road(z, road)
            st = self._on_road([zt - base for zt, base in zip(z, bases)], road)
            return np.stack([sz * self.aw2, sz * self.acc2, sz, st])
        if speed not in self._seat_psd:
            sz = np.zeros(self.t_s.shape)
            st = np.zeros(self.t_s.shape)
            for body in self.track_body(speed):
                base = self.bases @ body  # (n_seats, n_f) per unit profile of the track
                z = self.t_s * base
                travel = z - base
                sz += z.real**2 + z.imag**2  # the two tracks are independent
                st += travel.real**2 + travel.imag**2
            self._seat_psd = {speed: np.stack([sz * self.aw2, sz * self.acc2, sz, st])}
        return self._seat_psd[speed]

    def point_psd(self, speed: float, points: np.ndarray, road: Any = None) -> np.ndarray:
        """Wk-weighted vertical acceleration PSD of body points, shape (n_points, n_f).

        Per unit road PSD of each of two independent tracks by default; with ``road``, on that
        road (as :meth:`seat_psd`).

        Parameters
        ----------
        speed : float
            Forward speed [m/s].
        points : ndarray, shape (n_points, 3)
            :func:`body_points` of the points.
        road : road object, optional
            ``.psd(f_hz)`` or ``.track_psd_matrix(f_hz)`` on this grid, at ``speed``.

        Returns
        -------
        ndarray, shape (n_points, n_f)
            [(m/s²)² per m² of road PSD], or [(m/s²)²/Hz] on ``road``.
        """
        if road is not None:
            return self._on_road([points @ body for body in self.track_body(speed)], road) * self.aw2
        s = np.zeros((points.shape[0], self.f_hz.size))
        for body in self.track_body(speed):
            b = points @ body
            s += b.real**2 + b.imag**2  # the two tracks are independent
        return s * self.aw2

    def _on_road(self, per_track: list[np.ndarray], road: Any) -> np.ndarray:
        """PSD on ``road`` of outputs given per track (a list of 2 arrays (n_out, n_f)), shape (n_out, n_f)."""
        return track_power(np.stack(per_track, axis=1), road, self.f_hz)
