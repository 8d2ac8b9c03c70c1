"""Random-road statistics in the frequency domain, and seat RMS by three methods.

The spectral method: the one-sided response PSD on the random road
(:func:`busctrl.analysis.psd.psd_values`, both tracks, every axle's delay exact) integrated
over the road band by busctrl's one spectral integrator
(:func:`busctrl.analysis.quadrature.integrate_psd`, refined until no variance changes by
more than ``rtol``, default 0.1 %, so the reported RMS is converged to better than about
0.05 %): :func:`spectral_statistics`, :func:`spectral_rms`.

:func:`seat_rms` computes the four seat statistics of the contracts (displacement,
absolute acceleration, Wk-weighted acceleration, seat travel) by this spectral integral,
by the stationary covariance of :mod:`busctrl.analysis.covariance`, or from a long time
simulation of a synthesized road (:mod:`busctrl.road.profiles`, :mod:`busctrl.analysis.simulation`).
:func:`compare_methods` tabulates their agreement.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from busctrl.analysis.psd import psd_values
from busctrl.analysis.quadrature import integrate_psd
from busctrl.errors import ParameterError
from busctrl.metrics import (
    ACCELERATION_RMS,
    DISPLACEMENT_RMS,
    TRAVEL_RMS,
    VDV,
    WEIGHTED_ACCELERATION_RMS,
    SeatStatistics,
    output_prefix,
)
from busctrl.model.parameters import Absorber
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import vehicle_of
from busctrl.road.shaping import check_road

__all__ = [
    "METHODS",
    "SEAT_STATISTICS",
    "SpectralStatistics",
    "MethodComparison",
    "spectral_statistics",
    "spectral_rms",
    "seat_rms",
    "simulation_seat_statistics",
    "compare_methods",
    "harmonics_for",
    "DEFAULT_DURATION_S",
]

#: The methods of :func:`seat_rms`.
METHODS: tuple[str, ...] = ("spectral", "covariance", "simulation")
#: Keys of each seat's statistics and the bus output each comes from (``aw`` = Wk-weighted).
SEAT_STATISTICS: dict[str, str] = {
    key: output_prefix(key) for key in (DISPLACEMENT_RMS, ACCELERATION_RMS, WEIGHTED_ACCELERATION_RMS, TRAVEL_RMS)
}

_SETTLE_S = 20.0  # simulation: discarded start-up [s]

#: Default analysed record length of the simulation method [s].
DEFAULT_DURATION_S: float = 400.0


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


def spectral_statistics(sys: ct.StateSpace, outputs: Sequence[str], road: object, *,
                        vehicle: Vehicle | None = None, rtol: float = 1e-3,
                        max_refinements: int = 6) -> SpectralStatistics:
    """RMS of ``outputs`` by integrating :func:`response_psd` over the road band, to convergence.

    See :func:`integrate_psd` for the grid and its refinement.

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
    variance, n_points, change = integrate_psd(lambda f: psd_values(sys, f, outputs, road, vehicle=vehicle),
                                               sys, band, rtol=rtol, max_refinements=max_refinements)
    rms = {name: float(math.sqrt(max(v, 0.0))) for name, v in zip(outputs, variance, strict=True)}
    return SpectralStatistics(rms=rms, n_points=n_points, relative_change=change)


def spectral_rms(sys: ct.StateSpace, outputs: Sequence[str], road: object, *, vehicle: Vehicle | None = None,
                 rtol: float = 1e-3) -> dict[str, float]:
    """RMS of ``outputs`` [their units] from the response PSD over the road band.

    Shorthand for ``spectral_statistics(...).rms``; see :func:`spectral_statistics`.
    """
    return spectral_statistics(sys, outputs, road, vehicle=vehicle, rtol=rtol).rms


def _seat_outputs(seats: Sequence[str]) -> list[str]:
    return [f"{q}_{s}" for s in seats for q in SEAT_STATISTICS.values()]


def _seat_table(values: Mapping[str, float], seats: Sequence[str]) -> dict[str, dict[str, float]]:
    return {s: {key: values[f"{q}_{s}"] for key, q in SEAT_STATISTICS.items()} for s in seats}


def harmonics_for(duration_s: float, band_hz: Sequence[float]) -> int:
    """Number of road harmonics that makes a record of ``duration_s`` exactly one period.

    ``N = round(duration_s·(f_max − f_min))``, so the synthesis grid spacing is
    ``Δf = 1/duration_s``. Over one whole period the cross terms between different
    harmonics average to zero exactly, so a linear output's mean square is
    ``Σ |H(f_i)|² A_i²/2`` plus the left/right terms ``Re(H_L H_R*)·A_i²·cos(α_i − β_i)``
    of random sign: the only scatter left, of relative size about ``1/sqrt(B·T)`` for an
    output whose PSD is ``B`` [Hz] wide, as for a Gaussian process of the same length.
    """
    lo, hi = (float(b) for b in band_hz)
    return max(1, round(float(duration_s) * (hi - lo)))


def simulation_seat_statistics(bus: ct.StateSpace, road: object, *, vehicle: Vehicle | None = None,
                               duration_s: float = DEFAULT_DURATION_S, sample_rate_hz: float = 200.0,
                               seed: int | np.random.Generator = 0, n_harmonics: int | None = None,
                               progress: bool = False) -> dict[str, dict[str, float]]:
    """Seat statistics from a time simulation on a synthesized road.

    The road (:func:`busctrl.road.profiles.synthesize`, seeded random phases) drives the bus from
    rest (:func:`busctrl.analysis.simulation.simulate`) for ``20 s + duration_s``; the first 20 s
    (start-up transient: the slowest mode of the damped bus, with or without the paper's
    absorbers, decays by more than ``e^-10`` within it) are discarded. The Wk weighting
    is applied to the whole record (:func:`busctrl.analysis.comfort.weight_signal`) before the cut.

    Parameters
    ----------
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

    Returns
    -------
    dict
        As :func:`seat_rms`, plus ``"vdv_m_s1_75"`` (VDV of the analysed record
        [m/s^1.75]) per seat.
    """
    from busctrl.analysis.comfort import vdv, weight_signal
    from busctrl.analysis.simulation import simulate
    from busctrl.road.profiles import synthesize

    band = check_road(road)
    if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0):
        raise ParameterError(f"duration_s = {duration_s!r} s: must be a positive finite number")
    if not (isinstance(sample_rate_hz, (int, float)) and math.isfinite(sample_rate_hz)
            and sample_rate_hz > 2 * band[1]):
        raise ParameterError(f"sample_rate_hz = {sample_rate_hz!r} Hz: must exceed twice the road's upper "
                             f"band edge ({2 * band[1]} Hz)")
    from busctrl.analysis.covariance import check_stable
    from busctrl.limits import BYTES_PER_SAMPLE, check_memory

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
    return out


def _check_method(method: str) -> str:
    if method not in METHODS:
        raise ParameterError(f"method = {method!r}: expected one of {list(METHODS)}")
    return method


def seat_rms(
    vehicle: Vehicle | None = None,
    absorbers: Mapping[str, Absorber] | None = None,
    *,
    suspension_damping: bool = True,
    road: object | None = None,
    method: str = "spectral",
    duration_s: float = DEFAULT_DURATION_S,
    sample_rate_hz: float = 200.0,
    seed: int | np.random.Generator = 0,
    pade_order: int | None = None,
) -> dict[str, dict[str, float]]:
    """RMS seat response of the bus on a random road, by one of three methods.

    Parameters
    ----------
    vehicle : Vehicle, optional
        The paper's bus by default (a :class:`~busctrl.BusParameters` is converted).
    absorbers : mapping of seat name to Absorber, optional
        Seat absorbers (e.g. :data:`~busctrl.PAPER_ABSORBERS`); none by default.
    suspension_damping : bool
        ``False`` for the paper's "undamped model".
    road : road object, optional
        :func:`busctrl.road.profiles.paper_road` (80 km/h) by default.
    method : {"spectral", "covariance", "simulation"}
        ``"spectral"``: integral of the response PSD over the road band, exact delay
        (:func:`spectral_statistics`, converged to 0.1 %). ``"covariance"``: Lyapunov
        covariance of :func:`busctrl.analysis.covariance.road_driven_system` restricted to the road
        band (fitted shaping filter, Padé delay). ``"simulation"``: a synthesized road and
        a time simulation (:func:`simulation_seat_statistics`), which adds VDV.
    duration_s, sample_rate_hz, seed :
        Simulation only: analysed record length [s] (default 400 s, one period of the
        synthesized road, see :func:`harmonics_for`), sampling rate [Hz], random-phase seed.
    pade_order : int, optional
        Covariance only: Padé order of the wheelbase delay (default
        :func:`busctrl.road.shaping.pade_order_for`).

    Returns
    -------
    SeatStatistics
        A dict ``{seat: {"displacement_rms_m", "acceleration_rms_m_s2",
        "weighted_acceleration_rms_m_s2", "travel_rms_m"}}`` for every seat of the vehicle
        [m, m/s², m/s², m]; the simulation method adds ``"vdv_m_s1_75"`` [m/s^1.75]. Its
        ``method`` and ``band_hz`` (the road's band, which every method integrates) state
        how it was obtained.

    Examples
    --------
    >>> from busctrl.analysis.spectral import seat_rms
    >>> r = seat_rms()
    >>> sorted(r["driver"])
    ['acceleration_rms_m_s2', 'displacement_rms_m', 'travel_rms_m', 'weighted_acceleration_rms_m_s2']
    """
    from busctrl.model.bus import build_bus
    from busctrl.road.profiles import paper_road

    _check_method(method)
    road = paper_road() if road is None else road
    band = check_road(road)
    bus = build_bus(vehicle, absorbers, suspension_damping=suspension_damping)
    seats = list(bus.vehicle.seat_names)
    if method == "spectral":
        rms = spectral_rms(bus, _seat_outputs(seats), road)
        return SeatStatistics(_seat_table(rms, seats), method=method, band_hz=band)
    if method == "covariance":
        from busctrl.analysis.covariance import covariance_seat_rms

        return SeatStatistics(covariance_seat_rms(bus, road, pade_order=pade_order), method=method, band_hz=band)
    return SeatStatistics(simulation_seat_statistics(bus, road, duration_s=duration_s, sample_rate_hz=sample_rate_hz,
                                                     seed=seed), method=method, band_hz=band)


@dataclass(frozen=True)
class MethodComparison:
    """Seat statistics by several methods and their relative differences to the first.

    Attributes
    ----------
    methods : tuple of str
        The methods, reference first.
    results : dict
        ``{method: {seat: {statistic: value}}}`` as :func:`seat_rms`.
    """

    methods: tuple[str, ...]
    results: dict[str, dict[str, dict[str, float]]]

    def relative_difference(self, method: str, seat: str, statistic: str) -> float:
        """``value(method) / value(reference) − 1`` [-]."""
        ref = self.results[self.methods[0]][seat][statistic]
        return self.results[method][seat][statistic] / ref - 1.0

    def max_relative_difference(self, method: str, statistics: Sequence[str] | None = None) -> float:
        """Largest ``|relative_difference|`` of ``method`` over seats and ``statistics`` (all by default)."""
        stats = list(SEAT_STATISTICS) if statistics is None else list(statistics)
        return max(abs(self.relative_difference(method, s, q)) for s in self.results[method] for q in stats)

    def rows(self) -> list[dict[str, object]]:
        """One row per seat and statistic: values by method and differences to the reference [%]."""
        ref = self.methods[0]
        out = []
        for seat in self.results[ref]:
            for stat in SEAT_STATISTICS:
                row: dict[str, object] = {"seat": seat, "statistic": stat}
                for m in self.methods:
                    row[m] = self.results[m][seat][stat]
                for m in self.methods[1:]:
                    row[f"{m}_vs_{ref}_percent"] = 100.0 * self.relative_difference(m, seat, stat)
                out.append(row)
        return out

    def table(self) -> str:
        """The comparison as a fixed-width text table."""
        ref = self.methods[0]
        head = f"{'seat':<7}{'statistic':<32}" + "".join(f"{m:>13}" for m in self.methods)
        head += "".join(f"{m[:4] + ' vs ' + ref[:4]:>15}" for m in self.methods[1:])
        lines = [head]
        for row in self.rows():
            line = f"{row['seat']:<7}{row['statistic']:<32}" + "".join(f"{row[m]:>13.5g}" for m in self.methods)
            line += "".join(f"{row[f'{m}_vs_{ref}_percent']:>14.3f}%" for m in self.methods[1:])
            lines.append(line)
        return "\n".join(lines)


def compare_methods(
    vehicle: Vehicle | None = None,
    absorbers: Mapping[str, Absorber] | None = None,
    *,
    suspension_damping: bool = True,
    road: object | None = None,
    methods: Sequence[str] = ("spectral", "covariance"),
    **kwargs: object,
) -> MethodComparison:
    """Seat statistics by several :func:`seat_rms` methods, the first as reference.

    ``kwargs`` go to :func:`seat_rms` (``duration_s``, ``sample_rate_hz``, ``seed``,
    ``pade_order``).

    Examples
    --------
    >>> from busctrl.analysis.spectral import compare_methods
    >>> cmp = compare_methods()
    >>> cmp.max_relative_difference("covariance") < 0.02
    True
    """
    methods = tuple(_check_method(m) for m in methods)
    if not methods:
        raise ParameterError("methods: give at least one method")
    allowed = {"duration_s", "sample_rate_hz", "seed", "pade_order"}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise TypeError(f"compare_methods() got unexpected keyword argument(s) {unknown}")
    results = {m: seat_rms(vehicle, absorbers, suspension_damping=suspension_damping, road=road, method=m,
                           **kwargs) for m in methods}  # type: ignore[arg-type]
    return MethodComparison(methods=methods, results=results)
