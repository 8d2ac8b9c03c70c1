"""The paper's absorber optimisation (its Section 4), reproduced.

The paper starts every absorber at ``m0 = 10 kg``, ``c = 10 N·s/m``, sweeps the
stiffness over 100-1000 N/m keeping, for each seat, the ``k`` that minimises that
seat's largest displacement amplitude of the *undamped* model (suspension dampers
zero, seat and tyre damping kept) under the harmonic road (2 cm, 80 km/h, rear wheels
delayed by ``l/V``) over 0-30 rad/s (the paper's "0-30 Hz" is rad/s); then sweeps the
mass the same way. The method designs the paper's three seats, ``driver``, ``p1`` and
``p2``: it runs on any vehicle that has seats of those names (its other seats stay as
they are, without absorbers) and refuses any other vehicle; for other seats use
:func:`busctrl.design.h2.h2_absorbers` or :func:`busctrl.design.hinf.hinf_absorbers`
with ``seats=``. It does not say what
the *other* seats' absorbers are while one seat's curve is recorded. Two readings are
implemented; all three absorbers are in place during every sweep in both.

``protocol="in_turn"`` (the default)
    Stage 1 starts from the simultaneous sweep below; then each seat in turn
    (driver, p1, p2) has its absorber's ``k`` swept over ``stiffness_grid`` while the
    other two absorbers keep their current ``k`` and the mass ``m0``; the seat keeps
    its minimiser. Passes over the three seats repeat until no seat's optimum moves
    (a fixed point: every seat's ``k`` is optimal given the others'; two passes on the
    paper's bus). Fig. 8's curve for a seat is its sweep in the last pass. Stage 2
    does the same with each absorber's mass over ``mass_grid``, every absorber at its
    own optimum ``k``.
``protocol="simultaneous"``
    One sweep, three curves: the three absorbers share one ``k`` (then one ``m``) at
    every point of the grid, and each seat keeps its own minimiser.

Default grids: stiffness 100-1000 N/m in steps of 10 N/m (the paper's values are
multiples of 10), mass 1-30 kg in steps of 0.5 kg. The optimum is the grid point
(no interpolation), as in the paper.

On the paper's bus the in-turn protocol gives driver 430 N/m and 10 kg, passengers
610-630 N/m and 10 kg; the simultaneous one moves the driver's stiffness to ~500 N/m
(its peak is then set by the passengers' mistuned absorbers, which share its ``k``)
and its mass to ~11.5 kg. Eq. 24 has driver 410 N/m, 15 kg. Both readings are
reported; neither reproduces the driver's 15 kg.

Peak resolution
---------------
The undamped model's seat resonances have damping ratios down to ~5e-4 (the body
roll and pitch modes near 6.9 and 7.9 rad/s, half-power half-width ~0.004 rad/s),
so a uniform grid misses the peak height. :func:`peak_seat_amplitude` therefore

* evaluates ``|z_seat(jω)|`` on a uniform grid of step ``coarse_step`` (0.05 rad/s)
  **plus**, for every pole ``λ`` whose damped frequency ``|Im λ|`` is in the band,
  17 points ``|Im λ| + t·|Re λ|``, ``t = −4 … 4`` (half a half-power width apart), so
  every resonance is sampled at its damped natural frequency and across its peak;
* then zooms in on every sampled local maximum within 10 % of the sampled maximum
  (the pole sampling bounds the under-estimate of an isolated peak to < 3 %): four
  rounds of 21 points each on the bracket between the neighbouring samples, which
  shrinks the bracket by 10 per round, to 1e-4 of its initial width (a peak-height
  error of order 1e-9 relative for a resonance sampled at half its half-width).

The responses are busctrl's one frequency-response engine: the first-order form of the
assembled M, C, K (:meth:`busctrl.model.matrices.SecondOrderModel.state_space`) evaluated by
:class:`busctrl.analysis.frequency.HarmonicRoadResponse` (modal superposition, diagonalised once per
design and evaluated on every grid, every wheel with its exact delay from
:mod:`busctrl.road.inputs`), with single-threaded BLAS (the products
are small), so a design costs a few milliseconds (``benchmarks/bench_paper_sweep.py``
compares it with ``control.interconnect`` + ``control.frequency_response`` on the same
frequencies).
``tests/test_paper_design.py`` checks the result against a brute force by direct
solves of ``(K − ω²M + jωC) q = F`` on a uniform 1e-3 rad/s grid over the band, refined to
1e-6 rad/s around its maximum (agreement to 1e-6 relative, never below a sampled value),
and :attr:`PaperDesignResult.resolution_check` repeats the optimum designs' peaks with
the coarse step halved and the pole sampling doubled: the largest relative change is
recorded there (about 1e-11, far below the 0.1 % asked for).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from busctrl.analysis.frequency import HARMONIC_AMPLITUDE, HarmonicRoadResponse
from busctrl.design.h2 import check_design_vehicle, design_bus
from busctrl.design.peaks import SeatPeak, SeatPeaks
from busctrl.errors import ParameterError
from busctrl.limits import BYTES_PER_FREQUENCY, check_memory
from busctrl.model.absorber import PAPER_ABSORBERS, Absorber
from busctrl.model.bus import Bus, BusLike, as_bus
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.parallel import single_threaded_blas
from busctrl.road.inputs import check_speed
from busctrl.road.profiles import PAPER_SPEED

__all__ = [
    "PAPER_BAND_RAD_S",
    "PAPER_SEATS",
    "PaperDesignResult",
    "SeatPeak",
    "SeatPeaks",
    "paper_optimization",
    "paper_vehicle",
    "peak_seat_amplitude",
    "resonance_grid",
]

#: The seats the paper's method designs.
PAPER_SEATS: tuple[str, ...] = ("driver", "p1", "p2")
#: The paper's optimisation band, "0-30 Hz" in its text, in fact 0-30 rad/s.
PAPER_BAND_RAD_S: tuple[float, float] = (0.0, 30.0)
#: Default stiffness grid of the sweep [N/m].
DEFAULT_STIFFNESS_GRID = np.arange(100.0, 1000.0 + 1e-9, 10.0)
#: Default mass grid of the sweep [kg].
DEFAULT_MASS_GRID = np.arange(1.0, 30.0 + 1e-9, 0.5)

_ZOOM_ROUNDS = 4
_ZOOM_POINTS = 21
_CANDIDATE_FRACTION = 0.9
_MAX_PASSES = 6


def paper_vehicle(vehicle: Vehicle | BusParameters | None = None) -> Vehicle:
    """``vehicle`` as a :class:`~busctrl.model.vehicle.Vehicle`, if it has the paper's seats driver, p1 and p2.

    Raises
    ------
    ParameterError
        Naming the missing seats, for a vehicle without them.
    """
    v = as_vehicle(vehicle)
    missing = [s for s in PAPER_SEATS if s not in v.seat_names]
    if missing:
        shown = list(v.seat_names[:6]) + (["..."] if len(v.seats) > 6 else [])
        raise ParameterError(
            f"vehicle = {v.name!r}: the paper's method designs absorbers under its three seats driver, p1 and p2, "
            f"and this vehicle has no seat {' or '.join(repr(m) for m in missing)} (its seats: {shown}); "
            "for other seats use the h2 or hinf design with seats=")
    return v


class _SeatResponse:
    """Seat displacement phasors of one design under the harmonic road (busctrl's frequency-response engine)."""

    def __init__(self, vehicle: Vehicle, absorbers: Mapping[str, Absorber], suspension_damping: bool,
                 speed: float, amplitude: float) -> None:
        bus = Bus(vehicle, absorbers)
        self.system = (bus if suspension_damping else bus.undamped()).matrices().state_space()
        self._vehicle, self._speed, self._amplitude = vehicle, speed, amplitude
        self._outputs = [f"z_{s}" for s in PAPER_SEATS]
        self._road = HarmonicRoadResponse(self.system, self._outputs, vehicle=vehicle, speed=speed,
                                          amplitude=amplitude)  # diagonalised once, evaluated many times
        self.poles = self._road.poles

    def amplitude(self, omega: np.ndarray) -> np.ndarray:
        """``|z_seat|`` [m], shape (3, n_freq), seats in :data:`PAPER_SEATS` order."""
        z = self._road(omega)
        return np.abs(z)


def resonance_grid(poles: np.ndarray, band: Sequence[float], *, coarse_step: float = 0.05,
                   pole_points: int = 17) -> np.ndarray:
    """Frequencies [rad/s] that resolve every resonance of ``poles`` in ``band``.

    A uniform grid of step ``coarse_step`` [rad/s] plus, for each pole ``λ`` with
    ``|Im λ|`` in the band, ``pole_points`` points ``Im λ + t·|Re λ|``, ``t`` in [−4, 4].
    Sorted, unique, clipped to the band; use it to plot lightly damped responses.

    Parameters
    ----------
    poles : ndarray of complex, shape (n,)
        Poles of the system [rad/s].
    band : (float, float)
        Frequency band [rad/s].
    coarse_step : float
        Step of the uniform part [rad/s].
    pole_points : int
        Points across each resonance.

    Returns
    -------
    ndarray, shape (n_freq,)
        Sorted, unique frequencies [rad/s].
    """
    return _sample_grid(np.asarray(poles, dtype=complex), _check_band(band), coarse_step, pole_points)


def _sample_grid(poles: np.ndarray, band: tuple[float, float], coarse_step: float, pole_points: int) -> np.ndarray:
    lo, hi = band
    grid = [np.linspace(lo, hi, int(np.ceil((hi - lo) / coarse_step)) + 1)]
    upper = poles[poles.imag > 0]
    t = np.linspace(-4.0, 4.0, pole_points)
    for lam in upper:
        if lo <= lam.imag <= hi:
            grid.append(lam.imag + t * max(-lam.real, 1e-9))
    w = np.concatenate(grid)
    return np.unique(np.clip(w, lo, hi))


def _peaks(resp: _SeatResponse, band: tuple[float, float], coarse_step: float,
           pole_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Peak amplitude and its frequency per seat, shapes (3,), (3,)."""
    # the products are small: a threaded BLAS is up to 100 times slower on them on a busy machine
    with single_threaded_blas():
        return _peaks_unlimited(resp, band, coarse_step, pole_points)


def _peaks_unlimited(resp: _SeatResponse, band: tuple[float, float], coarse_step: float,
                     pole_points: int) -> tuple[np.ndarray, np.ndarray]:
    w = _sample_grid(resp.poles, band, coarse_step, pole_points)
    a = resp.amplitude(w)
    best_amp = a.max(axis=1)
    best_w = w[a.argmax(axis=1)]
    # candidates: sampled local maxima (endpoints included) close to the sampled maximum
    padded = np.pad(a, ((0, 0), (1, 1)), constant_values=-np.inf)
    is_max = (padded[:, 1:-1] >= padded[:, :-2]) & (padded[:, 1:-1] >= padded[:, 2:])
    seat_idx, freq_idx = np.nonzero(is_max & (a >= _CANDIDATE_FRACTION * best_amp[:, None]))
    lo_b = w[np.maximum(freq_idx - 1, 0)]
    hi_b = w[np.minimum(freq_idx + 1, w.size - 1)]
    for _ in range(_ZOOM_ROUNDS):
        pts = lo_b[:, None] + (hi_b - lo_b)[:, None] * np.linspace(0.0, 1.0, _ZOOM_POINTS)[None, :]
        amps = resp.amplitude(pts.ravel()).reshape(3, seat_idx.size, _ZOOM_POINTS)[seat_idx, np.arange(seat_idx.size)]
        j = amps.argmax(axis=1)
        centre = pts[np.arange(seat_idx.size), j]
        for s, c, v in zip(seat_idx, centre, amps[np.arange(seat_idx.size), j], strict=True):
            if v > best_amp[s]:
                best_amp[s], best_w[s] = v, c
        half = (hi_b - lo_b) / (_ZOOM_POINTS - 1)
        lo_b, hi_b = np.maximum(centre - half, band[0]), np.minimum(centre + half, band[1])
    return best_amp, best_w


def _check_harmonic_road(speed: Any, amplitude: Any) -> None:
    """The harmonic road's speed [m/s] (> 0) and amplitude [m] (> 0), or a ParameterError."""

    check_speed(speed)
    if isinstance(amplitude, bool) or not (isinstance(amplitude, (int, float, np.floating, np.integer))
                                           and np.isfinite(amplitude) and amplitude > 0):
        raise ParameterError(f"amplitude = {amplitude!r} m: the road amplitude must be a positive finite number")


def _check_band(band: Sequence[float]) -> tuple[float, float]:
    lo, hi = (float(b) for b in band)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo < hi):
        raise ParameterError(f"band = ({lo}, {hi}) rad/s: need 0 <= low < high, both finite")
    return lo, hi


def peak_seat_amplitude(
    bus: BusLike = None,
    *,
    band: Sequence[float] = PAPER_BAND_RAD_S,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
    coarse_step: float = 0.05,
    pole_points: int = 17,
) -> SeatPeaks:
    """Largest seat displacement amplitude under the harmonic road, resolved at every resonance.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus with its absorbers, damped or not: ``bus.undamped()`` is the paper's
        undamped model (its Figs 6, 7, 10, 11). A vehicle is built into one (no absorbers);
        the paper's (damped) bus by default. It must have the seats driver, p1, p2.
    band : (float, float)
        Frequency band [rad/s].
    speed : float
        Forward speed [m/s].
    amplitude : float
        Road amplitude [m].
    coarse_step : float
        Step of the uniform part of the sampling grid [rad/s].
    pole_points : int
        Samples across each resonance (see the module docstring).

    Returns
    -------
    SeatPeaks
        An immutable mapping seat name (driver, p1, p2) to :class:`SeatPeak`
        (``amplitude_m``, ``omega_rad_s``), stating the band, speed and road amplitude;
        ``.as_json()``, ``.to_frame()``, ``.plot()`` (:mod:`busctrl.design.peaks`).

    Raises
    ------
    ParameterError
        For a vehicle without the seats driver, p1 and p2, a bad band or step.

    Examples
    --------
    >>> from busctrl import Bus, peak_seat_amplitude
    >>> peaks = peak_seat_amplitude(Bus().undamped())  # the undamped model, no absorbers, 0-30 rad/s
    >>> round(peaks["p1"].omega_rad_s, 2)
    7.88
    """

    b = as_bus(bus)
    v = paper_vehicle(b.vehicle)
    lo_hi = _check_band(band)
    if isinstance(coarse_step, bool) or not (isinstance(coarse_step, (int, float, np.floating))
                                             and np.isfinite(coarse_step) and coarse_step > 0):
        raise ParameterError(f"coarse_step = {coarse_step!r} rad/s: must be a positive finite number")
    check_memory(f"coarse_step = {coarse_step!r} rad/s over band {lo_hi} rad/s", (lo_hi[1] - lo_hi[0]) / coarse_step,
                 BYTES_PER_FREQUENCY, hint="a step of 0.05 rad/s (the default) suffices: every resonance gets its "
                 "own points")
    if (isinstance(pole_points, bool) or not isinstance(pole_points, (int, np.integer))
            or not 1 <= pole_points <= 10_000):
        raise ParameterError(f"pole_points = {pole_points!r}: must be a whole number from 1 to 10000")
    _check_harmonic_road(speed, amplitude)
    absorbers = dict(b.absorbers)
    check_design_vehicle(b)
    resp = _SeatResponse(v, absorbers, b.suspension_damping, speed, amplitude)
    amp, w = _peaks(resp, lo_hi, coarse_step, pole_points)
    return SeatPeaks({s: SeatPeak(float(amp[i]), float(w[i])) for i, s in enumerate(PAPER_SEATS)}, band_rad_s=lo_hi,
                     speed_m_s=speed, road_amplitude_m=amplitude, suspension_damping=b.suspension_damping)


def _peak_array(v: Vehicle, absorbers: dict[str, Absorber], band, speed, amplitude,
                coarse_step: float = 0.05, pole_points: int = 17, suspension_damping: bool = False) -> np.ndarray:
    return _peaks(_SeatResponse(v, absorbers, suspension_damping, speed, amplitude), band, coarse_step,
                  pole_points)[0]


@dataclass(frozen=True)
class PaperDesignResult:
    """Outcome of :func:`paper_optimization`: the data of Figs 8 and 9 and the optimum.

    Attributes
    ----------
    absorbers : dict of str to Absorber
        The reproduced optimum, keyed by seat.
    paper : dict of str to Absorber
        The paper's eq. 24, for comparison.
    stiffness_grid : ndarray, shape (n_k,)
        Swept stiffness [N/m].
    stiffness_sweep : dict of str to ndarray, shape (n_k,)
        Largest displacement amplitude of each seat at each stiffness [m] (Fig. 8).
    mass_grid : ndarray, shape (n_m,)
        Swept mass [kg].
    mass_sweep : dict of str to ndarray, shape (n_m,)
        Largest displacement amplitude of each seat at each mass [m] (Fig. 9).
    initial_mass : float
        Mass during the stiffness sweep [kg].
    damping : float
        Absorber damping throughout [N·s/m].
    band : (float, float)
        Optimisation band [rad/s].
    protocol : str
        ``"simultaneous"`` or ``"in_turn"`` (module docstring).
    resolution_check : float
        Largest relative change of the optimum designs' peaks when the sampling is
        made twice as fine (module docstring); should be far below 1e-3.
    extra : dict
        Protocol details: ``"simultaneous_stiffness"`` (the stage-1 simultaneous optimum,
        the in-turn protocol's start), ``"stiffness_passes"``, ``"mass_passes"``.
    """

    absorbers: dict[str, Absorber]
    paper: dict[str, Absorber]
    stiffness_grid: np.ndarray
    stiffness_sweep: dict[str, np.ndarray]
    mass_grid: np.ndarray
    mass_sweep: dict[str, np.ndarray]
    initial_mass: float
    damping: float
    band: tuple[float, float]
    protocol: str
    resolution_check: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def optimum_stiffness(self) -> dict[str, float]:
        """Optimum stiffness per seat [N/m]."""
        return {s: a.stiffness for s, a in self.absorbers.items()}

    @property
    def optimum_mass(self) -> dict[str, float]:
        """Optimum mass per seat [kg]."""
        return {s: a.mass for s, a in self.absorbers.items()}

    def table(self) -> str:
        """Plain-text comparison of the reproduced optimum with eq. 24."""
        lines = [f"{'seat':<7} {'m [kg]':>8} {'paper':>7} {'k [N/m]':>9} {'paper':>7} {'c [N·s/m]':>10} {'paper':>7}"]
        for s in PAPER_SEATS:
            a, b = self.absorbers[s], self.paper[s]
            lines.append(f"{s:<7} {a.mass:>8.1f} {b.mass:>7.1f} {a.stiffness:>9.0f} {b.stiffness:>7.0f} "
                         f"{a.damping:>10.1f} {b.damping:>7.1f}")
        return "\n".join(lines)


def _grid(values: Sequence[float] | np.ndarray, name: str, unit: str) -> np.ndarray:
    g = np.asarray(values, dtype=float)
    if g.ndim != 1 or g.size < 2 or not np.all(np.isfinite(g)) or np.any(g <= 0) or np.any(np.diff(g) <= 0):
        raise ParameterError(f"{name}: expected >= 2 increasing positive finite values [{unit}], got {values!r}")
    return g


def paper_optimization(
    bus: BusLike = None,
    *,
    initial_mass: float = 10.0,
    damping: float = 10.0,
    stiffness_grid: Sequence[float] | np.ndarray = DEFAULT_STIFFNESS_GRID,
    mass_grid: Sequence[float] | np.ndarray = DEFAULT_MASS_GRID,
    band: Sequence[float] = PAPER_BAND_RAD_S,
    protocol: str = "in_turn",
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
    progress: Callable[[int], None] | None = None,
) -> PaperDesignResult:
    """Run the paper's one-parameter-at-a-time absorber sweep (module docstring).

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus to design for, without absorbers, damped or not: the paper's protocol is
        ``Bus().undamped()`` (its undamped model). A vehicle is built into one; the paper's
        (damped) bus by default. It must have the seats driver, p1 and p2 (the seats the
        method designs).
    initial_mass : float
        Absorber mass during the stiffness sweep [kg] (the paper's 10 kg).
    damping : float
        Absorber damping, not optimised [N·s/m] (the paper's 10 N·s/m).
    stiffness_grid : array_like, shape (n_k,)
        Stiffness values swept [N/m], increasing.
    mass_grid : array_like, shape (n_m,)
        Mass values swept [kg], increasing.
    band : (float, float)
        Band of the peak search [rad/s].
    protocol : {"simultaneous", "in_turn"}
        How the seats are swept (module docstring).
    speed, amplitude : float
        Harmonic road: forward speed [m/s] and amplitude [m].
    progress : callable, optional
        Called with the number of designs just evaluated (e.g. ``tqdm.update``).

    Returns
    -------
    PaperDesignResult
        The optimum, the sweep data of Figs 8 and 9 and eq. 24 beside them.

    Raises
    ------
    ParameterError
        On a vehicle without the seats driver, p1 and p2, or a bad grid, band, protocol,
        mass or damping.

    Examples
    --------
    >>> from busctrl import Bus, paper_optimization
    >>> r = paper_optimization(Bus().undamped(), stiffness_grid=range(400, 701, 10), mass_grid=[9, 10, 11])
    >>> r.optimum_mass["p1"]
    10.0
    """

    b = design_bus(bus)
    p, damped = paper_vehicle(b.vehicle), b.suspension_damping
    k_grid = _grid(stiffness_grid, "stiffness_grid", "N/m")
    m_grid = _grid(mass_grid, "mass_grid", "kg")
    lo_hi = _check_band(band)
    _check_harmonic_road(speed, amplitude)
    check_design_vehicle(b)  # the model (the paper's: undamped) must still settle
    if protocol not in ("simultaneous", "in_turn"):
        raise ParameterError(f"protocol = {protocol!r}: expected 'simultaneous' or 'in_turn'")
    Absorber(initial_mass, 1.0, damping)  # validates mass [kg] and damping [N·s/m]
    tick = progress or (lambda n: None)

    def evaluate(designs: dict[str, Absorber]) -> np.ndarray:
        tick(1)
        return _peak_array(p, designs, lo_hi, speed, amplitude, suspension_damping=damped)

    def same_for_all(mass: Callable[[str], float], stiffness: Callable[[str], float]) -> dict[str, Absorber]:
        return {s: Absorber(mass(s), stiffness(s), damping) for s in PAPER_SEATS}

    def sweep_in_turn(values: np.ndarray, design: Callable[[str, float], dict[str, Absorber]],
                      current: dict[str, float]) -> tuple[np.ndarray, int]:
        """Gauss-Seidel passes over the seats until no seat's optimum moves."""
        curves = np.empty((3, values.size))
        for n_pass in range(1, _MAX_PASSES + 1):
            moved = False
            for i, seat in enumerate(PAPER_SEATS):
                curves[i] = [evaluate(design(seat, v))[i] for v in values]
                best = float(values[int(np.argmin(curves[i]))])
                moved |= best != current[seat]
                current[seat] = best
            if not moved:
                return curves, n_pass
        raise RuntimeError(f"in-turn sweep did not settle in {_MAX_PASSES} passes: {current}")  # pragma: no cover

    # stage 1: stiffness; all three absorbers share k (simultaneous sweep)
    k_sweep = np.array([evaluate(same_for_all(lambda s: initial_mass, lambda s, k=k: k)) for k in k_grid]).T
    k_opt = {s: float(k_grid[np.argmin(k_sweep[i])]) for i, s in enumerate(PAPER_SEATS)}
    m_opt = {s: float(initial_mass) for s in PAPER_SEATS}
    extra: dict[str, Any] = {"simultaneous_stiffness": dict(k_opt)}
    if protocol == "in_turn":  # each seat's k swept with the others at their current optimum
        k_sweep, extra["stiffness_passes"] = sweep_in_turn(
            k_grid, lambda seat, k: {**same_for_all(m_opt.get, k_opt.get), seat: Absorber(initial_mass, k, damping)},
            k_opt)
    # stage 2: mass, each seat at its own stiffness
    if protocol == "simultaneous":
        m_sweep = np.array([evaluate(same_for_all(lambda s, m=m: m, k_opt.get)) for m in m_grid]).T
        m_opt = {s: float(m_grid[np.argmin(m_sweep[i])]) for i, s in enumerate(PAPER_SEATS)}
    else:
        m_sweep, extra["mass_passes"] = sweep_in_turn(
            m_grid, lambda seat, m: {**same_for_all(m_opt.get, k_opt.get), seat: Absorber(m, k_opt[seat], damping)},
            m_opt)
    optimum = same_for_all(m_opt.get, k_opt.get)
    fine = _peak_array(p, optimum, lo_hi, speed, amplitude, coarse_step=0.025, pole_points=33,
                       suspension_damping=damped)
    base = _peak_array(p, optimum, lo_hi, speed, amplitude, suspension_damping=damped)
    return PaperDesignResult(
        absorbers=optimum,
        paper=dict(PAPER_ABSORBERS),
        stiffness_grid=k_grid,
        stiffness_sweep={s: k_sweep[i] for i, s in enumerate(PAPER_SEATS)},
        mass_grid=m_grid,
        mass_sweep={s: m_sweep[i] for i, s in enumerate(PAPER_SEATS)},
        initial_mass=float(initial_mass),
        damping=float(damping),
        band=lo_hi,
        protocol=protocol,
        resolution_check=float(np.max(np.abs(fine - base) / base)),
        extra=extra,
    )
