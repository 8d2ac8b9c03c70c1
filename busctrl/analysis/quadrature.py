"""busctrl's one spectral integrator: the variance ``∫ S(f) df`` of a one-sided PSD.

Every variance busctrl takes of a PSD is one :class:`Quadrature` (nodes and weights,
``σ² ≈ Σ_k w_k S(f_k)``), built for its job:

- :meth:`Quadrature.resolving`: the trapezoidal rule on :func:`frequency_grid`, a grid that
  is log-spaced across the band plus a cluster of points across the half-power band of
  every lightly damped pole of the system. :func:`integrate_psd`, behind
  :func:`busctrl.seat_rms` and the comfort map, refines it (density doubled) until no
  variance changes by more than ``rtol`` (default 0.1 %), so the reported RMS is converged
  to better than about 0.05 %. The sweep integrates each sampled vehicle on one such grid
  at a fixed density.
- :meth:`Quadrature.log_simpson`: Simpson's rule in ``ln f`` on a grid that does not depend
  on the design, for the design loops (:class:`busctrl.design.coupling.SpectralEvaluator`),
  so that an optimiser sees a smooth objective.
- :meth:`Quadrature.trapezoid`: the trapezoidal rule on given nodes
  (:meth:`busctrl.analysis.psd.ResponsePSD.variance`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import control as ct
import numpy as np

from busctrl.analysis.covariance import check_stable
from busctrl.errors import ParameterError

__all__ = ["Quadrature", "frequency_grid", "integrate_psd"]

_BASE_POINTS_PER_DECADE = 200
_CLUSTER_HALF_WIDTH = 10.0  # in units of the pole's decay rate |Re λ|
_CLUSTER_POINTS = 81
_LIGHT_DAMPING = 0.3  # poles with damping ratio below this get a cluster


def frequency_grid(sys: ct.StateSpace, band_hz: Sequence[float], *, density: int = 1) -> np.ndarray:
    """Integration grid over ``band_hz`` [Hz] that resolves the lightly damped poles of ``sys``.

    ``200·density`` log-spaced points per decade, plus, for each pole ``λ`` with damping
    ratio below 0.3 whose damped frequency lies in the band, ``81·density`` points spread
    uniformly over ``Im λ ± 10|Re λ|`` (the half-power band is ``± |Re λ|``).

    Parameters
    ----------
    sys : control.StateSpace
        The system whose poles the grid must resolve.
    band_hz : (float, float)
        The band ``(f_min, f_max)`` [Hz], ``0 < f_min < f_max``.
    density : int
        Multiplies both point counts (1, 2, 4, ... in :func:`integrate_psd`).

    Returns
    -------
    ndarray, shape (n,)
        Sorted, unique, including both band edges [Hz].
    """
    lo, hi = (float(b) for b in band_hz)
    density = int(density)
    n_base = max(2, math.ceil(_BASE_POINTS_PER_DECADE * density * math.log10(hi / lo)) + 1)
    parts = [np.geomspace(lo, hi, n_base)]
    lam = np.linalg.eigvals(np.asarray(sys.A, dtype=float)) if sys.nstates else np.zeros(0)
    for p in lam[lam.imag > 0]:
        zeta = -p.real / abs(p)
        f_d = p.imag / (2 * np.pi)
        width = _CLUSTER_HALF_WIDTH * abs(p.real) / (2 * np.pi)
        if zeta < _LIGHT_DAMPING and lo - width < f_d < hi + width:
            parts.append(f_d + width * np.linspace(-1.0, 1.0, _CLUSTER_POINTS * density))
    f = np.unique(np.concatenate(parts))
    f = f[(f >= lo) & (f <= hi)]
    return np.unique(np.concatenate([[lo], f, [hi]]))


class Quadrature:
    """Nodes and weights of a spectral integral: ``∫ S(f) df ≈ Σ_k weights[k]·S(f_hz[k])``.

    busctrl's one spectral integrator: every variance taken of a one-sided PSD is
    :meth:`integrate` of some quadrature (:func:`integrate_psd` refines
    :meth:`resolving` grids; the sweep uses one such grid per vehicle; the design loops one
    :meth:`log_simpson` grid). Build it with one of the class methods.

    Parameters
    ----------
    f_hz : array_like, shape (n,)
        Nodes [Hz], increasing.
    weights : array_like, shape (n,)
        Weights [Hz].
    rule : str
        How the weights were made (``"trapezoid"`` or ``"log-simpson"``).

    Examples
    --------
    >>> import numpy as np
    >>> q = Quadrature.log_simpson((0.5, 50.0), 201)
    >>> float(q.integrate(1.0 / q.f_hz))  # ∫ df/f = ln 100, exact for Simpson in ln f
    4.605170185988...
    """

    def __init__(self, f_hz: Sequence[float] | np.ndarray, weights: Sequence[float] | np.ndarray,
                 rule: str) -> None:
        f = np.array(f_hz, dtype=float)  # copies: the nodes are frozen below
        w = np.array(weights, dtype=float)
        if f.ndim != 1 or f.shape != w.shape or f.size < 2:
            raise ParameterError(f"f_hz, weights: expected two 1-D arrays of the same length >= 2, "
                                 f"got shapes {f.shape} and {w.shape}")
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(w)) and np.all(np.diff(f) > 0)):
            raise ParameterError("f_hz: nodes must be finite and strictly increasing [Hz]")
        f.flags.writeable = w.flags.writeable = False
        self.f_hz, self.weights, self.rule = f, w, str(rule)

    @classmethod
    def trapezoid(cls, f_hz: Sequence[float] | np.ndarray) -> Quadrature:
        """The trapezoidal rule on the nodes ``f_hz`` [Hz] (sorted, unique, any spacing)."""
        f = np.asarray(f_hz, dtype=float)
        if f.ndim != 1 or f.size < 2:
            raise ParameterError(f"f_hz: expected at least 2 frequencies [Hz], got shape {f.shape}")
        h = np.diff(f)
        w = np.zeros(f.size)
        w[:-1] += h / 2
        w[1:] += h / 2
        return cls(f, w, "trapezoid")

    @classmethod
    def log_simpson(cls, band_hz: Sequence[float], n_points: int) -> Quadrature:
        """Composite Simpson's rule in ``ln f`` on ``n_points`` log-spaced nodes over ``band_hz``.

        ``∫ S df = ∫ f·S d(ln f)``: the Simpson weights of the uniform ``ln f`` grid,
        ``h/3·[1, 4, 2, 4, ..., 4, 1]``, times ``f``. ``n_points`` is made odd (one more
        when even). The grid does not depend on the integrand, so a design loop's objective
        is a smooth function of the design.
        """
        lo, hi = (float(b) for b in band_hz)
        if not (0 < lo < hi and math.isfinite(hi)):
            raise ParameterError(f"band_hz = {tuple(band_hz)!r} Hz: need 0 < f_min < f_max")
        if int(n_points) < 3:
            raise ParameterError(f"n_points = {n_points!r}: need at least 3 frequencies")
        n = int(n_points) + 1 - int(n_points) % 2
        f = np.geomspace(lo, hi, n)
        w = np.full(n, 2.0)
        w[1::2] = 4.0
        w[0] = w[-1] = 1.0
        h = math.log(hi / lo) / (n - 1)
        return cls(f, w * (h / 3.0) * f, "log-simpson")

    @classmethod
    def resolving(cls, sys: ct.StateSpace, band_hz: Sequence[float], *, density: int = 1) -> Quadrature:
        """The trapezoidal rule on :func:`frequency_grid` of ``sys`` (its lightly damped poles resolved)."""
        return cls.trapezoid(frequency_grid(sys, band_hz, density=density))

    @property
    def n_points(self) -> int:
        """Number of nodes."""
        return int(self.f_hz.size)

    def integrate(self, psd: np.ndarray) -> np.ndarray:
        """``Σ_k weights[k]·psd[..., k]``: the integral over the last axis (``n`` values at :attr:`f_hz`)."""
        psd = np.asarray(psd, dtype=float)
        if psd.shape[-1:] != self.f_hz.shape:
            raise ParameterError(f"psd: last axis must hold the {self.f_hz.size} values at f_hz, "
                                 f"got shape {psd.shape}")
        return psd @ self.weights

    def __repr__(self) -> str:
        return (f"Quadrature({self.rule}, {self.f_hz.size} nodes, "
                f"{self.f_hz[0]:g}-{self.f_hz[-1]:g} Hz)")


def integrate_psd(psd: Callable[[np.ndarray], np.ndarray], sys: ct.StateSpace, band_hz: Sequence[float], *,
                  rtol: float = 1e-3, max_refinements: int = 6) -> tuple[np.ndarray, int, float]:
    """Variances ``∫ S(f) df`` over ``band_hz``, refined until converged: busctrl's one spectral integrator.

    The grid (:meth:`Quadrature.resolving`: the trapezoidal rule on :func:`frequency_grid`,
    which resolves the lightly damped poles of ``sys``) is refined, density 1, 2, 4, ...,
    until the largest relative change of any variance is below ``rtol``.

    Parameters
    ----------
    psd : callable
        ``psd(f_hz) -> ndarray, shape (n_out, n_f)``: one-sided PSDs [unit²/Hz].
    sys : control.StateSpace
        The system whose poles the grid must resolve.
    band_hz : (float, float)
        Integration band [Hz].
    rtol : float
        Convergence tolerance on every variance.
    max_refinements : int
        Doublings allowed.

    Returns
    -------
    variance : ndarray, shape (n_out,)
        [unit²].
    n_points : int
        Size of the final grid.
    relative_change : float
        Largest relative change of a variance in the last refinement.

    Raises
    ------
    ParameterError
        If ``sys`` is not strictly stable, or the integral has not converged after
        ``max_refinements`` doublings.
    """
    if not (math.isfinite(rtol) and rtol > 0):
        raise ParameterError(f"rtol = {rtol!r}: must be a positive number")
    check_stable(sys)  # a mode without damping has an infinite stationary variance: refuse, do not integrate
    previous = None
    change = math.inf
    for level in range(max_refinements + 1):
        q = Quadrature.resolving(sys, band_hz, density=2**level)
        variance = q.integrate(psd(q.f_hz))
        if previous is not None:
            scale = np.where(previous > 0, previous, 1.0)
            change = float(np.max(np.abs(variance - previous) / scale))
            if change < rtol:
                return variance, q.n_points, change
        previous = variance
    raise ParameterError(f"spectral integral not converged to rtol = {rtol} after {max_refinements} "
                         f"grid refinements (last change {change:.2e}): the response has very sharp resonances "
                         "(nearly undamped modes)")
