"""Uncertain passengers: parameter ranges, each strategy's worst case over them, margins and a robust design.

The worst case is checked against the tests' own 15-point grid of the same evaluation (the strategy
designed once for the nominal occupant and run unchanged at every mass), and the reported mass
must reproduce the reported value.
"""

from __future__ import annotations

import numpy as np
import pytest

from busctrl.controllers.comparison import _setting_for
from busctrl.controllers.robust import robust_seat_design
from busctrl.controllers.uncertainty import parse_range, strategy_evaluator, worst_case, worst_case_comparison
from busctrl.errors import ParameterError
from busctrl.model.vehicle_io import paper_bus
from busctrl.road.profiles import paper_road

V = paper_bus()
MASS = "seats.p1.mass=50:120"


def test_parse_range_forms_and_refusals():
    p = parse_range(MASS, V)
    assert (p.path, p.low, p.high, p.nominal, p.unit) == ("seats.p1.mass", 50.0, 120.0, V.value("seats.p1.mass"), "kg")
    b = parse_range("body.mass=±10%", V)
    m = V.value("body.mass")
    assert b.low == pytest.approx(0.9 * m, rel=1e-12) and b.high == pytest.approx(1.1 * m, rel=1e-12)
    assert parse_range("body.mass=+-10%", V) == b
    for bad, needle in (("seats.p1.mass", "PATH=LOW:HIGH"), ("seats.p1.mass=120:50", "LOW < HIGH"),
                        ("seats.p1.mass=a:b", "neither"), ("seats.p9.mass=50:120", "p9")):
        with pytest.raises(ParameterError, match=needle):
            parse_range(bad, V)


@pytest.mark.parametrize("strategy", ["semi_active_skyhook", "lqr"])
def test_worst_case_is_at_least_the_grid_worst_and_reproduces(strategy):
    # skyhook by simulation (one 5 s road, the same at every mass: a deterministic objective), LQR by
    # covariance on the reference plant; the search (5-point grid + bounded optimisation) must find a
    # value at least as bad as the worst of an independent 15-point grid (to 1e-9 relative: the same
    # deterministic evaluation), and the reported mass must give the reported value again.
    st, _ = _setting_for(["p1"], strategies=[strategy], seeds=(1,), duration_s=5.0)
    evaluate, _ = strategy_evaluator(st, strategy, strategy)
    p = parse_range(MASS, V)
    wc = worst_case(evaluate, V, [p], ["p1"], name=strategy, n_grid=5)
    (mass,), pt = wc.worst["p1"]
    grid = [evaluate(V.with_values({p.path: float(m)})).aw["p1"] for m in np.linspace(50.0, 120.0, 15)]
    assert pt.stable and not wc.unstable
    assert pt.aw["p1"] >= max(grid) * (1 - 1e-9)
    assert evaluate(V.with_values({p.path: mass})).aw["p1"] == pytest.approx(pt.aw["p1"], rel=1e-9)
    assert 50.0 <= mass <= 120.0 and wc.nominal.aw["p1"] <= pt.aw["p1"]
    if strategy == "lqr":  # a linear loop has a disk margin, at nominal and at the worst case
        assert 0 < wc.nominal.disk_margin and 0 < pt.disk_margin


def test_robust_design_beats_the_nominal_designs_worst_cases():
    # The multi-model seat feedback (three masses) against the same structure designed for the nominal
    # occupant, the best constant passive seat damping and the skyhook seat, all designed nominally and
    # scored over 50 to 120 kg: its worst case is the lowest, and it is stable over the whole range.
    p = parse_range(MASS, V)
    design = robust_seat_design("p1", p, vehicle=V, road=paper_road())
    assert np.max(design.cost) < np.max(design.nominal_cost)
    wc = worst_case_comparison(["p1"], vary=MASS, strategies={"robust": design.device(),
                                                              "nominal_feedback": design.nominal_device(),
                                                              "best_passive_seat": "best_passive_seat",
                                                              "semi_active_skyhook": "semi_active_skyhook"},
                               seeds=(1,), duration_s=5.0, n_grid=5)
    worst = {n: r.worst["p1"][1].aw["p1"] for n, r in wc.results.items()}
    assert not wc.results["robust"].unstable and wc.results["robust"].worst["p1"][1].stable
    for name in ("nominal_feedback", "best_passive_seat", "semi_active_skyhook"):
        assert worst["robust"] < worst[name], (name, worst)
    frame = wc.to_frame()
    assert set(frame["case"]) == {"nominal", "worst"} and "seats.p1.mass" in frame.columns


def test_clipped_optimal_is_refused_by_name():
    with pytest.raises(ParameterError, match="semi_active"):
        worst_case_comparison(["p1"], vary=MASS, strategies=["semi_active"], seeds=(1,), duration_s=5.0)
