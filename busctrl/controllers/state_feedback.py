"""The LQR, clipped-optimal and LQG loops of the comparison: covariance and batched simulation.

:func:`_evaluate_lqr`
    Full-state LQR: covariance of the closed loop on the road-driven model, model PSD, and a
    simulation (:func:`_simulate_state_feedback`).
:func:`_simulate_state_feedback`
    ``f = −K x`` stepped on every road at once: the vehicle and Wk states read exactly, the
    road-model states (shaping filter, Padé delays) from a steady-state Kalman estimate
    driven by the measured front-axle road (:func:`_road_observer`); an optional
    ``realise`` turns the desired force into the applied one (the clipped-optimal damper).
:func:`_evaluate_lqg`
    The LQR gain on the discrete Kalman estimate of :func:`busctrl.controllers.lqg.lqg_design`:
    covariance of the continuous LQG loop with the sensor noise white over all frequencies,
    and the discrete filter stepped with noisy sensors on every road at once (the noise of
    each road's record drawn from ``10_000 + seed``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import control as ct
import numpy as np

from busctrl.analysis.covariance import NOISE_INPUTS
from busctrl.controllers.devices import seat_port_bus
from busctrl.controllers.discretization import discrete_noise_covariance
from busctrl.controllers.evaluation import (
    StrategyResult,
    _aggregate,
    _headline,
    _keep_traces,
    _model_psds,
    covariance_metrics,
    record_statistics,
)
from busctrl.controllers.intersample import SampledController
from busctrl.controllers.lqg import LQGDesign, lqg_closed_loop
from busctrl.controllers.lqr import LQRDesign, closed_loop, is_stable
from busctrl.controllers.plants import _reported, _state_map, road_input_plant
from busctrl.controllers.reference import lqg_controller, lqr_controller, sampled_controller_metrics
from busctrl.controllers.riccati import kalman_gain
from busctrl.controllers.stepping import discretize, run_closed_loop_batch
from busctrl.errors import ParameterError
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.plain import plain
from busctrl.road.inputs import road_inputs

__all__: list[str] = []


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


def _score_sampled(res: StrategyResult, reference: ct.StateSpace, ctrl: SampledController, forces: Sequence[str],
                   seats: Sequence[str], dt: float) -> bool:
    """``res.covariance`` of the sampled loop on the reference plant; False (and ``res`` unstable) if unstable."""
    try:
        res.covariance, poles = sampled_controller_metrics(reference, ctrl, forces, seats, dt,
                                                           band_hz=getattr(reference, "band_hz", None))
    except ParameterError as exc:
        res.stable = False
        res.details["unstable"] = str(exc)
        return False
    res.details["max_sampled_pole_abs"] = float(np.max(np.abs(poles)))
    res.details["reference_pade_order"] = int(max(getattr(reference, "pade_order", {0: 0}).values() or [0]))
    res.details["covariance"] = "the controller as it runs, sampled, on the reference plant, in continuous time"
    return True


def _evaluate_lqr(design: LQRDesign, model: ct.StateSpace, vehicle: Vehicle | BusParameters | None,
                  profiles: list[np.ndarray], t: np.ndarray, seats: Sequence[str], fs: float, n0: int, *,
                  settle_s: float | None = None, reference: ct.StateSpace | None = None) -> StrategyResult:
    """The full-state LQR ``design`` on ``model``: covariance, model PSD and simulation on the ``profiles``.

    ``reference``: the plant the covariance is scored on (:mod:`busctrl.controllers.reference`), the
    controller as it runs (vehicle and Wk states read at ``fs``, road-model states estimated from
    the measured front road, force held); ``None``: the closed loop on the design ``model``.
    """
    res = StrategyResult("lqr", "full-state LQR seat actuator(s)", True,
                         details={"weights": plain(design.weights.__dict__),
                                  "max_pole_real_rad_s": float(np.max(design.poles.real))})
    cl = closed_loop(model, design.gain, design.forces)
    res.stable = design.stable and is_stable(cl)
    if not res.stable:
        res.details["unstable"] = True
        return res
    if reference is None:
        res.covariance = covariance_metrics(cl, seats, band_hz=getattr(model, "band_hz", None))
    else:
        v = as_vehicle(vehicle)
        front = [f"{q}_{w}" for w in _front_wheels(v) for q in ("road", "road_rate")]
        ctrl = lqr_controller(design.gain, list(model.state_labels), reference, _road_observer(model, fs, v), front,
                              design.forces)
        if not _score_sampled(res, reference, ctrl, design.forces, seats, 1.0 / fs):
            return res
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
                  settle_s: float | None = None, reference: ct.StateSpace | None = None) -> StrategyResult:
    """The LQG ``design`` on ``model``: covariance and simulation of the discrete filter.

    ``reference``: the plant the covariance is scored on (:mod:`busctrl.controllers.reference`),
    the discrete filter as it runs; ``None``: the continuous LQG loop on the design ``model``.
    """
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
    if reference is None:
        res.covariance = covariance_metrics(cl, seats, band_hz=getattr(model, "band_hz", None),
                                            white_inputs=[u for u in cl.input_labels if u not in NOISE_INPUTS])
    elif not _score_sampled(res, reference, lqg_controller(design, reference), design.lqr.forces, seats, design.dt):
        return res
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
