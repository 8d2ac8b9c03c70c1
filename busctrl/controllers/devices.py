"""One interface for everything that acts at a seat: the seat device.

A *seat device* is a python-control system (linear :class:`control.StateSpace` or
nonlinear :func:`control.nlsys`) whose inputs are motions measured at one seat and
whose single output ``force`` [N] acts at that seat. :func:`equip` joins the devices to
the bus with :func:`control.interconnect`, so that swapping a strategy changes one
argument::

    equip({"p1": skyhook_damper("p1")})          # semi-active passenger seat
    equip({"p1": passive_seat(40e3, 900.0)})     # a stiffer-damped passive seat

Device signals (seat-local names, no seat suffix)
-------------------------------------------------
``z``, ``v``, ``a``
    Seat mass displacement [m], velocity [m/s], absolute acceleration [m/s²].
``travel``, ``travel_rate``
    Seat relative to its body point [m], [m/s].
``z_base``, ``v_base``, ``a_base``
    The body point under the seat [m], [m/s], [m/s²].
``stroke``, ``stroke_rate``, ``v_absorber``
    Absorber relative to the seat [m], [m/s] and absorber velocity [m/s] (absorber
    port only).

Ports and sign convention
-------------------------
``port="seat"``: the force acts between seat mass and body point, **up on the seat and
down on the body** (the bus input ``force_<seat>``). A damper there gives
``force = −c·travel_rate``; the power it absorbs, ``−force·travel_rate``, is ≥ 0.

``port="absorber"``: the force acts between the absorber mass and the seat mass, up on
the absorber and down on the seat (input ``force_absorber_<seat>`` of
:func:`seat_port_bus`). A damper there gives ``force = −c·stroke_rate``.

A device may also *replace* part of the passive seat (``cushion_stiffness``,
``cushion_damping``: the bus is built with these values, typically zero where the
device supplies that element) and *bring* an absorber mass (``absorber``: built into
the bus, its passive spring and damper included).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field

import control as ct
import numpy as np

from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.bus import Bus, as_bus
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.inputs import road_inputs
from busctrl.signals import describe_system

__all__ = [
    "SEAT_SIGNALS",
    "ABSORBER_SIGNALS",
    "SeatDevice",
    "seat_port_bus",
    "equip",
    "passive_seat",
    "passive_absorber",
    "linear_seat_device",
    "device_force_name",
    "as_seat_device",
]

#: Seat-local signals a seat-port device may read.
SEAT_SIGNALS: tuple[str, ...] = ("z", "v", "a", "travel", "travel_rate", "z_base", "v_base", "a_base")
#: Extra signals available at the absorber port.
ABSORBER_SIGNALS: tuple[str, ...] = ("stroke", "stroke_rate", "v_absorber")


@dataclass(frozen=True)
class SeatDevice:
    """A device at one seat: its python-control system and what it changes in the bus.

    Attributes
    ----------
    system : control.InputOutputSystem or None
        Inputs: a subset of :data:`SEAT_SIGNALS` (plus :data:`ABSORBER_SIGNALS` at the
        absorber port); one output ``force`` [N]. ``None`` for a purely structural
        device (a passive absorber built into the bus).
    port : {"seat", "absorber"}
        Where the force acts (see the module docstring for the signs).
    cushion_stiffness, cushion_damping : float or None
        If given, the seat cushion is built with this stiffness [N/m] / damping
        [N·s/m] instead of the bus parameters' value (the device supplies the rest).
    absorber : Absorber or None
        An absorber mass the device brings, built into the bus under the seat.
    label : str
        Short human-readable description, e.g. ``"skyhook (on-off)"``.
    """

    system: ct.InputOutputSystem | None
    port: str = "seat"
    cushion_stiffness: float | None = None
    cushion_damping: float | None = None
    absorber: Absorber | None = None
    label: str = ""
    info: Mapping[str, float] = field(default_factory=dict)
    stepper: object | None = None
    delay_samples: int = 0
    vectorized: bool = False

    def __post_init__(self) -> None:
        if self.port not in ("seat", "absorber"):
            raise ParameterError(f"port = {self.port!r}: expected 'seat' or 'absorber'")
        if self.port == "absorber" and self.absorber is None:
            raise ParameterError("an absorber-port device needs an absorber (mass, stiffness, damping)")
        if self.system is not None and self.stepper is not None:
            raise ParameterError("a seat device has either a python-control system or a step object, not both")
        allowed = set(SEAT_SIGNALS) | (set(ABSORBER_SIGNALS) if self.port == "absorber" else set())
        if self.system is not None or self.stepper is not None:
            bad = sorted(set(self.input_labels) - allowed)
            if bad:
                raise ParameterError(f"device inputs {bad} are not seat signals; allowed: {sorted(allowed)}")
        if self.system is not None and list(self.system.output_labels) != ["force"]:
            raise ParameterError(f"device outputs {self.system.output_labels}: expected exactly ['force']")
        if self.stepper is not None:
            dt = getattr(self.stepper, "dt", None)
            if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
                raise ParameterError(f"step device dt = {dt!r} s: a step device needs its sample time dt > 0")
        if self.delay_samples not in (0, 1):
            raise ParameterError(f"delay_samples = {self.delay_samples!r}: expected 0 or 1 (one-sample "
                                 "computational delay)")
        if self.delay_samples and self.dt is None:
            raise ParameterError("delay_samples = 1 needs a sampled device (a discrete-time system, dt > 0, "
                                 "or a step device)")

    @property
    def input_labels(self) -> list[str]:
        """The seat-local signals the device reads."""
        if self.stepper is not None:
            return [str(n) for n in self.stepper.inputs]  # type: ignore[attr-defined]
        return [] if self.system is None else list(self.system.input_labels)

    @property
    def dt(self) -> float | None:
        """Sample time [s] of a sampled device (discrete-time system or step device); ``None`` if continuous."""
        if self.stepper is not None:
            return float(self.stepper.dt)  # type: ignore[attr-defined]
        if self.system is not None and not self.system.isctime():
            return float(self.system.dt)
        return None

    @property
    def is_linear(self) -> bool:
        """True if the device system is linear (or absent); a step device counts as nonlinear."""
        return self.stepper is None and (self.system is None or isinstance(self.system, ct.StateSpace))

    @property
    def is_sampled(self) -> bool:
        """True for a discrete-time system or a step device (sampled at :attr:`dt`, zero-order hold)."""
        return self.dt is not None

    @property
    def nstates(self) -> int:
        """States of the device system (``-1`` for a step device, whose state is its own)."""
        if self.stepper is not None:
            return -1
        return 0 if self.system is None else int(self.system.nstates)


def device_force_name(seat: str, device: SeatDevice) -> str:
    """Name of the bus input (and of the equipped system's output) carrying the device force."""
    return f"force_{seat}" if device.port == "seat" else f"force_absorber_{seat}"


def seat_port_bus(
    vehicle: Bus | Vehicle | BusParameters | None = None,
    absorbers: Mapping[str, Absorber] | None = None,
) -> ct.StateSpace:
    """:func:`busctrl.build_bus` plus the absorber port of every seat with an absorber.

    Parameters
    ----------
    vehicle : Bus, Vehicle or BusParameters, optional
        A :class:`busctrl.Bus` (its absorbers and suspension damping), or any vehicle
        (:func:`busctrl.model.bus.as_bus`; the paper's bus by default).
    absorbers : mapping of seat name to Absorber, optional
        With a vehicle only; checked against the vehicle's seats.

    Returns
    -------
    control.StateSpace
        The bus of ``build_bus`` (attribute ``vehicle`` kept) plus, per seat with an
        absorber, the input ``force_absorber_<seat>`` [N] (up on the absorber mass, down
        on the seat mass) and the outputs ``v_absorber_<seat>`` [m/s] and
        ``stroke_rate_<seat>`` [m/s] (absorber minus seat).
    """
    b = as_bus(vehicle, absorbers)
    v, absorbers = b.vehicle, dict(b.absorbers)
    bus = b.system
    if not absorbers:
        return bus
    p = v
    states = list(bus.state_labels)
    outputs = list(bus.output_labels)
    A, B, C, D = (np.asarray(m, float) for m in (bus.A, bus.B, bus.C, bus.D))
    new_b, new_c, _new_d_rows = [], [], []
    for seat, ab in absorbers.items():
        i_abs, i_seat = states.index(f"z_absorber_{seat}_rate"), states.index(f"z_{seat}_rate")
        col = np.zeros(A.shape[0])
        col[i_abs], col[i_seat] = 1.0 / ab.mass, -1.0 / p.seat(seat).mass
        new_b.append(col)
        v_abs, stroke_rate = np.zeros(A.shape[0]), np.zeros(A.shape[0])
        v_abs[i_abs] = 1.0
        stroke_rate[i_abs], stroke_rate[i_seat] = 1.0, -1.0
        new_c += [v_abs, stroke_rate]
    B_new = np.hstack([B, np.array(new_b).T])
    D_new = np.hstack([D, np.zeros((D.shape[0], len(new_b)))])
    # The seat's absolute acceleration feels the absorber force directly (-1/m_seat).
    for j, seat in enumerate(absorbers):
        D_new[outputs.index(f"a_{seat}"), B.shape[1] + j] = -1.0 / p.seat(seat).mass
    C_new = np.vstack([C, np.array(new_c)])
    D_new = np.vstack([D_new, np.zeros((len(new_c), B_new.shape[1]))])
    out_new = outputs + [name for s in absorbers for name in (f"v_absorber_{s}", f"stroke_rate_{s}")]
    sys = ct.ss(A, B_new, C_new, D_new, inputs=list(bus.input_labels) + [f"force_absorber_{s}" for s in absorbers],
                outputs=out_new, states=states, name=bus.name)
    sys.vehicle = bus.vehicle
    sys.absorbers = absorbers
    return sys


def _bus_with_devices(vehicle: Vehicle, absorbers: Mapping[str, Absorber] | None,
                      devices: Mapping[str, SeatDevice]) -> tuple[Vehicle, dict[str, Absorber]]:
    """The vehicle and absorbers as modified by the devices."""
    changes: dict[str, float] = {}
    merged = dict(vehicle.check_absorbers(absorbers))
    if not isinstance(devices, Mapping):
        raise ParameterError(f"devices = {describe_system(devices)}: expected a mapping of seat name to SeatDevice")
    vehicle.check_seats(list(devices), what="devices")
    for seat, dev in devices.items():
        if not isinstance(dev, SeatDevice):
            raise ParameterError(f"devices[{seat!r}] = {dev!r}: expected a SeatDevice")
        if dev.cushion_stiffness is not None:
            changes[f"seats.{seat}.stiffness"] = dev.cushion_stiffness
        if dev.cushion_damping is not None:
            changes[f"seats.{seat}.damping"] = dev.cushion_damping
        if dev.absorber is not None:
            merged[seat] = dev.absorber
    return (vehicle.with_values(changes) if changes else vehicle), merged


def equip(
    devices: Mapping[str, SeatDevice | ct.InputOutputSystem],
    vehicle: Bus | Vehicle | BusParameters | None = None,
    *,
    absorbers: Mapping[str, Absorber] | None = None,
    name: str = "equipped_bus",
) -> ct.InputOutputSystem:
    """The bus with seat devices connected by :func:`control.interconnect`.

    Parameters
    ----------
    devices : mapping of seat name to SeatDevice or python-control system
        At most one device per seat; seats without a device keep their passive seat. A
        ``StateSpace`` / ``TransferFunction`` / ``nlsys`` is taken as
        :func:`as_seat_device` takes it (what :func:`~busctrl.controllers.compare_strategies` takes).
    vehicle : Bus, Vehicle or BusParameters, optional
        A :class:`busctrl.Bus` (its absorbers and suspension damping) or any vehicle
        (:func:`busctrl.model.bus.as_bus`; the paper's bus by default).
    absorbers : mapping of seat name to Absorber, optional
        With a vehicle only: passive absorbers of the bus; a device's own absorber replaces the
        one at its seat.

    Returns
    -------
    control.InputOutputSystem
        A ``LinearICSystem`` if every device is linear, else a nonlinear
        ``InterconnectedSystem``; attribute ``vehicle`` (as built, device changes
        included). Inputs: the vehicle's road inputs plus ``force_<seat>`` of
        every seat whose seat port is still free (for an outer controller). Outputs:
        every output of :func:`seat_port_bus` plus the device forces, named
        ``force_<seat>`` / ``force_absorber_<seat>`` [N].

    Examples
    --------
    >>> from busctrl.controllers import equip, passive_seat, semi_active_damper
    >>> stiff = equip({"p1": passive_seat(40e3, 2000.0)})  # linear
    >>> type(stiff).__name__
    'LinearICSystem'
    >>> sky = equip({"p1": semi_active_damper("p1", "skyhook")})  # nonlinear
    >>> type(sky).__name__, "force_p1" in sky.output_labels, "force_p1" in sky.input_labels
    ('InterconnectedSystem', True, False)
    """
    b0 = as_bus(vehicle, absorbers)
    devices = _as_devices(devices, b0.vehicle)
    p_bus, abs_bus = _bus_with_devices(b0.vehicle, dict(b0.absorbers), devices)
    sampled = [s for s, d in devices.items() if d.is_sampled]
    if sampled:
        raise ParameterError(f"devices at {sampled} are sampled (dt > 0 or a step device): a continuous "
                             "interconnection cannot hold them; use busctrl.controllers.simulate_devices or "
                             "compare_strategies")
    bus = seat_port_bus(Bus(p_bus, abs_bus) if b0.suspension_damping else Bus(p_bus, abs_bus).undamped())
    bus = ct.ss(bus.A, bus.B, bus.C, bus.D, inputs=bus.input_labels, outputs=bus.output_labels,
                states=bus.state_labels, name="bus")
    systems: list[ct.InputOutputSystem] = [bus]
    connections, outlist, outputs = [], [f"bus.{o}" for o in bus.output_labels], list(bus.output_labels)
    driven = set()
    for seat, dev in devices.items():
        if dev.system is None:
            continue
        dname = f"device_{seat}"
        sys_copy = dev.system.copy(name=dname)
        systems.append(sys_copy)
        for sig in dev.system.input_labels:
            connections.append([f"{dname}.{sig}", f"bus.{sig}_{seat}"])
        force = device_force_name(seat, dev)
        connections.append([f"bus.{force}", f"{dname}.force"])
        driven.add(force)
        outlist.append(f"{dname}.force")
        outputs.append(force)
    free_forces = [f"force_{s}" for s in p_bus.seat_names if f"force_{s}" not in driven]
    ext_inputs = road_inputs(p_bus) + free_forces
    if not connections:  # only structural devices: the bus itself, seat ports free
        out = ct.ss(bus.A, bus.B, bus.C, bus.D, inputs=bus.input_labels, outputs=bus.output_labels,
                    states=bus.state_labels, name=name)[list(bus.output_labels), ext_inputs]
    else:
        out = ct.interconnect(systems, connections=connections, inplist=[f"bus.{u}" for u in ext_inputs],
                              inputs=ext_inputs, outlist=outlist, outputs=outputs, name=name,
                              check_unused=False)
    out.vehicle = p_bus
    return out


def _as_devices(devices: Mapping[str, object], vehicle: Vehicle) -> dict[str, SeatDevice]:
    """``{seat: SeatDevice}`` from what :func:`compare_strategies` takes: devices or python-control systems.

    Raises
    ------
    ParameterError
        For a mapping of something else, or a system whose signals name another seat.
    """
    if not isinstance(devices, Mapping):
        raise ParameterError(f"devices = {describe_system(devices)}: expected a mapping of seat name to a "
                             "SeatDevice or a python-control system")
    out = {}
    for seat, spec in devices.items():
        if isinstance(spec, SeatDevice):
            out[seat] = spec
            continue
        dev, at = as_seat_device(spec, vehicle)  # type: ignore[arg-type]
        if at is not None and at != seat:
            raise ParameterError(f"devices[{seat!r}]: its signals name seat {at!r}")
        out[seat] = dev
    return out


def as_seat_device(spec: SeatDevice | ct.InputOutputSystem, vehicle: Vehicle | BusParameters | None = None
                   ) -> tuple[SeatDevice, str | None]:
    """A :class:`SeatDevice` from a device or a python-control system, and the seat it names.

    Parameters
    ----------
    spec : SeatDevice, control.InputOutputSystem or step device
        A ``SeatDevice`` is returned as is. A ``StateSpace``, ``TransferFunction`` or
        ``nlsys``, continuous (``dt = 0``) or discrete (``dt > 0``: sampled at its ``dt``
        with zero-order hold), becomes a seat-port device: its inputs are seat signals,
        either seat-local (``v``, ``travel_rate``, ... see :data:`SEAT_SIGNALS`) or the
        plant's names of one seat (``v_p1``, ``travel_rate_p1``); its one output is
        ``force`` or ``force_<seat>`` [N] (up on the seat, down on the body). A *step
        device* is any object with ``inputs`` (signal names), ``dt`` [s], ``reset()`` and
        ``step(measurement) -> force`` (the measurement an array in ``inputs`` order), as
        :mod:`busctrl.controllers.sampled` describes.
    vehicle : Vehicle or BusParameters, optional
        To recognise the seat names (the paper's bus by default).

    Returns
    -------
    (SeatDevice, str or None)
        The device (inputs renamed seat-local) and the seat its signals named (``None``
        if they were seat-local: the device may go to any seat).

    Raises
    ------
    ParameterError
        For inputs that are not seat signals, signals of several seats, an output other
        than one ``force``, or an object that is none of the above.
    """
    if isinstance(spec, SeatDevice):
        return spec, None
    if isinstance(spec, ct.TransferFunction):
        spec = ct.ss(spec)
    stepper = None
    if not isinstance(spec, ct.InputOutputSystem):
        if all(hasattr(spec, a) for a in ("reset", "step", "inputs", "dt")):
            stepper = spec
        else:
            raise ParameterError(f"device = {type(spec).__name__}: expected a SeatDevice, a python-control "
                                 "system, or a step device (attributes inputs and dt, methods reset() and "
                                 "step(measurement) -> force)")
    elif spec.dt is True or (not spec.isctime() and not (isinstance(spec.dt, (int, float)) and spec.dt > 0)):
        raise ParameterError(f"device {spec.name!r}: sample time dt = {spec.dt!r}; give dt = 0 (continuous) "
                             "or the device's sample time in s")
    v = as_vehicle(vehicle)
    seats: set[str] = set()
    local = []
    labels = [*spec.inputs, "force"] if stepper is not None else [*spec.input_labels, *spec.output_labels]
    name_of = getattr(spec, "name", type(spec).__name__)
    for name in labels:
        if name in SEAT_SIGNALS or name == "force":
            local.append(name)
            continue
        for sig in (*SEAT_SIGNALS, "force"):
            seat = name[len(sig) + 1:]
            if name.startswith(sig + "_") and seat in v.seat_names:
                seats.add(seat)
                local.append(sig)
                break
        else:
            raise ParameterError(f"device {name_of!r}: signal {name!r} is not a seat signal; use one of "
                                 f"{list(SEAT_SIGNALS)} (optionally with a seat suffix such as '_p1') and the "
                                 "output 'force'")
    if len(seats) > 1:
        raise ParameterError(f"device {name_of!r}: its signals name several seats {sorted(seats)}; "
                             "a seat device reads and drives one seat")
    at = seats.pop() if seats else None
    if stepper is not None:
        if list(local[:-1]) != [str(n) for n in spec.inputs]:
            stepper = _RenamedStepper(stepper, tuple(local[:-1]))
        return SeatDevice(None, stepper=stepper, label=f"user step device ({1 / float(spec.dt):g} Hz)"), at
    n_in = spec.ninputs
    if local[n_in:] != ["force"]:
        raise ParameterError(f"device {name_of!r} outputs {list(spec.output_labels)}: expected exactly one "
                             "output, 'force'")
    dt = spec.dt if not spec.isctime() else 0
    if isinstance(spec, ct.StateSpace):
        system = ct.ss(spec.A, spec.B, spec.C, spec.D, inputs=local[:n_in], outputs=["force"],
                       states=spec.nstates, name="user_device", dt=dt)
    else:
        system = spec.copy()
        system.set_inputs(local[:n_in])
        system.set_outputs(["force"])
    rate = f", {1 / dt:g} Hz" if dt else ""
    return SeatDevice(system, label=f"user device ({system.nstates} states{rate})"), at


class _RenamedStepper:
    """A step device read through seat-local input names (its own may carry a seat suffix)."""

    def __init__(self, inner: object, inputs: tuple[str, ...]) -> None:
        self.inner, self.inputs, self.dt = inner, inputs, float(inner.dt)  # type: ignore[attr-defined]

    def reset(self) -> None:
        self.inner.reset()  # type: ignore[attr-defined]

    def step(self, measurement: np.ndarray) -> float:
        return self.inner.step(measurement)  # type: ignore[attr-defined]

    def __deepcopy__(self, memo: dict) -> _RenamedStepper:
        return _RenamedStepper(copy.deepcopy(self.inner, memo), self.inputs)


def linear_seat_device(gains: Mapping[str, float], *, label: str = "", port: str = "seat",
                       **kw: object) -> SeatDevice:
    """A static linear device ``force = Σ gain·signal`` (gains keyed by seat-local signal)."""
    names = list(gains)
    sys = ct.ss(np.zeros((0, 0)), np.zeros((0, len(names))), np.zeros((1, 0)),
                np.array([[float(gains[n]) for n in names]]), inputs=names, outputs=["force"], name="linear_device")
    return SeatDevice(sys, port=port, label=label, **kw)  # type: ignore[arg-type]


def passive_seat(stiffness: float, damping: float) -> SeatDevice:
    """A passive seat with any stiffness [N/m] and damping [N·s/m].

    The bus is built with a zero cushion at that seat and the device supplies
    ``force = −k·travel − c·travel_rate``.
    """
    k, c = float(stiffness), float(damping)
    if not (np.isfinite(k) and k > 0):
        raise ParameterError(f"stiffness = {stiffness!r} N/m: must be a positive finite number")
    if not (np.isfinite(c) and c >= 0):
        raise ParameterError(f"damping = {damping!r} N·s/m: must be a finite number >= 0")
    # The cushion stiffness must stay positive for the bus parameters; the device then
    # supplies the difference, so the seat's total stiffness is exactly k.
    return SeatDevice(
        ct.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.array([[-(k - 1.0), -c]]),
              inputs=["travel", "travel_rate"], outputs=["force"], name="passive_seat"),
        cushion_stiffness=1.0, cushion_damping=0.0, label=f"passive seat k={k:g} N/m, c={c:g} N·s/m",
        info={"stiffness_N_m": k, "damping_N_s_m": c})


def passive_absorber(absorber: Absorber) -> SeatDevice:
    """A passive absorber under the seat: mass, spring and damper, built into the bus."""
    if not isinstance(absorber, Absorber):
        raise ParameterError(f"absorber = {absorber!r}: expected an Absorber")
    return SeatDevice(None, absorber=absorber, label=f"passive absorber m={absorber.mass:g} kg",
                      info=absorber.as_json())
