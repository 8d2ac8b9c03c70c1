"""What a measured road is: IRI, RMS elevation and ISO 8608 class per track and per segment.

:func:`analyze_road` rates every wheel track of a :class:`~busctrl.road.measured.MeasuredProfile`
and every segment of it (``segment_m``, 100 m by default):

- the **IRI** [m/km] by ASTM E1926 (:mod:`busctrl.road.iri`); the filter runs once over the whole
  track and each segment averages its own steps; the track's **MRI** is the mean of the two IRIs;
- the **RMS elevation** [m] after a linear trend is removed over the track (or segment), i.e. over
  wavelengths shorter than its length, ``1/length`` to ``1/(2·dx)`` cycle/m (the band stated with it);
  the ISO 8608 fit also gives the RMS over its own band;
- the **ISO 8608 fit** (:mod:`busctrl.road.iso8608_fit`): ``G_d(n0)``, ``w``, the band used, the class,
  the scatter of ``G_d(n0)`` and the departure from the power law. A segment too short for the fit
  (fewer than three third-octave bands) has none, and says why.

The result, :class:`RoadAnalysis`, gives ``as_json()``, ``to_frame()`` and ``plot()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.signal

from busctrl.errors import ParameterError
from busctrl.metrics import ELEVATION_RMS, GD_N0, IRI, MRI, ROAD_CLASS, WAVINESS
from busctrl.road.iri import iri_segments
from busctrl.road.iso8608_fit import ISO8608Fit, displacement_psd, fit_iso8608
from busctrl.road.measured import MeasuredProfile

__all__ = ["SegmentAnalysis", "TrackAnalysis", "RoadAnalysis", "analyze_road"]


@dataclass(frozen=True)
class SegmentAnalysis:
    """One segment of one track: ``start_m``-``end_m`` [m], its IRI [m/km], RMS [m] and ISO 8608 fit."""

    start_m: float
    end_m: float
    iri_m_km: float
    rms_m: float
    rms_band_cpm: tuple[float, float]
    iso8608: ISO8608Fit | None
    iso8608_note: str = ""

    def as_json(self) -> dict[str, Any]:
        return {"start_m": self.start_m, "end_m": self.end_m, IRI: self.iri_m_km, ELEVATION_RMS: self.rms_m,
                "rms_band_cpm": list(self.rms_band_cpm),
                "iso8608": self.iso8608.as_json() if self.iso8608 else None,
                **({"iso8608_note": self.iso8608_note} if self.iso8608_note else {})}


@dataclass(frozen=True)
class TrackAnalysis:
    """One wheel track: the whole track's numbers, its segments, and its Welch PSD (for the figure)."""

    track: str
    iri_m_km: float
    rms_m: float
    rms_band_cpm: tuple[float, float]
    iso8608: ISO8608Fit | None
    segments: tuple[SegmentAnalysis, ...]
    psd_n_cpm: np.ndarray
    psd_gd_m3: np.ndarray
    iso8608_note: str = ""

    def as_json(self) -> dict[str, Any]:
        return {IRI: self.iri_m_km, ELEVATION_RMS: self.rms_m, "rms_band_cpm": list(self.rms_band_cpm),
                "iso8608": self.iso8608.as_json() if self.iso8608 else None,
                **({"iso8608_note": self.iso8608_note} if self.iso8608_note else {}),
                "segments": [s.as_json() for s in self.segments]}


@dataclass(frozen=True)
class RoadAnalysis:
    """IRI, RMS and ISO 8608 class of a profile, per track and per segment (:func:`analyze_road`)."""

    profile: MeasuredProfile
    segment_m: float
    tracks: dict[str, TrackAnalysis]

    @property
    def mri_m_km(self) -> float:
        """Mean Roughness Index: the mean of the tracks' IRI [m/km]."""
        return float(np.mean([t.iri_m_km for t in self.tracks.values()]))

    def as_json(self) -> dict[str, Any]:
        """Plain numbers: the profile's description, the MRI and every track (see the module)."""
        p = self.profile
        return {"source": p.source, "notes": list(p.notes), "dx_m": p.dx_m, "length_m": p.length_m,
                "segment_m": self.segment_m, "iri_standard": "ASTM E1926 (golden car, 80 km/h, 250 mm moving average)",
                MRI: self.mri_m_km, "tracks": {name: t.as_json() for name, t in self.tracks.items()}}

    def to_frame(self):
        """A :class:`pandas.DataFrame`, one row per track and segment (``segment`` = ``"all"`` for the track)."""
        import pandas as pd  # pandas only for the frame (start-up time of the command line)

        rows = []
        for name, t in self.tracks.items():
            parts = [("all", t.rms_band_cpm, 0.0, self.profile.length_m, t)] + [
                (str(i), s.rms_band_cpm, s.start_m, s.end_m, s) for i, s in enumerate(t.segments, start=1)]
            for label, band, start, end, part in parts:
                fit = part.iso8608
                rows.append({"track": name, "segment": label, "start_m": start, "end_m": end, IRI: part.iri_m_km,
                             ELEVATION_RMS: part.rms_m, "rms_band_low_cpm": band[0], "rms_band_high_cpm": band[1],
                             GD_N0: fit.gd_n0_m3 if fit else math.nan, WAVINESS: fit.waviness if fit else math.nan,
                             ROAD_CLASS: fit.road_class if fit else None})
        return pd.DataFrame(rows)

    def plot(self):
        """The profile, its PSD against the ISO 8608 classes, and the IRI per segment (a Figure)."""
        from busctrl.plots.road import plot_road_analysis  # a result's figure, imported when drawn

        return plot_road_analysis(self)


def _detrended_rms(y: np.ndarray, dx: float) -> tuple[float, tuple[float, float]]:
    """RMS [m] after a linear trend is removed, and its band ``(1/length, 1/(2dx))`` [cycle/m]."""
    return float(np.sqrt(np.mean(scipy.signal.detrend(y) ** 2))), (1.0 / ((y.size - 1) * dx), 0.5 / dx)


def _try_fit(y: np.ndarray, dx: float) -> tuple[ISO8608Fit | None, str]:
    try:
        return fit_iso8608(y, dx), ""
    except ParameterError as exc:
        return None, str(exc)


def _track(name: str, y: np.ndarray, dx: float, segment_m: float) -> TrackAnalysis:
    start, end, values = iri_segments(y, dx, segment_m)
    segments = []
    for a, b, v in zip(start, end, values):
        piece = y[round(a / dx): round(b / dx) + 1]
        rms, band = _detrended_rms(piece, dx)
        fit, note = _try_fit(piece, dx)
        segments.append(SegmentAnalysis(float(a), float(b), float(v), rms, band, fit, note))
    whole = float(np.sum(values * (end - start)) / (end[-1] - start[0]))
    rms, band = _detrended_rms(y, dx)
    fit, note = _try_fit(y, dx)
    n, g, _ = displacement_psd(y, dx) if y.size >= 64 else (np.zeros(0), np.zeros(0), 0)
    return TrackAnalysis(name, whole, rms, band, fit, tuple(segments), n, g, note)


def analyze_road(profile: MeasuredProfile, *, segment_m: float = 100.0) -> RoadAnalysis:
    """IRI, RMS elevation and ISO 8608 class of every track and every segment of ``profile``.

    Parameters
    ----------
    profile : MeasuredProfile
        The road, more than 11 m long (the IRI's start).
    segment_m : float
        Segment length [m] (default 100); the last segment may be shorter.

    Returns
    -------
    RoadAnalysis
    """
    if not isinstance(profile, MeasuredProfile):
        raise ParameterError(f"profile = {type(profile).__name__}: expected a MeasuredProfile (read_profile(FILE))")
    try:
        seg = float(segment_m)
    except (TypeError, ValueError):
        seg = math.nan
    if not (math.isfinite(seg) and seg > 0):
        raise ParameterError(f"segment_m = {segment_m!r} m: the segment length must be a positive finite number")
    tracks = {name: _track(name, profile.track(name), profile.dx_m, seg) for name in profile.tracks}
    return RoadAnalysis(profile=profile, segment_m=seg, tracks=tracks)
