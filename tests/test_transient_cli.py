"""``busctrl simulate`` with nonlinear elements and speed lists; refusals of bad tables."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _cli import assert_refused

from busctrl.analysis.shock import transient_metrics
from busctrl.analysis.transient import simulate_transient
from busctrl.cli import main
from busctrl.model.vehicle_io import load_vehicle, paper_bus, vehicle_from_dict
from busctrl.road.driven import ProfileRoad
from busctrl.road.spec import make_road

HUMP = "hump:shape=circular,length=3.7,height=0.075,at=3"


def _write(tmp_path, edit) -> str:
    data = paper_bus().to_dict()
    edit(data)
    path = tmp_path / "bus.toml"
    vehicle_from_dict(data).to_toml(path) if _valid(data) else path.write_text(_toml(data))
    return str(path)


def _valid(data) -> bool:
    try:
        vehicle_from_dict(data)
    except ValueError:
        return False
    return True


def _toml(data) -> str:
    """A minimal TOML writer for a vehicle dict (the library refuses to write an invalid one)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(float(v))

    lines = [f"name = {value(data['name'])}", "[body]"] + [f"{k} = {value(v)}" for k, v in data["body"].items()]
    for table in ("axles", "seats"):
        for part in data[table]:
            lines += [f"[[{table}]]"] + [f"{k} = {value(v)}" for k, v in part.items()]
    return "\n".join(lines) + "\n"


def stops(data):
    for a in data["axles"]:
        a["bump_stop"] = {"clearance": 0.025, "stiffness": 2.0e6}
    data["seats"][0]["end_stop"] = {"clearance": 0.03, "stiffness": 5.0e5}


@pytest.mark.parametrize("edit, needles", [
    (lambda d: d["axles"][1].update(damper_curve=[[-1.0, -900.0], [0.0, 0.0], [0.5, -10.0]]),
     ["axles[1] (rear).damper_curve row 2", "must not decrease"]),
    (lambda d: d["axles"][0].update(damper_curve=[[-1.0, -900.0], [0.0, 100.0], [1.0, 900.0]]),
     ["axles[0] (front).damper_curve", "(0, 0)"]),
    (lambda d: d["axles"][0].update(spring_curve=[[0.0, 1.0], [0.0, 2.0]]),
     ["axles[0] (front).spring_curve row 1", "increase strictly"]),
    (lambda d: d["seats"][2].update(end_stop={"clearance": -0.05, "stiffness": 5.0e5}),
     ["seats[2] (p2).end_stop.clearance", "-0.05", "positive"]),
    (lambda d: d["axles"][0].update(bump_stop={"clearance": 0.05}),
     ["axles[0] (front).bump_stop", "stiffness"]),
    (lambda d: d["axles"][0].update(tyre_lift_off="yes"), ["axles[0] (front).tyre_lift_off"]),
])
def test_bad_tables_exit_2_naming_element_key_and_row(tmp_path, capsys, edit, needles):
    path = _write(tmp_path, edit)
    assert_refused(capsys, ["simulate", "--params", path, "--road", HUMP, "--duration", "1"], *needles)


def test_simulate_uses_the_nonlinear_engine_and_says_so(tmp_path, capsys):
    path = _write(tmp_path, stops)
    assert main(["simulate", "--params", path, "--road", HUMP, "--speed-kmh", "25", "--duration", "2.5"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("engine: nonlinear") and "end_stop_driver: in contact" in out
    assert main(["simulate", "--params", path, "--road", HUMP, "--speed-kmh", "25", "--duration", "2.5",
                 "--linear"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("engine: linear (--linear") and "in contact" not in out


def test_speeds_json_matches_the_library(tmp_path, capsys):
    path = _write(tmp_path, stops)
    argv = ["simulate", "--params", path, "--road", HUMP, "--duration", "2.5", "--speeds-kmh", "15,30", "--json"]
    assert main(argv) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["engine"] == "nonlinear" and [r["speed_kmh"] for r in printed["runs"]] == [15.0, 30.0]
    vehicle = load_vehicle(path)
    road = make_road(HUMP, 30 / 3.6, vehicle=vehicle, seed=0, what="--road")
    assert isinstance(road, ProfileRoad)
    t = np.arange(0, 2501) / 1000.0
    resp = simulate_transient(vehicle, road.drive(t, vehicle))
    lib = transient_metrics(resp)
    # the same computation twice in one process: equal to round-off (BLAS summation order)
    for seat in vehicle.seat_names:
        for key, value in lib[seat].items():
            got = printed["runs"][1]["seats"][seat][key]
            assert got == (pytest.approx(value, rel=1e-9) if isinstance(value, float) else value), (seat, key)
    # a slower pass over the hump shakes the seats less: peak acceleration grows with speed here
    assert printed["runs"][0]["seats"]["driver"]["acceleration_peak_m_s2"] < \
        printed["runs"][1]["seats"]["driver"]["acceleration_peak_m_s2"]


def test_speeds_refused(capsys):
    assert_refused(capsys, ["simulate", "--speeds-kmh", "10,-5"], "--speeds-kmh", "-5")
