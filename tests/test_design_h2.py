"""H2-optimal absorbers on the damped bus: acceptance, local optimality, stroke bound, trade study."""

from __future__ import annotations

import numpy as np
import pytest
from oracles import rebuilt_seat_rms

from busctrl.design.coupling import SpectralEvaluator
from busctrl.design.h2 import (
    DAMPING_RATIO_BOUNDS,
    TUNING_BOUNDS_HZ,
    _absorber_variables,
    h2_absorbers,
)
from busctrl.design.trade import mass_trade_study
from busctrl.errors import ParameterError
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.parameters import SEAT_NAMES
from busctrl.model.vehicle_io import example_vehicle


@pytest.fixture(scope="module")
def evaluator() -> SpectralEvaluator:
    return SpectralEvaluator()  # the paper's damped bus, road and speed


@pytest.fixture(scope="module")
def acceleration_design(evaluator):
    # the acceptance design: the paper's masses, RMS acceleration of all three seats
    return h2_absorbers(objective="acceleration", evaluator=evaluator, n_starts=1)


def test_acceptance_h2_beats_eq24(evaluator, acceleration_design):
    d = acceleration_design
    paper = evaluator.rms(PAPER_ABSORBERS, quantities=("acceleration_rms_m_s2",))
    for seat, factor in (("driver", 3.0), ("p1", 5.0), ("p2", 5.0)):
        before = d.before[seat]
        eq24_cut = before - paper[seat]["acceleration_rms_m_s2"]
        h2_cut = before - d.after[seat]
        assert eq24_cut > 0
        assert h2_cut >= factor * eq24_cut, (seat, h2_cut / eq24_cut)
    assert {s: a.mass for s, a in d.absorbers.items()} == {s: a.mass for s, a in PAPER_ABSORBERS.items()}


def test_result_is_a_local_optimum(evaluator, acceleration_design):
    d = acceleration_design
    key = "acceleration_rms_m_s2"

    def total(absorbers):
        v = evaluator.rms(absorbers, quantities=(key,))
        return sum(v[s][key] for s in SEAT_NAMES)

    best = total(d.absorbers)
    assert best == pytest.approx(d.objective_after, rel=1e-12)
    bounds = np.log([TUNING_BOUNDS_HZ, DAMPING_RATIO_BOUNDS])
    for seat, ab in d.absorbers.items():
        x = np.array(_absorber_variables(ab))
        for j in range(2):
            for step in (-0.01, 0.01):  # ±1 % in f_a or ζ_a
                y = x.copy()
                y[j] += step
                if not bounds[j, 0] <= y[j] <= bounds[j, 1]:
                    continue
                omega = 2 * np.pi * np.exp(y[0])
                trial = dict(d.absorbers)
                trial[seat] = type(ab)(ab.mass, ab.mass * omega**2, 2 * np.exp(y[1]) * ab.mass * omega)
                # a ±1 % step from a converged optimum raises J; 1e-10 allows the optimiser's ftol
                assert total(trial) >= best * (1 - 1e-10), (seat, j, step)


def test_classical_start_reaches_the_best_optimum(acceleration_design):
    # there are other local optima (a random start can end in one), which is why several
    # starts run; the classical H2 tuning of each absorber to its seat finds the best one
    funs = [s["fun"] for s in acceleration_design.starts]
    assert funs[0] == pytest.approx(min(funs), abs=1e-9)
    assert acceleration_design.optimizer_result.fun == pytest.approx(min(funs), abs=1e-12)


def test_stroke_bound_respected(evaluator, acceleration_design):
    bound = 0.01  # m; the unconstrained driver absorber strokes ~23 mm RMS
    assert acceleration_design.stroke_rms_m["driver"] > bound
    d = h2_absorbers(objective="acceleration", evaluator=evaluator, n_starts=0, max_stroke_rms_m=bound)
    for seat, stroke in d.stroke_rms_m.items():
        assert stroke <= bound * (1 + 1e-6), seat  # SLSQP constraint tolerance
    assert d.stroke_rms_m["driver"] == pytest.approx(bound, rel=1e-4)  # active
    assert d.objective_after >= acceleration_design.objective_after * (1 - 1e-9)  # a bound cannot help


def test_single_seat_objective_and_weights(evaluator):
    d = h2_absorbers(evaluator=evaluator, seats={"p1": 2.0}, masses={"p1": 10.0}, n_starts=0)
    assert set(d.absorbers) == {"p1"}
    assert d.objective_after == pytest.approx(2.0 * d.after["p1"], rel=1e-12)
    assert d.after["p1"] < 0.7 * d.before["p1"]  # weighted acceleration cut by more than 30 %
    doc = d.as_json()
    assert set(doc["objective"]) == set(SEAT_NAMES)
    assert doc["absorbers"]["p1"]["mass_kg"] == 10.0


def test_mass_trade_study_monotone(evaluator):
    study = mass_trade_study(None, [4.0, 10.0], objective="acceleration", evaluator=evaluator,
                             n_starts=0, progress=False)
    for seat in SEAT_NAMES:  # more mass, more reduction (the optimum at m also exists at m' > m, nearly)
        assert np.all(np.diff(study.reduction_percent[seat]) > 0), seat
    assert study.designs[-1].after["p1"] == pytest.approx(
        h2_absorbers(masses=10.0, objective="acceleration", evaluator=evaluator, n_starts=0).after["p1"], rel=1e-5)


@pytest.mark.parametrize("kwargs, match", [
    ({"objective": "jerk"}, "objective"),
    ({"masses": -1.0}, "mass"),
    ({"masses": [1.0, 2.0]}, "masses"),
    ({"seats": ["rear"]}, "seat"),
    ({"max_stroke_rms_m": 0.0}, "max_stroke_rms_m"),
])
def test_bad_input(evaluator, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        h2_absorbers(evaluator=evaluator, n_starts=0, **kwargs)


def test_h2_on_the_coach_for_two_named_seats_equals_the_rebuilt_coach():
    # any vehicle, any seats: two passenger seats of the three-axle coach, only those two coupled
    coach = example_vehicle("coach-3axle")
    seats = ["r3b", "r11d"]
    key = "weighted_acceleration_rms_m_s2"
    d = h2_absorbers(coach, seats=seats, masses=8.0, n_starts=0, n_freq=401)
    assert d.vehicle == coach
    assert list(d.absorbers) == seats and list(d.before) == seats
    assert all(a.mass == 8.0 for a in d.absorbers.values())
    # the oracle: the whole coach (54 seats, three axles) built with control.interconnect
    ev = SpectralEvaluator(coach, n_freq=401, ports=seats)
    before, after = rebuilt_seat_rms(ev, None), rebuilt_seat_rms(ev, d.absorbers)
    for s in seats:
        assert d.before[s] == pytest.approx(before[s][key], rel=1e-9)  # exact algebra both ways: round-off
        assert d.after[s] == pytest.approx(after[s][key], rel=1e-9)
        assert d.stroke_rms_m[s] == pytest.approx(after[s]["stroke_rms_m"], rel=1e-9)
        assert d.after[s] < 0.9 * d.before[s]  # a tuned 8 kg absorber helps every designed seat
    assert d.objective_after == pytest.approx(sum(after[s][key] for s in seats), rel=1e-9)


def test_coach_seat_selection_errors_name_the_seat():
    coach = example_vehicle("coach-3axle")
    with pytest.raises(ParameterError, match="p1"):
        h2_absorbers(coach, seats=["p1"], n_starts=0, n_freq=101)
    ev = SpectralEvaluator(coach, n_freq=101, ports=["r1a"])
    with pytest.raises(ParameterError, match="ports"):
        h2_absorbers(seats=["r2a"], evaluator=ev, n_starts=0)
    with pytest.raises(ParameterError, match="one per seat"):
        h2_absorbers(coach, seats=["r1a", "r2a"], masses=[5.0, 6.0, 7.0], n_starts=0, n_freq=101)
