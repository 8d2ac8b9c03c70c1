"""Road events: their shapes against closed forms, their slopes, where and when each wheel meets them,
and the bus's response to an event against an independent simulation of the linear model."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from busctrl import build_bus
from busctrl.analysis.simulation import simulate
from busctrl.errors import ParameterError
from busctrl.model.bus import road_inputs
from busctrl.model.vehicle_io import example_vehicle
from busctrl.road.driven import EventRoad
from busctrl.road.events import DEFAULT_CONTACT_M, Hump, Pothole, SpeedTable, Step, parse_event


def test_circular_hump_is_an_arc_of_the_trl_radius():
    """The TRL hump: a circular arc over a 3.7 m chord, rising h; every point on the circle of radius
    R = (L²/4 + h²)/(2h) centred R − h below the crown."""
    L, h, at = 3.7, 0.075, 10.0
    hump = parse_event(f"hump:shape=circular,length={L},height={h},at={at}")
    R = (L**2 / 4 + h**2) / (2 * h)
    x = np.linspace(at, at + L, 401)
    z = hump.elevation(x)
    # distance from the circle's centre (at + L/2, h − R): the radius, to rounding
    assert np.allclose(np.hypot(x - (at + L / 2), z - (h - R)), R, rtol=0, atol=1e-12)
    assert float(hump.elevation(at + L / 2)) == pytest.approx(h, abs=1e-15)
    assert float(hump.elevation(at - 0.01)) == 0.0 and float(hump.elevation(at + L + 0.01)) == 0.0


@pytest.mark.parametrize(("shape", "quarter"), [("parabolic", 0.75), ("sinusoidal", 0.5)])
def test_parabolic_and_sinusoidal_humps(shape, quarter):
    """z(L/4)/h: 4·(1/4)(3/4) = 3/4 for the parabola, (1 − cos(π/2))/2 = 1/2 for the cosine; crown h at L/2."""
    hump = Hump(shape=shape, length=12 * 0.3048, height=0.085, at=1.0)
    L = 12 * 0.3048
    assert float(hump.elevation(1.0 + L / 4)) == pytest.approx(quarter * 0.085, rel=1e-14)
    assert float(hump.elevation(1.0 + L / 2)) == pytest.approx(0.085, rel=1e-14)


def test_speed_table_plateau_and_ramps():
    table = SpeedTable(ramp=1.2, plateau=4.0, height=0.08, at=3.0)
    assert float(table.elevation(3.6)) == pytest.approx(0.04, rel=1e-14)  # half-way up the ramp
    assert np.allclose(table.elevation(np.linspace(4.2, 8.2, 9)), 0.08, rtol=1e-14)
    assert float(table.slope(3.5)) == pytest.approx(0.08 / 1.2, rel=1e-14)
    assert float(table.slope(8.5)) == pytest.approx(-0.08 / 1.2, rel=1e-14)
    assert table.end_m == pytest.approx(3.0 + 2 * 1.2 + 4.0)


def test_pothole_through_the_tyre_envelope():
    """Moving average over the contact c: a pothole longer than c reaches its depth, one shorter only d·L/c;
    the envelope starts c/2 before the rim."""
    c = DEFAULT_CONTACT_M
    long = Pothole(length=0.8, depth=0.05, at=5.0)
    assert float(long.elevation(5.4)) == pytest.approx(-0.05, rel=1e-14)
    assert float(long.elevation(5.0)) == pytest.approx(-0.025, rel=1e-14)  # half the patch over the hole
    assert float(long.elevation(5.0 - c / 2)) == 0.0
    short = Pothole(length=0.1, depth=0.05, at=5.0)
    assert float(np.min(short.elevation(np.linspace(4.5, 5.6, 2201)))) == pytest.approx(-0.05 * 0.1 / c, rel=1e-12)


def test_step_is_a_ramp_over_the_contact_length():
    step = Step(height=-0.03, at=4.0, contact=0.3)
    assert float(step.elevation(4.0)) == pytest.approx(-0.015, rel=1e-14)
    assert float(step.elevation(4.15)) == pytest.approx(-0.03, rel=1e-14)
    assert float(step.elevation(100.0)) == pytest.approx(-0.03, rel=1e-14)  # the road stays down
    assert float(step.slope(4.0)) == pytest.approx(-0.03 / 0.3, rel=1e-14)


@pytest.mark.parametrize("spec", ["hump:shape=circular,height=0.1", "hump:shape=parabolic,length=14ft,height=90mm",
                                  "hump:shape=sinusoidal,length=4", "table:ramp=1.5,plateau=2,height=0.07",
                                  "pothole:length=0.6,depth=0.04,at=1", "step:height=0.02,at=1",
                                  "cleat:width=0.05,height=0.02,at=1"])
def test_slope_is_the_derivative_of_the_elevation(spec):
    """Central differences (step 1e-6 m, error ~ z'''·δ² ≈ 1e-10) against the exact slope, away from corners."""
    event = parse_event(spec)
    rng = np.random.default_rng(7)
    x = rng.uniform(event.start_m - 0.5, event.end_m + 0.5, 400)
    delta = 1e-6
    numeric = (event.elevation(x + delta) - event.elevation(x - delta)) / (2 * delta)
    exact = event.slope(x)
    # leave out points within 2δ of a corner, where the one-sided slope jumps
    corners = np.concatenate([[event.start_m, event.end_m], _corners(event)])
    away = np.min(np.abs(x[:, None] - corners[None, :]), axis=1) > 2 * delta
    scale = np.max(np.abs(exact)) or 1.0
    # 1e-7 of the largest slope: the difference quotient's rounding, ~1e-16·z/δ ≈ 1e-11, is far below it
    assert np.max(np.abs(numeric - exact)[away]) <= 1e-7 * scale


def _corners(event) -> np.ndarray:
    c = getattr(event, "contact", 0.0)
    if isinstance(event, SpeedTable):
        return event.at + np.array([event.ramp, event.ramp + event.plateau])
    if c:
        w = {"pothole": getattr(event, "length", 0), "cleat": getattr(event, "width", 0)}.get(event.kind, 0.0)
        return event.at + np.array([-c / 2, c / 2, w - c / 2, w + c / 2])
    return np.array([])


def test_events_reach_each_wheel_at_its_axle_delay():
    """Front wheels first; each axle later by its distance behind the front axle over the speed (3-axle coach);
    the crown of a hump centred at at + L/2 reaches a wheel d behind the front axle at (at + L/2 + d)/V."""
    coach = example_vehicle("coach-3axle")
    speed = 25 / 3.6
    road = EventRoad(speed=speed, events=(Hump(length=3.7, height=0.05, at=6.0, track="right"),))
    dt = 1e-4
    t = np.arange(0, 8, dt)
    prof = road.drive(t, coach)
    for i, wheel in enumerate(coach.wheels):
        row = prof.displacement[i]
        if wheel.side == "left":
            assert np.all(row == 0.0)  # the hump is on the right track only
            continue
        d = coach.front_axle_x - wheel.x
        # the sampled crown and the first sample on the hump: within one time step (plus rounding) of the exact times
        assert t[np.argmax(row)] == pytest.approx((6.0 + 3.7 / 2 + d) / speed, abs=1.01 * dt)
        first = t[np.flatnonzero(row > 0)[0]]
        assert 0 <= first - (6.0 + d) / speed <= 1.01 * dt


def _hump_inputs(vehicle, t, speed, at, L, h):
    """The test's own per-wheel road inputs of a parabolic hump: z = 4h s(L−s)/L², rate V·dz/dx."""
    n = len(vehicle.wheels)
    u = np.zeros((2 * n, t.size))
    for i, wheel in enumerate(vehicle.wheels):
        s = speed * t - (vehicle.front_axle_x - wheel.x) - at
        on = (s >= 0) & (s <= L)
        u[i] = np.where(on, 4 * h * s * (L - s) / L**2, 0.0)
        u[n + i] = np.where(on, speed * 4 * h * (L - 2 * s) / L**2, 0.0)
    return u


def test_event_response_equals_an_independent_simulation():
    """busctrl's exact modal FOH simulation over a hump against scipy.signal.lsim of the bus's state space with
    the test's own delayed inputs (lsim interpolates the input linearly too: the same continuous problem)."""
    bus = build_bus()
    v = bus.vehicle
    speed, at, L, h = 15 / 3.6, 2.0, 12 * 0.3048, 0.08
    t = np.arange(0, 6, 2e-3)
    road = EventRoad(speed=speed, events=(Hump(shape="parabolic", length=L, height=h, at=at),))
    seats = [f"a_{s}" for s in v.seat_names]
    ours = np.asarray(simulate(bus, road.drive(t, v), outputs=seats).outputs)
    u = _hump_inputs(v, t, speed, at, L, h)
    idx_in = [list(bus.input_labels).index(name) for name in road_inputs(v)]
    idx_out = [list(bus.output_labels).index(name) for name in seats]
    A, B, C, D = (np.asarray(m, dtype=float) for m in (bus.A, bus.B, bus.C, bus.D))
    lti = scipy.signal.StateSpace(A, B[:, idx_in], C[idx_out], D[np.ix_(idx_out, idx_in)])
    _, y_ref, _ = scipy.signal.lsim(lti, u.T, t)
    y_ref = y_ref.T
    peak = np.max(np.abs(y_ref), axis=1)
    assert np.all(peak > 0.5)  # a real response through the hump [m/s²]
    # 1e-6 of each seat's peak (the bound); both solve the same FOH problem, so they agree far closer
    assert np.max(np.abs(ours - y_ref) / peak[:, None]) < 1e-6


@pytest.mark.parametrize(("spec", "words"), [
    ("hump:height=abc", ["height", "m"]),
    ("hump:heigth=0.05", ["heigth", "height [m]"]),
    ("hump:shape=square", ["shape", "circular"]),
    ("hump:height=-0.05", ["height", "m"]),
    ("table:ramp=0", ["ramp", "m"]),
    ("pothole:depth=0.05,at=0", ["at", "m", "contact"]),
    ("step:height=0", ["height", "m"]),
    ("cleat:width=5cm,track=middle", ["track", "both"]),
    ("bump:height=1", ["bump", "hump"]),
    ("hump:height", ["height", "name=value"]),
    ("hump:at=1,at=2", ["at", "twice"]),
])
def test_bad_event_specs_name_the_parameter_and_unit(spec, words):
    with pytest.raises(ParameterError) as info:
        parse_event(spec)
    for word in words:
        assert word in str(info.value)


def test_units_in_values():
    """75 mm = 0.075 m; 12 ft = 3.6576 m (the international foot, exact); cm and in likewise."""
    hump = parse_event("hump:shape=parabolic,length=12ft,height=75mm,at=250cm")
    assert hump.length == pytest.approx(3.6576, rel=1e-15)
    assert hump.height == pytest.approx(0.075, rel=1e-15)
    assert hump.at == pytest.approx(2.5, rel=1e-15)
    assert parse_event("cleat:height=1in,at=1").height == pytest.approx(0.0254, rel=1e-15)
