"""The International Roughness Index (IRI) of a longitudinal profile, as ASTM E1926 defines it.

The IRI is the average rectified slope of the *golden car*, a quarter car with, per unit sprung
mass, tyre stiffness ``k1 = 653 s⁻²``, suspension stiffness ``k2 = 63.3 s⁻²``, suspension damping
``c = 6.0 s⁻¹`` and unsprung mass ratio ``μ = 0.15``, driven at ``V = 80 km/h`` over the profile
(ASTM E1926, section 8 and its appendix). With the state ``Z = (Z1, Z2, Z3, Z4)``, the sprung and
unsprung slopes and their rates, driven by the profile slope ``u``,

.. math::

    \\dot Z = A Z + B u,\\quad
    A = \\begin{pmatrix} 0 & 1 & 0 & 0\\\\ -k_2 & -c & k_2 & c\\\\ 0 & 0 & 0 & 1\\\\
        k_2/\\mu & c/\\mu & -(k_1+k_2)/\\mu & -c/\\mu \\end{pmatrix},\\quad
    B = \\begin{pmatrix} 0\\\\ 0\\\\ 0\\\\ k_1/\\mu \\end{pmatrix},

    \\mathrm{IRI} = \\frac{1000}{n}\\sum_{i=1}^{n} |Z_{1,i} - Z_{3,i}| \\quad [\\mathrm{m/km}],

i.e. the mean of ``|ż_s − ż_u|/V``. The standard's steps, followed here:

1. **Pre-filter**: when the spacing ``dx`` is below 250 mm, the profile is smoothed by a moving
   average of base ``B = k·dx``, ``k = round(0.25 m / dx)``; the smoothed slope is
   ``u_i = (y_{i+k} − y_i)/(k·dx)`` (``k = 1``: the plain slope).
2. **Initialisation**: ``Z1 = Z3 = (y(11 m) − y(0))/11 m``, ``Z2 = Z4 = 0``: the car starts as if it had
   been driving on the average slope of the first 11 m.
3. **Recursion**: the slope is constant over each step, so the exact discrete model is
   ``Z_{i+1} = S Z_i + P u_i`` with ``S = e^{A dt}``, ``P = A⁻¹(S − I)B``, ``dt = dx/V``.

Speed: the recursion is linear and time-invariant, so it is diagonalised once,
``A = W Λ W⁻¹``: each mode ``q_m`` obeys ``q_{m,i+1} = e^{λ_m dt} q_{m,i} + β_m u_i`` with
``β_m = (e^{λ_m dt} − 1)/λ_m · (W⁻¹B)_m``, a first-order recursive filter run by
:func:`scipy.signal.lfilter` in compiled code, its initial state the modal coordinates of the
standard's initial state. The four one-pole filters are exact (no polynomial of the poles is
formed, whose coefficients would be ill-conditioned at fine spacing); against the standard's
per-sample recursion they agree to about 1e-12 relative (benchmark ``iri``).

Segments (``segment_m``): the filter runs once over the whole profile; step ``i`` (from ``x_i`` to
``x_{i+1}`` on the smoothed profile) belongs to the segment that holds its middle, and a segment's
IRI is the mean over its steps. The profile's IRI is the mean over all steps, i.e. the
length-weighted mean of the segments'.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
import scipy.signal

from busctrl.errors import ParameterError
from busctrl.road.measured import MeasuredProfile

__all__ = [
    "GOLDEN_CAR",
    "IRI_SPEED_M_S",
    "IRI_BASE_M",
    "IRI_INIT_M",
    "golden_car_matrices",
    "moving_average_samples",
    "rectified_slope",
    "iri",
    "iri_segments",
]

#: The golden car's parameters per unit sprung mass (ASTM E1926): tyre ``k1`` [s⁻²], suspension
#: ``k2`` [s⁻²], damping ``c`` [s⁻¹], unsprung/sprung mass ratio ``mu`` [-].
GOLDEN_CAR: dict[str, float] = {"k1": 653.0, "k2": 63.3, "c": 6.0, "mu": 0.15}
#: The simulated speed, 80 km/h [m/s].
IRI_SPEED_M_S: float = 80.0 / 3.6
#: Base length of the moving-average pre-filter [m].
IRI_BASE_M: float = 0.25
#: Length over which the initial slope is taken [m].
IRI_INIT_M: float = 11.0


def golden_car_matrices() -> tuple[np.ndarray, np.ndarray]:
    """The golden car's ``A`` [s⁻¹-based, 4×4] and ``B`` (4,) for the slope input, in time (ASTM E1926)."""
    k1, k2, c, mu = (GOLDEN_CAR[k] for k in ("k1", "k2", "c", "mu"))
    a = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-k2, -c, k2, c],
                  [0.0, 0.0, 0.0, 1.0],
                  [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu]])
    b = np.array([0.0, 0.0, 0.0, k1 / mu])
    return a, b


def moving_average_samples(dx_m: float) -> int:
    """Samples ``k`` in the 250 mm moving average at spacing ``dx_m`` [m]: ``max(1, round(0.25/dx))``."""
    return max(1, round(IRI_BASE_M / dx_m))


def _check_elevation(elevation_m, dx_m) -> tuple[np.ndarray, float]:
    try:
        dx = float(dx_m)
    except (TypeError, ValueError):
        dx = float("nan")
    if not (math.isfinite(dx) and dx > 0):
        raise ParameterError(f"dx_m = {dx_m!r} m: the sample spacing must be a positive finite number")
    y = np.asarray(elevation_m, dtype=float)
    if y.ndim != 1:
        raise ParameterError(f"elevation_m: expected a 1-D array [m], got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise ParameterError("elevation_m: elevations must be finite (a gap? fill it or cut the profile)")
    i11 = round(IRI_INIT_M / dx)
    k = moving_average_samples(dx)
    if y.size <= max(i11, k):
        raise ParameterError(f"profile length {(y.size - 1) * dx:g} m: the IRI needs more than {IRI_INIT_M:g} m "
                             "(ASTM E1926 starts the golden car on the slope of the first 11 m)")
    return y, dx


def rectified_slope(elevation_m, dx_m: float) -> np.ndarray:
    """The golden car's rectified slope ``|Z1 − Z3|`` [m/m] after each step (ASTM E1926).

    Parameters
    ----------
    elevation_m : array_like
        Profile elevation [m], shape ``(n,)``, uniformly spaced by ``dx_m``, more than 11 m long.
    dx_m : float
        Sample spacing [m].

    Returns
    -------
    numpy.ndarray
        Shape ``(n − k,)``, ``k`` the moving average's samples: entry ``i`` is the car's
        ``|Z1 − Z3|`` at the end of step ``i`` (from ``x_i`` to ``x_{i+1}``).
    """
    y, dx = _check_elevation(elevation_m, dx_m)
    k = moving_average_samples(dx)
    u = (y[k:] - y[:-k]) / (k * dx)  # the moving average's slope (step 1)
    s0 = (y[round(IRI_INIT_M / dx)] - y[0]) / IRI_INIT_M  # step 2
    out = np.zeros(u.size)
    for num, den, zi in _modal_filters(dx, np.array([s0, 0.0, s0, 0.0])):
        out += scipy.signal.lfilter(num, den, u, zi=zi)[0]
    return np.abs(out)


def _modal_filters(dx: float, z0: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Real recursive filters ``(b, a, zi)`` whose outputs sum to ``Z1 − Z3`` after each step (step 3).

    Mode ``m`` (``A = W Λ W⁻¹``) contributes ``c_m q_{m,i+1}``, ``q_{m,i+1} = μ_m q_{m,i} + β_m u_i``,
    ``c = (W_1 − W_3)``. A complex pair gives the real biquad ``2Re(c β/(1 − μ z⁻¹))`` and its initial
    state from the free response ``f_j = 2Re(c μ^{j+1} q0)`` (``zi = (f_0, f_1 + a_1 f_0)``, the
    transposed direct form's state); a real mode gives a one-pole filter.
    """
    a, b = golden_car_matrices()
    lam, w = np.linalg.eig(a)
    w_inv = np.linalg.inv(w)
    mu = np.exp(lam * dx / IRI_SPEED_M_S)
    beta = (mu - 1.0) / lam * (w_inv @ b)
    q0 = w_inv @ z0
    c = w[0] - w[2]
    filters = []
    for m in range(lam.size):
        g, f0 = c[m] * beta[m], c[m] * mu[m] * q0[m]
        if lam[m].imag > 0:  # one of a complex pair: the pair as one real biquad
            den = np.array([1.0, -2.0 * mu[m].real, abs(mu[m]) ** 2])
            f1 = 2.0 * (f0 * mu[m]).real
            filters.append((np.array([2.0 * g.real, -2.0 * (g * mu[m].conjugate()).real, 0.0]), den,
                            np.array([2.0 * f0.real, f1 + den[1] * 2.0 * f0.real])))
        elif lam[m].imag == 0:
            filters.append((np.array([g.real]), np.array([1.0, -mu[m].real]), np.array([f0.real])))
    return filters


def _segment_index(n_steps: int, dx: float, segment_m: float | None) -> np.ndarray:
    if segment_m is None:
        return np.zeros(n_steps, dtype=int)
    try:
        s = float(segment_m)
    except (TypeError, ValueError):
        s = float("nan")
    if not (math.isfinite(s) and s > 0):
        raise ParameterError(f"segment_m = {segment_m!r} m: the segment length must be a positive finite number")
    return np.floor((np.arange(n_steps) + 0.5) * dx / s).astype(int)


def iri_segments(elevation_m, dx_m: float, segment_m: float | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IRI [m/km] per segment of ``segment_m`` metres (the whole profile if ``None``).

    Parameters
    ----------
    elevation_m : array_like
        Profile elevation [m], shape ``(n,)``.
    dx_m : float
        Sample spacing [m].
    segment_m : float, optional
        Segment length [m]; the last segment may be shorter (its length is in the result).

    Returns
    -------
    start_m, end_m, iri_m_km : numpy.ndarray
        Each segment's start and end [m] (the covered part of the profile ends ``(k − 1)·dx``
        before its last sample, the moving average's base) and its IRI [m/km].
    """
    rs = rectified_slope(elevation_m, dx_m)
    dx = float(dx_m)
    seg = _segment_index(rs.size, dx, segment_m)
    counts = np.bincount(seg)
    values = 1000.0 * np.bincount(seg, weights=rs) / np.maximum(counts, 1)
    first = np.r_[0, np.cumsum(counts)[:-1]]
    start, end = first * dx, (first + counts) * dx
    keep = counts > 0
    return start[keep], end[keep], values[keep]


def iri(profile: MeasuredProfile | np.ndarray, dx_m: float | None = None, *,
        segment_m: float | None = None) -> float | np.ndarray | dict[str, float | np.ndarray]:
    """The IRI [m/km] of a profile (ASTM E1926).

    Parameters
    ----------
    profile : MeasuredProfile or array_like
        A profile (every track is rated) or one track's elevation [m], shape ``(n,)``.
    dx_m : float, optional
        Sample spacing [m]; required for an array, taken from a :class:`MeasuredProfile`.
    segment_m : float, optional
        Segment length [m]: the IRI of every segment instead of the whole profile.

    Returns
    -------
    float or numpy.ndarray or dict
        For an array: the IRI (a float, or one per segment with ``segment_m``). For a profile: that,
        per track name.
    """
    if isinstance(profile, MeasuredProfile):
        return {t: iri(profile.track(t), profile.dx_m, segment_m=segment_m) for t in profile.tracks}
    if dx_m is None:
        raise ParameterError("dx_m = None m: the sample spacing is required with an elevation array")
    _, _, values = iri_segments(profile, dx_m, segment_m)
    return values if segment_m is not None else float(values[0])
