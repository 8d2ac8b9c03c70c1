"""Each seat's largest displacement amplitude under the harmonic road: :func:`busctrl.peak_seat_amplitude`'s result.

:class:`SeatPeak` is one seat's peak (its height and where it is); :class:`SeatPeaks` the
peaks of every seat as an immutable mapping, stating the band, the speed and the road
amplitude, with ``.as_json()``, ``.to_frame()`` and ``.plot()``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from busctrl.analysis.seatstats import SeatMapping
from busctrl.plain import plain

__all__ = ["SeatPeak", "SeatPeaks"]


@dataclass(frozen=True)
class SeatPeak:
    """The largest displacement amplitude of one seat over a band.

    Attributes
    ----------
    amplitude_m : float
        ``max |z_seat(jω)|`` over the band [m].
    omega_rad_s : float
        Where it occurs [rad/s].
    """

    amplitude_m: float
    omega_rad_s: float

    def as_json(self) -> dict[str, float]:
        """``{"amplitude_m", "omega_rad_s"}``."""
        return {"amplitude_m": float(self.amplitude_m), "omega_rad_s": float(self.omega_rad_s)}


class SeatPeaks(SeatMapping[SeatPeak]):
    """Every seat's :class:`SeatPeak` under the harmonic road, as an immutable mapping.

    Parameters
    ----------
    peaks : mapping of str to SeatPeak
    band_rad_s : (float, float)
        The band searched [rad/s].
    speed_m_s : float
        Forward speed [m/s].
    road_amplitude_m : float
        Road amplitude at every wheel [m].
    suspension_damping : bool
        Whether the suspension dampers were in the model.
    """

    __slots__ = ("_band_rad_s", "_by_seat", "_road_amplitude_m", "_speed_m_s", "_suspension_damping")

    def __init__(self, peaks: Mapping[str, SeatPeak], *, band_rad_s: Sequence[float], speed_m_s: float,
                 road_amplitude_m: float, suspension_damping: bool) -> None:
        self._by_seat = {str(s): SeatPeak(float(p.amplitude_m), float(p.omega_rad_s)) for s, p in peaks.items()}
        self._band_rad_s = (float(band_rad_s[0]), float(band_rad_s[1]))
        self._speed_m_s = float(speed_m_s)
        self._road_amplitude_m = float(road_amplitude_m)
        self._suspension_damping = bool(suspension_damping)

    @property
    def band_rad_s(self) -> tuple[float, float]:
        """The band searched [rad/s]."""
        return self._band_rad_s

    @property
    def speed_m_s(self) -> float:
        """Forward speed [m/s]."""
        return self._speed_m_s

    @property
    def road_amplitude_m(self) -> float:
        """Road amplitude at every wheel [m]."""
        return self._road_amplitude_m

    @property
    def suspension_damping(self) -> bool:
        """Whether the suspension dampers were in the model."""
        return self._suspension_damping

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self._by_seat, self._band_rad_s, self._speed_m_s, self._road_amplitude_m,
                           self._suspension_damping))

    def __repr__(self) -> str:
        body = ", ".join(f"{s}: {p.amplitude_m:.4g} m at {p.omega_rad_s:.4g} rad/s" for s, p in self._by_seat.items())
        return (f"SeatPeaks({body}; band {self._band_rad_s[0]:g}-{self._band_rad_s[1]:g} rad/s, "
                f"{self._speed_m_s:g} m/s, {'damped' if self._suspension_damping else 'undamped'})")

    def as_json(self) -> dict[str, Any]:
        """The result in plain JSON types.

        ``{"band_rad_s", "speed_m_s", "road_amplitude_m", "suspension_damping",
        "seats": {seat: {"amplitude_m", "omega_rad_s"}}}``.
        """
        return plain({"band_rad_s": self._band_rad_s, "speed_m_s": self._speed_m_s,
                      "road_amplitude_m": self._road_amplitude_m, "suspension_damping": self._suspension_damping,
                      "seats": self._by_seat})

    def to_frame(self) -> Any:
        """A tidy :class:`pandas.DataFrame`: ``seat, metric, value, unit, method``, two rows per seat.

        ``metric`` is ``"amplitude_m"`` [m] or ``"omega_rad_s"`` [rad/s]; ``method``
        ``"harmonic road peak"``.
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        rows = [(s, key, getattr(p, key), unit, "harmonic road peak") for s, p in self._by_seat.items()
                for key, unit in (("amplitude_m", "m"), ("omega_rad_s", "rad/s"))]
        return pd.DataFrame(rows, columns=["seat", "metric", "value", "unit", "method"]).astype({"value": float})

    def plot(self, ax: Any = None) -> Any:
        """Bars of each seat's peak amplitude, each marked with its frequency.

        Returns
        -------
        matplotlib.figure.Figure
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.seatstats import plot_seat_peaks

        return plot_seat_peaks(self, ax)


def _rebuild(peaks: dict[str, SeatPeak], band_rad_s: tuple[float, float], speed_m_s: float, road_amplitude_m: float,
             suspension_damping: bool) -> SeatPeaks:
    return SeatPeaks(peaks, band_rad_s=band_rad_s, speed_m_s=speed_m_s, road_amplitude_m=road_amplitude_m,
                     suspension_damping=suspension_damping)
