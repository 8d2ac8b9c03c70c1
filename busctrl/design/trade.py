"""Mass trade study: how much an H2-optimal absorber buys per kilogram.

:func:`mass_trade_study` repeats :func:`busctrl.design.h2.h2_absorbers` for absorber
masses over a range (default 1-30 kg, the same mass under every seat of the objective,
on any vehicle, the seats named), from the heaviest
down, continuing each optimisation from the previous mass's optimum scaled to the new
mass (same tuning frequency and damping ratio), so one start per mass suffices after
the first (which has the classical start and two Latin-hypercube starts). All designs
share one :class:`~busctrl.design.coupling.SpectralEvaluator`; a progress bar shows the
sweep.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from busctrl.design.coupling import SpectralEvaluator
from busctrl.design.h2 import DesignResult, design_bus, design_evaluator, h2_absorbers, seat_weights
from busctrl.errors import ParameterError
from busctrl.limits import MAX_DESIGNS, check_count
from busctrl.model.bus import BusLike
from busctrl.plain import plain

__all__ = ["MassTradeStudy", "mass_trade_study"]


@dataclass(frozen=True)
class MassTradeStudy:
    """Objective reduction against absorber mass.

    Attributes
    ----------
    masses_kg : ndarray, shape (n_mass,)
        Absorber mass under each seat [kg].
    reduction_percent : dict of str to ndarray, shape (n_mass,)
        ``100·(before − after)/before`` per coupled seat [%], in the vehicle's seat order.
    designs : list of DesignResult
        The optimum at each mass.
    """

    masses_kg: np.ndarray
    reduction_percent: dict[str, np.ndarray]
    designs: list[DesignResult]

    def as_json(self) -> dict[str, Any]:
        """``{"masses_kg": [...], "reduction_percent": {seat: [...]}, "designs": [DesignResult.as_json(), ...]}``."""
        return plain({"masses_kg": self.masses_kg, "reduction_percent": self.reduction_percent,
                      "designs": self.designs})

    def to_frame(self) -> Any:
        """A tidy :class:`pandas.DataFrame`: ``mass_kg, seat, metric, value, unit``, one row per mass and seat.

        ``metric`` is ``"reduction_percent"`` (of the designs' objective), ``unit`` ``"%"``.
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        rows = [(float(m), seat, "reduction_percent", float(r[i]), "%")
                for seat, r in self.reduction_percent.items() for i, m in enumerate(self.masses_kg)]
        return pd.DataFrame(rows, columns=["mass_kg", "seat", "metric", "value", "unit"])

    def plot(self, ax: Any = None) -> Any:
        """Reduction against mass, one line per seat (:func:`busctrl.plots.design.plot_mass_trade`).

        Returns
        -------
        matplotlib.figure.Figure
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.design import plot_mass_trade

        return plot_mass_trade(self, ax)


def mass_trade_study(
    bus: BusLike = None,
    masses_kg: Sequence[float] | np.ndarray | None = None,
    *,
    objective: str = "weighted_acceleration",
    seats: Sequence[str] | Mapping[str, float] | None = None,
    max_stroke_rms_m: float | None = None,
    evaluator: SpectralEvaluator | None = None,
    n_starts: int = 2,
    progress: bool = True,
    **evaluator_kwargs: Any,
) -> MassTradeStudy:
    """H2-optimal absorbers for each mass of ``masses_kg`` (default 1, 2, ..., 30 kg).

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus without absorbers, damped or not (``bus.undamped()``); a vehicle is built
        into one; the paper's bus by default; ignored with ``evaluator``.
    masses_kg : sequence of float, optional
        Absorber masses [kg], > 0, the same under every seat of the objective.
    objective, seats, max_stroke_rms_m :
        As for :func:`~busctrl.design.h2.h2_absorbers` (``seats`` by name, default every
        seat of the vehicle).
    evaluator : SpectralEvaluator, optional
        Shared evaluator (its ports must include ``seats``); otherwise built for ``seats``
        from ``evaluator_kwargs`` (``road``, ``n_freq``).
    n_starts : int
        Latin-hypercube starts of the first (heaviest) design, besides the classical tuning.
    progress : bool
        Show a tqdm progress bar.
    """
    from tqdm import tqdm  # imported on first use: it costs start-up time for a progress bar only

    masses = np.arange(1.0, 31.0) if masses_kg is None else np.asarray(masses_kg, dtype=float)
    if masses.ndim != 1 or masses.size == 0 or not np.all(np.isfinite(masses) & (masses > 0)):
        raise ParameterError(f"masses_kg = {masses_kg!r} kg: need a non-empty list of positive masses")

    check_count("masses_kg", masses.size, MAX_DESIGNS, unit="masses (one H2 design each)")
    unknown = sorted(set(evaluator_kwargs) - {"road", "n_freq"})
    if unknown:
        raise ParameterError(f"mass_trade_study: unknown keyword(s) {unknown}; the evaluator takes road and "
                             "n_freq (the vehicle, and whether it is damped, is the bus: bus.undamped())")
    v = evaluator.vehicle if evaluator is not None else design_bus(bus).vehicle
    ev = design_evaluator(bus, evaluator, list(seat_weights(seats, v)), **evaluator_kwargs)
    found: dict[int, DesignResult] = {}
    previous = None
    # heaviest first: its optimum is broad and easy; lighter absorbers continue from it
    for i in tqdm(np.argsort(-masses, kind="stable"), desc="mass trade study", unit="mass",
                  disable=not progress, leave=False):
        d = h2_absorbers(masses=float(masses[i]), objective=objective, seats=seats,
                         max_stroke_rms_m=max_stroke_rms_m, evaluator=ev,
                         n_starts=0 if previous is not None else n_starts, start=previous)
        found[int(i)] = d
        previous = d.absorbers
    designs = [found[i] for i in range(masses.size)]
    reduction = {s: np.array([d.reduction_percent()[s] for d in designs]) for s in designs[0].before}
    return MassTradeStudy(masses_kg=masses, reduction_percent=reduction, designs=designs)
