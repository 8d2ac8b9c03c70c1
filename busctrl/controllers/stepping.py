"""Fixed-step simulation of a linear plant under per-step (possibly nonlinear) controllers.

The plant is discretised exactly (:func:`discretize`, by
:func:`~busctrl.controllers.discretization.hold_discretization`): road inputs first-order
hold (they are known samples of a smooth profile), controller forces zero-order hold (the
force computed at ``t_k`` is applied over ``[t_k, t_k+1)``). At each step the controller
sees the plant outputs at ``t_k`` computed with the *previous* force (what a sensor reads
before the new command), and returns the new force.

:func:`run_closed_loop` and :func:`run_closed_loop_batch` step any controller callback (one
record, or several records at once); :func:`simulate_device_batch` and
:func:`simulate_devices` step seat devices (each kind stepped as
:func:`busctrl.controllers.sampled.device_runner` says) on the bus: the fast step loop.

Arrays follow python-control's convention: signals × time.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from busctrl.analysis.simulation import modal_foh_response
from busctrl.controllers.devices import SeatDevice, _bus_with_devices, device_force_name, seat_port_bus
from busctrl.controllers.discretization import hold_discretization
from busctrl.controllers.sampled import check_rate, device_runner
from busctrl.model.absorber import Absorber
from busctrl.model.bus import Bus, as_bus
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import road_inputs

__all__ = ["DiscretePlant", "discretize", "run_closed_loop", "run_closed_loop_batch", "simulate_device_batch",
           "simulate_devices"]


@dataclass(frozen=True)
class DiscretePlant:
    """Exact discretisation of ``x' = A x + B_r r + B_u u``, ``y = C x + D_r r + D_u u``.

    Attributes
    ----------
    dt : float
        Sample time [s].
    phi : ndarray, shape (n, n)
        ``exp(A dt)``.
    gamma_r, gamma_r_slope : ndarray, shape (n, n_r)
        First-order-hold road terms: ``x+ = phi x + gamma_r r_k + gamma_r_slope (r_k+1 − r_k) + gamma_u u_k``.
    gamma_u : ndarray, shape (n, n_u)
        Zero-order-hold force term.
    C, D_r, D_u : ndarray
        Output matrices.
    outputs, road_inputs, force_inputs : tuple of str
        Signal names.
    """

    dt: float
    phi: np.ndarray
    gamma_r: np.ndarray
    gamma_r_slope: np.ndarray
    gamma_u: np.ndarray
    C: np.ndarray
    D_r: np.ndarray
    D_u: np.ndarray
    outputs: tuple[str, ...]
    road_inputs: tuple[str, ...]
    force_inputs: tuple[str, ...]

    def output_index(self, names: Sequence[str]) -> list[int]:
        """Positions of output ``names``."""
        return [self.outputs.index(n) for n in names]


def discretize(sys: ct.StateSpace, dt: float, *, road_inputs: Sequence[str],
               force_inputs: Sequence[str]) -> DiscretePlant:
    """Discretise ``sys`` (continuous, linear, named signals) with sample time ``dt`` [s].

    Road inputs first-order hold, forces zero-order hold
    (:func:`~busctrl.controllers.discretization.hold_discretization`).
    """
    labels = list(sys.input_labels)
    ir = [labels.index(u) for u in road_inputs]
    iu = [labels.index(u) for u in force_inputs]
    A, B, C, D = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    phi, gamma_u, gamma_r, gamma_r_slope = hold_discretization(A, dt, zoh=B[:, iu], foh=B[:, ir])
    return DiscretePlant(dt, phi, gamma_r, gamma_r_slope, gamma_u, C, D[:, ir], D[:, iu], tuple(sys.output_labels),
                         tuple(road_inputs), tuple(force_inputs))


def run_closed_loop(plant: DiscretePlant, road: np.ndarray,
                    controller: Callable[[int, np.ndarray, np.ndarray], np.ndarray] | None = None,
                    *, x0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Step ``plant`` through the road samples under ``controller``.

    Parameters
    ----------
    plant : DiscretePlant
    road : ndarray, shape (n_r, n_t)
        Road inputs at the sample times, in ``plant.road_inputs`` order.
    controller : callable ``(k, y, x) -> u`` or None
        ``y`` (shape ``(n_out,)``) are the outputs at step ``k`` with the previous force
        still applied, ``x`` the plant state (for full-state feedback only; a realistic
        controller reads ``y``); returns the force vector (shape ``(n_u,)``) for
        ``[t_k, t_k+1)``. ``None``: zero force.

    Returns
    -------
    y : ndarray, shape (n_out, n_t)
        Outputs at each sample with that sample's force.
    u : ndarray, shape (n_u, n_t)
        Forces applied [N].

    Raises
    ------
    FloatingPointError
        If the state stops being finite (an unstable loop), instead of returning NaN.
    """
    road = np.asarray(road, float)
    n_t = road.shape[1]
    n, nu = plant.phi.shape[0], plant.gamma_u.shape[1]
    x = np.zeros(n) if x0 is None else np.array(x0, float)
    y = np.empty((plant.C.shape[0], n_t))
    u_hist = np.zeros((nu, n_t))
    u = np.zeros(nu)
    slope = np.diff(road, axis=1, append=road[:, -1:])
    # Road contributions to x+ and y do not depend on the loop: precompute them.
    road_x = plant.gamma_r @ road + plant.gamma_r_slope @ slope
    road_y = plant.D_r @ road
    phi, gu, C, Du = plant.phi, plant.gamma_u, plant.C, plant.D_u
    for k in range(n_t):
        yk = C @ x + road_y[:, k]
        if controller is not None:
            u = np.asarray(controller(k, yk + Du @ u, x), float)
        y[:, k] = yk + Du @ u
        u_hist[:, k] = u
        x = phi @ x + road_x[:, k] + gu @ u
        if not np.all(np.isfinite(x)) or (k % 256 == 0 and np.max(np.abs(x)) > 1e6):
            raise FloatingPointError(f"closed loop diverged at step {k} (t = {k * plant.dt:.3f} s): unstable")
    return y, u_hist


def run_closed_loop_batch(plant: DiscretePlant, roads: np.ndarray,
                          controller: Callable[[int, np.ndarray, np.ndarray], np.ndarray] | None = None, *,
                          measured: Sequence[int] | None = None, outputs: Sequence[str] | None = None
                          ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """:func:`run_closed_loop` for several independent records at once (the fast step loop).

    Parameters
    ----------
    plant : DiscretePlant
    roads : ndarray, shape (n_records, n_r, n_t)
        Road inputs per record, in ``plant.road_inputs`` order.
    controller : callable ``(k, y, x) -> u`` or None
        ``y``: the ``measured`` outputs at step ``k`` with the previous force applied, shape
        ``(n_measured, n_records)``; ``x``: the plant states, shape ``(n, n_records)``;
        returns the forces, shape ``(n_u, n_records)``, held over ``[t_k, t_k+1)``.
    measured : sequence of int, optional
        Output indices the controller reads (default all).
    outputs : sequence of str, optional
        Outputs returned (default all), computed after the loop from the stored states.

    Returns
    -------
    y : ndarray, shape (n_records, n_out, n_t)
        Outputs at each sample with that sample's force.
    u : ndarray, shape (n_records, n_u, n_t)
    names : list of str
        The names of ``y``'s outputs.

    Raises
    ------
    FloatingPointError
        If the state stops being finite (an unstable loop).
    """
    roads = np.asarray(roads, float)
    n_b, _, n_t = roads.shape
    n, nu = plant.phi.shape[0], plant.gamma_u.shape[1]
    meas = list(range(plant.C.shape[0])) if measured is None else list(measured)
    Cm, Drm, Dum = plant.C[meas], plant.D_r[meas], plant.D_u[meas]
    slope = np.diff(roads, axis=2, append=roads[:, :, -1:])
    # (n_t, n, n_b): road terms of x+ and of the measured outputs, precomputed
    road_x = np.ascontiguousarray(np.einsum("ij,bjt->tib", plant.gamma_r, roads, optimize=True)
                                  + np.einsum("ij,bjt->tib", plant.gamma_r_slope, slope, optimize=True))
    road_m = np.ascontiguousarray(np.einsum("ij,bjt->tib", Drm, roads, optimize=True))
    phi, gu = plant.phi, plant.gamma_u
    x = np.zeros((n, n_b))
    u = np.zeros((nu, n_b))
    xs = np.empty((n_t, n, n_b))
    us = np.zeros((n_t, nu, n_b))
    feedthrough = bool(np.any(Dum))
    for k in range(n_t):
        xs[k] = x
        if controller is not None:
            ym = Cm @ x
            ym += road_m[k]
            if feedthrough:
                ym += Dum @ u
            u = controller(k, ym, x)
            us[k] = u
        x = phi @ x
        x += road_x[k]
        x += gu @ u
        if k % 256 == 255 and not (np.all(np.isfinite(x)) and np.max(np.abs(x)) <= 1e6):
            raise FloatingPointError(f"closed loop diverged at step {k} (t = {k * plant.dt:.3f} s): unstable")
    names = list(plant.outputs) if outputs is None else list(outputs)
    io = [plant.outputs.index(o) for o in names]
    x2 = xs.transpose(1, 0, 2).reshape(n, n_t * n_b)
    u2 = us.transpose(1, 0, 2).reshape(nu, n_t * n_b)
    y = (plant.C[io] @ x2 + plant.D_u[io] @ u2).reshape(len(io), n_t, n_b).transpose(2, 0, 1)
    y = y + np.einsum("ij,bjt->bit", plant.D_r[io], roads, optimize=True)
    return y, np.transpose(us, (2, 1, 0)), names


def simulate_device_batch(plant: DiscretePlant, devices: Mapping[str, SeatDevice], roads: np.ndarray, *,
                          outputs: Sequence[str] | None = None, bus: ct.StateSpace | None = None
                          ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The fast step loop: ``plant`` with seat ``devices`` over several roads at once.

    Parameters
    ----------
    plant : DiscretePlant
        Force inputs ``device_force_name(seat, device)`` of the active devices, in ``devices`` order.
    devices : mapping of seat name to SeatDevice
    roads : ndarray, shape (n_records, n_road, n_t)
    outputs : sequence of str, optional
        Plant outputs to return (default all).
    bus : control.StateSpace, optional
        The continuous plant ``plant`` discretises: then the road's share of the response is
        computed for the whole record at once and only the forces' share is stepped.

    Returns
    -------
    y : ndarray, shape (n_records, n_out, n_t)
    u : ndarray, shape (n_records, n_forces, n_t)
        Device forces [N].
    names : list of str
        Output names of ``y``.
    """
    roads = np.asarray(roads, float)
    n_b = roads.shape[0]
    active = {s: d for s, d in devices.items() if d.system is not None or d.stepper is not None}
    for s, d in active.items():
        check_rate(s, d, plant.dt)
    taps = []
    for s, d in active.items():
        taps.append((device_runner(d, plant.dt, n_b), plant.output_index([f"{sig}_{s}" for sig in d.input_labels])))
    meas = [i for _, idx in taps for i in idx]
    taps = [(j, run, slice(sum(len(ix) for _, ix in taps[:j]), sum(len(ix) for _, ix in taps[:j + 1])))
            for j, (run, _) in enumerate(taps)]
    force = np.zeros((len(taps), n_b))

    def controller(k: int, y: np.ndarray, x: np.ndarray | None = None) -> np.ndarray:
        for j, run, sl in taps:
            force[j] = run(k, y[sl])
        return force

    if len(taps) == 1:
        only = taps[0][1]

        def controller(k: int, y: np.ndarray, x: np.ndarray | None = None) -> np.ndarray:
            force[0] = only(k, y)
            return force

    if bus is not None and taps:
        fast = _road_split_loop(bus, plant, roads, controller, meas, outputs)
        if fast is not None:
            return fast
    return run_closed_loop_batch(plant, roads, controller, measured=meas, outputs=outputs)


def _road_split_loop(bus: ct.StateSpace, plant: DiscretePlant, roads: np.ndarray,
                     controller: Callable[[int, np.ndarray], np.ndarray], meas: list[int],
                     outputs: Sequence[str] | None) -> tuple[np.ndarray, np.ndarray, list[str]] | None:
    """The step loop on the force-driven part only; the road-driven part by modal recurrences.

    The plant is linear, so its response is the road's (with zero force: computed for the
    whole record at once by :func:`busctrl.analysis.simulation.modal_foh_response`, exact for the
    road linear between samples) plus the forces' (zero-order hold, stepped here with the
    exact discretisation ``plant``). ``None`` if the bus is not safely diagonalisable.
    """
    names = list(plant.outputs) if outputs is None else list(outputs)
    io = [plant.outputs.index(o) for o in names]
    rows = meas + io
    labels_in, labels_out = list(bus.input_labels), list(bus.output_labels)
    ir = [labels_in.index(r) for r in plant.road_inputs]
    irow = [labels_out.index(plant.outputs[i]) for i in rows]
    A, B, C, D = (np.asarray(m, float) for m in (bus.A, bus.B, bus.C, bus.D))
    n_b, _, n_t = roads.shape
    yr = np.empty((n_b, len(rows), n_t))
    for b in range(n_b):
        res = modal_foh_response(A, B[:, ir], C[irow], D[np.ix_(irow, ir)], roads[b], plant.dt)
        if res is None:
            return None
        yr[b] = res[0]
    road_m = np.ascontiguousarray(yr[:, :len(meas)].transpose(2, 1, 0))  # (n_t, n_meas, n_b)
    Cm, Dum = plant.C[meas], plant.D_u[meas]
    feedthrough = bool(np.any(Dum))
    phi, gu = plant.phi, plant.gamma_u
    n, nu = phi.shape[0], gu.shape[1]
    x = np.zeros((n, n_b))
    u = np.zeros((nu, n_b))
    xs = np.empty((n_t, n, n_b))
    us = np.empty((n_t, nu, n_b))
    M = np.vstack([phi, Cm])  # one product gives phi·x_k and the measured C_m·x_k
    for k in range(n_t):
        xs[k] = x
        z = M @ x
        ym = z[n:]
        ym += road_m[k]
        if feedthrough:
            ym += Dum @ u
        u = controller(k, ym)
        us[k] = u
        x = z[:n]
        x += gu @ u
        if k % 256 == 255 and not (np.all(np.isfinite(x)) and np.max(np.abs(x)) <= 1e6):
            raise FloatingPointError(f"closed loop diverged at step {k} (t = {k * plant.dt:.3f} s): unstable")
    x2 = xs.transpose(1, 0, 2).reshape(n, n_t * n_b)
    u2 = us.transpose(1, 0, 2).reshape(nu, n_t * n_b)
    y = (plant.C[io] @ x2 + plant.D_u[io] @ u2).reshape(len(io), n_t, n_b).transpose(2, 0, 1)
    return y + yr[:, len(meas):], np.transpose(us, (2, 1, 0)), names


def simulate_devices(devices: Mapping[str, SeatDevice], road: np.ndarray, t: np.ndarray,
                     vehicle: Bus | Vehicle | BusParameters | None = None, *,
                     absorbers: Mapping[str, Absorber] | None = None) -> ct.TimeResponseData:
    """Time response of the bus with seat devices, by the fast step loop.

    Parameters
    ----------
    devices : mapping of seat name to SeatDevice
        Static devices (python-control systems without states, evaluated once per step),
        discrete-time systems (``StateSpace`` or ``nlsys`` with ``dt`` equal to the time
        step) and step devices (``reset()``/``step(measurement)``, see
        :mod:`busctrl.controllers.sampled`); linear continuous devices with states are
        better joined to the bus (:func:`~busctrl.controllers.devices.equip`).
    road : ndarray, shape (2·n_wheels, n_t) or (n_records, 2·n_wheels, n_t)
        Road inputs in :func:`busctrl.road.inputs.road_inputs` order (``RoadProfile.as_inputs()``);
        several records are stepped together.
    t : ndarray, shape (n_t,)
        Uniform sample times [s] starting at 0: the simulation's time step is ``t[1] − t[0]``.
    vehicle : Bus, Vehicle or BusParameters, optional
        A :class:`busctrl.Bus` (its absorbers and suspension damping) or any vehicle (the paper's
        bus by default).
    absorbers : mapping of seat name to Absorber, optional
        With a vehicle only.

    Returns
    -------
    control.TimeResponseData
        Outputs: every output of :func:`~busctrl.controllers.devices.seat_port_bus` plus
        the device forces (``force_<seat>``/``force_absorber_<seat>``) [N], indexed by name
        (for several records: a list, one per record).

    Raises
    ------
    ParameterError
        If a sampled device's ``dt`` differs from the time step, or a continuous nonlinear
        device has states.
    """
    t = np.asarray(t, float)
    dt = float(t[1] - t[0])
    b0 = as_bus(vehicle, absorbers)
    p_bus, abs_bus = _bus_with_devices(b0.vehicle, dict(b0.absorbers), devices)
    bus = seat_port_bus(Bus(p_bus, abs_bus) if b0.suspension_damping else Bus(p_bus, abs_bus).undamped())
    active = {s: d for s, d in devices.items() if d.system is not None or d.stepper is not None}
    forces = [device_force_name(s, d) for s, d in active.items()]
    plant = discretize(bus, dt, road_inputs=road_inputs(p_bus), force_inputs=forces)
    road = np.asarray(road, float)
    batch = road.ndim == 3
    y, u, names = simulate_device_batch(plant, active, road if batch else road[None], bus=bus)
    out = [ct.TimeResponseData(t, np.vstack([y[b], u[b]]), None, road[b] if batch else road,
                               output_labels=names + forces, input_labels=list(plant.road_inputs),
                               title="bus with seat devices") for b in range(y.shape[0])]
    return out if batch else out[0]
