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
from busctrl.road.profiles import paper_road, synthesize

OMEGA = np.array([3.0, 20.0, 60.0])  # rad/s: below, near and above the seat resonances


def _fresp(sys, outputs, inputs):
    return ct.frequency_response(sys[outputs, inputs], OMEGA).complex


def test_passive_seat_device_equals_the_bus_seat():
    # The device replaces the cushion (k, c) exactly: same responses to rounding.
    p = BusParameters()
    bus = build_bus(p)
    eq = equip({"p1": passive_seat(p.p1_seat_stiffness, p.p1_seat_damping)}, p)
    np.testing.assert_allclose(_fresp(eq, ["a_p1", "travel_p1"], ["road_front_left"]),
                               _fresp(bus, ["a_p1", "travel_p1"], ["road_front_left"]), rtol=1e-9)


def test_swapping_a_device_changes_one_argument():
    p = BusParameters()
    stiff = equip({"p1": passive_seat(40_000.0, 2000.0)}, p)
    ref = build_bus(p.replace(p1_seat_damping=2000.0))
    np.testing.assert_allclose(_fresp(stiff, ["a_p1"], ["road_front_left"]),
                               _fresp(ref, ["a_p1"], ["road_front_left"]), rtol=1e-9)


def test_absorber_port_damper_equals_built_in_damper():
    # A device damper −c·stroke_rate on a zero-damping absorber is the absorber's own damper.
    ab = PAPER_ABSORBERS["p1"]
    ref = build_bus(absorbers={"p1": Absorber(ab.mass, ab.stiffness, 80.0)})
    dev = linear_seat_device({"stroke_rate": -80.0}, port="absorber", absorber=Absorber(ab.mass, ab.stiffness, 0.0))
    eq = equip({"p1": dev})
    np.testing.assert_allclose(_fresp(eq, ["a_p1", "stroke_p1"], ["road_rear_left"]),
                               _fresp(ref, ["a_p1", "stroke_p1"], ["road_rear_left"]), rtol=1e-9)
    # and a passive absorber device is the bus with that absorber.
    eq2 = equip({"p1": passive_absorber(ab)})
    np.testing.assert_allclose(_fresp(eq2, ["a_p1"], ["road_front_left"]),
                               _fresp(build_bus(absorbers={"p1": ab}), ["a_p1"], ["road_front_left"]), rtol=1e-9)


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
        assert set(np.unique(c)) <= {50.0, 900.0}  # exact: on/off picks c_min or c_max itself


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
    road = synthesize(paper_road(), t, vehicle=p, rng=7).as_inputs()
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
    road = synthesize(paper_road(), t, vehicle=p, rng=3).as_inputs()
    dev = semi_active_absorber(PAPER_ABSORBERS["p1"])
    r = simulate_devices({"p1": dev}, road, t, p)
    out = {lab: np.asarray(r.outputs[i]) for i, lab in enumerate(r.output_labels)}
    assert np.all(-out["force_absorber_p1"] * out["stroke_rate_p1"] >= 0.0)


def test_default_damping_range():
    lo, hi = damping_range("driver")
    assert (lo, hi) == pytest.approx((100.0, 2000.0))  # ζ 0.05..1 with k = 1e4 N/m, m = 100 kg


# ---------------------------------------------------------------- any vehicle, user devices
def _filtered_skyhook(c_sky: float = 1500.0, tau: float = 0.02, seat: str = "p1") -> ct.StateSpace:
    # force = −c_sky·v_f, v_f the seat velocity through a first-order low-pass of time constant tau [s].
    return ct.ss([[-1.0 / tau]], [[1.0 / tau]], [[-c_sky]], [[0.0]], inputs=[f"v_{seat}"], outputs=["force"])


def test_user_state_space_device_covariance_matches_its_simulation():
    # A linear device with a state, given by mapping: its covariance (exact, augmented plant,
    # road band) and its simulation (3 roads x 30 s) are two independent evaluations.
    from busctrl.controllers import compare_strategies

    comp = compare_strategies(["p1"], strategies={"filtered_skyhook": _filtered_skyhook()}, seeds=(1, 2, 3),
                              duration_s=30.0)
    r = comp.results["filtered_skyhook"]
    assert r.linear and r.stable and r.details["states"] == 1
    for key in ("weighted_acceleration_rms_m_s2", "acceleration_rms_m_s2", "travel_rms_m", "force_rms_N"):
        assert r.simulation["p1"][key] == pytest.approx(r.covariance["p1"][key], rel=0.05), key
    # The mean power (a cross-correlation) scatters more from road to road: within 4 standard
    # errors of the three roads' mean.
    sim, spread = r.simulation["p1"]["mean_power_W"], r.simulation["p1"]["mean_power_W_std"]
    assert abs(sim - r.covariance["p1"]["mean_power_W"]) < 4 * spread / np.sqrt(3)
    # A sky damper takes energy out of the seat on average.
    assert r.covariance["p1"]["mean_power_W"] > 0


def test_user_device_by_list_and_transfer_function():
    # strategies=[device] must work (devices are not hashable); a TransferFunction with the
    # plant's signal names is the same device as its state-space form with seat-local names.
    from busctrl.controllers import compare_strategies

    tau, c_sky = 0.02, 1500.0
    tf = ct.tf([-c_sky], [tau, 1.0], inputs=["v"], outputs=["force"])
    comp = compare_strategies(["p1"], strategies=[_filtered_skyhook(c_sky, tau), tf], seeds=(1,), duration_s=5.0)
    a, b = comp.results["device_1"], comp.results["device_2"]
    assert a.covariance["p1"] == pytest.approx(b.covariance["p1"], rel=1e-9)


def test_user_device_errors():
    from busctrl.controllers.devices import as_seat_device

    with pytest.raises(ParameterError, match="sample time"):
        as_seat_device(ct.ss([], [], [], [[1.0]], dt=True, inputs=["v"], outputs=["force"]))
    dev, at = as_seat_device(ct.ss([], [], [], [[1.0]], dt=0.01, inputs=["v_p2"], outputs=["force"]))
    assert dev.is_sampled and dev.dt == 0.01 and at == "p2"
    with pytest.raises(ParameterError, match="several seats"):
        as_seat_device(ct.ss([], [], [], [[1.0, 1.0]], inputs=["v_p1", "v_p2"], outputs=["force"]))
    with pytest.raises(ParameterError, match="not a seat signal"):
        as_seat_device(ct.ss([], [], [], [[1.0]], inputs=["speed"], outputs=["force"]))


def test_coach_passenger_seat():
    # The 3-axle coach, one named passenger seat: built-in devices use that seat's own values
    # and a user device addressed by the plant's names (v_r3b) goes to that seat.
    from busctrl import example_vehicle
    from busctrl.controllers import compare_strategies

    coach = example_vehicle("coach-3axle")
    seat = "r3b"
    comp = compare_strategies([seat], vehicle=coach, seeds=(1,), duration_s=5.0, strategies={
        "passive": "passive", "skyhook": "semi_active_skyhook", "filtered_skyhook": _filtered_skyhook(seat=seat)})
    assert comp.seats == (seat,) and set(comp.results["passive"].metrics) == {seat}
    s = coach.seat(seat)
    c_crit = 2.0 * np.sqrt(s.stiffness * s.mass)
    assert damping_range(seat, coach) == pytest.approx((0.05 * c_crit, c_crit))
    assert comp.results["skyhook"].details[seat]["c_max_N_s_m"] == pytest.approx(c_crit)
    assert comp.results["skyhook"].simulation[seat]["min_absorbed_power_W"] >= 0.0
    key = "weighted_acceleration_rms_m_s2"
    # A sky damper of 1500 N·s/m on a seat damped at 220 N·s/m lowers its Wk-weighted RMS.
    assert comp.results["filtered_skyhook"].covariance[seat][key] < comp.results["passive"].covariance[seat][key]
    assert comp.results["filtered_skyhook"].details["seats"] == [seat]


def test_simulated_statistics_weight_the_whole_record_then_cut():
    # One rule for every simulated figure: Wk over the whole record (from rest), then the
    # settling time cut. The other order differs (the Wk filter restarts from rest at the cut).
    from busctrl.analysis.comfort import weight_signal
    from busctrl.analysis.simulation import seat_statistics, simulate
    from busctrl.controllers import compare_strategies

    p = BusParameters()
    fs, duration, settle = 1000.0, 5.0, 2.0
    comp = compare_strategies(["p1"], vehicle=p, strategies=["passive"], seeds=(4,), duration_s=duration,
                              settle_s=settle, sample_rate_hz=fs)
    t = np.arange(round(duration * fs)) / fs
    resp = simulate(build_bus(p), synthesize(paper_road(), t, vehicle=p, rng=4))
    lib = seat_statistics(resp, ["p1"], settle_s=settle)["p1"]
    sim = comp.results["passive"].simulation["p1"]
    for key in ("weighted_acceleration_rms_m_s2", "vdv_m_s1_75", "acceleration_rms_m_s2", "travel_rms_m"):
        assert sim[key] == pytest.approx(lib[key], rel=1e-9), key
    a = np.asarray(resp.outputs[list(resp.output_labels).index("a_p1")])
    n0 = round(settle * fs)
    cut_first = float(np.sqrt(np.mean(weight_signal(a[n0:], fs) ** 2)))
    assert abs(cut_first / lib["weighted_acceleration_rms_m_s2"] - 1) > 1e-3
