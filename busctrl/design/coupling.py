"""Fast design evaluation: the bus's seat-port response computed once, seats coupled by impedance.

Design loops change only what hangs on some seat-base points of the body (the *ported*
seats, by default all seats of the vehicle): each seat's cushion (stiffness ``k_s``,
damping ``c_s``), its occupant mass ``m_s`` and an optional absorber (``m_a``, ``k_a``,
``c_a``). :class:`SeatPortModel` therefore splits the bus into

* the **base structure**: body and axles with the suspensions, tyres and the seats that
  are not ported, but without the ported seats' masses and cushions, solved once on a
  frequency grid for

  - ``x0_t(ω)`` (n_p,): the ported seat-base (body point) displacements per unit
    displacement of road track ``t`` (every axle's wheel on the track with its exact delay,
    :func:`busctrl.road.inputs.track_phasors`; the tyre dampers see the road velocity
    ``jω r``), and
  - ``G(ω)`` (n_p, n_p): the receptance between the seat-base points (displacement of
    point ``i`` per newton pushed up at point ``j``);

* one **seat chain** per ported seat that acts on its base point through a
  driving-point dynamic stiffness ``Z_i(ω)``.

Each chain's transmissibility ``T_s`` and driving-point dynamic stiffness
``Z_s = κ_s (1 − T_s)`` come from :func:`busctrl.model.seat_chain.seat_chain`. With
``Z = diag(Z_s)`` the base-point displacements satisfy ``x_b = x0 − G Z x_b``, i.e.

.. math::

    x_b = (I + G Z)^{-1} x_0 ,

an ``n_p × n_p`` solve per frequency and track instead of the whole state-space model.
Everything else is exact algebra: the tests evaluate the same quantity by building the
bus with :func:`busctrl.build_bus` (``control.interconnect``) and the two agree to
round-off (the tests ask for 1e-9).

Random-road statistics (:class:`SpectralEvaluator`) integrate the one-sided response
PSD ``Σ_t |H_t(f)|² Φ(f)`` over the road's band by busctrl's spectral integrator
(:class:`busctrl.analysis.quadrature.Quadrature`), on one logarithmic grid with Simpson's rule in
``ln f`` (:meth:`~busctrl.analysis.quadrature.Quadrature.log_simpson`). The grid does not depend on
the design, so the optimisers see a smooth objective.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from busctrl.analysis.comfort import wk_weighting
from busctrl.analysis.quadrature import Quadrature
from busctrl.analysis.seatstats import SeatStatistics
from busctrl.errors import ParameterError, ValidityWarning
from busctrl.limits import check_memory, port_grid_bytes
from busctrl.metrics import ACCELERATION_RMS, DISPLACEMENT_RMS, STROKE_RMS, TRAVEL_RMS, WEIGHTED_ACCELERATION_RMS
from busctrl.metrics import unit as metric_unit
from busctrl.model.absorber import Absorber
from busctrl.model.bus import Bus, BusLike, as_bus
from busctrl.model.seat_chain import SeatElements, seat_chain, seat_elements
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import track_phasors
from busctrl.road.profiles import PAPER_SPEED, paper_road

__all__ = [
    "QUANTITIES",
    "QUANTITY_UNITS",
    "SeatPortModel",
    "PortResponse",
    "SpectralEvaluator",
]

#: Objective quantities and the keys of their RMS values (the keys of ``seatrms.seat_rms``).
QUANTITIES: dict[str, str] = {
    "weighted_acceleration": WEIGHTED_ACCELERATION_RMS,
    "acceleration": ACCELERATION_RMS,
    "displacement": DISPLACEMENT_RMS,
}
#: Units of each objective quantity's RMS.
QUANTITY_UNITS: dict[str, str] = {q: metric_unit(k) for q, k in QUANTITIES.items()}


@dataclass(frozen=True)
class PortResponse:
    """Complex responses of a coupled design per unit track displacement.

    Attributes
    ----------
    seat, base : ndarray of complex, shape (2, n_ports, n_freq)
        Seat-mass and seat-base displacement ``[track, seat, ω]`` [m/m].
    absorber : ndarray of complex, shape (2, n_ports, n_freq)
        Absorber-mass displacement [m/m]; equal to ``seat`` where a seat has no absorber
        (so the stroke ``absorber − seat`` is zero there).
    """

    seat: np.ndarray
    base: np.ndarray
    absorber: np.ndarray


def _bare(bus: BusLike) -> Bus:
    """:func:`~busctrl.model.bus.as_bus`, refused with absorbers: the models here couple the absorbers given later."""
    b = as_bus(bus)
    if b.absorbers:
        raise ParameterError(f"bus = {b!r}: the coupled model scores the absorbers given to each evaluation; "
                             "build it on the bus without them (bus.with_absorbers(None))")
    return b


class SeatPortModel:
    """The base structure's seat-port response on a frequency grid, for fast coupling.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus without absorbers, damped or not (``bus.undamped()``: the paper's undamped
        model); a vehicle is built into one; the paper's bus by default. The body, axles,
        suspensions, tyres, the seats that are not ported and the ported seats' positions
        enter; the ported seats' masses, cushions and absorbers are coupled later.
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s], > 0.
    speed : float
        Forward speed [m/s] (sets the axles' delays).
    ports : sequence of str, optional
        The seats whose chains are coupled later (all seats by default).

    Attributes
    ----------
    omega : ndarray, shape (n_freq,)
    ports : tuple of str
    track_response : ndarray of complex, shape (2, n_ports, n_freq)
        ``x0``: seat-base displacement per unit track displacement, ported seats removed.
    receptance : ndarray of complex, shape (n_freq, n_ports, n_ports)
        ``G``: seat-base displacement [m] per newton up at each seat-base point.
    """

    def __init__(self, bus: BusLike = None, omega: Any = None, *, speed: float | None = None,
                 ports: Any = None) -> None:
        b = _bare(bus)
        self.vehicle = b.vehicle
        self.ports = self.vehicle.check_seats(ports, what="ports")
        self.speed = PAPER_SPEED if speed is None else float(speed)
        self.suspension_damping = b.suspension_damping
        self._base = self._base_structure()
        self._setup(np.atleast_1d(np.asarray(omega, dtype=float)))

    def at(self, omega: Any) -> SeatPortModel:
        """The same base structure on other frequencies ``omega`` [rad/s] (no reassembly)."""
        new = object.__new__(SeatPortModel)
        new.vehicle, new.ports, new.speed, new.suspension_damping, new._base = (
            self.vehicle, self.ports, self.speed, self.suspension_damping, self._base)
        new._setup(np.atleast_1d(np.asarray(omega, dtype=float)))
        return new

    def _setup(self, w: np.ndarray) -> None:
        if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise ParameterError("omega: expected a non-empty 1-D array of positive finite frequencies [rad/s]")
        self.omega = w
        self.track_response, self.receptance = self._solve(w)
        self._g = self.receptance.transpose(1, 2, 0).copy()  # (n_p, n_p, n)
        self._x0 = self.track_response
        self._w2 = w**2

    def _base_structure(self) -> dict[str, np.ndarray]:
        full = (Bus(self.vehicle) if self.suspension_damping else Bus(self.vehicle).undamped()).matrices()
        seat_idx = [full.index(f"z_{s}") for s in self.ports]
        rest = [i for i in range(len(full.dofs)) if i not in seat_idx]
        cols = [full.seats.index(s) for s in self.ports]
        ports = -full.force_input[np.ix_(rest, cols)]  # body-point vectors b_j (force_input = e_seat − b)
        k = np.array([self.vehicle.seat(s).stiffness for s in self.ports])
        c = np.array([self.vehicle.seat(s).damping for s in self.ports])
        # remove the cushions: each added k·(e−b)(e−b)ᵀ, whose base block is k·b·bᵀ
        return {
            "mass": full.mass[np.ix_(rest, rest)],
            "stiffness": full.stiffness[np.ix_(rest, rest)] - (ports * k) @ ports.T,
            "damping": full.damping[np.ix_(rest, rest)] - (ports * c) @ ports.T,
            "road_stiffness": full.road_stiffness[rest], "road_damping": full.road_damping[rest],
            "ports": ports,
        }

    def _solve(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        b = self._base
        s = 1j * w[:, None, None]
        dyn = b["stiffness"] + s * b["damping"] + s**2 * b["mass"]  # (n, d, d)
        n_w = b["road_stiffness"].shape[1]
        r = track_phasors(w, self.vehicle, self.speed)[:, :n_w]  # (2, n_wheels, n): displacements
        f_road = (np.einsum("dw,twn->ndt", b["road_stiffness"], r)
                  + 1j * w[:, None, None] * np.einsum("dw,twn->ndt", b["road_damping"], r))  # (n, d, 2)
        n_p = len(self.ports)
        rhs = np.concatenate([np.broadcast_to(b["ports"], (w.size, *b["ports"].shape)), f_road], axis=2)
        x = np.linalg.solve(dyn, rhs)  # (n, d, n_p + 2)
        at_ports = np.einsum("dj,ndk->njk", b["ports"], x)  # (n, n_p, n_p + 2)
        receptance = np.ascontiguousarray(at_ports[:, :, :n_p])
        track = np.moveaxis(at_ports[:, :, n_p:], (0, 1, 2), (2, 1, 0))  # (2, n_p, n)
        return np.ascontiguousarray(track), receptance

    def respond(self, seats: Mapping[str, SeatElements]) -> PortResponse:
        """Couple the seat chains ``seats`` (one per seat name) and return the responses."""
        names = self.ports
        missing = [s for s in names if s not in seats]
        if missing:
            raise ParameterError(f"seats: no SeatElements for {missing}; need all of {list(names)}")
        t_s, t_a, z_s = seat_chain(self.omega, [seats[s] for s in names])
        base = _solve_ports(self._g, z_s, self._x0)  # (2, n_p, n)
        seat = t_s * base
        return PortResponse(seat=seat, base=base, absorber=t_a * seat)


def _solve_ports(g: np.ndarray, z: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """Solve ``(I + G·diag(z)) x = x0`` at every frequency.

    ``g`` (n_p, n_p, n), ``z`` (n_p, n), ``x0`` (n_rhs, n_p, n) -> (n_rhs, n_p, n). The
    determinant of ``I + G Z`` is that of the coupled dynamic stiffness divided by the base
    structure's and seat chains' ones, non-zero for a damped design at real frequencies.
    Three ports (the paper's seats, the design loops' usual case) go by the adjugate
    (:func:`_solve3`), which is several times faster than a batched LAPACK solve; any other
    number by :func:`numpy.linalg.solve`.
    """
    n_p = g.shape[0]
    if n_p == 3:
        return _solve3(g, z, x0)
    a = np.moveaxis(g * z[None, :, :], 2, 0) + np.eye(n_p)  # (n, n_p, n_p)
    x = np.linalg.solve(a, np.moveaxis(x0, (0, 1, 2), (2, 1, 0)))  # (n, n_p, n_rhs)
    return np.moveaxis(x, (0, 1, 2), (2, 1, 0))


def _solve3(g: np.ndarray, z: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """:func:`_solve_ports` for three ports, by the adjugate (Cramer's rule); the tests compare it with numpy."""
    a = g * z[None, :, :]
    a00, a01, a02 = a[0, 0] + 1.0, a[0, 1], a[0, 2]
    a10, a11, a12 = a[1, 0], a[1, 1] + 1.0, a[1, 2]
    a20, a21, a22 = a[2, 0], a[2, 1], a[2, 2] + 1.0
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    inv_det = 1.0 / (a00 * c00 + a01 * c01 + a02 * c02)
    b0, b1, b2 = x0[:, 0], x0[:, 1], x0[:, 2]
    x = np.empty_like(x0)
    x[:, 0] = c00 * b0 + (a02 * a21 - a01 * a22) * b1 + (a01 * a12 - a02 * a11) * b2
    x[:, 1] = c01 * b0 + (a00 * a22 - a02 * a20) * b1 + (a02 * a10 - a00 * a12) * b2
    x[:, 2] = c02 * b0 + (a01 * a20 - a00 * a21) * b1 + (a00 * a11 - a01 * a10) * b2
    x *= inv_det
    return x


def _check_n_freq(n_freq: Any, vehicle: Vehicle, band_hz: Any, suspension_damping: bool, ports: Any) -> None:
    """Refuse an ``n_freq`` that is not a whole number >= 3 or too large for memory; warn if too coarse.

    The grid is logarithmic, with ratio step ``h = ln(f_max/f_min)/(n_freq − 1)``. A mode of
    damping ratio ``ζ`` has a half-power bandwidth ``2ζf``, i.e. ``2ζ`` in ``ln f``: with
    ``h <= ζ`` Simpson's rule puts at least two points across it. Fewer points than
    ``ln(f_max/f_min)/ζ_min + 1`` (``ζ_min`` of the vehicle's least damped mode in the band)
    give a :class:`~busctrl.errors.ValidityWarning` naming the number needed.
    """
    if isinstance(n_freq, bool) or not isinstance(n_freq, (int, np.integer)) or n_freq < 3:
        raise ParameterError(f"n_freq = {n_freq!r}: expected a whole number of frequencies >= 3")
    n_ports = len(vehicle.seats) if ports is None else len(tuple(ports))
    check_memory(f"n_freq = {n_freq}", n_freq, port_grid_bytes(1, n_ports), hint="use fewer frequencies")
    lo, hi = (float(b) for b in band_hz)
    bus = Bus(vehicle) if suspension_damping else Bus(vehicle).undamped()
    poles = np.linalg.eigvals(bus.matrices().state_space().A)
    f = np.abs(poles) / (2 * np.pi)
    zeta = -poles.real / np.maximum(np.abs(poles), 1e-300)
    inside = (f >= lo) & (f <= hi) & (poles.imag > 0) & (zeta > 1e-9)  # an undamped mode is refused elsewhere
    if not inside.any():
        return
    k = np.flatnonzero(inside)[np.argmin(zeta[inside])]
    needed = int(np.ceil(np.log(hi / lo) / max(zeta[k], 1e-6))) + 1
    if n_freq < needed:
        warnings.warn(f"n_freq = {n_freq}: too coarse for the least damped mode in the band ({f[k]:.3g} Hz, damping "
                      f"ratio {zeta[k]:.2g}); about {needed} points resolve it (a log step <= the damping ratio)",
                      ValidityWarning, stacklevel=3)


class SpectralEvaluator:
    """Random-road seat RMS values of many designs, fast.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus without absorbers, damped or not (:meth:`~busctrl.Bus.undamped` for the paper's
        undamped model); a vehicle is built into one; the paper's bus by default. The
        designs it scores are given to each call (:meth:`rms`).
    road : object, optional
        A road with ``.psd(f_hz)`` [m²/Hz, one-sided, per track], ``.band_hz`` and
        ``.speed`` [m/s] (:mod:`busctrl.road.profiles`); ``busctrl.road.profiles.paper_road()`` by default.
        A measured road (:class:`~busctrl.road.driven.MeasuredRoad`) is taken through its track
        spectral matrix ``.track_psd_matrix(f_hz)`` [m²/Hz], its tracks' cross-spectrum included,
        by :meth:`rms` and :meth:`mean_square`; :meth:`variance` (squared gains summed over the
        tracks, as the sensitivities use) refuses it.
    ports : sequence of str, optional
        The seats a design changes (all by default); see :class:`SeatPortModel`.
    n_freq : int, optional
        Grid points over the road band (made odd). Default 2001 for the damped bus (a
        design with absorber damping ratios down to 0.013 changes by < 1e-6 up to 8001
        points) and 32001 for the undamped model, whose body modes have damping ratios
        near 5e-4 (2001 points are 1 % off there; 32001 agree with 128001 to 1e-10).

    Attributes
    ----------
    quadrature : busctrl.analysis.quadrature.Quadrature
        Simpson's rule in ``ln f`` over the road band (:meth:`~busctrl.analysis.quadrature.Quadrature.log_simpson`).
    f_hz : ndarray, shape (n_freq,)
        Its logarithmic grid [Hz].
    psd : ndarray, shape (n_freq,), or None
        The road's one-sided PSD per track there [m²/Hz]; ``None`` for a measured road.
    track_psd_matrix : ndarray of complex, shape (2, 2, n_freq), or None
        A measured road's track spectral matrix there [m²/Hz]; ``None`` for a random road.
    acceleration : ndarray, shape (n_freq,)
        Acceleration per unit displacement, ``−ω²`` [1/s²].
    weighted_acceleration : ndarray of complex, shape (n_freq,)
        Its Wk-weighted value ``Wk(j2πf)·(−ω²)`` [1/s²].
    model : SeatPortModel
    """

    def __init__(self, bus: BusLike = None, *, road: Any = None, n_freq: int | None = None,
                 ports: Any = None) -> None:
        b = _bare(bus)
        self.vehicle = b.vehicle
        self.road = paper_road() if road is None else road
        self.suspension_damping = b.suspension_damping
        if n_freq is None:
            n_freq = 2001 if self.suspension_damping else 32001
        _check_n_freq(n_freq, self.vehicle, self.road.band_hz, self.suspension_damping, ports)
        self.quadrature = Quadrature.log_simpson(self.road.band_hz, int(n_freq))
        self.f_hz = self.quadrature.f_hz
        omega = 2 * np.pi * self.f_hz
        # a measured road (MeasuredRoad) has a track spectral matrix, its tracks correlated: no one PSD per track
        self.track_psd_matrix = (np.asarray(self.road.track_psd_matrix(self.f_hz))
                                 if hasattr(self.road, "track_psd_matrix") else None)
        self.psd = None if self.track_psd_matrix is not None else np.asarray(self.road.psd(self.f_hz), dtype=float)
        self.acceleration = -(omega**2)
        self.weighted_acceleration = np.asarray(wk_weighting(self.f_hz)) * self.acceleration
        self.model = SeatPortModel(b, omega, speed=self.road.speed, ports=ports)
        self.evaluations = 0

    def variance(self, gain2: np.ndarray) -> np.ndarray:
        """``∫ gain2(f)·Φ(f) df`` over the road band, for squared gains per unit track on :attr:`f_hz`.

        Parameters
        ----------
        gain2 : ndarray, shape (..., n_freq)
            Squared magnitude of a response per metre of road, both tracks summed [unit²/m²].

        Returns
        -------
        ndarray, shape (...)
            The variance on the random road [unit²].
        """
        if self.psd is None:
            raise ParameterError(f"road {self.road.describe()}: a measured road's two tracks are correlated (it has "
                                 "a cross-spectrum), and this calculation sums the tracks' squared gains as "
                                 "independent; it needs a random road (johannesson, iso-A..iso-H)")
        return self.quadrature.integrate(np.asarray(gain2) * self.psd)

    def mean_square(self, h: np.ndarray) -> np.ndarray:
        """Mean square per seat of complex responses ``h`` (2 tracks, n_ports, n_freq) per unit track.

        On a measured road through its track spectral matrix, the cross-spectrum included
        (:func:`busctrl.road.inputs.track_power`).
        """
        if self.track_psd_matrix is not None:
            matrix = self.track_psd_matrix
            return self.quadrature.integrate(np.einsum("ipf,ijf,jpf->pf", h, matrix, h.conj()).real)
        return self.variance((h.real**2 + h.imag**2).sum(axis=0))

    def response(self, seats: Mapping[str, SeatElements]) -> PortResponse:
        """The coupled complex responses of design ``seats`` on :attr:`f_hz`."""
        self.evaluations += 1
        return self.model.respond(seats)

    def rms(self, absorbers: Mapping[str, Absorber] | None = None, *,
            seats: Mapping[str, SeatElements] | None = None,
            quantities: tuple[str, ...] | None = None) -> SeatStatistics:
        """RMS responses of one design, keyed by seat then by quantity.

        Parameters
        ----------
        absorbers : mapping of seat name to Absorber, optional
            Absorbers on the ported seats of :attr:`vehicle` (ignored when ``seats`` is given).
        seats : mapping of seat name to SeatElements, optional
            The full seat chains (for seat design).
        quantities : tuple of str, optional
            Subset of ``displacement_rms_m``, ``acceleration_rms_m_s2``,
            ``weighted_acceleration_rms_m_s2``, ``travel_rms_m``, ``stroke_rms_m``; all by
            default.

        Returns
        -------
        SeatStatistics
            ``{seat: {quantity_key: value}}`` of the ported seats, SI units (m, m/s²);
            ``method="spectral"`` (this fixed log-Simpson grid), ``band_hz`` the road's.
        """
        if seats is None:
            chains = seat_elements(self.vehicle, absorbers)
            chains = {s: chains[s] for s in self.model.ports}
        else:
            chains = seats
        r = self.response(chains)
        return self.rms_of(r, quantities)

    def rms_of(self, r: PortResponse, quantities: tuple[str, ...] | None = None) -> SeatStatistics:
        """RMS values of an already computed :class:`PortResponse` (see :meth:`rms`)."""
        wanted = quantities or (DISPLACEMENT_RMS, ACCELERATION_RMS, WEIGHTED_ACCELERATION_RMS,
                                TRAVEL_RMS, STROKE_RMS)
        signal = {
            DISPLACEMENT_RMS: lambda: r.seat,
            ACCELERATION_RMS: lambda: r.seat * self.acceleration,
            WEIGHTED_ACCELERATION_RMS: lambda: r.seat * self.weighted_acceleration,
            TRAVEL_RMS: lambda: r.seat - r.base,
            STROKE_RMS: lambda: r.absorber - r.seat,
        }
        unknown = [q for q in wanted if q not in signal]
        if unknown:
            raise ParameterError(f"quantities: unknown {unknown}; valid: {list(signal)}")
        values = {q: np.sqrt(self.mean_square(signal[q]())) for q in wanted}
        table = {seat: {q: float(values[q][i]) for q in wanted} for i, seat in enumerate(self.model.ports)}
        return SeatStatistics(table, method="spectral", band_hz=self.road.band_hz, road=self.road)
