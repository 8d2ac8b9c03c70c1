"""busctrl: ride-vibration analysis and control of an intercity bus, on python-control.

The paper's 10-DOF bus (13-DOF with seat absorbers) is built from physical blocks
joined by :func:`control.interconnect`; the result is an ordinary
:class:`control.StateSpace` with named signals.

>>> import busctrl
>>> bus = busctrl.build_bus(absorbers=busctrl.PAPER_ABSORBERS)
>>> bus.nstates
26
"""

from busctrl.errors import ParameterError
from busctrl.frequency import frequency_response, harmonic_road_response, seat_displacement_amplitude
from busctrl.matrices import assemble
from busctrl.model import build_bus
from busctrl.modes import ModalAnalysis, modal_analysis
from busctrl.parameters import (
    PAPER_ABSORBERS,
    SEAT_NAMES,
    Absorber,
    BusParameters,
    load_absorbers,
    save_absorbers,
)

__version__ = "0.1.0"

__all__ = [
    "PAPER_ABSORBERS",
    "SEAT_NAMES",
    "Absorber",
    "BusParameters",
    "ModalAnalysis",
    "ParameterError",
    "assemble",
    "build_bus",
    "frequency_response",
    "harmonic_road_response",
    "load_absorbers",
    "modal_analysis",
    "save_absorbers",
    "seat_displacement_amplitude",
]
