"""The paper's flat parameter set of the bus (:class:`BusParameters`), its files, and its vehicle.

All values are SI (kg, kg·m², N/m, N·s/m, m). The defaults are the paper's Tables 1-3
as documented on the *Model* page: the per-side equivalent stiffness and damping that the
vertical model uses, not Table 3's single-element values.

Positions are in the body frame: x forward, y to the left, z up, origin at the body's
centre of gravity. Seat positions are signed coordinates; axle and half-track distances
are positive lengths.

This flat format describes exactly the paper's layout (axles ``front`` and ``rear``, seats
``driver``, ``p1``, ``p2``); :meth:`BusParameters.to_vehicle` and
:meth:`BusParameters.from_vehicle` convert it to and from the general
:class:`~busctrl.model.vehicle.Vehicle`, which every analysis uses. Its files hold one
``[bus]`` table (:meth:`BusParameters.from_toml`, :meth:`BusParameters.to_toml`).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from busctrl.errors import ParameterError
from busctrl.model.quantities import FINITE, NONNEGATIVE, POSITIVE, Validated, quantity
from busctrl.model.toml_files import read_toml, write_atomic
from busctrl.model.vehicle import Axle, Body, Seat, Vehicle

__all__ = [
    "SEAT_NAMES",
    "BusParameters",
    "check_seat_name",
    "iter_fields",
]

#: Names of the three instrumented seats, front to rear of the paper's Fig. 1.
SEAT_NAMES: tuple[str, ...] = ("driver", "p1", "p2")

#: What each axle of the flat format holds, as ``<axle>_<key>`` (the axle distance apart).
_AXLE_KEYS = ("suspension_half_track", "suspension_stiffness", "suspension_damping", "tyre_half_track",
              "tyre_stiffness", "tyre_damping")
#: What each seat of the flat format holds, as ``<seat>_seat_<key>``.
_SEAT_KEYS = ("mass", "stiffness", "damping", "x", "y")


def _param(default: float, unit: str, symbol: str, doc: str, kind: str = POSITIVE) -> Any:
    return quantity(unit, doc, kind, default=default, symbol=symbol)


@dataclass(frozen=True)
class BusParameters(Validated):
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
    >>> soft.to_vehicle().seat("driver") == soft.seat("driver")
    True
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
    front_suspension_damping: float = _param(40000.0, "N·s/m", "b_p", "front damper, per side", NONNEGATIVE)
    rear_suspension_stiffness: float = _param(408650.0, "N/m", "c_z", "rear suspension, per side")
    rear_suspension_damping: float = _param(45973.0, "N·s/m", "b_z", "rear damper, per side", NONNEGATIVE)
    front_tyre_stiffness: float = _param(1.0e6, "N/m", "c_pp", "front tyre, per side")
    front_tyre_damping: float = _param(150.0, "N·s/m", "b_pp", "front tyre, per side", NONNEGATIVE)
    rear_tyre_stiffness: float = _param(2.0e6, "N/m", "c_zp", "rear dual tyres, per side")
    rear_tyre_damping: float = _param(300.0, "N·s/m", "b_zp", "rear dual tyres, per side", NONNEGATIVE)

    driver_seat_mass: float = _param(100.0, "kg", "m_v", "driver and seat")
    driver_seat_stiffness: float = _param(10000.0, "N/m", "c_sv", "driver seat suspension")
    driver_seat_damping: float = _param(750.0, "N·s/m", "b_sv", "driver seat damper", NONNEGATIVE)
    driver_seat_x: float = _param(5.45, "m", "+s2", "driver seat, forward of CG", FINITE)
    driver_seat_y: float = _param(0.65, "m", "+s1", "driver seat, left of centre line", FINITE)
    p1_seat_mass: float = _param(90.0, "kg", "m_p1", "passenger 1 and seat")
    p1_seat_stiffness: float = _param(40000.0, "N/m", "c_sp1", "passenger 1 seat")
    p1_seat_damping: float = _param(220.0, "N·s/m", "b_sp1", "passenger 1 seat", NONNEGATIVE)
    p1_seat_x: float = _param(0.50, "m", "+s4", "passenger 1 seat, forward of CG", FINITE)
    p1_seat_y: float = _param(-0.80, "m", "-s3", "passenger 1 seat, right of centre line", FINITE)
    p2_seat_mass: float = _param(90.0, "kg", "m_p2", "passenger 2 and seat")
    p2_seat_stiffness: float = _param(40000.0, "N/m", "c_sp2", "passenger 2 seat")
    p2_seat_damping: float = _param(220.0, "N·s/m", "b_sp2", "passenger 2 seat", NONNEGATIVE)
    p2_seat_x: float = _param(-4.20, "m", "-s6", "passenger 2 seat, behind CG", FINITE)
    p2_seat_y: float = _param(0.40, "m", "+s5", "passenger 2 seat, left of centre line", FINITE)

    def __post_init__(self) -> None:
        super().__post_init__()
        positions = {name: (getattr(self, f"{name}_seat_x"), getattr(self, f"{name}_seat_y")) for name in SEAT_NAMES}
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

    def as_dict(self) -> dict[str, float]:
        """Every parameter by field name.

        Returns
        -------
        dict
            Field name to value, in SI units.
        """
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def seat(self, name: str) -> Seat:
        """The seat ``name`` (``"driver"``, ``"p1"`` or ``"p2"``) as a :class:`~busctrl.model.vehicle.Seat`.

        Parameters
        ----------
        name : {"driver", "p1", "p2"}
            One of :data:`SEAT_NAMES`.

        Returns
        -------
        Seat
            Its mass [kg], cushion stiffness [N/m] and damping [N·s/m], and its body point
            ``x``, ``y`` [m]; no ``empty_mass``.
        """
        check_seat_name(name)
        return Seat(name=name, **{key: getattr(self, f"{name}_seat_{key}") for key in _SEAT_KEYS})

    @classmethod
    def from_vehicle(cls, vehicle: Vehicle) -> BusParameters:
        """The flat parameters of a vehicle laid out as the paper's bus.

        Parameters
        ----------
        vehicle : Vehicle
            A vehicle with the paper's layout (turn a file or an example's name into one
            with :func:`~busctrl.model.vehicle_io.as_vehicle`).

        Returns
        -------
        BusParameters

        Raises
        ------
        ParameterError
            If ``vehicle`` is not a :class:`~busctrl.model.vehicle.Vehicle`, or unless it has
            exactly the axles ``front`` (ahead of the centre of gravity) and ``rear`` (behind
            it) and the seats ``driver``, ``p1`` and ``p2``.
        """
        if not isinstance(vehicle, Vehicle):
            raise ParameterError(f"vehicle = {vehicle!r}: expected a busctrl.Vehicle (busctrl.model.vehicle_io."
                                 "as_vehicle makes one from a file, an example's name or None)")
        v = vehicle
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
            for key in _AXLE_KEYS:
                values[f"{name}_{key}"] = getattr(a, key)
        for name in SEAT_NAMES:
            s = v.seat(name)
            for key in _SEAT_KEYS:
                values[f"{name}_seat_{key}"] = getattr(s, key)
        return cls(**values)

    def to_vehicle(self) -> Vehicle:
        """The same bus as a :class:`~busctrl.model.vehicle.Vehicle`.

        Returns
        -------
        Vehicle
            Named ``"paper bus"``: axles ``front`` at ``x = a`` and ``rear`` at ``x = -b``,
            seats driver, p1, p2 (:meth:`seat`).
        """
        axles = tuple(Axle(name=axle, x=x, mass=getattr(self, f"{axle}_axle_mass"),
                           roll_inertia=getattr(self, f"{axle}_axle_roll_inertia"),
                           **{key: getattr(self, f"{axle}_{key}") for key in _AXLE_KEYS})
                      for axle, x in (("front", self.front_axle_distance), ("rear", -self.rear_axle_distance)))
        return Vehicle(body=Body(self.body_mass, self.body_roll_inertia, self.body_pitch_inertia), axles=axles,
                       seats=tuple(self.seat(s) for s in SEAT_NAMES), name="paper bus",
                       description="The 10-DOF intercity bus of the paper (Sekulić et al.)")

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

        Parameters
        ----------
        path : str or os.PathLike
            The parameter file.

        Returns
        -------
        BusParameters

        Raises
        ------
        ParameterError
            If the file cannot be read or parsed, has unknown keys, or holds invalid values.
        """
        data = read_toml(path)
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
        """Write all parameters to ``path`` as TOML, atomically (temporary file, then rename).

        Parameters
        ----------
        path : str or os.PathLike
            The file to write; :meth:`from_toml` reads it back.

        Raises
        ------
        ParameterError
            If the file cannot be written.
        """
        lines = ["# busctrl bus parameters, SI units", "[bus]"]
        for f in dataclasses.fields(self):
            lines.append(f"{f.name} = {getattr(self, f.name)!r}  # [{f.metadata['unit']}] {f.metadata['symbol']}")
        write_atomic(path, "\n".join(lines) + "\n")


def check_seat_name(name: str) -> str:
    """Return ``name`` if it is one of the paper's seats (:data:`SEAT_NAMES`), else raise :class:`ParameterError`.

    Parameters
    ----------
    name : str
        A seat name.

    Returns
    -------
    str
        ``name``.
    """
    if name not in SEAT_NAMES:
        raise ParameterError(f"seat = {name!r}: must be one of {list(SEAT_NAMES)}")
    return name


def iter_fields() -> Iterator[dataclasses.Field]:
    """The fields of :class:`BusParameters`.

    Returns
    -------
    Iterator of dataclasses.Field
        In declaration order, each with ``unit``, ``symbol``, ``doc`` and ``kind`` metadata.
    """
    return iter(dataclasses.fields(BusParameters))
