"""The stationary covariance of a loop closed by a sampled linear controller, between the samples too.

A continuous plant ``x' = A x + B_w w + B_u u`` (``w`` unit-intensity white noise, possibly
restricted to a band) is read at ``t_k = k·dt`` by a linear discrete controller
(:class:`SampledController`) whose force ``u_k`` is held over ``[t_k, t_k+1)`` (zero-order
hold). The passenger feels the output ``y(t) = C x(t) + D u(t)`` at every instant, not only
at the samples: :func:`sampled_loop_covariance` returns the covariance of ``y`` *averaged
over the sample period* (the continuous-time mean square a long record holds),

``Y = (1/dt) ∫₀^dt E[y(t_k+τ) y(t_k+τ)ᵀ] dτ``,

the lifted computation: the loop state ``z_k`` at the samples (plant, controller and held
force) has the stationary covariance of the discrete loop; between the samples
``x(t_k+τ) = e^{Aτ} x_k + Γ(τ) u_k + ∫₀^τ e^{A(τ−s)} B_w w ds`` exactly (the
within-period noise independent of ``z_k``). The average over ``τ`` is taken by
Gauss–Legendre quadrature on the period (:data:`INTERSAMPLE_NODES` nodes): the integrand
is smooth (analytic) within one period, so the quadrature converges spectrally; at the
paper's fastest dynamics and ``dt ≤ 2 ms`` six nodes agree with twelve to better than
1e-9 relative (``tests/test_controllers_intersample.py``).

White noise over all frequencies: the discrete Lyapunov equation for ``z`` and Van Loan's
integral for the within-period noise (:mod:`busctrl.controllers.discretization`). Noise in a
band (the synthesized roads): the exact frequency-domain integral over the band of the
same lifted response, by adaptive quadrature.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.integrate
import scipy.linalg

from busctrl.controllers.discretization import discrete_noise_covariance, hold_discretization
from busctrl.errors import ParameterError
from busctrl.parallel import single_threaded_blas

__all__ = ["SampledController", "INTERSAMPLE_NODES", "sampled_loop", "sampled_loop_covariance"]

#: Gauss–Legendre nodes of the average over one sample period.
INTERSAMPLE_NODES: int = 6


@dataclass(frozen=True)
class SampledController:
    """A linear discrete controller reading a continuous plant at its samples.

    At ``t_k`` it reads ``m_k = C_m x_k + D_m u_{k−1} + n_k`` (the plant with the previous
    force still held, plus discrete white sensor noise ``n_k`` of covariance
    ``noise_cov``) and returns ``f_k = C ξ_k + D m_k + D_prev u_{k−1}``;
    ``ξ_{k+1} = A ξ_k + B m_k + B_prev u_{k−1}``. The force applied over ``[t_k, t_k+1)`` is
    ``u_k = f_k``, or ``f_{k−1}`` with a one-sample computational delay.

    Attributes
    ----------
    A, B, C, D : ndarray
        Controller matrices, shapes (n_ξ, n_ξ), (n_ξ, n_m), (n_u, n_ξ), (n_u, n_m).
    Cm, Dm : ndarray
        Measurement matrices on the plant state and the held force, shapes (n_m, n), (n_m, n_u).
    B_prev, D_prev : ndarray, optional
        Terms in the previous applied force, shapes (n_ξ, n_u), (n_u, n_u); zero by default.
    noise_cov : ndarray, optional
        Covariance of the sensor noise ``n_k``, shape (n_m, n_m) [unit²]; none by default.
    delay : bool
        One-sample computational delay.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Cm: np.ndarray
    Dm: np.ndarray
    B_prev: np.ndarray | None = None
    D_prev: np.ndarray | None = None
    noise_cov: np.ndarray | None = None
    delay: bool = False


def sampled_loop(F: np.ndarray, G: np.ndarray, ctrl: SampledController
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The discrete loop ``z_{k+1} = A_cl z_k + [I; 0] w_k + E_n n_k`` and the force ``u_k = K_u z_k + N_u n_k``.

    ``z = [x, ξ, u_{k−1} (, f_{k−1})]``; ``F = e^{A dt}``, ``G`` the zero-order-hold force
    matrix over one sample.

    Returns
    -------
    A_cl : ndarray, shape (n_z, n_z)
    E_n : ndarray, shape (n_z, n_m)
    K_u : ndarray, shape (n_u, n_z)
    N_u : ndarray, shape (n_u, n_m)
    """
    n, nu = G.shape
    nxi, nm = ctrl.A.shape[0], ctrl.Cm.shape[0]
    Bp = np.zeros((nxi, nu)) if ctrl.B_prev is None else np.asarray(ctrl.B_prev, float)
    Dp = np.zeros((nu, nu)) if ctrl.D_prev is None else np.asarray(ctrl.D_prev, float)
    nz = n + nxi + nu + (nu if ctrl.delay else 0)
    ix, ixi, iup = slice(0, n), slice(n, n + nxi), slice(n + nxi, n + nxi + nu)
    Kf = np.zeros((nu, nz))  # f_k without noise
    Kf[:, ix], Kf[:, ixi], Kf[:, iup] = ctrl.D @ ctrl.Cm, ctrl.C, ctrl.D @ ctrl.Dm + Dp
    Nf = np.asarray(ctrl.D, float)
    if ctrl.delay:
        iq = slice(n + nxi + nu, nz)
        Ku = np.zeros((nu, nz))
        Ku[:, iq] = np.eye(nu)
        Nu = np.zeros((nu, nm))
    else:
        Ku, Nu = Kf, Nf
    Acl = np.zeros((nz, nz))
    En = np.zeros((nz, nm))
    Acl[ix, ix] = F
    Acl[ix] += G @ Ku
    En[ix] = G @ Nu
    Acl[ixi, ix], Acl[ixi, ixi], Acl[ixi, iup] = ctrl.B @ ctrl.Cm, ctrl.A, ctrl.B @ ctrl.Dm + Bp
    En[ixi] = ctrl.B
    Acl[iup], En[iup] = Ku, Nu
    if ctrl.delay:
        Acl[iq], En[iq] = Kf, Nf
    return Acl, En, Ku, Nu


def _balanced_dlyap(Acl: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The stationary covariance ``X = A_cl X A_clᵀ + Q``, after an exact diagonal balancing (powers of two)."""
    _, (sc, _) = scipy.linalg.matrix_balance(Acl, permute=False, separate=True)
    Ab = Acl / sc[:, None] * sc[None, :]
    Qb = Q / sc[:, None] / sc[None, :]
    X = ct.dlyap(Ab, (Qb + Qb.T) / 2)
    return (X + X.T) / 2 * sc[:, None] * sc[None, :]


def _nodes(A: np.ndarray, Bu: np.ndarray, Bw: np.ndarray, dt: float, n_nodes: int
           ) -> list[tuple[float, float, np.ndarray, np.ndarray, np.ndarray]]:
    """Per Gauss–Legendre node: ``(τ, weight, e^{Aτ}, Γ(τ), Q_w(τ))``; weights sum to 1."""
    xg, wg = np.polynomial.legendre.leggauss(n_nodes)
    out = []
    for x, w in zip(xg, wg):
        tau = 0.5 * dt * (1.0 + x)
        phi, gam, _, _ = hold_discretization(A, tau, zoh=Bu)
        _, Qw = discrete_noise_covariance(A, Bw, tau)
        out.append((tau, 0.5 * w, phi, gam, Qw))
    return out


def sampled_loop_covariance(A: np.ndarray, Bw: np.ndarray, Bu: np.ndarray, C: np.ndarray, D: np.ndarray,
                            ctrl: SampledController, dt: float, *, band_hz: Sequence[float] | None = None,
                            n_nodes: int = INTERSAMPLE_NODES) -> tuple[np.ndarray, np.ndarray]:
    """Covariance of the outputs and the held force, averaged over the sample period (continuous time).

    Parameters
    ----------
    A, Bw, Bu : ndarray
        Continuous plant, shapes (n, n), (n, n_w), (n, n_u) [1/s and input units].
    C, D : ndarray
        Outputs ``y = C x + D u``, shapes (n_y, n), (n_y, n_u).
    ctrl : SampledController
    dt : float
        Sample period [s].
    band_hz : (float, float), optional
        Restrict ``w`` to this band [Hz] (the synthesized roads); ``None``: white over all
        frequencies. The sensor noise is always white (discrete).
    n_nodes : int
        Gauss–Legendre nodes of the average over the period.

    Returns
    -------
    Y : ndarray, shape (n_y + n_u, n_y + n_u)
        ``(1/dt)∫₀^dt E[[y; u] [y; u]ᵀ] dτ`` (the force is constant over the period).
    poles : ndarray
        Eigenvalues of the discrete loop.

    Raises
    ------
    ParameterError
        If the discrete loop is not stable (some ``|z| ≥ 1``).
    """
    with single_threaded_blas():  # matrices of ~100-200 and hundreds of small solves: threads only contend
        return _loop_covariance(A, Bw, Bu, C, D, ctrl, dt, band_hz, n_nodes)


def _loop_covariance(A: np.ndarray, Bw: np.ndarray, Bu: np.ndarray, C: np.ndarray, D: np.ndarray,
                     ctrl: SampledController, dt: float, band_hz: Sequence[float] | None, n_nodes: int
                     ) -> tuple[np.ndarray, np.ndarray]:
    """The body of :func:`sampled_loop_covariance`."""
    A, Bw, Bu, C, D = (np.asarray(m, float) for m in (A, Bw, Bu, C, D))
    n, ny, nu = A.shape[0], C.shape[0], Bu.shape[1]
    F, Qd = discrete_noise_covariance(A, Bw, dt)
    _, G, _, _ = hold_discretization(A, dt, zoh=Bu)
    Acl, En, Ku, Nu = sampled_loop(F, G, ctrl)
    poles = np.linalg.eigvals(Acl)
    if np.max(np.abs(poles)) >= 1.0 - 1e-12:
        raise ParameterError(f"the sampled closed loop is unstable (largest |z| = {np.max(np.abs(poles)):.6g})")
    nz = Acl.shape[0]
    lifted = []
    for tau, wt, phi, gam, Qw in _nodes(A, Bu, Bw, dt, n_nodes):
        R = np.zeros((ny + nu, nz))
        R[:ny, :n] = C @ phi
        R[:ny] += (C @ gam + D) @ Ku
        R[ny:] = Ku
        S = np.vstack([(C @ gam + D) @ Nu, Nu])
        Wc = np.vstack([C, np.zeros((nu, n))])
        lifted.append((tau, wt, phi, R, S, Wc, Qw))
    Y = np.zeros((ny + nu, ny + nu))
    if ctrl.noise_cov is not None:
        Sn = np.asarray(ctrl.noise_cov, float)
        Zn = _balanced_dlyap(Acl, En @ Sn @ En.T)
        Y += sum(wt * (R @ Zn @ R.T + S @ Sn @ S.T) for _, wt, _, R, S, _, _ in lifted)
    if band_hz is None:
        Q = np.zeros((nz, nz))
        Q[:n, :n] = Qd
        Z = _balanced_dlyap(Acl, Q)
        Y += sum(wt * (R @ Z @ R.T + Wc @ Qw @ Wc.T) for _, wt, _, R, _, Wc, Qw in lifted)
    else:
        Y += _band_part(A, Bw, F, Acl, lifted, dt, band_hz)
    return (Y + Y.T) / 2, poles


def _band_part(A: np.ndarray, Bw: np.ndarray, F: np.ndarray, Acl: np.ndarray, lifted: list, dt: float,
               band_hz: Sequence[float]) -> np.ndarray:
    """The band-limited noise's share: ``∫_band Σ_i w_i Y_i(ω) Y_i(ω)ᴴ dω/2π`` over both signs of ω.

    For the noise ``e^{jωt}``: ``V = (jωI − A)⁻¹ B_w``; the loop state at the samples
    ``z_k = (e^{jωdt} I − A_cl)⁻¹ [(e^{jωdt} I − F) V; 0] e^{jωt_k}``; between the samples
    ``y(t_k+τ) = R(τ) z_k + C (e^{jωτ} − e^{Aτ}) V e^{jωt_k}``. Evaluated in the complex
    Schur bases of ``A`` and ``A_cl`` (unitary, so as accurate as a direct solve even for the
    repeated poles of cascaded Padé sections): each frequency costs two triangular solves.
    """
    lo, hi = (2 * np.pi * float(b) for b in band_hz)
    integrand = _schur_integrand(A, Bw, F, Acl, lifted, dt)
    lo = max(lo, 1e-6 * hi)
    Y, _ = scipy.integrate.quad_vec(integrand, np.log(lo), np.log(hi), epsrel=1e-6, limit=400)
    return Y


def _schur_integrand(A: np.ndarray, Bw: np.ndarray, F: np.ndarray, Acl: np.ndarray, lifted: list, dt: float):
    """The integrand of :func:`_band_part` with ``A = U T Uᴴ``, ``A_cl = U_c T_c U_cᴴ`` (complex Schur)."""
    n, nz = A.shape[0], Acl.shape[0]
    T, U = scipy.linalg.schur(A.astype(complex), output="complex")
    Tc, Uc = scipy.linalg.schur(Acl.astype(complex), output="complex")
    WA = U.conj().T @ Bw                       # V = U (jωI − T)⁻¹ WA
    Ec = Uc.conj().T[:, :n]                    # loop Schur basis of the plant rows
    EU, EFU = Ec @ U, Ec @ (F @ U)             # (e I − F) V in the loop basis: (e EU − EFU) y
    nodes = [(tau, wt, R @ Uc, Wc @ U, Wc @ (phi @ U)) for tau, wt, phi, R, _, Wc, _ in lifted]
    eye_n, eye_z = np.eye(n), np.eye(nz)
    ztrtrs = scipy.linalg.lapack.ztrtrs
    WA = np.asfortranarray(WA)

    def integrand(logw: float) -> np.ndarray:
        w = float(np.exp(logw))
        e = np.exp(1j * w * dt)
        y, _ = ztrtrs(1j * w * eye_n - T, WA)  # LAPACK's triangular solve, without scipy's checks
        b, _ = ztrtrs(e * eye_z - Tc, e * (EU @ y) - EFU @ y)
        acc = 0.0
        for tau, wt, P, Q, QF in nodes:
            Yi = P @ b + np.exp(1j * w * tau) * (Q @ y) - QF @ y
            acc = acc + wt * (Yi @ Yi.conj().T).real
        return acc * (w / np.pi)  # both signs of ω, dω = ω d(log ω)

    return integrand
