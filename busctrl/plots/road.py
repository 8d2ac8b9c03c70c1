"""Plots of road profiles and seat time histories (the paper's Figs 4, 5, 12 and 13).

Every function returns a :class:`matplotlib.figure.Figure` and never calls ``show``;
matplotlib is imported lazily.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence

import control as ct
import matplotlib.pyplot as plt
import numpy as np
import scipy.signal

from busctrl.errors import ParameterError
from busctrl.plots.frequency import add_hz_axis
from busctrl.road.iso8608_fit import class_limits
from busctrl.road.profiles import ISO8608_N0, RoadProfile

__all__ = ["plot_road_profile", "plot_seat_time_histories", "profile_psd", "plot_road_analysis"]


def profile_psd(profile: RoadProfile, *, segment_s: float = 40.0) -> tuple[np.ndarray, np.ndarray]:
    """Welch estimate of the one-sided PSD of the two front tracks [m²/Hz].

    Parameters
    ----------
    profile : RoadProfile
        Uniformly sampled profile.
    segment_s : float
        Welch segment length [s] (Hann window, 50 % overlap), at most the record length.

    Returns
    -------
    f_hz : ndarray, shape (n_f,)
    psd : ndarray, shape (2, n_f)
        The left and the right track, under the front-most axle.
    """
    t = profile.t
    if t.size < 16:
        raise ParameterError(f"profile: {t.size} samples are too few for a PSD estimate")
    fs = (t.size - 1) / (t[-1] - t[0])
    nper = int(min(t.size, max(16, round(segment_s * fs))))
    rows = [profile.wheels.index(w) for w in _front_wheels(profile)]
    f, p = scipy.signal.welch(profile.displacement[rows], fs=fs, nperseg=nper, axis=-1)
    return f, p


def _front_wheels(profile: RoadProfile) -> tuple[str, str]:
    """The left and right wheel of the front-most axle (no delay)."""
    return tuple(min((w for w in profile.wheels if w.endswith(side)), key=profile.delays.__getitem__)
                 for side in ("_left", "_right"))  # type: ignore[return-value]


def plot_road_profile(profile: RoadProfile, *, window_s: float = 5.0, segment_s: float = 40.0):
    """Fig. 4: front (solid) and rear (dashed) wheel profiles, left and right, and the PSD.

    Parameters
    ----------
    profile : RoadProfile
        The profile to show.
    window_s : float
        Length of the time window plotted from the start [s].
    segment_s : float
        Welch segment [s] for the PSD panel.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels: left track, right track (``mm`` against ``s``), and the Welch PSD of the
        front tracks against eq. 23 (log-log).
    """

    t = profile.t
    show = t <= t[0] + window_s
    fig, axes = plt.subplots(3, 1, figsize=(9, 9))
    for ax, side in zip(axes[:2], ("left", "right"), strict=True):
        wheels = sorted((w for w in profile.wheels if w.endswith(f"_{side}")), key=profile.delays.__getitem__)
        for k, w in enumerate(wheels):
            later = f" ({1e3 * profile.delays[w]:.0f} ms later)" if k else ""
            ax.plot(t[show], 1e3 * profile.wheel(w)[show], "-" if k == 0 else "--", lw=1.0,
                    label=f"{w.replace('_', ' ')}{later}")
        ax.set_ylabel("road height [mm]")
        ax.set_xlabel("t [s]")
        ax.set_title(f"{side} track")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    f, p = profile_psd(profile, segment_s=segment_s)
    lo, hi = profile.road.band_hz
    band = (f >= lo) & (f <= hi)
    ax = axes[2]
    w = 2 * np.pi * f[band]
    ax.loglog(w, p[0, band], lw=0.8, label="synthesized, left (Welch)")
    ax.loglog(w, p[1, band], lw=0.8, label="synthesized, right (Welch)")
    fm = np.geomspace(lo, hi, 200)
    ax.loglog(2 * np.pi * fm, profile.road.psd(fm), "k--", lw=1.5, label="eq. 23 / model PSD")
    ax.set_xlabel("frequency ω [rad/s]")
    ax.set_ylabel("PSD [m²/Hz] (per Hz)")

    add_hz_axis(ax)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(f"Random road profile at {profile.road.speed * 3.6:.0f} km/h (N = {profile.f_hz.size})")
    fig.tight_layout()
    return fig


#: Rows drawn at the most when the seats are not named.
MAX_DEFAULT_SEATS = 6


def plot_seat_time_histories(responses: Mapping[str, ct.TimeResponseData], seats: Sequence[str] | None = None, *,
                             window_s: float | None = None):
    """Figs 5, 12, 13: seat displacement (left) and acceleration (right) against time.

    Parameters
    ----------
    responses : mapping of label to control.TimeResponseData
        One or more simulations (e.g. ``{"without absorbers": r0, "with absorbers": r1}``)
        with outputs ``z_<seat>`` and ``a_<seat>``.
    seats : sequence of str, optional
        Seats to show, one row each; by default the seats of the first response (every
        ``z_<seat>`` with its ``a_<seat>``), at most :data:`MAX_DEFAULT_SEATS` of them.
    window_s : float, optional
        Show only the first ``window_s`` seconds.

    Returns
    -------
    matplotlib.figure.Figure
    """

    if not responses:
        raise ParameterError("responses: need at least one simulation to plot")
    if seats is None:
        first = list(next(iter(responses.values())).output_labels)
        seats = [o[2:] for o in first if o.startswith("z_") and "_" not in o[2:] and f"a_{o[2:]}" in first]
        seats = seats[:MAX_DEFAULT_SEATS]
    seats = list(seats)
    if not seats:
        raise ParameterError("seats: the responses have no z_<seat> and a_<seat> outputs to plot")
    fig, axes = plt.subplots(len(seats), 2, figsize=(12, 2.8 * len(seats)), squeeze=False)
    styles = ["-", "--", ":", "-."]
    for k, (label, resp) in enumerate(responses.items()):
        t = np.asarray(resp.time)
        show = slice(None) if window_s is None else t <= t[0] + window_s
        labels = list(resp.output_labels)
        y = np.asarray(resp.outputs)
        for row, seat in enumerate(seats):
            for col, (sig, scale, unit) in enumerate(((f"z_{seat}", 1e3, "mm"), (f"a_{seat}", 1.0, "m/s²"))):
                if sig not in labels:
                    raise ParameterError(f"responses[{label!r}]: output {sig!r} missing; have {labels}")
                ax = axes[row, col]
                ax.plot(t[show], scale * y[labels.index(sig)][show], styles[k % len(styles)], lw=0.8, label=label)
                ax.set_ylabel(f"{sig} [{unit}]")
                ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    axes[0, 0].set_title("seat displacement")
    axes[0, 1].set_title("seat absolute acceleration")
    axes[0, 1].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


#: Samples drawn per track at the most in the profile panel of :func:`plot_road_analysis` (every k-th).
MAX_PROFILE_POINTS = 20000


def plot_road_analysis(analysis):
    """A measured road: its profile, its PSD against the ISO 8608 classes, and its IRI per segment.

    Parameters
    ----------
    analysis : busctrl.road.assessment.RoadAnalysis
        The result of :func:`busctrl.road.assessment.analyze_road`.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels: the elevation of each track [mm] against distance [m]; the displacement PSD
        ``G_d(n)`` [m³] of each track (Welch) and its power-law fit, over the ISO 8608 classes A-H
        (log-log, cycle/m, the wavelength on a top axis; class boundaries at half and twice each
        class's mean, waviness 2); the IRI [m/km] of every segment, per track.
    """
    profile = analysis.profile
    fig, axes = plt.subplots(3, 1, figsize=(9, 10))
    step = max(1, profile.n_samples // MAX_PROFILE_POINTS)
    for name in profile.tracks:
        axes[0].plot(profile.x_m[::step], 1e3 * profile.track(name)[::step], lw=0.7, label=f"{name} track")
    axes[0].set_xlabel("distance [m]")
    axes[0].set_ylabel("elevation [mm]")
    name = os.path.basename(str(profile.source))  # the file, not the folder it was read from
    axes[0].set_title(f"{name}: {profile.length_m:g} m at {1e3 * profile.dx_m:g} mm spacing")
    axes[0].legend(fontsize=8)
    ax = axes[1]
    n_all = np.concatenate([t.psd_n_cpm[1:] for t in analysis.tracks.values()] or [np.array([0.01, 10.0])])
    n = np.geomspace(max(n_all.min(), 1e-3), n_all.max(), 100)
    edges = [lo for lo, _ in class_limits().values()][1:]
    for edge in edges:
        ax.loglog(n, edge * (n / ISO8608_N0) ** -2.0, color="0.6", lw=0.6)
    for letter, (lo, hi) in class_limits().items():
        mid = math.sqrt(lo * hi) if lo > 0 and math.isfinite(hi) else (hi / 2 if lo == 0 else lo * 2)
        ax.text(n[-1], mid * (n[-1] / ISO8608_N0) ** -2.0, f" {letter}", fontsize=8, va="center", color="0.4")
    for name, t in analysis.tracks.items():
        line, = ax.loglog(t.psd_n_cpm[1:], t.psd_gd_m3[1:], lw=0.7, label=f"{name} (Welch)")
        if t.iso8608 is not None:
            f = t.iso8608
            band = np.geomspace(*f.band_cpm, 50)
            ax.loglog(band, f.psd(band), "--", color=line.get_color(), lw=1.5,
                      label=f"{name} fit: class {f.road_class}, G_d(n0) = {1e6 * f.gd_n0_m3:.3g}e-6 m³, w = "
                            f"{f.waviness:.2f}")
    ax.set_xlabel("spatial frequency n [cycle/m]")
    ax.set_ylabel("G_d(n) [m³]")
    inverse = (lambda x: 1.0 / np.maximum(x, 1e-12), lambda x: 1.0 / np.maximum(x, 1e-12))  # n ↔ wavelength
    top = ax.secondary_xaxis("top", functions=inverse)
    top.set_xlabel("wavelength [m]", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    ax = axes[2]
    for name, t in analysis.tracks.items():
        edges_m = [s.start_m for s in t.segments] + [t.segments[-1].end_m]
        ax.stairs([s.iri_m_km for s in t.segments], edges_m, lw=1.2, label=f"{name}: IRI {t.iri_m_km:.2f} m/km")
    ax.set_xlabel("distance [m]")
    ax.set_ylabel("IRI [m/km]")
    ax.set_title(f"IRI per {analysis.segment_m:g} m segment (ASTM E1926); MRI {analysis.mri_m_km:.2f} m/km")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
