"""Where everything sits: the vehicle's bodies, attachment points and spring-dampers.

This is the one place that turns a :class:`~busctrl.Vehicle` into the topology of the
model. :mod:`busctrl.model.bus` turns it into python-control blocks and interconnects them;
:mod:`busctrl.model.matrices` builds M, C, K from the same vehicle independently, as a check.

Degrees of freedom (names used throughout busctrl)
--------------------------------------------------
=========================  ==========================================  =====
name                       meaning                                     unit
=========================  ==========================================  =====
``z_<seat>``               seat mass heave (the paper's ``z_v`` ...)   m
``z_body``                 body heave at its CG (``z``)                m
``roll_body``              body roll, left side up positive (φ)        rad
``pitch_body``             body pitch, nose down positive (θ)          rad
``z_<axle>_axle``          axle heave (``z1``, ``z2`` ...)             m
``roll_<axle>_axle``       axle roll (``φ1``, ``φ2`` ...)              rad
``z_absorber_<seat>``      absorber mass under a seat                  m
=========================  ==========================================  =====

A body point at (x, y) moves ``z_body + y·roll_body − x·pitch_body``; an axle point at
lateral offset y moves ``z_axle + y·roll_axle``.

Each axle has two wheels, ``<axle>_left`` (y > 0) and ``<axle>_right`` (y < 0).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar, runtime_checkable

from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle

__all__ = ["Body", "Element", "Layout", "bus_layout", "dof_label", "ROAD"]

#: Pseudo-body name for the road: an element whose bottom is on the road.
ROAD = "road"

_F = TypeVar("_F", bound=Callable[..., Any])


def refuses_suspension_damping(function: _F) -> _F:
    """Refuse the removed keyword ``suspension_damping=`` with a message saying what replaces it.

    Whether the suspension is damped belongs to the :class:`~busctrl.Bus`: the paper's
    "undamped model" is ``Bus(vehicle, absorbers).undamped()`` (its ``.system``,
    ``.matrices()``), or the vehicle ``vehicle.without_suspension_damping()``.
    """
    @functools.wraps(function)
    def refusing(*args: Any, **kwargs: Any) -> Any:
        if "suspension_damping" in kwargs:
            called = function.__qualname__.removesuffix(".__init__")
            raise TypeError(f"{called}() takes no suspension_damping= any more: whether the suspension is "
                            "damped belongs to the bus; use Bus(vehicle, absorbers).undamped() "
                            "(its .system, .matrices()) or vehicle.without_suspension_damping()")
        return function(*args, **kwargs)

    return refusing  # type: ignore[return-value]


@runtime_checkable
class _BusParts(Protocol):
    """What :func:`bus_parts` reads from a :class:`~busctrl.Bus` (which is built on this module)."""

    vehicle: Vehicle
    absorbers: Mapping[str, Absorber]
    suspension_damping: bool


def bus_parts(vehicle: Any = None, absorbers: Mapping[str, Absorber] | None = None
              ) -> tuple[Vehicle, dict[str, Absorber], bool]:
    """The vehicle, its checked absorbers and whether the suspension is damped.

    Parameters
    ----------
    vehicle : Bus, Vehicle, BusParameters, file or example name, optional
        A :class:`~busctrl.Bus` gives all three; anything else is a vehicle
        (:func:`~busctrl.model.vehicle_io.as_vehicle`), damped.
    absorbers : mapping of seat name to Absorber, optional
        Only with a vehicle (a bus has its own).

    Raises
    ------
    ParameterError
        If ``absorbers`` are given with a bus, or for an invalid vehicle or absorber.
    """
    if isinstance(vehicle, _BusParts) and not isinstance(vehicle, Vehicle):
        if absorbers:
            raise ParameterError("absorbers given with a Bus, which has its own: use bus.with_absorbers(...)")
        return vehicle.vehicle, dict(vehicle.absorbers), bool(vehicle.suspension_damping)
    v = as_vehicle(vehicle)
    return v, v.check_absorbers(absorbers), True


def dof_label(dof: str) -> str:
    """Readable name of a degree of freedom, e.g. ``"body pitch"``, ``"rear axle roll"``, ``"p1 seat"``."""
    fixed = {"z_body": "body heave", "roll_body": "body roll", "pitch_body": "body pitch"}
    if dof in fixed:
        return fixed[dof]
    if dof.startswith("z_absorber_"):
        return f"{dof[len('z_absorber_'):]} absorber"
    if dof.endswith("_axle"):
        kind, _, axle = dof[: -len("_axle")].partition("_")
        return f"{axle} axle {'heave' if kind == 'z' else kind}"
    if dof.startswith("z_"):
        return f"{dof[2:]} seat"
    return dof


@dataclass(frozen=True)
class Body:
    """A rigid body: its coordinates, inertias and attachment points.

    ``points`` maps a point name to its kinematic row ``v`` (point displacement
    ``v·q``) over ``dofs``.
    """

    name: str
    dofs: tuple[str, ...]
    inertia: tuple[float, ...]
    points: Mapping[str, tuple[float, ...]]


@dataclass(frozen=True)
class Element:
    """A spring-damper from point ``top`` to point ``bottom``, each ``(body, point)``.

    For a tyre, the bottom is ``(ROAD, wheel)``. Its deflection is ``z_top − z_bottom``.
    """

    name: str
    stiffness: float
    damping: float
    top: tuple[str, str]
    bottom: tuple[str, str]


@dataclass(frozen=True)
class Layout:
    """Bodies and elements of one vehicle configuration (``vehicle`` as built, dampers included)."""

    bodies: tuple[Body, ...]
    elements: tuple[Element, ...]
    seats_with_absorbers: tuple[str, ...]
    vehicle: Vehicle

    @property
    def dofs(self) -> tuple[str, ...]:
        """All generalised coordinates, in block order."""
        return tuple(d for b in self.bodies for d in b.dofs)


@refuses_suspension_damping
def bus_layout(vehicle: Any = None, absorbers: Mapping[str, Absorber] | None = None) -> Layout:
    """Describe the vehicle (plus one DOF per absorber) as bodies and elements.

    Parameters
    ----------
    vehicle : Bus, Vehicle, BusParameters, file or example name, optional
        A :class:`~busctrl.Bus` (its absorbers, and zero suspension damping if it is
        :meth:`~busctrl.Bus.undamped`), or a vehicle (a :class:`~busctrl.BusParameters`
        is converted); the paper's bus by default.
    absorbers : mapping of seat name to Absorber, optional
        Absorbers hung under seats; only with a vehicle.

    Raises
    ------
    ParameterError
        If ``absorbers`` are given with a :class:`~busctrl.Bus`.
    """
    return _layout(*bus_parts(vehicle, absorbers))


def _layout(vehicle: Vehicle, absorbers: Mapping[str, Absorber], suspension_damping: bool) -> Layout:
    """:func:`bus_layout` of checked parts; ``suspension_damping=False`` zeroes every suspension damper."""
    v = vehicle.without_suspension_damping() if not suspension_damping else vehicle
    absorbers = v.check_absorbers(absorbers)
    body_points: dict[str, tuple[float, ...]] = {}
    for axle in v.axles:
        for side, wheel in ((1.0, f"{axle.name}_left"), (-1.0, f"{axle.name}_right")):
            body_points[f"susp_{wheel}"] = (1.0, side * axle.suspension_half_track, -axle.x)
    for seat in v.seats:
        body_points[f"seat_{seat.name}"] = (1.0, seat.y, -seat.x)
    bodies = [Body(f"seat_{s.name}", (f"z_{s.name}",), (s.mass,), {"mass": (1.0,)}) for s in v.seats]
    bodies.append(Body("body", ("z_body", "roll_body", "pitch_body"),
                       (v.body.mass, v.body.roll_inertia, v.body.pitch_inertia), body_points))
    for axle in v.axles:
        points = {}
        for side, wheel in ((1.0, f"{axle.name}_left"), (-1.0, f"{axle.name}_right")):
            points[f"susp_{wheel}"] = (1.0, side * axle.suspension_half_track)
            points[f"tyre_{wheel}"] = (1.0, side * axle.tyre_half_track)
        bodies.append(Body(f"{axle.name}_axle", (f"z_{axle.name}_axle", f"roll_{axle.name}_axle"),
                           (axle.mass, axle.roll_inertia), points))
    for seat, absorber in absorbers.items():
        bodies.append(Body(f"absorber_{seat}", (f"z_absorber_{seat}",), (absorber.mass,), {"mass": (1.0,)}))

    elements = [Element(f"cushion_{s.name}", s.stiffness, s.damping, (f"seat_{s.name}", "mass"),
                        ("body", f"seat_{s.name}")) for s in v.seats]
    for axle in v.axles:
        for wheel in (f"{axle.name}_left", f"{axle.name}_right"):
            elements.append(Element(f"susp_{wheel}", axle.suspension_stiffness, axle.suspension_damping,
                                    ("body", f"susp_{wheel}"), (f"{axle.name}_axle", f"susp_{wheel}")))
    for axle in v.axles:
        for wheel in (f"{axle.name}_left", f"{axle.name}_right"):
            elements.append(Element(f"tyre_{wheel}", axle.tyre_stiffness, axle.tyre_damping,
                                    (f"{axle.name}_axle", f"tyre_{wheel}"), (ROAD, wheel)))
    for seat, absorber in absorbers.items():
        elements.append(Element(f"absorber_spring_{seat}", absorber.stiffness, absorber.damping,
                                (f"absorber_{seat}", "mass"), (f"seat_{seat}", "mass")))
    return Layout(tuple(bodies), tuple(elements), tuple(absorbers), v)
