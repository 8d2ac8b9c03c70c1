"""The result of a comfort sweep: its tidy table, statistics over the samples, files and figure.

:class:`SweepResult` holds the rows of :func:`busctrl.comfort_sweep` (one per operating point
and seat) and what produced them; :meth:`SweepResult.summary` gives each seat's mean, spread,
percentiles and worst point, :meth:`SweepResult.parameter_correlations` which varied parameter
drives which seat, :meth:`SweepResult.to_file` writes the rows
(:func:`busctrl.analysis.tables.write_table`) and :meth:`SweepResult.plot` draws comfort against
speed (:mod:`busctrl.plots.sweep`). :class:`SweepInterrupted` carries the points finished before
a Ctrl-C.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from busctrl.analysis.bodyseat import STATISTICS
from busctrl.analysis.sweepgrid import DEFAULT_DENSITY
from busctrl.analysis.tables import write_table
from busctrl.errors import ParameterError
from busctrl.metrics import WEIGHTED_ACCELERATION_RMS
from busctrl.model.absorber import Absorber
from busctrl.model.vehicle import Vehicle

__all__ = ["SweepResult", "SweepInterrupted"]


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`comfort_sweep`; ``.result`` holds the points finished so far."""

    def __init__(self, result: SweepResult) -> None:
        super().__init__(f"sweep interrupted after {result.n_points_done} of {result.n_points} points")
        self.result = result


@dataclass
class SweepResult:
    """Result of :func:`comfort_sweep`: the tidy table and what produced it.

    Attributes
    ----------
    rows : pandas.DataFrame
        One row per point and seat: ``speed_kmh`` [km/h], ``road``, ``load``, ``sample``
        (0 the nominal vehicle), ``seat``, the four :data:`~busctrl.analysis.bodyseat.STATISTICS` [m/s², m/s², m, m],
        then one column per varied parameter, named by its path [SI]. Rows in point order
        (samples, loads, speeds, roads), seats in vehicle order.
    vehicle : Vehicle
        The nominal vehicle (full load).
    absorbers : dict of str to Absorber
    seats : tuple of str
    speeds_kmh : tuple of float
    roads, loads : tuple of str
    vary : dict of str to float
        Varied path to its fraction.
    samples, seed : int
    n_points : int
        Points of the whole grid (samples + 1 nominal) × loads × speeds × roads.
    n_points_done : int
        Points in ``rows`` (fewer than ``n_points`` after an interruption).
    """

    rows: Any
    vehicle: Vehicle
    absorbers: dict[str, Absorber]
    seats: tuple[str, ...]
    speeds_kmh: tuple[float, ...]
    roads: tuple[str, ...]
    loads: tuple[str, ...]
    vary: dict[str, float]
    samples: int
    seed: int
    n_points: int
    n_points_done: int
    density: int = field(default=DEFAULT_DENSITY)

    @property
    def complete(self) -> bool:
        """Whether every point of the grid was evaluated."""
        return self.n_points_done == self.n_points

    def _population(self) -> Any:
        """The rows the statistics describe: the sampled vehicles, or the nominal one if none."""
        df = self.rows
        return df[df["sample"] > 0] if self.samples > 0 and (df["sample"] > 0).any() else df

    def summary(self) -> dict[str, dict[str, dict[str, Any]]]:
        """Per seat and statistic: mean, standard deviation, 5th/50th/95th percentile and the worst point.

        Over every speed, road and load of the sampled vehicles (samples 1..N; the nominal
        vehicle when ``samples`` is 0). ``std`` is the sample standard deviation
        (``ddof=1``; 0 for one value); percentiles interpolate linearly; ``worst`` is the row
        with the largest value (its point keys and varied parameters).
        """
        df = self._population()
        out: dict[str, dict[str, dict[str, Any]]] = {}
        params = list(self.vary)
        for seat in self.seats:
            part = df[df["seat"] == seat]
            if part.empty:
                continue
            out[seat] = {}
            for stat in STATISTICS:
                x = part[stat].to_numpy(dtype=float)
                i = int(np.argmax(x))
                worst_row = part.iloc[i]
                worst = {"value": float(x[i]), "speed_kmh": float(worst_row["speed_kmh"]),
                         "road": str(worst_row["road"]), "load": str(worst_row["load"]),
                         "sample": int(worst_row["sample"])}
                worst.update({p: float(worst_row[p]) for p in params})
                p5, p50, p95 = np.percentile(x, [5.0, 50.0, 95.0])
                out[seat][stat] = {"mean": float(x.mean()), "std": float(x.std(ddof=1)) if x.size > 1 else 0.0,
                                   "p5": float(p5), "p50": float(p50), "p95": float(p95), "n": int(x.size),
                                   "worst": worst}
        return out

    def as_json(self) -> dict[str, Any]:
        """``{"rows": [...], "summary": {...}}``, what ``busctrl sweep --json`` prints."""
        rows = [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()}
                for r in self.rows.to_dict(orient="records")]
        return {"rows": rows, "summary": self.summary()}

    def to_file(self, path: str | os.PathLike[str]) -> None:
        """Write :attr:`rows` to ``FILE.parquet`` or ``FILE.csv``, atomically (see :func:`write_table`)."""
        write_table(self.rows, path)

    def parameter_correlations(self, statistic: str = WEIGHTED_ACCELERATION_RMS) -> Any:
        """Correlation of each varied parameter with each seat's ``statistic``, strongest first.

        Pearson correlation over the samples 1..N within each (speed, road, load), averaged
        over those groups (so that the spread from speed and road does not dilute it).

        Returns
        -------
        pandas.DataFrame
            Index: parameter paths, sorted by the mean absolute correlation over seats;
            columns: seats. Empty without varied parameters or with fewer than 3 samples.
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        if statistic not in STATISTICS:
            raise ParameterError(f"statistic = {statistic!r}: expected one of {list(STATISTICS)}")
        params = list(self.vary)
        df = self.rows[self.rows["sample"] > 0]
        if not params or df["sample"].nunique() < 3:
            return pd.DataFrame(index=pd.Index([], name="parameter"), columns=list(self.seats), dtype=float)
        table = {}
        for seat in self.seats:
            part = df[df["seat"] == seat]
            groups = [g for _, g in part.groupby(["speed_kmh", "road", "load"], sort=False)]
            corr = []
            for g in groups:
                y = g[statistic].to_numpy(dtype=float)
                row = []
                for p in params:
                    x = g[p].to_numpy(dtype=float)
                    ok = np.std(x) > 0 and np.std(y) > 0
                    row.append(float(np.corrcoef(x, y)[0, 1]) if ok else 0.0)
                corr.append(row)
            table[seat] = np.mean(np.array(corr), axis=0)
        out = pd.DataFrame(table, index=pd.Index(params, name="parameter"))
        order = out.abs().mean(axis=1).sort_values(ascending=False).index
        return out.loc[order]

    def plot(self, *, statistic: str = WEIGHTED_ACCELERATION_RMS, seats: Sequence[str] | None = None,
             max_seats: int = 6, fig: Any = None) -> Any:
        """Comfort against speed per seat, one panel per road (:func:`busctrl.plots.sweep.plot_sweep`).

        The nominal vehicle as a line (solid: full, dashed: empty), the 5–95 % band of the
        samples shaded, and the lower bounds of ISO 2631-1's comfort ranges (public transport)
        marked when ``statistic`` is a_w.

        Parameters
        ----------
        statistic : str
            One of :data:`~busctrl.analysis.bodyseat.STATISTICS`.
        seats : sequence of str, optional
            Seats to draw; by default all, or the ``max_seats`` with the highest mean.
        max_seats : int
            At most this many seats when ``seats`` is not given.
        fig : matplotlib.figure.Figure, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.sweep import plot_sweep

        return plot_sweep(self, statistic=statistic, seats=seats, max_seats=max_seats, fig=fig)
