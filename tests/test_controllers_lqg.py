"""LQG: the Kalman filter's steady-state gain equals the Riccati solution; LQG is bounded by LQR;
on the bus, the covariance figures match a time simulation of the loop."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
import scipy.linalg
from _road_plant import road_plant, simulated_rms
from _seat_on_base import seat_on_base
from filterpy.kalman import KalmanFilter

from busctrl.controllers.discretization import discrete_noise_covariance
from busctrl.controllers.lqg import SensorNoise, kalman_filter, lqg_closed_loop, lqg_design
from busctrl.controllers.lqr import LQRWeights, closed_loop, covariance_metrics


@pytest.fixture
def design():
    noise = SensorNoise(seat_accelerometer_m_s2=0.05, travel_m=5e-4, base_accelerometer_m_s2=0.05,
                        sample_rate_hz=500.0)
    return seat_on_base(), lqg_design(seat_on_base(), seats="p1", noise=noise, noise_inputs=["noise_left"])


def test_filterpy_gain_converges_to_riccati():
    # A damped oscillator sampled at 100 Hz with full-rank process noise: filterpy's
    # predict/update cycle from P = I converges to the gain built from control.dlqe's P.
    A = np.array([[0.0, 1.0], [-400.0, -8.0]])
    F, Qd = discrete_noise_covariance(A, np.array([[0.2, 0.0], [0.0, 1.0]]), 0.01)
    H, R = np.array([[1.0, 0.0]]), np.array([[1e-4]])
    kf = KalmanFilter(dim_x=2, dim_z=1)
    kf.F, kf.H, kf.Q, kf.R, kf.P = F, H, Qd, R, np.eye(2)
    for _ in range(2000):  # the Riccati recursion converges geometrically; 2000 steps reach rounding
        kf.predict()
        kf.update(np.zeros((1, 1)))
    L, P, _ = ct.dlqe(F, np.eye(2), H, Qd, R)
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    np.testing.assert_allclose(kf.P_prior, P, rtol=1e-9)  # rounding of two Riccati solutions
    np.testing.assert_allclose(kf.K, K, rtol=1e-9)
    np.testing.assert_allclose(L, F @ K, rtol=1e-9)  # dlqe's predictor gain is F times filterpy's


def test_design_gains_agree_with_dlqe(design):
    _, d = design
    np.testing.assert_allclose(d.predictor_gain, d.F @ d.kalman_gain, rtol=1e-9,
                               atol=1e-12 * np.abs(d.predictor_gain).max())
    assert np.max(np.abs(d.estimator_poles)) < 1 and np.max(np.abs(d.regulator_poles)) < 1


def test_steady_state_filter_is_a_fixed_point(design):
    _, d = design
    kf = kalman_filter(d, steady_state=True)
    kf.predict(u=np.zeros((1, 1)))
    kf.update(np.zeros((3, 1)))
    # One full predict/update from the Riccati values leaves the gain unchanged.
    np.testing.assert_allclose(kf.K, d.kalman_gain, rtol=1e-6, atol=1e-9 * np.abs(d.kalman_gain).max())
    np.testing.assert_allclose(kf.P_prior, d.prior_covariance, rtol=1e-6,
                               atol=1e-9 * np.abs(d.prior_covariance).max())


def test_lqg_cost_bounded_below_by_lqr(design):
    # Separation: the LQG cost is the LQR cost plus the estimation penalty, so never lower.
    plant, d = design
    w = d.lqr.weights
    cl_lqr = closed_loop(plant, d.lqr.gain, d.lqr.forces)
    cl_lqg = lqg_closed_loop(plant, d, noise_inputs=["noise_left"])
    assert d.stable

    def cost(m):
        return (w.weighted_acceleration * m["weighted_acceleration_rms_m_s2"] ** 2
                + w.travel * (m["travel_rms_m"] / w.travel_ref_m) ** 2
                + w.force * (m["force_rms_N"] / w.force_ref_N) ** 2)

    j_lqr = cost(covariance_metrics(cl_lqr, ["p1"], noise_inputs=["noise_left"])["p1"])
    j_lqg = cost(covariance_metrics(cl_lqg, ["p1"], noise_inputs=cl_lqg.input_labels)["p1"])
    assert j_lqr <= j_lqg
    # With 100x less sensor noise the LQG approaches the LQR.
    quiet = SensorNoise(seat_accelerometer_m_s2=5e-4, travel_m=5e-6, base_accelerometer_m_s2=5e-4,
                        sample_rate_hz=500.0)
    d2 = lqg_design(plant, seats="p1", noise=quiet, noise_inputs=["noise_left"], weights=LQRWeights())
    cl2 = lqg_closed_loop(plant, d2, noise_inputs=["noise_left"])
    j2 = cost(covariance_metrics(cl2, ["p1"], noise_inputs=cl2.input_labels)["p1"])
    assert j_lqr <= j2 < j_lqg


def test_continuous_lqe_is_stable(design):
    plant, d = design
    L = d.continuous_gain
    H = np.asarray(plant.C)[[list(plant.output_labels).index(s) for s in d.sensors]]
    assert np.max(np.linalg.eigvals(np.asarray(plant.A) - L @ H).real) < 0
    assert isinstance(ct.ss(plant.A, plant.B, plant.C, plant.D), ct.StateSpace)


# ---------------------------------------------------------------- the road-driven bus
@pytest.fixture(scope="module")
def bus_plant():
    return road_plant()


def _filter_residuals(plant, d):
    """Relative residuals of both filter Riccati solutions, written out independently."""
    A, B = np.asarray(plant.A), np.asarray(plant.B)
    Bw = B[:, [list(plant.input_labels).index(u) for u in ("noise_left", "noise_right")]]
    H = np.asarray(plant.C)[[list(plant.output_labels).index(s) for s in d.sensors]]
    # Continuous: A P + P Aᵀ − P Hᵀ V⁻¹ H P + Bw Bwᵀ = 0, V = Rd·dt, and L = P Hᵀ V⁻¹.
    V = d.Rd * d.dt
    # The Lyapunov equation of the closed loop, solved after an exact power-of-two state scaling
    # (x = diag(s) x̃): unscaled (‖A‖_F ≈ 8e6) this check's own solve left 6e-10 to 1.4e-8
    # depending on the BLAS kernel; scaled, 4e-13 to 5e-13 on every kernel tried.
    Acl, Qcl = A - d.continuous_gain @ H, Bw @ Bw.T + d.continuous_gain @ V @ d.continuous_gain.T
    _, (s, _) = scipy.linalg.matrix_balance(Acl, permute=False, separate=True)
    P = scipy.linalg.solve_continuous_lyapunov(Acl / s[:, None] * s[None, :], -Qcl / s[:, None] / s[None, :])
    P = P * s[:, None] * s[None, :]
    terms = [A @ P, P @ A.T, -P @ H.T @ np.linalg.solve(V, H @ P), Bw @ Bw.T]
    cont = np.linalg.norm(sum(terms)) / sum(np.linalg.norm(t) for t in terms)
    # Discrete (prior covariance): F P Fᵀ − P − F P Hᵀ S⁻¹ H P Fᵀ + Qd = 0, S = H P Hᵀ + Rd.
    F, P = d.F, d.prior_covariance
    terms = [F @ P @ F.T, -P, -F @ P @ H.T @ np.linalg.solve(H @ P @ H.T + d.Rd, H @ P @ F.T), d.Qd]
    disc = np.linalg.norm(sum(terms)) / sum(np.linalg.norm(t) for t in terms)
    return cont, disc


@pytest.mark.parametrize("sensor_seats", [None, "all"])
def test_lqg_on_the_bus_residuals_and_simulation(bus_plant, sensor_seats):
    # The LQR gain on the Kalman estimate, sensors at the actuated seat only (the default) or
    # at every seat. Both filter gains solve their Riccati equations to 1e-8 relative. The
    # continuous P is recovered from the gain through a Lyapunov equation (the closed-loop
    # form of the Riccati equation), so the check does not trust the returned P.
    plant = bus_plant
    d = lqg_design(plant, seats="p1", sensor_seats=sensor_seats)
    cont, disc = _filter_residuals(plant, d)
    assert cont < 1e-8 and disc < 1e-8
    assert d.continuous_filter_residual < 1e-8 and d.filter_residual < 1e-8 and d.lqr.riccati_residual < 1e-8
    # Covariance figures of the continuous loop against the discrete loop that runs on a
    # controller (steady-state filter predict/update at 1 kHz, force held over each step)
    # stepped by busctrl's stepper: 3 seeds x 30 s. Their difference is the 1 kHz
    # discretisation (< 0.5 % on a_w, ~3 % on the unweighted acceleration, which the
    # force's sensor noise reaches directly); the inaccurate SLICOT filter gain put the
    # covariance a_w 17 % above the simulation.
    cl = lqg_closed_loop(plant, d)
    m = covariance_metrics(cl, ["p1"], noise_inputs=cl.input_labels)["p1"]
    cov = np.array([m["weighted_acceleration_rms_m_s2"], m["acceleration_rms_m_s2"], m["travel_rms_m"],
                    m["force_rms_N"]])
    K, Kf, F, G, H, Du = d.lqr.gain, d.kalman_gain, d.F, d.G_u, d.H, d.D_u
    iy = [list(plant.output_labels).index(s) for s in d.sensors]

    def factory(rng, n):
        v = rng.standard_normal((len(iy), n)) * d.noise_std[:, None]
        state = {"x": np.zeros(F.shape[0]), "u": np.zeros(K.shape[0])}

        def controller(k, y, x):
            z = y[iy] + v[:, k] - Du @ state["u"]  # measurement, force feedthrough removed
            prior = F @ state["x"] + G @ state["u"] if k else state["x"]
            state["x"] = prior + Kf @ (z - H @ prior)
            state["u"] = -K @ state["x"]
            return state["u"]

        return controller

    sim = simulated_rms(plant, ["aw_p1", "a_p1", "travel_p1"], list(d.lqr.forces), factory)
    np.testing.assert_allclose(sim.mean(axis=0), cov, rtol=0.05)
