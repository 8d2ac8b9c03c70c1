"""The vehicle: a body, two or more axles and any number of seats, read from TOML.

A :class:`Vehicle` is frozen and validated. Positions are in the body frame: x forward,
y to the left, z up, origin at the body's centre of gravity. The vertical displacement
of a body point at (x, y) is ``z + y·φ − x·θ`` (φ roll, θ pitch); an axle heaves and
rolls, so its point at lateral offset y moves ``z_axle + y·φ_axle``. Every value is SI.

File format (the keys are exact)::

    [body]
    mass = 15890.0            # kg, sprung mass without the seat masses below
    roll_inertia = 13000.0    # kg·m², about the x axis through the centre of gravity
    pitch_inertia = 150000.0  # kg·m², about the y axis

    [[axles]]                 # two or more, any order
    name = "front"
    x = 3.61                  # m, forward of the centre of gravity (negative: behind)
    mass = 746.0              # kg
    roll_inertia = 350.0      # kg·m²
    suspension_half_track = 0.70     # m, each side's suspension element at y = ±this
    suspension_stiffness = 175000.0  # N/m, per side
    suspension_damping = 40000.0     # N·s/m, per side
    tyre_half_track = 1.0     # m, each side's tyre (or dual pair) at y = ±this
    tyre_stiffness = 1.0e6    # N/m, per side
    tyre_damping = 150.0      # N·s/m, per side

    [[seats]]                 # zero or more
    name = "driver"
    x = 5.45                  # m, forward of the centre of gravity
    y = 0.65                  # m, left of the centre line
    mass = 100.0              # kg, occupant and seat
    stiffness = 10000.0       # N/m, cushion
    damping = 750.0           # N·s/m, cushion
    # empty_mass = 15.0       # kg, optional: the seat without its occupant

Optional top-level strings ``name`` and ``description`` label the vehicle. Files in the
flat ``[bus]`` format of :class:`~busctrl.BusParameters` are read too (converted).

Seat and axle names become signal and degree-of-freedom names (``z_driver``,
``z_front_axle``, ``road_front_left``), so they are letters and digits, starting with a
letter. Each axle has two wheels, ``<axle>_left`` (y > 0) and ``<axle>_right``.

Parameters are addressed by their path in the file: ``body.mass``,
``axles.rear.suspension_damping``, ``seats.p1.damping`` (:meth:`Vehicle.value`,
:meth:`Vehicle.with_values`); ``seats.*.damping`` matches every seat
(:meth:`Vehicle.expand_path`).
"""

from __future__ import annotations

import dataclasses
import difflib
import fnmatch
import functools
import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

from busctrl.errors import ParameterError

__all__ = [
    "Axle",
    "Body",
    "Seat",
    "Vehicle",
    "Wheel",
    "as_vehicle",
    "example_vehicle",
    "EXAMPLE_VEHICLES",
    "load_vehicle",
    "paper_bus",
]

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9]*$")
_RESERVED = frozenset({"body", "road", "base", "absorber", "all"})
_MAX_FILE_BYTES = 4 * 1024 * 1024

_POSITIVE, _NONNEGATIVE, _FINITE = "positive", "nonnegative", "finite"
_RANGE_TEXT = {
    _POSITIVE: "must be a positive finite number",
    _NONNEGATIVE: "must be a finite number >= 0",
    _FINITE: "must be a finite number",
}

#: Example vehicles shipped with busctrl: name to file in ``busctrl/vehicles``.
EXAMPLE_VEHICLES: Mapping[str, str] = {
    "paper": "paper_bus.toml",
    "intercity-12m": "intercity_12m.toml",
    "coach-3axle": "coach_3axle.toml",
}


def _quantity(unit: str, doc: str, kind: str = _POSITIVE, default: Any = dataclasses.MISSING) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc, "kind": kind})


def _check_value(where: str, value: Any, unit: str, kind: str) -> float:
    if isinstance(value, bool) or (not isinstance(value, (int, float)) and not _is_numpy_real(value)):
        raise ParameterError(f"{where} = {value!r} ({type(value).__name__}): expected a number in {unit}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    ok = math.isfinite(number) and (kind == _FINITE or (kind == _NONNEGATIVE and number >= 0.0)
                                    or (kind == _POSITIVE and number > 0.0))
    if not ok:
        raise ParameterError(f"{where} = {number!r} {unit}: {_RANGE_TEXT[kind]}")
    return number


def _is_numpy_real(value: Any) -> bool:
    try:
        import numpy as np
    except ImportError:  # pragma: no cover - numpy is a dependency
        return False
    return isinstance(value, (np.floating, np.integer))


def _check_name(where: str, name: Any) -> str:
    if not isinstance(name, str) or not _NAME.match(name):
        raise ParameterError(f"{where} = {name!r}: a name is letters and digits, starting with a letter "
                             "(it becomes part of signal names such as z_<seat>)")
    if name.lower() in _RESERVED:
        raise ParameterError(f"{where} = {name!r}: reserved; choose another name (not {sorted(_RESERVED)})")
    return name


class _Part:
    """Mixin for the frozen parts: validate every numeric field from its metadata."""

    def _where(self) -> str:
        return "body"

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            if "unit" not in f.metadata:
                continue
            value = getattr(self, f.name)
            if value is None and f.default is None:
                continue
            where = f"{self._where()}.{f.name}"
            object.__setattr__(self, f.name, _check_value(where, value, f.metadata["unit"], f.metadata["kind"]))

    @classmethod
    def units(cls) -> dict[str, str]:
        """Field name to its SI unit."""
        return {f.name: f.metadata["unit"] for f in dataclasses.fields(cls) if "unit" in f.metadata}  # type: ignore[arg-type]


@dataclass(frozen=True)
class Body(_Part):
    """The sprung body: heave, roll and pitch about its centre of gravity.

    Attributes
    ----------
    mass : float
        Sprung mass without the seat masses [kg].
    roll_inertia : float
        Moment of inertia about the x axis through the centre of gravity [kg·m²].
    pitch_inertia : float
        Moment of inertia about the y axis [kg·m²].
    """

    mass: float = _quantity("kg", "sprung mass without the seats")
    roll_inertia: float = _quantity("kg·m²", "roll inertia about the x axis")
    pitch_inertia: float = _quantity("kg·m²", "pitch inertia about the y axis")


@dataclass(frozen=True)
class Axle(_Part):
    """An axle (beam or equivalent): heave and roll, one suspension and one tyre per side.

    Attributes
    ----------
    name : str
        Unique axle name (``"front"``, ``"drive"``, ``"tag"`` ...).
    x : float
        Position forward of the body's centre of gravity [m] (negative: behind).
    mass : float
        Unsprung mass [kg].
    roll_inertia : float
        Roll inertia [kg·m²].
    suspension_half_track : float
        Each side's suspension element sits at ``y = ±suspension_half_track`` [m].
    suspension_stiffness : float
        Suspension stiffness per side [N/m].
    suspension_damping : float
        Suspension damping per side [N·s/m], >= 0.
    tyre_half_track : float
        Each side's tyre (or dual pair) sits at ``y = ±tyre_half_track`` [m].
    tyre_stiffness : float
        Tyre stiffness per side [N/m].
    tyre_damping : float
        Tyre damping per side [N·s/m], >= 0.
    """

    name: str
    x: float = _quantity("m", "forward of the centre of gravity", _FINITE)
    mass: float = _quantity("kg", "unsprung mass")
    roll_inertia: float = _quantity("kg·m²", "axle roll inertia")
    suspension_half_track: float = _quantity("m", "lateral offset of each suspension element")
    suspension_stiffness: float = _quantity("N/m", "suspension stiffness per side")
    suspension_damping: float = _quantity("N·s/m", "suspension damping per side", _NONNEGATIVE)
    tyre_half_track: float = _quantity("m", "lateral offset of each tyre")
    tyre_stiffness: float = _quantity("N/m", "tyre stiffness per side")
    tyre_damping: float = _quantity("N·s/m", "tyre damping per side", _NONNEGATIVE)

    def _where(self) -> str:
        return f"axle {self.name!r}"

    def __post_init__(self) -> None:
        _check_name(f"{self._where()}.name", self.name)
        super().__post_init__()

    @property
    def wheels(self) -> tuple[Wheel, Wheel]:
        """The left and right wheel of this axle."""
        return (Wheel(f"{self.name}_left", self.name, "left", self.x, self.tyre_half_track),
                Wheel(f"{self.name}_right", self.name, "right", self.x, -self.tyre_half_track))


@dataclass(frozen=True)
class Seat(_Part):
    """A seat: occupant and seat mass on a cushion at a body point.

    Attributes
    ----------
    name : str
        Unique seat name (``"driver"``, ``"p1"``, ``"r3c"`` ...).
    x, y : float
        Position of the seat's body point, forward and left of the centre of gravity [m].
    mass : float
        Occupant and seat [kg].
    stiffness : float
        Cushion stiffness [N/m].
    damping : float
        Cushion damping [N·s/m], >= 0.
    empty_mass : float or None
        The seat without its occupant [kg], ``0 < empty_mass <= mass``; ``None`` if not given
        (the seat keeps its mass in the ``"empty"`` load case).
    """

    name: str
    x: float = _quantity("m", "forward of the centre of gravity", _FINITE)
    y: float = _quantity("m", "left of the centre line", _FINITE)
    mass: float = _quantity("kg", "occupant and seat")
    stiffness: float = _quantity("N/m", "cushion stiffness")
    damping: float = _quantity("N·s/m", "cushion damping", _NONNEGATIVE)
    empty_mass: float | None = _quantity("kg", "the seat without its occupant", default=None)

    def _where(self) -> str:
        return f"seat {self.name!r}"

    def __post_init__(self) -> None:
        _check_name(f"{self._where()}.name", self.name)
        super().__post_init__()
        if self.empty_mass is not None and self.empty_mass > self.mass:
            raise ParameterError(f"{self._where()}.empty_mass = {self.empty_mass!r} kg: must not exceed "
                                 f"mass = {self.mass!r} kg (the seat with its occupant)")


@dataclass(frozen=True)
class Wheel:
    """One wheel (a tyre, or a dual pair, on one side of an axle).

    Attributes
    ----------
    name : str
        ``<axle>_left`` or ``<axle>_right``.
    axle : str
        Axle name.
    side : {"left", "right"}
        Which road track it runs on.
    x, y : float
        Tyre position forward and left of the centre of gravity [m].
    """

    name: str
    axle: str
    side: str
    x: float
    y: float


_PART_TYPES: dict[str, type] = {"body": Body, "axles": Axle, "seats": Seat}


@dataclass(frozen=True)
class Vehicle:
    """A bus or coach: body, two or more axles, any number of seats (SI units).

    Build one from a file with :func:`load_vehicle`, or take :func:`paper_bus` or an
    :func:`example_vehicle`. Instances are immutable; :meth:`with_values` derives a
    validated copy with some parameters changed.

    Attributes
    ----------
    body : Body
    axles : tuple of Axle
        In file order; their wheels are ``<axle>_left``, ``<axle>_right``.
    seats : tuple of Seat
    name : str
        A label for plots and reports.
    description : str

    Examples
    --------
    >>> from busctrl import paper_bus
    >>> bus = paper_bus()
    >>> bus.seat_names, bus.axle_names
    (('driver', 'p1', 'p2'), ('front', 'rear'))
    >>> round(bus.wheelbase, 2)
    5.65
    >>> bus.with_values({"seats.p1.damping": 300.0}).seat("p1").damping
    300.0
    """

    body: Body
    axles: tuple[Axle, ...]
    seats: tuple[Seat, ...] = ()
    name: str = "vehicle"
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.body, Body):
            raise ParameterError(f"body = {self.body!r}: expected a busctrl.model.vehicle.Body")
        object.__setattr__(self, "axles", tuple(self.axles))
        object.__setattr__(self, "seats", tuple(self.seats))
        for kind, parts, cls in (("axles", self.axles, Axle), ("seats", self.seats, Seat)):
            for i, part in enumerate(parts):
                if not isinstance(part, cls):
                    raise ParameterError(f"{kind}[{i}] = {part!r}: expected a busctrl.model.vehicle.{cls.__name__}")
        if len(self.axles) < 2:
            raise ParameterError(f"axles: {len(self.axles)} given; a vehicle needs two or more axles "
                                 "(pitch and heave are otherwise not held)")
        for kind, parts in (("axles", self.axles), ("seats", self.seats)):
            seen: dict[str, int] = {}
            for i, part in enumerate(parts):
                if part.name in seen:
                    raise ParameterError(f"{kind}[{i}].name = {part.name!r}: the same name as "
                                         f"{kind}[{seen[part.name]}]; names must be unique")
                seen[part.name] = i
        xs: dict[float, str] = {}
        for i, axle in enumerate(self.axles):
            if axle.x in xs:
                raise ParameterError(f"axles[{i}] ({axle.name}).x = {axle.x!r} m: the same position as axle "
                                     f"{xs[axle.x]!r}; axles need distinct positions")
            xs[axle.x] = axle.name
        points: dict[tuple[float, float], str] = {}
        for i, seat in enumerate(self.seats):
            if (seat.x, seat.y) in points:
                raise ParameterError(f"seats[{i}] ({seat.name}).x, y = ({seat.x!r}, {seat.y!r}) m: the same body "
                                     f"point as seat {points[(seat.x, seat.y)]!r}; seats need distinct positions")
            points[(seat.x, seat.y)] = seat.name

    # --- names and geometry ------------------------------------------------------------
    @property
    def seat_names(self) -> tuple[str, ...]:
        """Seat names, in file order."""
        return tuple(s.name for s in self.seats)

    @property
    def axle_names(self) -> tuple[str, ...]:
        """Axle names, in file order."""
        return tuple(a.name for a in self.axles)

    @property
    def wheels(self) -> tuple[Wheel, ...]:
        """Every wheel: per axle in file order, left then right."""
        return tuple(w for a in self.axles for w in a.wheels)

    @property
    def wheel_names(self) -> tuple[str, ...]:
        """Names of :attr:`wheels`."""
        return tuple(w.name for w in self.wheels)

    @property
    def wheelbase(self) -> float:
        """Distance from the front-most to the rear-most axle [m]."""
        xs = [a.x for a in self.axles]
        return max(xs) - min(xs)

    @property
    def front_axle_x(self) -> float:
        """Position of the front-most axle [m]: the road reaches it first."""
        return max(a.x for a in self.axles)

    def wheel_delays(self, speed: float) -> dict[str, float]:
        """Time after the front-most axle at which each wheel meets a road point [s].

        Parameters
        ----------
        speed : float
            Forward speed [m/s], > 0.
        """
        v = _check_value("speed", speed, "m/s", _POSITIVE)
        return {w.name: (self.front_axle_x - w.x) / v for w in self.wheels}

    def seat(self, name: str) -> Seat:
        """The seat called ``name``."""
        for s in self.seats:
            if s.name == name:
                return s
        raise ParameterError(f"seat = {name!r}: not a seat of {self.name!r}; seats: {list(self.seat_names)}")

    def axle(self, name: str) -> Axle:
        """The axle called ``name``."""
        for a in self.axles:
            if a.name == name:
                return a
        raise ParameterError(f"axle = {name!r}: not an axle of {self.name!r}; axles: {list(self.axle_names)}")

    def check_seats(self, seats: str | Iterable[str] | None, *, what: str = "seats") -> tuple[str, ...]:
        """Validate seat names (``None``: all seats) and return them in vehicle order.

        Raises
        ------
        ParameterError
            Naming each unknown seat and listing the vehicle's seats.
        """
        if seats is None:
            return self.seat_names
        names = [seats] if isinstance(seats, str) else list(seats)
        unknown = [s for s in names if s not in self.seat_names]
        if unknown:
            raise ParameterError(f"{what} = {unknown if len(unknown) > 1 else unknown[0]!r}: not a seat of "
                                 f"{self.name!r}; seats: {list(self.seat_names)}")
        wanted = set(names)
        return tuple(s for s in self.seat_names if s in wanted)

    def check_absorbers(self, absorbers: Mapping[str, Any] | None) -> dict[str, Any]:
        """Validate absorbers (seat name to :class:`~busctrl.Absorber`), in seat order; ``None``: none."""
        from busctrl.model.parameters import Absorber

        if absorbers is None:
            return {}
        if not isinstance(absorbers, Mapping):
            raise ParameterError(f"absorbers = {absorbers!r}: expected a mapping of seat name to Absorber, or None")
        for seat, absorber in absorbers.items():
            if seat not in self.seat_names:
                raise ParameterError(f"absorbers[{seat!r}]: not a seat of {self.name!r}; "
                                     f"seats: {list(self.seat_names)}")
            if not isinstance(absorber, Absorber):
                raise ParameterError(f"absorbers[{seat!r}] = {absorber!r}: expected an Absorber")
        return {s: absorbers[s] for s in self.seat_names if s in absorbers}

    # --- derived vehicles ------------------------------------------------------------------
    def without_suspension_damping(self) -> Vehicle:
        """Every suspension damper set to zero (the paper's "undamped model"); seats and tyres keep theirs."""
        return dataclasses.replace(self, axles=tuple(dataclasses.replace(a, suspension_damping=0.0)
                                                    for a in self.axles))

    def with_load(self, load: str) -> Vehicle:
        """The vehicle in a load case.

        Parameters
        ----------
        load : {"full", "empty"}
            ``"full"``: as written. ``"empty"``: every seat that has an ``empty_mass``
            takes it as its mass; the others (the driver's) keep theirs.
        """
        if load == "full":
            return self
        if load != "empty":
            raise ParameterError(f"load = {load!r}: expected 'full' or 'empty'")
        return dataclasses.replace(self, seats=tuple(
            dataclasses.replace(s, mass=s.empty_mass) if s.empty_mass is not None else s for s in self.seats))

    def parameter_paths(self) -> tuple[str, ...]:
        """Every numeric parameter's path, e.g. ``"axles.rear.suspension_damping"``."""
        paths = [f"body.{k}" for k in Body.units()]
        for kind, parts in (("axles", self.axles), ("seats", self.seats)):
            for part in parts:
                paths += [f"{kind}.{part.name}.{k}" for k in type(part).units()
                          if getattr(part, k) is not None]
        return tuple(paths)

    def expand_path(self, pattern: str) -> tuple[str, ...]:
        """Paths matching ``pattern`` (``*`` matches one name: ``seats.*.damping``).

        Raises
        ------
        ParameterError
            If nothing matches, with the closest valid paths.
        """
        if not isinstance(pattern, str):
            raise ParameterError(f"parameter path = {pattern!r}: expected a string such as 'body.mass'")
        paths = self.parameter_paths()
        matches = tuple(p for p in paths if fnmatch.fnmatchcase(p, pattern)) if "*" in pattern else (
            (pattern,) if pattern in paths else ())
        if not matches:
            close = difflib.get_close_matches(pattern, paths, n=3)
            hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else (
                "; paths look like 'body.mass', 'axles.<axle>.suspension_damping', 'seats.<seat>.damping'")
            raise ParameterError(f"parameter path {pattern!r} names no parameter of {self.name!r}{hint}")
        return matches

    def _locate(self, path: str) -> tuple[str, int | None, str]:
        if path not in self.parameter_paths():
            self.expand_path(path)  # raises with a hint
        kind, *rest = path.split(".")
        if kind == "body":
            return kind, None, rest[0]
        names = self.axle_names if kind == "axles" else self.seat_names
        return kind, names.index(rest[0]), rest[1]

    def value(self, path: str) -> float:
        """The value of the parameter at ``path`` [SI]."""
        kind, i, key = self._locate(path)
        part = self.body if i is None else getattr(self, kind)[i]
        return float(getattr(part, key))

    def unit(self, path: str) -> str:
        """The SI unit of the parameter at ``path``."""
        kind, i, key = self._locate(path)
        part = self.body if i is None else getattr(self, kind)[i]
        return type(part).units()[key]

    def with_values(self, values: Mapping[str, float]) -> Vehicle:
        """A validated copy with the parameters at the given paths changed.

        Raises
        ------
        ParameterError
            For an unknown path or an invalid value (naming the path, value and unit).
        """
        body, axles, seats = self.body, list(self.axles), list(self.seats)
        for path, v in values.items():
            kind, i, key = self._locate(path)
            try:
                if kind == "body":
                    body = dataclasses.replace(body, **{key: v})
                elif kind == "axles":
                    axles[i] = dataclasses.replace(axles[i], **{key: v})  # type: ignore[index]
                else:
                    seats[i] = dataclasses.replace(seats[i], **{key: v})  # type: ignore[index]
            except ParameterError as exc:
                raise ParameterError(f"{path}: {exc}") from None
        return dataclasses.replace(self, body=body, axles=tuple(axles), seats=tuple(seats))

    # --- TOML -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The vehicle as the nested dict of its TOML file."""
        def part(p: Any) -> dict[str, Any]:
            return {f.name: getattr(p, f.name) for f in dataclasses.fields(p)
                    if getattr(p, f.name) is not None}
        out: dict[str, Any] = {"name": self.name}
        if self.description:
            out["description"] = self.description
        out["body"] = part(self.body)
        out["axles"] = [part(a) for a in self.axles]
        out["seats"] = [part(s) for s in self.seats]
        return out

    def to_toml(self, path: str | os.PathLike[str]) -> None:
        """Write the vehicle as TOML (the format of :func:`load_vehicle`), atomically."""
        from busctrl.model.parameters import _write_atomic

        def fmt(v: Any) -> str:
            return f'"{_escape(v)}"' if isinstance(v, str) else repr(float(v))

        lines = ["# busctrl vehicle, SI units (m, kg, kg·m², N/m, N·s/m)", f"name = {fmt(self.name)}"]
        if self.description:
            lines.append(f"description = {fmt(self.description)}")
        lines += ["", "[body]"]
        lines += [f"{k} = {fmt(getattr(self.body, k))}  # {u}" for k, u in Body.units().items()]
        for table, parts in (("axles", self.axles), ("seats", self.seats)):
            for p in parts:
                lines += ["", f"[[{table}]]", f"name = {fmt(p.name)}"]
                lines += [f"{k} = {fmt(getattr(p, k))}  # {u}" for k, u in type(p).units().items()
                          if getattr(p, k) is not None]
        _write_atomic(path, "\n".join(lines) + "\n")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str = "vehicle") -> Vehicle:
        """Build a vehicle from the nested dict of a TOML file (see the module notes).

        Raises
        ------
        ParameterError
            Naming the table, entry and key of the first problem, e.g.
            ``seats[3] (r1c).mass = -5.0 kg: must be a positive finite number``.
        """
        if not isinstance(data, Mapping):
            raise ParameterError(f"{source}: expected a table with [body], [[axles]] and [[seats]]")
        allowed = {"name", "description", "body", "axles", "seats"}
        _refuse_unknown(source, "", data, allowed)
        if "body" not in data:
            raise ParameterError(f"{source}: no [body] table (a vehicle file holds [body], two or more [[axles]] "
                                 "and any number of [[seats]])")
        if "axles" not in data:
            raise ParameterError(f"{source}: no [[axles]] entries; a vehicle needs two or more")
        label = {}
        for key in ("name", "description"):
            if key in data:
                if not isinstance(data[key], str):
                    raise ParameterError(f"{source}: {key} = {data[key]!r}: expected a string")
                label[key] = data[key]
        body = _make_part(Body, data["body"], "body")
        parts: dict[str, list[Any]] = {}
        for kind in ("axles", "seats"):
            entries = data.get(kind, [])
            if not isinstance(entries, list):
                raise ParameterError(f"{kind} = {entries!r}: expected an array of tables ([[{kind}]])")
            made = []
            for i, entry in enumerate(entries):
                where = f"{kind}[{i}]"
                if isinstance(entry, Mapping) and isinstance(entry.get("name"), str):
                    where += f" ({entry['name']})"
                made.append(_make_part(_PART_TYPES[kind], entry, where))
            parts[kind] = made
        try:
            return cls(body=body, axles=tuple(parts["axles"]), seats=tuple(parts["seats"]),
                       name=label.get("name", "vehicle"), description=label.get("description", ""))
        except ParameterError as exc:
            raise ParameterError(f"{exc}") from None

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Vehicle:
        """Read a vehicle file (or a flat ``[bus]`` parameter file, converted); see :func:`load_vehicle`."""
        return load_vehicle(path)

    @classmethod
    def from_bus_parameters(cls, params: Any) -> Vehicle:
        """The vehicle described by a :class:`~busctrl.BusParameters` (two axles, seats driver, p1, p2)."""
        from busctrl.model.parameters import BusParameters

        if not isinstance(params, BusParameters):
            raise ParameterError(f"params = {params!r}: expected a BusParameters instance")
        p = params
        axles = []
        for axle, x in (("front", p.front_axle_distance), ("rear", -p.rear_axle_distance)):
            axles.append(Axle(
                name=axle, x=x, mass=getattr(p, f"{axle}_axle_mass"),
                roll_inertia=getattr(p, f"{axle}_axle_roll_inertia"),
                **{k: getattr(p, f"{axle}_{k}") for k in ("suspension_half_track", "suspension_stiffness",
                                                          "suspension_damping", "tyre_half_track",
                                                          "tyre_stiffness", "tyre_damping")}))
        seats = [Seat(name=s, **p.seat(s)._asdict()) for s in ("driver", "p1", "p2")]
        return cls(body=Body(p.body_mass, p.body_roll_inertia, p.body_pitch_inertia), axles=tuple(axles),
                   seats=tuple(seats), name="paper bus",
                   description="The 10-DOF intercity bus of the paper (Sekulić et al.)")


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")


def _refuse_unknown(source: str, where: str, table: Mapping[str, Any], allowed: Iterable[str]) -> None:
    allowed = list(allowed)
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; valid keys: {sorted(allowed)}"
            at = f"{where}.{key}" if where else str(key)
            raise ParameterError(f"{at}: unknown key in {source}{hint}")


def _make_part(cls: type, entry: Any, where: str) -> Any:
    """Validate one table of a vehicle file, naming ``where`` in every message, then build the part."""
    if not isinstance(entry, Mapping):
        raise ParameterError(f"{where} = {entry!r}: expected a table of keys")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    _refuse_unknown("the vehicle file", where, entry, fields)
    missing = [n for n, f in fields.items() if f.default is dataclasses.MISSING and n not in entry]
    if missing:
        units = cls.units()
        listing = ", ".join(f"{n} [{units[n]}]" if n in units else n for n in missing)
        raise ParameterError(f"{where}: missing key(s) {listing}")
    values = dict(entry)
    for key, value in entry.items():
        meta = fields[key].metadata
        if key == "name":
            _check_name(f"{where}.name", value)
        elif "unit" in meta:
            values[key] = _check_value(f"{where}.{key}", value, meta["unit"], meta["kind"])
    try:
        return cls(**values)
    except ParameterError as exc:  # relations between keys (empty_mass <= mass)
        text = str(exc)
        if cls is not Body:
            text = re.sub(r"^(seat|axle) '[^']*'", where, text)
        raise ParameterError(text) from None


def _read_toml_file(path: str | os.PathLike[str]) -> dict[str, Any]:
    from busctrl.model.parameters import _read_toml

    try:
        size = os.stat(path).st_size
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such vehicle file") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read ({exc.strerror})") from None
    if size > _MAX_FILE_BYTES:
        raise ParameterError(f"{path}: {size} bytes; a vehicle file is at most {_MAX_FILE_BYTES} bytes")
    return _read_toml(path)


def load_vehicle(path: str | os.PathLike[str]) -> Vehicle:
    """Read a vehicle from a TOML file.

    The file holds ``[body]``, two or more ``[[axles]]`` and any number of ``[[seats]]``
    (see :mod:`busctrl.model.vehicle`); a flat parameter file of :class:`~busctrl.BusParameters`
    (a ``[bus]`` table, or its keys at top level) is converted.

    Raises
    ------
    ParameterError
        If the file is missing, empty, not TOML, or holds an unknown key, a missing key,
        a wrong type or an invalid value: the message names the file, table, entry and key.
    """
    from busctrl.model.parameters import BusParameters

    data = _read_toml_file(path)
    if not data:
        raise ParameterError(f"{path}: the file is empty; a vehicle file holds [body], [[axles]] and [[seats]]")
    legacy = {f.name for f in dataclasses.fields(BusParameters)}
    if "bus" in data or (data and set(data) <= legacy):
        try:
            return Vehicle.from_bus_parameters(BusParameters.from_toml(path))
        except ParameterError as exc:
            raise ParameterError(f"{exc}") from None
    try:
        vehicle = Vehicle.from_dict(data, source=str(path))
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None
    return vehicle


@functools.cache
def example_vehicle(name: str = "paper") -> Vehicle:
    """A vehicle shipped with busctrl.

    Parameters
    ----------
    name : {"paper", "intercity-12m", "coach-3axle"}
        ``"paper"``: the paper's bus (two axles, seats driver, p1, p2).
        ``"intercity-12m"``: an illustrative 12 m two-axle intercity bus with 45 passenger
        seats and the driver's. ``"coach-3axle"``: an illustrative 14 m three-axle coach
        (steer, drive and tag axle) with 53 passenger seats and the driver's. Both
        illustrative vehicles are derived from the paper's bus (same axles, suspensions,
        tyres and seats; body mass and inertias reduced by the seated load), not measured.
    """
    if name not in EXAMPLE_VEHICLES:
        raise ParameterError(f"vehicle = {name!r}: expected one of {list(EXAMPLE_VEHICLES)} or a vehicle file")
    with resources.as_file(resources.files("busctrl.vehicles") / EXAMPLE_VEHICLES[name]) as path:
        return load_vehicle(path)


def paper_bus() -> Vehicle:
    """The paper's bus: the default vehicle (see :func:`example_vehicle`)."""
    return example_vehicle("paper")


def as_vehicle(vehicle: Any = None, *, name: str = "vehicle") -> Vehicle:
    """A :class:`Vehicle` from ``None`` (the paper's bus), a vehicle, a BusParameters, or a file path.

    Raises
    ------
    ParameterError
        For anything else.
    """
    from busctrl.model.parameters import BusParameters

    if vehicle is None:
        return paper_bus()
    if isinstance(vehicle, Vehicle):
        return vehicle
    if isinstance(vehicle, BusParameters):
        return Vehicle.from_bus_parameters(vehicle)
    if isinstance(vehicle, (str, os.PathLike)):
        if isinstance(vehicle, str) and vehicle in EXAMPLE_VEHICLES:
            return example_vehicle(vehicle)
        return load_vehicle(vehicle)
    raise ParameterError(f"{name} = {vehicle!r}: expected a busctrl.Vehicle, a BusParameters, a vehicle file "
                         f"path or one of {list(EXAMPLE_VEHICLES)}")
