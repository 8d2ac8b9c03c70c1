"""Seat statistics by simulation (Monte Carlo): a synthesized random road drives a time simulation.

The third method of :func:`busctrl.seat_rms`: one seeded realisation of the random road
(:func:`busctrl.road.profiles.synthesize`, random phases, the record exactly one period of
the road: :func:`harmonics_for`) drives the bus from rest
(:func:`busctrl.analysis.simulation.simulate`); the start-up transient is discarded and
the seat statistics are those of the rest of the record. Unlike the spectral and covariance
methods it also gives the vibration dose value (VDV), and its RMS values scatter from seed to
seed by about 1–1.6 % (1σ) for 400 s of the paper's road.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control as ct
import numpy as np

from busctrl.analysis.comfort import vdv, weight_signal
from busctrl.analysis.covariance import check_stable
from busctrl.analysis.seatstats import SeatStatistics
from busctrl.analysis.simulation import simulate
from busctrl.errors import ParameterError
from busctrl.limits import BYTES_PER_SAMPLE, check_memory
from busctrl.metrics import ACCELERATION_RMS, DISPLACEMENT_RMS, TRAVEL_RMS, VDV, WEIGHTED_ACCELERATION_RMS
from busctrl.model.bus import BusLike, bus_system
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import vehicle_of
from busctrl.road.profiles import synthesize
from busctrl.road.shaping import check_road

__all__ = ["DEFAULT_DURATION_S", "harmonics_for", "simulation_seat_statistics"]

_SETTLE_S = 20.0  # simulation: discarded start-up [s]

#: Default analysed record length of the simulation method [s].
DEFAULT_DURATION_S: float = 400.0


def harmonics_for(duration_s: float, band_hz: Sequence[float]) -> int:
    """Number of road harmonics that makes a record of ``duration_s`` exactly one period.

    ``N = round(duration_s·(f_max − f_min))``, so the synthesis grid spacing is
    ``Δf = 1/duration_s``. Over one whole period the cross terms between different
    harmonics average to zero exactly, so a linear output's mean square is
    ``Σ |H(f_i)|² A_i²/2`` plus the left/right terms ``Re(H_L H_R*)·A_i²·cos(α_i − β_i)``
    of random sign: the only scatter left, of relative size about ``1/sqrt(B·T)`` for an
    output whose PSD is ``B`` [Hz] wide, as for a Gaussian process of the same length.

    Parameters
    ----------
    duration_s : float
        Record length ``T`` [s].
    band_hz : (float, float)
        The road's band ``(f_min, f_max)`` [Hz].

    Returns
    -------
    int
        ``N`` >= 1.
    """
    lo, hi = (float(b) for b in band_hz)
    return max(1, round(float(duration_s) * (hi - lo)))


def simulation_seat_statistics(bus: BusLike | ct.StateSpace, road: object, *, vehicle: Vehicle | None = None,
                               duration_s: float = DEFAULT_DURATION_S, sample_rate_hz: float = 200.0,
                               seed: int | np.random.Generator = 0, n_harmonics: int | None = None,
                               progress: bool = False) -> SeatStatistics:
    """Seat statistics from a time simulation on a synthesized road.

    The road (:func:`busctrl.road.profiles.synthesize`, seeded random phases) drives the bus from
    rest (:func:`busctrl.analysis.simulation.simulate`) for ``20 s + duration_s``; the first 20 s
    (start-up transient: the slowest mode of the damped bus, with or without the paper's
    absorbers, decays by more than ``e^-10`` within it) are discarded. The Wk weighting
    is applied to the whole record (:func:`busctrl.analysis.comfort.weight_signal`) before the cut.

    Parameters
    ----------
    bus : Bus, vehicle or control.StateSpace
        The bus (:class:`~busctrl.Bus`; a vehicle is built into one), or a system with the
        outputs ``z_<seat>``, ``a_<seat>`` and
        ``travel_<seat>``; strictly stable.
    road : road object
        ``.psd(f_hz)`` [m²/Hz], ``.band_hz`` [Hz], ``.speed`` [m/s] (:mod:`busctrl.road.profiles`).
    vehicle : Vehicle, optional
        Where the axles are; by default the vehicle ``bus`` was built from.
    duration_s : float
        Analysed record length [s] (default 400 s).
    sample_rate_hz : float
        [Hz], more than twice the road's upper band edge; 200 Hz gives 15 or more samples
        per period to every mode of the bus (below 14 Hz).
    seed : int or numpy.random.Generator
        Random phases of the road.
    n_harmonics : int, optional
        Road harmonics; default :func:`harmonics_for` (the analysed record is then exactly
        one period of the road: 19 800 harmonics for 400 s of the paper's road, and the
        RMS scatters from seed to seed by about 1–1.6 %, 1σ).
    progress : bool
        A tqdm progress bar over the simulation's blocks.

    Returns
    -------
    SeatStatistics
        As :func:`busctrl.seat_rms`, plus ``"vdv_m_s1_75"`` (VDV of the analysed record
        [m/s^1.75]) per seat; ``method="simulation"``, ``band_hz`` the road's band (the
        synthesized road holds that band only).
    """
    band = check_road(road)
    bus = bus_system(bus)
    if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0):
        raise ParameterError(f"duration_s = {duration_s!r} s: must be a positive finite number")
    if not (isinstance(sample_rate_hz, (int, float)) and math.isfinite(sample_rate_hz)
            and sample_rate_hz > 2 * band[1]):
        raise ParameterError(f"sample_rate_hz = {sample_rate_hz!r} Hz: must exceed twice the road's upper "
                             f"band edge ({2 * band[1]} Hz)")
    check_stable(bus)  # no stationary statistics of a response that never settles
    fs = float(sample_rate_hz)
    check_memory(f"duration_s = {duration_s:g} s (after {_SETTLE_S:g} s settling) at sample_rate_hz = {fs:g} Hz",
                 (_SETTLE_S + duration_s) * fs, BYTES_PER_SAMPLE, hint="shorten the record or lower the rate")
    if n_harmonics is None:
        n_harmonics = harmonics_for(duration_s, band)
    n_settle = round(_SETTLE_S * fs)
    n_keep = round(duration_s * fs)
    t = np.arange(n_settle + n_keep) / fs
    v = vehicle_of(bus, vehicle)
    profile = synthesize(road, t, vehicle=v, rng=seed, n_harmonics=n_harmonics)
    seats = [s for s in v.seat_names if f"a_{s}" in bus.output_labels]
    names = [f"{q}_{s}" for s in seats for q in ("z", "a", "travel")]
    resp = simulate(bus, profile, outputs=names, progress=progress)
    y = {name: resp.outputs[k] for k, name in enumerate(names)}
    out: dict[str, dict[str, float]] = {}
    for s in seats:
        aw = weight_signal(y[f"a_{s}"], fs, "k")[n_settle:]
        keep = {q: y[f"{q}_{s}"][n_settle:] for q in ("z", "a", "travel")}
        out[s] = {
            DISPLACEMENT_RMS: float(np.sqrt(np.mean(keep["z"] ** 2))),
            ACCELERATION_RMS: float(np.sqrt(np.mean(keep["a"] ** 2))),
            WEIGHTED_ACCELERATION_RMS: float(np.sqrt(np.mean(aw**2))),
            TRAVEL_RMS: float(np.sqrt(np.mean(keep["travel"] ** 2))),
            VDV: float(vdv(aw, fs, weighting=None)),
        }
    return SeatStatistics(out, method="simulation", band_hz=band, road=road)
