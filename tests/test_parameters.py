"""Parameters: defaults from the paper, validation, TOML round trips."""

from __future__ import annotations

import json
import math
import os

import pytest

from busctrl import (
    PAPER_ABSORBERS,
    Absorber,
    BusParameters,
    ParameterError,
    Seat,
    build_bus,
    load_absorbers,
    paper_bus,
    save_absorbers,
)


def test_defaults_are_the_papers_tables():
    p = BusParameters()
    # Table 1 (geometry) and the per-side equivalent values of Tables 2-3.
    assert (p.front_axle_distance, p.rear_axle_distance) == (3.61, 2.04)
    assert p.wheelbase == pytest.approx(5.65, abs=1e-12)
    assert (p.driver_seat_x, p.driver_seat_y) == (5.45, 0.65)
    assert (p.p1_seat_x, p.p1_seat_y) == (0.50, -0.80)
    assert (p.p2_seat_x, p.p2_seat_y) == (-4.20, 0.40)
    assert (p.body_mass, p.body_roll_inertia, p.body_pitch_inertia) == (15890.0, 13000.0, 150000.0)
    assert (p.rear_suspension_stiffness, p.rear_suspension_damping) == (408650.0, 45973.0)
    assert p.seat("driver") == Seat("driver", x=5.45, y=0.65, mass=100.0, stiffness=10000.0, damping=750.0)


def test_every_field_has_a_unit():
    units = BusParameters.units()
    assert len(units) == len(BusParameters().as_dict()) == 36  # 7 inertial, 6 lengths, 8 suspension/tyre, 5 per seat
    assert all(units.values())


def test_a_seat_is_the_vehicles_seat_and_the_conversion_round_trips():
    p = BusParameters().replace(p1_seat_damping=300.0)
    v = p.to_vehicle()
    assert all(isinstance(p.seat(s), Seat) and p.seat(s) == v.seat(s) for s in ("driver", "p1", "p2"))
    assert BusParameters.from_vehicle(v) == p
    with pytest.raises(ParameterError, match=r"expected a busctrl\.Vehicle"):
        BusParameters.from_vehicle(p)  # type: ignore[arg-type]


def test_paper_absorbers_are_eq24_and_read_only():
    assert PAPER_ABSORBERS["driver"] == Absorber(15.0, 410.0, 10.0)
    assert PAPER_ABSORBERS["p1"] == PAPER_ABSORBERS["p2"] == Absorber(10.0, 620.0, 10.0)
    with pytest.raises(TypeError):
        PAPER_ABSORBERS["p1"] = Absorber(1.0, 1.0, 1.0)  # type: ignore[index]


def test_replace_returns_a_validated_copy():
    p = BusParameters()
    q = p.replace(driver_seat_stiffness=8000)
    assert q.driver_seat_stiffness == 8000.0 and p.driver_seat_stiffness == 10000.0
    assert p.without_suspension_damping().front_suspension_damping == 0.0
    assert p.without_suspension_damping().front_tyre_damping == p.front_tyre_damping


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"body_mass": -1.0}, r"body_mass = -1\.0 kg: must be a positive"),
        ({"body_mass": 0.0}, r"body_mass = 0\.0 kg"),
        ({"front_axle_mass": math.nan}, r"front_axle_mass = nan kg"),
        ({"body_pitch_inertia": math.inf}, r"body_pitch_inertia = inf kg·m²"),
        ({"rear_tyre_stiffness": -5.0}, r"rear_tyre_stiffness = -5\.0 N/m"),
        ({"front_suspension_damping": -1.0}, r"front_suspension_damping = -1\.0 N·s/m: must be a finite number >= 0"),
        ({"p1_seat_mass": "90"}, r"p1_seat_mass = '90' \(str\): expected a number in kg"),
        ({"p2_seat_damping": True}, r"p2_seat_damping = True \(bool\)"),
        ({"driver_seat_x": math.nan}, r"driver_seat_x = nan m: must be a finite number"),
        ({"front_axle_distance": 0.0}, r"front_axle_distance = 0\.0 m"),
        ({"p1_seat_x": 5.45, "p1_seat_y": 0.65}, r"p1_seat_x, p1_seat_y = \(5\.45, 0\.65\) m: the p1 seat"),
        ({"no_such_field": 1.0}, r"unknown BusParameters parameter\(s\) \['no_such_field'\]"),
    ],
)
def test_bad_bus_parameters_name_field_value_and_unit(changes, match):
    with pytest.raises(ParameterError, match=match):
        BusParameters().replace(**changes)


def test_absorber_as_json_is_plain_floats_with_si_names():
    doc = Absorber(10, 620, 0).as_json()
    assert doc == {"mass_kg": 10.0, "stiffness_N_m": 620.0, "damping_N_s_m": 0.0}
    assert all(type(v) is float for v in doc.values())
    assert json.loads(json.dumps(doc)) == doc


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mass": 0.0, "stiffness": 1.0, "damping": 1.0}, r"mass = 0\.0 kg"),
        ({"mass": 1.0, "stiffness": -1.0, "damping": 1.0}, r"stiffness = -1\.0 N/m"),
        ({"mass": 1.0, "stiffness": 1.0, "damping": math.nan}, r"damping = nan N·s/m"),
    ],
)
def test_bad_absorbers(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        Absorber(**kwargs)


def test_absorber_mapping_checks_seat_names():
    with pytest.raises(ParameterError, match=r"absorbers\['p3'\]: not a seat of 'paper bus'"):
        paper_bus().check_absorbers({"p3": PAPER_ABSORBERS["p1"]})
    with pytest.raises(ParameterError, match=r"absorbers\['p1'\] = 3: expected an Absorber"):
        paper_bus().check_absorbers({"p1": 3})


def test_parameter_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)


def test_toml_round_trip(tmp_path):
    p = BusParameters().replace(body_mass=12345.5, p2_seat_y=0.3)
    path = tmp_path / "bus.toml"
    p.to_toml(path)
    assert BusParameters.from_toml(path) == p
    assert list(tmp_path.iterdir()) == [path]  # no temporary files left behind


def test_toml_partial_file_takes_defaults(tmp_path):
    path = tmp_path / "bus.toml"
    path.write_text("[bus]\nbody_mass = 16000.0\n")
    assert BusParameters.from_toml(path) == BusParameters(body_mass=16000.0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("[bus]\nbody_mas = 1.0\n", r"unknown parameter\(s\) \['body_mas'\]"),
        ("[bus]\nbody_mass = 'heavy'\n", r"body_mass = 'heavy' \(str\)"),
        ("[bus]\nbody_mass = -3.0\n", r"body_mass = -3\.0 kg"),
        ("[bus\nbody_mass = 1\n", r"not valid TOML"),
    ],
)
def test_bad_toml_files(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=match):
        BusParameters.from_toml(path)


def test_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="no such parameter file"):
        BusParameters.from_toml(tmp_path / "nope.toml")


def test_write_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "bus.toml"
    BusParameters().to_toml(path)
    before = path.read_text()

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        BusParameters(body_mass=1.0).to_toml(path)
    assert path.read_text() == before  # the old file is intact
    assert list(tmp_path.iterdir()) == [path]  # and the temporary file is gone


def test_absorber_toml_round_trip(tmp_path):
    path = tmp_path / "abs.toml"
    save_absorbers(PAPER_ABSORBERS, path)
    assert load_absorbers(path) == dict(PAPER_ABSORBERS)
    path.write_text("[p1]\nmass = 10.0\nstiffness = 600.0\n")
    with pytest.raises(ParameterError, match=r"\[p1\] has unknown keys \[\] / missing keys \['damping'\]"):
        load_absorbers(path)
    path.write_text("[p4]\nmass = 10.0\nstiffness = 600.0\ndamping = 1.0\n")
    # absorber files name seats of any vehicle; the seat is checked where the absorber is hung
    with pytest.raises(ParameterError, match=r"absorbers\['p4'\]: not a seat"):
        build_bus(absorbers=load_absorbers(path))
