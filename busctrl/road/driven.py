"""Roads driven in the time domain: a measured profile, events, or events on a profile.

Two kinds of road reach the vehicle besides the stationary random roads of
:mod:`busctrl.road.profiles` (:class:`~busctrl.road.profiles.PowerLawRoad`):

- :class:`MeasuredRoad`: a :class:`~busctrl.road.measured.MeasuredProfile` (from a file) at a
  speed. It drives the wheels in the time domain and, because a long measured road is close to
  stationary, it also has an *estimated* spectral matrix of its two tracks (Welch's method per
  track with the cross-spectrum between them, :meth:`MeasuredRoad.track_psd_matrix`) for the
  spectral commands.
- :class:`EventRoad`: road events (:mod:`busctrl.road.events`), alone or on top of a measured
  profile or a synthetic random road. An event has no stationary PSD: asking for one is refused,
  pointing to the time simulation.

**How a run starts** (both kinds, :meth:`ProfileRoad.drive`): at ``t[0]`` the vehicle is at rest
with its front axle at the profile's first sample (distance 0). The front axle is at
``x = V·(t − t[0])``; a wheel ``d`` behind it at ``x − d``. A wheel that has not yet reached
distance 0 sees the first sample's elevation (and no road velocity) until it does. Elevations are
taken relative to each track's first sample: a vehicle at rest on the start of the road is in its
static equilibrium there, so a constant offset of a track changes no acceleration, only where the
displacements are measured from. A run longer than a measured profile is refused, naming both
lengths; events lie on a flat road of unlimited length.

Between the samples of a measured profile the elevation is linear (the profile's own
interpolation) and its slope the constant of each interval; an event's slope is exact
(:mod:`busctrl.road.events`); a random base road's elevation and slope are its harmonic sums in
distance (:mod:`busctrl.road.profiles`, the same harmonics and phases as
:func:`~busctrl.road.profiles.synthesize` with the same seed). The road velocity is ``V·dz/dx``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np
import scipy.signal

from busctrl.errors import ParameterError
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.events import RoadEvent, event_profile
from busctrl.road.inputs import TRACKS, check_speed
from busctrl.road.measured import MeasuredProfile
from busctrl.road.profiles import PowerLawRoad, RoadProfile, _check_time, harmonic_sum, road_harmonics

__all__ = ["ProfileRoad", "MeasuredRoad", "EventRoad", "welch_segment_samples"]

_Track = Callable[[np.ndarray], np.ndarray]
_LENGTH_TOL = 1e-9  # relative: a run ending on the last sample (up to rounding of V·t) is allowed


def welch_segment_samples(n_samples: int) -> int:
    """Welch's default segment [samples]: the largest power of two <= n/4 (>= 7 half-overlapping segments).

    Profiles too short for 16-sample segments are taken in one segment.
    """
    n = int(n_samples)
    if n < 64:
        return n
    return 2 ** math.floor(math.log2(n / 4))


@dataclass(frozen=True)
class ProfileRoad:
    """A road given as elevations along the two wheel tracks, driven at ``speed`` [m/s].

    Subclasses give each track's elevation and slope as functions of distance (``_tracks``) and
    the longest distance the front axle may travel (:attr:`length_m`).
    """

    speed: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", check_speed(self.speed))

    @property
    def length_m(self) -> float:
        """How far the front axle may travel [m] (``inf``: no limit)."""
        return math.inf

    @property
    def max_duration_s(self) -> float:
        """The longest run at this speed [s]: :attr:`length_m` / speed."""
        return self.length_m / self.speed

    def _tracks(self) -> dict[str, tuple[_Track, _Track]]:
        raise NotImplementedError

    def describe(self) -> str:
        """One line for the user."""
        raise NotImplementedError

    def __repr__(self) -> str:  # short: a profile's samples do not belong in a message
        return f"{type(self).__name__}({self.describe()}, speed={self.speed:g} m/s)"

    def at_speed(self, speed: float) -> ProfileRoad:
        """The same road driven at ``speed`` [m/s]."""
        return replace(self, speed=speed)

    def check_run(self, duration_s: float) -> None:
        """Refuse a run of ``duration_s`` [s] longer than the profile, naming both lengths."""
        run_m = self.speed * float(duration_s)
        if run_m > self.length_m * (1 + _LENGTH_TOL) + 1e-12:
            raise ParameterError(
                f"a run of {run_m:g} m ({float(duration_s):g} s at {3.6 * self.speed:g} km/h) is longer than the "
                f"road profile ({self.length_m:g} m, {self.describe()}); shorten the run to at most "
                f"{self.max_duration_s:g} s or lower the speed")

    def drive(self, t: Any, vehicle: Any = None) -> RoadProfile:
        """The road under every wheel of ``vehicle`` over the times ``t`` (see the module notes).

        Parameters
        ----------
        t : array_like, shape (n_t,)
            Times [s], increasing; the run starts at ``t[0]`` with the front axle at distance 0.
        vehicle : Vehicle, optional
            Where the axles are (the paper's bus by default).

        Returns
        -------
        RoadProfile
            ``displacement`` and ``velocity`` per wheel, shape (n_wheels, n_t), in the order of the
            vehicle's wheels (the inputs of :func:`busctrl.build_bus` by ``.as_inputs()``); it has
            no harmonics (``f_hz`` empty) and ``road`` is this road.

        Raises
        ------
        ParameterError
            A bad time vector, or a run longer than the profile (both lengths named).
        """
        t = _check_time(t)
        v = as_vehicle(vehicle)
        self.check_run(t[-1] - t[0])
        x_front = self.speed * (t - t[0])
        tracks = self._tracks()
        z0 = {name: float(z(np.zeros(1))[0]) for name, (z, _) in tracks.items()}
        n = len(v.wheels)
        disp, vel = np.empty((n, t.size)), np.empty((n, t.size))
        for i, wheel in enumerate(v.wheels):
            x = x_front - (v.front_axle_x - wheel.x)
            z, dz = tracks[wheel.side]
            before = x < 0
            disp[i] = np.where(before, 0.0, z(x) - z0[wheel.side])
            vel[i] = np.where(before, 0.0, self.speed * dz(x))
        return RoadProfile(t=t, displacement=disp, velocity=vel, f_hz=np.empty(0), amplitude=np.empty(0),
                           phases=np.empty((2, 0)), delays=v.wheel_delays(self.speed), road=self,  # type: ignore[arg-type]
                           wheels=v.wheel_names)


def _profile_track(profile: MeasuredProfile, track: str) -> tuple[_Track, _Track]:
    """Linear interpolation of one track's samples, and its slope (constant on each interval)."""
    z_k = profile.track(track)
    dx = profile.dx_m
    xk = profile.x_m
    step_slope = np.diff(z_k) / dx

    def z(x: np.ndarray) -> np.ndarray:
        return np.interp(x, xk, z_k)

    def dz(x: np.ndarray) -> np.ndarray:
        k = np.clip(np.floor(np.asarray(x) / dx).astype(np.int64), 0, z_k.size - 2)
        inside = (np.asarray(x) >= 0) & (np.asarray(x) <= profile.length_m)
        return np.where(inside, step_slope[k], 0.0)

    return z, dz


@dataclass(frozen=True, repr=False)
class MeasuredRoad(ProfileRoad):
    """A measured profile driven at ``speed`` [m/s]: time-domain inputs and an estimated track spectrum.

    Parameters
    ----------
    speed : float
        Forward speed [m/s].
    profile : MeasuredProfile
        The two wheel tracks.
    segment_samples : int, optional
        Welch segment length [samples] of the spectral estimate (:func:`welch_segment_samples` by default).

    Notes
    -----
    Spectral estimate: ``scipy.signal.welch``/``csd`` of the tracks over distance (Hann window,
    half-overlapping segments, a straight line removed from each segment: the road's grade is not
    roughness) gives the one-sided spatial matrix ``G_ij(n) = E[Z_i Z_j*]`` [m³] (``i, j`` the
    tracks left, right); at speed ``V`` the temporal matrix is ``Φ_ij(f) = G_ij(f/V)/V`` [m²/Hz],
    linearly interpolated between the estimate's frequencies. Its band (:attr:`band_hz`) runs
    from the second frequency bin (``2/segment``, the first one is mostly the window's and the
    detrending's) to 80 % of the profile's Nyquist wavenumber ``1/(2·dx)`` (a profilometer's
    anti-alias filter rolls off there), times ``V``.
    """

    profile: MeasuredProfile = field(default=None)  # type: ignore[assignment]
    segment_samples: int | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.profile, MeasuredProfile):
            raise ParameterError(f"profile = {self.profile!r}: expected a busctrl.road.measured.MeasuredProfile")
        nseg = welch_segment_samples(self.profile.n_samples) if self.segment_samples is None else self.segment_samples
        if isinstance(nseg, bool) or not isinstance(nseg, (int, np.integer)) or not 8 <= nseg <= self.profile.n_samples:
            raise ParameterError(f"segment_samples = {nseg!r}: must be a whole number from 8 to the profile's "
                                 f"{self.profile.n_samples} samples")
        object.__setattr__(self, "segment_samples", int(nseg))

    @property
    def length_m(self) -> float:
        return self.profile.length_m

    def describe(self) -> str:
        return f"{self.profile.source}, {self.profile.length_m:g} m at {self.profile.dx_m:g} m spacing"

    def _tracks(self) -> dict[str, tuple[_Track, _Track]]:
        return {name: _profile_track(self.profile, name) for name in TRACKS}

    @cached_property
    def spatial_spectra(self) -> tuple[np.ndarray, np.ndarray]:
        """Welch estimate ``(n [cycle/m], G [m³])``, shapes (n_n,), (2, 2, n_n): ``G[i, j] = E[Z_i Z_j*]``."""
        p = self.profile
        kw = {"fs": 1.0 / p.dx_m, "window": "hann", "nperseg": self.segment_samples, "detrend": "linear"}
        z = p.elevation_m
        n, G_ll = scipy.signal.welch(z[0], **kw)
        G = np.empty((2, 2, n.size), dtype=complex)
        G[0, 0], G[1, 1] = G_ll, scipy.signal.welch(z[1], **kw)[1]
        # scipy's csd(x, y) is E[X* Y], so G_lr = E[Z_l Z_r*] is csd(z_r, z_l); G_rl its conjugate (Hermitian)
        G[0, 1] = scipy.signal.csd(z[1], z[0], **kw)[1]
        G[1, 0] = np.conj(G[0, 1])
        return n, G

    @property
    def band_n(self) -> tuple[float, float]:
        """The estimate's band in spatial frequency [cycle/m] (see the class notes)."""
        n, _ = self.spatial_spectra
        return float(n[2]), float(n[n <= 0.8 * 0.5 / self.profile.dx_m][-1])

    @property
    def band_hz(self) -> tuple[float, float]:
        """The estimate's band at this speed [Hz]."""
        lo, hi = self.band_n
        return lo * self.speed, hi * self.speed

    def track_psd_matrix(self, f_hz: Any) -> np.ndarray:
        """One-sided temporal spectral matrix of the two tracks, ``Φ_ij(f)`` [m²/Hz], zero outside the band.

        Parameters
        ----------
        f_hz : array_like, shape (n_f,)
            Frequencies [Hz], >= 0.

        Returns
        -------
        ndarray of complex, shape (2, 2, n_f)
            Hermitian at every frequency; ``[0, 0]`` the left track's PSD, ``[0, 1]`` its
            cross-spectrum ``E[Z_left Z_right*]`` with the right track.
        """
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        if np.any(~np.isfinite(f)) or np.any(f < 0):
            raise ParameterError("f_hz: frequencies must be finite and >= 0 Hz")
        n_est, G = self.spatial_spectra
        n = f / self.speed
        lo, hi = self.band_n
        slack = 1e-12  # f = band_hz edge maps back to band_n's edge only to rounding (f / speed)
        inside = (n >= lo * (1 - slack)) & (n <= hi * (1 + slack))
        out = np.zeros((2, 2, f.size), dtype=complex)
        for i in range(2):
            for j in range(2):
                out[i, j] = (np.interp(n, n_est, G[i, j].real) + 1j * np.interp(n, n_est, G[i, j].imag)) / self.speed
        out[:, :, ~inside] = 0.0
        return out

    def psd(self, f_hz: Any) -> np.ndarray:
        """Refused: a measured road's tracks are correlated; see :func:`busctrl.road.inputs.track_power`."""
        raise ParameterError(
            f"road {self.describe()}: a measured road's two tracks are correlated (it has a cross-spectrum), and "
            "this calculation takes the tracks as independent with one PSD each; use busctrl rms (spectral) or "
            "busctrl simulate over this road")


@dataclass(frozen=True, repr=False)
class EventRoad(ProfileRoad):
    """Road events, on a flat road or on top of a measured profile or a random road, at ``speed`` [m/s].

    Parameters
    ----------
    speed : float
        Forward speed [m/s].
    events : tuple of RoadEvent
        The events (:func:`busctrl.road.events.parse_event`).
    base : MeasuredProfile or PowerLawRoad, optional
        The road the events lie on (flat by default). A random road is drawn as by
        :func:`~busctrl.road.profiles.synthesize` with ``seed`` and ``n_harmonics`` (its speed is
        replaced by this road's).
    seed : int
        The random road's phases (``numpy.random.default_rng(seed)``).
    n_harmonics : int
        Its number of harmonics.
    """

    events: tuple[RoadEvent, ...] = ()
    base: MeasuredProfile | PowerLawRoad | None = None
    seed: int = 0
    n_harmonics: int = 2000

    def __post_init__(self) -> None:
        super().__post_init__()
        events = tuple(self.events)
        if not events or not all(isinstance(e, RoadEvent) for e in events):
            raise ParameterError(f"events = {self.events!r}: expected one or more busctrl.road.events events")
        object.__setattr__(self, "events", events)
        if isinstance(self.base, PowerLawRoad) and self.base.speed != self.speed:
            object.__setattr__(self, "base", self.base.at_speed(self.speed))
        elif self.base is not None and not isinstance(self.base, (MeasuredProfile, PowerLawRoad)):
            raise ParameterError(f"base = {self.base!r}: expected None, a MeasuredProfile or a PowerLawRoad")

    @property
    def length_m(self) -> float:
        return self.base.length_m if isinstance(self.base, MeasuredProfile) else math.inf

    def describe(self) -> str:
        parts = [e.describe() for e in self.events]
        if isinstance(self.base, MeasuredProfile):
            parts.append(f"on {self.base.source} ({self.base.length_m:g} m)")
        elif isinstance(self.base, PowerLawRoad):
            parts.append(f"on a random {type(self.base).__name__} (seed {self.seed})")
        return "; ".join(parts)

    def _base_tracks(self) -> dict[str, tuple[_Track, _Track]]:
        if isinstance(self.base, MeasuredProfile):
            return {name: _profile_track(self.base, name) for name in TRACKS}
        if isinstance(self.base, PowerLawRoad):
            f, amp = road_harmonics(self.base, self.n_harmonics)
            phases = np.random.default_rng(self.seed).uniform(0.0, 2 * np.pi, size=(2, f.size))
            n = f / self.speed  # cycle/m
            out = {}
            for k, name in enumerate(TRACKS):
                c = amp * np.exp(1j * phases[k])
                out[name] = (lambda x, c=c: harmonic_sum(c[None, :], n, np.asarray(x, dtype=float))[0],
                             lambda x, c=c: harmonic_sum((2j * np.pi * n * c)[None, :], n,
                                                         np.asarray(x, dtype=float))[0])
            return out
        zero = (lambda x: np.zeros_like(np.asarray(x, dtype=float)),) * 2
        return {name: zero for name in TRACKS}

    def _tracks(self) -> dict[str, tuple[_Track, _Track]]:
        base = self._base_tracks()
        out = {}
        for name in TRACKS:
            (zb, dzb), (ze, dze) = base[name], event_profile(self.events, name)
            out[name] = (lambda x, zb=zb, ze=ze: zb(x) + ze(x), lambda x, dzb=dzb, dze=dze: dzb(x) + dze(x))
        return out

    def _refuse(self) -> ParameterError:
        return ParameterError(f"road {self.describe()}: a road event has no stationary PSD, so spectral results "
                              "(rms, map, sweep, design) do not exist for it; simulate it in time with busctrl "
                              "simulate --road ...")

    @property
    def band_hz(self) -> tuple[float, float]:
        """Refused: an event has no stationary PSD."""
        raise self._refuse()

    def psd(self, f_hz: Any) -> np.ndarray:
        """Refused: an event has no stationary PSD."""
        raise self._refuse()
