"""busctrl: ride-vibration analysis and control of buses and coaches, on python-control.

Any vehicle with two or more axles and any number of seats (:class:`Vehicle`, read from
a TOML file) is built from physical blocks joined by :func:`control.interconnect`; the
result is an ordinary :class:`control.StateSpace` with named signals. The default vehicle
is the paper's 10-DOF intercity bus (13-DOF with seat absorbers).

A :class:`Bus` is the vehicle with its absorbers, damped or not; every analysis and design
takes one first (a vehicle, a vehicle file or ``None`` for the paper's bus is built into one):

>>> import busctrl
>>> bus = busctrl.Bus(busctrl.paper_bus(), busctrl.PAPER_ABSORBERS)
>>> bus.system.nstates
26
>>> rms = busctrl.seat_rms(bus, busctrl.paper_road())              # random road, every seat
>>> peaks = busctrl.peak_seat_amplitude(bus.undamped())            # harmonic road, the undamped model

Subpackages, in layers (each uses only the ones above it), one job per module:

=========================  ===========================================================
``busctrl.model``          the vehicle (:class:`Vehicle`, vehicle files), the blocks,
                           :func:`build_bus` (the interconnection), M, C, K
``busctrl.road``           random road profiles, what each wheel sees, shaping filters
``busctrl.analysis``       modes, frequency response, the spectral integrator and
                           seat RMS, covariance and H2, simulation, ISO 2631-1
                           comfort, the comfort map, sweeps
``busctrl.design``         the paper's absorber sweep, Den Hartog, H2, H∞, seat design,
                           sensitivities, mass trade studies
``busctrl.controllers``    seat devices: passive, semi-active, LQR, LQG, H∞; comparison
``busctrl.plots``          every figure: Bode, seat amplitudes, PSDs, roads, seat panels
``busctrl.report``         ``busctrl reproduce``: the paper's tables and figures
``busctrl.cli``            the ``busctrl`` command
=========================  ===========================================================

Shared by all: :mod:`busctrl.metrics` (the names of every statistic),
:mod:`busctrl.signals` (signals by name and their units), :mod:`busctrl.limits` (memory
limits), :mod:`busctrl.parallel` (process pools, BLAS threads, SIGTERM),
:mod:`busctrl.plain` (the one conversion to JSON types), :mod:`busctrl.errors`.
"""

from busctrl.analysis.comfort import comfort_reaction, vdv, weighted_rms, wk_filter, wk_weighting
from busctrl.analysis.comfortmap import ComfortMap, comfort_map
from busctrl.analysis.frequency import frequency_response, harmonic_road_response, seat_displacement_amplitude
from busctrl.analysis.methodcomparison import compare_methods
from busctrl.analysis.modes import ModalAnalysis, modal_analysis
from busctrl.analysis.psd import response_psd
from busctrl.analysis.seatrms import seat_rms
from busctrl.analysis.simulation import simulate
from busctrl.analysis.spectral import spectral_rms
from busctrl.analysis.sweep import comfort_sweep
from busctrl.analysis.sweepresult import SweepInterrupted, SweepResult
from busctrl.controllers import (
    LQRWeights,
    SensorNoise,
    UnstableClosedLoop,
    compare_strategies,
    equip,
    lqg_design,
    lqr_design,
    passive_absorber,
    passive_seat,
    semi_active_absorber,
    semi_active_damper,
)
from busctrl.design.h2 import DesignResult, h2_absorbers
from busctrl.design.hinf import hinf_absorbers
from busctrl.design.paper import paper_optimization, peak_seat_amplitude
from busctrl.design.seat import seat_design
from busctrl.design.sensitivity import weighted_acceleration_sensitivity
from busctrl.design.trade import mass_trade_study
from busctrl.errors import ParameterError, ValidityWarning
from busctrl.model.absorber import PAPER_ABSORBERS, Absorber, load_absorbers, save_absorbers
from busctrl.model.bus import Bus, build_bus
from busctrl.model.matrices import assemble
from busctrl.model.parameters import SEAT_NAMES, BusParameters
from busctrl.model.vehicle import Axle, Body, Seat, Vehicle
from busctrl.model.vehicle_io import example_vehicle, load_vehicle, paper_bus
from busctrl.road.profiles import ISO8608Road, JohannessonRoad, RoadProfile, iso8608_road, paper_road, synthesize
from busctrl.road.shaping import road_shaping_filter, wheelbase_delay

__version__ = "0.2.0"

__all__ = [
    # vehicle and model
    "Vehicle",
    "Body",
    "Axle",
    "Seat",
    "load_vehicle",
    "example_vehicle",
    "paper_bus",
    "PAPER_ABSORBERS",
    "SEAT_NAMES",
    "Absorber",
    "BusParameters",
    "ParameterError",
    "ValidityWarning",
    "assemble",
    "Bus",
    "build_bus",
    "load_absorbers",
    "save_absorbers",
    # modes and frequency response
    "ModalAnalysis",
    "frequency_response",
    "harmonic_road_response",
    "modal_analysis",
    "seat_displacement_amplitude",
    # roads, random vibration, comfort
    "ISO8608Road",
    "JohannessonRoad",
    "RoadProfile",
    "comfort_reaction",
    "vdv",
    "weighted_rms",
    "wk_filter",
    "wk_weighting",
    "ComfortMap",
    "comfort_map",
    "SweepResult",
    "SweepInterrupted",
    "comfort_sweep",
    "compare_methods",
    "iso8608_road",
    "paper_road",
    "response_psd",
    "road_shaping_filter",
    "seat_rms",
    "simulate",
    "spectral_rms",
    "synthesize",
    "wheelbase_delay",
    # design
    "DesignResult",
    "h2_absorbers",
    "hinf_absorbers",
    "mass_trade_study",
    "paper_optimization",
    "peak_seat_amplitude",
    "seat_design",
    "weighted_acceleration_sensitivity",
    # control
    "LQRWeights",
    "SensorNoise",
    "UnstableClosedLoop",
    "compare_strategies",
    "equip",
    "lqg_design",
    "lqr_design",
    "passive_absorber",
    "passive_seat",
    "semi_active_absorber",
    "semi_active_damper",
]
