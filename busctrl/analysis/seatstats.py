"""Per-seat statistics as a result object: what :func:`busctrl.seat_rms` and its siblings return.

:class:`SeatStatistics` holds, for every seat, the statistics of one analysis (keys from
:mod:`busctrl.metrics`, SI units in the names) and says how they were obtained: the
``method``, the band ``band_hz`` every statistic covers and the road and speed. It is an
immutable mapping from seat name to that seat's :class:`SeatValues` (itself an immutable
mapping from metric key to value), so ``result["p1"]["weighted_acceleration_rms_m_s2"]``
reads a value, and it has the three faces of every busctrl result:

- :meth:`SeatStatistics.as_json`: the whole result in plain JSON types
  (:func:`busctrl.plain.plain`);
- :meth:`SeatStatistics.to_frame`: a tidy :class:`pandas.DataFrame`, one row per seat and
  metric (``seat, metric, value, unit, method``);
- :meth:`SeatStatistics.plot`: bars per seat against ISO 2631-1 Annex C's comfort ranges
  (:func:`busctrl.plots.seatstats.plot_seat_statistics`).

Returned by :func:`busctrl.analysis.seatrms.seat_rms`,
:func:`busctrl.analysis.covariance.covariance_seat_rms`,
:func:`busctrl.analysis.montecarlo.simulation_seat_statistics`,
:func:`busctrl.analysis.simulation.seat_statistics`, and held by
:attr:`busctrl.ComfortMap.seats`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, TypeVar

from busctrl.errors import ParameterError
from busctrl.metrics import METRICS, WEIGHTED_ACCELERATION_RMS, band_description
from busctrl.plain import plain

__all__ = ["SeatMapping", "SeatValues", "SeatStatistics", "road_description"]

#: A statistic's value: a number, a text label (``comfort_reaction``) or ``None`` (not defined).
Value = float | str | None


def _unit(key: str) -> str:
    m = METRICS.get(key)
    return "" if m is None else m.unit


def road_description(road: Any) -> dict[str, Any] | None:
    """A road object in plain JSON types: its class name and, for a dataclass road, its fields.

    ``None`` for no road (a statistic of a given record).

    Examples
    --------
    >>> from busctrl.road.profiles import paper_road
    >>> road_description(paper_road())["kind"], road_description(paper_road())["speed"]
    ('JohannessonRoad', 22.22222222222222)
    """
    if road is None:
        return None
    out: dict[str, Any] = {"kind": type(road).__name__}
    if dataclasses.is_dataclass(road) and not isinstance(road, type):
        out.update({f.name: getattr(road, f.name) for f in dataclasses.fields(road) if f.repr})
    return plain(out)


V = TypeVar("V")


class SeatMapping(Mapping[str, V]):
    """An immutable mapping keyed by seat name, in the vehicle's seat order: the shape of every per-seat result.

    A subclass stores its ``{seat: value}`` in the slot ``_by_seat``; reading an unknown seat
    raises a :class:`KeyError` that lists the seats.
    """

    __slots__ = ()
    _by_seat: dict[str, V]

    @property
    def seats(self) -> tuple[str, ...]:
        """The seats, in order."""
        return tuple(self._by_seat)

    def __getitem__(self, seat: str) -> V:
        try:
            return self._by_seat[seat]
        except KeyError:
            raise KeyError(f"{seat!r}: not a seat of this result; seats are {list(self._by_seat)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._by_seat)

    def __len__(self) -> int:
        return len(self._by_seat)


class SeatValues(Mapping[str, Value]):
    """One seat's statistics: an immutable mapping ``{metric key: value}``.

    Attributes
    ----------
    seat : str
        The seat's name.
    """

    __slots__ = ("_seat", "_values")

    def __init__(self, seat: str, values: Mapping[str, Value]) -> None:
        self._seat = str(seat)
        self._values: dict[str, Value] = {str(k): (v if v is None or isinstance(v, str) else float(v))
                                          for k, v in values.items()}

    @property
    def seat(self) -> str:
        """The seat's name."""
        return self._seat

    def __getitem__(self, key: str) -> Value:
        try:
            return self._values[key]
        except KeyError:
            raise KeyError(f"{key!r}: seat {self._seat!r} has the statistics {list(self._values)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __reduce__(self) -> tuple[Any, ...]:
        return (SeatValues, (self._seat, self._values))

    def __repr__(self) -> str:
        return f"SeatValues({self._seat!r}, {self._values!r})"


class SeatStatistics(SeatMapping[SeatValues]):
    """Statistics of every seat from one analysis, stating the method, the band and the road.

    An immutable mapping from seat name to :class:`SeatValues`, in the vehicle's seat order.

    Parameters
    ----------
    values : mapping of str to mapping of str to value
        ``{seat: {metric key: value}}`` [the unit in each key's name].
    method : str
        How the values were obtained (``"spectral"``, ``"covariance"``, ``"simulation"``,
        ``"record"`` for the statistics of a given time record).
    band_hz : (float, float) or None
        The band every statistic covers [Hz]; ``None`` for the full spectrum.
    road : road object, optional
        The road the values were computed for (``None`` for a given record).
    speed_m_s : float, optional
        Forward speed [m/s]; the road's ``speed`` by default.

    Attributes
    ----------
    statistics : tuple of str
        Every metric key that any seat has, in first-seen order.
    method : str
    band_hz : (float, float) or None
    road : road object or None
    speed_m_s : float or None

    Examples
    --------
    >>> from busctrl import seat_rms
    >>> r = seat_rms()
    >>> r.method, r.band_hz, r.seats
    ('spectral', (0.5, 50.0), ('driver', 'p1', 'p2'))
    >>> round(r["p1"]["weighted_acceleration_rms_m_s2"], 2)
    1.93
    """

    __slots__ = ("_band_hz", "_by_seat", "_method", "_road", "_speed_m_s")

    def __init__(self, values: Mapping[str, Mapping[str, Value]], *, method: str,
                 band_hz: Sequence[float] | None, road: Any = None, speed_m_s: float | None = None) -> None:
        if band_hz is not None and len(band_hz) != 2:
            raise ParameterError(f"band_hz = {band_hz!r} Hz: expected (low, high) or None")
        self._by_seat: dict[str, SeatValues] = {str(s): SeatValues(s, v) for s, v in values.items()}
        self._method = str(method)
        self._band_hz = None if band_hz is None else (float(band_hz[0]), float(band_hz[1]))
        self._road = road
        if speed_m_s is None and road is not None and getattr(road, "speed", None) is not None:
            speed_m_s = road.speed
        self._speed_m_s = None if speed_m_s is None else float(speed_m_s)

    # -- what it was computed for ------------------------------------------------------------
    @property
    def method(self) -> str:
        """How the values were obtained."""
        return self._method

    @property
    def band_hz(self) -> tuple[float, float] | None:
        """The band every statistic covers [Hz]; ``None`` for the full spectrum."""
        return self._band_hz

    @property
    def band(self) -> str:
        """The band in words, e.g. ``"0.5-50 Hz"``."""
        return band_description(self._band_hz)

    @property
    def road(self) -> Any:
        """The road object, or ``None``."""
        return self._road

    @property
    def speed_m_s(self) -> float | None:
        """Forward speed [m/s], or ``None``."""
        return self._speed_m_s

    @property
    def statistics(self) -> tuple[str, ...]:
        """Every metric key of any seat, in first-seen order."""
        return tuple(dict.fromkeys(k for v in self._by_seat.values() for k in v))

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self.as_dict(), self._method, self._band_hz, self._road, self._speed_m_s))

    def __repr__(self) -> str:
        return (f"SeatStatistics({self.as_dict()!r}, method {self._method!r}, band {self.band}"
                + (f", {self._speed_m_s:g} m/s" if self._speed_m_s is not None else "") + ")")

    # -- the three faces -----------------------------------------------------------------------
    def value(self, seat: str, key: str) -> Value:
        """``self[seat][key]``, with an error naming what exists."""
        return self[seat][key]

    def as_dict(self) -> dict[str, dict[str, Value]]:
        """The values alone as plain nested dicts ``{seat: {metric key: value}}`` (a copy)."""
        return {s: dict(v) for s, v in self._by_seat.items()}

    def as_json(self) -> dict[str, Any]:
        """The result in plain JSON types.

        ``{"method", "band_hz" ([low, high] or null), "band" (in words), "road" (its kind and
        fields, or null), "speed_m_s" (or null), "seats": {seat: {metric key: value}}}``.
        """
        return plain({"method": self._method, "band_hz": self._band_hz, "band": self.band,
                      "road": road_description(self._road), "speed_m_s": self._speed_m_s,
                      "seats": self.as_dict()})

    def to_frame(self) -> Any:
        """A tidy :class:`pandas.DataFrame`: one row per seat and numeric metric.

        Columns ``seat, metric, value, unit, method``; ``value`` is a float (NaN where a
        statistic is not defined, e.g. MTVV of a record shorter than 1 s). Text labels
        (``comfort_reaction``) are not values and are left out: they follow from ``a_w``
        by :func:`busctrl.analysis.comfort.comfort_reaction`.
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        rows = [(s, k, float("nan") if v is None else v, _unit(k), self._method)
                for s, vals in self._by_seat.items() for k, v in vals.items() if not isinstance(v, str)]
        frame = pd.DataFrame(rows, columns=["seat", "metric", "value", "unit", "method"])
        return frame.astype({"value": float})

    def plot(self, ax: Any = None, *, metric: str = WEIGHTED_ACCELERATION_RMS) -> Any:
        """Bars of ``metric`` per seat; for ``a_w``, against ISO 2631-1 Annex C's comfort ranges.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure by default.
        metric : str
            A metric key of the result (default the Wk-weighted RMS acceleration).

        Returns
        -------
        matplotlib.figure.Figure
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.seatstats import plot_seat_statistics

        return plot_seat_statistics({self._method: self}, ax, metric=metric)


def _rebuild(values: dict[str, dict[str, Value]], method: str, band_hz: tuple[float, float] | None, road: Any,
             speed_m_s: float | None) -> SeatStatistics:
    return SeatStatistics(values, method=method, band_hz=band_hz, road=road, speed_m_s=speed_m_s)
