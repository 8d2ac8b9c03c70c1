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

from collections.abc import Mapping
from typing import Any

import control as ct
import numpy as np

from busctrl.analysis.covariance import check_stable, road_driven_system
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
