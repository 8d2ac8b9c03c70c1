"""``busctrl optimize --method h2|hinf|seat`` and ``busctrl sensitivity``."""

from __future__ import annotations

import json

import pytest

from busctrl.cli import main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_optimize_h2_json(capsys):
    doc = _json(capsys, ["optimize", "--method", "h2", "--objective", "acceleration", "--seats", "p1",
                         "--mass-kg", "10", "--starts", "0", "--json"])
    assert set(doc["absorbers"]) == {"p1"}  # one mass goes under the seats of the objective
    for a in doc["absorbers"].values():
        assert set(a) == {"mass_kg", "stiffness_N_m", "damping_N_s_m"} and a["mass_kg"] == 10.0
    assert set(doc["objective"]) == {"p1"}  # the designed seat (the others are not coupled)
    assert doc["objective"]["p1"]["after"] < doc["objective"]["p1"]["before"]
    assert doc["objective_unit"] == "m/s²"


def test_optimize_seat_table_and_saved_params(capsys, tmp_path):
    from busctrl.model.vehicle_io import load_vehicle, paper_bus

    path = tmp_path / "bus.toml"
    assert main(["optimize", "--method", "seat", "--seats", "p2", "--starts", "0", "--save-params", str(path)]) == 0
    out = capsys.readouterr().out
    assert "k_s [N/m]" in out and "p2" in out
    saved = load_vehicle(path)
    assert saved.seat("p2").stiffness != paper_bus().seat("p2").stiffness  # the designed seat
    assert saved.seat("p1") == paper_bus().seat("p1")  # untouched


@pytest.mark.parametrize("argv", [
    ["optimize", "--method", "hinf", "--objective", "weighted_acceleration"],
    ["optimize", "--method", "h2", "--mass-kg", "1,2"],
    ["optimize", "--method", "h2", "--seats", "rear"],
    ["optimize", "--method", "seat", "--max-stroke-rms-m", "0.01"],
    ["optimize", "--method", "h2", "--params", "coach-3axle", "--seats", "p1"],
    ["trade", "--params", "coach-3axle", "--seats", "r1a,nobody"],
    ["sensitivity", "--params", "coach-3axle", "--seats", "p2"],
    ["sensitivity", "--parameters", "p1_seat_damping"],
])
def test_optimize_bad_arguments_exit_2(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "error" in err and len(err.strip().splitlines()) == 1


def test_optimize_h2_on_the_coach_for_named_seats(capsys):
    doc = _json(capsys, ["optimize", "--method", "h2", "--params", "coach-3axle", "--seats", "r2a,r9d",
                         "--mass-kg", "6,9", "--starts", "0", "--json"])
    assert {s: a["mass_kg"] for s, a in doc["absorbers"].items()} == {"r2a": 6.0, "r9d": 9.0}
    assert set(doc["objective"]) == {"r2a", "r9d"}
    for v in doc["objective"].values():
        assert v["after"] < v["before"]


def test_sensitivity_json_and_plot(capsys, tmp_path):
    png = tmp_path / "sens.png"
    doc = _json(capsys, ["sensitivity", "--json", "--top", "3", "--plot", str(png)])
    assert len(doc["sensitivity"]) == 3
    assert set(doc["weighted_rms_m_s2"]) == {"driver", "p1", "p2"}
    from busctrl.model.vehicle_io import paper_bus

    assert all(row["parameter"] in paper_bus().parameter_paths() for row in doc["sensitivity"])  # paths
    assert png.stat().st_size > 1000


def test_sensitivity_on_the_coach_by_seat_and_path(capsys):
    doc = _json(capsys, ["sensitivity", "--params", "coach-3axle", "--seats", "r4b", "--json",
                         "--parameters", "axles.*.suspension_damping,seats.r4b.damping"])
    assert set(doc["weighted_rms_m_s2"]) == {"r4b"}
    assert {row["parameter"] for row in doc["sensitivity"]} == {
        "axles.steer.suspension_damping", "axles.drive.suspension_damping", "axles.tag.suspension_damping",
        "seats.r4b.damping"}


def test_trade_json_and_plot(capsys, tmp_path):
    png = tmp_path / "trade.png"
    doc = _json(capsys, ["trade", "--masses-kg", "5,10", "--seats", "p1", "--json", "--plot", str(png)])
    assert [r["mass_kg"] for r in doc["studies"]] == [5.0, 10.0]
    cuts = [r["reduction_percent"]["p1"] for r in doc["studies"]]
    assert 0 < cuts[0] < cuts[1]  # a heavier absorber does better
    assert png.stat().st_size > 1000


def test_trade_bad_masses(capsys):
    assert main(["trade", "--masses-kg", "5:1:1"]) == 2
    assert main(["trade", "--masses-kg", "0,5"]) == 2
