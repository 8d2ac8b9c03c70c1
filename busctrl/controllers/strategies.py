"""Seat strategies compared on the same bus, the same roads and the same metrics.

Strategies (:data:`STRATEGIES`):

``passive``
    The paper's bus as built (no absorbers, its own seats).
``paper_absorber``
    The eq. 24 absorbers (:data:`busctrl.PAPER_ABSORBERS`).
``optimal_absorber``
    H2-optimal absorbers of the same masses (:func:`busctrl.design.h2.h2_absorbers`,
    Wk-weighted acceleration objective on the damped bus).
``best_passive_seat``
    The best *constant* seat damping within the semi-active range of each seat
    (:func:`busctrl.controllers.semi_active.damping_range`), minimising that seat's
    Wk-weighted RMS acceleration by covariance (bounded scalar search).
``semi_active_skyhook``
    Seat-local semi-active dampers with the same range (continuous skyhook by default:
    :func:`busctrl.controllers.semi_active.semi_active_damper`).
``semi_active``
    Clipped-optimal semi-active seat dampers with the same range: the damper tracks the
    force of a full-state LQR (designed on the bus whose seat damping is ``c_min``, weights
    :data:`SEMI_ACTIVE_WEIGHTS`) whenever that force is dissipative
    (:func:`busctrl.controllers.semi_active.clipped_damping`), else it sits at ``c_min``.
``lqr``
    Full-state LQR seat actuators (:mod:`busctrl.controllers.lqr`).
``semi_active_absorber`` (not run by default)
    The H2-optimal absorbers with a controllable damper: skyhook on the absorber mass,
    ``c_sky = 2 c_opt`` within ``[c_opt/2, 3 c_opt]`` (``c_opt`` the H2 design's damping).
``lqg``
    The LQR gain on a Kalman estimate from noisy sensors (seat accelerometer, travel sensor, base
    accelerometer) at every seat, even when fewer seats are actuated (:mod:`busctrl.controllers.lqg`).

Two evaluations
---------------
*Covariance* (linear strategies only): exact stationary statistics of the road-driven
model (:func:`busctrl.covariance.road_driven_system`: shaping filter over its full
spectrum, Padé delays), by :func:`control.lyap`.

*Simulation* (every strategy): the same synthesized roads (:func:`busctrl.road.synthesize`,
eqs 19-22, one road per seed) drive every strategy, through the exact discretisation of
:mod:`busctrl.controllers.stepping`; Wk-weighted RMS, RMS, VDV, force RMS and mean power
per seed, reported as mean and spread (standard deviation over seeds). The first
``settle_s`` seconds are dropped. The full-state LQR in simulation reads the bus and Wk
states exactly and the road-model states from a Kalman estimate driven by the measured
front-wheel road (a synthesized profile has no shaping-filter state of its own).

Mean power ``mean_power_W = −E[force·travel_rate]`` is what the device absorbs (negative:
it injects energy).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
import scipy.optimize

from busctrl.comfort import vdv, weight_signal
from busctrl.controllers.devices import seat_port_bus
from busctrl.controllers.lqg import LQGDesign, SensorNoise, kalman_filter, lqg_closed_loop, lqg_design
from busctrl.controllers.lqr import (
    LQRDesign,
    LQRWeights,
    closed_loop,
    covariance_metrics,
    is_stable,
    lqr_design,
)
from busctrl.controllers.semi_active import (
    clipped_damping,
    damping_range,
    semi_active_absorber,
    semi_active_damper,
)
from busctrl.controllers.stepping import discretize, run_closed_loop, simulate_devices
from busctrl.covariance import NOISE_INPUTS, road_driven_system
from busctrl.errors import ParameterError
from busctrl.model import build_bus, road_inputs
from busctrl.parameters import PAPER_ABSORBERS, SEAT_NAMES, Absorber, BusParameters, check_seat_name
from busctrl.road import paper_road, synthesize
from busctrl.simulation import simulate

__all__ = ["STRATEGIES", "ALL_STRATEGIES", "METRICS", "StrategyResult", "Comparison", "compare_strategies",
           "best_passive_damping", "road_input_plant", "model_psd", "acceptance", "SEMI_ACTIVE_WEIGHTS"]

STRATEGIES: tuple[str, ...] = ("passive", "paper_absorber", "optimal_absorber", "best_passive_seat",
                               "semi_active_skyhook", "semi_active", "lqr", "lqg")
#: Every strategy :func:`compare_strategies` knows; the extra ones are not run by default.
ALL_STRATEGIES: tuple[str, ...] = (*STRATEGIES, "semi_active_absorber")
#: Metric keys per seat (JSON names, SI units in the names).
METRICS: tuple[str, ...] = ("weighted_acceleration_rms_m_s2", "acceleration_rms_m_s2", "travel_rms_m",
                            "force_rms_N", "mean_power_W")
#: LQR weights of the clipped-optimal semi-active law: a heavier force weight than the active
#: LQR, so that the desired force is one a damper can mostly realise.
SEMI_ACTIVE_WEIGHTS = LQRWeights(force=0.3)
_LINEAR = {"passive", "paper_absorber", "optimal_absorber", "best_passive_seat", "lqr", "lqg"}


@dataclass
class StrategyResult:
    """One strategy's evaluation.

    Attributes
    ----------
    name, description : str
    linear : bool
    stable : bool
        Closed-loop stability (always True for passive and semi-active devices, which
        are dissipative).
    covariance : dict or None
        ``{seat: {metric: value}}`` (linear strategies).
    simulation : dict
        ``{seat: {metric: mean, metric + "_std": spread, "vdv_m_s1_75": ..., ...}}``.
    metrics : dict
        The headline numbers: covariance for linear strategies, simulation mean otherwise,
        with the simulation's VDV added.
    details : dict
        Design data (damping values, gains' poles, absorber designs...).
    psd : dict
        ``{seat: (f_hz, psd)}`` of the Wk-weighted seat acceleration (from the first seed).
    history : dict
        ``{seat: (t, a_w)}`` Wk-weighted acceleration time history (first seed).
    model_psd : dict
        ``{seat: (f_hz, psd)}``: one-sided PSD of the Wk-weighted acceleration from the
        closed loop's frequency response, ``2·Σ|H(j2πf)|²`` over its unit-intensity noise
        inputs [(m/s²)²/Hz] (linear strategies).
    """

    name: str
    description: str
    linear: bool
    stable: bool = True
    covariance: dict[str, dict[str, float]] | None = None
    simulation: dict[str, dict[str, float]] = field(default_factory=dict)
    metrics: dict[str, dict[str, float]] = field(default_factory=dict)
    details: dict[str, Any] = field(default_factory=dict)
    psd: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)
    history: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)
    model_psd: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)


@dataclass
class Comparison:
    """All strategies on the same bus and roads, plus the acceptance checks."""

    seats: tuple[str, ...]
    results: dict[str, StrategyResult]
    seeds: tuple[int, ...]
    duration_s: float
    sample_rate_hz: float
    acceptance: dict[str, Any] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        """``{"strategies": {name: {seat: {metric: value}}}, ...}`` (see ``busctrl compare --json``)."""
        strategies = {}
        for name, r in self.results.items():
            strategies[name] = {s: {k: r.metrics[s][k] for k in (*METRICS, "vdv_m_s1_75") if k in r.metrics[s]}
                                for s in self.seats} if r.stable else {"unstable": True}
        return {
            "strategies": strategies,
            "method": {n: ("covariance" if r.linear else "simulation") for n, r in self.results.items()},
            "simulation": {n: r.simulation for n, r in self.results.items()},
            "stable": {n: r.stable for n, r in self.results.items()},
            "details": {n: _plain(r.details) for n, r in self.results.items()},
            "seeds": list(self.seeds), "duration_s": self.duration_s, "sample_rate_hz": self.sample_rate_hz,
            "acceptance": self.acceptance,
        }


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, Absorber):
        return {"mass_kg": obj.mass, "stiffness_N_m": obj.stiffness, "damping_N_s_m": obj.damping}
    return obj


# ---------------------------------------------------------------------- plants
def road_input_plant(bus: ct.StateSpace) -> ct.StateSpace:
    """``bus`` with Wk filters on its seat accelerations, driven by the road inputs.

    States: the bus's then ``wk_<seat>_*``, named exactly as in
    :func:`busctrl.covariance.road_driven_system` (so gains designed there can be mapped
    by state name). Outputs: the bus's plus ``aw_<seat>``.
    """
    from busctrl.comfort import wk_filter

    wk = ct.tf2ss(wk_filter())
    blocks = [bus]
    for s in SEAT_NAMES:
        blocks.append(ct.ss(wk.A, wk.B, wk.C, wk.D, inputs=[f"a_{s}"], outputs=[f"aw_{s}"],
                            states=[f"wk_{s}_x{k + 1}" for k in range(wk.nstates)], name=f"wk_{s}"))
    inputs = list(bus.input_labels)
    outputs = list(bus.output_labels) + [f"aw_{s}" for s in SEAT_NAMES]
    sys = ct.interconnect(blocks, inplist=inputs, inputs=inputs, outlist=outputs, outputs=outputs,
                          name="bus_wk")
    return ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=sys.input_labels, outputs=sys.output_labels,
                 states=sys.state_labels, name="bus_wk")


def _state_map(model: ct.StateSpace, sim: ct.StateSpace) -> np.ndarray:
    """Indices in ``model`` of each state of ``sim`` (by name); checks the dynamics agree."""
    labels = list(model.state_labels)
    idx = np.array([labels.index(s) for s in sim.state_labels])
    A_m = np.asarray(model.A)[np.ix_(idx, idx)]
    if not np.allclose(A_m, np.asarray(sim.A), rtol=1e-12, atol=1e-9 * np.max(np.abs(sim.A))):
        raise RuntimeError("simulation plant and design model disagree on the shared states")
    return idx


# ---------------------------------------------------------------------- designs
def best_passive_damping(model: ct.StateSpace, seat: str, c_nominal: float, c_range: tuple[float, float],
                         *, seats_forces: Sequence[str] | None = None) -> tuple[float, float]:
    """Constant seat damping [N·s/m] within ``c_range`` minimising the seat's Wk-weighted RMS.

    Evaluated on the road-driven ``model`` (built with the seat's damping ``c_nominal``):
    a damping ``c`` is the static feedback ``force = −(c − c_nominal)·travel_rate``, exact
    and cheap (one :func:`control.lyap` per evaluation). Returns ``(c_best, aw_rms)``.
    """
    i_tr = list(model.output_labels).index(f"travel_rate_{seat}")
    c_tr = np.asarray(model.C, float)[i_tr]
    force = f"force_{seat}"

    def aw(c: float) -> float:
        cl = closed_loop(model, (c - c_nominal) * c_tr[None, :], [force])
        return covariance_metrics(cl, [seat], noise_inputs=NOISE_INPUTS)[seat]["weighted_acceleration_rms_m_s2"]

    # A coarse log grid first (the objective may have several local minima), then refine.
    grid = np.geomspace(c_range[0], c_range[1], 9)
    values = [aw(c) for c in grid]
    j = int(np.argmin(values))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
    res = scipy.optimize.minimize_scalar(lambda lc: aw(float(np.exp(lc))), bounds=(np.log(lo), np.log(hi)),
                                         method="bounded", options={"xatol": 1e-3})
    c_best = float(np.exp(res.x))
    return (c_best, float(res.fun)) if res.fun <= values[j] else (float(grid[j]), float(values[j]))


MODEL_PSD_F_HZ = np.geomspace(0.3, 50.0, 160)


def model_psd(cl: ct.StateSpace, seat: str, noise_inputs: Sequence[str], f_hz: np.ndarray = MODEL_PSD_F_HZ
              ) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD [(m/s²)²/Hz] of ``aw_<seat>`` of a closed loop driven by unit-intensity noises.

    The frequency-response counterpart of the covariance: ``∫ psd df`` over all
    frequencies is the variance :func:`~busctrl.controllers.lqr.covariance_metrics` gives.
    """
    H = ct.frequency_response(cl[[f"aw_{seat}"], list(noise_inputs)], 2 * np.pi * f_hz).complex
    return f_hz, 2.0 * np.sum(np.abs(H.reshape(len(noise_inputs), -1)) ** 2, axis=0)


# ---------------------------------------------------------------------- simulation helpers
def _seat_stats(y: dict[str, np.ndarray], seats: Sequence[str], fs: float, n0: int,
                forces: dict[str, np.ndarray]) -> dict[str, dict[str, float]]:
    out = {}
    for s in seats:
        a = y[f"a_{s}"]
        a_w = weight_signal(a, fs)[n0:]
        f = forces.get(s)
        tr = y[f"travel_{s}"][n0:]
        d = {
            "weighted_acceleration_rms_m_s2": float(np.sqrt(np.mean(a_w ** 2))),
            "acceleration_rms_m_s2": float(np.sqrt(np.mean(a[n0:] ** 2))),
            "travel_rms_m": float(np.sqrt(np.mean(tr ** 2))),
            "force_rms_N": 0.0 if f is None else float(np.sqrt(np.mean(f[n0:] ** 2))),
            "mean_power_W": 0.0 if f is None else float(-np.mean(f[n0:] * y[f"travel_rate_{s}"][n0:])),
            "vdv_m_s1_75": float(vdv(a[n0:], fs)),
            "min_absorbed_power_W": 0.0 if f is None else float(np.min(-f * y[f"travel_rate_{s}"])),
        }
        out[s] = d
    return out


def _aggregate(per_seed: list[dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = {}
    for s in per_seed[0]:
        out[s] = {}
        for k in per_seed[0][s]:
            vals = np.array([r[s][k] for r in per_seed])
            if k == "min_absorbed_power_W":
                out[s][k] = float(np.min(vals))
                continue
            out[s][k] = float(np.mean(vals))
            out[s][k + "_std"] = float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0
    return out


def _welch_psd(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    import scipy.signal

    f, p = scipy.signal.welch(x, fs=fs, nperseg=min(len(x), int(8 * fs)))
    return f, p


# ---------------------------------------------------------------------- the comparison
def compare_strategies(
    seats: Sequence[str] = SEAT_NAMES,
    *,
    params: BusParameters | None = None,
    strategies: Sequence[str] = STRATEGIES,
    seeds: Sequence[int] = (1, 2, 3),
    duration_s: float = 16.0,
    settle_s: float = 2.0,
    sample_rate_hz: float = 1000.0,
    lqr_weights: LQRWeights | None = None,
    sensor_noise: SensorNoise | None = None,
    semi_active_law: str = "skyhook",
    semi_active_on_off: bool = False,
    optimal_absorbers: dict[str, Absorber] | None = None,
) -> Comparison:
    """Evaluate the strategies on the paper's bus and road; see the module docstring.

    Parameters
    ----------
    seats : sequence of str
        Seats that get the devices / actuators (and whose metrics are reported).
    params : BusParameters, optional
    strategies : sequence of str
        Subset of :data:`STRATEGIES`.
    seeds : sequence of int
        One synthesized road per seed.
    duration_s, settle_s : float
        Record length and initial transient dropped [s].
    sample_rate_hz : float
        Simulation (and Kalman filter) rate [Hz].
    lqr_weights, sensor_noise : optional
        LQR/LQG settings.
    semi_active_law, semi_active_on_off :
        The semi-active law (see :mod:`busctrl.controllers.semi_active`).
    optimal_absorbers : dict, optional
        Use these instead of running the H2 optimisation.

    Returns
    -------
    Comparison

    Examples
    --------
    >>> from busctrl.controllers import compare_strategies
    >>> comp = compare_strategies(["p1"], strategies=["best_passive_seat", "lqr"], seeds=[1], duration_s=5.0)
    >>> comp.acceptance["lqr_vs_best_passive_seat"]["pass"]
    True
    """
    seats = tuple(check_seat_name(s) for s in seats)
    unknown = sorted(set(strategies) - set(ALL_STRATEGIES))
    if unknown:
        raise ParameterError(f"unknown strategies {unknown}; choose from {list(ALL_STRATEGIES)}")
    if not seeds:
        raise ParameterError("seeds: need at least one seed")
    if not (duration_s > settle_s >= 0):
        raise ParameterError(f"duration_s = {duration_s!r} s must exceed settle_s = {settle_s!r} s")
    params = BusParameters() if params is None else params
    road = paper_road()
    fs = float(sample_rate_hz)
    dt = 1.0 / fs
    t = np.arange(round(duration_s * fs)) * dt
    n0 = round(settle_s * fs)
    road_profiles = [synthesize(road, t, wheelbase=params.wheelbase, rng=int(seed)) for seed in seeds]
    profiles = [prof.as_inputs() for prof in road_profiles]
    noise = SensorNoise(sample_rate_hz=fs) if sensor_noise is None else sensor_noise
    if abs(noise.sample_rate_hz - fs) > 1e-9 * fs:
        raise ParameterError("sensor_noise.sample_rate_hz must equal sample_rate_hz")

    models: dict[Any, ct.StateSpace] = {}

    def model_for(p: BusParameters, absorbers: dict[str, Absorber] | None) -> ct.StateSpace:
        key = (tuple(sorted(p.as_dict().items())), tuple(sorted((absorbers or {}).items())))
        if key not in models:
            models[key] = road_driven_system(seat_port_bus(p, absorbers), road, wheelbase=p.wheelbase)
        return models[key]

    results: dict[str, StrategyResult] = {}

    def linear_passive(name: str, description: str, p: BusParameters, absorbers: dict[str, Absorber] | None,
                       details: dict[str, Any]) -> None:
        model = model_for(p, absorbers)
        cl = closed_loop(model, np.zeros((0, model.nstates)), [])
        res = StrategyResult(name, description, True, details=details)
        res.covariance = covariance_metrics(cl, seats)
        res.model_psd = {s: model_psd(cl, s, NOISE_INPUTS) for s in seats}
        per_seed = []
        bus = build_bus(p, absorbers)
        for i, prof in enumerate(road_profiles):
            r = simulate(bus, prof)  # linear and passive: the fast exact simulation of busctrl.simulation
            y = {lab: np.asarray(r.outputs[j]) for j, lab in enumerate(r.output_labels)}
            per_seed.append(_seat_stats(y, seats, fs, n0, {}))
            if i == 0:
                _keep_traces(res, y, seats, fs, n0, t)
        res.simulation = _aggregate(per_seed)
        res.metrics = _headline(res, seats)
        results[name] = res

    if "passive" in strategies:
        linear_passive("passive", "the paper's bus as built", params, None, {})
    if "paper_absorber" in strategies:
        linear_passive("paper_absorber", "eq. 24 absorbers", params, dict(PAPER_ABSORBERS),
                       {"absorbers": dict(PAPER_ABSORBERS)})
    if optimal_absorbers is None and ("optimal_absorber" in strategies or "semi_active_absorber" in strategies):
        from busctrl.design.h2 import h2_absorbers

        masses = {s: PAPER_ABSORBERS[s].mass for s in seats}
        optimal_absorbers = dict(h2_absorbers(params, masses=masses, seats=list(seats), n_starts=0).absorbers)
    if "optimal_absorber" in strategies:
        linear_passive("optimal_absorber", "H2-optimal absorbers, eq. 24 masses", params, optimal_absorbers,
                       {"absorbers": optimal_absorbers})
    ranges = {s: damping_range(s, params) for s in seats}
    if "best_passive_seat" in strategies:
        base = model_for(params, None)
        best = {s: best_passive_damping(base, s, params.seat(s).damping, ranges[s]) for s in seats}
        p_best = params.replace(**{f"{s}_seat_damping": best[s][0] for s in seats})
        linear_passive("best_passive_seat", "best constant seat damping within the semi-active range", p_best, None,
                       {"damping_N_s_m": {s: best[s][0] for s in seats},
                        "range_N_s_m": {s: list(ranges[s]) for s in seats}})
    if "semi_active_skyhook" in strategies:
        devices = {s: semi_active_damper(s, semi_active_law, params=params, on_off=semi_active_on_off)
                   for s in seats}
        res = StrategyResult("semi_active_skyhook", f"semi-active seat damper, {devices[seats[0]].label}", False,
                             details={s: dict(devices[s].info) for s in seats})
        per_seed = []
        for i, road_in in enumerate(profiles):
            r = simulate_devices(devices, road_in, t, params)
            y = {lab: np.asarray(r.outputs[j]) for j, lab in enumerate(r.output_labels)}
            per_seed.append(_seat_stats(y, seats, fs, n0, {s: y[f"force_{s}"] for s in seats}))
            if i == 0:
                _keep_traces(res, y, seats, fs, n0, t)
        res.simulation = _aggregate(per_seed)
        res.metrics = _headline(res, seats)
        results["semi_active_skyhook"] = res
    if "semi_active" in strategies:
        p_min = params.replace(**{f"{s}_seat_damping": ranges[s][0] for s in seats})
        model_min = model_for(p_min, None)
        sdesign = lqr_design(model_min, seats=seats, weights=SEMI_ACTIVE_WEIGHTS)
        c_lo = np.array([ranges[s][0] for s in seats])
        c_hi = np.array([ranges[s][1] for s in seats])

        def realise(f_des: np.ndarray, v_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            c = clipped_damping(f_des, v_rel, c_min=c_lo, c_max=c_hi)
            # The bus already has c_min; the controllable part adds (c − c_min).
            return -(c - c_lo) * v_rel, -c * v_rel

        res = StrategyResult("semi_active", "clipped-optimal semi-active seat damper (tracks an LQR force when "
                             "dissipative)", False,
                             details={"range_N_s_m": {s: list(ranges[s]) for s in seats},
                                      "weights": _plain(SEMI_ACTIVE_WEIGHTS.__dict__),
                                      "max_pole_real_rad_s": float(np.max(sdesign.poles.real))})
        res.stable = sdesign.stable
        if res.stable:
            _simulate_state_feedback(res, sdesign, model_min, p_min, profiles, t, seats, fs, n0, realise)
        results["semi_active"] = res
    if "semi_active_absorber" in strategies:
        assert optimal_absorbers is not None
        devices = {s: semi_active_absorber(optimal_absorbers[s], "skyhook", c_sky=2 * optimal_absorbers[s].damping,
                                           c_min=optimal_absorbers[s].damping / 2,
                                           c_max=3 * optimal_absorbers[s].damping) for s in seats}
        res = StrategyResult("semi_active_absorber", "H2 absorbers with a skyhook-controlled damper", False,
                             details={s: dict(devices[s].info) for s in seats})
        per_seed = []
        for i, road_in in enumerate(profiles):
            r = simulate_devices(devices, road_in, t, params)
            y = {lab: np.asarray(r.outputs[j]) for j, lab in enumerate(r.output_labels)}
            # The absorber damper works across the stroke: its power uses stroke_rate.
            st = _seat_stats(y, seats, fs, n0, {})
            for s in seats:
                f, v = y[f"force_absorber_{s}"][n0:], y[f"stroke_rate_{s}"][n0:]
                st[s]["force_rms_N"] = float(np.sqrt(np.mean(f ** 2)))
                st[s]["mean_power_W"] = float(-np.mean(f * v))
                st[s]["min_absorbed_power_W"] = float(np.min(-f * v))
            per_seed.append(st)
            if i == 0:
                _keep_traces(res, y, seats, fs, n0, t)
        res.simulation = _aggregate(per_seed)
        res.metrics = _headline(res, seats)
        results["semi_active_absorber"] = res
    if "lqr" in strategies or "lqg" in strategies:
        model = model_for(params, None)
        weights = LQRWeights() if lqr_weights is None else lqr_weights
        if "lqr" in strategies:
            design = lqr_design(model, seats=seats, weights=weights)
            results["lqr"] = _evaluate_lqr(design, model, params, profiles, t, seats, fs, n0)
        if "lqg" in strategies:
            gdesign = lqg_design(model, seats=seats, weights=weights, noise=noise, sensor_seats="all")
            results["lqg"] = _evaluate_lqg(gdesign, model, params, profiles, t, seats, fs, n0, seeds)
    ordered = {n: results[n] for n in ALL_STRATEGIES if n in results}
    comp = Comparison(seats, ordered, tuple(int(s) for s in seeds), float(duration_s), fs)
    comp.acceptance = acceptance(comp)
    return comp


def _keep_traces(res: StrategyResult, y: dict[str, np.ndarray], seats: Sequence[str], fs: float, n0: int,
                 t: np.ndarray) -> None:
    for s in seats:
        a_w = weight_signal(y[f"a_{s}"], fs)
        res.psd[s] = _welch_psd(a_w[n0:], fs)
        res.history[s] = (t, a_w)


def _headline(res: StrategyResult, seats: Sequence[str]) -> dict[str, dict[str, float]]:
    out = {}
    for s in seats:
        src = res.covariance[s] if (res.linear and res.covariance) else res.simulation[s]
        out[s] = {k: float(src[k]) for k in METRICS}
        out[s]["vdv_m_s1_75"] = res.simulation[s]["vdv_m_s1_75"] if res.simulation else float("nan")
    return out


def _road_observer(model: ct.StateSpace, fs: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Steady-state Kalman estimator of the road-model states from the measured front road.

    Returns ``(F, K, H, idx)``: discrete road-model transition, filter gain, measurement
    matrix (``road_fl``, ``road_rate_fl``, ``road_fr``, ``road_rate_fr``) and the state
    indices of the road model in ``model``.
    """
    from busctrl.controllers.lqg import discrete_noise_covariance

    labels = list(model.state_labels)
    idx = np.array([i for i, s in enumerate(labels) if s.startswith(("road_", "delay_"))])
    A = np.asarray(model.A)[np.ix_(idx, idx)]
    iw = [list(model.input_labels).index(u) for u in NOISE_INPUTS]
    Bw = np.asarray(model.B)[np.ix_(idx, iw)]
    meas = ["road_fl", "road_rate_fl", "road_fr", "road_rate_fr"]
    H = np.asarray(model.C)[np.ix_([list(model.output_labels).index(m) for m in meas], idx)]
    F, Qd = discrete_noise_covariance(A, Bw, 1.0 / fs)
    # The road is measured almost exactly: a tiny noise keeps the Riccati equation regular.
    Rd = np.diag([1e-10, 1e-8, 1e-10, 1e-8])
    _, P, _ = ct.dlqe(F, np.eye(len(idx)), H, Qd, Rd)
    K = np.linalg.solve(H @ P @ H.T + Rd, H @ P).T
    return F, K, H, idx


def _evaluate_lqr(design: LQRDesign, model: ct.StateSpace, params: BusParameters, profiles: list[np.ndarray],
                  t: np.ndarray, seats: Sequence[str], fs: float, n0: int) -> StrategyResult:
    res = StrategyResult("lqr", "full-state LQR seat actuator(s)", True,
                         details={"weights": _plain(design.weights.__dict__),
                                  "max_pole_real_rad_s": float(np.max(design.poles.real))})
    cl = closed_loop(model, design.gain, design.forces)
    res.stable = design.stable and is_stable(cl)
    if not res.stable:
        res.details["unstable"] = True
        return res
    res.covariance = covariance_metrics(cl, seats)
    res.model_psd = {s: model_psd(cl, s, NOISE_INPUTS) for s in seats}
    _simulate_state_feedback(res, design, model, params, profiles, t, seats, fs, n0, None)
    return res


def _simulate_state_feedback(res: StrategyResult, design: LQRDesign, model: ct.StateSpace, params: BusParameters,
                             profiles: list[np.ndarray], t: np.ndarray, seats: Sequence[str], fs: float, n0: int,
                             realise: Any) -> None:
    """Simulate ``f = −K x`` (bus and Wk states exact, road-model states estimated).

    ``realise(f_desired, travel_rate) -> (applied, reported)`` turns the desired forces
    into the forces applied at the bus inputs and those reported (``None``: both desired).
    """
    sim_sys = road_input_plant(seat_port_bus(params))
    idx = _state_map(model, sim_sys)
    K_sim = design.gain[:, idx]
    F_r, K_r, H_r, idx_r = _road_observer(model, fs)
    K_road = design.gain[:, idx_r]
    plant = discretize(sim_sys, 1.0 / fs, road_inputs=road_inputs(), force_inputs=design.forces)
    i_rate = plant.output_index([f"travel_rate_{s}" for s in design.seats])
    per_seed = []
    for i, road_in in enumerate(profiles):
        xr = np.zeros(len(idx_r))
        meas = road_in[[0, 4, 1, 5]]  # road_fl, road_rate_fl, road_fr, road_rate_fr
        reported = np.zeros((len(design.seats), road_in.shape[1]))

        def controller(k: int, y: np.ndarray, x: np.ndarray, meas=meas, reported=reported) -> np.ndarray:
            nonlocal xr
            xr = F_r @ xr if k else xr
            xr = xr + K_r @ (meas[:, k] - H_r @ xr)
            f = -(K_sim @ x + K_road @ xr)
            if realise is None:
                reported[:, k] = f
                return f
            applied, reported[:, k] = realise(f, y[i_rate])
            return applied

        y_arr, _ = run_closed_loop(plant, road_in, controller)
        y = {lab: y_arr[j] for j, lab in enumerate(plant.outputs)}
        per_seed.append(_seat_stats(y, seats, fs, n0, {s: reported[j] for j, s in enumerate(design.seats)}))
        if i == 0:
            _keep_traces(res, y, seats, fs, n0, t)
    res.simulation = _aggregate(per_seed)
    res.metrics = _headline(res, seats)


def _evaluate_lqg(design: LQGDesign, model: ct.StateSpace, params: BusParameters, profiles: list[np.ndarray],
                  t: np.ndarray, seats: Sequence[str], fs: float, n0: int, seeds: Sequence[int]) -> StrategyResult:
    description = ("LQR gain on a discrete Kalman estimate (filterpy) from the noisy sensors "
                   + ", ".join(design.sensors))
    res = StrategyResult("lqg", description, True,
                         details={"sensors": list(design.sensors), "noise_std": design.noise_std.tolist(),
                                  "max_regulator_pole_abs": float(np.max(np.abs(design.regulator_poles))),
                                  "max_estimator_pole_abs": float(np.max(np.abs(design.estimator_poles))),
                                  "dlqe_check_max_rel_diff": float(
                                      np.max(np.abs(design.predictor_gain - design.F @ design.kalman_gain))
                                      / np.max(np.abs(design.predictor_gain)))})
    cl = lqg_closed_loop(model, design)
    res.stable = design.stable and is_stable(cl)
    if not res.stable:
        res.details["unstable"] = True
        return res
    res.covariance = covariance_metrics(cl, seats, noise_inputs=cl.input_labels)
    res.model_psd = {s: model_psd(cl, s, cl.input_labels) for s in seats}
    sim_sys = seat_port_bus(params)
    plant = discretize(sim_sys, design.dt, road_inputs=road_inputs(), force_inputs=design.lqr.forces)
    i_sens = plant.output_index(design.sensors)
    K = design.lqr.gain
    per_seed = []
    for i, road_in in enumerate(profiles):
        kf = kalman_filter(design)
        rng = np.random.default_rng(10_000 + int(seeds[i]))
        v = rng.standard_normal((len(i_sens), road_in.shape[1])) * design.noise_std[:, None]
        u_prev = np.zeros((len(design.lqr.forces), 1))

        def controller(k: int, y: np.ndarray, x: np.ndarray, v=v, kf=kf) -> np.ndarray:
            nonlocal u_prev
            z = y[i_sens] + v[:, k] - design.D_u @ u_prev[:, 0]
            if k:
                kf.predict_steadystate(u_prev)
            kf.update_steadystate(z[:, None])
            u_prev = -K @ kf.x
            return u_prev[:, 0]

        y_arr, u = run_closed_loop(plant, road_in, controller)
        y = {lab: y_arr[j] for j, lab in enumerate(plant.outputs)}
        per_seed.append(_seat_stats(y, seats, fs, n0, {s: u[j] for j, s in enumerate(design.lqr.seats)}))
        if i == 0:
            _keep_traces(res, y, seats, fs, n0, t)
    res.simulation = _aggregate(per_seed)
    res.metrics = _headline(res, seats)
    return res


def acceptance(comp: Comparison) -> dict[str, Any]:
    """The issue's acceptance checks, with the numbers behind each verdict."""
    r, out = comp.results, {}
    key = "weighted_acceleration_rms_m_s2"
    if "lqr" in r and "best_passive_seat" in r and r["lqr"].stable:
        rows = {}
        for s in comp.seats:
            ref = r["best_passive_seat"].covariance[s][key]
            val = r["lqr"].covariance[s][key]
            rows[s] = {"best_passive_seat": ref, "lqr": val, "reduction_percent": 100 * (1 - val / ref),
                       "travel_rms_m": r["lqr"].covariance[s]["travel_rms_m"],
                       "force_rms_N": r["lqr"].covariance[s]["force_rms_N"]}
        out["lqr_vs_best_passive_seat"] = {
            "seats": rows, "method": "covariance",
            "pass": all(v["reduction_percent"] >= 40 and v["travel_rms_m"] < 0.015 for v in rows.values())}
    for name in ("semi_active", "semi_active_skyhook"):
        if name not in r or "best_passive_seat" not in r or not r[name].stable:
            continue
        rows = {}
        for s in comp.seats:
            ref = r["best_passive_seat"].simulation[s][key]
            val = r[name].simulation[s][key]
            rows[s] = {"best_passive_seat": ref, name: val, "improvement_percent": 100 * (1 - val / ref),
                       "best_passive_damping_N_s_m": r["best_passive_seat"].details["damping_N_s_m"][s],
                       "min_absorbed_power_W": r[name].simulation[s]["min_absorbed_power_W"]}
        passengers = [s for s in ("p1", "p2") if s in rows]
        out[f"{name}_vs_best_passive_seat"] = {
            "seats": rows, "method": "simulation (same roads, mean over seeds)",
            "pass": bool(passengers) and all(rows[s]["improvement_percent"] >= 10 for s in passengers)}
    if "lqg" in r and "lqr" in r and r["lqg"].stable and r["lqr"].stable:
        rows = {}
        for s in comp.seats:
            a, b = r["lqg"].covariance[s][key], r["lqr"].covariance[s][key]
            rows[s] = {"lqg": a, "lqr": b, "excess_percent": 100 * (a / b - 1)}
        out["lqg_vs_lqr"] = {"seats": rows, "method": "covariance",
                             "pass": all(v["excess_percent"] <= 25 for v in rows.values())}
    return out


