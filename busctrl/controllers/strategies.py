"""Seat strategies compared on the same vehicle, the same roads and the same metrics.

Built-in strategies (:data:`REGISTRY`; :data:`STRATEGIES` are run by default):

``passive``
    The vehicle as built (no absorbers, its own seats).
``paper_absorber``
    The eq. 24 absorbers (:data:`busctrl.PAPER_ABSORBERS`; seats ``driver``, ``p1``, ``p2`` only).
``optimal_absorber``
    H2-optimal absorbers (:func:`busctrl.design.h2.h2_absorbers`, Wk-weighted acceleration
    objective on the damped vehicle) of the eq. 24 masses (:func:`busctrl.design.h2.absorber_masses`:
    15 kg under a seat called ``driver``, 10 kg under any other).
``best_passive_seat``
    The best *constant* seat damping within the semi-active range of each seat
    (:func:`busctrl.controllers.semi_active.damping_range`), minimising that seat's
    Wk-weighted RMS acceleration by covariance (bounded scalar search).
``semi_active_skyhook``
    Seat-local semi-active dampers with the same range (continuous skyhook by default:
    :func:`busctrl.controllers.semi_active.semi_active_damper`).
``semi_active``
    Clipped-optimal semi-active seat dampers with the same range: the damper tracks the
    force of a full-state LQR (designed on the vehicle whose seat damping is ``c_min``,
    weights :data:`SEMI_ACTIVE_WEIGHTS`) whenever that force is dissipative
    (:func:`busctrl.controllers.semi_active.clipped_damping`), else it sits at ``c_min``.
``lqr``
    Full-state LQR seat actuators (:mod:`busctrl.controllers.lqr`).
``lqg``
    The LQR gain on a Kalman estimate from noisy sensors (seat accelerometer, travel sensor,
    base accelerometer) at every reported seat (:mod:`busctrl.controllers.lqg`).
``semi_active_absorber`` (not run by default)
    The H2-optimal absorbers with a controllable damper: skyhook on the absorber mass,
    ``c_sky = 2 c_opt`` within ``[c_opt/2, 3 c_opt]`` (``c_opt`` the H2 design's damping).

Your own strategy: pass ``strategies={"name": spec}`` with ``spec`` a built-in name, a
:class:`~busctrl.controllers.devices.SeatDevice` or a continuous python-control system
(``StateSpace`` / ``TransferFunction``, see :func:`~busctrl.controllers.devices.as_seat_device`)
whose inputs are seat signals and whose one output is ``force``. It is put at every
reported seat (or, if its inputs name one seat, e.g. ``v_p1``, at that seat). A linear
device, with or without states, is evaluated exactly by covariance of the plant augmented
with it and simulated as part of that plant; a static nonlinear device is simulated.

Two evaluations
---------------
*Covariance* (linear strategies): exact stationary statistics of the road-driven model
(:func:`busctrl.analysis.covariance.road_driven_system`: shaping filter, Padé delays) by
:func:`busctrl.analysis.covariance.output_covariance`, with the road restricted to its band (as the
synthesized roads are; frequency-limited Gramian) and an estimator's sensor noise white
over all frequencies; after an exact diagonal balancing of the state, which keeps slow
road states and fast estimator states accurate together.

*Simulation* (every strategy): the same synthesized roads (:func:`busctrl.road.profiles.synthesize`,
one road per seed) drive every strategy. Statistics by :func:`busctrl.analysis.simulation.seat_statistics`
(the Wk weighting applied to the whole record from rest, then the first ``settle_s`` seconds
cut), as every other simulated figure of busctrl; plus force RMS and mean power per seed,
reported as mean and spread (standard deviation over seeds). The full-state LQR in
simulation reads the vehicle and Wk states exactly and the road-model states from a
Kalman estimate driven by the measured front-axle road.

Mean power ``mean_power_W = −E[force·travel_rate]`` is what the device absorbs (negative:
it injects energy).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
import scipy.linalg
import scipy.optimize

from busctrl.analysis.comfort import weight_signal
from busctrl.analysis.covariance import NOISE_INPUTS, check_stable, output_covariance, road_driven_system
from busctrl.analysis.psd import response_psd
from busctrl.analysis.simulation import seat_statistics, simulate
from busctrl.controllers.devices import (
    SeatDevice,
    _bus_with_devices,
    as_seat_device,
    device_force_name,
    equip,
    seat_port_bus,
)
from busctrl.controllers.hinf import run_strategy as _run_hinf
from busctrl.controllers.lqg import LQGDesign, SensorNoise, lqg_closed_loop, lqg_design
from busctrl.controllers.lqr import LQRDesign, LQRWeights, closed_loop, is_stable, lqr_design
from busctrl.controllers.riccati import kalman_gain
from busctrl.controllers.sampled import check_rate, sampled_covariance_metrics, simulate_device_batch
from busctrl.controllers.semi_active import (
    clipped_damping,
    damping_range,
    semi_active_absorber,
    semi_active_damper,
)
from busctrl.controllers.stepping import discretize, run_closed_loop_batch
from busctrl.errors import ParameterError
from busctrl.limits import check_memory
from busctrl.metrics import ACCELERATION_RMS, FORCE_RMS, MEAN_POWER, TRAVEL_RMS, VDV, WEIGHTED_ACCELERATION_RMS
from busctrl.model.parameters import PAPER_ABSORBERS, Absorber, BusParameters
from busctrl.model.vehicle import Vehicle, as_vehicle
from busctrl.road.inputs import road_inputs, vehicle_of
from busctrl.road.profiles import RoadProfile, paper_road, synthesize

__all__ = ["STRATEGIES", "ALL_STRATEGIES", "REGISTRY", "Strategy", "METRICS", "StrategyResult", "Comparison",
           "compare_strategies", "best_passive_damping", "road_input_plant", "model_psd", "covariance_metrics",
           "record_statistics", "SEMI_ACTIVE_WEIGHTS", "MODEL_PSD_F_HZ"]

#: Metric keys per seat (JSON names, SI units in the names).
METRICS: tuple[str, ...] = (WEIGHTED_ACCELERATION_RMS, ACCELERATION_RMS, TRAVEL_RMS,
                            FORCE_RMS, MEAN_POWER)
#: LQR weights of the clipped-optimal semi-active law: a heavier force weight than the active
#: LQR, so that the desired force is one a damper can mostly realise.
SEMI_ACTIVE_WEIGHTS = LQRWeights(force=0.3)
#: Frequencies of the model PSDs drawn by :meth:`Comparison.plot` [Hz].
MODEL_PSD_F_HZ = np.geomspace(0.5, 50.0, 100)
#: Working memory of a comparison per time sample and road (seed) [B]: the synthesized road,
#: the batched simulations of every strategy and the kept traces (measured: about 2.1 kB for the
#: paper's bus and all default strategies; rounded up about twofold).
BYTES_PER_COMPARISON_SAMPLE: int = 4 * 1024
# Seat-local signals of seat_port_bus (output "<signal>_<seat>").
_SEAT_OUTPUTS = ("z", "v", "a", "travel", "travel_rate", "z_base", "v_base", "a_base", "z_absorber", "stroke",
                 "v_absorber", "stroke_rate")


@dataclass
class StrategyResult:
    """One strategy's evaluation.

    Attributes
    ----------
    name, description : str
    linear : bool
        Evaluated by covariance (headline numbers) as well as by simulation.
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
        Design data (damping values, poles, absorber designs...).
    psd : dict
        ``{seat: (f_hz, psd)}`` of the Wk-weighted seat acceleration (Welch, first seed).
    history : dict
        ``{seat: (t, a_w)}`` Wk-weighted acceleration time history (first seed).
    model_psd : dict
        ``{seat: (f_hz, psd)}``: one-sided model PSD of the Wk-weighted acceleration
        [(m/s²)²/Hz] (linear strategies).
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
    """All strategies on the same vehicle and roads."""

    seats: tuple[str, ...]
    results: dict[str, StrategyResult]
    seeds: tuple[int, ...]
    duration_s: float
    sample_rate_hz: float
    vehicle_name: str = ""
    band_hz: tuple[float, float] | None = None

    @property
    def acceptance(self) -> dict[str, Any]:
        """Empty: the comparison states plain relative differences (:meth:`relative_to_reference`)."""
        return {}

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
        return _plain({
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


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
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
def _seats_of(sys: ct.StateSpace, vehicle: Vehicle) -> list[str]:
    return [s for s in vehicle.seat_names if f"a_{s}" in sys.output_labels]


def road_input_plant(bus: ct.StateSpace, *, vehicle: Vehicle | BusParameters | None = None) -> ct.StateSpace:
    """``bus`` with Wk filters on its seat accelerations, driven by the road inputs.

    States: the bus's then ``wk_<seat>_*``, named exactly as in
    :func:`busctrl.analysis.covariance.road_driven_system` (so gains designed there can be mapped
    by state name). Outputs: the bus's plus ``aw_<seat>`` for every seat with an ``a_<seat>``
    output. ``vehicle``: by default ``bus.vehicle``.
    """
    from busctrl.analysis.comfort import wk_filter

    v = vehicle_of(bus, None if vehicle is None else as_vehicle(vehicle))
    seats = _seats_of(bus, v)
    wk = ct.tf2ss(wk_filter())
    blocks = [bus]
    for s in seats:
        blocks.append(ct.ss(wk.A, wk.B, wk.C, wk.D, inputs=[f"a_{s}"], outputs=[f"aw_{s}"],
                            states=[f"x{k + 1}" for k in range(wk.nstates)], name=f"wk_{s}"))
    inputs = list(bus.input_labels)
    outputs = list(bus.output_labels) + [f"aw_{s}" for s in seats]
    sys = ct.interconnect(blocks, inplist=inputs, inputs=inputs, outlist=outputs, outputs=outputs,
                          name="bus_wk")
    # the bus's states keep their own names, as in road_driven_system (interconnect would prefix them)
    states = list(bus.state_labels) + list(sys.state_labels[bus.nstates:])
    out = ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=sys.input_labels, outputs=sys.output_labels,
                states=states, name="bus_wk")
    out.vehicle = v
    return out


def _state_map(model: ct.StateSpace, sim: ct.StateSpace) -> np.ndarray:
    """Indices in ``model`` of each state of ``sim`` (by name); checks the dynamics agree."""
    labels = list(model.state_labels)
    idx = np.array([labels.index(s) for s in sim.state_labels])
    A_m = np.asarray(model.A)[np.ix_(idx, idx)]
    if not np.allclose(A_m, np.asarray(sim.A), rtol=1e-12, atol=1e-9 * np.max(np.abs(sim.A))):
        raise RuntimeError("simulation plant and design model disagree on the shared states")
    return idx


def _reported(sys: ct.StateSpace, seats: Sequence[str], vehicle: Vehicle, name: str = "bus") -> ct.StateSpace:
    """``sys`` as a StateSpace with only the outputs of the reported ``seats`` (and device forces).

    Fewer outputs mean fewer Wk filters in the road-driven model: a 54-seat coach analysed at
    one seat has the states of one Wk filter, not 54.
    """
    wanted = {f"{sig}_{s}" for s in seats for sig in _SEAT_OUTPUTS}
    wanted |= {f"force_{s}" for s in vehicle.seat_names} | {f"force_absorber_{s}" for s in vehicle.seat_names}
    outs = [o for o in sys.output_labels if o in wanted]
    full = ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=sys.input_labels, outputs=sys.output_labels,
                 states=sys.state_labels, name=name)
    out = full[outs, list(sys.input_labels)]
    out = ct.ss(out.A, out.B, out.C, out.D, inputs=out.input_labels, outputs=out.output_labels,
                states=list(sys.state_labels), name=name)
    out.vehicle = vehicle
    return out


# ---------------------------------------------------------------------- statistics
def covariance_metrics(sys: ct.StateSpace, seats: Sequence[str], *, noise_inputs: Sequence[str] = NOISE_INPUTS,
                       band_hz: Sequence[float] | None = None, white_inputs: Sequence[str] = (),
                       ports: Mapping[str, tuple[str, str]] | None = None) -> dict[str, dict[str, float]]:
    """Stationary seat statistics of a (closed-loop) road-driven system, by :mod:`busctrl.analysis.covariance`.

    Parameters
    ----------
    sys : control.StateSpace
        Strictly stable, with the unit-intensity ``noise_inputs`` and outputs ``aw_<s>``,
        ``a_<s>``, ``travel_<s>`` and, for seats with a device, its force and rate.
    seats : sequence of str
    noise_inputs : sequence of str
        The road's white noises (unit intensity).
    band_hz : (float, float), optional
        Restrict the road noises to the road's band [Hz] (what a synthesized road holds);
        ``None``: the shaping filter's full spectrum.
    white_inputs : sequence of str
        Further independent unit-intensity white noises over all frequencies (sensor
        noise of an estimator); their covariance adds to the road's.
    ports : mapping, optional
        ``{seat: (force_output, rate_output)}`` for the power ``−E[force·rate]``; by default
        ``force_<s>`` with ``travel_rate_<s>`` where ``sys`` has a ``force_<s>`` output.

    Returns
    -------
    dict
        ``{seat: {metric: value}}`` for :data:`METRICS` (seats without a force: zero force
        and power).

    Raises
    ------
    ParameterError
        If ``sys`` is not strictly stable (:func:`busctrl.analysis.covariance.check_stable`) or an output
        has white-noise feedthrough.
    """
    labels = list(sys.output_labels)
    if ports is None:
        ports = {s: (f"force_{s}", f"travel_rate_{s}") for s in seats if f"force_{s}" in labels}
    names: list[str] = []
    for s in seats:
        names += [f"aw_{s}", f"a_{s}", f"travel_{s}"]
        if s in ports:
            names += list(ports[s])
    names = list(dict.fromkeys(names))
    Y = output_covariance(sys, names, inputs=list(noise_inputs), band_hz=band_hz)
    if white_inputs:
        Y = Y + output_covariance(sys, names, inputs=list(white_inputs), band_hz=None)  # over all frequencies
    k = {n: i for i, n in enumerate(names)}

    def rms(n: str) -> float:
        return float(np.sqrt(max(Y[k[n], k[n]], 0.0)))

    out = {}
    for s in seats:
        res = {WEIGHTED_ACCELERATION_RMS: rms(f"aw_{s}"), ACCELERATION_RMS: rms(f"a_{s}"),
               TRAVEL_RMS: rms(f"travel_{s}"), FORCE_RMS: 0.0, MEAN_POWER: 0.0}
        if s in ports:
            f, r = ports[s]
            res[FORCE_RMS], res[MEAN_POWER] = rms(f), float(-Y[k[f], k[r]])
        out[s] = res
    return out


def model_psd(cl: ct.StateSpace, seat: str, noise_inputs: Sequence[str], f_hz: np.ndarray = MODEL_PSD_F_HZ
              ) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD [(m/s²)²/Hz] of ``aw_<seat>`` of a loop driven by unit-intensity white noises.

    For the LQR and LQG loops, whose controllers act on the road-model states and so have
    no road-input form for :func:`busctrl.analysis.psd.response_psd`: ``2·Σ|H(j2πf)|²`` over the
    noise inputs; ``∫ psd df`` over all frequencies is the covariance's variance.
    """
    from busctrl.analysis.frequency import ModalResponse

    H = ModalResponse(cl, inputs=list(noise_inputs),
                      outputs=[f"aw_{seat}"])(2 * np.pi * np.asarray(f_hz, float))
    H = np.asarray(H).reshape(len(noise_inputs), -1)
    return np.asarray(f_hz, float), 2.0 * np.sum(np.abs(H) ** 2, axis=0)


def _model_psds(cl: ct.StateSpace, seats: Sequence[str], noise_inputs: Sequence[str]
                ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """:func:`model_psd` of every seat in one frequency-response evaluation (python-control's)."""
    f = MODEL_PSD_F_HZ
    sub = cl[[f"aw_{s}" for s in seats], list(noise_inputs)]
    H = np.asarray(ct.frequency_response(sub, 2 * np.pi * f, squeeze=False).complex)
    return {s: (f, 2.0 * np.sum(np.abs(H[k]) ** 2, axis=0)) for k, s in enumerate(seats)}


def record_statistics(t: np.ndarray, outputs: Mapping[str, np.ndarray], seats: Sequence[str], settle_s: float,
                      ports: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None
                      ) -> dict[str, dict[str, float]]:
    """Seat statistics of one simulated record, by :func:`busctrl.analysis.simulation.seat_statistics`.

    Parameters
    ----------
    t : ndarray, shape (n_t,)
        Uniform time grid [s], starting from rest.
    outputs : mapping
        ``z_<s>`` [m], ``a_<s>`` [m/s²], ``travel_<s>`` [m] per seat (shape (n_t,)).
    seats : sequence of str
    settle_s : float
        Start-up time cut *after* the Wk weighting of the whole record [s].
    ports : mapping, optional
        ``{seat: (force, rate)}`` records [N], [m/s] for force RMS and absorbed power.

    Returns
    -------
    dict
        ``{seat: {METRICS..., "vdv_m_s1_75", "min_absorbed_power_W"}}``
        (``min_absorbed_power_W`` over the whole record).
    """
    ports = {} if ports is None else ports
    names = [f"{q}_{s}" for s in seats for q in ("z", "a", "travel")]
    resp = ct.TimeResponseData(np.asarray(t, float), np.vstack([outputs[n] for n in names]), None, None,
                               output_labels=names, issiso=False)
    stats = seat_statistics(resp, seats, settle_s=settle_s)
    keep = t >= t[0] + settle_s - 1e-9 * (t[1] - t[0])
    out = {}
    for s in seats:
        d = {k: float(stats[s][k]) for k in (WEIGHTED_ACCELERATION_RMS, ACCELERATION_RMS,
                                              TRAVEL_RMS, VDV)}
        if s in ports:
            f, r = (np.asarray(x, float) for x in ports[s])
            d[FORCE_RMS] = float(np.sqrt(np.mean(f[keep] ** 2)))
            d[MEAN_POWER] = float(-np.mean(f[keep] * r[keep]))
            d["min_absorbed_power_W"] = float(np.min(-f * r))
        else:
            d[FORCE_RMS] = d[MEAN_POWER] = d["min_absorbed_power_W"] = 0.0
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

    return scipy.signal.welch(x, fs=fs, nperseg=min(len(x), int(8 * fs)))


def _keep_traces(res: StrategyResult, y: Mapping[str, np.ndarray], seats: Sequence[str], fs: float, n0: int,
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
        out[s][VDV] = res.simulation[s][VDV] if res.simulation else float("nan")
    return out


# ---------------------------------------------------------------------- designs
def best_passive_damping(model: ct.StateSpace, seat: str, c_nominal: float, c_range: tuple[float, float]
                         ) -> tuple[float, float]:
    """Constant seat damping [N·s/m] within ``c_range`` minimising the seat's Wk-weighted RMS.

    Evaluated on the road-driven ``model`` (built with the seat's damping ``c_nominal``):
    a damping ``c`` is the static feedback ``force = −(c − c_nominal)·travel_rate``, exact
    and cheap (one Lyapunov solution per evaluation, the road over the shaping filter's full
    spectrum: the Wk weighting leaves below 0.1 % of ``a_w`` outside the road band). Returns
    ``(c_best, aw_rms)`` with ``aw_rms`` of that full-spectrum objective.
    """
    i_tr = list(model.output_labels).index(f"travel_rate_{seat}")
    c_tr = np.asarray(model.C, float)[i_tr]
    force = f"force_{seat}"

    def aw(c: float) -> float:
        cl = closed_loop(model, (c - c_nominal) * c_tr[None, :], [force])
        # Full spectrum: one Lyapunov solution (the band-limited Gramian needs a matrix
        # logarithm); Wk removes the sub-band part of the weighted acceleration.
        return covariance_metrics(cl, [seat], ports={})[seat][WEIGHTED_ACCELERATION_RMS]

    # A coarse log grid first (the objective may have several local minima), then refine.
    grid = np.geomspace(c_range[0], c_range[1], 9)
    values = [aw(c) for c in grid]
    j = int(np.argmin(values))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
    res = scipy.optimize.minimize_scalar(lambda lc: aw(float(np.exp(lc))), bounds=(np.log(lo), np.log(hi)),
                                         method="bounded", options={"xatol": 1e-3})
    c_best = float(np.exp(res.x))
    return (c_best, float(res.fun)) if res.fun <= values[j] else (float(grid[j]), float(values[j]))


def _lqr(model: ct.StateSpace, seats: Sequence[str], weights: LQRWeights) -> LQRDesign:
    """:func:`~busctrl.controllers.lqr.lqr_design` for the named seats of ``model``."""
    return lqr_design(model, seats=tuple(seats), weights=weights)


# ---------------------------------------------------------------------- the setting
@dataclass
class _Setting:
    """Everything the strategies share: vehicle, seats, roads, settings and model caches."""

    vehicle: Vehicle
    seats: tuple[str, ...]
    road: Any
    t: np.ndarray
    fs: float
    settle_s: float
    road_profiles: list[RoadProfile]
    seeds: tuple[int, ...]
    noise: SensorNoise
    lqr_weights: LQRWeights
    semi_active_law: str
    semi_active_on_off: bool
    optimal_absorbers: dict[str, Absorber] | None
    sensor_seats: tuple[str, ...] = ()
    models: dict[Any, ct.StateSpace] = field(default_factory=dict)
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def n0(self) -> int:
        return round(self.settle_s * self.fs)

    @property
    def profiles(self) -> list[np.ndarray]:
        return [p.as_inputs() for p in self.road_profiles]

    def bus(self, vehicle: Vehicle | None = None, absorbers: Mapping[str, Absorber] | None = None) -> ct.StateSpace:
        v = self.vehicle if vehicle is None else vehicle
        observed = set(self.seats) | set(self.sensor_seats)  # the LQG may read seats it does not equip
        return _reported(seat_port_bus(v, absorbers), [x for x in v.seat_names if x in observed], v)

    def model(self, vehicle: Vehicle | None = None, absorbers: Mapping[str, Absorber] | None = None
              ) -> ct.StateSpace:
        """The road-driven model of the vehicle (cached)."""
        v = self.vehicle if vehicle is None else vehicle
        key = (v, tuple((absorbers or {}).items()))
        if key not in self.models:
            self.models[key] = road_driven_system(self.bus(v, absorbers), self.road, vehicle=v)
        return self.models[key]

    def damping_range(self, seat: str) -> tuple[float, float]:
        if seat not in self.ranges:
            self.ranges[seat] = damping_range(seat, self.vehicle)
        return self.ranges[seat]

    def absorbers(self) -> dict[str, Absorber]:
        """The H2-optimal absorbers of the reported seats (designed once)."""
        if self.optimal_absorbers is None:
            from busctrl.design.h2 import absorber_masses, h2_absorbers

            masses = absorber_masses(None, list(self.seats), self.vehicle)  # the paper's masses
            design = h2_absorbers(self.vehicle, masses=masses, seats=list(self.seats), n_starts=0)
            self.optimal_absorbers = dict(design.absorbers)
        return self.optimal_absorbers


# ---------------------------------------------------------------------- evaluations
def _linear(st: _Setting, name: str, description: str, system: ct.StateSpace, vehicle: Vehicle,
            details: dict[str, Any], ports: Mapping[str, tuple[str, str]] | None = None) -> StrategyResult:
    """A linear time-invariant strategy: ``system`` has the road inputs (the vehicle, with any linear devices).

    Covariance of its road-driven model, simulation by :func:`busctrl.analysis.simulation.simulate`
    (exact for a linear system), model PSD by :func:`busctrl.analysis.psd.response_psd`.
    """
    ports = {} if ports is None else dict(ports)
    res = StrategyResult(name, description, True, details=details)
    model = road_driven_system(system, st.road, vehicle=vehicle)
    try:
        check_stable(model)
    except ParameterError as exc:
        res.stable = False
        res.details["unstable"] = str(exc)
        return res
    res.covariance = covariance_metrics(model, st.seats, ports=ports, band_hz=model.band_hz)
    S = response_psd(system, MODEL_PSD_F_HZ, [f"aw_{s}" for s in st.seats], st.road, vehicle=vehicle)
    res.model_psd = {s: (MODEL_PSD_F_HZ, S[k]) for k, s in enumerate(st.seats)}
    names = [f"{q}_{s}" for s in st.seats for q in ("z", "a", "travel")]
    names += list(dict.fromkeys(sig for pair in ports.values() for sig in pair))
    per_seed = []
    for i, prof in enumerate(st.road_profiles):
        r = simulate(system, prof, outputs=names)
        y = {lab: np.asarray(r.outputs[j]) for j, lab in enumerate(names)}
        per_seed.append(record_statistics(st.t, y, st.seats, st.settle_s,
                                          {s: (y[f], y[v]) for s, (f, v) in ports.items() if s in st.seats}))
        if i == 0:
            _keep_traces(res, y, st.seats, st.fs, st.n0, st.t)
    res.simulation = _aggregate(per_seed)
    res.metrics = _headline(res, st.seats)
    return res


def _devices(st: _Setting, name: str, devices: Mapping[str, SeatDevice], description: str,
             details: dict[str, Any]) -> StrategyResult:
    """Seat devices: exactly (augmented plant) if all are linear and continuous; linear sampled devices
    by the covariance of the discretised loop and the fast step loop; any other by the fast step loop."""
    ports = {s: (device_force_name(s, d), "travel_rate_" + s if d.port == "seat" else "stroke_rate_" + s)
             for s, d in devices.items() if d.system is not None or d.stepper is not None}
    dt = 1.0 / st.fs
    for s, d in devices.items():
        check_rate(s, d, dt)
    sampled = {s: d for s, d in devices.items() if d.is_sampled}
    if all(d.is_linear for d in devices.values()) and not sampled:
        eq = equip(devices, st.vehicle)
        return _linear(st, name, description, _reported(eq, st.seats, eq.vehicle, name="equipped_bus"),
                       eq.vehicle, details, ports)
    plant_side = [s for s, d in devices.items() if d.is_linear and not d.is_sampled and d.nstates > 0]
    if plant_side:
        raise ParameterError(f"strategy {name!r}: continuous linear devices with states (at {plant_side}) cannot "
                             "share a strategy with sampled or nonlinear devices; discretise them "
                             "(control.sample_system) or give them their own strategy")
    p_bus, abs_bus = _bus_with_devices(st.vehicle, None, devices)
    shown = tuple(dict.fromkeys([*st.seats, *devices]))
    bus = _reported(seat_port_bus(p_bus, abs_bus), shown, p_bus)
    linear_sampled = bool(sampled) and len(sampled) == len(ports) and all(
        d.is_linear for d in sampled.values())
    res = StrategyResult(name, description, linear_sampled, details=dict(details))
    if sampled:
        res.details["sample_rate_hz"] = st.fs
        res.details["delay_samples"] = max(d.delay_samples for d in sampled.values())
    if linear_sampled:
        model = road_driven_system(bus, st.road, vehicle=p_bus)
        try:
            res.covariance, poles = sampled_covariance_metrics(model, sampled, st.seats, dt, band_hz=model.band_hz)
        except ParameterError as exc:
            res.stable = False
            res.details["unstable"] = str(exc)
            return res
        res.details["max_pole_abs"] = float(np.max(np.abs(poles)))
        res.details["covariance"] = "discretised loop at the sample instants, road in its band"
    plant = discretize(bus, dt, road_inputs=road_inputs(p_bus), force_inputs=[ports[s][0] for s in ports])
    names = [f"{q}_{s}" for s in st.seats for q in ("z", "a", "travel")]
    names = list(dict.fromkeys(names + [r for s, (_, r) in ports.items() if s in st.seats]))
    try:
        y_all, u_all, _ = simulate_device_batch(plant, devices, np.stack(st.profiles), outputs=names, bus=bus)
    except FloatingPointError as exc:
        res.stable = False
        res.details["unstable"] = str(exc)
        return res
    forces = list(ports)
    per_seed = []
    for i in range(y_all.shape[0]):
        y = {lab: y_all[i, j] for j, lab in enumerate(names)}
        per_seed.append(record_statistics(st.t, y, st.seats, st.settle_s,
                                          {s: (u_all[i, forces.index(s)], y[r]) for s, (_, r) in ports.items()
                                           if s in st.seats}))
        if i == 0:
            _keep_traces(res, y, st.seats, st.fs, st.n0, st.t)
    res.simulation = _aggregate(per_seed)
    res.metrics = _headline(res, st.seats)
    return res


def _run_passive(st: _Setting, name: str) -> StrategyResult:
    return _linear(st, name, f"{st.vehicle.name} as built", st.bus(), st.vehicle, {})


def _run_paper_absorber(st: _Setting, name: str) -> StrategyResult:
    missing = [s for s in st.seats if s not in PAPER_ABSORBERS]
    if missing:
        raise ParameterError(f"strategy 'paper_absorber': the eq. 24 absorbers exist for seats "
                             f"{list(PAPER_ABSORBERS)} only, not {missing}")
    absorbers = {s: PAPER_ABSORBERS[s] for s in st.vehicle.seat_names if s in PAPER_ABSORBERS}
    return _linear(st, name, "eq. 24 absorbers", st.bus(absorbers=absorbers), st.vehicle,
                   {"absorbers": absorbers})


def _run_optimal_absorber(st: _Setting, name: str) -> StrategyResult:
    absorbers = st.absorbers()
    return _linear(st, name, "H2-optimal absorbers", st.bus(absorbers=absorbers), st.vehicle,
                   {"absorbers": absorbers})


def _run_best_passive_seat(st: _Setting, name: str) -> StrategyResult:
    base = st.model()
    best = {s: best_passive_damping(base, s, st.vehicle.seat(s).damping, st.damping_range(s)) for s in st.seats}
    v_best = st.vehicle.with_values({f"seats.{s}.damping": best[s][0] for s in st.seats})
    return _linear(st, name, "best constant seat damping within the semi-active range", st.bus(v_best), v_best,
                   {"damping_N_s_m": {s: best[s][0] for s in st.seats},
                    "range_N_s_m": {s: list(st.damping_range(s)) for s in st.seats}})


def _run_skyhook(st: _Setting, name: str) -> StrategyResult:
    devices = {s: semi_active_damper(s, st.semi_active_law, vehicle=st.vehicle, on_off=st.semi_active_on_off)
               for s in st.seats}
    return _devices(st, name, devices, f"semi-active seat damper, {devices[st.seats[0]].label}",
                    {s: dict(devices[s].info) for s in st.seats})


def _run_semi_active_absorber(st: _Setting, name: str) -> StrategyResult:
    ab = st.absorbers()
    devices = {s: semi_active_absorber(ab[s], "skyhook", c_sky=2 * ab[s].damping, c_min=ab[s].damping / 2,
                                       c_max=3 * ab[s].damping) for s in st.seats}
    return _devices(st, name, devices, "H2 absorbers with a skyhook-controlled damper",
                    {s: dict(devices[s].info) for s in st.seats})


def _run_clipped_optimal(st: _Setting, name: str) -> StrategyResult:
    seats = st.seats
    v_min = st.vehicle.with_values({f"seats.{s}.damping": st.damping_range(s)[0] for s in seats})
    model_min = st.model(v_min)
    sdesign = _lqr(model_min, seats, SEMI_ACTIVE_WEIGHTS)
    c_lo = np.array([st.damping_range(s)[0] for s in seats])[:, None]  # (seats, records)
    c_hi = np.array([st.damping_range(s)[1] for s in seats])[:, None]

    def realise(f_des: np.ndarray, v_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = clipped_damping(f_des, v_rel, c_min=c_lo, c_max=c_hi)
        # The vehicle already has c_min; the controllable part adds (c − c_min).
        return -(c - c_lo) * v_rel, -c * v_rel

    res = StrategyResult(name, "clipped-optimal semi-active seat damper (tracks an LQR force when dissipative)",
                         False, details={"range_N_s_m": {s: list(st.damping_range(s)) for s in seats},
                                         "weights": dict(SEMI_ACTIVE_WEIGHTS.__dict__),
                                         "max_pole_real_rad_s": float(np.max(sdesign.poles.real))})
    res.stable = sdesign.stable
    if res.stable:
        _simulate_state_feedback(res, sdesign, model_min, v_min, st.profiles, st.t, seats, st.fs, st.n0, realise,
                                 settle_s=st.settle_s)
    return res


def _run_lqr(st: _Setting, name: str) -> StrategyResult:
    model = st.model()
    design = _lqr(model, st.seats, st.lqr_weights)
    res = _evaluate_lqr(design, model, st.vehicle, st.profiles, st.t, st.seats, st.fs, st.n0, settle_s=st.settle_s)
    res.name = name
    return res


def _run_lqg(st: _Setting, name: str) -> StrategyResult:
    model = st.model()
    gdesign = lqg_design(model, seats=st.seats, weights=st.lqr_weights, noise=st.noise,
                         sensor_seats=st.sensor_seats or st.seats)
    res = _evaluate_lqg(gdesign, model, st.vehicle, st.profiles, st.t, st.seats, st.fs, st.n0, st.seeds,
                        settle_s=st.settle_s)
    res.name = name
    return res


@dataclass(frozen=True)
class Strategy:
    """A built-in strategy: its design and device, run on a shared setting.

    Attributes
    ----------
    name, description : str
    run : callable ``(setting, name) -> StrategyResult``
    default : bool
        Run by :func:`compare_strategies` when no strategies are given.
    """

    name: str
    description: str
    run: Callable[[_Setting, str], StrategyResult]
    default: bool = True


#: The built-in strategies, by name, in their default order.
REGISTRY: dict[str, Strategy] = {s.name: s for s in (
    Strategy("passive", "the vehicle as built", _run_passive),
    Strategy("paper_absorber", "eq. 24 absorbers", _run_paper_absorber),
    Strategy("optimal_absorber", "H2-optimal absorbers", _run_optimal_absorber),
    Strategy("best_passive_seat", "best constant seat damping within the semi-active range", _run_best_passive_seat),
    Strategy("semi_active_skyhook", "seat-local semi-active damper", _run_skyhook),
    Strategy("semi_active", "clipped-optimal semi-active seat damper", _run_clipped_optimal),
    Strategy("lqr", "full-state LQR seat actuator(s)", _run_lqr),
    Strategy("lqg", "LQR gain on a Kalman estimate from noisy seat sensors", _run_lqg),
    Strategy("hinf", "H-infinity seat actuator(s) from seat acceleration and travel", _run_hinf, default=False),
    Strategy("semi_active_absorber", "H2 absorbers with a skyhook-controlled damper", _run_semi_active_absorber,
             default=False),
)}
#: Strategies run by default.
STRATEGIES: tuple[str, ...] = tuple(n for n, s in REGISTRY.items() if s.default)
#: Every built-in strategy.
ALL_STRATEGIES: tuple[str, ...] = tuple(REGISTRY)

StrategySpec = str | SeatDevice | ct.InputOutputSystem


def _is_stepper(obj: Any) -> bool:
    return all(hasattr(obj, a) for a in ("reset", "step", "inputs", "dt"))


def _strategy_items(strategies: Any) -> list[tuple[str, StrategySpec]]:
    if strategies is None:
        return [(n, n) for n in STRATEGIES]
    if isinstance(strategies, (str, SeatDevice, ct.InputOutputSystem)) or _is_stepper(strategies):
        strategies = [strategies]
    if isinstance(strategies, Mapping):
        items = [(str(k), v) for k, v in strategies.items()]
    else:
        items, k = [], 0
        for spec in strategies:
            if isinstance(spec, str):
                items.append((spec, spec))
            else:
                k += 1
                items.append((f"device_{k}", spec))
    if not items:
        raise ParameterError("strategies: need at least one strategy")
    names = [n for n, _ in items]
    if len(set(names)) != len(names):
        raise ParameterError(f"strategies: names must be distinct, got {names}")
    for n, spec in items:
        if isinstance(spec, str) and spec not in REGISTRY:
            raise ParameterError(f"strategies[{n!r}] = {spec!r}: unknown strategy; built-in ones are "
                                 f"{list(REGISTRY)}, or give a SeatDevice or a StateSpace/TransferFunction device")
        if not (isinstance(spec, (str, SeatDevice, ct.InputOutputSystem)) or _is_stepper(spec)):
            from busctrl.signals import describe_system

            raise ParameterError(f"strategies[{n!r}] = {describe_system(spec)}: expected a built-in name, a "
                                 "SeatDevice, a python-control system or a step device (inputs, dt, reset(), step())")
    return items


def _run_spec(st: _Setting, name: str, spec: StrategySpec) -> StrategyResult:
    if isinstance(spec, str):
        return REGISTRY[spec].run(st, name)
    device, at = as_seat_device(spec, st.vehicle)
    seats = st.seats if at is None else (at,)
    description = device.label or f"user device ({type(device.system).__name__})"
    return _devices(st, name, {s: device for s in seats}, description,
                    {"seats": list(seats), "states": device.nstates})


# ---------------------------------------------------------------------- the comparison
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
    """Evaluate strategies on a vehicle and the paper's road; see the module docstring.

    Parameters
    ----------
    seats : str or sequence of str, optional
        Seats that get the devices / actuators and whose metrics are reported (names of
        ``vehicle``'s seats); all of them by default.
    vehicle : Vehicle, BusParameters, file or example name, optional
        :func:`busctrl.model.vehicle.as_vehicle`; the paper's bus by default.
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
    v = as_vehicle(vehicle)
    seats_t = v.check_seats(seats)
    items = _strategy_items(strategies)
    if not seeds:
        raise ParameterError("seeds: need at least one seed")
    if not (math.isfinite(duration_s) and math.isfinite(settle_s) and duration_s > settle_s >= 0):
        raise ParameterError(f"duration_s = {duration_s!r} s must be finite and exceed settle_s = {settle_s!r} s")
    from busctrl.road.shaping import check_road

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
    st = _Setting(v, seats_t, road, t, fs, float(settle_s),
                  [synthesize(road, t, vehicle=v, rng=int(seed)) for seed in seeds], tuple(int(s) for s in seeds),
                  noise, LQRWeights() if lqr_weights is None else lqr_weights, semi_active_law, semi_active_on_off,
                  None if optimal_absorbers is None else v.check_absorbers(optimal_absorbers), sensors_t)
    from tqdm.auto import tqdm

    results: dict[str, StrategyResult] = {}
    bar = tqdm(items, desc="compare", unit="strategy", disable=None if progress else True, leave=False)
    for name, spec in bar:
        bar.set_postfix_str(name)
        results[name] = _run_spec(st, name, spec)
    return Comparison(seats_t, results, st.seeds, float(duration_s), fs, v.name, tuple(road.band_hz))


def _front_wheels(vehicle: Vehicle) -> list[str]:
    """The front-most axle's wheel names, left then right (the road they see is measured)."""
    delays = vehicle.wheel_delays(1.0)
    front = min(vehicle.axles, key=lambda a: delays[f"{a.name}_left"]).name
    return [f"{front}_left", f"{front}_right"]


def _road_observer(model: ct.StateSpace, fs: float, vehicle: Vehicle
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Steady-state Kalman estimator of the road-model states from the measured front road.

    Returns ``(F, K, H, idx)``: discrete road-model transition, filter gain, measurement
    matrix (road and road rate under the front-axle wheels, left then right) and the state
    indices of the road model in ``model``.
    """
    from busctrl.controllers.lqg import discrete_noise_covariance

    labels = list(model.state_labels)
    idx = np.array([i for i, s in enumerate(labels) if s.startswith(("road_", "delay_"))])
    A = np.asarray(model.A)[np.ix_(idx, idx)]
    iw = [list(model.input_labels).index(u) for u in NOISE_INPUTS]
    Bw = np.asarray(model.B)[np.ix_(idx, iw)]
    meas = [f"{q}_{w}" for w in _front_wheels(vehicle) for q in ("road", "road_rate")]
    H = np.asarray(model.C)[np.ix_([list(model.output_labels).index(m) for m in meas], idx)]
    F, Qd = discrete_noise_covariance(A, Bw, 1.0 / fs)
    # The road is measured almost exactly: a tiny noise keeps the Riccati equation regular;
    # kalman_gain checks the solution's residual (and falls back to SLICOT) as for every gain.
    Rd = np.diag([1e-10, 1e-8, 1e-10, 1e-8])
    _, sol = kalman_gain(F, np.eye(len(idx)), H, Qd, Rd, discrete=True, what="road estimator")
    P = sol.X
    K = np.linalg.solve(H @ P @ H.T + Rd, H @ P).T
    return F, K, H, idx


def _evaluate_lqr(design: LQRDesign, model: ct.StateSpace, vehicle: Vehicle | BusParameters | None,
                  profiles: list[np.ndarray], t: np.ndarray, seats: Sequence[str], fs: float, n0: int, *,
                  settle_s: float | None = None) -> StrategyResult:
    res = StrategyResult("lqr", "full-state LQR seat actuator(s)", True,
                         details={"weights": _plain(design.weights.__dict__),
                                  "max_pole_real_rad_s": float(np.max(design.poles.real))})
    cl = closed_loop(model, design.gain, design.forces)
    res.stable = design.stable and is_stable(cl)
    if not res.stable:
        res.details["unstable"] = True
        return res
    res.covariance = covariance_metrics(cl, seats, band_hz=getattr(model, "band_hz", None))
    res.model_psd = _model_psds(cl, seats, NOISE_INPUTS)
    _simulate_state_feedback(res, design, model, as_vehicle(vehicle), profiles, t, seats, fs, n0, None,
                             settle_s=settle_s)
    return res


def _simulate_state_feedback(res: StrategyResult, design: LQRDesign, model: ct.StateSpace, vehicle: Vehicle,
                             profiles: list[np.ndarray], t: np.ndarray, seats: Sequence[str], fs: float, n0: int,
                             realise: Any, *, settle_s: float | None = None) -> None:
    """Simulate ``f = −K x`` (bus and Wk states exact, road-model states estimated).

    ``realise(f_desired, travel_rate) -> (applied, reported)`` turns the desired forces
    into the forces applied at the bus inputs and those reported (``None``: both desired).
    """
    settle_s = n0 / fs if settle_s is None else settle_s
    sim_sys = road_input_plant(_reported(seat_port_bus(vehicle), seats, vehicle), vehicle=vehicle)
    idx = _state_map(model, sim_sys)
    K_sim = design.gain[:, idx]
    F_r, K_r, H_r, idx_r = _road_observer(model, fs, vehicle)
    K_road = design.gain[:, idx_r]
    r_names = road_inputs(vehicle)
    plant = discretize(sim_sys, 1.0 / fs, road_inputs=r_names, force_inputs=design.forces)
    i_rate = plant.output_index([f"travel_rate_{s}" for s in design.seats])
    i_meas = [r_names.index(f"{q}_{w}") for w in _front_wheels(vehicle) for q in ("road", "road_rate")]
    roads = np.stack(profiles)  # every road at once: (n_records, n_road, n_t)
    n_b, n_t = roads.shape[0], roads.shape[2]
    meas = np.ascontiguousarray(roads[:, i_meas, :].transpose(2, 1, 0))  # (n_t, 4, n_records)
    reported = np.zeros((n_t, len(design.seats), n_b))
    xr = np.zeros((len(idx_r), n_b))

    def controller(k: int, y: np.ndarray, x: np.ndarray) -> np.ndarray:
        nonlocal xr
        if k:
            xr = F_r @ xr
        xr = xr + K_r @ (meas[k] - H_r @ xr)
        f = -(K_sim @ x + K_road @ xr)
        if realise is None:
            reported[k] = f
            return f
        applied, reported[k] = realise(f, y)
        return applied

    names = list(dict.fromkeys([f"{q}_{s}" for s in seats for q in ("z", "a", "travel", "travel_rate")]
                               + [f"travel_rate_{s}" for s in design.seats]))
    y_all, _, _ = run_closed_loop_batch(plant, roads, controller, measured=i_rate, outputs=names)
    per_seed = []
    for i in range(n_b):
        y = {lab: y_all[i, j] for j, lab in enumerate(names)}
        per_seed.append(record_statistics(t, y, seats, settle_s, {s: (reported[:, j, i], y[f"travel_rate_{s}"])
                                                                  for j, s in enumerate(design.seats)}))
        if i == 0:
            _keep_traces(res, y, seats, fs, n0, t)
    res.simulation = _aggregate(per_seed)
    res.metrics = _headline(res, seats)


def _evaluate_lqg(design: LQGDesign, model: ct.StateSpace, vehicle: Vehicle, profiles: list[np.ndarray],
                  t: np.ndarray, seats: Sequence[str], fs: float, n0: int, seeds: Sequence[int], *,
                  settle_s: float | None = None) -> StrategyResult:
    description = ("LQR gain on a discrete steady-state Kalman estimate from the noisy sensors "
                   + ", ".join(design.sensors))
    res = StrategyResult("lqg", description, True,
                         details={"sensors": list(design.sensors), "noise_std": design.noise_std.tolist(),
                                  "max_regulator_pole_abs": float(np.max(np.abs(design.regulator_poles))),
                                  "max_estimator_pole_abs": float(np.max(np.abs(design.estimator_poles))),
                                  "regulator_riccati_residual": float(design.lqr.riccati_residual),
                                  "filter_riccati_residual": float(design.filter_residual),
                                  "continuous_filter_riccati_residual": float(design.continuous_filter_residual)})
    settle_s = n0 / fs if settle_s is None else settle_s
    cl = lqg_closed_loop(model, design)
    res.stable = design.stable and is_stable(cl)
    if not res.stable:
        res.details["unstable"] = True
        return res
    res.covariance = covariance_metrics(cl, seats, band_hz=getattr(model, "band_hz", None),
                                        white_inputs=[u for u in cl.input_labels if u not in NOISE_INPUTS])
    res.model_psd = _model_psds(cl, seats, cl.input_labels)
    sensed = {name.rsplit("_", 1)[-1] for name in design.sensors}  # sensors are <signal>_<seat>
    observed = [x for x in vehicle.seat_names if x in set(seats) | sensed]
    sim_sys = _reported(seat_port_bus(vehicle), observed, vehicle)
    plant = discretize(sim_sys, design.dt, road_inputs=road_inputs(vehicle), force_inputs=design.lqr.forces)
    i_sens = plant.output_index(design.sensors)
    K = design.lqr.gain
    roads = np.stack(profiles)
    n_b, n_t = roads.shape[0], roads.shape[2]
    # the sensor noise of each road's record, as filterpy's steady-state filter sees it
    noise = np.stack([np.random.default_rng(10_000 + int(seed)).standard_normal((len(i_sens), n_t))
                      * design.noise_std[:, None] for seed in seeds[:n_b]]).transpose(2, 1, 0)
    noise = np.ascontiguousarray(noise)  # (n_t, n_sensors, n_records)
    F, G_u, H, Kf, D_u = design.F, design.G_u, design.H, design.kalman_gain, design.D_u
    xh = np.zeros((F.shape[0], n_b))
    u_prev = np.zeros((len(design.lqr.forces), n_b))

    def controller(k: int, y: np.ndarray, x: np.ndarray) -> np.ndarray:
        # filterpy's predict_steadystate / update_steadystate, for every record at once
        nonlocal xh, u_prev
        z = y + noise[k] - D_u @ u_prev
        if k:
            xh = F @ xh + G_u @ u_prev
        xh = xh + Kf @ (z - H @ xh)
        u_prev = -K @ xh
        return u_prev

    names = list(dict.fromkeys([f"{q}_{s}" for s in seats for q in ("z", "a", "travel", "travel_rate")]
                               + [f"travel_rate_{s}" for s in design.lqr.seats]))
    y_all, u_all, _ = run_closed_loop_batch(plant, roads, controller, measured=i_sens, outputs=names)
    per_seed = []
    for i in range(n_b):
        y = {lab: y_all[i, j] for j, lab in enumerate(names)}
        per_seed.append(record_statistics(t, y, seats, settle_s, {s: (u_all[i, j], y[f"travel_rate_{s}"])
                                                                  for j, s in enumerate(design.lqr.seats)}))
        if i == 0:
            _keep_traces(res, y, seats, fs, n0, t)
    res.simulation = _aggregate(per_seed)
    res.metrics = _headline(res, seats)
    return res
