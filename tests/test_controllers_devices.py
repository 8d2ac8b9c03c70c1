"""Seat devices: the interface, passive devices against the bus, semi-active dissipativity."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from busctrl import PAPER_ABSORBERS, Absorber, BusParameters, build_bus
from busctrl.controllers.devices import SeatDevice, equip, linear_seat_device, passive_absorber, passive_seat
from busctrl.controllers.semi_active import (
    LAWS,
    clipped_damping,
    damping_command,
    damping_range,
    semi_active_absorber,
    semi_active_damper,
)
from busctrl.controllers.stepping import simulate_devices
from busctrl.errors import ParameterError
from busctrl.road import paper_road, synthesize

OMEGA = np.array([3.0, 20.0, 60.0])  # rad/s: below, near and above the seat resonances


def _fresp(sys, outputs, inputs):
    return ct.frequency_response(sys[outputs, inputs], OMEGA).complex


def test_passive_seat_device_equals_the_bus_seat():
    # The device replaces the cushion (k, c) exactly: same responses to rounding.
    p = BusParameters()
    bus = build_bus(p)
    eq = equip({"p1": passive_seat(p.p1_seat_stiffness, p.p1_seat_damping)}, p)
    np.testing.assert_allclose(_fresp(eq, ["a_p1", "travel_p1"], ["road_fl"]),
                               _fresp(bus, ["a_p1", "travel_p1"], ["road_fl"]), rtol=1e-9)


def test_swapping_a_device_changes_one_argument():
    p = BusParameters()
    stiff = equip({"p1": passive_seat(40_000.0, 2000.0)}, p)
    ref = build_bus(p.replace(p1_seat_damping=2000.0))
    np.testing.assert_allclose(_fresp(stiff, ["a_p1"], ["road_fl"]), _fresp(ref, ["a_p1"], ["road_fl"]), rtol=1e-9)


def test_absorber_port_damper_equals_built_in_damper():
    # A device damper −c·stroke_rate on a zero-damping absorber is the absorber's own damper.
    ab = PAPER_ABSORBERS["p1"]
    ref = build_bus(absorbers={"p1": Absorber(ab.mass, ab.stiffness, 80.0)})
    dev = linear_seat_device({"stroke_rate": -80.0}, port="absorber", absorber=Absorber(ab.mass, ab.stiffness, 0.0))
    eq = equip({"p1": dev})
    np.testing.assert_allclose(_fresp(eq, ["a_p1", "stroke_p1"], ["road_rl"]),
                               _fresp(ref, ["a_p1", "stroke_p1"], ["road_rl"]), rtol=1e-9)
    # and a passive absorber device is the bus with that absorber.
    eq2 = equip({"p1": passive_absorber(ab)})
    np.testing.assert_allclose(_fresp(eq2, ["a_p1"], ["road_fl"]),
                               _fresp(build_bus(absorbers={"p1": ab}), ["a_p1"], ["road_fl"]), rtol=1e-9)


def test_device_validation():
    bad = ct.ss([], [], [], [[1.0]], inputs=["speed"], outputs=["force"])
    with pytest.raises(ParameterError, match="not seat signals"):
        SeatDevice(bad)
    with pytest.raises(ParameterError, match="needs an absorber"):
        SeatDevice(None, port="absorber")
    with pytest.raises(ParameterError, match="stiffness"):
        passive_seat(-1.0, 10.0)
    with pytest.raises(ParameterError, match="law"):
        semi_active_damper("p1", "moonhook")
    with pytest.raises(ParameterError, match="c_min"):
        semi_active_damper("p1", c_min=500.0, c_max=100.0)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("on_off", [False, True])
def test_damping_command_bounded(law, on_off, rng):
    v_up, v_low = rng.standard_normal((2, 2000))
    v_rel = v_up - v_low
    c = damping_command(law, v_up, v_low, v_rel, c_min=50.0, c_max=900.0, c_sky=2000.0, c_ground=700.0,
                        on_off=on_off)
    assert np.all((c >= 50.0) & (c <= 900.0))
    if on_off:
        assert set(np.unique(c)) <= {50.0, 900.0}


def test_clipped_damping_realises_dissipative_part(rng):
    f_des, v_rel = 300.0 * rng.standard_normal(5000), rng.standard_normal(5000)
    c = clipped_damping(f_des, v_rel, c_min=20.0, c_max=800.0)
    assert np.all((c >= 20.0) & (c <= 800.0))
    force = -c * v_rel
    assert np.all(-force * v_rel >= 0.0)
    # Where the wish is dissipative and within range it is met exactly.
    ok = (f_des * v_rel < 0) & (-f_des / v_rel > 20.0) & (-f_des / v_rel < 800.0)
    np.testing.assert_allclose(force[ok], f_des[ok], rtol=1e-12)


def test_skyhook_closed_form_cases():
    # v_up·v_rel > 0: c = c_sky·v_up/v_rel (clipped); else c_min.
    c = damping_command("skyhook", np.array([1.0, 1.0, -1.0]), np.array([0.5, 2.0, 0.0]),
                        np.array([0.5, -1.0, -1.0]), c_min=10.0, c_max=1000.0, c_sky=100.0)
    np.testing.assert_allclose(c, [200.0, 10.0, 100.0])


def test_semi_active_dampers_never_inject_energy():
    # A whole simulation on a synthesized road: at every step the absorbed power
    # −force·travel_rate is >= 0 (exactly, by construction: force = −c·v_rel, c >= 0).
    p = BusParameters()
    t = np.arange(0, 3.0, 1e-3)
    road = synthesize(paper_road(), t, wheelbase=p.wheelbase, rng=7).as_inputs()
    devices = {"driver": semi_active_damper("driver", "skyhook"),
               "p1": semi_active_damper("p1", "hybrid", on_off=True),
               "p2": semi_active_damper("p2", "groundhook")}
    r = simulate_devices(devices, road, t, p)
    out = {lab: np.asarray(r.outputs[i]) for i, lab in enumerate(r.output_labels)}
    for seat, dev in devices.items():
        f, v = out[f"force_{seat}"], out[f"travel_rate_{seat}"]
        assert np.all(-f * v >= 0.0)
        assert np.max(np.abs(f)) > 1.0  # the device actually acted
        c_min, c_max = dev.info["c_min_N_s_m"], dev.info["c_max_N_s_m"]
        moving = np.abs(v) > 1e-9
        c = -f[moving] / v[moving]
        assert np.all((c >= c_min * (1 - 1e-12)) & (c <= c_max * (1 + 1e-12)))


def test_semi_active_absorber_is_dissipative():
    p = BusParameters()
    t = np.arange(0, 2.0, 1e-3)
    road = synthesize(paper_road(), t, wheelbase=p.wheelbase, rng=3).as_inputs()
    dev = semi_active_absorber(PAPER_ABSORBERS["p1"])
    r = simulate_devices({"p1": dev}, road, t, p)
    out = {lab: np.asarray(r.outputs[i]) for i, lab in enumerate(r.output_labels)}
    assert np.all(-out["force_absorber_p1"] * out["stroke_rate_p1"] >= 0.0)


def test_default_damping_range():
    lo, hi = damping_range("driver")
    assert (lo, hi) == pytest.approx((100.0, 2000.0))  # ζ 0.05..1 with k = 1e4 N/m, m = 100 kg
