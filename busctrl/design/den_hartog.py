"""Classical optimum absorbers on an undamped single-DOF primary, closed form and numerical.

The primary is a mass ``M`` on a spring ``K`` (natural frequency ``ω_p = sqrt(K/M)``), the
absorber a mass ``m = μ M`` joined to it by a spring ``k`` and a damper ``c``. The design
variables are the tuning ratio ``f = ω_a/ω_p`` (``ω_a = sqrt(k/m)``) and the absorber
damping ratio ``ζ = c / (2 m ω_a)``. A force ``F`` acts on the primary and the response is
the primary displacement ``x``, normalised by the static deflection ``F/K``.

Closed forms (stated here as used and verified by the tests):

* Harmonic force, minimise the peak of ``|x K / F|`` over frequency (H-infinity).
  Den Hartog (*Mechanical Vibrations*, 1956; Brock 1946 for the damping), fixed-point
  method: ``f = 1/(1+μ)``, ``ζ = sqrt(3μ / (8 (1+μ)³))``. Den Hartog's damping is an
  approximation (the average of the two fixed-point slope conditions); the exact minimax
  optimum is Nishihara & Asami (*J. Vib. Acoust.* 124, 2002):

  .. math::

      f = \\frac{2}{1+μ}\\sqrt{\\frac{2\\,(16 + 23μ + 9μ² + 2(2+μ)\\sqrt{4+3μ})}{3\\,(64 + 80μ + 27μ²)}},
      \\qquad ζ = \\frac14\\sqrt{\\frac{8 + 9μ − 4\\sqrt{4+3μ}}{1+μ}}.

  The exact ``f`` is within 1.4e-4 of Den Hartog's for μ <= 0.2, but the exact ``ζ`` exceeds
  Den Hartog's by about ``μ`` relative (5 % at μ = 0.05, 10 % at μ = 0.1): the two agree to
  1 % only for μ below about 0.009.
* White-noise force, minimise the variance of ``x`` (H2). Warburton (*Earthq. Eng. Struct.
  Dyn.* 10, 1982), Asami et al. (2002): ``f = sqrt(1 + μ/2) / (1+μ)``,
  ``ζ = sqrt(μ (1 + 3μ/4) / (4 (1+μ)(1 + μ/2)))``; this one is exact.

The numerical optimisers below use :func:`sdof_peak` (the peak of the exact frequency
response on a pole-resolving grid, refined) and :func:`control.lyap` (exact variance)
with :func:`scipy.optimize.minimize`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.optimize

from busctrl.errors import ParameterError

__all__ = [
    "TuningResult",
    "den_hartog_harmonic",
    "nishihara_asami_harmonic",
    "h2_white_noise_force",
    "sdof_with_absorber",
    "optimize_sdof_hinf",
    "optimize_sdof_h2",
    "sdof_peak",
]


def _check_mu(mu: float) -> float:
    mu = float(mu)
    if not (np.isfinite(mu) and mu > 0):
        raise ParameterError(f"mu = {mu!r} (mass ratio m/M, dimensionless): must be a positive finite number")
    return mu


def den_hartog_harmonic(mu: float) -> tuple[float, float]:
    """Den Hartog's harmonic optimum ``(f, ζ)``: ``1/(1+μ)`` and ``sqrt(3μ/(8(1+μ)³))``.

    Parameters
    ----------
    mu : float
        Mass ratio ``m/M`` [-], > 0.

    Returns
    -------
    f, zeta : float
        Tuning ratio ``ω_a/ω_p`` [-] and absorber damping ratio ``c/(2 m ω_a)`` [-].
    """
    mu = _check_mu(mu)
    return 1.0 / (1.0 + mu), float(np.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3)))


def nishihara_asami_harmonic(mu: float) -> tuple[float, float]:
    """The exact harmonic (minimax) optimum ``(f, ζ)`` of Nishihara & Asami (2002)."""
    mu = _check_mu(mu)
    r = np.sqrt(4.0 + 3.0 * mu)
    f = 2.0 / (1.0 + mu) * np.sqrt(2.0 * (16.0 + 23.0 * mu + 9.0 * mu**2 + 2.0 * (2.0 + mu) * r)
                                   / (3.0 * (64.0 + 80.0 * mu + 27.0 * mu**2)))
    zeta = 0.25 * np.sqrt((8.0 + 9.0 * mu - 4.0 * r) / (1.0 + mu))
    return float(f), float(zeta)


def h2_white_noise_force(mu: float) -> tuple[float, float]:
    """The H2 optimum ``(f, ζ)`` for a white-noise force on the undamped primary (exact)."""
    mu = _check_mu(mu)
    f = np.sqrt(1.0 + mu / 2.0) / (1.0 + mu)
    zeta = np.sqrt(mu * (1.0 + 0.75 * mu) / (4.0 * (1.0 + mu) * (1.0 + mu / 2.0)))
    return float(f), float(zeta)


def sdof_with_absorber(mu: float, f: float, zeta: float) -> ct.StateSpace:
    """Primary (M = 1, K = 1) with an absorber; input ``force`` [F/K units], output ``x`` [-].

    States ``x, x_absorber, x_rate, x_absorber_rate``; the output is ``x K / F``.
    """
    mu = _check_mu(mu)
    m, k, c = mu, mu * f**2, 2.0 * zeta * mu * f
    mass = np.diag([1.0, m])
    stiffness = np.array([[1.0 + k, -k], [-k, k]])
    damping = np.array([[c, -c], [-c, c]])
    m_inv = np.linalg.inv(mass)
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-m_inv @ stiffness, -m_inv @ damping]])
    b = np.vstack([np.zeros((2, 1)), m_inv @ np.array([[1.0], [0.0]])])
    return ct.ss(a, b, [[1.0, 0.0, 0.0, 0.0]], [[0.0]], inputs=["force"], outputs=["x"],
                 states=["x", "x_absorber", "x_rate", "x_absorber_rate"], name="sdof_absorber")


@dataclass(frozen=True)
class TuningResult:
    """A numerically optimised ``(f, ζ)`` with the objective and scipy's report.

    Attributes
    ----------
    f, zeta : float
        Tuning ratio and absorber damping ratio [-].
    objective : float
        Peak ``|x K/F|`` (H-infinity) or ``E[x²]`` per unit white-noise intensity (H2).
    optimizer_result : scipy.optimize.OptimizeResult
        Nelder-Mead on ``(ln f, ln ζ)``, minimising the log of the objective.
    """

    f: float
    zeta: float
    objective: float
    optimizer_result: scipy.optimize.OptimizeResult


def _optimize(objective, x0: tuple[float, float]) -> TuningResult:
    # minimise ln(objective) over (ln f, ln ζ): both well scaled, so absolute tolerances work
    res = scipy.optimize.minimize(lambda x: np.log(objective(x)), np.log(x0), method="Nelder-Mead",
                                  options={"xatol": 1e-9, "fatol": 1e-13, "maxiter": 2000})
    f, zeta = np.exp(res.x)
    return TuningResult(float(f), float(zeta), float(np.exp(res.fun)), res)


def optimize_sdof_hinf(mu: float, *, start: tuple[float, float] = (1.0, 0.1)) -> TuningResult:
    """Minimise the peak of ``|x K/F|`` over frequency, numerically.

    The peak of each design is :func:`sdof_peak`: the exact ``|H(jω)|`` on a grid that
    resolves both resonances, each local maximum then refined to 1e-12 rad/s. (SLICOT's
    :func:`control.linfnorm` fails on this system for some mass ratios, e.g. 0.001294, with
    "QR algorithm did not converge".) The result equals :func:`nishihara_asami_harmonic`
    to about 1e-7.
    """
    mu = _check_mu(mu)
    return _optimize(lambda x: sdof_peak(mu, *np.exp(x)), start)


def sdof_peak(mu: float, f: float, zeta: float) -> float:
    """Peak over ω of ``|x K/F|`` of :func:`sdof_with_absorber`, from its frequency response.

    ``H(jω) = N/D`` with ``N = k − μω² + jcω`` and
    ``D = (1 + k − ω² + jcω) N − (k + jcω)²`` (``k = μf²``, ``c = 2ζμf``, primary
    ``M = K = 1``). Sampled on a uniform grid plus points across every pole
    (``Im λ + t·|Re λ|``, ``t`` in [−4, 4]); every sampled local maximum is refined by a
    bounded scalar search. Returns ``inf`` for an undamped design (``ζ = 0``).
    """
    mu = _check_mu(mu)
    k, c = mu * f**2, 2.0 * zeta * mu * f
    if not (np.isfinite(k) and np.isfinite(c) and k > 0):
        raise ParameterError(f"f = {f!r}, zeta = {zeta!r}: need a positive finite tuning and damping")
    if c <= 0:
        return float("inf")

    def mag(w: np.ndarray | float) -> np.ndarray:
        jw = 1j * np.asarray(w, dtype=float)
        num = k + mu * jw**2 + c * jw
        den = (1.0 + k + jw**2 + c * jw) * num - (k + c * jw) ** 2
        return np.abs(num / den)

    poles = np.linalg.eigvals(np.asarray(sdof_with_absorber(mu, f, zeta).A, dtype=float))
    top = 2.0 * max(1.0, float(np.max(np.abs(poles))))
    t = np.linspace(-4.0, 4.0, 41)
    grid = [np.linspace(0.0, top, 2001)]
    grid += [lam.imag + t * max(-lam.real, 1e-12 * top) for lam in poles if lam.imag > 0]
    w = np.unique(np.clip(np.concatenate(grid), 0.0, top))
    a = mag(w)
    best = float(a.max())
    padded = np.pad(a, 1, constant_values=-np.inf)
    for i in np.nonzero((padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:]))[0]:
        lo, hi = w[max(i - 1, 0)], w[min(i + 1, w.size - 1)]
        if hi > lo:
            res = scipy.optimize.minimize_scalar(lambda x: -float(mag(x)), bounds=(lo, hi), method="bounded",
                                                 options={"xatol": 1e-12})
            best = max(best, -float(res.fun))
    return best


def optimize_sdof_h2(mu: float, *, start: tuple[float, float] = (1.0, 0.1)) -> TuningResult:
    """Minimise the variance of ``x`` under a unit-intensity white-noise force, numerically.

    The variance is ``C X Cᵀ`` with ``A X + X Aᵀ + B Bᵀ = 0`` (:func:`control.lyap`).
    """
    mu = _check_mu(mu)

    def variance(x: np.ndarray) -> float:
        sys = sdof_with_absorber(mu, *np.exp(x))
        cov = ct.lyap(sys.A, sys.B @ sys.B.T)
        return float((sys.C @ cov @ sys.C.T)[0, 0])

    return _optimize(variance, start)
