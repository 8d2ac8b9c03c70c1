"""Evaluating a vehicle with seat devices (or any linear plant with road inputs) on the shared setting.

:func:`_linear`
    A linear time-invariant plant (the vehicle, passive or with linear continuous devices
    joined to it): covariance of its road-driven model, simulation by
    :func:`busctrl.analysis.simulation.simulate` (exact for a linear system), model PSD by
    :func:`busctrl.analysis.psd.response_psd`.
:func:`_devices`
    Seat devices of any kind: linear continuous ones exactly (by :func:`_linear` of the
    augmented plant); linear sampled ones by the covariance of the discretised loop
    (:func:`busctrl.controllers.sampled.sampled_covariance_metrics`) and the fast step loop;
    any other by the fast step loop (:func:`busctrl.controllers.stepping.simulate_device_batch`).

Both return a :class:`~busctrl.controllers.evaluation.StrategyResult`, unstable loops
flagged instead of simulated.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import control as ct
import numpy as np

from busctrl.analysis.covariance import check_stable
from busctrl.analysis.psd import response_psd
from busctrl.analysis.simulation import simulate
from busctrl.controllers.devices import SeatDevice, _bus_with_devices, device_force_name, equip, seat_port_bus
from busctrl.controllers.evaluation import (
    MODEL_PSD_F_HZ,
    StrategyResult,
    _aggregate,
    _headline,
    _keep_traces,
    covariance_metrics,
    record_statistics,
)
from busctrl.controllers.plants import _reported
from busctrl.controllers.reference import exact_delay_error
from busctrl.controllers.sampled import check_rate, sampled_covariance_metrics
from busctrl.controllers.setting import _Setting
from busctrl.controllers.stepping import discretize, simulate_device_batch
from busctrl.errors import ParameterError
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import road_inputs

__all__: list[str] = []


def _linear(st: _Setting, name: str, description: str, system: ct.StateSpace, vehicle: Vehicle,
            details: dict[str, Any], ports: Mapping[str, tuple[str, str]] | None = None) -> StrategyResult:
    """A linear time-invariant strategy: ``system`` has the road inputs (the vehicle, with any linear devices).

    Covariance of its road-driven model, simulation by :func:`busctrl.analysis.simulation.simulate`
    (exact for a linear system), model PSD by :func:`busctrl.analysis.psd.response_psd`.
    """
    ports = {} if ports is None else dict(ports)
    res = StrategyResult(name, description, True, details=details)
    model = st.reference(vehicle, bus=system)
    try:
        check_stable(model)
    except ParameterError as exc:
        res.stable = False
        res.details["unstable"] = str(exc)
        return res
    res.covariance = covariance_metrics(model, st.seats, ports=ports, band_hz=model.band_hz)
    res.details["reference_pade_order"] = st.reference_order
    res.details["pade_error_vs_exact_delay_percent"] = {
        s: e / 2 for s, e in exact_delay_error(system, st.road, vehicle, st.seats, st.reference_order).items()}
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
    rates = {float(d.dt) for d in sampled.values()}  # type: ignore[arg-type]
    linear_sampled = bool(sampled) and len(sampled) == len(ports) and len(rates) == 1 and all(
        d.is_linear for d in sampled.values())
    res = StrategyResult(name, description, linear_sampled, details=dict(details))
    if sampled:
        res.details["sample_rate_hz"] = {s: 1.0 / float(d.dt) for s, d in sampled.items()}  # type: ignore[arg-type]
        res.details["delay_samples"] = max(d.delay_samples for d in sampled.values())
    if linear_sampled:
        model = st.reference(p_bus, bus=bus)
        res.details["reference_pade_order"] = st.reference_order
        try:
            res.covariance, poles = sampled_covariance_metrics(model, sampled, st.seats, rates.pop(),
                                                               band_hz=model.band_hz)
        except ParameterError as exc:
            res.stable = False
            res.details["unstable"] = str(exc)
            return res
        res.details["max_pole_abs"] = float(np.max(np.abs(poles)))
        res.details["covariance"] = ("sampled loop in continuous time (between the samples included), "
                                     "road in its band")
    _simulate_stepped(res, st, bus, p_bus, devices, ports, fine=bool(sampled))
    res.metrics = _headline(res, st.seats)
    return res


#: The internal step of the simulation of sampled devices is at most this [s]: the statistics are
#: those of the continuous-time record (the response between the device's samples), not of its samples.
FINE_STEP_S: float = 2.5e-4


def _fine_profiles(st: _Setting, substeps: int) -> tuple[np.ndarray, np.ndarray]:
    """The roads on a grid ``substeps`` times finer, linear between the samples (what the plant sees)."""
    if substeps == 1:
        return st.t, np.stack(st.profiles)
    t_f = st.t[0] + np.arange(len(st.t) * substeps) / (st.fs * substeps)
    roads = np.stack(st.profiles)
    fine = np.empty((*roads.shape[:2], len(t_f)))
    for b in range(roads.shape[0]):
        for j in range(roads.shape[1]):
            fine[b, j] = np.interp(t_f, st.t, roads[b, j])
    return t_f, fine


def _simulate_stepped(res: StrategyResult, st: _Setting, bus: ct.StateSpace, p_bus: Vehicle,
                      devices: Mapping[str, SeatDevice], ports: Mapping[str, tuple[str, str]], *, fine: bool) -> None:
    """The fast step loop on every road at once; with sampled devices at a fine internal step.

    ``fine``: step at ``1/fs/L`` (``L`` the smallest whole number giving at most
    :data:`FINE_STEP_S`), each sampled device at its own rate, the force held between its
    samples; an output with a force feedthrough is recorded at a switching instant as the
    mean of its two one-sided values (so that the record's mean square is the trapezoidal
    rule of the continuous one). The traces kept for the figure are at the comparison's rate.
    """
    substeps = max(1, math.ceil(1.0 / (st.fs * FINE_STEP_S) - 1e-9)) if fine else 1
    t_f, roads = _fine_profiles(st, substeps)
    fs_f = st.fs * substeps
    plant = discretize(bus, 1.0 / fs_f, road_inputs=road_inputs(p_bus), force_inputs=[ports[s][0] for s in ports])
    names = [f"{q}_{s}" for s in st.seats for q in ("z", "a", "travel")]
    names = list(dict.fromkeys(names + [r for s, (_, r) in ports.items() if s in st.seats]))
    try:
        y_all, u_all, _ = simulate_device_batch(plant, devices, roads, outputs=names, bus=bus)
    except FloatingPointError as exc:
        res.stable = False
        res.details["unstable"] = str(exc)
        return
    if fine:
        du = np.diff(u_all, axis=2, prepend=0.0)  # (records, forces, n_t): the force's jumps
        Du = plant.D_u[plant.output_index(names)]
        y_all = y_all - 0.5 * np.einsum("jf,bft->bjt", Du, du)
        res.details["simulation_step_s"] = 1.0 / fs_f
    forces = list(ports)
    per_seed = []
    for i in range(y_all.shape[0]):
        y = {lab: y_all[i, j] for j, lab in enumerate(names)}
        per_seed.append(record_statistics(t_f, y, st.seats, st.settle_s,
                                          {s: (u_all[i, forces.index(s)], y[r]) for s, (_, r) in ports.items()
                                           if s in st.seats}))
        if i == 0:
            _keep_traces(res, {k: v[::substeps] for k, v in y.items()}, st.seats, st.fs, st.n0, st.t)
    res.simulation = _aggregate(per_seed)
