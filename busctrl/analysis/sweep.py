"""Comfort across speeds, roads, load cases and parameter uncertainty (``busctrl sweep``).

A ride engineer never signs off one operating point. :func:`comfort_sweep` evaluates every
seat of a vehicle on the grid

    samples × loads × speeds × roads

and returns a tidy :class:`pandas.DataFrame` (one row per point and seat) inside a
:class:`SweepResult`, with the four seat statistics of :func:`busctrl.seat_rms`
(``weighted_acceleration_rms_m_s2``, ``acceleration_rms_m_s2``, ``displacement_rms_m``,
``travel_rms_m``) and the value of every varied parameter under its path.

Samples. ``vary`` maps parameter paths (:meth:`busctrl.Vehicle.expand_path`, so
``seats.*.damping`` varies every seat's damping, each independently) to a fraction
``0 < f < 1``; each parameter is drawn uniformly within ``nominal·(1 ± f)`` by a seeded
Latin hypercube (:class:`scipy.stats.qmc.LatinHypercube`) of ``samples`` points. Sample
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
base point by exact algebra. The one-sided PSD sums the two independent tracks and is
integrated by that quadrature (the trapezoidal rule); the cost per point grows about
linearly with the seats reported. The tests check the result
against :func:`busctrl.seat_rms` (which refines its grid until converged to 0.1 %) and
against a twice finer grid.

Where it runs. ``executor="serial"`` (in this process), ``"local"`` (worker processes,
:class:`concurrent.futures.ProcessPoolExecutor`), ``"dask"`` (a
:class:`dask.distributed.LocalCluster`) or ``"dask://HOST:PORT"`` (a running Dask
scheduler; busctrl must be installed on its workers). Points are sent in batches, and each
point's arithmetic does not depend on which batch it is in (every array has the same
shape whatever else the batch holds; BLAS runs single-threaded), so the results agree to
round-off (the tests ask for 1e-12) whichever executor runs them and however they are
split.
"""

from __future__ import annotations

import importlib.util
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from busctrl.analysis.bodyseat import STATISTICS, BodyToSeat
from busctrl.analysis.quadrature import Quadrature
from busctrl.errors import ParameterError
from busctrl.metrics import ACCELERATION_RMS, DISPLACEMENT_RMS, TRAVEL_RMS, WEIGHTED_ACCELERATION_RMS
from busctrl.model.matrices import assemble
from busctrl.model.parameters import Absorber
from busctrl.model.vehicle import Vehicle, as_vehicle

__all__ = [
    "ROADS",
    "LOADS",
    "DEFAULT_DENSITY",
    "SweepResult",
    "SweepInterrupted",
    "comfort_sweep",
    "parse_vary",
    "sweep_samples",
    "make_sweep_road",
    "write_table",
]

#: Road names: the paper's road and the ISO 8608 classes.
ROADS: tuple[str, ...] = ("johannesson", *(f"iso-{c}" for c in "ABCDEFGH"))
#: Load cases (:meth:`busctrl.Vehicle.with_load`).
LOADS: tuple[str, ...] = ("full", "empty")
#: Grid density of :func:`busctrl.analysis.quadrature.frequency_grid` used for every vehicle sample.
DEFAULT_DENSITY: int = 4

_KEY_COLUMNS = ("speed_kmh", "road", "load", "sample", "seat")


# --- input checking -----------------------------------------------------------------------
def make_sweep_road(name: str, speed: float, *, what: str = "roads") -> Any:
    """The road called ``name`` (``johannesson`` or ``iso-A`` .. ``iso-H``) at ``speed`` [m/s]."""
    from busctrl.road.profiles import iso8608_road, paper_road

    if name == "johannesson":
        return paper_road(speed)
    if isinstance(name, str) and name.lower().startswith("iso-") and name[4:].upper() in "ABCDEFGH" \
            and len(name) == 5:
        return iso8608_road(name[4:].upper(), speed)
    raise ParameterError(f"{what} = {name!r}: unknown road; expected one of {', '.join(ROADS)}")


def _canonical_road(name: Any, what: str) -> str:
    if not isinstance(name, str):
        raise ParameterError(f"{what} = {name!r}: expected a road name, one of {', '.join(ROADS)}")
    key = name.strip()
    if key.lower().startswith("iso-") and len(key) == 5:
        key = "iso-" + key[4:].upper()
    if key not in ROADS:
        raise ParameterError(f"{what} = {name!r}: unknown road; expected one of {', '.join(ROADS)}")
    return key


def _check_speeds(speeds_kmh: Any, what: str) -> tuple[float, ...]:
    values = [speeds_kmh] if isinstance(speeds_kmh, (int, float)) else list(speeds_kmh)
    if not values:
        raise ParameterError(f"{what}: give at least one speed [km/h]")
    out = []
    for s in values:
        try:
            v = float(s)
        except (TypeError, ValueError):
            v = math.nan
        if isinstance(s, bool) or not (math.isfinite(v) and v > 0):
            raise ParameterError(f"{what} = {s!r} km/h: a speed must be a positive finite number")
        out.append(v)
    if len(set(out)) != len(out):
        raise ParameterError(f"{what}: a speed is given twice ({values})")
    return tuple(out)


def _check_names(values: Any, what: str, canon: Callable[[Any, str], str]) -> tuple[str, ...]:
    items = [values] if isinstance(values, str) else list(values)
    if not items:
        raise ParameterError(f"{what}: give at least one")
    out = [canon(v, what) for v in items]
    if len(set(out)) != len(out):
        raise ParameterError(f"{what}: {out} names one twice")
    return tuple(out)


def _canonical_load(name: Any, what: str) -> str:
    if name not in LOADS:
        raise ParameterError(f"{what} = {name!r}: unknown load case; expected one of {', '.join(LOADS)}")
    return str(name)


def parse_vary(vary: str | Mapping[str, float] | None, vehicle: Vehicle, *, what: str = "vary"
               ) -> dict[str, float]:
    """Expand ``vary`` to ``{path: fraction}`` for every matching parameter of ``vehicle``.

    Parameters
    ----------
    vary : str or mapping of str to float or None
        ``"body.mass=0.1,seats.*.damping=0.3"`` or ``{"body.mass": 0.1, ...}``; patterns as
        :meth:`busctrl.Vehicle.expand_path`. Each fraction ``f`` (``0 < f < 1``) varies the
        parameter uniformly within ``nominal·(1 ± f)``.
    vehicle : Vehicle
    what : str
        The argument's name in error messages.

    Returns
    -------
    dict of str to float
        In the order given (patterns expanded in the vehicle's order).

    Raises
    ------
    ParameterError
        For a malformed item, a path that names no parameter (with the closest ones), a
        fraction outside (0, 1), or a parameter named twice.
    """
    if vary is None:
        return {}
    if isinstance(vary, str):
        items: list[tuple[str, Any]] = []
        for part in (p.strip() for p in vary.split(",")):
            if not part:
                continue
            if part.count("=") != 1:
                raise ParameterError(f"{what} {part!r}: expected PATH=FRACTION, e.g. body.mass=0.1")
            path, text = (s.strip() for s in part.split("="))
            try:
                number: Any = float(text)
            except ValueError:
                raise ParameterError(f"{what} {part!r}: the fraction {text!r} is not a number") from None
            items.append((path, number))
    elif isinstance(vary, Mapping):
        items = list(vary.items())
    else:
        raise ParameterError(f"{what} = {vary!r}: expected 'PATH=FRACTION,...' or a mapping of path to fraction")
    out: dict[str, float] = {}
    for pattern, fraction in items:
        try:
            paths = vehicle.expand_path(pattern)
        except ParameterError as exc:
            raise ParameterError(f"{what}: {exc}") from None
        try:
            f = float(fraction)
        except (TypeError, ValueError):
            f = math.nan
        if isinstance(fraction, bool) or not (math.isfinite(f) and 0.0 < f < 1.0):
            raise ParameterError(f"{what} {pattern}={fraction!r}: the fraction must lie between 0 and 1 "
                                 "(exclusive); 0.1 means ±10 % of the nominal value")
        for p in paths:
            if p in out:
                raise ParameterError(f"{what}: parameter {p!r} is varied twice")
            out[p] = f
    return out


def _check_count(value: Any, what: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ParameterError(f"{what} = {value!r}: expected a whole number >= {minimum}")
    return int(value)


def sweep_samples(vehicle: Vehicle, vary: Mapping[str, float], samples: int, seed: int) -> np.ndarray:
    """The parameter values of every sample: row 0 nominal, rows 1..N the Latin-hypercube draws.

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle.
    vary : mapping of str to float
        ``{path: fraction}`` (:func:`parse_vary`).
    samples : int
        ``N`` >= 0.
    seed : int
        Seed of :class:`scipy.stats.qmc.LatinHypercube`.

    Returns
    -------
    ndarray, shape (N + 1, len(vary))
        Values in SI units, columns in the order of ``vary``.
    """
    from scipy.stats import qmc

    paths = list(vary)
    nominal = np.array([vehicle.value(p) for p in paths], dtype=float)
    fractions = np.array([vary[p] for p in paths], dtype=float)
    values = np.empty((samples + 1, len(paths)))
    values[0] = nominal
    if samples and paths:
        u = qmc.LatinHypercube(d=len(paths), seed=seed).random(samples)  # [0, 1)
        values[1:] = nominal * (1.0 + fractions * (2.0 * u - 1.0))
    elif samples:
        values[1:] = nominal
    return values


# --- the evaluation engine (runs in the workers) ------------------------------------------------
class _VehicleModel:
    """One vehicle's body-to-seat engine on its grid, reused for every speed and road."""

    def __init__(self, vehicle: Vehicle, absorbers: Mapping[str, Absorber], seats: Sequence[str],
                 band_hz: tuple[float, float], density: int) -> None:
        sys = assemble(vehicle, absorbers).state_space()
        self.quadrature = Quadrature.resolving(sys, band_hz, density=density)
        self.engine = BodyToSeat(sys, vehicle, absorbers, seats, self.quadrature.f_hz)

    def statistics(self, speed: float, road: Any) -> np.ndarray:
        """The four statistics of every seat, shape (n_seats, 4) [m/s², m/s², m, m]."""
        psd = np.asarray(road.psd(self.quadrature.f_hz), dtype=float)
        variance = self.quadrature.integrate(self.engine.seat_psd(speed) * psd)  # (4, n_seats)
        return np.sqrt(np.maximum(variance, 0.0)).T


@dataclass(frozen=True)
class _Context:
    """What every batch needs: the nominal vehicle, absorbers, seats, varied paths, grid density."""

    vehicle: Vehicle
    absorbers: dict[str, Absorber]
    seats: tuple[str, ...]
    paths: tuple[str, ...]
    density: int


# A point: (index, sample, values of the varied paths, load, speed [km/h], road name)
_Point = tuple[int, int, tuple[float, ...], str, float, str]


def _sample_vehicle(ctx: _Context, values: Sequence[float], load: str) -> Vehicle:
    v = ctx.vehicle.with_values(dict(zip(ctx.paths, values))) if ctx.paths else ctx.vehicle
    return v.with_load(load)


def _run_batch(ctx: _Context, points: Sequence[_Point]) -> list[tuple[int, np.ndarray]]:
    """Evaluate a batch of points; every point's arithmetic is independent of the others."""
    from threadpoolctl import threadpool_limits

    out: list[tuple[int, np.ndarray]] = []
    with threadpool_limits(limits=1):
        key, model = None, None
        for index, sample, values, load, speed_kmh, road_name in points:
            speed = speed_kmh / 3.6
            road = make_sweep_road(road_name, speed)
            band = (float(road.band_hz[0]), float(road.band_hz[1]))
            if (sample, load, band) != key:
                key = (sample, load, band)
                model = _VehicleModel(_sample_vehicle(ctx, values, load), ctx.absorbers, ctx.seats, band,
                                    ctx.density)
            out.append((index, model.statistics(speed, road)))  # type: ignore[union-attr]
    return out


def _ignore_sigint() -> None:  # worker initializer: Ctrl-C is handled by the parent only
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


# --- executors ----------------------------------------------------------------------------------
class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`comfort_sweep`; ``.result`` holds the points finished so far."""

    def __init__(self, result: SweepResult) -> None:
        super().__init__(f"sweep interrupted after {result.n_points_done} of {result.n_points} points")
        self.result = result


def _check_executor(executor: str, what: str = "executor") -> str:
    if executor in ("serial", "local", "dask") or (isinstance(executor, str) and executor.startswith("dask://")):
        if executor.startswith("dask") and importlib.util.find_spec("distributed") is None:
            raise ParameterError(f"{what} = {executor!r}: Dask is not installed; install the optional extra "
                                 "with: pip install 'busctrl[distributed]'")
        if executor.startswith("dask://") and not _valid_address(executor):
            raise ParameterError(f"{what} = {executor!r}: expected dask://HOST:PORT")
        return executor
    raise ParameterError(f"{what} = {executor!r}: expected local, dask, dask://HOST:PORT or serial")


def _valid_address(address: str) -> bool:
    host, _, port = address.removeprefix("dask://").rpartition(":")
    return bool(host) and port.isdigit() and 0 < int(port) < 65536


def _run_serial(ctx: _Context, batches: list[list[_Point]], done: Callable[[list], None]) -> None:
    for batch in batches:
        done(_run_batch(ctx, batch))


def _run_local(ctx: _Context, batches: list[list[_Point]], done: Callable[[list], None], workers: int) -> None:
    import concurrent.futures as cf

    pool = cf.ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)
    futures = [pool.submit(_run_batch, ctx, b) for b in batches]
    try:
        for fut in cf.as_completed(futures):
            done(fut.result())
    except BaseException:
        for fut in futures:
            fut.cancel()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _dask_client(executor: str, workers: int, timeout_s: float) -> tuple[Any, Any]:
    from distributed import Client, LocalCluster

    if executor == "dask":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), cluster
    address = executor.removeprefix("dask://")
    try:
        client = Client(address, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError) as exc:
        raise ParameterError(f"--executor {executor}: no Dask scheduler answers at {address} within "
                             f"{timeout_s:g} s ({type(exc).__name__})") from None
    return client, None


def _run_dask(ctx: _Context, batches: list[list[_Point]], done: Callable[[list], None], executor: str,
              workers: int, timeout_s: float) -> None:
    from distributed import as_completed

    client, cluster = _dask_client(executor, workers, timeout_s)
    futures: list[Any] = []
    try:
        ctx_future = client.scatter(ctx, broadcast=True)
        futures = client.map(_run_batch, [ctx_future] * len(batches), batches, pure=False)
        for fut in as_completed(futures):
            done(fut.result())
    except BaseException:
        if futures:
            client.cancel(futures)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# --- the result ---------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """Result of :func:`comfort_sweep`: the tidy table and what produced it.

    Attributes
    ----------
    rows : pandas.DataFrame
        One row per point and seat: ``speed_kmh`` [km/h], ``road``, ``load``, ``sample``
        (0 the nominal vehicle), ``seat``, the four :data:`STATISTICS` [m/s², m/s², m, m],
        then one column per varied parameter, named by its path [SI]. Rows in point order
        (samples, loads, speeds, roads), seats in vehicle order.
    vehicle : Vehicle
        The nominal vehicle (full load).
    absorbers : dict of str to Absorber
    seats : tuple of str
    speeds_kmh : tuple of float
    roads, loads : tuple of str
    vary : dict of str to float
        Varied path to its fraction.
    samples, seed : int
    n_points : int
        Points of the whole grid (samples + 1 nominal) × loads × speeds × roads.
    n_points_done : int
        Points in ``rows`` (fewer than ``n_points`` after an interruption).
    """

    rows: Any
    vehicle: Vehicle
    absorbers: dict[str, Absorber]
    seats: tuple[str, ...]
    speeds_kmh: tuple[float, ...]
    roads: tuple[str, ...]
    loads: tuple[str, ...]
    vary: dict[str, float]
    samples: int
    seed: int
    n_points: int
    n_points_done: int
    density: int = field(default=DEFAULT_DENSITY)

    @property
    def complete(self) -> bool:
        """Whether every point of the grid was evaluated."""
        return self.n_points_done == self.n_points

    def _population(self) -> Any:
        """The rows the statistics describe: the sampled vehicles, or the nominal one if none."""
        df = self.rows
        return df[df["sample"] > 0] if self.samples > 0 and (df["sample"] > 0).any() else df

    def summary(self) -> dict[str, dict[str, dict[str, Any]]]:
        """Per seat and statistic: mean, standard deviation, 5th/50th/95th percentile and the worst point.

        Over every speed, road and load of the sampled vehicles (samples 1..N; the nominal
        vehicle when ``samples`` is 0). ``std`` is the sample standard deviation
        (``ddof=1``; 0 for one value); percentiles interpolate linearly; ``worst`` is the row
        with the largest value (its point keys and varied parameters).
        """
        df = self._population()
        out: dict[str, dict[str, dict[str, Any]]] = {}
        params = list(self.vary)
        for seat in self.seats:
            part = df[df["seat"] == seat]
            if part.empty:
                continue
            out[seat] = {}
            for stat in STATISTICS:
                x = part[stat].to_numpy(dtype=float)
                i = int(np.argmax(x))
                worst_row = part.iloc[i]
                worst = {"value": float(x[i]), "speed_kmh": float(worst_row["speed_kmh"]),
                         "road": str(worst_row["road"]), "load": str(worst_row["load"]),
                         "sample": int(worst_row["sample"])}
                worst.update({p: float(worst_row[p]) for p in params})
                p5, p50, p95 = np.percentile(x, [5.0, 50.0, 95.0])
                out[seat][stat] = {"mean": float(x.mean()), "std": float(x.std(ddof=1)) if x.size > 1 else 0.0,
                                   "p5": float(p5), "p50": float(p50), "p95": float(p95), "n": int(x.size),
                                   "worst": worst}
        return out

    def as_json(self) -> dict[str, Any]:
        """``{"rows": [...], "summary": {...}}``, what ``busctrl sweep --json`` prints."""
        rows = [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()}
                for r in self.rows.to_dict(orient="records")]
        return {"rows": rows, "summary": self.summary()}

    def to_file(self, path: str | os.PathLike[str]) -> None:
        """Write :attr:`rows` to ``FILE.parquet`` or ``FILE.csv``, atomically (see :func:`write_table`)."""
        write_table(self.rows, path)

    def parameter_correlations(self, statistic: str = WEIGHTED_ACCELERATION_RMS) -> Any:
        """Correlation of each varied parameter with each seat's ``statistic``, strongest first.

        Pearson correlation over the samples 1..N within each (speed, road, load), averaged
        over those groups (so that the spread from speed and road does not dilute it).

        Returns
        -------
        pandas.DataFrame
            Index: parameter paths, sorted by the mean absolute correlation over seats;
            columns: seats. Empty without varied parameters or with fewer than 3 samples.
        """
        import pandas as pd

        if statistic not in STATISTICS:
            raise ParameterError(f"statistic = {statistic!r}: expected one of {list(STATISTICS)}")
        params = list(self.vary)
        df = self.rows[self.rows["sample"] > 0]
        if not params or df["sample"].nunique() < 3:
            return pd.DataFrame(index=pd.Index([], name="parameter"), columns=list(self.seats), dtype=float)
        table = {}
        for seat in self.seats:
            part = df[df["seat"] == seat]
            groups = [g for _, g in part.groupby(["speed_kmh", "road", "load"], sort=False)]
            corr = []
            for g in groups:
                y = g[statistic].to_numpy(dtype=float)
                row = []
                for p in params:
                    x = g[p].to_numpy(dtype=float)
                    ok = np.std(x) > 0 and np.std(y) > 0
                    row.append(float(np.corrcoef(x, y)[0, 1]) if ok else 0.0)
                corr.append(row)
            table[seat] = np.mean(np.array(corr), axis=0)
        out = pd.DataFrame(table, index=pd.Index(params, name="parameter"))
        order = out.abs().mean(axis=1).sort_values(ascending=False).index
        return out.loc[order]

    def plot(self, *, statistic: str = WEIGHTED_ACCELERATION_RMS, seats: Sequence[str] | None = None,
             max_seats: int = 6, fig: Any = None) -> Any:
        """Comfort against speed per seat, one panel per road.

        The nominal vehicle as a line (solid: full, dashed: empty), the 5–95 % band of the
        samples shaded, and the lower bounds of ISO 2631-1's comfort ranges (public transport)
        marked when ``statistic`` is a_w.

        Parameters
        ----------
        statistic : str
            One of :data:`STATISTICS`.
        seats : sequence of str, optional
            Seats to draw; by default all, or the ``max_seats`` with the highest mean.
        fig : matplotlib.figure.Figure, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        from busctrl.analysis.comfort import COMFORT_REACTIONS

        if statistic not in STATISTICS:
            raise ParameterError(f"statistic = {statistic!r}: expected one of {list(STATISTICS)}")
        df = self.rows
        if seats is None:
            means = df.groupby("seat")[statistic].mean()
            chosen = [s for s in self.seats if s in means.index]
            if len(chosen) > max_seats:
                top = set(means.loc[chosen].sort_values(ascending=False).index[:max_seats])
                chosen = [s for s in chosen if s in top]
        else:
            chosen = list(self.vehicle.check_seats(seats))
        roads = [r for r in self.roads if (df["road"] == r).any()]
        if fig is None:
            fig = plt.figure(figsize=(4.2 * max(1, len(roads)) + 1.5, 4.0), constrained_layout=True)
        axes = fig.subplots(1, max(1, len(roads)), sharey=True, squeeze=False)[0]
        colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        styles = {"full": "-", "empty": "--"}
        unit = "m" if statistic.endswith("_m") else "m/s²"
        label = {WEIGHTED_ACCELERATION_RMS: "a_w, Wk-weighted RMS acceleration",
                 ACCELERATION_RMS: "RMS acceleration", DISPLACEMENT_RMS: "RMS displacement",
                 TRAVEL_RMS: "RMS seat travel"}[statistic]
        top = 0.0
        for ax, road in zip(axes, roads):
            on_road = df[df["road"] == road]
            for k, seat in enumerate(chosen):
                color = colors[k % len(colors)]
                for load in self.loads:
                    part = on_road[(on_road["seat"] == seat) & (on_road["load"] == load)]
                    if part.empty:
                        continue
                    nominal = part[part["sample"] == 0].sort_values("speed_kmh")
                    ax.plot(nominal["speed_kmh"], nominal[statistic], styles.get(load, ":"), color=color,
                            marker="o", ms=3, label=f"{seat} ({load})" if len(self.loads) > 1 else seat)
                    top = max(top, float(part[statistic].max()))
                    drawn = part[part["sample"] > 0]
                    if not drawn.empty:
                        q = drawn.groupby("speed_kmh")[statistic].quantile([0.05, 0.95]).unstack()
                        ax.fill_between(q.index.to_numpy(), q[0.05].to_numpy(), q[0.95].to_numpy(),
                                        color=color, alpha=0.15, lw=0)
            ax.set_title(f"road {road}", fontsize=10)
            ax.set_xlabel("speed [km/h]")
            ax.grid(True, alpha=0.3)
        axes[0].set_ylabel(f"{label} [{unit}]")
        if statistic == WEIGHTED_ACCELERATION_RMS and top > 0:
            ylim = 1.1 * top
            for ax in axes:
                ax.set_ylim(0.0, ylim)
                for lo, _hi, text in COMFORT_REACTIONS:
                    if 0 < lo < ylim:
                        ax.axhline(lo, color="0.4", lw=0.7, ls=":")
                        ax.text(0.01, lo, f" {text} from {lo:g}", transform=ax.get_yaxis_transform(),
                                fontsize=6, va="bottom", color="0.3")
        axes[-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
        band = ", 5–95 % of the samples shaded" if self.samples > 0 else ""
        fig.suptitle(f"{self.vehicle.name}: comfort against speed (nominal vehicle{band})", fontsize=10)
        return fig


def write_table(df: Any, path: str | os.PathLike[str], *, what: str = "out") -> None:
    """Write a DataFrame to ``FILE.parquet`` (pyarrow) or ``FILE.csv``, atomically.

    The table goes to a temporary file in the same folder, which is then renamed over
    ``path``; an error leaves nothing at ``path`` (and no temporary file).
    """
    target = check_table_path(path, what=what)
    folder = os.path.dirname(os.path.abspath(target))
    suffix = os.path.splitext(target)[1].lower()
    fd, tmp = tempfile.mkstemp(prefix=".sweep-", suffix=suffix, dir=folder)
    os.close(fd)
    try:
        if suffix == ".csv":
            df.to_csv(tmp, index=False)
        else:
            df.to_parquet(tmp, index=False, engine="pyarrow")
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def check_table_path(path: str | os.PathLike[str], *, what: str = "out") -> str:
    """Refuse an output path that is a folder, lies in a missing folder, or is not .parquet/.csv."""
    text = os.fspath(path)
    if text.endswith(os.sep) or os.path.isdir(text):
        raise ParameterError(f"{what} {text!r}: is a folder; give a file name such as "
                             f"{os.path.join(text, 'sweep.parquet')}")
    if os.path.splitext(text)[1].lower() not in (".parquet", ".csv"):
        raise ParameterError(f"{what} {text!r}: expected a file name ending in .parquet or .csv")
    folder = os.path.dirname(os.path.abspath(text))
    if not os.path.isdir(folder):
        raise ParameterError(f"{what} {text!r}: the folder {folder} does not exist")
    return text


# --- the sweep ---------------------------------------------------------------------------------
def comfort_sweep(
    vehicle: Vehicle | Any = None,
    absorbers: Mapping[str, Absorber] | None = None,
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
    vehicle : Vehicle, optional
        The nominal vehicle (the paper's bus by default; anything
        :func:`busctrl.model.vehicle.as_vehicle` accepts).
    absorbers : mapping of seat name to Absorber, optional
        Seat absorbers, the same for every point.
    seats : iterable of str, optional
        Seats to report (all by default); every seat of the vehicle is in the model.
    speeds_kmh : sequence of float
        Forward speeds [km/h], > 0.
    roads : sequence of str
        Road names (:data:`ROADS`): ``johannesson`` (the paper's) and ``iso-A`` .. ``iso-H``.
    loads : sequence of str
        Load cases (:data:`LOADS`).
    vary : str or mapping, optional
        Parameters to vary and their fractions (:func:`parse_vary`).
    samples : int
        Latin-hypercube samples ``N`` >= 0, in addition to the nominal vehicle (sample 0).
    seed : int
        Seed of the samples.
    executor : {"local", "serial", "dask"} or "dask://HOST:PORT"
        Where the points are evaluated (see the module notes). ``"local"`` with one worker,
        or with a single batch, runs in this process.
    workers : int, optional
        Worker processes for ``"local"`` and ``"dask"`` (default: the number of CPUs).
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
    >>> from busctrl.analysis.sweep import comfort_sweep
    >>> r = comfort_sweep(speeds_kmh=[60, 90], roads=["iso-B"], executor="serial")
    >>> r.rows[["speed_kmh", "seat"]].shape
    (6, 2)
    """
    import pandas as pd

    v = as_vehicle(vehicle)
    fitted = v.check_absorbers(absorbers)
    chosen = v.check_seats(None if seats is None else list(seats))
    speeds = _check_speeds(speeds_kmh, "speeds_kmh")
    road_names = _check_names(roads, "roads", _canonical_road)
    load_names = _check_names(loads, "loads", _canonical_load)
    varied = parse_vary(vary, v)
    n_samples = _check_count(samples, "samples", 0)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed = {seed!r}: expected a whole number >= 0")
    executor = _check_executor(executor)
    n_workers = (os.cpu_count() or 1) if workers is None else _check_count(workers, "workers", 1)
    density = _check_count(density, "density", 1)
    if batch_size is not None:
        batch_size = _check_count(batch_size, "batch_size", 1)
    values = sweep_samples(v, varied, n_samples, int(seed))
    # every sampled vehicle must be valid in every load case: check before computing anything
    ctx = _Context(v, fitted, chosen, tuple(varied), density)
    for i in range(values.shape[0]):
        for load in load_names:
            try:
                _sample_vehicle(ctx, values[i], load)
            except ParameterError as exc:
                raise ParameterError(f"vary: sample {i} is not a valid vehicle ({exc})") from None

    points: list[_Point] = []
    for i in range(values.shape[0]):
        vals = tuple(float(x) for x in values[i])
        for load in load_names:
            for s in speeds:
                for road in road_names:
                    points.append((len(points), i, vals, load, s, road))
    n_points = len(points)
    if batch_size is None:  # whole vehicles per batch (one modal decomposition each), ~4 batches per worker
        group = len(speeds) * len(road_names)
        batch_size = group * max(1, min(500 // group, math.ceil(n_points / (4 * n_workers * group))))
    batches = [points[k:k + batch_size] for k in range(0, n_points, batch_size)]

    stats = np.full((n_points, len(chosen), 4), np.nan)
    finished = np.zeros(n_points, dtype=bool)
    bar = None
    if progress is None or progress:
        from tqdm.auto import tqdm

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
        if executor == "serial" or (executor == "local" and (n_workers == 1 or len(batches) == 1)):
            _run_serial(ctx, batches, done)
        elif executor == "local":
            _run_local(ctx, batches, done, min(n_workers, len(batches)))
        else:
            _run_dask(ctx, batches, done, executor, n_workers, timeout_s)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()

    keep = np.flatnonzero(finished)
    n_seat = len(chosen)
    columns: dict[str, Any] = {
        "speed_kmh": np.repeat(np.array([points[i][4] for i in keep], dtype=float), n_seat),
        "road": np.repeat([points[i][5] for i in keep], n_seat).astype(object),
        "load": np.repeat([points[i][3] for i in keep], n_seat).astype(object),
        "sample": np.repeat([points[i][1] for i in keep], n_seat).astype(np.int64),
        "seat": np.tile(np.array(chosen, dtype=object), keep.size),
    }
    flat = stats[keep].reshape(-1, 4)
    for k, name in enumerate(STATISTICS):
        columns[name] = flat[:, k]
    sample_of = np.repeat([points[i][1] for i in keep], n_seat).astype(int)
    for j, path in enumerate(varied):
        columns[path] = values[sample_of, j]
    rows = pd.DataFrame(columns)
    result = SweepResult(rows=rows, vehicle=v, absorbers=fitted, seats=chosen, speeds_kmh=speeds,
                         roads=road_names, loads=load_names, vary=varied, samples=n_samples, seed=int(seed),
                         n_points=n_points, n_points_done=int(keep.size), density=density)
    if interrupted:
        raise SweepInterrupted(result)
    return result
