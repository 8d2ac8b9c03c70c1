"""Reference computations for the tests and benchmarks: the obvious (slow) way.

Not part of the package: these oracles rebuild the whole vehicle with
:func:`busctrl.build_bus` (``control.interconnect``) so that the fast paths of
:mod:`busctrl.design` can be checked against an independent route.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from busctrl.design.coupling import SpectralEvaluator
from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.inputs import road_inputs, track_phasors

__all__ = ["rebuilt_seat_rms"]


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


def rebuilt_seat_rms(evaluator: SpectralEvaluator, absorbers: Mapping[str, Absorber] | None = None, *,
                     vehicle: Vehicle | BusParameters | None = None,
                     response: str = "busctrl") -> dict[str, dict[str, float]]:
    """The same RMS values as :meth:`SpectralEvaluator.rms`, the obvious (slow) way.

    Builds the whole vehicle with :func:`busctrl.build_bus` (``control.interconnect``),
    takes its frequency response from every road input on the evaluator's grid, forms the
    two track responses (every wheel with its exact delay,
    :func:`busctrl.road.inputs.track_phasors`) and integrates with the same quadrature.

    Parameters
    ----------
    evaluator : SpectralEvaluator
        Supplies the vehicle (unless ``vehicle`` is given), road, grid, quadrature and the
        seats reported (its ``model.ports``).
    absorbers : mapping of seat name to Absorber, optional
        Absorbers on any seats of the vehicle.
    vehicle : Vehicle or BusParameters, optional
        A different vehicle (e.g. other seat parameters) on the same grid; it must have
        the evaluator's ported seats.
    response : {"busctrl", "control"}
        Frequency response by :class:`busctrl.analysis.frequency.ModalResponse` (modal) or by
        :func:`control.frequency_response`.

    Returns
    -------
    dict
        ``{seat: {quantity_key: value}}`` for the evaluator's ported seats, SI units.
    """
    from busctrl.analysis.frequency import ModalResponse
    from busctrl.model.bus import Bus

    v = evaluator.vehicle if vehicle is None else as_vehicle(vehicle)
    ports = v.check_seats(evaluator.model.ports, what="ports")
    absorbers = v.check_absorbers(absorbers)
    bus = _model(Bus(v, absorbers), evaluator.suspension_damping).system
    omega = 2 * np.pi * evaluator.f_hz
    fitted = [s for s in ports if s in absorbers]
    outputs = [f"{q}_{s}" for q in ("z", "travel") for s in ports] + [f"stroke_{s}" for s in fitted]
    inputs = road_inputs(v)
    if response == "busctrl":
        h = ModalResponse(bus, inputs=inputs, outputs=outputs)(omega)  # (n_out, 2·n_wheels, n)
    elif response == "control":
        import control as ct

        h = np.asarray(ct.frequency_response(bus[outputs, inputs], omega).complex)
        h = h.reshape(len(outputs), len(inputs), omega.size)
    else:
        raise ParameterError(f"response = {response!r}: expected 'busctrl' or 'control'")
    per_track = np.einsum("iwn,twn->tin", h, track_phasors(omega, v, evaluator.road.speed))  # (2, n_out, n)
    n_p = len(ports)
    z, travel = per_track[:, :n_p], per_track[:, n_p:2 * n_p]
    stroke = np.zeros_like(z)
    for k, s in enumerate(fitted):
        stroke[:, ports.index(s)] = per_track[:, 2 * n_p + k]
    values = {
        "displacement_rms_m": z, "acceleration_rms_m_s2": z * evaluator.acceleration,
        "weighted_acceleration_rms_m_s2": z * evaluator.weighted_acceleration, "travel_rms_m": travel,
        "stroke_rms_m": stroke,
    }
    rms = {q: np.sqrt(evaluator.mean_square(x)) for q, x in values.items()}
    return {seat: {q: float(rms[q][i]) for q in rms} for i, seat in enumerate(ports)}
