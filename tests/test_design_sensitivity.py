"""Analytic (adjoint) sensitivities against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl.design.coupling import SpectralEvaluator
from busctrl.design.sensitivity import finite_difference_sensitivity, weighted_acceleration_sensitivity
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.model.vehicle_io import example_vehicle, paper_bus


@pytest.fixture(scope="module")
def evaluator() -> SpectralEvaluator:
    return SpectralEvaluator(n_freq=601)


@pytest.mark.parametrize("absorbers", [None, PAPER_ABSORBERS])
def test_analytic_equals_finite_differences(evaluator, absorbers):
    result = weighted_acceleration_sensitivity(Bus(absorbers=absorbers or {}), evaluator=evaluator)
    scale = np.abs(result.sensitivity).max()
    for i, name in enumerate(result.parameters):
        fd = finite_difference_sensitivity(evaluator, name, absorbers)
        for j, seat in enumerate(SEAT_NAMES):
            # central differences with step 1e-4 p have truncation error ~1e-8 relative; 1e-4 of
            # the value (or of the largest sensitivity, for values near zero) is the bound
            assert result.sensitivity[i, j] == pytest.approx(fd[seat], rel=1e-4, abs=1e-4 * scale), (name, seat)


def test_table_sorted_and_plot(evaluator):
    result = weighted_acceleration_sensitivity(evaluator=evaluator)
    rows = result.sorted_rows()
    mags = [max(abs(v) for v in s.values()) for _, s in rows]
    assert mags == sorted(mags, reverse=True)
    assert len(rows) == len(result.parameters) == len(result.values)
    assert "seats.p1.stiffness" in result.table(5)
    assert set(result.parameters) == {q for q in paper_bus().parameter_paths() if not q.endswith("empty_mass")}
    fig = result.plot(top=5)
    assert len(fig.axes[0].patches) == 5 * len(SEAT_NAMES)
    doc = result.as_json()
    assert doc["sensitivity"][0]["parameter"] == rows[0][0]


def test_a_seat_is_insensitive_to_another_seats_cushion(evaluator):
    # the driver's cushion barely loads the 15.9 t body: p2's comfort cannot depend on it
    result = weighted_acceleration_sensitivity(evaluator=evaluator, parameters=["seats.driver.stiffness"])
    assert result.parameters == ("seats.driver.stiffness",)
    assert abs(result.sensitivity[0, result.seats.index("p2")]) < 0.01
    assert result.sensitivity[0, result.seats.index("driver")] > 0.1  # a stiffer seat transmits more


def test_coach_paths_equal_finite_differences():
    # three axles (the steer axle's position delays the two others), 54 seats: a few paths, three seats
    coach = example_vehicle("coach-3axle")
    ev = SpectralEvaluator(coach, n_freq=601, ports=())
    seats = ["driver", "r5c", "r13e"]
    paths = ["body.mass", "body.pitch_inertia", "axles.steer.x", "axles.tag.x", "axles.drive.suspension_damping",
             "axles.tag.tyre_stiffness", "seats.r5c.damping", "seats.r5c.x", "seats.r13e.y", "seats.r6a.mass"]
    result = weighted_acceleration_sensitivity(Bus(coach, {"r5c": PAPER_ABSORBERS["p1"]}), seats=seats,
                                               parameters=paths, evaluator=ev)
    assert result.seats == tuple(seats) and set(result.parameters) == set(paths)
    scale = np.abs(result.sensitivity).max()
    for i, name in enumerate(result.parameters):
        fd = finite_difference_sensitivity(ev, name, {"r5c": PAPER_ABSORBERS["p1"]}, seats=seats)
        for j, seat in enumerate(seats):
            assert result.sensitivity[i, j] == pytest.approx(fd[seat], rel=1e-4, abs=1e-4 * scale), (name, seat)
    # the steer axle's position matters (pitch lever and every other axle's delay)
    assert abs(result.sensitivity[result.parameters.index("axles.steer.x")]).max() > 0.01


def test_patterns_expand_and_unknown_paths_are_refused(evaluator):
    from busctrl.errors import ParameterError

    result = weighted_acceleration_sensitivity(evaluator=evaluator, parameters="seats.*.damping")
    assert result.parameters == ("seats.driver.damping", "seats.p1.damping", "seats.p2.damping")
    with pytest.raises(ParameterError, match="p1_seat_stiffness"):
        weighted_acceleration_sensitivity(evaluator=evaluator, parameters=["p1_seat_stiffness"])
