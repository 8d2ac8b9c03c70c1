"""Fixed-step simulation of a linear plant under a per-step (possibly nonlinear) controller.

The plant is discretised exactly: road inputs first-order hold (they are known
samples of a smooth profile), controller forces zero-order hold (the force computed
at ``t_k`` is applied over ``[t_k, t_k+1)``). At each step the controller sees the
plant outputs at ``t_k`` computed with the *previous* force (what a sensor reads
before the new command), and returns the new force.

Arrays follow python-control's convention: signals × time.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg

from busctrl.controllers.devices import SeatDevice
from busctrl.model.absorber import Absorber
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.inputs import road_inputs

__all__ = ["DiscretePlant", "discretize", "run_closed_loop", "simulate_devices"]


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
    """Discretise ``sys`` (continuous, linear, named signals) with sample time ``dt`` [s]."""
    labels = list(sys.input_labels)
    ir = [labels.index(u) for u in road_inputs]
    iu = [labels.index(u) for u in force_inputs]
    A, B, C, D = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    n, nr, nu = A.shape[0], len(ir), len(iu)
    # d/dt [x; r; s; u] = [[A, B_r, 0, B_u], [0, 0, I/dt, 0], [0]*3, [0]*3]: r(t) = r_k + s t/dt.
    big = np.zeros((n + 2 * nr + nu, n + 2 * nr + nu))
    big[:n, :n] = A
    big[:n, n:n + nr] = B[:, ir]
    big[:n, n + 2 * nr:] = B[:, iu]
    big[n:n + nr, n + nr:n + 2 * nr] = np.eye(nr) / dt
    E = scipy.linalg.expm(big * dt)
    return DiscretePlant(dt, E[:n, :n], E[:n, n:n + nr], E[:n, n + nr:n + 2 * nr], E[:n, n + 2 * nr:],
                         C, D[:, ir], D[:, iu], tuple(sys.output_labels), tuple(road_inputs), tuple(force_inputs))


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


def _output_function(system: ct.InputOutputSystem) -> Callable[[float, np.ndarray], float]:
    """``(t, u) -> force`` of a static device, without python-control's per-call checks."""
    empty = np.zeros(0)
    if isinstance(system, ct.StateSpace):
        D = np.asarray(system.D, float)[0]
        return lambda t, u: float(D @ u)
    outfcn, params = getattr(system, "outfcn", None), dict(getattr(system, "params", {}) or {})
    if outfcn is None:
        return lambda t, u: float(system.output(t, empty, u)[0])
    return lambda t, u: float(np.asarray(outfcn(t, empty, u, params)).ravel()[0])


def simulate_devices(devices: Mapping[str, SeatDevice], road: np.ndarray, t: np.ndarray,
                     vehicle: Vehicle | BusParameters | None = None, *, absorbers: Mapping[str, Absorber] | None = None,
                     suspension_damping: bool = True) -> ct.TimeResponseData:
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
    vehicle : Vehicle or BusParameters, optional
        Any vehicle (the paper's bus by default).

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
    from busctrl.controllers.devices import _bus_with_devices, device_force_name, seat_port_bus
    from busctrl.controllers.sampled import simulate_device_batch

    t = np.asarray(t, float)
    dt = float(t[1] - t[0])
    p_bus, abs_bus = _bus_with_devices(as_vehicle(vehicle), absorbers, devices)
    bus = seat_port_bus(p_bus, abs_bus, suspension_damping=suspension_damping)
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
