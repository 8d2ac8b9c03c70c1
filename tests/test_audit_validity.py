"""Validity: every answer says when it may not mean what it says (a stated warning), checked against physics.

The standard error of a simulated RMS follows Bendat & Piersol's ``ε[ψ²] = 1/sqrt(B_e·T)``-type
formula for a lightly damped mode (:mod:`busctrl.analysis.validity`); the linear model's range
is checked against statics done by hand.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from busctrl.analysis.validity import (
    MAX_STANDARD_ERROR,
    linear_validity,
    record_standard_error,
    static_tyre_deflections,
)
from busctrl.cli import main
from busctrl.errors import ValidityWarning
from busctrl.model.bus import build_bus
from busctrl.model.matrices import assemble
from busctrl.model.vehicle_io import example_vehicle

G = 9.80665


def test_standard_error_formula_against_an_sdof_record():
    # ε of an RMS = 1/(2·sqrt(ζ·ω_n·T)): check it against the scatter of independent simulated records of an
    # SDOF oscillator driven by white noise (exact discretisation of the Ornstein-Uhlenbeck-like 2nd-order system)
    zeta, f_n, duration, dt = 0.02, 2.0, 200.0, 0.01
    wn = 2 * np.pi * f_n
    poles = np.array([-zeta * wn + 1j * wn * math.sqrt(1 - zeta**2), -zeta * wn - 1j * wn * math.sqrt(1 - zeta**2)])
    predicted = record_standard_error(poles, (0.1, 10.0), duration)["relative_standard_error"]
    assert predicted == pytest.approx(1 / (2 * math.sqrt(zeta * wn * duration)), rel=1e-12)
    import scipy.linalg
    import scipy.signal

    a = np.array([[0.0, 1.0], [-wn**2, -2 * zeta * wn]])
    ad = scipy.linalg.expm(a * dt)
    # the discrete process noise covariance of unit-intensity white force noise (Van Loan's method)
    q = np.array([[0.0, 0.0], [0.0, 1.0]])
    big = scipy.linalg.expm(np.block([[-a, q], [np.zeros((2, 2)), a.T]]) * dt)
    qd = big[2:, 2:].T @ big[:2, 2:]
    chol = np.linalg.cholesky(qd + 1e-300 * np.eye(2))
    rng = np.random.default_rng(3)
    n, records = int(duration / dt), 24
    x = np.zeros((records, 2))
    for _ in range(int(20 / (zeta * wn) / dt)):  # start every record in the stationary regime (20 time constants)
        x = x @ ad.T + rng.standard_normal((records, 2)) @ chol.T
    ms = np.zeros(records)
    for _ in range(n):
        x = x @ ad.T + rng.standard_normal((records, 2)) @ chol.T
        ms += x[:, 0] ** 2
    rms = np.sqrt(ms / n)
    scatter = np.std(rms, ddof=1) / np.mean(rms)
    # 24 records estimate a standard deviation to ±1/sqrt(2·23) = ±15 % (1σ); 40 % allows ~2.7σ
    assert scatter == pytest.approx(predicted, rel=0.40)


def test_rms_undamped_simulation_states_and_warns_its_error(capsys):
    assert main(["rms", "--undamped", "--method", "simulation"]) == 0
    captured = capsys.readouterr()
    # the least damped body mode: ζ ≈ 5e-4 at 1.25 Hz, ζω_n ≈ 3.8e-3 1/s: ε = 1/(2·sqrt(3.8e-3·400)) ≈ 40 %
    assert "relative standard error of about 4" in captured.out
    assert "warning: the simulated statistics have a relative standard error of about" in captured.err
    assert "not converged" in captured.err


def test_damped_simulation_states_a_small_error_without_warning(capsys):
    assert main(["rms", "--method", "simulation", "--json"]) == 0
    captured = capsys.readouterr()
    eps = json.loads(captured.out)["relative_standard_error"]
    # the seats: ζ = 220/(2·sqrt(40000·90)) = 0.058 at 3.37 Hz, ζω_n = 1.22 1/s, T = 400 s: 1/(2·sqrt(489)) = 2.3 %
    assert eps == pytest.approx(1 / (2 * math.sqrt(220 / (2 * 90) * 400)), rel=0.05)
    assert eps < MAX_STANDARD_ERROR and "warning" not in captured.err


def test_static_tyre_deflection_by_hand():
    v = example_vehicle("paper")
    bus = build_bus(v)
    model = assemble(v)
    static = static_tyre_deflections(bus, model.stiffness, model.mass, model.dofs)
    # statics of a rigid body on two axles: each mass splits between the axles by the lever rule
    front, rear = v.axles[0], v.axles[1]
    span = front.x - rear.x

    def front_share(x: float) -> float:
        return (x - rear.x) / span

    load_front = v.body.mass * front_share(0.0) + front.mass + sum(s.mass * front_share(s.x) for s in v.seats)
    load_rear = v.body.mass * (1 - front_share(0.0)) + rear.mass + sum(s.mass * (1 - front_share(s.x))
                                                                        for s in v.seats)
    # left and right differ through the seats' lateral offsets (a few tenths of a per cent): compare the side mean
    mean_front = (static["front_left"] + static["front_right"]) / 2
    mean_rear = (static["rear_left"] + static["rear_right"]) / 2
    assert mean_front == pytest.approx(load_front * G / 2 / front.tyre_stiffness, rel=1e-9)
    assert mean_rear == pytest.approx(load_rear * G / 2 / rear.tyre_stiffness, rel=1e-9)


def test_iso_h_warns_that_the_wheels_leave_the_road(capsys):
    assert main(["rms", "--road", "iso-H"]) == 0
    err = capsys.readouterr().err
    assert "the dynamic tyre load exceeds the static load and the wheels would leave the road" in err
    assert "suspension deflection" in err and "seat travel" in err


def test_default_road_is_inside_the_linear_range(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        assert main(["rms"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_linear_validity_thresholds():
    static = {"front_left": 0.03}
    with pytest.warns(ValidityWarning, match="leave the road"):
        linear_validity({"deflection_tyre_front_left": 0.0101}, static)  # 3σ = 30.3 mm > 30 mm
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        assert linear_validity({"deflection_tyre_front_left": 0.0099, "travel_p1": 0.02}, static) == []
