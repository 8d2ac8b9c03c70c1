"""Build the bus as interconnected python-control blocks.

:func:`build_bus` makes one :func:`~busctrl.model.blocks.rigid_body` per body, one
:func:`~busctrl.model.blocks.spring_damper` per suspension, tyre, seat cushion and absorber
spring, and joins them with :func:`control.interconnect` following
:func:`~busctrl.model.layout.bus_layout`. The result is an ordinary
:class:`control.StateSpace` (a ``LinearICSystem``) with named signals.

Inputs
------
``road_<wheel>`` [m]
    Road displacement under each wheel ``<axle>_left``, ``<axle>_right``, axles in the
    vehicle's order (the paper's bus: ``road_front_left``, ``road_front_right``,
    ``road_rear_left``, ``road_rear_right``).
``road_rate_<wheel>`` [m/s]
    Road vertical velocity under that wheel. The tyre damper sees
    ``v_axle − road_rate``, so a road is fully described by its displacement and its
    velocity. In the frequency domain ``road_rate = jω·road``: the helpers in
    :mod:`busctrl.road.inputs` combine the two for you.
``force_<seat>`` [N]
    Actuator force between seat mass and its body point, pushing the seat up and the
    body down. Zero for a passive seat; controllers plug in here.

Outputs
-------
For each seat ``s`` of the vehicle:
``z_s``, ``v_s``, ``a_s`` (seat mass displacement [m], velocity [m/s], absolute
acceleration [m/s²]); ``travel_s``, ``travel_rate_s`` (seat relative to its body point
[m], [m/s]); ``z_base_s``, ``v_base_s``, ``a_base_s`` (the body point under the seat).
With an absorber: ``z_absorber_s`` and ``stroke_s`` (absorber relative to seat [m]).
Body and axles: ``z_body``, ``roll_body``, ``pitch_body``, and ``z_<axle>_axle``,
``roll_<axle>_axle`` for each axle [m or rad].
Elements: ``deflection_susp_<wheel>`` (body point minus axle point [m]) and
``deflection_tyre_<wheel>`` (axle point minus road [m]).

States are the generalised coordinates and their rates, named after the degrees of
freedom of :mod:`busctrl.model.layout` (``z_body``, ``z_body_rate``, ...).

The returned system carries the vehicle it was built from as the attribute ``vehicle``
(and its absorbers as ``absorbers``), so that road functions know every axle's position;
a system derived from it by python-control (indexing, ``feedback``) loses them, and
those functions then take ``vehicle=``.

:class:`Bus` is the one object for "this vehicle, with these absorbers, damped or not":
immutable, it builds its :attr:`Bus.system` once and makes changed copies
(:meth:`Bus.undamped`, :meth:`Bus.with_absorbers`, :meth:`Bus.with_values`) without
losing what it is.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
from collections.abc import Mapping
from typing import Any

import control as ct

from busctrl.errors import ParameterError
from busctrl.limits import check_interconnect
from busctrl.model.absorber import Absorber
from busctrl.model.blocks import Attachment, rigid_body, spring_damper
from busctrl.model.layout import ROAD, Layout, _layout, bus_parts, refuses_suspension_damping
from busctrl.model.matrices import SecondOrderModel, _assemble
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle

__all__ = ["Bus", "as_bus", "bus_system", "build_bus", "bus_blocks", "road_inputs", "force_inputs"]


def road_inputs(vehicle: Vehicle | None = None) -> list[str]:
    """Names of the road inputs: ``road_<wheel>`` for every wheel, then ``road_rate_<wheel>``."""
    wheels = as_vehicle(vehicle).wheel_names
    return [f"road_{w}" for w in wheels] + [f"road_rate_{w}" for w in wheels]


def force_inputs(vehicle: Vehicle | None = None) -> list[str]:
    """Names of the seat actuator force inputs, ``force_<seat>``, one per seat."""
    return [f"force_{s}" for s in as_vehicle(vehicle).seat_names]


def bus_blocks(layout: Layout) -> list[ct.StateSpace]:
    """One python-control block per body and per spring-damper of ``layout``.

    Each body also receives an actuator force at its seat point(s) (signal
    ``f_actuator_<seat>``): up on the seat mass, down on the body.
    """
    attachments: dict[str, list[Attachment]] = {b.name: [] for b in layout.bodies}
    for el in layout.elements:
        attachments[el.top[0]].append(Attachment(f"f_{el.name}", el.top[1], -1.0))
        if el.bottom[0] != ROAD:
            attachments[el.bottom[0]].append(Attachment(f"f_{el.name}", el.bottom[1], +1.0))
    for seat in layout.vehicle.seat_names:
        attachments[f"seat_{seat}"].append(Attachment(f"f_actuator_{seat}", "mass", +1.0))
        attachments["body"].append(Attachment(f"f_actuator_{seat}", f"seat_{seat}", -1.0))
    blocks = [rigid_body(b.name, b.dofs, b.inertia, b.points, attachments[b.name]) for b in layout.bodies]
    blocks += [spring_damper(el.name, el.stiffness, el.damping) for el in layout.elements]
    return blocks


def _connections(layout: Layout) -> list[list[str]]:
    conns = []
    for el in layout.elements:
        for end, (body, point) in (("top", el.top), ("bottom", el.bottom)):
            if body == ROAD:
                continue
            conns.append([f"{el.name}.z_{end}", f"{body}.z_{point}"])
            conns.append([f"{el.name}.v_{end}", f"{body}.v_{point}"])
            conns.append([f"{body}.f_{el.name}", f"{el.name}.force"])
    return conns


def _outputs(layout: Layout) -> tuple[list[str], list[str]]:
    """Internal output specs and external names of the bus outputs."""
    specs, names = [], []

    def add(spec: str, name: str) -> None:
        specs.append(spec)
        names.append(name)

    v = layout.vehicle
    for seat in v.seat_names:
        for q, tag in (("z", "z"), ("v", "v"), ("a", "a")):
            add(f"seat_{seat}.{q}_mass", f"{tag}_{seat}")
        add(f"cushion_{seat}.deflection", f"travel_{seat}")
        add(f"cushion_{seat}.deflection_rate", f"travel_rate_{seat}")
        for q in ("z", "v", "a"):
            add(f"body.{q}_seat_{seat}", f"{q}_base_{seat}")
    for seat in layout.seats_with_absorbers:
        add(f"absorber_{seat}.z_mass", f"z_absorber_{seat}")
        add(f"absorber_spring_{seat}.deflection", f"stroke_{seat}")
    for dof in ("z_body", "roll_body", "pitch_body"):
        add(f"body.{dof}", dof)
    for axle in v.axle_names:
        for dof in (f"z_{axle}_axle", f"roll_{axle}_axle"):
            add(f"{axle}_axle.{dof}", dof)
    for wheel in v.wheel_names:
        add(f"susp_{wheel}.deflection", f"deflection_susp_{wheel}")
    for wheel in v.wheel_names:
        add(f"tyre_{wheel}.deflection", f"deflection_tyre_{wheel}")
    return specs, names


@refuses_suspension_damping
def build_bus(vehicle: Any = None, absorbers: Mapping[str, Absorber] | None = None, *,
              name: str = "bus") -> ct.StateSpace:
    """Build a vehicle as one python-control state-space system.

    Parameters
    ----------
    vehicle : Bus, Vehicle, BusParameters, file or example name, optional
        A :class:`Bus` (its absorbers, and no suspension damping if it is
        :meth:`Bus.undamped`), or a vehicle (:func:`~busctrl.load_vehicle`,
        :func:`~busctrl.example_vehicle`; a :class:`~busctrl.BusParameters` is converted); the
        paper's bus by default. The paper's "undamped model" is ``Bus(...).undamped()``
        (its :attr:`Bus.system`).
    absorbers : mapping of seat name to Absorber, optional
        Only with a vehicle: an absorber under any of its seats. On the paper's bus, with all
        three (:data:`~busctrl.PAPER_ABSORBERS`), this is the paper's 13-DOF model.
    name : str
        Name of the returned system.

    Returns
    -------
    control.StateSpace
        ``2·n_dof`` states; the inputs and outputs listed in :mod:`busctrl.model.bus`; the
        attributes ``vehicle`` (as built, undamped if so) and ``absorbers``.

    Raises
    ------
    ParameterError
        If ``absorbers`` are given with a :class:`Bus`, or for an invalid vehicle or absorber.

    Examples
    --------
    >>> import control as ct
    >>> from busctrl import build_bus, PAPER_ABSORBERS
    >>> bus = build_bus(absorbers=PAPER_ABSORBERS)
    >>> bus.nstates
    26
    >>> bus.input_labels[:2]
    ['road_front_left', 'road_front_right']
    >>> H = ct.frequency_response(bus[["a_driver"], ["road_front_left"]], [10.0])
    """
    v, absorbers, suspension_damping = bus_parts(vehicle, absorbers)
    return _build_checked(v, absorbers, suspension_damping, str(name))


def _build_checked(v: Vehicle, absorbers: Mapping[str, Absorber], suspension_damping: bool,
                   name: str = "bus") -> ct.StateSpace:
    """:func:`build_bus` of a vehicle and its checked absorbers: a fresh copy of the cached interconnection."""
    checked = tuple(v.check_absorbers(absorbers).items())
    # the direct M, C, K assembly is cheap and refuses vehicles whose conditioning makes answers meaningless
    model = _assemble(v, dict(checked), suspension_damping)
    check_interconnect(2 * len(model.dofs), v.name, len(v.seats))  # before minutes of interconnecting
    return copy.deepcopy(_build(v, checked, bool(suspension_damping), str(name)))


@functools.lru_cache(maxsize=16)
def _build(vehicle: Vehicle, absorbers: tuple[tuple[str, Absorber], ...], suspension_damping: bool,
           name: str) -> ct.StateSpace:
    """The interconnection, cached: python-control linearises an interconnection numerically, which takes
    seconds for a 50-seat coach; the vehicle and absorbers are frozen, so equal arguments give an equal system."""
    absorbers = dict(absorbers)
    layout = _layout(vehicle, absorbers, suspension_damping)
    v = layout.vehicle
    blocks = bus_blocks(layout)
    inplist = [[f"tyre_{w}.z_bottom"] for w in v.wheel_names] + [[f"tyre_{w}.v_bottom"] for w in v.wheel_names]
    inplist += [[f"seat_{s}.f_actuator_{s}", f"body.f_actuator_{s}"] for s in v.seat_names]
    out_specs, out_names = _outputs(layout)
    states = [f"{dof}{suffix}" for b in layout.bodies for suffix in ("", "_rate") for dof in b.dofs]
    sys = ct.interconnect(
        blocks,
        connections=_connections(layout),
        inplist=inplist,
        inputs=road_inputs(v) + force_inputs(v),
        outlist=out_specs,
        outputs=out_names,
        states=states,
        name=name,
        check_unused=False,
    )
    sys.vehicle = v
    sys.absorbers = {s: absorbers[s] for s in layout.seats_with_absorbers}  # type: ignore[index]
    return sys


#: Absorber parameters addressable by :meth:`Bus.with_values` (``absorbers.<seat>.<name>``).
_ABSORBER_FIELDS = ("mass", "stiffness", "damping")


@dataclasses.dataclass(frozen=True, init=False)
class Bus:
    """A vehicle with its seat absorbers, damped or not: the one object every analysis takes.

    Immutable and hashable: changed copies come from :meth:`undamped`, :meth:`damped`,
    :meth:`with_absorbers` and :meth:`with_values`. The python-control system is built on
    first use of :attr:`system` and cached (equal buses share one interconnection).

    Parameters
    ----------
    vehicle : Vehicle, BusParameters, file or example name, optional
        :func:`~busctrl.model.vehicle_io.as_vehicle`; the paper's bus by default.
    absorbers : mapping of seat name to Absorber, optional
        An absorber under any of the vehicle's seats (checked against the vehicle).

    Attributes
    ----------
    suspension_damping : bool
        Read-only: ``True`` for a new bus (and :meth:`damped`), ``False`` for :meth:`undamped`,
        the paper's "undamped model" (every suspension damper zero, seat and tyre damping kept).
        Not a constructor argument: a bus is made damped, and ``.undamped()`` is the other model.

    Examples
    --------
    >>> from busctrl import Bus, PAPER_ABSORBERS
    >>> bus = Bus(absorbers=PAPER_ABSORBERS)
    >>> bus.system.nstates, bus.undamped().suspension_damping
    (26, False)
    >>> stiffer = bus.with_values({"seats.p1.stiffness": 45000.0, "absorbers.p1.mass": 12.0})
    >>> stiffer.vehicle.seat("p1").stiffness, stiffer.absorbers["p1"].mass
    (45000.0, 12.0)
    """

    vehicle: Vehicle
    absorbers: Mapping[str, Absorber]
    suspension_damping: bool = dataclasses.field(default=True, init=False)

    @refuses_suspension_damping
    def __init__(self, vehicle: Any = None, absorbers: Mapping[str, Absorber] | None = None) -> None:
        v = as_vehicle(vehicle)
        object.__setattr__(self, "vehicle", v)
        # a read-only copy in the vehicle's seat order: the bus cannot change under a cached
        # system, and equal buses hash equally whatever order the absorbers were given in
        checked = v.check_absorbers(dict(absorbers) if absorbers is not None else {})
        ordered = {seat: checked[seat] for seat in v.seat_names if seat in checked}
        object.__setattr__(self, "absorbers", _FrozenAbsorbers(ordered))
        object.__setattr__(self, "suspension_damping", True)

    # --- what it is ------------------------------------------------------------------------
    @functools.cached_property
    def system(self) -> ct.StateSpace:
        """The interconnected python-control system (:func:`build_bus`), with named signals.

        Built on first use and kept: every analysis of this bus shares one system (do not
        modify it; python-control's operations return new systems).
        """
        return _build_checked(self.vehicle, self.absorbers, self.suspension_damping)

    def matrices(self) -> SecondOrderModel:
        """M, C, K and the input matrices, assembled directly (:func:`~busctrl.model.matrices.assemble`)."""
        return _assemble(self.vehicle, self.absorbers, self.suspension_damping)

    @property
    def seat_names(self) -> tuple[str, ...]:
        """The vehicle's seats, in its order."""
        return tuple(self.vehicle.seat_names)

    # --- changed copies ----------------------------------------------------------------------
    def undamped(self) -> Bus:
        """The same bus without suspension damping (the paper's "undamped model")."""
        return self._replace(suspension_damping=False)

    def damped(self) -> Bus:
        """The same bus with its suspension dampers."""
        return self._replace(suspension_damping=True)

    def with_absorbers(self, absorbers: Mapping[str, Absorber] | None) -> Bus:
        """The same vehicle with these absorbers instead (``None`` or ``{}``: none), damped or not as this bus."""
        return self._replace(absorbers=dict(absorbers or {}))

    def _replace(self, *, suspension_damping: bool | None = None, **changes: Any) -> Bus:
        """A new bus (no cached system) with ``changes``, keeping this one's damping unless told."""
        new = dataclasses.replace(self, **changes)
        damping = self.suspension_damping if suspension_damping is None else bool(suspension_damping)
        object.__setattr__(new, "suspension_damping", damping)  # frozen: set once, on the fresh copy
        return new

    def with_values(self, values: Mapping[str, float]) -> Bus:
        """A copy with parameters changed by path [SI].

        Paths are the vehicle's (:meth:`~busctrl.model.vehicle.Vehicle.parameter_paths`, e.g.
        ``"seats.p1.damping"``) and ``"absorbers.<seat>.mass"``, ``".stiffness"``,
        ``".damping"`` for a seat that has an absorber.

        Raises
        ------
        ParameterError
            For an unknown path or an invalid value (naming the path, value and unit).
        """
        vehicle_values, absorbers = {}, dict(self.absorbers)
        for path, value in values.items():
            kind, _, rest = str(path).partition(".")
            if kind != "absorbers":
                vehicle_values[path] = value
                continue
            seat, _, field = rest.partition(".")
            if seat not in absorbers or field not in _ABSORBER_FIELDS:
                fitted = ", ".join(f"'absorbers.{s}.{f}'" for s in absorbers for f in _ABSORBER_FIELDS[:1])
                raise ParameterError(f"parameter path {path!r} names no absorber parameter of this bus "
                                     f"(fitted: {fitted or 'none'}; fields: {', '.join(_ABSORBER_FIELDS)})")
            try:
                absorbers[seat] = absorbers[seat].replace(**{field: value})
            except ParameterError as exc:
                raise ParameterError(f"{path}: {exc}") from None
        vehicle = self.vehicle.with_values(vehicle_values) if vehicle_values else self.vehicle
        return self._replace(vehicle=vehicle, absorbers=absorbers)

    def __repr__(self) -> str:
        fitted = ", ".join(self.absorbers) or "none"
        return (f"Bus({self.vehicle.name!r}, absorbers: {fitted}, "
                f"suspension damping {'on' if self.suspension_damping else 'off'})")


class _FrozenAbsorbers(Mapping[str, Absorber]):
    """A read-only, hashable mapping of seat name to absorber, in the vehicle's seat order."""

    def __init__(self, absorbers: Mapping[str, Absorber]) -> None:
        self._items = tuple(absorbers.items())

    def __getitem__(self, seat: str) -> Absorber:
        for name, absorber in self._items:
            if name == seat:
                return absorber
        raise KeyError(seat)

    def __iter__(self) -> Any:
        return (name for name, _ in self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __hash__(self) -> int:
        return hash(self._items)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Mapping) and dict(self._items) == dict(other)

    def __repr__(self) -> str:
        return repr(dict(self._items))


#: What every analysis takes as its bus: a :class:`Bus`, or a vehicle (:class:`~busctrl.Vehicle`,
#: :class:`~busctrl.BusParameters`, a vehicle file or a shipped example's name) built into one;
#: ``None`` is the paper's bus without absorbers.
BusLike = Any


def bus_system(bus: Any = None) -> ct.StateSpace:
    """The system to analyse: a :class:`control.StateSpace` as it is, anything else :func:`as_bus`'s system.

    For the functions that work on any system with the bus's named signals (a closed loop,
    a sub-system): they take a :class:`Bus` (or a vehicle, built into one) like every analysis,
    or a python-control system.
    """
    if isinstance(bus, ct.StateSpace):
        return bus
    if isinstance(bus, ct.InputOutputSystem):
        raise ParameterError(f"bus = {type(bus).__name__} {getattr(bus, 'name', '?')!r}: expected a continuous-time "
                             "control.StateSpace, a Bus or a vehicle")
    return as_bus(bus).system


def as_bus(bus: Any = None, absorbers: Mapping[str, Absorber] | None = None) -> Bus:
    """A :class:`Bus` from a bus, or from anything :func:`~busctrl.model.vehicle_io.as_vehicle` takes.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The paper's bus by default.
    absorbers : mapping of seat name to Absorber, optional
        Only with a vehicle (a :class:`Bus` already has its absorbers).

    Raises
    ------
    ParameterError
        If ``absorbers`` are given with a :class:`Bus`.
    """
    if isinstance(bus, Bus):
        if absorbers:
            raise ParameterError("absorbers given with a Bus, which has its own: use bus.with_absorbers(...)")
        return bus
    if isinstance(bus, ct.StateSpace):
        raise ParameterError(f"bus = the system {bus.name!r}: this function takes a Bus (busctrl.Bus(vehicle, "
                             "absorbers)) or a vehicle, not a python-control system")
    return Bus(bus, absorbers or {})
