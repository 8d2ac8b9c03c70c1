"""Seat devices and controllers: passive, semi-active, LQR, LQG and H∞, and their comparison.

Not named ``control`` on purpose: that would shadow python-control.

Modules
-------
:mod:`~busctrl.controllers.devices`
    The seat-device interface (:class:`SeatDevice`, :func:`equip`) and passive devices.
:mod:`~busctrl.controllers.semi_active`
    Skyhook, groundhook, hybrid (continuous / on-off) and clipped-optimal dampers.
:mod:`~busctrl.controllers.lqr`, :mod:`~busctrl.controllers.lqg`, :mod:`~busctrl.controllers.hinf`
    Active seat actuators: full-state LQR, LQG with a filterpy Kalman filter, and an H∞
    output-feedback controller on a generalized plant (:func:`generalized_plant`).
:mod:`~busctrl.controllers.riccati`
    Riccati solutions checked by their residuals (scipy first, SLICOT as fallback).
:mod:`~busctrl.controllers.discretization`
    Exact sampling: zero/first-order holds and the sampled white-noise covariance (Van Loan).
:mod:`~busctrl.controllers.sampled`
    Sampled (discrete-time) and stepped (nonlinear, stateful) seat devices, and the
    covariance of a loop closed by linear sampled devices.
:mod:`~busctrl.controllers.stepping`
    Fixed-step closed-loop simulation of the bus with per-step controllers and seat devices.
:mod:`~busctrl.controllers.strategies`, :mod:`~busctrl.controllers.compare`
    The comparison behind ``busctrl compare`` (a registry of named strategies; your own
    devices by mapping) and its presentation.
"""

from busctrl.controllers.devices import (
    SeatDevice,
    as_seat_device,
    equip,
    passive_absorber,
    passive_seat,
    seat_port_bus,
)
from busctrl.controllers.hinf import HinfDesign, HinfWeights, generalized_plant, hinf_design
from busctrl.controllers.lqg import LQGDesign, SensorNoise, lqg_closed_loop, lqg_design
from busctrl.controllers.lqr import LQRDesign, LQRWeights, UnstableClosedLoop, closed_loop, lqr_design
from busctrl.controllers.semi_active import semi_active_absorber, semi_active_damper
from busctrl.controllers.stepping import simulate_devices
from busctrl.controllers.strategies import REGISTRY, STRATEGIES, Comparison, Strategy, compare_strategies

__all__ = [
    "SeatDevice", "as_seat_device", "equip", "passive_seat", "passive_absorber", "seat_port_bus",
    "semi_active_damper", "semi_active_absorber", "simulate_devices",
    "LQRWeights", "LQRDesign", "lqr_design", "closed_loop", "UnstableClosedLoop",
    "SensorNoise", "LQGDesign", "lqg_design", "lqg_closed_loop",
    "HinfWeights", "HinfDesign", "generalized_plant", "hinf_design",
    "STRATEGIES", "REGISTRY", "Strategy", "Comparison", "compare_strategies",
]
