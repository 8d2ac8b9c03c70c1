"""Nonlinear elements of a vehicle: end stops, damper and spring curves, tyre lift-off.

They are optional keys of a vehicle file's ``[[axles]]`` and ``[[seats]]`` tables
(:mod:`busctrl.model.vehicle_io`); a vehicle without them is exactly the linear vehicle.
Every element acts along one coordinate ``d`` of the linear model, measured from the static
equilibrium (the linear model's zero) and positive in extension:

- axle elements, per side: the suspension deflection ``deflection_susp_<wheel>`` (body point
  minus axle point [m]); its rate ``ḋ`` [m/s] is positive in rebound;
- tyre lift-off: the tyre deflection ``deflection_tyre_<wheel>`` (axle point minus road);
- seat end stop: the seat travel ``travel_<seat>`` (seat mass minus its body point).

An element's force is positive in tension (it pulls the two ends together, against a
positive ``d``), like the linear spring ``k·d`` and damper ``c·ḋ`` it adds to.

Keys (SI units)::

    bump_stop = { clearance = 0.06, stiffness = 2.0e6 }     # contact when -d > clearance
    rebound_stop = { clearance = 0.08, stiffness = 2.0e6 }  # contact when d > clearance
    damper_curve = [[-1.0, -9000.0], [0.0, 0.0], [0.3, 12000.0], [1.0, 24000.0]]  # [ḋ m/s, N] per side
    spring_curve = [[-0.1, -30000.0], [0.0, 0.0], [0.1, 15000.0]]  # [d m, N] per side (air spring)
    tyre_lift_off = true                                    # the tyre pushes, never pulls
    end_stop = { clearance = 0.05, stiffness = 5.0e5 }      # on a seat: symmetric

A damper curve replaces the axle's linear ``suspension_damping`` and a spring curve its
``suspension_stiffness`` (per side); the linear value stays in the linear model, and the
engine feeds back only the difference. Curves are piecewise linear between their rows,
non-decreasing (a passive element), extrapolated linearly beyond the first and last rows
with the end segments' slopes. A damper curve passes through (0, 0). A spring curve's force
at ``d = 0`` is the static load (the preload, carried at equilibrium): only
``F(d) − F(0)`` acts dynamically, so an air spring's table of absolute force against
deflection from ride height can be given as measured.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from busctrl.errors import ParameterError

__all__ = ["AXLE_KEYS", "SEAT_KEYS", "AxleElements", "Curve", "NonlinearElements", "SeatElements", "Stop",
           "axle_elements", "seat_elements"]

#: Optional nonlinear keys of an ``[[axles]]`` table.
AXLE_KEYS: tuple[str, ...] = ("bump_stop", "rebound_stop", "damper_curve", "spring_curve", "tyre_lift_off")
#: Optional nonlinear keys of a ``[[seats]]`` table.
SEAT_KEYS: tuple[str, ...] = ("end_stop",)


@dataclass(frozen=True)
class Stop:
    """A stop: no force within ``clearance`` of the static position, ``stiffness`` beyond it.

    Attributes
    ----------
    clearance : float
        Free travel before contact [m], > 0.
    stiffness : float
        Stiffness after contact [N/m], > 0.
    """

    clearance: float
    stiffness: float

    def to_dict(self) -> dict[str, float]:
        """``{"clearance": m, "stiffness": N/m}``."""
        return {"clearance": self.clearance, "stiffness": self.stiffness}


@dataclass(frozen=True)
class Curve:
    """A piecewise-linear, non-decreasing force curve, extrapolated linearly.

    Attributes
    ----------
    x : tuple of float
        Strictly increasing abscissae (deflection [m] or rate [m/s]).
    force : tuple of float
        Forces [N], non-decreasing.
    """

    x: tuple[float, ...]
    force: tuple[float, ...]

    def __call__(self, v: np.ndarray | float) -> np.ndarray:
        """The force [N] at ``v``: linear between rows, the end slopes beyond them."""
        x, f = np.asarray(self.x), np.asarray(self.force)
        v = np.asarray(v, dtype=float)
        j = np.clip(np.searchsorted(x, v, side="right") - 1, 0, x.size - 2)
        slope = (f[j + 1] - f[j]) / (x[j + 1] - x[j])
        return f[j] + slope * (v - x[j])

    @property
    def slopes(self) -> np.ndarray:
        """Slope of every segment [N/m or N·s/m]."""
        return np.diff(self.force) / np.diff(self.x)

    def rows(self) -> list[list[float]]:
        """The table as written in a vehicle file."""
        return [[a, b] for a, b in zip(self.x, self.force, strict=True)]


@dataclass(frozen=True)
class AxleElements:
    """The nonlinear elements of one axle, the same on both sides (each may be absent)."""

    bump_stop: Stop | None = None
    rebound_stop: Stop | None = None
    damper_curve: Curve | None = None
    spring_curve: Curve | None = None
    tyre_lift_off: bool = False

    def to_dict(self) -> dict[str, Any]:
        """The keys as written in the axle's table of a vehicle file (absent ones left out)."""
        out: dict[str, Any] = {}
        for key in ("bump_stop", "rebound_stop"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key).to_dict()
        for key in ("damper_curve", "spring_curve"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key).rows()
        if self.tyre_lift_off:
            out["tyre_lift_off"] = True
        return out


@dataclass(frozen=True)
class SeatElements:
    """The nonlinear elements of one seat."""

    end_stop: Stop | None = None

    def to_dict(self) -> dict[str, Any]:
        """The keys as written in the seat's table of a vehicle file."""
        return {"end_stop": self.end_stop.to_dict()} if self.end_stop is not None else {}


@dataclass(frozen=True)
class NonlinearElements:
    """Every nonlinear element of a vehicle, by axle and seat name (only parts that have some).

    Falsy when there is none: the vehicle is then linear.
    """

    axles: tuple[tuple[str, AxleElements], ...] = ()
    seats: tuple[tuple[str, SeatElements], ...] = ()

    def __bool__(self) -> bool:
        return bool(self.axles or self.seats)

    def axle(self, name: str) -> AxleElements:
        """The elements of axle ``name`` (an empty set if it has none)."""
        return dict(self.axles).get(name, AxleElements())

    def seat(self, name: str) -> SeatElements:
        """The elements of seat ``name`` (an empty set if it has none)."""
        return dict(self.seats).get(name, SeatElements())

    def describe(self) -> list[str]:
        """One plain line per part with elements, e.g. ``"axle front: bump_stop, damper_curve"``."""
        lines = [f"axle {n}: {', '.join(e.to_dict())}" for n, e in self.axles]
        return lines + [f"seat {n}: {', '.join(e.to_dict())}" for n, e in self.seats]


def _number(where: str, value: Any, unit: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{where} = {value!r}: expected a finite number [{unit}]")
    if positive and not value > 0:
        raise ParameterError(f"{where} = {value!r} {unit}: must be positive")
    return float(value)


def _stop(where: str, value: Any) -> Stop:
    if not isinstance(value, Mapping) or set(value) != {"clearance", "stiffness"}:
        raise ParameterError(f"{where} = {value!r}: expected {{ clearance = <m>, stiffness = <N/m> }}")
    return Stop(_number(f"{where}.clearance", value["clearance"], "m", positive=True),
                _number(f"{where}.stiffness", value["stiffness"], "N/m", positive=True))


def _curve(where: str, value: Any, x_unit: str, *, through_zero: bool) -> Curve:
    """A curve from a table of ``[x, force]`` rows, naming ``where`` and the row of any problem."""
    if not isinstance(value, (list, tuple)) or len(value) < 2:
        raise ParameterError(f"{where} = {value!r}: expected a table of two or more rows [[{x_unit}, N], ...]")
    xs, fs = [], []
    for i, row in enumerate(value):
        at = f"{where} row {i}"
        if not isinstance(row, (list, tuple)) or len(row) != 2:
            raise ParameterError(f"{at} = {row!r}: expected a pair [{x_unit}, N]")
        xs.append(_number(f"{at}[0]", row[0], x_unit))
        fs.append(_number(f"{at}[1]", row[1], "N"))
        if i and not xs[i] > xs[i - 1]:
            raise ParameterError(f"{at} = {list(row)!r}: {x_unit} must increase strictly from row to row "
                                 f"(row {i - 1} has {xs[i - 1]!r} {x_unit})")
        if i and fs[i] < fs[i - 1]:
            raise ParameterError(f"{at} = {list(row)!r}: the force must not decrease (row {i - 1} has "
                                 f"{fs[i - 1]!r} N); a passive element's force rises with its {x_unit}")
    curve = Curve(tuple(xs), tuple(fs))
    if through_zero and not (xs[0] <= 0 <= xs[-1] and abs(float(curve(0.0))) <= 1e-9 * max(map(abs, fs))):
        raise ParameterError(f"{where}: the curve must pass through (0, 0) (a damper gives no force at rest); "
                             f"at 0 {x_unit} it gives {float(curve(0.0))!r} N")
    return curve


def axle_elements(where: str, entry: Mapping[str, Any]) -> AxleElements | None:
    """The nonlinear elements among an axle table's keys, or None if it has none.

    Parameters
    ----------
    where : str
        The table, for messages (``"axles[1] (rear)"``).
    entry : Mapping
        The axle's table (only :data:`AXLE_KEYS` are read).

    Raises
    ------
    ParameterError
        Naming ``where``, the key and the row of the first problem.
    """
    if not any(k in entry for k in AXLE_KEYS):
        return None
    lift = entry.get("tyre_lift_off", False)
    if not isinstance(lift, bool):
        raise ParameterError(f"{where}.tyre_lift_off = {lift!r}: expected true or false")
    return AxleElements(
        bump_stop=_stop(f"{where}.bump_stop", entry["bump_stop"]) if "bump_stop" in entry else None,
        rebound_stop=_stop(f"{where}.rebound_stop", entry["rebound_stop"]) if "rebound_stop" in entry else None,
        damper_curve=(_curve(f"{where}.damper_curve", entry["damper_curve"], "m/s", through_zero=True)
                      if "damper_curve" in entry else None),
        spring_curve=(_curve(f"{where}.spring_curve", entry["spring_curve"], "m", through_zero=False)
                      if "spring_curve" in entry else None),
        tyre_lift_off=lift)


def seat_elements(where: str, entry: Mapping[str, Any]) -> SeatElements | None:
    """The nonlinear elements among a seat table's keys, or None if it has none (see :func:`axle_elements`)."""
    if "end_stop" not in entry:
        return None
    return SeatElements(end_stop=_stop(f"{where}.end_stop", entry["end_stop"]))
