"""Sampled and stepped seat devices: how each kind is stepped, and the covariance of a sampled loop.

Three kinds of seat device are stepped at the simulation's fixed rate ``1/dt``
(:func:`device_runner`, run by the fast step loop
:func:`busctrl.controllers.stepping.simulate_device_batch`):

*static* devices (a python-control system without states: ``force = h(t, m)``),
*discrete-time* python-control systems (``StateSpace`` or ``nlsys`` with ``dt > 0``:
``force[k] = h(x[k], m[k])``, ``x[k+1] = f(x[k], m[k])``, python-control's convention), and
*step devices*: any object with

``inputs``
    The seat signals it reads (seat-local names, :data:`~busctrl.controllers.devices.SEAT_SIGNALS`).
``dt``
    Its sample time [s].
``reset()``
    Back to its initial state (called before every record).
``step(measurement) -> force``
    One sample: ``measurement`` an array in ``inputs`` order, the force [N] returned is
    held until the next sample (the interface of a filterpy ``KalmanFilter``-style object).

Sampling convention (that of :func:`busctrl.controllers.stepping.run_closed_loop`): at
``t_k`` the device reads the seat signals with the previous force still applied, and its
force is held over ``[t_k, t_k+1)`` (zero-order hold). With ``delay_samples=1`` (a
one-sample computational delay) the force computed at ``t_k`` is applied over
``[t_k+1, t_k+2)``. A sampled device's ``dt`` must be a whole number of simulation steps
(otherwise :class:`~busctrl.errors.ParameterError`): each device runs at its own rate, its
force held between its samples.

Linear discrete devices are also evaluated by covariance: :func:`sampled_covariance_metrics`
discretises the road-driven plant exactly over ``dt`` (zero-order hold on the force, the
road noise as sampled continuous white noise: Van Loan's integral; both by
:mod:`busctrl.controllers.discretization`), closes the loop in
discrete time and returns the statistics in continuous time, between the samples included
(:mod:`busctrl.controllers.intersample`: the lifted covariance averaged over the period).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping, Sequence

import control as ct
import numpy as np
import scipy.integrate
import scipy.linalg

from busctrl.controllers.devices import SeatDevice, device_force_name
from busctrl.controllers.intersample import SampledController, sampled_loop_covariance
from busctrl.errors import ParameterError
from busctrl.metrics import ACCELERATION_RMS, FORCE_RMS, MEAN_POWER, TRAVEL_RMS, WEIGHTED_ACCELERATION_RMS

__all__ = ["SaturatedSkyhook", "device_runner", "sampled_covariance_metrics", "check_rate", "samples_per_update"]

Runner = Callable[[int, np.ndarray], np.ndarray]


class SaturatedSkyhook:
    """An example step device with a state: a saturating skyhook on a filtered seat velocity.

    ``v_f[k] = v_f[k−1] + α (v[k] − v_f[k−1])`` with ``α = dt/(τ + dt)`` (a first-order
    low-pass of time constant ``τ``, backward Euler), and
    ``force[k] = −f_max·tanh(c_sky·v_f[k]/f_max)``: a sky damper ``c_sky`` for small
    velocities that saturates at ``±f_max``.

    Parameters
    ----------
    c_sky : float
        Sky damping [N·s/m].
    tau : float
        Filter time constant [s].
    f_max : float
        Force limit [N].
    dt : float
        Sample time [s].
    """

    inputs = ("v",)

    def __init__(self, c_sky: float = 1500.0, tau: float = 0.01, f_max: float = 150.0, dt: float = 1e-3) -> None:
        for label, val in (("c_sky", c_sky), ("tau", tau), ("f_max", f_max), ("dt", dt)):
            if not (np.isfinite(val) and val > 0):
                raise ParameterError(f"SaturatedSkyhook {label} = {val!r}: must be a positive finite number")
        self.c_sky, self.tau, self.f_max, self.dt = float(c_sky), float(tau), float(f_max), float(dt)
        self.alpha = self.dt / (self.tau + self.dt)
        self.v_f = 0.0

    def reset(self) -> None:
        """Filter state back to rest."""
        self.v_f = 0.0

    def step(self, measurement: np.ndarray) -> float:
        """One sample: ``measurement = [v]`` [m/s] → force [N]."""
        self.v_f += self.alpha * (float(measurement[0]) - self.v_f)
        return -self.f_max * math.tanh(self.c_sky * self.v_f / self.f_max)

    def as_nlsys(self, name: str = "saturated_skyhook") -> ct.NonlinearIOSystem:
        """The same law as a discrete-time :func:`control.nlsys` (state: the previous ``v_f``)."""
        a, c, f = self.alpha, self.c_sky, self.f_max

        def update(t: float, x: np.ndarray, u: np.ndarray, p: dict) -> np.ndarray:
            return x + a * (u - x)

        def output(t: float, x: np.ndarray, u: np.ndarray, p: dict) -> np.ndarray:
            return -f * np.tanh(c * (x + a * (u - x)) / f)

        return ct.nlsys(update, output, states=["v_f"], inputs=["v"], outputs=["force"], dt=self.dt, name=name)


def samples_per_update(device: SeatDevice, dt: float) -> int:
    """How many simulation steps ``dt`` [s] one sample of ``device`` spans (1 for a continuous device)."""
    if device.dt is None:
        return 1
    return max(1, round(device.dt / dt))


def check_rate(seat: str, device: SeatDevice, dt: float) -> None:
    """Raise :class:`ParameterError` unless a sampled ``device``'s ``dt`` is a whole number of steps ``dt`` [s].

    Each sampled device runs at its own rate: it is stepped every
    :func:`samples_per_update` simulation steps, its force held in between.
    """
    if device.dt is not None:
        m = device.dt / dt
        if round(m) < 1 or abs(m - round(m)) > 1e-6 * max(m, 1.0):
            raise ParameterError(f"device at {seat!r} samples at dt = {device.dt:g} s ({1 / device.dt:g} Hz): not a "
                                 f"whole number of simulation steps of {dt:g} s ({1 / dt:g} Hz); give the device a "
                                 f"dt that is a multiple of {dt:g} s or choose sample_rate_hz accordingly")
    if device.dt is None and device.system is not None and device.system.nstates and not device.is_linear:
        raise ParameterError(f"device at {seat!r} is a continuous-time nonlinear system with "
                             f"{device.system.nstates} states: give it a sample time (control.nlsys(..., "
                             f"dt={dt:g})) or a step API (reset(), step(measurement)) to step it at {1 / dt:g} Hz")


def _static(system: ct.InputOutputSystem, vectorized: bool) -> Runner:
    if isinstance(system, ct.StateSpace):
        D = np.asarray(system.D, float)[0]
        return lambda k, m: D @ m
    outfcn, params = system.outfcn, dict(getattr(system, "params", {}) or {})
    empty = np.zeros(0)
    if vectorized:
        return lambda k, m: np.asarray(outfcn(0.0, empty, m, params), float).reshape(-1)

    def run(k: int, m: np.ndarray) -> np.ndarray:
        return np.array([float(np.asarray(outfcn(0.0, empty, m[:, j], params)).ravel()[0])
                         for j in range(m.shape[1])])

    return run


def device_runner(device: SeatDevice, dt: float, n_batch: int) -> Runner:
    """``runner(k, m) -> force`` for ``n_batch`` independent records of one device.

    ``m`` has shape ``(n_inputs, n_batch)`` (the device's inputs at step ``k``), the force
    shape ``(n_batch,)`` [N]. The runner keeps the device state of each record (a copy of a
    step device per record, reset first) and applies ``device.delay_samples``.
    """
    system = device.system
    if device.stepper is not None:
        steppers = [copy.deepcopy(device.stepper) for _ in range(n_batch)]
        for s in steppers:
            s.reset()  # type: ignore[attr-defined]

        if n_batch == 1:
            step = steppers[0].step  # type: ignore[attr-defined]

            def run(k: int, m: np.ndarray) -> np.ndarray:
                return step(m[:, 0])
        else:
            def run(k: int, m: np.ndarray) -> np.ndarray:
                return np.array([float(s.step(m[:, j])) for j, s in enumerate(steppers)])  # type: ignore[attr-defined]
    elif system is None:
        raise ParameterError("a structural device (no system) has no force to step")
    elif system.nstates == 0:
        run = _static(system, device.vectorized)
    elif isinstance(system, ct.StateSpace):
        A, B, C, D = (np.asarray(x, float) for x in (system.A, system.B, system.C, system.D))
        state = np.zeros((A.shape[0], n_batch))

        def run(k: int, m: np.ndarray) -> np.ndarray:
            nonlocal state
            f = (C @ state + D @ m)[0]
            state = A @ state + B @ m
            return f
    else:
        upd, out = system.updfcn, system.outfcn
        params = dict(getattr(system, "params", {}) or {})
        x0 = np.zeros(system.nstates)
        states = [x0.copy() for _ in range(n_batch)]

        step_s = dt if device.dt is None else device.dt

        def run(k: int, m: np.ndarray) -> np.ndarray:
            t = k * step_s
            f = np.empty(n_batch)
            for j in range(n_batch):
                f[j] = float(np.asarray(out(t, states[j], m[:, j], params)).ravel()[0])
                states[j] = np.asarray(upd(t, states[j], m[:, j], params), float).reshape(-1)
            return f
    if device.delay_samples:
        inner, held = run, np.zeros(n_batch)

        def run(k: int, m: np.ndarray) -> np.ndarray:
            nonlocal held
            f, held = held, inner(k, m)
            return f

    every = samples_per_update(device, dt)
    if every == 1:
        return run
    sampled, last = run, np.zeros(n_batch)

    def held_run(k: int, m: np.ndarray) -> np.ndarray:  # the device's own rate: a sample every `every` steps
        nonlocal last
        if k % every == 0:
            last = np.asarray(sampled(k // every, m), float)
        return last

    return held_run


def sampled_covariance_metrics(model: ct.StateSpace, devices: Mapping[str, SeatDevice], seats: Sequence[str],
                               dt: float, *, noise_inputs: Sequence[str] = ("noise_left", "noise_right"),
                               band_hz: Sequence[float] | None = None
                               ) -> tuple[dict[str, dict[str, float]], np.ndarray]:
    """Stationary seat statistics in continuous time of a road-driven plant under linear sampled devices.

    The passenger's statistics between the samples included: the covariance of the outputs
    averaged over the sample period, by the lifted computation of
    :func:`busctrl.controllers.intersample.sampled_loop_covariance` (force held, zero-order hold).

    Parameters
    ----------
    model : control.StateSpace
        Continuous road-driven plant (:func:`busctrl.analysis.covariance.road_driven_system`) with the
        unit-intensity ``noise_inputs``, the devices' force inputs and the outputs they read,
        plus ``aw_<s>``, ``a_<s>``, ``travel_<s>``, ``travel_rate_<s>`` of the ``seats``.
    devices : mapping of seat name to SeatDevice
        Linear discrete-time devices (``StateSpace`` with ``dt``), all with ``dt``.
    seats : sequence of str
        Reported seats.
    dt : float
        Sample time [s].
    band_hz : (float, float), optional
        Restrict the road noise to this band [Hz] (as the synthesized roads are): the exact
        frequency-domain integral over the band; ``None``: the full spectrum (Lyapunov).

    Returns
    -------
    metrics : dict
        ``{seat: {metric: value}}`` as :func:`busctrl.controllers.evaluation.covariance_metrics`
        (force and power of the applied, held force; power ``−E[force·rate]`` averaged over the period).
    poles : ndarray
        Eigenvalues of the discrete closed loop (stable if all ``|z| < 1``).

    Raises
    ------
    ParameterError
        If the discrete loop is not stable.
    """
    labels_in, labels_out = list(model.input_labels), list(model.output_labels)
    A, B, C, D = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))
    forces = [device_force_name(s, d) for s, d in devices.items()]
    iu = [labels_in.index(f) for f in forces]
    iw = [labels_in.index(w) for w in noise_inputs]
    im, (Ad, Bd, Cd, Dd), delay = _device_blocks(devices, labels_out)
    ctrl = SampledController(Ad, Bd, Cd, Dd, C[im], D[np.ix_(im, iu)], delay=delay)
    names = [f"{q}_{s}" for s in seats for q in ("aw", "a", "travel")]
    names += [_rate_name(s, devices[s]) for s in devices if s in seats]
    io = [labels_out.index(nm) for nm in names]
    Y, poles = sampled_loop_covariance(A, B[:, iw], B[:, iu], C[io], D[np.ix_(io, iu)], ctrl, dt, band_hz=band_hz)
    return _sampled_seat_metrics(Y, names, devices, seats), poles


def _rate_name(seat: str, device: SeatDevice) -> str:
    """The relative velocity across ``device``'s port: ``travel_rate_<seat>`` or ``stroke_rate_<seat>``."""
    return ("travel_rate_" if device.port == "seat" else "stroke_rate_") + seat


def _device_blocks(devices: Mapping[str, SeatDevice], labels_out: Sequence[str]
                   ) -> tuple[list[int], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], bool]:
    """The devices side by side: the plant outputs they read, their block-diagonal ``(A, B, C, D)`` and the delay.

    Raises
    ------
    ParameterError
        If a device is not a discrete-time ``StateSpace``, or only some have a one-sample delay.
    """
    rows, Ad, Bd, Cd, Dd = [], [], [], [], []
    for s, d in devices.items():
        sys = d.system
        if not (isinstance(sys, ct.StateSpace) and d.dt is not None):
            raise ParameterError(f"device at {s!r}: the sampled covariance needs a discrete-time StateSpace")
        rows.append([list(labels_out).index(f"{sig}_{s}") for sig in sys.input_labels])
        Ad.append(np.asarray(sys.A, float))
        Bd.append(np.asarray(sys.B, float))
        Cd.append(np.asarray(sys.C, float))
        Dd.append(np.asarray(sys.D, float))
    im = [i for r in rows for i in r]
    Ad_, Bd_, Cd_, Dd_ = (scipy.linalg.block_diag(*m) for m in (Ad, Bd, Cd, Dd))
    delay = any(d.delay_samples for d in devices.values())
    if delay and not all(d.delay_samples for d in devices.values()):
        raise ParameterError("sampled devices of one strategy must share the same delay_samples")
    return im, (Ad_, Bd_, Cd_, Dd_), delay


def _sampled_seat_metrics(Y: np.ndarray, names: Sequence[str], devices: Mapping[str, SeatDevice],
                          seats: Sequence[str]) -> dict[str, dict[str, float]]:
    """Seat metrics from the covariance ``Y`` of the outputs ``names`` followed by the device forces."""
    k_of = {nm: j for j, nm in enumerate(names)}
    n_r = len(names)

    def var(a: str | int, b: str | int) -> float:
        return float(Y[k_of.get(a, a), k_of.get(b, b)])  # type: ignore[arg-type]

    out = {}
    force_of = {s: j for j, s in enumerate(devices)}
    for s in seats:
        res = {}
        for key, sig in ((WEIGHTED_ACCELERATION_RMS, f"aw_{s}"), (ACCELERATION_RMS, f"a_{s}"),
                         (TRAVEL_RMS, f"travel_{s}")):
            res[key] = float(np.sqrt(max(var(sig, sig), 0.0)))
        if s in force_of:
            f = n_r + force_of[s]
            res[FORCE_RMS] = float(np.sqrt(max(var(f, f), 0.0)))
            res[MEAN_POWER] = -var(f, _rate_name(s, devices[s]))
        else:
            res[FORCE_RMS] = res[MEAN_POWER] = 0.0
        out[s] = res
    return out


