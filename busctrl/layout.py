"""Where everything sits: the bus's bodies, attachment points and spring-dampers.

This is the one place that turns :class:`~busctrl.BusParameters` geometry into the
topology of the vehicle. :mod:`busctrl.model` turns it into python-control blocks and
interconnects them; :mod:`busctrl.matrices` builds M, C, K from the same parameters
independently, as a check.

Degrees of freedom (names used throughout busctrl)
--------------------------------------------------
=====================  ======================================  =====
name                   meaning                                 unit
=====================  ======================================  =====
``z_driver``           driver seat mass heave (paper ``z_v``)  m
``z_p1``, ``z_p2``     passenger seat masses heave             m
``z_body``             body heave at its CG (``z``)            m
``roll_body``          body roll, left side up positive (φ)    rad
``pitch_body``         body pitch, nose down positive (θ)      rad
``z_front_axle``       front axle heave (``z1``)               m
``roll_front_axle``    front axle roll (``φ1``)                rad
``z_rear_axle``        rear axle heave (``z2``)                m
``roll_rear_axle``     rear axle roll (``φ2``)                 rad
``z_absorber_<seat>``  absorber mass under a seat (13-DOF)     m
=====================  ======================================  =====

A body point at (x, y) moves ``z_body + y·roll_body − x·pitch_body``; an axle point at
lateral offset y moves ``z_axle + y·roll_axle``.

Wheels are ``fl``, ``fr``, ``rl``, ``rr`` (front/rear, left y > 0 / right y < 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from busctrl.parameters import SEAT_NAMES, Absorber, BusParameters

__all__ = ["WHEELS", "Body", "Element", "Layout", "bus_layout", "ROAD"]

WHEELS: tuple[str, ...] = ("fl", "fr", "rl", "rr")

#: Pseudo-body name for the road: an element whose bottom is on the road.
ROAD = "road"

#: Readable names of the degrees of freedom, for mode tables.
DOF_LABELS: Mapping[str, str] = {
    "z_driver": "driver seat",
    "z_p1": "p1 seat",
    "z_p2": "p2 seat",
    "z_body": "body heave",
    "roll_body": "body roll",
    "pitch_body": "body pitch",
    "z_front_axle": "front axle heave",
    "roll_front_axle": "front axle roll",
    "z_rear_axle": "rear axle heave",
    "roll_rear_axle": "rear axle roll",
    "z_absorber_driver": "driver absorber",
    "z_absorber_p1": "p1 absorber",
    "z_absorber_p2": "p2 absorber",
}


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
    """Bodies and elements of one bus configuration."""

    bodies: tuple[Body, ...]
    elements: tuple[Element, ...]
    seats_with_absorbers: tuple[str, ...]

    @property
    def dofs(self) -> tuple[str, ...]:
        """All generalised coordinates, in block order."""
        return tuple(d for b in self.bodies for d in b.dofs)


def _side(wheel: str) -> float:
    return 1.0 if wheel.endswith("l") else -1.0


def bus_layout(
    params: BusParameters,
    absorbers: Mapping[str, Absorber] | None = None,
    *,
    suspension_damping: bool = True,
) -> Layout:
    """Describe the bus (10 DOF, plus one DOF per absorber) as bodies and elements.

    Parameters
    ----------
    params : BusParameters
        The vehicle.
    absorbers : mapping of seat name to Absorber, optional
        Absorbers hung under seats (already validated).
    suspension_damping : bool
        ``False`` zeroes the four suspension dampers (the paper's "undamped model").
    """
    p = params
    absorbers = dict(absorbers or {})
    a, b = p.front_axle_distance, p.rear_axle_distance
    body_points: dict[str, tuple[float, ...]] = {}
    for wheel in WHEELS:
        x = a if wheel.startswith("f") else -b
        e = p.front_suspension_half_track if wheel.startswith("f") else p.rear_suspension_half_track
        body_points[f"susp_{wheel}"] = (1.0, _side(wheel) * e, -x)
    for seat in SEAT_NAMES:
        s = p.seat(seat)
        body_points[f"seat_{seat}"] = (1.0, s.y, -s.x)
    bodies = [
        Body(f"seat_{seat}", (f"z_{seat}",), (p.seat(seat).mass,), {"mass": (1.0,)}) for seat in SEAT_NAMES
    ]
    bodies.append(Body("body", ("z_body", "roll_body", "pitch_body"),
                       (p.body_mass, p.body_roll_inertia, p.body_pitch_inertia), body_points))
    for axle, wheels in (("front", ("fl", "fr")), ("rear", ("rl", "rr"))):
        e = getattr(p, f"{axle}_suspension_half_track")
        f = getattr(p, f"{axle}_tyre_half_track")
        points = {}
        for wheel in wheels:
            points[f"susp_{wheel}"] = (1.0, _side(wheel) * e)
            points[f"tyre_{wheel}"] = (1.0, _side(wheel) * f)
        bodies.append(Body(f"{axle}_axle", (f"z_{axle}_axle", f"roll_{axle}_axle"),
                           (getattr(p, f"{axle}_axle_mass"), getattr(p, f"{axle}_axle_roll_inertia")), points))
    for seat in SEAT_NAMES:
        if seat in absorbers:
            bodies.append(Body(f"absorber_{seat}", (f"z_absorber_{seat}",), (absorbers[seat].mass,),
                               {"mass": (1.0,)}))

    elements = []
    for seat in SEAT_NAMES:
        s = p.seat(seat)
        elements.append(Element(f"cushion_{seat}", s.stiffness, s.damping,
                                (f"seat_{seat}", "mass"), ("body", f"seat_{seat}")))
    for wheel in WHEELS:
        axle = "front" if wheel.startswith("f") else "rear"
        c = getattr(p, f"{axle}_suspension_damping") if suspension_damping else 0.0
        elements.append(Element(f"susp_{wheel}", getattr(p, f"{axle}_suspension_stiffness"), c,
                                ("body", f"susp_{wheel}"), (f"{axle}_axle", f"susp_{wheel}")))
    for wheel in WHEELS:
        axle = "front" if wheel.startswith("f") else "rear"
        elements.append(Element(f"tyre_{wheel}", getattr(p, f"{axle}_tyre_stiffness"),
                                getattr(p, f"{axle}_tyre_damping"), (f"{axle}_axle", f"tyre_{wheel}"), (ROAD, wheel)))
    for seat, absorber in absorbers.items():
        elements.append(Element(f"absorber_spring_{seat}", absorber.stiffness, absorber.damping,
                                (f"absorber_{seat}", "mass"), (f"seat_{seat}", "mass")))
    return Layout(tuple(bodies), tuple(elements), tuple(s for s in SEAT_NAMES if s in absorbers))
