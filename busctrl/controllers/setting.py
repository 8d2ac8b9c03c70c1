"""What every strategy of one comparison shares: vehicle, seats, roads, settings and model caches.

:func:`busctrl.controllers.comparison.compare_strategies` builds one :class:`_Setting`;
each strategy (:data:`busctrl.controllers.registry.REGISTRY`) runs on it, so that all are
evaluated on the same vehicle, the same synthesized roads and the same road-driven models
(built once, cached).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np

from busctrl.analysis.covariance import road_driven_system
from busctrl.controllers.devices import seat_port_bus
from busctrl.controllers.lqg import SensorNoise
from busctrl.controllers.lqr import LQRWeights
from busctrl.controllers.plants import _reported
from busctrl.controllers.reference import reference_pade_order
from busctrl.controllers.semi_active import damping_range
from busctrl.design.h2 import absorber_masses, h2_absorbers
from busctrl.model.absorber import Absorber
from busctrl.model.vehicle import Vehicle
from busctrl.road.profiles import RoadProfile

__all__: list[str] = []


@dataclass
class _Setting:
    """Everything the strategies share: vehicle, seats, roads, settings and model caches."""

    vehicle: Vehicle
    seats: tuple[str, ...]
    road: Any
    t: np.ndarray
    fs: float
    settle_s: float
    road_profiles: list[RoadProfile]
    seeds: tuple[int, ...]
    noise: SensorNoise
    lqr_weights: LQRWeights
    semi_active_law: str
    semi_active_on_off: bool
    optimal_absorbers: dict[str, Absorber] | None
    sensor_seats: tuple[str, ...] = ()
    models: dict[Any, ct.StateSpace] = field(default_factory=dict)
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def n0(self) -> int:
        """Samples cut from the start of each record (``settle_s`` at ``fs``)."""
        return round(self.settle_s * self.fs)

    @property
    def profiles(self) -> list[np.ndarray]:
        """The road inputs of each seed, shape (2·n_wheels, n_t) [m, m/s]."""
        return [p.as_inputs() for p in self.road_profiles]

    def bus(self, vehicle: Vehicle | None = None, absorbers: Mapping[str, Absorber] | None = None) -> ct.StateSpace:
        """The seat-port bus with the outputs of the reported and the sensed seats only."""
        v = self.vehicle if vehicle is None else vehicle
        observed = set(self.seats) | set(self.sensor_seats)  # the LQG may read seats it does not equip
        return _reported(seat_port_bus(v, absorbers), [x for x in v.seat_names if x in observed], v)

    def model(self, vehicle: Vehicle | None = None, absorbers: Mapping[str, Absorber] | None = None
              ) -> ct.StateSpace:
        """The road-driven *design* model of the vehicle (default Padé orders; cached): for design only."""
        v = self.vehicle if vehicle is None else vehicle
        key = (v, tuple((absorbers or {}).items()))
        if key not in self.models:
            self.models[key] = road_driven_system(self.bus(v, absorbers), self.road, vehicle=v)
        return self.models[key]

    @property
    def reference_order(self) -> int:
        """The Padé order of every delayed axle in the reference plant's covariance
        (:func:`busctrl.controllers.reference.reference_pade_order`)."""
        return reference_pade_order(self.vehicle, float(self.road.speed))

    def reference(self, vehicle: Vehicle | None = None, absorbers: Mapping[str, Absorber] | None = None,
                  bus: ct.StateSpace | None = None) -> ct.StateSpace:
        """The reference plant every strategy is scored on: the road-driven model at :attr:`reference_order` (cached).

        ``bus``: score this plant (the vehicle with linear devices) instead of the seat-port bus.
        """
        v = self.vehicle if vehicle is None else vehicle
        if bus is not None:
            return road_driven_system(bus, self.road, vehicle=v, pade_order=self.reference_order)
        key = ("reference", v, tuple((absorbers or {}).items()))
        if key not in self.models:
            self.models[key] = road_driven_system(self.bus(v, absorbers), self.road, vehicle=v,
                                                  pade_order=self.reference_order)
        return self.models[key]

    def damping_range(self, seat: str) -> tuple[float, float]:
        """The semi-active damping range of ``seat`` [N·s/m] (cached)."""
        if seat not in self.ranges:
            self.ranges[seat] = damping_range(seat, self.vehicle)
        return self.ranges[seat]

    def absorbers(self) -> dict[str, Absorber]:
        """The H2-optimal absorbers of the reported seats (designed once)."""
        if self.optimal_absorbers is None:
            masses = absorber_masses(None, list(self.seats), self.vehicle)  # the paper's masses
            design = h2_absorbers(self.vehicle, masses=masses, seats=list(self.seats), n_starts=0)
            self.optimal_absorbers = dict(design.absorbers)
        return self.optimal_absorbers
