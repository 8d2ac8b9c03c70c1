"""LQG: the LQR gain acting on a Kalman estimate from noisy seat sensors.

Sensors, per controlled seat (plant outputs): a seat accelerometer (``a_<seat>``
[m/s²]), a seat travel sensor (``travel_<seat>`` [m]) and an accelerometer on the body
at the seat base (``a_base_<seat>`` [m/s²]). Each has white measurement noise of the RMS
given in :class:`SensorNoise`, at the estimator's sample rate.

Estimation is discrete-time, as on a real controller: the plant (bus, road shaping
filters, Padé delays, Wk filters) is discretised at ``dt`` (zero-order hold on the force,
the road noise as sampled continuous white noise, covariance by Van Loan's method; both by
:mod:`busctrl.controllers.discretization`), the
steady-state Kalman gain comes from the discrete filter Riccati equation (solved and
checked by :func:`busctrl.controllers.riccati.kalman_gain`). :func:`kalman_filter` builds
the :class:`filterpy.kalman.KalmanFilter` of the design (``predict``/``update`` cycle, or its
``*_steadystate`` variants with the converged gain, which the tests show equals the Riccati
gain); the comparison's simulation runs the same steady-state equations
(``x̂ = F x̂ + G_u u``, ``x̂ += K (z − H x̂)``) for all its roads at once.

Gains: the Riccati solution gives (as :func:`control.dlqe` does) the *predictor* gain
``L`` (``x̂[k+1|k] = A x̂[k|k−1] + B u + L (y − C x̂[k|k−1] − D u)``) and the prior
covariance ``P``; filterpy uses the *filter*
gain ``K = P Cᵀ (C P Cᵀ + R)⁻¹`` (``x̂[k|k] = x̂[k|k−1] + K (y − C x̂[k|k−1] − D u)``), and
``L = A K``. The force is ``u_k = −K_lqr x̂[k|k]``.

For covariance analysis the same design is also built in continuous time (the
continuous filter Riccati equation, as :func:`control.lqe` poses it, with the sensor
noise intensity ``R·dt``): :func:`lqg_closed_loop`.

Every Riccati solution (regulator, discrete and continuous filter) is checked by its
relative residual, with a second solver when the first misses the tolerance
(:mod:`busctrl.controllers.riccati`). SLICOT alone, as :func:`control.lqe` uses it, leaves
a relative residual of about 1e-2 in the continuous filter of the road-driven bus when
only the actuated seat carries sensors, enough to move the covariance figures by 17 %.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg
from filterpy.kalman import KalmanFilter

from busctrl.controllers.discretization import discrete_noise_covariance, hold_discretization
from busctrl.controllers.lqr import LQRDesign, LQRWeights, _index, _seats, lqr_design, plant_seats
from busctrl.controllers.riccati import kalman_gain
from busctrl.errors import ParameterError

__all__ = ["SENSORS", "SensorNoise", "LQGDesign", "lqg_design", "kalman_filter", "lqg_closed_loop"]

#: Sensor kinds, as seat-local output names.
SENSORS: tuple[str, ...] = ("a", "travel", "a_base")


@dataclass(frozen=True)
class SensorNoise:
    """RMS measurement noise of each sensor at ``sample_rate_hz``.

    Defaults: a good MEMS accelerometer (~0.02 m/s² RMS over 500 Hz, i.e. about
    1 mm/s²/√Hz), a potentiometric travel sensor with 0.2 mm RMS noise.

    Attributes
    ----------
    seat_accelerometer_m_s2, base_accelerometer_m_s2 : float
        [m/s²]
    travel_m : float
        [m]
    sample_rate_hz : float
        Estimator sample rate [Hz].
    """

    seat_accelerometer_m_s2: float = 0.02
    travel_m: float = 2e-4
    base_accelerometer_m_s2: float = 0.02
    sample_rate_hz: float = 1000.0

    def __post_init__(self) -> None:
        for name in ("seat_accelerometer_m_s2", "travel_m", "base_accelerometer_m_s2", "sample_rate_hz"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"SensorNoise.{name} = {v!r}: must be a positive finite number")

    @property
    def dt(self) -> float:
        """Sample time [s]."""
        return 1.0 / self.sample_rate_hz

    def std(self, sensor: str) -> float:
        """RMS noise of a sensor kind (``"a"``, ``"travel"``, ``"a_base"``)."""
        return {"a": self.seat_accelerometer_m_s2, "travel": self.travel_m,
                "a_base": self.base_accelerometer_m_s2}[sensor]


@dataclass(frozen=True)
class LQGDesign:
    """An LQG design: LQR gain, sensors, discrete Kalman filter and its checks.

    Attributes
    ----------
    lqr : LQRDesign
    sensors : tuple of str
        Plant output names measured, e.g. ``("a_p1", "travel_p1", "a_base_p1")``.
    noise_std : ndarray, shape (n_y,)
        Measurement noise RMS of each sensor.
    dt : float
        Sample time [s].
    F, G_u : ndarray
        Discrete plant ``x[k+1] = F x[k] + G_u u[k] + w[k]``.
    H, D_u : ndarray
        ``y[k] = H x[k] + D_u u[k] + v[k]``.
    Qd, Rd : ndarray
        Covariances of ``w[k]`` (Van Loan) and ``v[k]``.
    kalman_gain : ndarray, shape (n_x, n_y)
        Steady-state filter gain ``K`` (filterpy's ``K``).
    prior_covariance : ndarray, shape (n_x, n_x)
        Steady-state prior covariance ``P`` (the discrete filter Riccati solution).
    predictor_gain : ndarray, shape (n_x, n_y)
        ``L = F P Hᵀ (H P Hᵀ + Rd)⁻¹`` (as :func:`control.dlqe` defines it); equals
        ``F @ kalman_gain``.
    continuous_gain : ndarray, shape (n_x, n_y)
        Continuous-time filter gain ``P_c Hᵀ (Rd·dt)⁻¹`` (as :func:`control.lqe`).
    regulator_poles, estimator_poles : ndarray
        Discrete closed-loop eigenvalues ``eig(F − G_u K_lqr)`` and ``eig((I − K H) F)``.
    filter_residual, continuous_filter_residual : float
        Relative residuals of the discrete and continuous filter Riccati solutions
        (:func:`busctrl.controllers.riccati.riccati_residual`).
    """

    lqr: LQRDesign
    sensors: tuple[str, ...]
    noise_std: np.ndarray
    dt: float
    F: np.ndarray
    G_u: np.ndarray
    H: np.ndarray
    D_u: np.ndarray
    Qd: np.ndarray
    Rd: np.ndarray
    kalman_gain: np.ndarray
    prior_covariance: np.ndarray
    predictor_gain: np.ndarray
    continuous_gain: np.ndarray
    regulator_poles: np.ndarray
    estimator_poles: np.ndarray
    filter_residual: float = float("nan")
    continuous_filter_residual: float = float("nan")

    @property
    def stable(self) -> bool:
        """True if the discrete regulator and estimator are both stable (separation principle)."""
        return bool(np.max(np.abs(self.regulator_poles)) < 1 and np.max(np.abs(self.estimator_poles)) < 1)


def lqg_design(plant: ct.StateSpace, *, seats: str | Sequence[str] = "all", weights: LQRWeights | None = None,
               noise: SensorNoise | None = None,
               noise_inputs: Sequence[str] = ("noise_left", "noise_right"),
               sensor_seats: str | Sequence[str] | None = None) -> LQGDesign:
    """LQR gain plus a discrete steady-state Kalman filter on the seat sensors.

    Parameters
    ----------
    plant : control.StateSpace
        As for :func:`~busctrl.controllers.lqr.lqr_design`, with the ``noise_inputs``
        (unit-intensity white noise) and the sensor outputs ``a_<s>``, ``travel_<s>``,
        ``a_base_<s>`` of the controlled seats.
    seats, weights
        As for :func:`~busctrl.controllers.lqr.lqr_design`.
    noise : SensorNoise, optional
    noise_inputs : sequence of str
    sensor_seats : "all", a seat name, a sequence of seat names, or None
        Seats carrying the three sensors; ``None`` (default): the controlled seats;
        ``"all"``: every seat of ``plant`` with the sensor outputs.
        Instrumenting every seat helps a controller at the rear seat, whose road the
        front seats feel first.

    Returns
    -------
    LQGDesign

    Raises
    ------
    ParameterError
        If a Riccati equation (regulator, discrete or continuous filter) cannot be solved
        to a relative residual of :data:`~busctrl.controllers.riccati.RESIDUAL_TOL`.
    """
    noise = SensorNoise() if noise is None else noise
    reg = lqr_design(plant, seats=seats, weights=weights)
    if sensor_seats is None:
        instrumented = reg.seats
    elif isinstance(sensor_seats, str) and sensor_seats == "all":
        # every seat of the plant that carries the three sensor outputs
        instrumented = tuple(s for s in plant_seats(plant)
                             if all(f"{kind}_{s}" in plant.output_labels for kind in SENSORS))
    else:
        instrumented = _seats(sensor_seats, plant, "sensor_seats")
    sensors = tuple(f"{kind}_{s}" for s in instrumented for kind in SENSORS)
    std = np.array([noise.std(kind) for _ in instrumented for kind in SENSORS])
    iy = _index(plant.output_labels, sensors, "output")
    iu = _index(plant.input_labels, reg.forces, "input")
    iw = _index(plant.input_labels, list(noise_inputs), "input")
    A, B, C, D = (np.asarray(m, float) for m in (plant.A, plant.B, plant.C, plant.D))
    if np.any(D[np.ix_(iy, iw)] != 0):
        raise ParameterError("a sensor output has white-noise feedthrough; the Kalman filter needs H x + D u")
    dt = noise.dt
    F, Qd = discrete_noise_covariance(A, B[:, iw], dt)
    # Zero-order hold on the force: G_u = ∫₀^dt e^{Aτ} dτ B_u.
    n = A.shape[0]
    _, G_u, _, _ = hold_discretization(A, dt, zoh=B[:, iu])
    H, D_u = C[iy], D[np.ix_(iy, iu)]
    Rd = np.diag(std ** 2)
    L, dsol = kalman_gain(F, np.eye(n), H, Qd, Rd, discrete=True, what="discrete Kalman filter")
    P = dsol.X
    S = H @ P @ H.T + Rd
    K_f = np.linalg.solve(S, H @ P).T  # P Hᵀ S⁻¹ (S symmetric)
    # Continuous design: sensor noise intensity Rd·dt (white noise of variance std² sampled at dt).
    L_c, csol = kalman_gain(A, B[:, iw], H, np.eye(len(iw)), Rd * dt, what="continuous Kalman filter")
    reg_poles = np.linalg.eigvals(F - G_u @ reg.gain)
    est_poles = np.linalg.eigvals((np.eye(n) - K_f @ H) @ F)
    return LQGDesign(reg, sensors, std, dt, F, G_u, H, D_u, Qd, Rd, K_f, P, L, L_c, reg_poles, est_poles,
                     dsol.residual, csol.residual)


def kalman_filter(design: LQGDesign, *, steady_state: bool = True) -> KalmanFilter:
    """A :class:`filterpy.kalman.KalmanFilter` for the design's discrete plant.

    ``x`` starts at zero. With ``steady_state`` its ``P`` and ``K`` are set to the
    converged (Riccati) values, ready for ``predict_steadystate``/``update_steadystate``;
    otherwise ``P`` starts at the stationary open-loop state covariance and the ordinary
    ``predict``/``update`` cycle converges to the same gain.

    Measurements passed to ``update`` must have the force feedthrough removed:
    ``z = y − D_u u``.
    """
    n, m = design.H.shape[1], design.H.shape[0]
    kf = KalmanFilter(dim_x=n, dim_z=m, dim_u=design.G_u.shape[1])
    kf.F, kf.B, kf.H = design.F.copy(), design.G_u.copy(), design.H.copy()
    kf.Q, kf.R = design.Qd.copy(), design.Rd.copy()
    kf.x = np.zeros((n, 1))
    if steady_state:
        # filterpy's P after an update is the posterior covariance (I − K H) P_prior.
        kf.P = (np.eye(n) - design.kalman_gain @ design.H) @ design.prior_covariance
        kf.P = (kf.P + kf.P.T) / 2
        kf.K = design.kalman_gain.copy()
    else:
        kf.P = scipy.linalg.solve_discrete_lyapunov(design.F, design.Qd)
    return kf


def lqg_closed_loop(plant: ct.StateSpace, design: LQGDesign, *,
                    noise_inputs: Sequence[str] = ("noise_left", "noise_right"),
                    name: str = "lqg_closed_loop") -> ct.StateSpace:
    """Continuous-time LQG loop (the design's ``continuous_gain``) for covariance analysis.

    States ``[x, x̂]``; inputs the road noises and one unit-intensity noise per sensor
    (``sensor_noise_<sensor>``, scaled by the sensor's noise intensity ``std²·dt``), so
    that :func:`busctrl.analysis.covariance.output_covariance` with all of them as
    ``noise_inputs`` gives the stationary statistics. Outputs: the plant outputs and the
    forces ``force_<seat>``.
    """
    A, B, C, D = (np.asarray(m, float) for m in (plant.A, plant.B, plant.C, plant.D))
    iu = _index(plant.input_labels, design.lqr.forces, "input")
    iw = _index(plant.input_labels, list(noise_inputs), "input")
    iy = _index(plant.output_labels, design.sensors, "output")
    K, L = design.lqr.gain, design.continuous_gain
    Bu, Bw, Hy = B[:, iu], B[:, iw], C[iy]
    n, ny = A.shape[0], len(iy)
    sqrt_r = np.diag(design.noise_std * np.sqrt(design.dt))
    # x' = A x − Bu K x̂ + Bw w ;  x̂' = (A − Bu K − L H) x̂ + L H x + L v   (D u cancels in the innovation)
    Acl = np.block([[A, -Bu @ K], [L @ Hy, A - Bu @ K - L @ Hy]])
    Bcl = np.block([[Bw, np.zeros((n, ny))], [np.zeros((n, len(iw))), L @ sqrt_r]])
    Ccl = np.vstack([np.hstack([C, -D[:, iu] @ K]), np.hstack([np.zeros((len(iu), n)), -K])])
    Dcl = np.zeros((Ccl.shape[0], Bcl.shape[1]))
    inputs = list(noise_inputs) + [f"sensor_noise_{s}" for s in design.sensors]
    states = list(plant.state_labels) + [f"estimate_{s}" for s in plant.state_labels]
    return ct.ss(Acl, Bcl, Ccl, Dcl, inputs=inputs, outputs=list(plant.output_labels) + list(design.lqr.forces),
                 states=states, name=name)
