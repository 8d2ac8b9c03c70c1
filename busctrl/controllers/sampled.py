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
``[t_k+1, t_k+2)``. A sampled device's ``dt`` must equal the simulation's: otherwise
:class:`~busctrl.errors.ParameterError`.

Linear discrete devices are also evaluated by covariance: :func:`sampled_covariance_metrics`
discretises the road-driven plant exactly over ``dt`` (zero-order hold on the force, the
road noise as sampled continuous white noise: Van Loan's integral; both by
:mod:`busctrl.controllers.discretization`), closes the loop in
discrete time and solves the discrete Lyapunov equation (:func:`control.dlyap`); the
statistics are those of the outputs at the sample instants.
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
from busctrl.controllers.discretization import discrete_noise_covariance, hold_discretization
from busctrl.errors import ParameterError
from busctrl.metrics import ACCELERATION_RMS, FORCE_RMS, MEAN_POWER, TRAVEL_RMS, WEIGHTED_ACCELERATION_RMS

__all__ = ["SaturatedSkyhook", "device_runner", "sampled_covariance_metrics", "check_rate"]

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


def check_rate(seat: str, device: SeatDevice, dt: float) -> None:
    """Raise :class:`ParameterError` unless a sampled ``device`` runs at the simulation's ``dt`` [s]."""
    if device.dt is not None and abs(device.dt - dt) > 1e-9 * dt:
        raise ParameterError(f"device at {seat!r} samples at dt = {device.dt:g} s ({1 / device.dt:g} Hz) but the "
                             f"simulation runs at dt = {dt:g} s ({1 / dt:g} Hz): give the device dt = {dt:g} s "
                             f"or simulate at sample_rate_hz = {1 / device.dt:g}")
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

        def run(k: int, m: np.ndarray) -> np.ndarray:
            t = k * dt
            f = np.empty(n_batch)
            for j in range(n_batch):
                f[j] = float(np.asarray(out(t, states[j], m[:, j], params)).ravel()[0])
                states[j] = np.asarray(upd(t, states[j], m[:, j], params), float).reshape(-1)
            return f
    if not device.delay_samples:
        return run
    held = np.zeros(n_batch)

    def delayed(k: int, m: np.ndarray) -> np.ndarray:
        nonlocal held
        f, held = held, run(k, m)
        return f

    return delayed


def sampled_covariance_metrics(model: ct.StateSpace, devices: Mapping[str, SeatDevice], seats: Sequence[str],
                               dt: float, *, noise_inputs: Sequence[str] = ("noise_left", "noise_right"),
                               band_hz: Sequence[float] | None = None
                               ) -> tuple[dict[str, dict[str, float]], np.ndarray]:
    """Stationary seat statistics at the sample instants of a road-driven plant under linear sampled devices.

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
        Restrict the road noise to this band [Hz] (as the synthesized roads are): the
        sampled outputs' covariance is then the integral over the band of
        ``G(ω) G(ω)ᴴ/2π`` (both signs of ω), with ``G`` the exact map from the continuous noise
        at ``ω`` to the sampled outputs, ``R (e^{jωdt} I − A_cl)⁻¹ E (A − jωI)⁻¹ (e^{Adt} − e^{jωdt} I) B_w``
        (adaptive quadrature, :func:`scipy.integrate.quad_vec`, relative tolerance 1e-7).
        ``None``: the full spectrum, by the discrete Lyapunov equation.

    Returns
    -------
    metrics : dict
        ``{seat: {metric: value}}`` as :func:`busctrl.controllers.evaluation.covariance_metrics`
        (force and power of the applied, held force at the sample instants).
    poles : ndarray
        Eigenvalues of the discrete closed loop (stable if all ``|z| < 1``).

    Raises
    ------
    ParameterError
        If the discrete loop is not stable.
    """
    labels_in, labels_out = list(model.input_labels), list(model.output_labels)
    A, B, C, D = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))
    n = A.shape[0]
    forces = [device_force_name(s, d) for s, d in devices.items()]
    iu = [labels_in.index(f) for f in forces]
    iw = [labels_in.index(w) for w in noise_inputs]
    F, Qd = discrete_noise_covariance(A, B[:, iw], dt)
    _, G, _, _ = hold_discretization(A, dt, zoh=B[:, iu])
    im, blocks, delay = _device_blocks(devices, labels_out)
    Acl, Ku = _sampled_loop(F, G, C[im], D[np.ix_(im, iu)], blocks, delay)
    poles = np.linalg.eigvals(Acl)
    if np.max(np.abs(poles)) >= 1.0 - 1e-12:
        raise ParameterError(f"the sampled closed loop is unstable (largest |z| = {np.max(np.abs(poles)):.6g})")
    nz = Acl.shape[0]

    def row(name: str) -> np.ndarray:  # output at t_k with the force applied over [t_k, t_k+1)
        i = labels_out.index(name)
        r = np.zeros(nz)
        r[:n] = C[i]
        return r + D[i, iu] @ Ku

    names = [f"{q}_{s}" for s in seats for q in ("aw", "a", "travel")]
    names += [_rate_name(s, devices[s]) for s in devices if s in seats]
    R = np.vstack([row(nm) for nm in names] + [Ku])
    if band_hz is None:
        Y = _sampled_covariance(Acl, Qd, R)
    else:
        Y = _band_limited_sampled_covariance(A, B[:, iw], F, Acl, R, n, dt, band_hz)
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


def _sampled_loop(F: np.ndarray, G: np.ndarray, Cm: np.ndarray, Dm: np.ndarray,
                  blocks: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], delay: bool
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The discrete closed loop ``z[k+1] = A_cl z[k]`` and the applied force ``u[k] = K_u z[k]``.

    ``z = [x, xi, u_prev (, q = f_prev)]``: plant state (``x+ = F x + G u``), device states,
    the force held over the previous sample (the devices read ``C_m x + D_m u_prev``) and,
    with a one-sample delay, the force computed at the previous sample.
    """
    Ad_, Bd_, Cd_, Dd_ = blocks
    n, nu, nxi = F.shape[0], G.shape[1], Ad_.shape[0]
    nz = n + nxi + nu + (nu if delay else 0)
    ix, ixi, iup = slice(0, n), slice(n, n + nxi), slice(n + nxi, n + nxi + nu)
    Kf = np.zeros((nu, nz))  # f_k = Dd (Cm x + Dm u_prev) + Cd xi
    Kf[:, ix], Kf[:, ixi], Kf[:, iup] = Dd_ @ Cm, Cd_, Dd_ @ Dm
    if delay:
        iq = slice(n + nxi + nu, nz)
        Ku = np.zeros((nu, nz))
        Ku[:, iq] = np.eye(nu)
    else:
        Ku = Kf
    Acl = np.zeros((nz, nz))
    Acl[ix, ix] = F
    Acl[ix] += G @ Ku
    Acl[ixi, ix], Acl[ixi, ixi], Acl[ixi, iup] = Bd_ @ Cm, Ad_, Bd_ @ Dm
    Acl[iup] = Ku
    if delay:
        Acl[iq] = Kf
    return Acl, Ku


def _sampled_covariance(Acl: np.ndarray, Qd: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``R X Rᵀ`` with ``X`` the stationary covariance of ``z`` (full-spectrum noise ``Qd`` on the plant states)."""
    nz, n = Acl.shape[0], Qd.shape[0]
    Q = np.zeros((nz, nz))
    Q[:n, :n] = Qd
    # exact balancing (powers of two), as for the continuous covariance
    _, (sc, _) = scipy.linalg.matrix_balance(Acl, permute=False, separate=True)
    Ab = Acl / sc[:, None] * sc[None, :]
    Qb = Q / sc[:, None] / sc[None, :]
    X = ct.dlyap(Ab, (Qb + Qb.T) / 2)
    X = (X + X.T) / 2 * sc[:, None] * sc[None, :]
    return R @ X @ R.T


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


def _band_limited_sampled_covariance(A: np.ndarray, Bw: np.ndarray, F: np.ndarray, Acl: np.ndarray,
                                     R: np.ndarray, n: int, dt: float, band_hz: Sequence[float]) -> np.ndarray:
    """``R X Rᵀ`` of a sampled loop whose continuous white noise is restricted to ``band_hz``."""
    lo, hi = (2 * np.pi * float(b) for b in band_hz)
    nz = Acl.shape[0]
    eye_n, eye_z = np.eye(n), np.eye(nz)

    def integrand(logw: float) -> np.ndarray:
        w = float(np.exp(logw))
        e = np.exp(1j * w * dt)
        Hw = np.linalg.solve(A - 1j * w * eye_n, (F - e * eye_n) @ Bw)  # noise over one sample
        E = np.zeros((nz, Bw.shape[1]), complex)
        E[:n] = Hw
        G = R @ np.linalg.solve(e * eye_z - Acl, E)
        return (G @ G.conj().T).real * (w / np.pi)  # both signs of ω, dω = ω d(log ω)

    lo = max(lo, 1e-6 * hi)
    Y, _ = scipy.integrate.quad_vec(integrand, np.log(lo), np.log(hi), epsrel=1e-7, limit=400)
    return (Y + Y.T) / 2
