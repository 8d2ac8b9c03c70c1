"""The plants a strategy is evaluated on, built from the seat-port bus.

:func:`_reported`
    The bus (or an equipped bus) with only the outputs of the reported seats and the device
    forces: fewer outputs, fewer Wk filters in the road-driven model.
:func:`road_input_plant`
    The bus with Wk filters on its seat accelerations, still driven by the road inputs (the
    simulation plant of the state-feedback loops), its states named as in
    :func:`busctrl.analysis.covariance.road_driven_system`.
:func:`_state_map`
    Where the states of one plant sit in another (a gain designed on the road-driven model,
    applied to the simulation plant).
"""

from __future__ import annotations

from collections.abc import Sequence

import control as ct
import numpy as np

from busctrl.analysis.comfort import wk_filter
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.inputs import vehicle_of

__all__ = ["road_input_plant"]

# Seat-local signals of seat_port_bus (output "<signal>_<seat>").
_SEAT_OUTPUTS = ("z", "v", "a", "travel", "travel_rate", "z_base", "v_base", "a_base", "z_absorber", "stroke",
                 "v_absorber", "stroke_rate")


def _seats_of(sys: ct.StateSpace, vehicle: Vehicle) -> list[str]:
    """The seats of ``vehicle`` with an ``a_<seat>`` output in ``sys``, in the vehicle's order."""
    return [s for s in vehicle.seat_names if f"a_{s}" in sys.output_labels]


def road_input_plant(bus: ct.StateSpace, *, vehicle: Vehicle | BusParameters | None = None) -> ct.StateSpace:
    """``bus`` with Wk filters on its seat accelerations, driven by the road inputs.

    States: the bus's then ``wk_<seat>_*``, named exactly as in
    :func:`busctrl.analysis.covariance.road_driven_system` (so gains designed there can be mapped
    by state name). Outputs: the bus's plus ``aw_<seat>`` for every seat with an ``a_<seat>``
    output. ``vehicle``: by default ``bus.vehicle``.
    """
    v = vehicle_of(bus, None if vehicle is None else as_vehicle(vehicle))
    seats = _seats_of(bus, v)
    wk = ct.tf2ss(wk_filter())
    blocks = [bus]
    for s in seats:
        blocks.append(ct.ss(wk.A, wk.B, wk.C, wk.D, inputs=[f"a_{s}"], outputs=[f"aw_{s}"],
                            states=[f"x{k + 1}" for k in range(wk.nstates)], name=f"wk_{s}"))
    inputs = list(bus.input_labels)
    outputs = list(bus.output_labels) + [f"aw_{s}" for s in seats]
    sys = ct.interconnect(blocks, inplist=inputs, inputs=inputs, outlist=outputs, outputs=outputs,
                          name="bus_wk")
    # the bus's states keep their own names, as in road_driven_system (interconnect would prefix them)
    states = list(bus.state_labels) + list(sys.state_labels[bus.nstates:])
    out = ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=sys.input_labels, outputs=sys.output_labels,
                states=states, name="bus_wk")
    out.vehicle = v
    return out


def _state_map(model: ct.StateSpace, sim: ct.StateSpace) -> np.ndarray:
    """Indices in ``model`` of each state of ``sim`` (by name); checks the dynamics agree."""
    labels = list(model.state_labels)
    idx = np.array([labels.index(s) for s in sim.state_labels])
    A_m = np.asarray(model.A)[np.ix_(idx, idx)]
    if not np.allclose(A_m, np.asarray(sim.A), rtol=1e-12, atol=1e-9 * np.max(np.abs(sim.A))):
        raise RuntimeError("simulation plant and design model disagree on the shared states")
    return idx


def _reported(sys: ct.StateSpace, seats: Sequence[str], vehicle: Vehicle, name: str = "bus") -> ct.StateSpace:
    """``sys`` as a StateSpace with only the outputs of the reported ``seats`` (and device forces).

    Fewer outputs mean fewer Wk filters in the road-driven model: a 54-seat coach analysed at
    one seat has the states of one Wk filter, not 54.
    """
    wanted = {f"{sig}_{s}" for s in seats for sig in _SEAT_OUTPUTS}
    wanted |= {f"force_{s}" for s in vehicle.seat_names} | {f"force_absorber_{s}" for s in vehicle.seat_names}
    outs = [o for o in sys.output_labels if o in wanted]
    full = ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=sys.input_labels, outputs=sys.output_labels,
                 states=sys.state_labels, name=name)
    out = full[outs, list(sys.input_labels)]
    out = ct.ss(out.A, out.B, out.C, out.D, inputs=out.input_labels, outputs=out.output_labels,
                states=list(sys.state_labels), name=name)
    out.vehicle = vehicle
    return out
