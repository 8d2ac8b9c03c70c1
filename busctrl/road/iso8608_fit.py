"""The ISO 8608 class of a measured profile: its displacement PSD fitted by a power law.

ISO 8608 describes a road by its one-sided spatial displacement PSD
``G_d(n)`` [m³] at spatial frequency ``n`` [cycle/m], fitted by a straight line in log-log,

.. math::

    G_d(n) = G_d(n_0)\\,(n/n_0)^{-w},\\qquad n_0 = 0.1\\ \\mathrm{cycle/m},

over ``0.011 ≤ n ≤ 2.83 cycle/m``, and classes it by ``G_d(n_0)``: class A has the geometric mean
``16·10⁻⁶ m³`` and each class up to H is 4 times the one before, bounded at half and twice its
mean (A: below ``32·10⁻⁶ m³``, B: ``32–128·10⁻⁶ m³``, ..., H: ``131 072·10⁻⁶ m³`` and above).

The estimate, step by step (:func:`fit_iso8608`):

1. **Welch PSD** of the profile (Hann window, 50 % overlap, a linear trend removed from each
   segment; segments of ``L_seg = min(L/4, 3/0.011 m)``, so that a profile has at least 7 averages
   and a long one resolves 0.011 cycle/m).
2. **Band of the fit**: ``n_lo = max(0.011, 4/L_seg)`` (the first bins carry the detrending and the
   window's leakage) to ``n_hi = min(2.83, 1/(4·dx))`` (half the Nyquist frequency: a profilometer's
   anti-alias filter and any resampling act above it). ``n_lo`` must lie within an octave of ``n0``
   (segments of 20 m or more, a profile of about 80 m or more): ``G_d(n0)`` is not extrapolated further.
3. **Third-octave bands** centred on ``n0·2^(j/3)``, inside that band: the mean PSD of the Welch bins
   in each.
4. **Generalised least squares in log-log.** A band mean over ``m`` bins of ``K`` overlapping
   segments is, for a Gaussian road, close to a scaled χ² variable with ``ν = 2·E²/var`` degrees of
   freedom; the covariance of every pair of bands is summed over the correlations of the windowed
   segments' DFT coefficients (adjacent Hann bins and overlapping segments are correlated, so
   neighbouring bands are too; exact for a spectrum flat over a few bins). A band's logarithm has mean
   ``ln E + ψ(ν/2) − ln(ν/2)`` (this bias is removed) and variance ``ψ'(ν/2)``; the fit weights the
   bands by the inverse of that covariance. The model of a band's mean is the power law seen through
   the Hann window's spectral window (its leakage lifts a steep spectrum's lowest bins by up to 10 %),
   averaged over the band's bins, so ``w`` enters nonlinearly and is found by Gauss-Newton.
5. **Scatter**: the fit's covariance ``(XᵀWX)⁻¹`` gives the standard deviation of ``ln G_d(n0)``, i.e.
   its relative scatter, for this profile's length and spacing (checked by Monte Carlo in the tests).
6. **Departure from the fit**: the RMS over the bands of ``log10`` (band mean / fit), beside the
   value that the statistical scatter alone would give.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.signal
import scipy.special

from busctrl.errors import ParameterError
from busctrl.road.profiles import ISO8608_CLASSES, ISO8608_N0

__all__ = [
    "ISO8608_FIT_BAND_CPM",
    "ISO8608Fit",
    "class_limits",
    "iso8608_class",
    "displacement_psd",
    "fit_iso8608",
]

#: The band of spatial frequencies ISO 8608 fits over [cycle/m].
ISO8608_FIT_BAND_CPM: tuple[float, float] = (0.011, 2.83)
_MIN_BANDS = 3  # two parameters and at least one degree of freedom left for the departure
_FLAT_RMS_M = 1e-9  # [m] detrended RMS below any profilometer's resolution: the profile is flat or a ramp
_MAX_LOW_END = 2.0  # the fit's band must start within an octave of n0: G_d(n0) is never extrapolated further
_LOW_BINS = 4  # the fit starts this many Welch bins above zero: below, the detrending and the leakage dominate
_KERNEL_BINS, _KERNEL_STEPS = 8, 8  # the spectral window's extent [bins] and quadrature points per bin


def class_limits() -> dict[str, tuple[float, float]]:
    """Each ISO 8608 class's range of ``G_d(n0)`` [m³]: half to twice its geometric mean (A from 0, H to ∞)."""
    letters = list(ISO8608_CLASSES)
    return {c: (0.0 if c == letters[0] else g / 2, math.inf if c == letters[-1] else g * 2)
            for c, g in ISO8608_CLASSES.items()}


def iso8608_class(gd_n0_m3: float) -> str:
    """The ISO 8608 class letter (A-H) of a displacement PSD ``G_d(n0)`` [m³] at ``n0 = 0.1 cycle/m``."""
    g = float(gd_n0_m3)
    if not (math.isfinite(g) and g > 0):
        raise ParameterError(f"gd_n0_m3 = {gd_n0_m3!r} m³: must be a positive finite number")
    return next(c for c, (lo, hi) in class_limits().items() if lo <= g < hi)


def _segment_samples(n: int, dx: float, segment_m: float | None) -> int:
    if segment_m is None:
        target = min((n - 1) * dx / 4, 3.0 / ISO8608_FIT_BAND_CPM[0])
        nper = max(16, round(target / dx))
        while scipy.fft.next_fast_len(nper, real=True) != nper:  # a length the FFT does fast, at most the target
            nper -= 1
        return nper
    s = float(segment_m)
    if not (math.isfinite(s) and s > 0):
        raise ParameterError(f"segment_m = {segment_m!r} m: the Welch segment must be a positive finite length")
    nper = round(s / dx)
    if not 16 <= nper <= n:
        raise ParameterError(f"segment_m = {segment_m!r} m: must span 16 samples to the profile's "
                             f"{(n - 1) * dx:g} m")
    return nper


def displacement_psd(elevation_m, dx_m: float, *, segment_m: float | None = None
                     ) -> tuple[np.ndarray, np.ndarray, int]:
    """One-sided spatial displacement PSD ``G_d(n)`` [m³] by Welch's method (step 1 of the module).

    Parameters
    ----------
    elevation_m : array_like
        Elevation [m], shape ``(n,)``, uniformly spaced by ``dx_m`` [m].
    segment_m : float, optional
        Welch segment length [m] (default: the module's rule).

    Returns
    -------
    n_cpm : numpy.ndarray
        Spatial frequency [cycle/m], shape ``(n_f,)``.
    gd_m3 : numpy.ndarray
        ``G_d(n)`` [m³ = m²/(cycle/m)], shape ``(n_f,)``.
    nperseg : int
        Samples per segment.
    """
    y = np.asarray(elevation_m, dtype=float)
    if y.ndim != 1 or y.size < 64:
        raise ParameterError(f"elevation_m: a PSD needs a 1-D profile of at least 64 samples, got shape {y.shape}")
    nper = _segment_samples(y.size, float(dx_m), segment_m)
    n, g = scipy.signal.welch(y, fs=1.0 / dx_m, window="hann", nperseg=nper, noverlap=nper // 2,
                              detrend="linear", scaling="density")
    return n, g, nper


def _band_covariance(nper: int, n_segments: int, groups: list[np.ndarray]) -> np.ndarray:
    """Relative covariance ``cov(P̂_a, P̂_b)/(E_a E_b)`` of the band means ``P̂`` (step 4).

    For a Gaussian road with a spectrum flat over a few bins, the windowed DFT coefficients of
    segments ``lag`` apart (hop ``h``), bins ``Δk`` apart, correlate by
    ``R(lag, Δk) = Σ_j w_j w_{j+lag·h} e^{−2πi Δk j/N} / Σ_j w_j²``, and their squared magnitudes by
    ``|R|²``: the Welch bins' relative covariance is ``Σ_lag (K − |lag|)|R(lag, Δk)|²/K²``, averaged
    here over the bins of each pair of bands. Adjacent Hann bins (``|R|² = 4/9``) and overlapping
    segments (``|R|² ≈ 0.03`` at 50 %) both count, so neighbouring bands are correlated too.
    """
    w = scipy.signal.get_window("hann", nper)
    hop = nper - nper // 2
    bins = np.concatenate(groups)
    span = int(bins.max() - bins.min()) + 1
    c = np.zeros(span)
    for lag in range(-(n_segments - 1), n_segments):
        d = abs(lag) * hop
        if d < nper:
            r = np.abs(np.fft.fft(w[: nper - d] * w[d:], nper)[:span]) / np.sum(w**2)
            c += (n_segments - abs(lag)) * r**2 / n_segments**2
    bin_cov = c[np.abs(np.subtract.outer(bins, bins))]
    label = np.repeat(np.arange(len(groups)), [g.size for g in groups])
    member = (label[None, :] == np.arange(len(groups))[:, None]) / np.array([g.size for g in groups])[:, None]
    return member @ bin_cov @ member.T


@dataclass(frozen=True)
class ISO8608Fit:
    """A power law fitted to a profile's displacement PSD, and its ISO 8608 class.

    Attributes
    ----------
    gd_n0_m3 : float
        Fitted ``G_d(n0)`` at ``n0 = 0.1 cycle/m`` [m³].
    waviness : float
        Fitted ``w`` [-].
    road_class : str
        ISO 8608 class letter of ``gd_n0_m3``.
    band_cpm : tuple of float
        ``(n_lo, n_hi)`` [cycle/m] of the fit.
    gd_n0_rel_std : float
        Standard deviation of ``ln G_d(n0)`` (≈ its relative scatter) for this profile's length.
    waviness_std : float
        Standard deviation of ``w``.
    departure_log10 : float
        RMS over the bands of ``log10(measured / fit)``.
    departure_expected_log10 : float
        The same RMS that the statistical scatter of a power-law road alone would give.
    segment_m : float
        Welch segment length [m]; ``n_averages`` segments (50 % overlap).
    band_n_cpm, band_gd_m3 : numpy.ndarray
        The third-octave bands' abscissae [cycle/m] and mean PSD [m³], shape ``(n_bands,)``.
    band_rms_m : float
        RMS elevation over ``band_cpm`` [m], the Welch PSD integrated over its bins.
    """

    gd_n0_m3: float
    waviness: float
    road_class: str
    band_cpm: tuple[float, float]
    gd_n0_rel_std: float
    waviness_std: float
    departure_log10: float
    departure_expected_log10: float
    segment_m: float
    n_averages: int
    band_n_cpm: np.ndarray
    band_gd_m3: np.ndarray
    band_rms_m: float

    def psd(self, n_cpm) -> np.ndarray:
        """The fitted ``G_d(n)`` [m³] at ``n_cpm`` [cycle/m]."""
        return self.gd_n0_m3 * (np.asarray(n_cpm, dtype=float) / ISO8608_N0) ** -self.waviness

    def as_json(self) -> dict:
        """Plain numbers (the bands' arrays left out)."""
        return {"gd_n0_m3": self.gd_n0_m3, "waviness": self.waviness, "road_class": self.road_class,
                "band_cpm": list(self.band_cpm), "gd_n0_rel_std": self.gd_n0_rel_std,
                "waviness_std": self.waviness_std, "departure_log10": self.departure_log10,
                "departure_expected_log10": self.departure_expected_log10, "segment_m": self.segment_m,
                "n_averages": self.n_averages, "n_bands": int(self.band_n_cpm.size),
                "band_rms_m": self.band_rms_m}


def _bands(n: np.ndarray, lo: float, hi: float) -> list[np.ndarray]:
    """Indices of the Welch bins in each third-octave band (centres n0·2^(j/3)) inside ``[lo, hi]``."""
    j = np.arange(math.ceil(3 * math.log2(lo / ISO8608_N0) + 0.5), math.floor(3 * math.log2(hi / ISO8608_N0) - 0.5) + 1)
    edges = [(ISO8608_N0 * 2 ** ((k - 0.5) / 3), ISO8608_N0 * 2 ** ((k + 0.5) / 3)) for k in j]
    return [idx for a, b in edges if (idx := np.flatnonzero((n >= a) & (n < b))).size]


def _hann_kernel() -> tuple[np.ndarray, np.ndarray]:
    """Offsets ``u`` [bins] and weights of the Hann window's spectral window ``(sinc u/(1 − u²))²``, unit sum."""
    u = np.arange(-_KERNEL_BINS * _KERNEL_STEPS, _KERNEL_BINS * _KERNEL_STEPS) / _KERNEL_STEPS + 0.5 / _KERNEL_STEPS
    k = (np.sinc(u) / (1.0 - u**2)) ** 2
    return u, k / np.sum(k)


def _log_band_model(bins: list[np.ndarray], dn: float, w: float) -> np.ndarray:
    """``ln`` of each band's expected mean Welch estimate of ``(n/n0)^−w``: the power law seen through the
    Hann window's spectral window (the leakage that bends a steep spectrum's lowest bins), cut one bin
    above zero (the linear detrend removes what lies below)."""
    u, kernel = _hann_kernel()
    n = np.add.outer(np.concatenate(bins), u)  # [bins]
    per_bin = np.sum(np.where(n >= 1.0, kernel, 0.0) * (np.maximum(n, 1.0) * dn / ISO8608_N0) ** -w, axis=1)
    sizes = np.array([b.size for b in bins])
    return np.log(np.add.reduceat(per_bin, np.r_[0, np.cumsum(sizes)[:-1]]) / sizes)


def _weighted_fit(bins: list[np.ndarray], dn: float, y: np.ndarray, cov_y: np.ndarray
                  ) -> tuple[float, float, np.ndarray, np.ndarray]:
    """``ln G0``, ``w``, their covariance and the model's ``ln`` band means, by generalised least squares
    (Gauss-Newton: the model ``ln G0 + ln M_b(w)`` is nonlinear in ``w`` through the leakage only)."""
    weight = np.linalg.inv(cov_y)
    a, w = float(np.mean(y)), 2.0
    for _ in range(20):
        m = _log_band_model(bins, dn, w)
        dm = (_log_band_model(bins, dn, w + 1e-4) - _log_band_model(bins, dn, w - 1e-4)) / 2e-4
        jac = np.column_stack([np.ones_like(m), dm])
        cov = np.linalg.inv(jac.T @ weight @ jac)
        step = cov @ (jac.T @ weight @ (y - a - m))
        a, w = a + float(step[0]), w + float(step[1])
        if abs(step[1]) < 1e-10 and abs(step[0]) < 1e-10:
            break
    return a, w, cov, _log_band_model(bins, dn, w)


def fit_iso8608(elevation_m, dx_m: float, *, segment_m: float | None = None,
                band_cpm: tuple[float, float] = ISO8608_FIT_BAND_CPM) -> ISO8608Fit:
    """Fit ``G_d(n) = G_d(n0)(n/n0)^−w`` to a profile's PSD and class it (ISO 8608; steps in the module).

    Parameters
    ----------
    elevation_m : array_like
        Elevation [m], shape ``(n,)``, uniformly spaced.
    dx_m : float
        Sample spacing [m].
    segment_m : float, optional
        Welch segment length [m].
    band_cpm : tuple of float
        The widest band of the fit [cycle/m] (ISO 8608's 0.011–2.83), narrowed to what the profile resolves.

    Raises
    ------
    ParameterError
        A profile too short or too coarse to give three third-octave bands.
    """
    n, g, nper = displacement_psd(elevation_m, dx_m, segment_m=segment_m)
    length = (np.size(elevation_m) - 1) * dx_m
    n_avg = 1 + (np.size(elevation_m) - nper) // (nper - nper // 2)
    lo = max(band_cpm[0], _LOW_BINS / (nper * dx_m))
    hi = min(band_cpm[1], 1.0 / (4.0 * dx_m))
    if lo > _MAX_LOW_END * ISO8608_N0:
        raise ParameterError(f"profile of {length:g} m: its PSD resolves from {lo:.3g} cycle/m, more than an octave "
                             f"above n0 = {ISO8608_N0:g} cycle/m where ISO 8608 classes a road; the fit needs Welch "
                             f"segments of {_LOW_BINS / (_MAX_LOW_END * ISO8608_N0):g} m or more (a profile of about "
                             "4 times that)")
    groups = _bands(n, lo, hi) if hi > lo else []
    if len(groups) < _MIN_BANDS:
        raise ParameterError(f"profile of {length:g} m at {dx_m:g} m spacing: its PSD resolves {lo:.3g}–{hi:.3g} "
                             f"cycle/m, fewer than {_MIN_BANDS} third-octave bands for the ISO 8608 fit; "
                             "a longer or finer profile is needed")
    means = np.array([np.mean(g[idx]) for idx in groups])
    if not np.all(means > 0) or math.sqrt(np.sum(g) * n[1]) < _FLAT_RMS_M:
        raise ParameterError("profile: its PSD is zero in the fit band (a flat or linear profile has no class)")
    rel = _band_covariance(nper, n_avg, groups)
    dof = 2.0 / np.diag(rel)  # each band mean as a scaled χ² variable
    bias = scipy.special.digamma(dof / 2) - np.log(dof / 2)
    var = scipy.special.polygamma(1, dof / 2)
    sd = np.sqrt(var / np.diag(rel))  # from the relative covariance to that of the logarithms
    a, w, cov, model = _weighted_fit(groups, 1.0 / (nper * dx_m), np.log(means) - bias, rel * np.outer(sd, sd))
    resid = np.log(means) - bias - (a + model)
    gd0 = math.exp(a)
    x = -model / w if w != 0 else np.log(np.array([np.mean(n[idx]) for idx in groups]) / ISO8608_N0)
    return ISO8608Fit(gd_n0_m3=gd0, waviness=w, road_class=iso8608_class(gd0), band_cpm=(lo, hi),
                      gd_n0_rel_std=float(math.sqrt(cov[0, 0])), waviness_std=float(math.sqrt(cov[1, 1])),
                      departure_log10=float(np.sqrt(np.mean(resid**2)) / math.log(10)),
                      departure_expected_log10=float(np.sqrt(np.mean(var) * (x.size - 2) / x.size) / math.log(10)),
                      segment_m=nper * dx_m, n_averages=int(n_avg), band_n_cpm=ISO8608_N0 * np.exp(x),
                      band_gd_m3=means, band_rms_m=float(math.sqrt(np.sum(g[(n >= lo) & (n <= hi)]) * n[1])))
