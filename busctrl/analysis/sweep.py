"""Comfort across speeds, roads, load cases and parameter uncertainty (``busctrl sweep``).

A ride engineer never signs off one operating point. :func:`comfort_sweep` evaluates every
seat of a vehicle on the grid

    samples × loads × speeds × roads

and returns a tidy :class:`pandas.DataFrame` (one row per point and seat) inside a
:class:`~busctrl.analysis.sweepresult.SweepResult`, with the four seat statistics of :func:`busctrl.seat_rms`
(``weighted_acceleration_rms_m_s2``, ``acceleration_rms_m_s2``, ``displacement_rms_m``,
``travel_rms_m``) and the value of every varied parameter under its path.

Samples. ``vary`` maps parameter paths (:meth:`busctrl.Vehicle.expand_path`, so
``seats.*.damping`` varies every seat's damping, each independently) to a fraction
``0 < f < 1``; each parameter is drawn uniformly within ``nominal·(1 ± f)`` by a seeded
Latin hypercube (:class:`scipy.stats.qmc.LatinHypercube`) of ``samples`` points
(:mod:`busctrl.analysis.sweepgrid`, which also names the roads and load cases). Sample
0 is always the nominal vehicle; samples 1..N are the draws. The sampled values are
applied to the vehicle as written, then the load case (:meth:`busctrl.Vehicle.with_load`:
``"empty"`` gives every seat with an ``empty_mass`` that mass). Every row records the
values, so ``nominal.with_values(row values).with_load(row load)`` rebuilds its vehicle;
``(seed, samples, vary)`` and the sample index determine the values too.

Method (spectral, the road's band). For each vehicle sample and load case the bus's
M, C, K are assembled directly (:func:`busctrl.model.matrices.assemble`) and diagonalised once
by the body-to-seat engine (:class:`busctrl.analysis.bodyseat.BodyToSeat`, the comfort map's
too) on one frequency grid that resolves its lightly damped poles
(:meth:`busctrl.analysis.quadrature.Quadrature.resolving` at a fixed ``density``, default 4,
i.e. two doublings finer than the first grid :func:`busctrl.analysis.quadrature.integrate_psd`
tries). That response, from every wheel's road input to the body's heave, roll and pitch,
serves every speed and road: a speed only changes the axles' delays
(:func:`busctrl.road.inputs.track_phasors`), a road only the PSD; every seat follows from its
base point by exact algebra. The one-sided PSD sums the two independent tracks (a measured
road's, from a profile file, through its track spectral matrix with the cross-spectrum,
:func:`busctrl.road.inputs.track_power`) and is integrated by that quadrature (the
trapezoidal rule); the cost per point grows about linearly with the seats reported. The tests check the result
against :func:`busctrl.seat_rms` (which refines its grid until converged to 0.1 %) and
against a twice finer grid.

Where it runs. ``executor="serial"`` (in this process), ``"local"`` (worker processes,
:class:`concurrent.futures.ProcessPoolExecutor`), ``"dask"`` (a
:class:`dask.distributed.LocalCluster`) or ``"dask://HOST:PORT"`` (a running Dask
scheduler; busctrl must be installed on its workers). Points are sent in batches, and each
point's arithmetic does not depend on which batch it is in (every array has the same
shape whatever else the batch holds; BLAS runs single-threaded), so the results agree to
round-off (the tests ask for 1e-12) whichever executor runs them and however they are
split (:mod:`busctrl.analysis.executors`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from busctrl.analysis.bodyseat import STATISTICS, BodyToSeat
from busctrl.analysis.executors import check_executor, run_batches
from busctrl.analysis.quadrature import Quadrature
from busctrl.analysis.sweepgrid import (
    DEFAULT_DENSITY,
    Point,
    check_count,
    check_loads,
    check_roads,
    check_speeds,
    grid_points,
    make_sweep_road,
    parse_vary,
    sweep_samples,
)
from busctrl.analysis.sweepresult import SweepInterrupted, SweepResult
from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.bus import Bus, BusLike, as_bus
from busctrl.model.vehicle import Vehicle
from busctrl.parallel import available_cpus, single_threaded_blas

__all__ = ["comfort_sweep"]


# --- the evaluation engine (runs in the workers) ------------------------------------------------
class _VehicleModel:
    """One vehicle's body-to-seat engine on its grid, reused for every speed and road."""

    def __init__(self, vehicle: Vehicle, absorbers: Mapping[str, Absorber], seats: Sequence[str],
                 band_hz: tuple[float, float], density: int, suspension_damping: bool = True) -> None:
        bus = Bus(vehicle, absorbers)
        sys = (bus if suspension_damping else bus.undamped()).matrices().state_space()
        self.quadrature = Quadrature.resolving(sys, band_hz, density=density)
        self.engine = BodyToSeat(sys, vehicle, absorbers, seats, self.quadrature.f_hz)

    def statistics(self, speed: float, road: Any) -> np.ndarray:
        """The four statistics of every seat, shape (n_seats, 4) [m/s², m/s², m, m]."""
        f = self.quadrature.f_hz
        if hasattr(road, "track_psd_matrix"):  # a measured road: its tracks' cross-spectrum included
            psd = self.engine.seat_psd(speed, road=road)
        else:
            psd = self.engine.seat_psd(speed) * np.asarray(road.psd(f), dtype=float)
        variance = self.quadrature.integrate(psd)  # (4, n_seats)
        return np.sqrt(np.maximum(variance, 0.0)).T


@dataclass(frozen=True)
class _Context:
    """What every batch needs: the nominal vehicle, absorbers, seats, varied paths, grid density, damping."""

    vehicle: Vehicle
    absorbers: dict[str, Absorber]
    seats: tuple[str, ...]
    paths: tuple[str, ...]
    density: int
    suspension_damping: bool = True


def _sample_vehicle(ctx: _Context, values: Sequence[float], load: str) -> Vehicle:
    v = ctx.vehicle.with_values(dict(zip(ctx.paths, values))) if ctx.paths else ctx.vehicle
    return v.with_load(load)


def _run_batch(ctx: _Context, points: Sequence[Point]) -> list[tuple[int, np.ndarray]]:
    """Evaluate a batch of points; every point's arithmetic is independent of the others."""
    out: list[tuple[int, np.ndarray]] = []
    with single_threaded_blas():
        key, model = None, None
        roads: dict[tuple[str, float], Any] = {}  # a profile file's road: read and estimated once per speed
        for index, sample, values, load, speed_kmh, road_name in points:
            speed = speed_kmh / 3.6
            if (road_name, speed) not in roads:
                roads[road_name, speed] = make_sweep_road(road_name, speed, vehicle=ctx.vehicle)
            road = roads[road_name, speed]
            band = (float(road.band_hz[0]), float(road.band_hz[1]))
            if (sample, load, band) != key:
                key = (sample, load, band)
                model = _VehicleModel(_sample_vehicle(ctx, values, load), ctx.absorbers, ctx.seats, band,
                                      ctx.density, ctx.suspension_damping)
            out.append((index, model.statistics(speed, road)))  # type: ignore[union-attr]
    return out


# --- the steps of the sweep (in this process) ---------------------------------------------------
@dataclass(frozen=True)
class _Arguments:
    """:func:`comfort_sweep`'s arguments, checked."""

    ctx: _Context
    speeds: tuple[float, ...]
    roads: tuple[str, ...]
    loads: tuple[str, ...]
    vary: dict[str, float]
    samples: int
    seed: int
    executor: str
    workers: int
    batch_size: int | None


def _check_arguments(bus: Any, seats: Iterable[str] | None,
                     speeds_kmh: Any, roads: Any, loads: Any, vary: Any, samples: Any, seed: Any, executor: Any,
                     workers: Any, batch_size: Any, density: Any) -> _Arguments:
    """Every argument checked, in the order of the signature, before anything is computed."""
    nominal = as_bus(bus)
    v, fitted = nominal.vehicle, dict(nominal.absorbers)
    if isinstance(seats, str):  # one seat's name, not its letters
        seats = [seats]
    chosen = v.check_seats(None if seats is None else list(seats))
    if not chosen:
        raise ParameterError(f"vehicle {v.name!r} has no seats: the sweep reports seat responses; add [[seats]]")
    if isinstance(speeds_kmh, (str, bytes)):  # list("85") would be the speeds 8 and 5 km/h
        raise ParameterError(f"speeds_kmh = {speeds_kmh!r}: expected a number or a sequence of numbers [km/h], "
                             "not a string")
    speeds = check_speeds(speeds_kmh, "speeds_kmh")
    road_names = check_roads(roads, "roads")
    load_names = check_loads(loads, "loads")
    varied = parse_vary(vary, v)
    n_samples = check_count(samples, "samples", 0)
    if n_samples and not varied:
        raise ParameterError(f"samples = {n_samples}: give vary (PATH=FRACTION) too; without it every sample is the "
                             "nominal vehicle and the statistics would be over identical copies")
    if varied and not n_samples:
        raise ParameterError(f"vary = {vary!r}: give samples N >= 1 too; without samples only the nominal vehicle "
                             "runs and nothing is varied")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed = {seed!r}: expected a whole number >= 0")
    executor = check_executor(executor)
    n_workers = available_cpus() if workers is None else check_count(workers, "workers", 1)
    if executor in ("local", "dask") and n_workers > available_cpus():
        warnings.warn(f"workers = {n_workers}: more than the {available_cpus()} CPUs this process may use; "
                      f"running {available_cpus()} (more worker processes than CPUs only compete for them, "
                      "each holding its own copy of the model)", UserWarning, stacklevel=4)
        n_workers = available_cpus()
    density = check_count(density, "density", 1)
    if batch_size is not None:
        batch_size = check_count(batch_size, "batch_size", 1)
    ctx = _Context(v, fitted, chosen, tuple(varied), density, nominal.suspension_damping)
    return _Arguments(ctx=ctx, speeds=speeds, roads=road_names,
                      loads=load_names, vary=varied, samples=n_samples, seed=int(seed), executor=executor,
                      workers=n_workers, batch_size=batch_size)


def _check_samples(ctx: _Context, values: np.ndarray, loads: Sequence[str]) -> None:
    """Every sampled vehicle must be valid in every load case: checked before computing anything."""
    for i in range(values.shape[0]):
        for load in loads:
            try:
                _sample_vehicle(ctx, values[i], load)
            except ParameterError as exc:
                raise ParameterError(f"vary: sample {i} is not a valid vehicle ({exc})") from None


def _batches(points: list[Point], args: _Arguments) -> list[list[Point]]:
    """The points in batches of ``args.batch_size``; by default whole vehicles, about 4 batches per worker."""
    batch_size = args.batch_size
    if batch_size is None:  # whole vehicles per batch (one modal decomposition each)
        group = len(args.speeds) * len(args.roads)
        batch_size = group * max(1, min(500 // group, math.ceil(len(points) / (4 * args.workers * group))))
    return [points[k:k + batch_size] for k in range(0, len(points), batch_size)]


def _evaluate(args: _Arguments, batches: list[list[Point]], n_points: int, progress: bool | None,
              callback: Callable[[int, int], Any] | None, timeout_s: float) -> tuple[np.ndarray, np.ndarray, bool]:
    """Run the batches; the statistics (n_points, n_seats, 4), which points finished, and whether Ctrl-C came."""
    stats = np.full((n_points, len(args.ctx.seats), 4), np.nan)
    finished = np.zeros(n_points, dtype=bool)
    bar = None
    if progress is None or progress:
        from tqdm.auto import tqdm  # start-up time: tqdm (~40 ms) only when a bar is asked for

        bar = tqdm(total=n_points, unit="point", desc="sweep", disable=None if progress is None else False)

    def done(batch_result: list[tuple[int, np.ndarray]]) -> None:
        for index, table in batch_result:
            stats[index] = table
            finished[index] = True
        if bar is not None:
            bar.update(len(batch_result))
        if callback is not None:
            callback(int(finished.sum()), n_points)

    interrupted = False
    try:
        run_batches(_run_batch, args.ctx, batches, done, executor=args.executor, workers=args.workers,
                    timeout_s=timeout_s)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    return stats, finished, interrupted


def _rows(points: list[Point], stats: np.ndarray, finished: np.ndarray, seats: Sequence[str],
          vary: Mapping[str, float], values: np.ndarray) -> Any:
    """The tidy table: one row per finished point and seat, in point order, seats in vehicle order."""
    import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a sweep has run

    keep = np.flatnonzero(finished)
    n_seat = len(seats)
    columns: dict[str, Any] = {
        "speed_kmh": np.repeat(np.array([points[i][4] for i in keep], dtype=float), n_seat),
        "road": np.repeat([points[i][5] for i in keep], n_seat).astype(object),
        "load": np.repeat([points[i][3] for i in keep], n_seat).astype(object),
        "sample": np.repeat([points[i][1] for i in keep], n_seat).astype(np.int64),
        "seat": np.tile(np.array(seats, dtype=object), keep.size),
    }
    flat = stats[keep].reshape(-1, 4)
    for k, name in enumerate(STATISTICS):
        columns[name] = flat[:, k]
    sample_of = np.repeat([points[i][1] for i in keep], n_seat).astype(int)
    for j, path in enumerate(vary):
        columns[path] = values[sample_of, j]
    return pd.DataFrame(columns)


# --- the sweep ---------------------------------------------------------------------------------
def comfort_sweep(
    bus: BusLike = None,
    *,
    seats: Iterable[str] | None = None,
    speeds_kmh: Sequence[float] | float = (40.0, 80.0, 120.0),
    roads: Sequence[str] | str = ("johannesson",),
    loads: Sequence[str] | str = ("full",),
    vary: str | Mapping[str, float] | None = None,
    samples: int = 0,
    seed: int = 0,
    executor: str = "local",
    workers: int | None = None,
    batch_size: int | None = None,
    density: int = DEFAULT_DENSITY,
    progress: bool | None = False,
    callback: Callable[[int, int], Any] | None = None,
    timeout_s: float = 3.0,
) -> SweepResult:
    """Seat comfort over speeds × roads × load cases × parameter samples (spectral method).

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The nominal bus (:class:`~busctrl.Bus`: its vehicle, and its absorbers, the same for
        every point, damped or not); a vehicle is built into one; the paper's bus by default.
    seats : iterable of str, optional
        Seats to report (all by default); every seat of the vehicle is in the model.
    speeds_kmh : sequence of float
        Forward speeds [km/h], > 0.
    roads : sequence of str
        Road names (:data:`~busctrl.analysis.sweepgrid.ROADS`): ``johannesson`` (the paper's)
        and ``iso-A`` .. ``iso-H``; or road profile files (a measured road, rebuilt at every
        speed, through its track spectral matrix; the nominal vehicle's front axle places the
        tracks on an OpenCRG surface).
    loads : sequence of str
        Load cases (:data:`~busctrl.analysis.sweepgrid.LOADS`).
    vary : str or mapping, optional
        Parameters to vary and their fractions (:func:`~busctrl.analysis.sweepgrid.parse_vary`).
    samples : int
        Latin-hypercube samples ``N`` >= 0, in addition to the nominal vehicle (sample 0).
    seed : int
        Seed of the samples.
    executor : {"local", "serial", "dask"} or "dask://HOST:PORT"
        Where the points are evaluated (see the module notes and
        :mod:`busctrl.analysis.executors`). ``"local"`` with one worker, or with a single
        batch, runs in this process.
    workers : int, optional
        Worker processes for ``"local"`` and ``"dask"`` (default: the CPUs available to this process).
    batch_size : int, optional
        Points per task (default: about four tasks per worker, at most 500 points each).
    density : int
        Grid density (:func:`busctrl.analysis.quadrature.frequency_grid`), the same for every point.
    progress : bool or None
        A tqdm progress bar on the points done (``None``: only on a terminal).
    callback : callable, optional
        ``callback(points_done, n_points)`` after each batch.
    timeout_s : float
        How long to wait for a ``dask://`` scheduler [s].

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError
        For a bad argument (naming it), before anything is computed.
    SweepInterrupted
        On Ctrl-C (a :class:`KeyboardInterrupt`); its ``.result`` holds the points done.

    Examples
    --------
    >>> from busctrl import Bus, comfort_sweep
    >>> r = comfort_sweep(Bus(), speeds_kmh=[60, 90], roads=["iso-B"], executor="serial")
    >>> r.rows[["speed_kmh", "seat"]].shape
    (6, 2)
    """
    if isinstance(timeout_s, bool) or not isinstance(timeout_s, (int, float)) or not 0 < timeout_s < math.inf:
        raise ParameterError(f"timeout_s = {timeout_s!r} s: must be a positive finite number of seconds")
    args = _check_arguments(bus, seats, speeds_kmh, roads, loads, vary, samples, seed, executor,
                            workers, batch_size, density)
    ctx = args.ctx
    values = sweep_samples(ctx.vehicle, args.vary, args.samples, args.seed)
    _check_samples(ctx, values, args.loads)
    points = grid_points(values, args.loads, args.speeds, args.roads)
    import pandas as pd  # noqa: F401  (start-up time: needed for the rows; imported now, not after a Ctrl-C)
    stats, finished, interrupted = _evaluate(args, _batches(points, args), len(points), progress, callback, timeout_s)
    result = SweepResult(rows=_rows(points, stats, finished, ctx.seats, args.vary, values), vehicle=ctx.vehicle,
                         absorbers=ctx.absorbers, seats=ctx.seats, speeds_kmh=args.speeds, roads=args.roads,
                         loads=args.loads, vary=args.vary, samples=args.samples, seed=args.seed,
                         n_points=len(points), n_points_done=int(finished.sum()), density=ctx.density)
    if interrupted:
        raise SweepInterrupted(result)
    return result
