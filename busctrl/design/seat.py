"""Seat design: the seat cushion's own stiffness and damping, alone or with an absorber.

:func:`seat_design` minimises the same random-road objective as
:func:`busctrl.design.h2.h2_absorbers` over each designed seat's cushion stiffness
``k_s`` and damping ``c_s`` (within bounds given as factors of the bus's own values, or
absolute), and, with ``masses``, jointly over the absorbers' tuning and damping. The
seat masses (occupant plus seat) stay. Evaluation is the same seat-port coupling
(:mod:`busctrl.design.coupling`): a cushion is one more impedance on the base point.

:func:`seat_versus_absorber` runs the three designs the report compares: the seat alone,
the absorber alone (seat as built) and both together.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from busctrl.design.coupling import QUANTITIES, QUANTITY_UNITS, SpectralEvaluator
from busctrl.design.h2 import (
    DAMPING_RATIO_BOUNDS,
    TUNING_BOUNDS_HZ,
    DesignResult,
    _absorber_from,
    _classical_start,
    absorber_masses,
    check_n_starts,
    check_quantity,
    design_bus,
    design_evaluator,
    h2_absorbers,
    latin_starts,
    multistart,
    seat_weights,
    weighted_rms_problem,
)
from busctrl.errors import ParameterError
from busctrl.metrics import STROKE_RMS
from busctrl.model.bus import BusLike
from busctrl.model.seat_chain import SeatElements, seat_elements
from busctrl.model.vehicle import Vehicle

__all__ = ["seat_design", "seat_versus_absorber", "STIFFNESS_FACTORS", "DAMPING_FACTORS"]

#: Default stiffness bounds, as factors of the vehicle's own seat stiffness [-].
STIFFNESS_FACTORS: tuple[float, float] = (0.5, 2.0)
#: Default damping bounds, as factors of the vehicle's own seat damping [-].
DAMPING_FACTORS: tuple[float, float] = (0.25, 4.0)


def _bounds(vehicle: Vehicle, seat: str, stiffness_bounds: Any, damping_bounds: Any) -> list[tuple[float, float]]:
    s = vehicle.seat(seat)
    out = []
    for name, value, given, factors, unit in (("stiffness", s.stiffness, stiffness_bounds, STIFFNESS_FACTORS, "N/m"),
                                              ("damping", s.damping, damping_bounds, DAMPING_FACTORS, "N·s/m")):
        if isinstance(given, Mapping):
            given = given.get(seat)
        lo, hi = (value * factors[0], value * factors[1]) if given is None else (float(given[0]), float(given[1]))
        if not (0 < lo <= hi and np.isfinite(hi)):
            raise ParameterError(f"{seat} seat {name} bounds = ({lo!r}, {hi!r}) {unit}: need 0 < low <= high")
        out.append((np.log(lo), np.log(hi)))
    return out


def seat_design(
    bus: BusLike = None,
    *,
    design_seats: Sequence[str] | None = None,
    stiffness_bounds: tuple[float, float] | Mapping[str, tuple[float, float]] | None = None,
    damping_bounds: tuple[float, float] | Mapping[str, tuple[float, float]] | None = None,
    masses: float | Sequence[float] | Mapping[str, float] | None = None,
    with_absorbers: bool = False,
    objective: str = "weighted_acceleration",
    seats: Sequence[str] | Mapping[str, float] | None = None,
    max_stroke_rms_m: float | None = None,
    road: Any = None,
    n_starts: int = 4,
    seed: int = 0,
    n_freq: int | None = None,
    evaluator: SpectralEvaluator | None = None,
    progress: Any = None,
) -> DesignResult:
    """Optimise seat cushion stiffness and damping (and optionally absorbers) for a random road.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus without absorbers, damped or not; a vehicle is built into one; the paper's
        bus by default. Its seats are the reference ("before").
    design_seats : sequence of str, optional
        Seats whose cushion is designed, by name (default: those in the objective).
    stiffness_bounds, damping_bounds : (low, high) or mapping seat -> (low, high), optional
        Absolute bounds [N/m], [N·s/m]; default :data:`STIFFNESS_FACTORS` and
        :data:`DAMPING_FACTORS` times the vehicle's own values.
    masses : optional
        Absorber masses as for :func:`~busctrl.design.h2.h2_absorbers` (used only with
        ``with_absorbers``; default the paper's).
    with_absorbers : bool
        Also design absorbers of ``masses`` jointly with the seats.
    objective, seats, max_stroke_rms_m, road, n_starts, seed, n_freq, evaluator, progress :
        As for :func:`~busctrl.design.h2.h2_absorbers`.

    Returns
    -------
    DesignResult
        ``method="seat"``; ``vehicle`` carries the designed seats; ``before`` is the
        vehicle as given without absorbers.
    """
    objective = check_quantity(objective)
    check_n_starts(n_starts, seed)
    v = evaluator.vehicle if evaluator is not None else design_bus(bus).vehicle
    weights = seat_weights(seats, v)
    key = QUANTITIES[objective]
    design_seats = list(weights) if design_seats is None else list(v.check_seats(design_seats, what="design_seats"))
    if not design_seats:
        raise ParameterError("design_seats: need at least one seat whose cushion is designed")
    masses_ = absorber_masses(masses, list(weights), v) if with_absorbers else {}
    if max_stroke_rms_m is not None and not masses_:
        raise ParameterError("max_stroke_rms_m: a stroke bound needs absorbers (with_absorbers=True)")
    ev = design_evaluator(bus, evaluator, [*weights, *design_seats, *masses_], road=road, n_freq=n_freq)
    ports = ev.model.ports
    base = {s: c for s, c in seat_elements(v, None).items() if s in ports}
    n_seat = 2 * len(design_seats)

    def chains(x: np.ndarray) -> dict[str, SeatElements]:
        out = dict(base)
        for i, s in enumerate(design_seats):
            out[s] = SeatElements(base[s].mass, float(np.exp(x[2 * i])), float(np.exp(x[2 * i + 1])))
        for j, s in enumerate(masses_):
            ab = _absorber_from(masses_[s], x[n_seat + 2 * j], x[n_seat + 2 * j + 1])
            out[s] = SeatElements(out[s].mass, out[s].stiffness, out[s].damping, ab)
        return out

    def evaluate(x: np.ndarray) -> Mapping[str, Mapping[str, float]]:
        return ev.rms(seats=chains(x), quantities=(key, STROKE_RMS))

    total, fun, constraints = weighted_rms_problem(evaluate, weights, key, max_stroke_rms_m, list(masses_))

    bounds_list = [b for s in design_seats for b in _bounds(v, s, stiffness_bounds, damping_bounds)]
    bounds_list += [tuple(np.log(b)) for _ in masses_ for b in (TUNING_BOUNDS_HZ, DAMPING_RATIO_BOUNDS)]
    bounds = np.array(bounds_list, dtype=float)
    nominal = np.concatenate([np.log([max(base[s].stiffness, 1e-300), max(base[s].damping, 1e-300)])
                              for s in design_seats] + ([_classical_start(v, masses_)] if masses_ else []))
    starts = [nominal, *latin_starts(bounds, n_starts, seed)]
    n0 = ev.evaluations
    best, outcomes = multistart(fun, bounds, starts, constraints=constraints, progress=progress)
    final = chains(best.x)
    designed = v.with_values({f"seats.{s}.{attr}": getattr(final[s], attr)
                              for s in design_seats for attr in ("stiffness", "damping")})
    before = ev.rms(None, quantities=(key,))
    after = ev.rms(seats=final, quantities=(key, STROKE_RMS))
    return DesignResult(
        method="seat", objective=objective, unit=QUANTITY_UNITS[objective], weights=weights,
        absorbers={s: final[s].absorber for s in masses_}, vehicle=designed,
        before={s: before[s][key] for s in ports}, after={s: after[s][key] for s in ports},
        objective_before=total(before), objective_after=total(after),
        stroke_rms_m={s: after[s][STROKE_RMS] for s in masses_},
        optimizer_result=best, starts=outcomes, evaluations=ev.evaluations - n0,
    )


def seat_versus_absorber(bus: BusLike = None, *,
                         objective: str = "weighted_acceleration", masses: Any = None, n_starts: int = 2,
                         evaluator: SpectralEvaluator | None = None, seats: Any = None,
                         **kwargs: Any) -> dict[str, DesignResult]:
    """The seat alone, the absorber alone and both together, on one evaluator.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus without absorbers, damped or not (the paper's bus by default).
    objective, masses, n_starts :
        As for :func:`seat_design`.
    evaluator : SpectralEvaluator, optional
        Shared by the three designs (built for ``seats`` by default).
    seats : sequence of str or mapping seat -> weight, optional
        The seats of the objective (every seat of the vehicle by default).
    **kwargs
        Further keywords of :func:`seat_design` and :func:`~busctrl.design.h2.h2_absorbers`.

    Returns
    -------
    dict
        ``{"seat": ..., "absorber": ..., "seat_and_absorber": ...}`` of :class:`DesignResult`.
    """
    v = evaluator.vehicle if evaluator is not None else design_bus(bus).vehicle
    ev = design_evaluator(bus, evaluator, list(seat_weights(seats, v)))
    common = {"objective": objective, "n_starts": n_starts, "evaluator": ev, "seats": seats, **kwargs}
    return {
        "seat": seat_design(**common),
        "absorber": h2_absorbers(masses=masses, **common),
        "seat_and_absorber": seat_design(masses=masses, with_absorbers=True, **common),
    }
