"""Physical parameters of the bus and of the seat absorbers.

All values are SI (kg, kg·m², N/m, N·s/m, m). The defaults are the paper's Tables 1-3
as documented on the *Model* page: the per-side equivalent stiffness and damping that the
vertical model uses, not Table 3's single-element values.

Positions are in the body frame: x forward, y to the left, z up, origin at the body's
centre of gravity. Seat positions are signed coordinates; axle and half-track distances
are positive lengths.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, NamedTuple

from busctrl.errors import ParameterError

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = [
    "SEAT_NAMES",
    "Absorber",
    "BusParameters",
    "PAPER_ABSORBERS",
    "Seat",
    "load_absorbers",
    "save_absorbers",
]

#: Names of the three instrumented seats, front to rear of the paper's Fig. 1.
SEAT_NAMES: tuple[str, ...] = ("driver", "p1", "p2")

_POSITIVE = "positive"  # strictly positive finite number
_NONNEGATIVE = "nonnegative"  # finite number >= 0
_FINITE = "finite"  # any finite number (signed coordinates)

_RANGE_TEXT = {
    _POSITIVE: "must be a positive finite number",
    _NONNEGATIVE: "must be a finite number >= 0",
    _FINITE: "must be a finite number",
}


def _param(default: float, unit: str, symbol: str, doc: str, kind: str = _POSITIVE) -> Any:
    return field(default=default, metadata={"unit": unit, "symbol": symbol, "doc": doc, "kind": kind})


def _check_number(name: str, value: Any, unit: str, kind: str) -> float:
    """Return ``value`` as a float or raise :class:`ParameterError` naming ``name``."""
    if isinstance(value, bool) or not (isinstance(value, (int, float)) or _is_numpy_real(value)):
        raise ParameterError(
            f"{name} = {value!r} ({type(value).__name__}): expected a number in {unit}"
        )
    try:
        value = float(value)
    except OverflowError:  # an integer beyond the float range (e.g. 340 digits)
        raise ParameterError(f"{name} = {str(value)[:12]}... ({len(str(value))} digits) {unit}: "
                             f"{_RANGE_TEXT[kind]}") from None
    ok = math.isfinite(value) and (
        kind == _FINITE or (kind == _NONNEGATIVE and value >= 0.0) or (kind == _POSITIVE and value > 0.0)
    )
    if not ok:
        raise ParameterError(f"{name} = {value!r} {unit}: {_RANGE_TEXT[kind]}")
    return value


def _is_numpy_real(value: Any) -> bool:
    """A numpy real scalar (``np.float32(1e3)``, ``np.int64(5)``) counts as a number."""
    import numpy as np

    return isinstance(value, (np.floating, np.integer))


class _Validated:
    """Mixin: validate and normalise every field from its metadata."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = _check_number(f.name, getattr(self, f.name), f.metadata["unit"], f.metadata["kind"])
            object.__setattr__(self, f.name, value)

    def replace(self, **changes: float) -> Any:
        """Return a validated copy with some fields changed.

        Raises
        ------
        ParameterError
            If a name is not a field, or a new value is invalid.
        """
        names = {f.name for f in dataclasses.fields(self)}  # type: ignore[arg-type]
        unknown = sorted(set(changes) - names)
        if unknown:
            raise ParameterError(
                f"unknown {type(self).__name__} parameter(s) {unknown}; valid names: {sorted(names)}"
            )
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    def as_dict(self) -> dict[str, float]:
        """Field name to value, in SI units."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]

    @classmethod
    def units(cls) -> dict[str, str]:
        """Field name to its SI unit."""
        return {f.name: f.metadata["unit"] for f in dataclasses.fields(cls)}  # type: ignore[arg-type]


class Seat(NamedTuple):
    """One seat's properties, a read-only view returned by :meth:`BusParameters.seat`."""

    mass: float
    """Mass of occupant and seat [kg]."""
    stiffness: float
    """Seat cushion stiffness [N/m]."""
    damping: float
    """Seat cushion damping [N·s/m]."""
    x: float
    """Longitudinal position of the seat's body point, forward positive [m]."""
    y: float
    """Lateral position of the seat's body point, left positive [m]."""


@dataclass(frozen=True)
class BusParameters(_Validated):
    """Parameters of the paper's 10-DOF intercity bus (Sekulić et al.), SI units.

    Every field is a float; its unit is given below and in ``BusParameters.units()``.
    Instances are immutable: derive a modified copy with :meth:`replace`. Invalid
    values raise :class:`~busctrl.ParameterError` naming the field, value and unit.

    Attributes
    ----------
    body_mass : float
        Sprung mass of the fully loaded bus, ``m`` [kg].
    body_roll_inertia : float
        Body moment of inertia about the x axis, ``J_x`` [kg·m²].
    body_pitch_inertia : float
        Body moment of inertia about the y axis, ``J_y`` [kg·m²].
    front_axle_mass, rear_axle_mass : float
        Axle masses ``m_pm``, ``m_zm`` [kg].
    front_axle_roll_inertia, rear_axle_roll_inertia : float
        Axle roll inertias ``J_x1``, ``J_x2`` [kg·m²].
    front_axle_distance : float
        Distance from the body's centre of gravity forward to the front axle, ``a`` [m].
    rear_axle_distance : float
        Distance from the body's centre of gravity back to the rear axle, ``b`` [m].
    front_suspension_half_track, rear_suspension_half_track : float
        Lateral offset of each side's suspension element, ``e1``, ``e2`` [m].
    front_tyre_half_track, rear_tyre_half_track : float
        Lateral offset of each side's tyre (rear: the dual pair), ``f1``, ``f2`` [m].
    front_suspension_stiffness, rear_suspension_stiffness : float
        Suspension stiffness per side, ``c_p``, ``c_z`` [N/m].
    front_suspension_damping, rear_suspension_damping : float
        Suspension damping per side, ``b_p``, ``b_z`` [N·s/m].
    front_tyre_stiffness, rear_tyre_stiffness : float
        Tyre stiffness per side (rear: the dual pair), ``c_pp``, ``c_zp`` [N/m].
    front_tyre_damping, rear_tyre_damping : float
        Tyre damping per side, ``b_pp``, ``b_zp`` [N·s/m].
    driver_seat_mass, p1_seat_mass, p2_seat_mass : float
        Occupant plus seat mass, ``m_v``, ``m_p1``, ``m_p2`` [kg].
    driver_seat_stiffness, p1_seat_stiffness, p2_seat_stiffness : float
        Seat cushion stiffness ``c_sv``, ``c_sp1``, ``c_sp2`` [N/m].
    driver_seat_damping, p1_seat_damping, p2_seat_damping : float
        Seat cushion damping ``b_sv``, ``b_sp1``, ``b_sp2`` [N·s/m].
    driver_seat_x, p1_seat_x, p2_seat_x : float
        Signed longitudinal position of the seat's body point: ``+s2``, ``+s4``,
        ``-s6`` [m].
    driver_seat_y, p1_seat_y, p2_seat_y : float
        Signed lateral position of the seat's body point: ``+s1``, ``-s3``,
        ``+s5`` [m].

    Examples
    --------
    >>> from busctrl import BusParameters
    >>> p = BusParameters()
    >>> round(p.wheelbase, 2)
    5.65
    >>> soft = p.replace(driver_seat_stiffness=8000.0)
    >>> soft.seat("driver").stiffness
    8000.0
    """

    body_mass: float = _param(15890.0, "kg", "m", "sprung mass of the loaded bus")
    body_roll_inertia: float = _param(13000.0, "kg·m²", "J_x", "body roll inertia")
    body_pitch_inertia: float = _param(150000.0, "kg·m²", "J_y", "body pitch inertia")
    front_axle_mass: float = _param(746.0, "kg", "m_pm", "front axle mass")
    front_axle_roll_inertia: float = _param(350.0, "kg·m²", "J_x1", "front axle roll inertia")
    rear_axle_mass: float = _param(1355.0, "kg", "m_zm", "rear axle mass")
    rear_axle_roll_inertia: float = _param(620.0, "kg·m²", "J_x2", "rear axle roll inertia")

    front_axle_distance: float = _param(3.61, "m", "a", "CG to front axle")
    rear_axle_distance: float = _param(2.04, "m", "b", "CG to rear axle")
    front_suspension_half_track: float = _param(0.70, "m", "e1", "front suspension lateral offset")
    rear_suspension_half_track: float = _param(0.80, "m", "e2", "rear suspension lateral offset")
    front_tyre_half_track: float = _param(1.0, "m", "f1", "front tyre lateral offset")
    rear_tyre_half_track: float = _param(1.0, "m", "f2", "rear tyre lateral offset")

    front_suspension_stiffness: float = _param(175000.0, "N/m", "c_p", "front suspension, per side")
    front_suspension_damping: float = _param(40000.0, "N·s/m", "b_p", "front damper, per side", _NONNEGATIVE)
    rear_suspension_stiffness: float = _param(408650.0, "N/m", "c_z", "rear suspension, per side")
    rear_suspension_damping: float = _param(45973.0, "N·s/m", "b_z", "rear damper, per side", _NONNEGATIVE)
    front_tyre_stiffness: float = _param(1.0e6, "N/m", "c_pp", "front tyre, per side")
    front_tyre_damping: float = _param(150.0, "N·s/m", "b_pp", "front tyre, per side", _NONNEGATIVE)
    rear_tyre_stiffness: float = _param(2.0e6, "N/m", "c_zp", "rear dual tyres, per side")
    rear_tyre_damping: float = _param(300.0, "N·s/m", "b_zp", "rear dual tyres, per side", _NONNEGATIVE)

    driver_seat_mass: float = _param(100.0, "kg", "m_v", "driver and seat")
    driver_seat_stiffness: float = _param(10000.0, "N/m", "c_sv", "driver seat suspension")
    driver_seat_damping: float = _param(750.0, "N·s/m", "b_sv", "driver seat damper", _NONNEGATIVE)
    driver_seat_x: float = _param(5.45, "m", "+s2", "driver seat, forward of CG", _FINITE)
    driver_seat_y: float = _param(0.65, "m", "+s1", "driver seat, left of centre line", _FINITE)
    p1_seat_mass: float = _param(90.0, "kg", "m_p1", "passenger 1 and seat")
    p1_seat_stiffness: float = _param(40000.0, "N/m", "c_sp1", "passenger 1 seat")
    p1_seat_damping: float = _param(220.0, "N·s/m", "b_sp1", "passenger 1 seat", _NONNEGATIVE)
    p1_seat_x: float = _param(0.50, "m", "+s4", "passenger 1 seat, forward of CG", _FINITE)
    p1_seat_y: float = _param(-0.80, "m", "-s3", "passenger 1 seat, right of centre line", _FINITE)
    p2_seat_mass: float = _param(90.0, "kg", "m_p2", "passenger 2 and seat")
    p2_seat_stiffness: float = _param(40000.0, "N/m", "c_sp2", "passenger 2 seat")
    p2_seat_damping: float = _param(220.0, "N·s/m", "b_sp2", "passenger 2 seat", _NONNEGATIVE)
    p2_seat_x: float = _param(-4.20, "m", "-s6", "passenger 2 seat, behind CG", _FINITE)
    p2_seat_y: float = _param(0.40, "m", "+s5", "passenger 2 seat, left of centre line", _FINITE)

    def __post_init__(self) -> None:
        super().__post_init__()
        positions = {name: (self.seat(name).x, self.seat(name).y) for name in SEAT_NAMES}
        seen: dict[tuple[float, float], str] = {}
        for name, xy in positions.items():
            if xy in seen:
                raise ParameterError(
                    f"{name}_seat_x, {name}_seat_y = {xy} m: the {name} seat stands at the same "
                    f"body point as the {seen[xy]} seat; seats need distinct positions"
                )
            seen[xy] = name

    # --- derived quantities ---------------------------------------------------------
    @property
    def wheelbase(self) -> float:
        """Wheelbase ``l = a + b`` [m]."""
        return self.front_axle_distance + self.rear_axle_distance

    def seat(self, name: str) -> Seat:
        """Return the properties of seat ``name`` (``"driver"``, ``"p1"`` or ``"p2"``)."""
        check_seat_name(name)
        return Seat(*(getattr(self, f"{name}_seat_{attr}") for attr in Seat._fields))

    @classmethod
    def from_vehicle(cls, vehicle: Any) -> BusParameters:
        """The flat parameters of a vehicle laid out as the paper's bus.

        Raises
        ------
        ParameterError
            Unless the vehicle has exactly the axles ``front`` (ahead of the centre of gravity)
            and ``rear`` (behind it) and the seats ``driver``, ``p1`` and ``p2``.
        """
        from busctrl.model.vehicle import as_vehicle

        v = as_vehicle(vehicle)
        if (set(v.axle_names) != {"front", "rear"} or set(v.seat_names) != set(SEAT_NAMES)
                or not v.axle("front").x > 0 > v.axle("rear").x):
            raise ParameterError(f"vehicle {v.name!r}: the paper's report needs the paper's layout (axles front "
                                 "ahead of and rear behind the centre of gravity, seats driver, p1 and p2); it has "
                                 f"axles {list(v.axle_names)} and {len(v.seats)} seats")
        values: dict[str, float] = {"body_mass": v.body.mass, "body_roll_inertia": v.body.roll_inertia,
                                    "body_pitch_inertia": v.body.pitch_inertia}
        for name in ("front", "rear"):
            a = v.axle(name)
            values[f"{name}_axle_mass"] = a.mass
            values[f"{name}_axle_roll_inertia"] = a.roll_inertia
            values[f"{name}_axle_distance"] = abs(a.x)
            for key in ("suspension_half_track", "suspension_stiffness", "suspension_damping", "tyre_half_track",
                        "tyre_stiffness", "tyre_damping"):
                values[f"{name}_{key}"] = getattr(a, key)
        for name in SEAT_NAMES:
            s = v.seat(name)
            for key in ("mass", "stiffness", "damping", "x", "y"):
                values[f"{name}_seat_{key}"] = getattr(s, key)
        return cls(**values)

    def to_vehicle(self) -> Any:
        """The same bus as a :class:`~busctrl.Vehicle` (two axles, seats driver, p1, p2)."""
        from busctrl.model.vehicle import Vehicle

        return Vehicle.from_bus_parameters(self)

    def without_suspension_damping(self) -> BusParameters:
        """The paper's "undamped model": the four suspension dampers set to zero.

        Seat and tyre damping are kept, as in the paper's Figs 6, 8, 9 and 10.
        """
        return self.replace(front_suspension_damping=0.0, rear_suspension_damping=0.0)

    # --- TOML -----------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> BusParameters:
        """Read parameters from a TOML file written by :meth:`to_toml`.

        Missing keys take their defaults. The file may hold the values at top level or
        under a ``[bus]`` table.

        Raises
        ------
        ParameterError
            If the file cannot be read or parsed, has unknown keys, or holds invalid values.
        """
        data = _read_toml(path)
        if not data:
            raise ParameterError(f"{path}: the file is empty; a parameter file holds a [bus] table of parameters")
        if "bus" in data:
            extra = sorted(set(data) - {"bus"})
            if extra:
                raise ParameterError(f"{path}: unknown table or key {extra[0]!r} beside [bus]; a parameter file "
                                     "holds only the [bus] table")
            data = data["bus"]
            if not isinstance(data, dict):
                raise ParameterError(f"{path}: [bus] must be a table of parameters")
            if not data:
                raise ParameterError(f"{path}: [bus] is empty; give at least one parameter (missing ones take "
                                     "the paper's values)")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ParameterError(f"{path}: unknown parameter(s) {unknown}; valid names: {sorted(names)}")
        try:
            return cls(**data)
        except ParameterError as exc:
            raise ParameterError(f"{path}: {exc}") from None

    def to_toml(self, path: str | os.PathLike[str]) -> None:
        """Write all parameters to ``path`` as TOML, atomically (temporary file, then rename)."""
        lines = ["# busctrl bus parameters, SI units", "[bus]"]
        for f in dataclasses.fields(self):
            lines.append(f"{f.name} = {getattr(self, f.name)!r}  # [{f.metadata['unit']}] {f.metadata['symbol']}")
        _write_atomic(path, "\n".join(lines) + "\n")


def check_seat_name(name: str) -> str:
    """Return ``name`` if it is a seat name, else raise :class:`ParameterError`."""
    if name not in SEAT_NAMES:
        raise ParameterError(f"seat = {name!r}: must be one of {list(SEAT_NAMES)}")
    return name


@dataclass(frozen=True)
class Absorber(_Validated):
    """A mass-spring-damper vibration absorber hung under a seat.

    Attributes
    ----------
    mass : float
        Absorber mass [kg], > 0.
    stiffness : float
        Spring between absorber and seat mass [N/m], > 0.
    damping : float
        Damper between absorber and seat mass [N·s/m], >= 0.

    Examples
    --------
    >>> from busctrl import Absorber
    >>> a = Absorber(mass=10.0, stiffness=620.0, damping=10.0)
    >>> round(a.natural_frequency, 3)  # sqrt(k/m) [rad/s]
    7.874
    """

    mass: float = field(metadata={"unit": "kg", "symbol": "m_ex", "doc": "absorber mass", "kind": _POSITIVE})
    stiffness: float = field(metadata={"unit": "N/m", "symbol": "k_ex", "doc": "absorber spring", "kind": _POSITIVE})
    damping: float = field(
        metadata={"unit": "N·s/m", "symbol": "c_ex", "doc": "absorber damper", "kind": _NONNEGATIVE}
    )

    @property
    def natural_frequency(self) -> float:
        """Natural frequency of the absorber on a fixed base, ``sqrt(k/m)`` [rad/s]."""
        return math.sqrt(self.stiffness / self.mass)


#: The paper's optimum absorbers, eq. (24), keyed by seat name.
PAPER_ABSORBERS: Mapping[str, Absorber] = MappingProxyType(
    {
        "driver": Absorber(mass=15.0, stiffness=410.0, damping=10.0),
        "p1": Absorber(mass=10.0, stiffness=620.0, damping=10.0),
        "p2": Absorber(mass=10.0, stiffness=620.0, damping=10.0),
    }
)


def check_absorbers(absorbers: Mapping[str, Absorber] | None, vehicle: Any = None) -> dict[str, Absorber]:
    """Validate an absorber mapping (seat name to :class:`Absorber`) against ``vehicle``'s seats.

    ``None`` means no absorbers; ``vehicle`` defaults to the paper's bus. Returns the
    absorbers in the vehicle's seat order.
    """
    from busctrl.model.vehicle import as_vehicle

    return as_vehicle(vehicle).check_absorbers(absorbers)


def load_absorbers(path: str | os.PathLike[str]) -> dict[str, Absorber]:
    """Read absorbers from TOML: one table per seat with ``mass``, ``stiffness``, ``damping``.

    Example file::

        [driver]
        mass = 15.0       # kg
        stiffness = 410.0 # N/m
        damping = 10.0    # N*s/m
    """
    data = _read_toml(path)
    data = data.get("absorbers", data)
    if not isinstance(data, dict) or not data:
        raise ParameterError(f"{path}: no absorbers; an absorber file holds one table per seat, "
                             "e.g. [driver] with mass, stiffness, damping")
    out = {}
    for name, table in data.items():
        if not isinstance(table, dict):
            raise ParameterError(f"{path}: [{name}] must be a table with mass, stiffness, damping")
        unknown = sorted(set(table) - {"mass", "stiffness", "damping"})
        missing = sorted({"mass", "stiffness", "damping"} - set(table))
        if unknown or missing:
            raise ParameterError(
                f"{path}: [{name}] has unknown keys {unknown} / missing keys {missing}; "
                "expected mass [kg], stiffness [N/m], damping [N·s/m]"
            )
        try:
            out[name] = Absorber(**table)
        except ParameterError as exc:
            raise ParameterError(f"{path}: [{name}] {exc}") from None
    return out


def save_absorbers(absorbers: Mapping[str, Absorber], path: str | os.PathLike[str]) -> None:
    """Write absorbers as TOML (see :func:`load_absorbers`), atomically."""
    lines = ["# busctrl seat absorbers, SI units"]
    if not isinstance(absorbers, Mapping) or not all(isinstance(a, Absorber) for a in absorbers.values()):
        raise ParameterError(f"absorbers = {absorbers!r}: expected a mapping of seat name to Absorber")
    for name, a in absorbers.items():
        lines += [f"[{name}]", f"mass = {a.mass!r}  # [kg]", f"stiffness = {a.stiffness!r}  # [N/m]",
                  f"damping = {a.damping!r}  # [N·s/m]", ""]
    _write_atomic(path, "\n".join(lines))


#: Largest parameter, vehicle or absorber file read [bytes]; a larger one (or an endless
#: device such as /dev/zero) is refused after reading this much.
MAX_FILE_BYTES = 4 * 1024 * 1024


def _read_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such parameter file") from None
    except IsADirectoryError:
        raise ParameterError(f"{path}: is a folder, not a parameter file") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read ({exc.strerror})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ParameterError(f"{path}: more than {MAX_FILE_BYTES} bytes; a parameter file is a short TOML text")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ParameterError(f"{path}: not a UTF-8 text file (byte 0x{raw[exc.start]:02x} on line {line}); "
                             "TOML files are UTF-8: save it as UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from None


def _write_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same folder and a rename.

    A new file gets the mode ``0666 & ~umask`` (as ``open`` would give it); an existing
    file keeps its mode. A symlink is followed: its target is replaced, the link stays.

    Raises
    ------
    ParameterError
        If the folder does not exist, ``path`` is a folder, or the file cannot be written;
        the message names ``path``.
    """
    target = Path(os.path.realpath(path))  # write through a symlink onto its target
    if target.is_dir():
        raise ParameterError(f"{path}: is a folder; give a file name")
    if not target.parent.is_dir():
        raise ParameterError(f"{path}: the folder {target.parent} does not exist")
    try:
        mode = target.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as exc:
        raise ParameterError(f"{path}: cannot write ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def iter_fields() -> Iterator[dataclasses.Field]:
    """The fields of :class:`BusParameters`, with their ``unit``/``symbol`` metadata."""
    return iter(dataclasses.fields(BusParameters))
