"""Seat displacement amplitudes under the harmonic road as a result object.

:class:`SeatAmplitudes` is what :func:`busctrl.seat_displacement_amplitude` returns: an
immutable mapping from seat name to that seat's amplitude curve ``|z_seat(jω)|`` [m]
(read-only arrays) on the frequency grid ``omega_rad_s``, stating the road (speed and
amplitude) it was computed for, with ``.as_json()``, ``.to_frame()`` and ``.plot()``
(:func:`busctrl.plots.frequency.plot_seat_amplitude`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from busctrl.analysis.seatstats import SeatMapping
from busctrl.errors import ParameterError
from busctrl.plain import plain

__all__ = ["SeatAmplitudes"]


class SeatAmplitudes(SeatMapping[np.ndarray]):
    """Seat displacement amplitude [m] under the harmonic road, per seat, on one frequency grid.

    Parameters
    ----------
    omega_rad_s : array_like, shape (n_freq,)
        Frequencies [rad/s].
    amplitudes : mapping of str to array_like, shape (n_freq,)
        ``{seat: |z_seat|}`` [m].
    speed_m_s : float
        Forward speed of the harmonic road [m/s].
    road_amplitude_m : float
        Road amplitude at every wheel [m].

    Attributes
    ----------
    omega_rad_s : ndarray, shape (n_freq,)
        Read-only.
    speed_m_s, road_amplitude_m : float

    Examples
    --------
    >>> import numpy as np, busctrl
    >>> amp = busctrl.seat_displacement_amplitude(None, np.array([1.0, 8.0]))
    >>> amp.seats, amp["p1"].shape, amp.speed_m_s
    (('driver', 'p1', 'p2'), (2,), 22.22222222222222)
    """

    __slots__ = ("_by_seat", "_omega", "_road_amplitude_m", "_speed_m_s")

    def __init__(self, omega_rad_s: Sequence[float] | np.ndarray, amplitudes: Mapping[str, Any], *,
                 speed_m_s: float, road_amplitude_m: float) -> None:
        w = np.array(omega_rad_s, dtype=float).ravel()
        w.setflags(write=False)
        self._omega = w
        self._by_seat: dict[str, np.ndarray] = {}
        for seat, a in amplitudes.items():
            arr = np.array(a, dtype=float).ravel()
            if arr.shape != w.shape:
                raise ParameterError(f"amplitudes[{seat!r}]: shape {arr.shape}, expected {w.shape} (one per omega)")
            arr.setflags(write=False)
            self._by_seat[str(seat)] = arr
        self._speed_m_s = float(speed_m_s)
        self._road_amplitude_m = float(road_amplitude_m)

    @property
    def omega_rad_s(self) -> np.ndarray:
        """The frequency grid [rad/s] (read-only)."""
        return self._omega

    @property
    def speed_m_s(self) -> float:
        """Forward speed of the harmonic road [m/s]."""
        return self._speed_m_s

    @property
    def road_amplitude_m(self) -> float:
        """Road amplitude at every wheel [m]."""
        return self._road_amplitude_m

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self._omega, self._by_seat, self._speed_m_s, self._road_amplitude_m))

    def __repr__(self) -> str:
        return (f"SeatAmplitudes(seats {list(self._by_seat)}, {self._omega.size} frequencies "
                f"{self._omega[0]:g}-{self._omega[-1]:g} rad/s, {self._speed_m_s:g} m/s, "
                f"road amplitude {self._road_amplitude_m:g} m)")

    def peak(self, seat: str) -> tuple[float, float]:
        """``(largest amplitude [m], its frequency [rad/s])`` of ``seat`` on this grid.

        Only as fine as the grid; :func:`busctrl.peak_seat_amplitude` resolves every resonance.
        """
        a = self[seat]
        i = int(np.argmax(a))
        return float(a[i]), float(self._omega[i])

    def as_json(self) -> dict[str, Any]:
        """``{"omega_rad_s": [...], "speed_m_s", "road_amplitude_m", "seats": {seat: [amplitude [m], ...]}}``."""
        return plain({"omega_rad_s": self._omega, "speed_m_s": self._speed_m_s,
                      "road_amplitude_m": self._road_amplitude_m, "seats": self._by_seat})

    def to_frame(self) -> Any:
        """A tidy :class:`pandas.DataFrame`: ``seat, omega_rad_s, metric, value, unit, method``, one row per point.

        ``metric`` is ``"displacement_amplitude_m"``, ``unit`` ``"m"``, ``method``
        ``"harmonic road"``.
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        n = self._omega.size
        return pd.DataFrame({
            "seat": np.repeat(np.array(self.seats, dtype=object), n),
            "omega_rad_s": np.tile(self._omega, len(self)),
            "metric": "displacement_amplitude_m",
            "value": np.concatenate([self._by_seat[s] for s in self.seats]) if self._by_seat else [],
            "unit": "m",
            "method": "harmonic road",
        })

    def plot(self, label: str = "seat displacement", **kwargs: Any) -> Any:
        """One panel per seat: amplitude against frequency (:func:`busctrl.plots.frequency.plot_seat_amplitude`).

        ``kwargs`` go to that function (``hz``, ``natural_frequencies``, ``title``, ``log``).

        Returns
        -------
        matplotlib.figure.Figure
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.frequency import plot_seat_amplitude

        return plot_seat_amplitude(self._omega, {label: self}, **kwargs)


def _rebuild(omega: np.ndarray, amplitudes: dict[str, np.ndarray], speed_m_s: float,
             road_amplitude_m: float) -> SeatAmplitudes:
    return SeatAmplitudes(omega, amplitudes, speed_m_s=speed_m_s, road_amplitude_m=road_amplitude_m)
