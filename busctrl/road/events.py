"""Road events of standard shapes: speed humps and tables, potholes, steps and cleats.

An event is a shape placed on one or both wheel tracks at a distance ``at`` [m] from where the
front axle starts; its elevation ``z(x)`` [m] and its exact slope ``dz/dx`` [-] are functions of
the distance ``x`` [m] along the road, zero before the event. A wheel rolling at speed ``V`` sees
the road velocity ``V·dz/dx`` (exact wherever the shape is differentiable; at a corner the slope
is the one on the far side of it, the value a first-order hold between samples uses anyway).

Shapes (``s = x − at``, ``L`` the length, ``h`` the height):

=================  ===========================================================================
``circular``       circular-arc hump of chord ``L`` and rise ``h`` (the TRL hump: 3.7 m, 25-100 mm):
                   radius ``R = (L²/4 + h²)/(2h)``, ``z = sqrt(R² − (s − L/2)²) − (R − h)``
``parabolic``      parabolic hump (the ITE 12 ft and 14 ft humps, 75-90 mm): ``z = 4h·s(L − s)/L²``
``sinusoidal``     one cosine period: ``z = h/2·(1 − cos(2πs/L))``
flat-top table     straight ramps of length ``ramp`` up to a plateau of length ``plateau``, down again
pothole            a rectangle of length ``L`` and depth ``d``, seen through the tyre's envelope
step               a step up (``height > 0``) or down (``< 0``), seen through the tyre's envelope
cleat              a rectangular bar of width ``L`` and height ``h``, seen through the tyre's envelope
=================  ===========================================================================

**Tyre enveloping.** A tyre cannot follow an edge sharper than its contact patch: it rolls over a
pothole's rim, it climbs a step over about one contact length. The edged shapes (pothole, step,
cleat) are therefore given as their *enveloped* profile, the raw shape averaged over a window of
the contact length ``contact`` centred on the wheel (a moving average: the simplest enveloping
filter, exact in closed form for these piecewise-constant shapes). A rectangle ``[a, b]`` of
height ``h`` becomes ``z(x) = h·|[x − c/2, x + c/2] ∩ [a, b]|/c``: a trapezoid (or, for a
pothole shorter than the patch, a shallower one that never reaches the full depth), and a step a
ramp of length ``c``. The default contact length is 0.25 m, the patch of a 295/80 R22.5 city-bus
tyre at its rated load of about 3.5 t (0.2-0.3 m over usual loads and pressures). The smooth humps
and the table (ramps of 1:10 or gentler, metres long) are left as they are: averaging over 0.25 m
changes them by less than 0.1 % of their height.

Events are written as specs, ``KIND:name=value,...`` (:func:`parse_event`), e.g.
``hump:shape=circular,length=3.7,height=0.075,at=20``; a value may carry a length unit
(``height=75mm``, ``length=12ft``), SI metres otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from busctrl.errors import ParameterError
from busctrl.road.inputs import TRACKS

__all__ = [
    "DEFAULT_AT_M",
    "DEFAULT_CONTACT_M",
    "EVENT_KINDS",
    "HUMP_SHAPES",
    "RoadEvent",
    "Hump",
    "SpeedTable",
    "Pothole",
    "Step",
    "Cleat",
    "parse_event",
    "event_profile",
]

#: Default contact-patch length of a bus tyre [m], the enveloping filter's window (see the module notes).
DEFAULT_CONTACT_M: float = 0.25
#: Default distance of an event from the front axle's start [m]: a few metres of flat road first.
DEFAULT_AT_M: float = 2.0
#: The hump shapes.
HUMP_SHAPES: tuple[str, ...] = ("circular", "parabolic", "sinusoidal")
#: Default hump length per shape [m]: the TRL 3.7 m circular hump, the ITE 12 ft parabolic hump.
_HUMP_LENGTH_M = {"circular": 3.7, "parabolic": 12 * 0.3048, "sinusoidal": 3.7}

_UNITS_M = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "km": 1e3, "in": 0.0254, "ft": 0.3048}
_SIDES = (*TRACKS, "both")


@dataclass(frozen=True)
class RoadEvent:
    """Base of the events: where it is, on which track, and its elevation and slope.

    Attributes
    ----------
    at : float
        Distance of the event's start from the front axle's start [m], ``>= 0``.
    track : {"left", "right", "both"}
        The wheel track(s) it lies on.
    """

    at: float = DEFAULT_AT_M
    track: str = "both"

    def __post_init__(self) -> None:
        _check("at", self.at, "m", lower=0.0, allow_zero=True)
        if self.track not in _SIDES:
            raise ParameterError(f"track = {self.track!r}: expected one of {', '.join(_SIDES)}")
        if self.start_m < -1e-12:
            raise ParameterError(f"at = {self.at:g} m: the tyre meets this {self.kind} {-self.start_m:g} m before "
                                 f"its edge (half the contact length); give at >= {self.at - self.start_m:g} m")

    kind: str = field(default="event", init=False, repr=False)

    @property
    def start_m(self) -> float:
        """First distance at which the elevation departs from 0 [m]."""
        return float(self.at)

    @property
    def end_m(self) -> float:
        """Distance after which the elevation no longer changes [m]."""
        raise NotImplementedError

    def on(self, track: str) -> bool:
        """Whether the event lies on ``track`` (``"left"`` or ``"right"``)."""
        return self.track in ("both", track)

    def elevation(self, x_m: np.ndarray | float) -> np.ndarray:
        """Elevation ``z(x)`` [m] at distances ``x_m`` [m] (any shape)."""
        x = np.asarray(x_m, dtype=float)
        return self._z(x - self.at)

    def slope(self, x_m: np.ndarray | float) -> np.ndarray:
        """Exact slope ``dz/dx`` [-] at distances ``x_m`` [m] (any shape)."""
        x = np.asarray(x_m, dtype=float)
        return self._dz(x - self.at)

    def _z(self, s: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _dz(self, s: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def describe(self) -> str:
        """One line for the user."""
        side = "both tracks" if self.track == "both" else f"the {self.track} track"
        return f"{self.kind} at {self.at:g} m on {side}"


@dataclass(frozen=True)
class Hump(RoadEvent):
    """A speed hump: ``shape`` circular (TRL), parabolic (ITE) or sinusoidal; ``length`` [m], ``height`` [m]."""

    shape: str = "circular"
    length: float | None = None
    height: float = 0.075
    kind: str = field(default="hump", init=False, repr=False)

    def __post_init__(self) -> None:
        if self.shape not in HUMP_SHAPES:
            raise ParameterError(f"shape = {self.shape!r}: expected one of {', '.join(HUMP_SHAPES)}")
        if self.length is None:
            object.__setattr__(self, "length", _HUMP_LENGTH_M[self.shape])
        _check("length", self.length, "m")
        _check("height", self.height, "m")
        if self.shape == "circular" and self.height > self.length / 2:
            raise ParameterError(f"height = {self.height:g} m: a circular arc over a {self.length:g} m chord rises "
                                 f"at most half the chord ({self.length / 2:g} m)")
        super().__post_init__()

    @property
    def end_m(self) -> float:
        return self.at + self.length

    def _z(self, s: np.ndarray) -> np.ndarray:
        L, h = self.length, self.height
        inside = (s >= 0) & (s <= L)
        sc = np.clip(s, 0.0, L)
        if self.shape == "circular":
            R = (L**2 / 4 + h**2) / (2 * h)
            z = np.sqrt(np.maximum(R**2 - (sc - L / 2) ** 2, 0.0)) - (R - h)
        elif self.shape == "parabolic":
            z = 4 * h * sc * (L - sc) / L**2
        else:
            z = h / 2 * (1 - np.cos(2 * np.pi * sc / L))
        return np.where(inside, np.maximum(z, 0.0), 0.0)

    def _dz(self, s: np.ndarray) -> np.ndarray:
        L, h = self.length, self.height
        inside = (s >= 0) & (s < L)
        sc = np.clip(s, 0.0, L)
        if self.shape == "circular":
            R = (L**2 / 4 + h**2) / (2 * h)
            d = -(sc - L / 2) / np.sqrt(R**2 - (sc - L / 2) ** 2)
        elif self.shape == "parabolic":
            d = 4 * h * (L - 2 * sc) / L**2
        else:
            d = h * np.pi / L * np.sin(2 * np.pi * sc / L)
        return np.where(inside, d, 0.0)

    def describe(self) -> str:
        return f"{self.shape} hump {self.length:g} m long, {1e3 * self.height:g} mm high, {super().describe()[5:]}"


@dataclass(frozen=True)
class SpeedTable(RoadEvent):
    """A flat-top speed table: ramps of length ``ramp`` [m] up to ``height`` [m], a ``plateau`` [m] long."""

    ramp: float = 1.0
    plateau: float = 6.0
    height: float = 0.075
    kind: str = field(default="table", init=False, repr=False)

    def __post_init__(self) -> None:
        _check("ramp", self.ramp, "m")
        _check("plateau", self.plateau, "m", lower=0.0, allow_zero=True)
        _check("height", self.height, "m")
        super().__post_init__()

    @property
    def end_m(self) -> float:
        return self.at + 2 * self.ramp + self.plateau

    def _z(self, s: np.ndarray) -> np.ndarray:
        r, p, h = self.ramp, self.plateau, self.height
        up = np.clip(s / r, 0.0, 1.0)
        down = np.clip((s - r - p) / r, 0.0, 1.0)
        return h * (up - down)

    def _dz(self, s: np.ndarray) -> np.ndarray:
        r, p, h = self.ramp, self.plateau, self.height
        rising = (s >= 0) & (s < r)
        falling = (s >= r + p) & (s < 2 * r + p)
        return h / r * (rising.astype(float) - falling.astype(float))

    def describe(self) -> str:
        return (f"speed table {1e3 * self.height:g} mm high, ramps {self.ramp:g} m, plateau {self.plateau:g} m, "
                f"at {self.at:g} m")


def _box_envelope(s: np.ndarray, a: float, b: float, h: float, c: float) -> np.ndarray:
    """Moving average over ``c`` [m] (centred) of ``h`` on ``[a, b]`` (b may be inf), at ``s`` [m]."""
    overlap = np.minimum(s + c / 2, b) - np.maximum(s - c / 2, a)
    return h * np.clip(overlap, 0.0, None) / c


def _box_envelope_slope(s: np.ndarray, a: float, b: float, h: float, c: float) -> np.ndarray:
    """Its exact slope: ``h/c·(1[a <= s + c/2 < b] − 1[a <= s − c/2 < b])`` (one-sided at the corners)."""
    front = (s + c / 2 >= a) & (s + c / 2 < b)
    back = (s - c / 2 >= a) & (s - c / 2 < b)
    return h / c * (front.astype(float) - back.astype(float))


@dataclass(frozen=True)
class _Enveloped(RoadEvent):
    """An edged shape (a box from ``at`` to ``at + width``) seen through the tyre's moving-average envelope."""

    contact: float = DEFAULT_CONTACT_M

    def __post_init__(self) -> None:
        _check("contact", self.contact, "m")
        super().__post_init__()

    def _box(self) -> tuple[float, float]:  # (width [m], signed height [m])
        raise NotImplementedError

    @property
    def start_m(self) -> float:
        return float(self.at) - self.contact / 2

    @property
    def end_m(self) -> float:
        width, _ = self._box()
        return self.at + (width if math.isfinite(width) else 0.0) + self.contact / 2

    def _z(self, s: np.ndarray) -> np.ndarray:
        width, h = self._box()
        return _box_envelope(s, 0.0, width, h, self.contact)

    def _dz(self, s: np.ndarray) -> np.ndarray:
        width, h = self._box()
        return _box_envelope_slope(s, 0.0, width, h, self.contact)


@dataclass(frozen=True)
class Pothole(_Enveloped):
    """A pothole ``length`` [m] long and ``depth`` [m] deep (enveloped over the tyre's ``contact`` [m])."""

    length: float = 0.5
    depth: float = 0.05
    kind: str = field(default="pothole", init=False, repr=False)

    def __post_init__(self) -> None:
        _check("length", self.length, "m")
        _check("depth", self.depth, "m")
        super().__post_init__()

    def _box(self) -> tuple[float, float]:
        return float(self.length), -float(self.depth)

    def describe(self) -> str:
        return (f"pothole {self.length:g} m long, {1e3 * self.depth:g} mm deep (tyre contact {self.contact:g} m), "
                f"at {self.at:g} m on {self.track}")


@dataclass(frozen=True)
class Step(_Enveloped):
    """A step of ``height`` [m] (> 0 up, < 0 down), enveloped over the tyre's ``contact`` [m]; the road stays there."""

    height: float = 0.02
    kind: str = field(default="step", init=False, repr=False)

    def __post_init__(self) -> None:
        try:
            h = float(self.height)
        except (TypeError, ValueError):
            h = float("nan")
        if not (math.isfinite(h) and h != 0):
            raise ParameterError(f"height = {self.height!r} m: must be a finite non-zero number (> 0 up, < 0 down)")
        super().__post_init__()

    def _box(self) -> tuple[float, float]:
        return math.inf, float(self.height)

    def describe(self) -> str:
        way = "up" if self.height > 0 else "down"
        return f"step {way} {1e3 * abs(self.height):g} mm (tyre contact {self.contact:g} m) at {self.at:g} m"


@dataclass(frozen=True)
class Cleat(_Enveloped):
    """A rectangular cleat ``width`` [m] wide and ``height`` [m] high, enveloped over the tyre's ``contact`` [m]."""

    width: float = 0.05
    height: float = 0.02
    kind: str = field(default="cleat", init=False, repr=False)

    def __post_init__(self) -> None:
        _check("width", self.width, "m")
        _check("height", self.height, "m")
        super().__post_init__()

    def _box(self) -> tuple[float, float]:
        return float(self.width), float(self.height)

    def describe(self) -> str:
        return (f"cleat {1e3 * self.width:g} mm wide, {1e3 * self.height:g} mm high (tyre contact "
                f"{self.contact:g} m) at {self.at:g} m on {self.track}")


#: The event kinds of a spec and their classes.
EVENT_KINDS: dict[str, type[RoadEvent]] = {
    "hump": Hump, "table": SpeedTable, "pothole": Pothole, "step": Step, "cleat": Cleat,
}

#: Each kind's parameters: name -> (unit, how to read the text).
_PARAMS: dict[str, dict[str, str]] = {
    "hump": {"shape": "", "length": "m", "height": "m", "at": "m", "track": ""},
    "table": {"ramp": "m", "plateau": "m", "height": "m", "at": "m", "track": ""},
    "pothole": {"length": "m", "depth": "m", "contact": "m", "at": "m", "track": ""},
    "step": {"height": "m", "contact": "m", "at": "m", "track": ""},
    "cleat": {"width": "m", "height": "m", "contact": "m", "at": "m", "track": ""},
}


def _check(name: str, value: object, unit: str, *, lower: float = 0.0, allow_zero: bool = False) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        v = float("nan")
    if not math.isfinite(v) or v < lower or (v == lower and not allow_zero):
        need = f">= {lower:g}" if allow_zero else "positive"
        raise ParameterError(f"{name} = {value!r} {unit}: must be a {need} finite number")
    return v


def _length_value(kind: str, name: str, text: str) -> float:
    """``text`` in metres: a number, optionally followed by a length unit (``75mm``, ``12ft``)."""
    body = text.strip()
    scale = 1.0
    for unit in sorted(_UNITS_M, key=len, reverse=True):
        if body.lower().endswith(unit) and body[: -len(unit)].strip():
            head = body[: -len(unit)].strip()
            try:
                float(head)
            except ValueError:
                continue
            body, scale = head, _UNITS_M[unit]
            break
    try:
        return float(body) * scale
    except ValueError:
        raise ParameterError(f"{kind}: {name} = {text!r}: expected a length in m (a number, or with a unit "
                             f"{', '.join(_UNITS_M)})") from None


def parse_event(spec: str) -> RoadEvent:
    """The event of a spec ``KIND:name=value,...`` (KIND one of :data:`EVENT_KINDS`).

    Parameters
    ----------
    spec : str
        E.g. ``"hump:shape=circular,length=3.7,height=0.075,at=20"``, ``"pothole:length=0.6,depth=40mm,
        track=left"``, ``"step:height=-0.03"``. Lengths in metres unless a unit is given (m, cm, mm,
        km, in, ft); ``track`` is left, right or both (default both); ``at`` defaults to
        :data:`DEFAULT_AT_M`.

    Raises
    ------
    ParameterError
        An unknown kind or parameter, a repeated parameter, a value that is not a number or out of
        range: the message names the parameter and its unit.

    Examples
    --------
    >>> from busctrl.road.events import parse_event
    >>> hump = parse_event("hump:shape=circular,length=3.7,height=75mm,at=20")
    >>> round(float(hump.elevation(21.85)), 6)  # the crown, at the middle of the chord
    0.075
    """
    kind, _, body = str(spec).partition(":")
    kind = kind.strip().lower()
    if kind not in EVENT_KINDS:
        raise ParameterError(f"road event {kind!r}: unknown kind; expected one of {', '.join(EVENT_KINDS)}")
    allowed = _PARAMS[kind]
    values: dict[str, object] = {}
    for item in filter(None, (p.strip() for p in body.split(","))):
        name, eq, text = item.partition("=")
        name = name.strip().lower()
        if not eq or not text.strip():
            raise ParameterError(f"{kind}: {item!r}: expected name=value (parameters: {_param_list(allowed)})")
        if name not in allowed:
            raise ParameterError(f"{kind}: unknown parameter {name!r}; expected {_param_list(allowed)}")
        if name in values:
            raise ParameterError(f"{kind}: parameter {name!r} given twice")
        values[name] = text.strip().lower() if allowed[name] == "" else _length_value(kind, name, text)
    try:
        return EVENT_KINDS[kind](**values)  # type: ignore[arg-type]
    except ParameterError as exc:
        raise ParameterError(f"{kind}: {exc}") from None


def _param_list(allowed: Mapping[str, str]) -> str:
    return ", ".join(f"{n} [{u}]" if u else n for n, u in allowed.items())


def event_profile(events: tuple[RoadEvent, ...], track: str) -> tuple[Callable, Callable]:
    """The summed elevation and slope functions of the events on ``track`` (functions of x [m])."""
    mine = [e for e in events if e.on(track)]

    def z(x: np.ndarray) -> np.ndarray:
        return sum((e.elevation(x) for e in mine), np.zeros_like(np.asarray(x, dtype=float)))

    def dz(x: np.ndarray) -> np.ndarray:
        return sum((e.slope(x) for e in mine), np.zeros_like(np.asarray(x, dtype=float)))

    return z, dz
