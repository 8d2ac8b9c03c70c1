"""Algebraic Riccati equations solved and checked: one place for the LQR and Kalman gains.

Every solution is checked by its relative residual, and a second solver is tried when
the first does not reach :data:`RESIDUAL_TOL`. The order is scipy's
:func:`scipy.linalg.solve_continuous_are` / :func:`~scipy.linalg.solve_discrete_are`
(which balance the Hamiltonian or symplectic pencil first), then SLICOT through
:func:`control.care` / :func:`control.dare`. On the ~90-state road-driven bus SLICOT's
``sb02md`` (used by :func:`control.lqe`) leaves relative residuals up to 1e-2 with seat
sensors on one seat, and ``sg02ad`` (used by :func:`control.lqr` with a cross term)
flags "poor scaling" for some weights; the balanced scipy solvers reach 1e-9 there.

Equations
---------
Continuous (``discrete=False``), with ``T = X B + S``:

.. math::

    A^T X + X A - T R^{-1} T^T + Q = 0, \\qquad K = R^{-1} T^T.

Discrete (``discrete=True``), with ``T = A^T X B + S``:

.. math::

    A^T X A - X - T (R + B^T X B)^{-1} T^T + Q = 0, \\qquad K = (R + B^T X B)^{-1} T^T.

The relative residual is the Frobenius norm of the left-hand side divided by the sum of
the Frobenius norms of its terms (``‖AᵀX‖ + ‖XA‖ + ‖T R⁻¹ Tᵀ‖ + ‖Q‖`` for the continuous
equation; ``‖AᵀXA‖ + ‖X‖ + ‖T (R + BᵀXB)⁻¹ Tᵀ‖ + ‖Q‖`` for the discrete one): a
scale-free measure, about machine epsilon times the conditioning for an exact solution.

Estimators use the dual equation: the Kalman filter of ``x' = A x + G w``, ``y = C x + v``
(intensities ``W``, ``V``) is :func:`solve_riccati` of ``(Aᵀ, Cᵀ, G W Gᵀ, V)``, and its
gain is the transpose of the returned ``gain`` (:func:`kalman_gain`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg

from busctrl.errors import ParameterError

__all__ = ["RESIDUAL_TOL", "RiccatiSolution", "riccati_residual", "solve_riccati", "kalman_gain"]

#: Largest accepted relative Riccati residual (see the module docstring).
RESIDUAL_TOL = 1e-8


@dataclass(frozen=True)
class RiccatiSolution:
    """A checked stabilising solution of an algebraic Riccati equation.

    Attributes
    ----------
    X : ndarray, shape (n, n)
        The symmetric stabilising solution.
    gain : ndarray, shape (m, n)
        ``K`` (see the module docstring); the closed loop is ``A − B K``.
    poles : ndarray, shape (n,)
        Eigenvalues of ``A − B K`` [rad/s, or dimensionless for ``discrete``].
    residual : float
        Relative residual of ``X``.
    method : str
        The solver that produced ``X``: ``"scipy"`` or ``"slicot"``.
    """

    X: np.ndarray
    gain: np.ndarray
    poles: np.ndarray
    residual: float
    method: str


def _terms(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray, X: np.ndarray,
           discrete: bool) -> tuple[list[np.ndarray], np.ndarray]:
    """The terms of the Riccati equation's left-hand side (summed: the residual) and the gain."""
    if discrete:
        T = A.T @ X @ B + S
        M = R + B.T @ X @ B
        K = np.linalg.solve((M + M.T) / 2, T.T)
        AXA = A.T @ X @ A
        return [AXA, -X, -T @ K, Q], K
    T = X @ B + S
    K = np.linalg.solve(R, T.T)
    return [A.T @ X, X @ A, -T @ K, Q], K


def riccati_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, X: np.ndarray,
                     S: np.ndarray | None = None, *, discrete: bool = False) -> float:
    """Relative residual of a candidate solution ``X`` (see the module docstring).

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    Q : ndarray, shape (n, n)
    R : ndarray, shape (m, m)
    X : ndarray, shape (n, n)
    S : ndarray, shape (n, m), optional
        Cross term (zero if omitted).
    discrete : bool
        Discrete-time equation instead of the continuous one.

    Returns
    -------
    float
        ``‖sum of terms‖_F / sum of ‖term‖_F`` (0 for an all-zero equation).
    """
    A, B, Q, R, X = (np.asarray(m, float) for m in (A, B, Q, R, X))
    S = np.zeros(B.shape) if S is None else np.asarray(S, float)
    terms, _ = _terms(A, B, Q, R, S, X, discrete)
    scale = sum(np.linalg.norm(t) for t in terms)
    return float(np.linalg.norm(sum(terms)) / scale) if scale > 0 else 0.0


def _scipy(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
           discrete: bool) -> np.ndarray:
    solve = scipy.linalg.solve_discrete_are if discrete else scipy.linalg.solve_continuous_are
    return solve(A, B, Q, R, s=S, balanced=True)


def _slicot(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
            discrete: bool) -> np.ndarray:
    from slycot.exceptions import SlycotResultWarning

    with warnings.catch_warnings():
        # sb02md only warns on poor scaling; treat it as a failure, as ct.care does for sg02ad.
        warnings.simplefilter("error", SlycotResultWarning)
        solve = ct.dare if discrete else ct.care
        cross = S if np.any(S) else None
        X, _, _ = solve(A, B, Q, R, cross, method="slycot")
    return X


_SOLVERS = (("scipy", _scipy), ("slicot", _slicot))


def solve_riccati(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray | None = None, *,
                  discrete: bool = False, what: str = "Riccati equation",
                  tol: float = RESIDUAL_TOL) -> RiccatiSolution:
    """The stabilising solution of a continuous or discrete algebraic Riccati equation, checked.

    Solvers are tried in order (scipy's balanced solver, then SLICOT); the first whose
    solution is stabilising and has a relative residual at most ``tol`` is returned.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    Q : ndarray, shape (n, n)
        Symmetrised here as ``(Q + Qᵀ)/2``.
    R : ndarray, shape (m, m)
        Positive definite; symmetrised here.
    S : ndarray, shape (n, m), optional
        Cross term.
    discrete : bool
        Discrete-time equation.
    what : str
        What is being designed (``"LQR"``, ``"Kalman filter"``...), for the error message.
    tol : float
        Largest accepted relative residual.

    Returns
    -------
    RiccatiSolution

    Raises
    ------
    ParameterError
        If no solver reaches ``tol`` with a stabilising solution; the message gives each
        solver's residual or failure.
    """
    A, B = np.asarray(A, float), np.asarray(B, float)
    Q, R = np.asarray(Q, float), np.asarray(R, float)
    Q, R = (Q + Q.T) / 2, (R + R.T) / 2
    S = np.zeros(B.shape) if S is None else np.asarray(S, float)
    outcomes = []
    for name, solver in _SOLVERS:
        try:
            X = np.asarray(solver(A, B, Q, R, S, discrete), float)
        except Exception as exc:  # any solver failure means: try the next one
            first_line = (str(exc).splitlines() or [""])[0][:80]
            outcomes.append(f"{name}: failed ({type(exc).__name__}: {first_line})")
            continue
        if not np.all(np.isfinite(X)):
            outcomes.append(f"{name}: non-finite solution")
            continue
        X = (X + X.T) / 2
        terms, K = _terms(A, B, Q, R, S, X, discrete)
        scale = sum(np.linalg.norm(t) for t in terms)
        residual = float(np.linalg.norm(sum(terms)) / scale) if scale > 0 else 0.0
        poles = np.linalg.eigvals(A - B @ K)
        stable = np.max(np.abs(poles)) < 1 if discrete else np.max(poles.real) < 0
        if residual <= tol and stable:
            return RiccatiSolution(X, K, poles, residual, name)
        outcomes.append(f"{name}: relative residual {residual:.1e}" + ("" if stable else ", not stabilising"))
    raise ParameterError(f"{what}: no Riccati solver reached a relative residual of {tol:.0e} with a "
                         f"stabilising solution ({'; '.join(outcomes)}); the weights or noise levels may "
                         "make the problem too badly scaled")


def kalman_gain(A: np.ndarray, G: np.ndarray, C: np.ndarray, W: np.ndarray, V: np.ndarray, *,
                discrete: bool = False, what: str = "Kalman filter",
                tol: float = RESIDUAL_TOL) -> tuple[np.ndarray, RiccatiSolution]:
    """Steady-state Kalman gain of ``x' = A x + G w``, ``y = C x + v`` (or its discrete form).

    Parameters
    ----------
    A : ndarray, shape (n, n)
    G : ndarray, shape (n, n_w)
    C : ndarray, shape (n_y, n)
    W : ndarray, shape (n_w, n_w)
        Process-noise intensity (continuous) or covariance (discrete).
    V : ndarray, shape (n_y, n_y)
        Measurement-noise intensity (continuous) or covariance (discrete).
    discrete, what, tol
        As for :func:`solve_riccati`.

    Returns
    -------
    L : ndarray, shape (n, n_y)
        Continuous: ``P Cᵀ V⁻¹`` (as :func:`control.lqe`). Discrete: the predictor gain
        ``A P Cᵀ (C P Cᵀ + V)⁻¹`` (as :func:`control.dlqe`), ``P`` the prior covariance.
    solution : RiccatiSolution
        Of the dual equation; ``solution.X`` is ``P``, ``solution.poles`` the estimator
        poles ``eig(A − L C)``.
    """
    A, G, C = (np.asarray(m, float) for m in (A, G, C))
    sol = solve_riccati(A.T, C.T, G @ np.asarray(W, float) @ G.T, V, discrete=discrete, what=what, tol=tol)
    return sol.gain.T, sol
