"""Exact sampling of continuous linear dynamics: input holds and the sampled white-noise covariance.

The one place busctrl.controllers discretises ``x' = A x + B u``:

:func:`hold_discretization`
    Zero-order hold on some inputs (forces: held over ``[t_k, t_k+1)``) and first-order
    hold on others (road samples: linear between samples), by one matrix exponential of
    the augmented system. With zero-order-hold inputs only it is the exact zero-order
    hold of :func:`control.sample_system` (``method="zoh"``, scipy's
    :func:`~scipy.signal.cont2discrete`), to rounding.
:func:`discrete_noise_covariance`
    The transition ``exp(A dt)`` and the covariance of unit-intensity continuous white noise
    integrated over one sample (Van Loan's method), for Kalman filters and the covariance of
    sampled loops.

Used by the step loop's plant (:func:`busctrl.controllers.stepping.discretize`), the LQG's
discrete Kalman filter (:func:`busctrl.controllers.lqg.lqg_design`), the covariance of sampled
devices (:func:`busctrl.controllers.sampled.sampled_covariance_metrics`) and the comparison's
road estimator (:mod:`busctrl.controllers.state_feedback`).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["hold_discretization", "discrete_noise_covariance"]


def hold_discretization(A: np.ndarray, dt: float, *, zoh: np.ndarray | None = None, foh: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact discretisation of ``x' = A x + B_zoh u + B_foh r`` over one sample ``dt`` [s].

    ``u`` is held constant over ``[t_k, t_k+1)`` (zero-order hold); ``r`` is linear between
    its samples, ``r(t_k + τ) = r_k + (r_k+1 − r_k) τ/dt`` (first-order hold), so that

    ``x_k+1 = phi x_k + gamma_zoh u_k + gamma_foh r_k + gamma_foh_slope (r_k+1 − r_k)``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        Continuous state matrix [1/s].
    dt : float
        Sample time [s].
    zoh : ndarray, shape (n, n_u), optional
        Input matrix of the zero-order-hold inputs (none by default).
    foh : ndarray, shape (n, n_r), optional
        Input matrix of the first-order-hold inputs (none by default).

    Returns
    -------
    phi : ndarray, shape (n, n)
        ``exp(A dt)``.
    gamma_zoh : ndarray, shape (n, n_u)
        ``∫₀^dt e^{Aτ} dτ B_zoh``.
    gamma_foh, gamma_foh_slope : ndarray, shape (n, n_r)
        The first-order-hold terms of ``r_k`` and of the slope ``r_k+1 − r_k``.

    Examples
    --------
    >>> import numpy as np
    >>> phi, g, _, _ = hold_discretization(np.array([[-2.0]]), 0.1, zoh=np.array([[2.0]]))
    >>> bool(np.isclose(phi[0, 0], np.exp(-0.2))), bool(np.isclose(g[0, 0], 1 - np.exp(-0.2)))
    (True, True)
    """
    A = np.asarray(A, float)
    n = A.shape[0]
    B_u = np.zeros((n, 0)) if zoh is None else np.asarray(zoh, float)
    B_r = np.zeros((n, 0)) if foh is None else np.asarray(foh, float)
    nr, nu = B_r.shape[1], B_u.shape[1]
    # d/dt [x; r; s; u] = [[A, B_r, 0, B_u], [0, 0, I/dt, 0], [0]*3, [0]*3]: r(t) = r_k + s t/dt.
    big = np.zeros((n + 2 * nr + nu, n + 2 * nr + nu))
    big[:n, :n] = A
    big[:n, n:n + nr] = B_r
    big[:n, n + 2 * nr:] = B_u
    big[n:n + nr, n + nr:n + 2 * nr] = np.eye(nr) / dt
    E = scipy.linalg.expm(big * dt)
    return E[:n, :n], E[:n, n + 2 * nr:], E[:n, n:n + nr], E[:n, n + nr:n + 2 * nr]


def discrete_noise_covariance(A: np.ndarray, Bw: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``(exp(A dt), ∫₀^dt e^{Aτ} Bw Bwᵀ e^{Aᵀτ} dτ)`` by Van Loan's method.

    The state transition and covariance of the discrete process noise for
    unit-intensity continuous white noise through ``Bw``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        Continuous state matrix [1/s].
    Bw : ndarray, shape (n, n_w)
        Noise input matrix (unit-intensity white noises).
    dt : float
        Sample time [s].

    Returns
    -------
    F : ndarray, shape (n, n)
        ``exp(A dt)``.
    Qd : ndarray, shape (n, n)
        Symmetric covariance of the noise integrated over one sample.
    """
    n = A.shape[0]
    M = np.block([[-A, Bw @ Bw.T], [np.zeros((n, n)), A.T]]) * dt
    E = scipy.linalg.expm(M)
    F = E[n:, n:].T
    Qd = F @ E[:n, n:]
    return F, (Qd + Qd.T) / 2
