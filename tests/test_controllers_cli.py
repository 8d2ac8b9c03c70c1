"""busctrl compare: JSON layout and the acceptance block (one seat, one short road: fast)."""

from __future__ import annotations

import json

import pytest

from busctrl.cli import main
from busctrl.controllers.strategies import METRICS, STRATEGIES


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
    assert data["strategies"]["passive"]["p1"]["force_rms_N"] == 0.0
    assert "lqr_vs_best_passive_seat" in data["acceptance"]


@pytest.mark.parametrize("argv, msg", [(["--seats", "p9"], "p9"), (["--seeds", "0"], "seeds"),
                                       (["--plot", "x.pdf"], "png")])
def test_compare_bad_arguments(argv, msg, capsys):
    assert main(["compare", *argv]) == 2
    assert msg in capsys.readouterr().err
