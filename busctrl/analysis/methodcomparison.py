"""The three methods of :func:`busctrl.seat_rms` side by side: :func:`compare_methods` and its table.

``busctrl rms --compare`` prints :meth:`MethodComparison.table`: every seat statistic by each
method and its relative difference to the first (the spectral method by default).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from busctrl.analysis.seatrms import SEAT_STATISTICS, check_method, seat_rms
from busctrl.analysis.seatstats import SeatStatistics
from busctrl.errors import ParameterError
from busctrl.metrics import WEIGHTED_ACCELERATION_RMS
from busctrl.model.bus import BusLike, as_bus

__all__ = ["MethodComparison", "compare_methods"]


@dataclass(frozen=True)
class MethodComparison:
    """Seat statistics by several methods and their relative differences to the first.

    Attributes
    ----------
    methods : tuple of str
        The methods, reference first.
    results : dict of str to SeatStatistics
        ``{method: seat_rms(..., method=method)}``.
    """

    methods: tuple[str, ...]
    results: dict[str, SeatStatistics]

    def relative_difference(self, method: str, seat: str, statistic: str) -> float:
        """``value(method) / value(reference) − 1`` [-]."""
        ref = self.results[self.methods[0]][seat][statistic]
        return self.results[method][seat][statistic] / ref - 1.0

    def max_relative_difference(self, method: str, statistics: Sequence[str] | None = None) -> float:
        """Largest ``|relative_difference|`` of ``method`` over seats and ``statistics`` (all by default)."""
        stats = list(SEAT_STATISTICS) if statistics is None else list(statistics)
        return max(abs(self.relative_difference(method, s, q)) for s in self.results[method] for q in stats)

    def rows(self) -> list[dict[str, object]]:
        """One row per seat and statistic: values by method and differences to the reference [%]."""
        ref = self.methods[0]
        out = []
        for seat in self.results[ref]:
            for stat in SEAT_STATISTICS:
                row: dict[str, object] = {"seat": seat, "statistic": stat}
                for m in self.methods:
                    row[m] = self.results[m][seat][stat]
                for m in self.methods[1:]:
                    row[f"{m}_vs_{ref}_percent"] = 100.0 * self.relative_difference(m, seat, stat)
                out.append(row)
        return out

    def as_json(self) -> dict[str, Any]:
        """``{"reference", "methods", "rows"}`` (:meth:`rows`), what ``busctrl rms --compare --json`` prints."""
        return {"reference": self.methods[0], "methods": list(self.methods), "rows": self.rows()}

    def to_frame(self) -> Any:
        """Every method's :meth:`SeatStatistics.to_frame` stacked: columns ``seat, metric, value, unit, method``."""
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        return pd.concat([self.results[m].to_frame() for m in self.methods], ignore_index=True)

    def plot(self, ax: Any = None, *, metric: str = WEIGHTED_ACCELERATION_RMS) -> Any:
        """Bars of ``metric`` per seat, one per method (:func:`busctrl.plots.seatstats.plot_seat_statistics`).

        Returns
        -------
        matplotlib.figure.Figure
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.seatstats import plot_seat_statistics

        return plot_seat_statistics({m: self.results[m] for m in self.methods}, ax, metric=metric)

    def table(self) -> str:
        """The comparison as a fixed-width text table."""
        ref = self.methods[0]
        head = f"{'seat':<7}{'statistic':<32}" + "".join(f"{m:>13}" for m in self.methods)
        head += "".join(f"{m[:4] + ' vs ' + ref[:4]:>15}" for m in self.methods[1:])
        lines = [head]
        for row in self.rows():
            line = f"{row['seat']:<7}{row['statistic']:<32}" + "".join(f"{row[m]:>13.5g}" for m in self.methods)
            line += "".join(f"{row[f'{m}_vs_{ref}_percent']:>14.3f}%" for m in self.methods[1:])
            lines.append(line)
        return "\n".join(lines)


def compare_methods(
    bus: BusLike = None,
    road: object | None = None,
    *,
    methods: Sequence[str] = ("spectral", "covariance"),
    **kwargs: object,
) -> MethodComparison:
    """Seat statistics by several :func:`seat_rms` methods, the first as reference.

    A convenience over :func:`seat_rms` (``bus`` and ``road`` as there); ``kwargs`` go to
    :func:`seat_rms` (``duration_s``, ``sample_rate_hz``, ``seed``, ``pade_order``).

    Examples
    --------
    >>> from busctrl import Bus, compare_methods, paper_road
    >>> cmp = compare_methods(Bus(), paper_road())
    >>> cmp.max_relative_difference("covariance") < 0.02
    True
    """
    methods = tuple(check_method(m) for m in methods)
    if not methods:
        raise ParameterError("methods: give at least one method")
    allowed = {"duration_s", "sample_rate_hz", "seed", "pade_order"}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise TypeError(f"compare_methods() got unexpected keyword argument(s) {unknown}")
    bus = as_bus(bus)
    results = {m: seat_rms(bus, road, method=m, **kwargs) for m in methods}  # type: ignore[arg-type]
    return MethodComparison(methods=methods, results=results)
