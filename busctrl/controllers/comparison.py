"""Seat strategies compared on the same vehicle, the same roads and the same metrics.

:func:`compare_strategies` (behind ``busctrl compare``) runs named strategies
(:data:`busctrl.controllers.registry.REGISTRY`) or your own devices on one shared setting
(:mod:`busctrl.controllers.setting`) and returns a :class:`Comparison`: per seat and
strategy the Wk-weighted RMS acceleration, RMS acceleration, travel RMS, force RMS, mean
absorbed power and VDV, relative differences with a reference, plain JSON and a figure.

Two evaluations
---------------
*Covariance* (linear strategies): exact stationary statistics of the reference plant
(:mod:`busctrl.controllers.reference`: the road-driven model, shaping filter and one Padé order for
every delayed axle, twice the design order, its error against the exact delay stated) by
:func:`busctrl.analysis.covariance.output_covariance`, with the road restricted to its band (as the
synthesized roads are; frequency-limited Gramian); sampled strategies (discrete devices, the
LQR and LQG as they run) in continuous time, between the samples included
(:mod:`busctrl.controllers.intersample`), an estimator's sensor noise white.

*Simulation* (every strategy): the same synthesized roads (:func:`busctrl.road.profiles.synthesize`,
one road per seed) drive every strategy. Statistics by :func:`busctrl.analysis.simulation.seat_statistics`
(the Wk weighting applied to the whole record from rest, then the first ``settle_s`` seconds
cut), as every other simulated figure of busctrl; plus force RMS and mean power per seed,
reported as mean and spread (standard deviation over seeds); sampled devices each at their own
rate, the plant stepped at a fine internal step so that the statistics are those of the
continuous-time record. The full-state LQR reads the vehicle and Wk states exactly and the
road-model states from a Kalman estimate driven by the measured front-axle road.

Mean power ``mean_power_W = −E[force·travel_rate]`` is what the device absorbs (negative:
it injects energy).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from busctrl.controllers.evaluation import METRICS, StrategyResult
from busctrl.controllers.lqg import SensorNoise
from busctrl.controllers.lqr import LQRWeights
from busctrl.controllers.registry import StrategySpec, _run_spec, _strategy_items
from busctrl.controllers.semi_active import LAWS
from busctrl.controllers.setting import _Setting
from busctrl.errors import ParameterError
from busctrl.limits import check_memory
from busctrl.metrics import VDV, WEIGHTED_ACCELERATION_RMS
from busctrl.model.absorber import Absorber
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.parallel import single_threaded_blas
from busctrl.plain import plain
from busctrl.road.profiles import paper_road, synthesize
from busctrl.road.shaping import check_road

__all__ = ["Comparison", "compare_strategies", "BYTES_PER_COMPARISON_SAMPLE"]

#: Working memory of a comparison per time sample and road (seed) [B]: the synthesized road,
#: the batched simulations of every strategy and the kept traces (measured: about 2.1 kB for the
#: paper's bus and all default strategies; rounded up about twofold).
BYTES_PER_COMPARISON_SAMPLE: int = 4 * 1024


@dataclass
class Comparison:
    """All strategies on the same vehicle and roads."""

    seats: tuple[str, ...]
    results: dict[str, StrategyResult]
    seeds: tuple[int, ...]
    duration_s: float
    sample_rate_hz: float
    vehicle_name: str = ""
    band_hz: tuple[float, float] | None = None

    def to_frame(self) -> Any:
        """A tidy table: one row per strategy, seat, metric and method.

        Returns
        -------
        pandas.DataFrame
            Columns ``strategy``, ``seat``, ``metric`` (the JSON key names of
            :mod:`busctrl.metrics`, SI units in the name), ``value``, ``method``
            (``"covariance"`` or ``"simulation"``), ``std`` (the spread over seeds of a simulated
            value; NaN for the covariance) and ``headline`` (True for the value the table and the
            verdicts use). Unstable strategies have no rows.
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        rows = []
        for name, r in self.results.items():
            if not r.stable:
                continue
            for seat in self.seats:
                for method, src in (("covariance", (r.covariance or {}).get(seat, {})),
                                    ("simulation", r.simulation.get(seat, {}))):
                    for key, value in src.items():
                        if key.endswith("_std"):
                            continue
                        headline = (method == "covariance") == (r.linear and bool(r.covariance)) or key == VDV
                        rows.append({"strategy": name, "seat": seat, "metric": key, "value": float(value),
                                     "method": method, "std": float(src.get(key + "_std", np.nan)),
                                     "headline": bool(headline and key in (*METRICS, VDV))})
        return pd.DataFrame(rows, columns=["strategy", "seat", "metric", "value", "method", "std", "headline"])

    def reference(self) -> str | None:
        """The strategy others are compared with: ``best_passive_seat`` if run, else ``passive``."""
        for name in ("best_passive_seat", "passive"):
            if name in self.results and self.results[name].stable:
                return name
        return None

    def relative_to_reference(self, metric: str = WEIGHTED_ACCELERATION_RMS) -> dict[str, dict[str, float]]:
        """``{strategy: {seat: percent}}``: how much lower ``metric`` is than the reference's (negative: higher)."""
        ref = self.reference()
        if ref is None:
            return {}
        base = self.results[ref].metrics
        return {name: {s: 100.0 * (1.0 - r.metrics[s][metric] / base[s][metric]) for s in self.seats}
                for name, r in self.results.items() if name != ref and r.stable}

    def plot(self, *, window_s: tuple[float, float] | None = None) -> Any:
        """PSDs and time histories of each seat (:func:`busctrl.plots.comparison.plot_comparison`).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from busctrl.plots.comparison import plot_comparison  # the one upward reach: a result's plot, lazily

        return plot_comparison(self, window_s=window_s)

    def as_json(self) -> dict[str, Any]:
        """Exactly what ``busctrl compare --json`` prints (plain JSON types)."""
        strategies = {}
        for name, r in self.results.items():
            strategies[name] = {s: {k: r.metrics[s][k] for k in (*METRICS, VDV) if k in r.metrics[s]}
                                for s in self.seats} if r.stable else {"unstable": True}
        return plain({
            "vehicle": self.vehicle_name,
            "seats": list(self.seats),
            "strategies": strategies,
            "method": {n: ("covariance" if r.linear else "simulation") for n, r in self.results.items()},
            "simulation": {n: r.simulation for n, r in self.results.items()},
            "stable": {n: r.stable for n, r in self.results.items()},
            "details": {n: r.details for n, r in self.results.items()},
            "reference": self.reference(),
            "weighted_acceleration_lower_than_reference_percent": self.relative_to_reference(),
            "seeds": list(self.seeds), "duration_s": self.duration_s, "sample_rate_hz": self.sample_rate_hz,
            "band_hz": None if self.band_hz is None else list(self.band_hz),
        })


def compare_strategies(
    seats: str | Sequence[str] | None = None,
    *,
    vehicle: Vehicle | BusParameters | str | None = None,
    road: Any = None,
    strategies: Sequence[StrategySpec] | Mapping[str, StrategySpec] | StrategySpec | None = None,
    seeds: Sequence[int] = (1, 2, 3),
    duration_s: float = 16.0,
    settle_s: float = 2.0,
    sample_rate_hz: float = 1000.0,
    lqr_weights: LQRWeights | None = None,
    sensor_noise: SensorNoise | None = None,
    sensor_seats: str | Sequence[str] | None = None,
    semi_active_law: str = "skyhook",
    semi_active_on_off: bool = False,
    optimal_absorbers: Mapping[str, Absorber] | None = None,
    progress: bool = False,
) -> Comparison:
    """Evaluate strategies on a vehicle and a road; see the module docstring.

    Parameters
    ----------
    seats : str or sequence of str, optional
        Seats that get the devices / actuators and whose metrics are reported (names of
        ``vehicle``'s seats); all of them by default.
    vehicle : Vehicle, BusParameters, file or example name, optional
        :func:`busctrl.model.vehicle_io.as_vehicle`; the paper's bus by default.
    road : road object, optional
        :func:`busctrl.road.profiles.paper_road` (80 km/h) by default; any road of :mod:`busctrl.road.profiles`.
    strategies : optional
        Built-in names (:data:`REGISTRY`; default :data:`STRATEGIES`), devices, or a
        mapping ``{name: spec}`` with ``spec`` a built-in name, a
        :class:`~busctrl.controllers.devices.SeatDevice` or a continuous ``StateSpace`` /
        ``TransferFunction`` device (:func:`~busctrl.controllers.devices.as_seat_device`).
        Devices given in a list are named ``device_1``, ``device_2``, ...
    seeds : sequence of int
        One synthesized road per seed.
    duration_s, settle_s : float
        Record length and start-up time cut from the statistics [s].
    sample_rate_hz : float
        Simulation (and Kalman filter) rate [Hz]; above twice the road's upper band edge
        (100 Hz for the paper's road).
    lqr_weights, sensor_noise : optional
        LQR/LQG settings.
    sensor_seats : str or sequence of str, optional
        Seats whose sensors the LQG's Kalman filter reads; the equipped ``seats`` by default.
    semi_active_law, semi_active_on_off :
        The semi-active law (see :mod:`busctrl.controllers.semi_active`).
    optimal_absorbers : mapping, optional
        Use these instead of running the H2 optimisation.
    progress : bool
        Show a tqdm progress bar over the strategies (on a terminal).

    Returns
    -------
    Comparison

    Examples
    --------
    >>> from busctrl.controllers import compare_strategies
    >>> comp = compare_strategies(["p1"], strategies=["best_passive_seat", "lqr"], seeds=[1], duration_s=5.0)
    >>> comp.relative_to_reference()["lqr"]["p1"] > 40  # % lower Wk-weighted RMS than the best passive seat
    True
    """
    st, items = _setting_for(seats, vehicle=vehicle, road=road, strategies=strategies, seeds=seeds,
                             duration_s=duration_s, settle_s=settle_s, sample_rate_hz=sample_rate_hz,
                             lqr_weights=lqr_weights, sensor_noise=sensor_noise, sensor_seats=sensor_seats,
                             semi_active_law=semi_active_law, semi_active_on_off=semi_active_on_off,
                             optimal_absorbers=optimal_absorbers)
    from tqdm.auto import tqdm  # start-up time: tqdm.auto costs ~0.1 s and only a running comparison needs it

    results: dict[str, StrategyResult] = {}
    bar = tqdm(items, desc="compare", unit="strategy", disable=None if progress else True, leave=False)
    with single_threaded_blas():  # models of ~100 states: BLAS threads only contend (measured: 3-30x slower)
        for name, spec in bar:
            bar.set_postfix_str(name)
            results[name] = _run_spec(st, name, spec)
    return Comparison(st.seats, results, st.seeds, float(duration_s), st.fs, st.vehicle.name, tuple(st.road.band_hz))


def _setting_for(seats: Any, *, vehicle: Any = None, road: Any = None, strategies: Any = None,
                 seeds: Sequence[int] = (1, 2, 3), duration_s: float = 16.0, settle_s: float = 2.0,
                 sample_rate_hz: float = 1000.0, lqr_weights: LQRWeights | None = None,
                 sensor_noise: SensorNoise | None = None, sensor_seats: Any = None, semi_active_law: str = "skyhook",
                 semi_active_on_off: bool = False, optimal_absorbers: Mapping[str, Absorber] | None = None
                 ) -> tuple[_Setting, list[tuple[str, Any]]]:
    """The checked shared setting and the strategy items, as :func:`compare_strategies` builds them."""
    v = as_vehicle(vehicle)
    if not v.seat_names:
        raise ParameterError(f"vehicle {v.name!r} has no seats: a comparison of seat strategies needs at least one "
                             "seat (add seats to the vehicle file)")
    seats_t = v.check_seats(seats)
    if not seats_t:
        raise ParameterError("seats: give at least one seat")
    items = _strategy_items(strategies)
    _check_arguments(items, seeds=seeds, lqr_weights=lqr_weights, sensor_noise=sensor_noise,
                     semi_active_law=semi_active_law)
    st = _checked_setting(v, seats_t, road, seeds=seeds, duration_s=duration_s, settle_s=settle_s,
                          sample_rate_hz=sample_rate_hz, lqr_weights=lqr_weights, sensor_noise=sensor_noise,
                          sensor_seats=sensor_seats, semi_active_law=semi_active_law,
                          semi_active_on_off=semi_active_on_off, optimal_absorbers=optimal_absorbers)
    return st, items


def _check_arguments(items: Sequence[tuple[str, Any]], *, seeds: Any, lqr_weights: Any, sensor_noise: Any,
                     semi_active_law: Any) -> None:
    """Refuse arguments of the wrong kind, naming the argument, whatever strategies run.

    Raises
    ------
    ParameterError
        For ``seeds`` not a sequence of integers, ``lqr_weights`` not an
        :class:`~busctrl.controllers.lqr.LQRWeights`, ``sensor_noise`` not a
        :class:`~busctrl.controllers.lqg.SensorNoise`, or an unknown ``semi_active_law``.
    """
    if isinstance(seeds, (str, bytes)) or not isinstance(seeds, Sequence) or not all(
            isinstance(s, (int, np.integer)) and not isinstance(s, bool) for s in seeds):
        raise ParameterError(f"seeds = {seeds!r}: expected a sequence of integers, one road per seed "
                             f"(e.g. seeds=range(1, {seeds + 1 if isinstance(seeds, int) else 4}))")
    if lqr_weights is not None and not isinstance(lqr_weights, LQRWeights):
        raise ParameterError(f"lqr_weights = {lqr_weights!r}: expected busctrl.controllers.LQRWeights(...) or None")
    if sensor_noise is not None and not isinstance(sensor_noise, SensorNoise):
        raise ParameterError(f"sensor_noise = {sensor_noise!r}: expected busctrl.controllers.SensorNoise(...) or None")
    if semi_active_law not in LAWS:
        raise ParameterError(f"semi_active_law = {semi_active_law!r}: expected one of {list(LAWS)}")


def _checked_setting(v: Vehicle, seats: tuple[str, ...], road: Any, *, seeds: Sequence[int], duration_s: float,
                     settle_s: float, sample_rate_hz: float, lqr_weights: LQRWeights | None,
                     sensor_noise: SensorNoise | None, sensor_seats: str | Sequence[str] | None,
                     semi_active_law: str, semi_active_on_off: bool,
                     optimal_absorbers: Mapping[str, Absorber] | None) -> _Setting:
    """The shared setting of :func:`compare_strategies`, its arguments checked and its roads synthesized.

    Raises
    ------
    ParameterError
        For no seeds, a record not longer than ``settle_s``, a bad road, an empty
        ``sensor_seats``, a sampling rate not above twice the road's upper band edge, a
        record too large for the memory (:func:`busctrl.limits.check_memory`) or sensor
        noise at another rate.
    """
    if not seeds:
        raise ParameterError("seeds: need at least one seed")
    if not (math.isfinite(duration_s) and math.isfinite(settle_s) and duration_s > settle_s >= 0):
        raise ParameterError(f"duration_s = {duration_s!r} s must be finite and exceed settle_s = {settle_s!r} s")
    road = paper_road() if road is None else road
    check_road(road)
    sensors_t = () if sensor_seats is None else v.check_seats(sensor_seats, what="sensor_seats")
    if sensor_seats is not None and not sensors_t:
        raise ParameterError("sensor_seats: give at least one seat")
    fs = float(sample_rate_hz)
    if not (math.isfinite(fs) and fs > 2 * road.band_hz[1]):
        raise ParameterError(f"sample_rate_hz = {sample_rate_hz!r} Hz: must be finite and exceed twice the road's "
                             f"upper band edge ({2 * road.band_hz[1]:g} Hz), or the road and the response are aliased")
    check_memory(f"duration_s = {duration_s:g} s at sample_rate_hz = {fs:g} Hz for {len(seeds)} seed(s)",
                 round(duration_s * fs) * len(seeds), BYTES_PER_COMPARISON_SAMPLE,
                 hint="shorten the record, lower the sampling rate or use fewer seeds")
    t = np.arange(round(duration_s * fs)) / fs
    noise = SensorNoise(sample_rate_hz=fs) if sensor_noise is None else sensor_noise
    if abs(noise.sample_rate_hz - fs) > 1e-9 * fs:
        raise ParameterError("sensor_noise.sample_rate_hz must equal sample_rate_hz")
    return _Setting(v, seats, road, t, fs, float(settle_s),
                    [synthesize(road, t, vehicle=v, rng=int(seed)) for seed in seeds], tuple(int(s) for s in seeds),
                    noise, LQRWeights() if lqr_weights is None else lqr_weights, semi_active_law, semi_active_on_off,
                    None if optimal_absorbers is None else v.check_absorbers(optimal_absorbers), sensors_t)
