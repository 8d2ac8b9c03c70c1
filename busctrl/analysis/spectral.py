"""Random-road statistics in the frequency domain, and seat RMS by three methods.

Road model: the left and right tracks are independent, each with the one-sided temporal
PSD ``Φ(f)`` of the road (:mod:`busctrl.road.profiles`, [m²/Hz]); each axle's wheel on a track sees
the front axle's profile ``τ_a = (x_front − x_a)/V`` later, and the tyre damper sees the
road velocity, ``road_rate = jω·road`` (:mod:`busctrl.road.inputs`). For an output ``y`` of
the bus the transfer from a track's profile is

.. math::

    H_{track}(j\\omega) = \\sum_{a} \\big(H_{r_a} + j\\omega H_{\\dot r_a}\\big)\\, e^{-j\\omega \\tau_a}

over the axles' wheels on that track (the delays exact), and the one-sided response PSD sums the two independent tracks:

.. math::

    S_y(f) = \\big(|H_{left}|^2 + |H_{right}|^2\\big)\\, \\Phi(f), \\qquad
    \\sigma_y^2 = \\int_{f_{min}}^{f_{max}} S_y(f)\\, df .

Wk-weighted seat accelerations are named ``aw_<seat>``: ``S_aw = |Wk(j2πf)|² S_a``
(:func:`busctrl.analysis.comfort.wk_weighting`).

Integration: every variance busctrl takes of a PSD is one :class:`Quadrature` (nodes and
weights, ``σ² ≈ Σ_k w_k S(f_k)``). :func:`integrate_psd`, behind :func:`seat_rms` and the
comfort map, uses the trapezoidal rule on a grid that is log-spaced across the band plus a
cluster of points across the half-power band of every lightly damped pole of the system
(:meth:`Quadrature.resolving`), and refines it (density doubled) until no variance changes
by more than ``rtol`` (default 0.1 %), so the reported RMS is converged to better than
about 0.05 %. The sweep integrates each sampled vehicle on one such grid at a fixed
density; the design loops (:class:`busctrl.design.coupling.SpectralEvaluator`) on one
grid that does not depend on the design (:meth:`Quadrature.log_simpson`), so that an
optimiser sees a smooth objective.

:func:`seat_rms` computes the four seat statistics of the contracts (displacement,
absolute acceleration, Wk-weighted acceleration, seat travel) by this spectral integral,
by the stationary covariance of :mod:`busctrl.analysis.covariance`, or from a long time
simulation of a synthesized road (:mod:`busctrl.road.profiles`, :mod:`busctrl.analysis.simulation`).
:func:`compare_methods` tabulates their agreement.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from busctrl.analysis.frequency import ModalResponse, ResponsePSD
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
from busctrl.model.absorber import Absorber
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import road_inputs, track_phasors, vehicle_of
from busctrl.road.inputs import track_transfer as _combine_tracks
from busctrl.road.shaping import check_road

__all__ = [
    "METHODS",
    "SEAT_STATISTICS",
    "SpectralStatistics",
    "MethodComparison",
    "Quadrature",
    "track_transfer",
    "response_psd",
    "psd_values",
    "frequency_grid",
    "spectral_statistics",
    "integrate_psd",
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

_BASE_POINTS_PER_DECADE = 200
_CLUSTER_HALF_WIDTH = 10.0  # in units of the pole's decay rate |Re λ|
_CLUSTER_POINTS = 81
_LIGHT_DAMPING = 0.3  # poles with damping ratio below this get a cluster
_SETTLE_S = 20.0  # simulation: discarded start-up [s]

#: Default analysed record length of the simulation method [s].
DEFAULT_DURATION_S: float = 400.0


def _check_f(f_hz: Sequence[float] | np.ndarray) -> np.ndarray:
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or f.size == 0:
        raise ParameterError(f"f_hz: expected a non-empty 1-D array of frequencies [Hz], got shape {f.shape}")
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ParameterError("f_hz: frequencies must be finite and >= 0 Hz")
    return f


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

    Parameters as for :func:`psd_values`. Returns a :class:`busctrl.analysis.frequency.ResponsePSD`
    (``.f_hz``, ``.names``, ``.values`` of shape (n_out, n_f) [output unit²/Hz], ``.units``,
    ``.plot()``); it also indexes and converts like the array of values.

    Examples
    --------
    >>> import numpy as np
    >>> from busctrl import build_bus
    >>> from busctrl.road.profiles import paper_road
    >>> from busctrl.analysis.spectral import response_psd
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
    >>> from busctrl.analysis.spectral import psd_values
    >>> psd_values(build_bus(), np.array([1.0, 3.4]), ["a_p1", "aw_p1"], paper_road()).shape
    (2, 2)
    """
    from busctrl.analysis.comfort import wk_weighting

    check_road(road)
    f = _check_f(f_hz)
    needed, weighted = _split_outputs(sys, outputs)
    H = track_transfer(sys, f, needed, speed=float(road.speed), vehicle=vehicle)  # type: ignore[attr-defined]
    S = np.sum(np.abs(H) ** 2, axis=1) * np.asarray(road.psd(f), dtype=float)[None, :]  # type: ignore[attr-defined]
    if any(seat is not None for seat in weighted):
        wk2 = np.abs(wk_weighting(f)) ** 2
        for k, seat in enumerate(weighted):
            if seat is not None:
                S[k] *= wk2
    return S


def frequency_grid(sys: ct.StateSpace, band_hz: Sequence[float], *, density: int = 1) -> np.ndarray:
    """Integration grid over ``band_hz`` [Hz] that resolves the lightly damped poles of ``sys``.

    ``200·density`` log-spaced points per decade, plus, for each pole ``λ`` with damping
    ratio below 0.3 whose damped frequency lies in the band, ``81·density`` points spread
    uniformly over ``Im λ ± 10|Re λ|`` (the half-power band is ``± |Re λ|``).

    Returns
    -------
    ndarray, shape (n,)
        Sorted, unique, including both band edges [Hz].
    """
    lo, hi = (float(b) for b in band_hz)
    density = int(density)
    n_base = max(2, math.ceil(_BASE_POINTS_PER_DECADE * density * math.log10(hi / lo)) + 1)
    parts = [np.geomspace(lo, hi, n_base)]
    lam = np.linalg.eigvals(np.asarray(sys.A, dtype=float)) if sys.nstates else np.zeros(0)
    for p in lam[lam.imag > 0]:
        zeta = -p.real / abs(p)
        f_d = p.imag / (2 * np.pi)
        width = _CLUSTER_HALF_WIDTH * abs(p.real) / (2 * np.pi)
        if zeta < _LIGHT_DAMPING and lo - width < f_d < hi + width:
            parts.append(f_d + width * np.linspace(-1.0, 1.0, _CLUSTER_POINTS * density))
    f = np.unique(np.concatenate(parts))
    f = f[(f >= lo) & (f <= hi)]
    return np.unique(np.concatenate([[lo], f, [hi]]))


class Quadrature:
    """Nodes and weights of a spectral integral: ``∫ S(f) df ≈ Σ_k weights[k]·S(f_hz[k])``.

    busctrl's one spectral integrator: every variance taken of a one-sided PSD is
    :meth:`integrate` of some quadrature (:func:`integrate_psd` refines
    :meth:`resolving` grids; the sweep uses one such grid per vehicle; the design loops one
    :meth:`log_simpson` grid). Build it with one of the class methods.

    Parameters
    ----------
    f_hz : array_like, shape (n,)
        Nodes [Hz], increasing.
    weights : array_like, shape (n,)
        Weights [Hz].
    rule : str
        How the weights were made (``"trapezoid"`` or ``"log-simpson"``).

    Examples
    --------
    >>> import numpy as np
    >>> q = Quadrature.log_simpson((0.5, 50.0), 201)
    >>> float(q.integrate(1.0 / q.f_hz))  # ∫ df/f = ln 100, exact for Simpson in ln f
    4.605170185988...
    """

    def __init__(self, f_hz: Sequence[float] | np.ndarray, weights: Sequence[float] | np.ndarray,
                 rule: str) -> None:
        f = np.array(f_hz, dtype=float)  # copies: the nodes are frozen below
        w = np.array(weights, dtype=float)
        if f.ndim != 1 or f.shape != w.shape or f.size < 2:
            raise ParameterError(f"f_hz, weights: expected two 1-D arrays of the same length >= 2, "
                                 f"got shapes {f.shape} and {w.shape}")
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(w)) and np.all(np.diff(f) > 0)):
            raise ParameterError("f_hz: nodes must be finite and strictly increasing [Hz]")
        f.flags.writeable = w.flags.writeable = False
        self.f_hz, self.weights, self.rule = f, w, str(rule)

    @classmethod
    def trapezoid(cls, f_hz: Sequence[float] | np.ndarray) -> Quadrature:
        """The trapezoidal rule on the nodes ``f_hz`` [Hz] (sorted, unique, any spacing)."""
        f = np.asarray(f_hz, dtype=float)
        if f.ndim != 1 or f.size < 2:
            raise ParameterError(f"f_hz: expected at least 2 frequencies [Hz], got shape {f.shape}")
        h = np.diff(f)
        w = np.zeros(f.size)
        w[:-1] += h / 2
        w[1:] += h / 2
        return cls(f, w, "trapezoid")

    @classmethod
    def log_simpson(cls, band_hz: Sequence[float], n_points: int) -> Quadrature:
        """Composite Simpson's rule in ``ln f`` on ``n_points`` log-spaced nodes over ``band_hz``.

        ``∫ S df = ∫ f·S d(ln f)``: the Simpson weights of the uniform ``ln f`` grid,
        ``h/3·[1, 4, 2, 4, ..., 4, 1]``, times ``f``. ``n_points`` is made odd (one more
        when even). The grid does not depend on the integrand, so a design loop's objective
        is a smooth function of the design.
        """
        lo, hi = (float(b) for b in band_hz)
        if not (0 < lo < hi and math.isfinite(hi)):
            raise ParameterError(f"band_hz = {tuple(band_hz)!r} Hz: need 0 < f_min < f_max")
        if int(n_points) < 3:
            raise ParameterError(f"n_points = {n_points!r}: need at least 3 frequencies")
        n = int(n_points) + 1 - int(n_points) % 2
        f = np.geomspace(lo, hi, n)
        w = np.full(n, 2.0)
        w[1::2] = 4.0
        w[0] = w[-1] = 1.0
        h = math.log(hi / lo) / (n - 1)
        return cls(f, w * (h / 3.0) * f, "log-simpson")

    @classmethod
    def resolving(cls, sys: ct.StateSpace, band_hz: Sequence[float], *, density: int = 1) -> Quadrature:
        """The trapezoidal rule on :func:`frequency_grid` of ``sys`` (its lightly damped poles resolved)."""
        return cls.trapezoid(frequency_grid(sys, band_hz, density=density))

    @property
    def n_points(self) -> int:
        """Number of nodes."""
        return int(self.f_hz.size)

    def integrate(self, psd: np.ndarray) -> np.ndarray:
        """``Σ_k weights[k]·psd[..., k]``: the integral over the last axis (``n`` values at :attr:`f_hz`)."""
        psd = np.asarray(psd, dtype=float)
        if psd.shape[-1:] != self.f_hz.shape:
            raise ParameterError(f"psd: last axis must hold the {self.f_hz.size} values at f_hz, "
                                 f"got shape {psd.shape}")
        return psd @ self.weights

    def __repr__(self) -> str:
        return (f"Quadrature({self.rule}, {self.f_hz.size} nodes, "
                f"{self.f_hz[0]:g}-{self.f_hz[-1]:g} Hz)")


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


def integrate_psd(psd: Callable[[np.ndarray], np.ndarray], sys: ct.StateSpace, band_hz: Sequence[float], *,
                  rtol: float = 1e-3, max_refinements: int = 6) -> tuple[np.ndarray, int, float]:
    """Variances ``∫ S(f) df`` over ``band_hz``, refined until converged: busctrl's one spectral integrator.

    The grid (:meth:`Quadrature.resolving`: the trapezoidal rule on :func:`frequency_grid`,
    which resolves the lightly damped poles of ``sys``) is refined, density 1, 2, 4, ...,
    until the largest relative change of any variance is below ``rtol``.

    Parameters
    ----------
    psd : callable
        ``psd(f_hz) -> ndarray, shape (n_out, n_f)``: one-sided PSDs [unit²/Hz].
    sys : control.StateSpace
        The system whose poles the grid must resolve.
    band_hz : (float, float)
        Integration band [Hz].
    rtol : float
        Convergence tolerance on every variance.
    max_refinements : int
        Doublings allowed.

    Returns
    -------
    variance : ndarray, shape (n_out,)
        [unit²].
    n_points : int
        Size of the final grid.
    relative_change : float
        Largest relative change of a variance in the last refinement.

    Raises
    ------
    ParameterError
        If ``sys`` is not strictly stable, or the integral has not converged after
        ``max_refinements`` doublings.
    """
    from busctrl.analysis.covariance import check_stable

    if not (math.isfinite(rtol) and rtol > 0):
        raise ParameterError(f"rtol = {rtol!r}: must be a positive number")
    check_stable(sys)  # a mode without damping has an infinite stationary variance: refuse, do not integrate
    previous = None
    change = math.inf
    for level in range(max_refinements + 1):
        q = Quadrature.resolving(sys, band_hz, density=2**level)
        variance = q.integrate(psd(q.f_hz))
        if previous is not None:
            scale = np.where(previous > 0, previous, 1.0)
            change = float(np.max(np.abs(variance - previous) / scale))
            if change < rtol:
                return variance, q.n_points, change
        previous = variance
    raise ParameterError(f"spectral integral not converged to rtol = {rtol} after {max_refinements} "
                         f"grid refinements (last change {change:.2e}): the response has very sharp resonances "
                         "(nearly undamped modes)")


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
