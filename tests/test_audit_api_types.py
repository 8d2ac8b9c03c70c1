"""API types: a wrong type or an impossible value is refused naming the argument (never run as something else)."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl import synthesize
from busctrl.analysis.simulation import simulate
from busctrl.analysis.sweep import comfort_sweep
from busctrl.design.h2 import h2_absorbers
from busctrl.errors import ParameterError
from busctrl.model.bus import build_bus
from busctrl.model.vehicle_io import example_vehicle, load_vehicle
from busctrl.road.profiles import paper_road


def test_comfort_sweep_speeds_as_a_string_is_refused():
    with pytest.raises(ParameterError, match=r"speeds_kmh = '85'.*not a string"):
        comfort_sweep(speeds_kmh="85", executor="serial")  # was run at 8 and 5 km/h


def test_comfort_sweep_one_seat_as_a_string():
    rows = comfort_sweep(seats="p1", speeds_kmh=80, executor="serial").rows
    assert rows["seat"].tolist() == ["p1"]  # was iterated as the seats 'p' and '1'


def test_comfort_sweep_timeout_must_be_positive():
    with pytest.raises(ParameterError, match="timeout_s = -1"):
        comfort_sweep(timeout_s=-1, executor="serial")


def test_with_values_wildcard_is_named():
    v = example_vehicle("paper")
    with pytest.raises(ParameterError, match=r"'seats\.\*\.damping': a pattern naming 3 parameters"):
        v.with_values({"seats.*.damping": 1.0})


def test_negative_seed_is_refused():
    t = np.arange(0.0, 2.0, 0.005)
    with pytest.raises(ParameterError, match="seed = -1"):
        synthesize(paper_road(), t, rng=-1)


def test_simulate_infinite_initial_state_is_refused():
    bus = build_bus()
    profile = synthesize(paper_road(), np.arange(0.0, 2.0, 0.005), rng=0)
    with pytest.raises(ParameterError, match=r"x0 = inf .*must be finite"):
        simulate(bus, profile, x0=np.full(bus.nstates, np.inf), outputs=["z_p1"])


def test_h2_start_must_give_an_absorber_per_seat():
    with pytest.raises(ParameterError, match=r"start = .*'driver'"):
        h2_absorbers(start={"p1": 5}, n_starts=0)  # was KeyError 'driver'


def test_load_vehicle_of_an_int_is_not_a_file_descriptor():
    with pytest.raises(ParameterError, match="path = 5: expected a vehicle file name"):
        load_vehicle(5)  # would have read (and closed) file descriptor 5
