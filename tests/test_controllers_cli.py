"""busctrl compare: JSON layout, plain comparisons, vehicle files (one seat, one short road: fast)."""

from __future__ import annotations

import json

import pytest
from _cli import assert_same_json

from busctrl.cli import main
from busctrl.controllers.evaluation import METRICS
from busctrl.controllers.registry import STRATEGIES


def test_compare_json(capsys, tmp_path):
    plot = tmp_path / "cmp.png"
    assert main(["compare", "--seats", "p1", "--seeds", "1", "--duration", "6", "--json", "--plot", str(plot)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["strategies"]) == set(STRATEGIES)
    for name in STRATEGIES:
        assert set(METRICS) <= set(data["strategies"][name]["p1"])
    assert plot.stat().st_size > 0
    lqr, bp = data["strategies"]["lqr"]["p1"], data["strategies"]["best_passive_seat"]["p1"]
    assert lqr["weighted_acceleration_rms_m_s2"] < bp["weighted_acceleration_rms_m_s2"]
    for name in ("semi_active", "semi_active_skyhook"):
        assert data["strategies"][name]["p1"]["mean_power_W"] > 0  # dissipative: absorbs power on average
        assert data["simulation"][name]["p1"]["min_absorbed_power_W"] >= 0.0  # ... and at every step
    assert data["strategies"]["passive"]["p1"]["force_rms_N"] == 0.0  # exact: a passive seat has no force, set 0.0
    # Plain relative differences, no verdicts: (1 − lqr/best)·100 from the printed numbers.
    assert data["reference"] == "best_passive_seat"
    pct = data["weighted_acceleration_lower_than_reference_percent"]["lqr"]["p1"]
    key = "weighted_acceleration_rms_m_s2"
    assert pct == pytest.approx(100 * (1 - lqr[key] / bp[key]))
    assert "acceptance" not in data and "PASS" not in json.dumps(data) and "FAIL" not in json.dumps(data)


def test_compare_json_is_as_json(capsys):
    from busctrl.controllers.comparison import compare_strategies

    argv = ["compare", "--seats", "p1", "--seeds", "1", "--duration", "5", "--strategies", "passive,best_passive_seat",
            "--json"]
    assert main(argv) == 0
    printed = json.loads(capsys.readouterr().out)
    comp = compare_strategies(["p1"], strategies=["passive", "best_passive_seat"], seeds=[1], duration_s=5.0)
    # the same structure and keys; numbers to 1e-9 (the best damping is a bounded scalar search)
    assert_same_json(printed, json.loads(json.dumps(comp.as_json())), rel=1e-9)


def test_compare_table_has_plain_comparisons(capsys):
    assert main(["compare", "--seats", "p1", "--seeds", "1", "--duration", "5",
                 "--strategies", "passive,best_passive_seat"]) == 0
    out = capsys.readouterr().out
    assert "passive is" in out and "% worse than best_passive_seat on p1" in out
    assert "PASS" not in out and "FAIL" not in out


def test_compare_vehicle_file(capsys):
    # A shipped vehicle by name, one of its seats.
    assert main(["compare", "--params", "coach-3axle", "--seats", "r3b", "--seeds", "1", "--duration", "5",
                 "--strategies", "passive,semi_active_skyhook", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["strategies"]["passive"]) == {"r3b"}
    assert "coach" in data["vehicle"]


@pytest.mark.parametrize("argv, msg", [(["--seats", "p9"], "p9"), (["--seeds", "0"], "seeds"),
                                       (["--plot", "x.pdf"], "png"), (["--strategies", "moonhook"], "moonhook"),
                                       (["--params", "coach-3axle", "--seats", "p1"], "p1")])
def test_compare_bad_arguments(argv, msg, capsys):
    assert main(["compare", *argv]) == 2
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err


def test_compare_sample_rate_reaches_the_simulation(capsys):
    assert main(["compare", "--seats", "p1", "--seeds", "1", "--duration", "5", "--sample-rate-hz", "400",
                 "--strategies", "passive", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["sample_rate_hz"] == 400.0


def test_compare_sensors_and_road_options(capsys):
    from busctrl.cli import main

    argv = ["compare", "--json", "--seats", "p1", "--strategies", "lqg", "--seeds", "1", "--duration", "6"]
    assert main(argv) == 0
    alone = json.loads(capsys.readouterr().out)
    assert main([*argv, "--sensors", "p1,p2"]) == 0
    both = json.loads(capsys.readouterr().out)
    assert alone["details"]["lqg"]["sensors"] == ["a_p1", "travel_p1", "a_base_p1"]
    assert {"a_p2", "travel_p2", "a_base_p2"} <= set(both["details"]["lqg"]["sensors"])
    # A Kalman filter that reads more sensors cannot estimate worse: the optimal loop's a_w does not grow.
    aw = [d["strategies"]["lqg"]["p1"]["weighted_acceleration_rms_m_s2"] for d in (alone, both)]
    assert aw[1] <= aw[0] * (1 + 1e-6)
    assert main([*argv, "--road", "iso-B", "--speed-kmh", "60"]) == 0
    iso = json.loads(capsys.readouterr().out)
    assert iso["strategies"]["lqg"]["p1"]["weighted_acceleration_rms_m_s2"] != aw[0]
    assert main([*argv, "--sensors", "p9"]) == 2
    assert "--sensors" in capsys.readouterr().err
