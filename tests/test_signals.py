"""busctrl.signals: the one unit table, checked against the signals the bus really has."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import busctrl
from busctrl import PAPER_ABSORBERS, build_bus
from busctrl.analysis.covariance import road_driven_system
from busctrl.analysis.frequency import HARMONIC_ROAD_INPUT
from busctrl.controllers import equip, passive_seat
from busctrl.controllers.devices import seat_port_bus
from busctrl.metrics import METRICS
from busctrl.plots.frequency import bode
from busctrl.road.profiles import paper_road
from busctrl.signals import signal_unit

SI_UNITS = {"m", "m/s", "m/s²", "N", "rad", "rad/s", "rad/s²"}


def _systems():
    """The systems whose labels the table must know: bare, seat-port and road-driven bus, with and
    without the paper's absorbers, and a bus equipped with a seat device (its force an output)."""
    out = {}
    for tag, absorbers in (("", None), ("_absorbers", PAPER_ABSORBERS)):
        out[f"build_bus{tag}"] = build_bus(absorbers=absorbers)
        out[f"seat_port_bus{tag}"] = seat_port_bus(absorbers=absorbers)
        out[f"road_driven{tag}"] = road_driven_system(seat_port_bus(absorbers=absorbers), paper_road())
    out["equip"] = equip({"p1": passive_seat(40e3, 2000.0)}, absorbers=PAPER_ABSORBERS)
    return out


@pytest.fixture(scope="module")
def systems():
    return _systems()


def test_every_output_label_has_an_si_unit(systems):
    missing = {name: [o for o in sys.output_labels if signal_unit(o) not in SI_UNITS]
               for name, sys in systems.items()}
    assert not any(missing.values()), missing


def test_the_labels_cover_every_family_of_outputs(systems):
    # the systems above do produce the names the table is for (else the test above proves little)
    labels = {o for sys in systems.values() for o in sys.output_labels}
    for prefix in ("z_", "v_", "a_", "aw_", "travel_", "travel_rate_", "z_base_", "v_base_", "a_base_",
                   "z_absorber_", "v_absorber_", "stroke_", "stroke_rate_", "roll_", "pitch_", "force_",
                   "deflection_susp_", "deflection_tyre_", "road_", "road_rate_"):
        assert any(o.startswith(prefix) for o in labels), prefix


def test_every_input_label_has_a_unit(systems):
    for sys in systems.values():
        for i in sys.input_labels:
            assert signal_unit(i) in SI_UNITS | {"√Hz"}, i


@pytest.mark.parametrize(("name", "unit"), [
    ("z_driver", "m"), ("v_p1", "m/s"), ("a_p2", "m/s²"), ("a_base_driver", "m/s²"), ("aw_driver", "m/s²"),
    ("aw_p1", "m/s²"), ("travel_p1", "m"), ("travel_rate_p1", "m/s"), ("stroke_p1", "m"),
    ("stroke_rate_p1", "m/s"), ("stroke_rate_driver", "m/s"), ("z_absorber_p2", "m"), ("v_absorber_p2", "m/s"),
    ("deflection_tyre_front_left", "m"), ("deflection_susp_rear_right", "m"), ("z_front_axle", "m"),
    ("roll_rear_axle", "rad"), ("pitch_body", "rad"), ("force_p1", "N"), ("force_absorber_p1", "N"),
    ("road_front_left", "m"), ("road_rate_rear_right", "m/s"), (HARMONIC_ROAD_INPUT, "m"),
    ("noise_left", "√Hz"),
])
def test_units_of_named_signals(name, unit):
    assert signal_unit(name) == unit


def test_families_have_their_unit(systems):
    labels = {o for sys in systems.values() for o in sys.output_labels}
    for prefix, unit in (("stroke_rate_", "m/s"), ("aw_", "m/s²"), ("a_", "m/s²")):
        named = [o for o in labels if o.startswith(prefix)]
        assert named and all(signal_unit(o) == unit for o in named), (prefix, named)


def test_unknown_names_give_the_documented_empty_unit():
    for name in ("perf_aw_driver", "sensor_noise_a_p1", "estimate_z_body", "", "harmonic_roads"):
        assert signal_unit(name) == ""


def test_the_table_agrees_with_the_metric_units():
    # an RMS or peak of bus output <prefix>_<seat> has the output's unit
    for m in METRICS.values():
        if m.output is not None and ("_rms_" in m.key or "_peak_" in m.key):
            assert signal_unit(f"{m.output}_driver") == m.unit, m.key


def test_there_is_one_signal_unit_in_the_package():
    root = Path(busctrl.__file__).parent
    defined = [str(path.relative_to(root)) for path in sorted(root.rglob("*.py"))
               for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
               if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name == "signal_unit"]
    assert defined == ["signals.py"]


def test_bode_labels_its_magnitude_from_the_table(systems):
    omega = np.logspace(0, 2, 20)
    sys = systems["road_driven_absorbers"]
    for inp, out, label in (("force_absorber_p1", "stroke_rate_p1", "(m/s)/N"),  # was m/N
                            ("noise_left", "aw_driver", "(m/s²)/√Hz"),             # was -
                            ("force_p1", "a_p1", "(m/s²)/N")):
        cplt = bode(sys, [inp], [out], omega)
        assert cplt.axes[0, 0].get_ylabel() == f"magnitude [{label}]"
    cplt = bode(systems["build_bus"], [HARMONIC_ROAD_INPUT], ["pitch_body"], omega)
    assert cplt.axes[0, 0].get_ylabel() == "magnitude [rad/m]"
