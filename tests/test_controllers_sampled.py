"""Sampled and stepped seat devices: discrete-time covariance vs simulation, delay, step API vs python-control."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from busctrl.controllers import compare_strategies, simulate_devices
from busctrl.controllers.devices import SeatDevice, seat_port_bus
from busctrl.controllers.sampled import SaturatedSkyhook
from busctrl.controllers.stepping import discretize
from busctrl.errors import ParameterError
from busctrl.model.vehicle_io import paper_bus
from busctrl.road.inputs import road_inputs
from busctrl.road.profiles import paper_road, synthesize

KEYS = ("weighted_acceleration_rms_m_s2", "acceleration_rms_m_s2", "travel_rms_m", "force_rms_N")


def _discrete_filtered_skyhook(dt: float, c_sky: float = 1500.0, tau: float = 0.02) -> ct.StateSpace:
    # force = −c_sky·v_f with v_f the seat velocity through a low-pass, discretised exactly (ZOH) at dt
    lp = ct.ss([[-1.0 / tau]], [[1.0 / tau]], [[-c_sky]], [[0.0]], inputs=["v"], outputs=["force"])
    return ct.sample_system(lp, dt, method="zoh")


def test_discrete_device_covariance_matches_simulation():
    # A discrete device with a state at 1 kHz: the discretised loop's covariance (dlyap, road
    # noise discretised exactly) and the step loop on three 30 s roads are independent.
    comp = compare_strategies(["p1"], strategies={"dsky": _discrete_filtered_skyhook(1e-3)}, seeds=(1, 2, 3),
                              duration_s=30.0)
    r = comp.results["dsky"]
    assert r.linear and r.stable and r.details["sample_rate_hz"] == {"p1": 1000.0} and r.details["max_pole_abs"] < 1
    for key in KEYS:
        assert r.simulation["p1"][key] == pytest.approx(r.covariance["p1"][key], rel=0.05), key


def test_sampled_static_gain_tends_to_the_continuous_device():
    # Sampled at 1 kHz a damper −c·travel_rate is almost the continuous one (whose covariance is
    # the exact augmented plant): within 2 %, and the sampled one is slightly worse.
    c = 1500.0
    cont = ct.ss([], [], [], [[-c]], inputs=["travel_rate"], outputs=["force"])
    disc = ct.ss([], [], [], [[-c]], inputs=["travel_rate"], outputs=["force"], dt=1e-3)
    comp = compare_strategies(["p1"], strategies={"c": cont, "d": disc}, seeds=(1,), duration_s=5.0)
    a_c = comp.results["c"].covariance["p1"]["weighted_acceleration_rms_m_s2"]
    a_d = comp.results["d"].covariance["p1"]["weighted_acceleration_rms_m_s2"]
    assert a_c < a_d < 1.02 * a_c


def test_one_sample_delay_degrades_a_sampled_damper():
    # A computational delay is a phase lag: the damper removes less energy and the seat
    # vibrates more. At 200 Hz the effect is clear in covariance and simulation alike.
    fs = 200.0
    gain = ct.ss([], [], [], [[-3000.0]], inputs=["travel_rate"], outputs=["force"], dt=1 / fs)
    comp = compare_strategies(["p1"], strategies={"now": SeatDevice(gain), "late": SeatDevice(gain, delay_samples=1)},
                              seeds=(1, 2, 3), duration_s=20.0, sample_rate_hz=fs)
    now, late = comp.results["now"], comp.results["late"]
    key = "weighted_acceleration_rms_m_s2"
    assert late.covariance["p1"][key] > 1.01 * now.covariance["p1"][key]
    assert late.simulation["p1"][key] > now.simulation["p1"][key]


def test_stateful_step_device_equals_input_output_response():
    # The step API (reset/step) in the fast loop against control.input_output_response of the
    # same sampled loop built in python-control (discrete bus + the device as a discrete nlsys).
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_device_simulation.py"
    spec = importlib.util.spec_from_file_location("bench_device_simulation", path)
    bench = importlib.util.module_from_spec(spec)
    import sys

    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(bench)
    finally:
        sys.path.remove(str(path.parent))
    v = paper_bus()
    dt = 1e-3
    t = np.arange(2001) * dt
    road = synthesize(paper_road(), t, vehicle=v, rng=5).as_inputs()
    dev = SaturatedSkyhook(c_sky=2000.0, tau=0.01, f_max=60.0, dt=dt)
    fast = simulate_devices({"p1": SeatDevice(None, stepper=dev)}, road, t, v)
    ref = ct.input_output_response(bench.reference_loop(v, dev, dt), t,
                                   np.vstack([road, np.diff(road, axis=1, append=road[:, -1:])]))
    f = np.asarray(fast.outputs[list(fast.output_labels).index("force_p1")])
    assert np.max(np.abs(f)) > 50.0  # the force saturates (f_max = 60 N): the nonlinearity acts
    for name in ("a_p1", "travel_p1", "z_body", "force_p1"):
        y_ref = np.asarray(ref.outputs[list(ref.output_labels).index(name)])
        y = np.asarray(fast.outputs[list(fast.output_labels).index(name)])
        assert np.max(np.abs(y - y_ref)) <= 1e-3 * np.max(np.abs(y_ref)), name
    # the nlsys form of the same device gives the same record through the same loop
    nl = simulate_devices({"p1": SeatDevice(dev.as_nlsys())}, road, t, v)
    np.testing.assert_allclose(np.asarray(nl.outputs), np.asarray(fast.outputs), rtol=0, atol=1e-12)


def test_rate_mismatch_is_a_clear_error():
    # each device runs at its own rate when that is a whole number of simulation steps (2 ms at
    # 1 kHz runs); 1.5 ms is not and is refused, naming the device's rate
    gain = ct.ss([], [], [], [[-1000.0]], inputs=["travel_rate"], outputs=["force"], dt=1.5e-3)
    with pytest.raises(ParameterError, match=r"dt = 0.0015 s \(666.667 Hz\).*1000 Hz"):
        compare_strategies(["p1"], strategies={"odd": gain}, seeds=(1,), duration_s=5.0)
    t = np.arange(1000) * 1e-3
    road = np.zeros((len(road_inputs(paper_bus())), len(t)))
    with pytest.raises(ParameterError, match=r"666\.667 Hz"):
        simulate_devices({"p1": SeatDevice(None, stepper=SaturatedSkyhook(dt=1.5e-3))}, road, t)
    cont_nl = ct.nlsys(lambda t, x, u, p: -x + u, lambda t, x, u, p: -100.0 * x, states=1, inputs=["v"],
                       outputs=["force"])
    with pytest.raises(ParameterError, match="sample time"):
        simulate_devices({"p1": SeatDevice(cont_nl)}, road, t)


def test_nonlinear_step_device_in_the_comparison():
    comp = compare_strategies(["p1"], strategies={"sat": SaturatedSkyhook(f_max=100.0)}, seeds=(1, 2),
                              duration_s=5.0)
    r = comp.results["sat"]
    assert not r.linear and r.covariance is None and r.stable
    assert 0 < r.simulation["p1"]["force_rms_N"] < 100.0


def test_discretize_matches_sample_system():
    # the step loop's exact discretisation (force zero-order hold) is python-control's
    bus = seat_port_bus()
    dp = discretize(bus, 1e-3, road_inputs=road_inputs(paper_bus()), force_inputs=["force_p1"])
    sd = ct.sample_system(bus[list(bus.output_labels), ["force_p1"]], 1e-3, method="zoh")
    np.testing.assert_allclose(dp.phi, sd.A, atol=1e-12)
    np.testing.assert_allclose(dp.gamma_u, sd.B, rtol=1e-9, atol=1e-15)


def test_band_limited_sampled_covariance_tends_to_dlyap():
    # The frequency integral over a band wide enough to hold all the noise's effect equals the
    # discrete Lyapunov solution (full spectrum): two independent routes to the same loop.
    from busctrl.analysis.covariance import road_driven_system
    from busctrl.controllers.plants import _reported
    from busctrl.controllers.sampled import sampled_covariance_metrics

    v = paper_bus()
    model = road_driven_system(_reported(seat_port_bus(v), ("p1",), v), paper_road())
    dev = SeatDevice(_discrete_filtered_skyhook(1e-3))
    full, _ = sampled_covariance_metrics(model, {"p1": dev}, ["p1"], 1e-3)
    wide, _ = sampled_covariance_metrics(model, {"p1": dev}, ["p1"], 1e-3, band_hz=(1e-5, 2e4))
    for key in KEYS:
        assert wide["p1"][key] == pytest.approx(full["p1"][key], rel=2e-3), key
