"""Time simulation: against control.forced_response, the exact sinusoidal steady state and the PSD."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

import busctrl.analysis.simulation as simulation
from busctrl import PAPER_ABSORBERS, BusParameters, ParameterError, build_bus
from busctrl.analysis.frequency import ModalResponse
from busctrl.analysis.simulation import simulate
from busctrl.model.bus import road_inputs
from busctrl.road.profiles import JohannessonRoad, paper_road, synthesize

PARAMS = BusParameters()
L = PARAMS.wheelbase


def quarter_car() -> ct.StateSpace:
    """A 1-DOF mass on a tyre spring and damper: m z'' = k (r − z) + c (r' − z')."""
    m, k, c = 400.0, 2.0e5, 1.5e3
    A = [[0, 1], [-k / m, -c / m]]
    B = [[0, 0], [k / m, c / m]]
    C = [[1, 0], [-k / m, -c / m]]
    D = [[0, 0], [k / m, c / m]]
    return ct.ss(A, B, C, D, inputs=["road_front_left", "road_rate_front_left"], outputs=["z", "a"], name="qc")


def rel_to_peak(y, ref):
    y, ref = np.asarray(y), np.asarray(ref)
    return np.max(np.abs(y - ref), axis=-1) / np.max(np.abs(ref), axis=-1)


def test_small_system_matches_forced_response():
    # same first-order-hold model of the input: the two agree to rounding (1e-10 of the peak)
    t = np.arange(20_000) * 5e-4
    prof = synthesize(paper_road(), t, rng=3, n_harmonics=400)
    sys = quarter_car()
    resp = simulate(sys, prof)
    ref = ct.forced_response(sys, t, prof.as_inputs()[[0, 4]])
    assert resp.output_labels == ["z", "a"]
    assert np.all(rel_to_peak(resp.outputs, ref.outputs) < 1e-10)
    # from a non-zero initial state
    x0 = [0.01, -0.2]
    resp = simulate(sys, prof, x0=x0)
    ref = ct.forced_response(sys, t, prof.as_inputs()[[0, 4]], X0=x0)
    assert np.all(rel_to_peak(resp.outputs, ref.outputs) < 1e-10)


def test_bus_with_absorbers_matches_forced_response_with_forces_and_states(monkeypatch):
    # the 13-DOF bus, 5 s at 1 kHz, a seat force, and blocks of 777 samples (block boundaries
    # must be seamless): 1e-9 of each output's peak
    monkeypatch.setattr(simulation, "_CHUNK", 777)
    bus = build_bus(PARAMS, PAPER_ABSORBERS)
    t = np.arange(5001) * 1e-3
    prof = synthesize(paper_road(), t, rng=4)
    force = 50.0 * np.sin(2 * np.pi * 1.5 * t)
    resp = simulate(bus, prof, forces={"driver": force}, return_states=True, progress=True)
    u = np.zeros((bus.ninputs, t.size))
    u[:8] = prof.as_inputs()
    u[bus.input_labels.index("force_driver")] = force
    ref = ct.forced_response(bus, t, u, return_x=True)
    assert np.all(rel_to_peak(resp.outputs, ref.outputs) < 1e-9)
    np.testing.assert_allclose(resp.states, ref.states, rtol=0, atol=1e-9 * np.abs(ref.states).max())
    np.testing.assert_array_equal(resp.inputs, u)  # exact: the inputs as given, stored


def test_single_harmonic_reaches_the_exact_steady_state():
    # One harmonic per track (N = 1 at 2.5 Hz): after the transient (60 s; slowest bus mode decays
    # faster than e^{-0.5 t}) every seat output equals Re(Σ_j H_j(jω) c_j e^{jωt}) with the
    # frequency response of busctrl.analysis.frequency. The simulation's only error is the linear
    # interpolation of the input between samples, ~(ωh)²/12 = 2e-6 at h = 2e-4 s: allow 2e-5.
    road = JohannessonRoad(band_hz=(2.0, 3.0))
    h = 2e-4
    t = np.arange(int(60 / h) + 1) * h
    prof = synthesize(road, t, rng=5, n_harmonics=1)
    bus = build_bus(PARAMS)
    outs = ["z_driver", "a_driver", "z_p1", "a_p2", "travel_p2"]
    resp = simulate(bus, prof, outputs=outs)
    f, amp = prof.f_hz[0], prof.amplitude[0]
    w = 2 * np.pi * f
    c_front = amp * np.exp(1j * prof.phases[:, 0])
    c = np.concatenate([c_front, c_front * np.exp(-1j * w * prof.delays["rear_left"])])  # fl, fr, rl, rr
    u = np.concatenate([c, 1j * w * c])
    H = ModalResponse(bus, inputs=road_inputs(), outputs=outs)([w])[:, :, 0]
    steady = np.real((H @ u)[:, None] * np.exp(1j * w * t)[None, :])
    late = t > 50
    assert np.all(rel_to_peak(np.asarray(resp.outputs)[:, late], steady[:, late]) < 2e-5)


def test_long_record_mean_square_matches_the_harmonic_spectrum():
    # Seat displacement and acceleration over 200 s at 1 kHz (first 20 s dropped): the mean
    # square of the steady response is Σ_i |Σ_j H_j(Ω_i) c_ij|²/2 plus cross terms between
    # harmonics that average out as 1/(T·ΔΩ) = 1/(180·0.02475) ~ 0.2 per pair with random
    # phases; 5 % (the criterion for the simulation method) holds with margin.
    road = paper_road()
    t = np.arange(200_001) * 1e-3
    prof = synthesize(road, t, rng=6)
    bus = build_bus(PARAMS)
    outs = ["z_driver", "a_driver", "z_p2", "a_p1"]
    resp = simulate(bus, prof, outputs=outs)
    keep = t >= 20
    ms_sim = np.mean(np.asarray(resp.outputs)[:, keep] ** 2, axis=1)
    w = 2 * np.pi * prof.f_hz
    c_front = prof.amplitude * np.exp(1j * prof.phases)  # (2, N)
    c = np.vstack([c_front, c_front * np.exp(-1j * w * prof.delays["rear_left"])])
    u = np.vstack([c, 1j * w * c])  # (8, N)
    H = ModalResponse(bus, inputs=road_inputs(), outputs=outs)(w)  # (4, 8, N)
    ms_exact = np.sum(np.abs(np.einsum("ijk,jk->ik", H, u)) ** 2, axis=1) / 2
    np.testing.assert_allclose(ms_sim, ms_exact, rtol=0.05)


@pytest.mark.parametrize(
    "A",
    [
        [[-3.0, 0.0], [0.0, -40.0]],  # real modes only (weight 1, no conjugate pair)
        [[-2.0, 1.0], [0.0, -2.0]],  # defective (Jordan block): falls back to forced_response
    ],
)
def test_real_and_defective_modes_match_forced_response(A):
    t = np.arange(3000) * 1e-3
    prof = synthesize(paper_road(), t, rng=7, n_harmonics=200)
    sys = ct.ss(A, [[1.0, 0.0], [0.5, 0.2]], [[1.0, 0.0], [0.3, 1.0]], [[0.0, 0.0], [0.0, 0.1]],
                inputs=["road_rear_left", "road_rate_rear_right"], outputs=["p", "q"])
    resp = simulate(sys, prof, x0=[0.001, 0.0])
    ref = ct.forced_response(sys, t, prof.as_inputs()[[2, 7]], X0=[0.001, 0.0])
    assert np.all(rel_to_peak(resp.outputs, ref.outputs) < 1e-10)


def test_short_records_and_repeated_calls_are_independent():
    # 2 and 3 samples (the real filters start at the third); the reused output buffer must not
    # alias the outputs of an earlier call
    bus = build_bus(PARAMS, PAPER_ABSORBERS)
    for n_t in (2, 3, 40):
        t = np.arange(n_t) * 1e-3
        prof = synthesize(paper_road(), t, rng=5, n_harmonics=50)
        x0 = np.full(bus.nstates, 1e-3)
        resp = simulate(bus, prof, x0=x0)
        ref = ct.forced_response(bus, t, resp.inputs, X0=x0)
        np.testing.assert_allclose(resp.outputs, ref.outputs, rtol=0, atol=1e-9 * np.abs(ref.outputs).max())
    t = np.arange(2000) * 1e-3
    first = simulate(bus, synthesize(paper_road(), t, rng=8))
    kept = first.outputs.copy()
    simulate(bus, synthesize(paper_road(), t, rng=9))
    np.testing.assert_array_equal(first.outputs, kept)


def test_outputs_are_indexed_by_name():
    t = np.arange(1000) * 1e-3
    prof = synthesize(paper_road(), t, rng=1)
    bus = build_bus(PARAMS)
    full = simulate(bus, prof)
    some = simulate(bus, prof, outputs=["a_p1", "z_driver"])
    assert some.outputs.shape == (2, t.size)
    np.testing.assert_allclose(some.outputs[0], full.outputs[full.output_labels.index("a_p1")], rtol=1e-13,
                               atol=1e-15)
    np.testing.assert_array_equal(some.time, t)


def test_bad_inputs_are_rejected():
    t = np.arange(100) * 1e-3
    prof = synthesize(paper_road(), t, rng=1)
    bus = build_bus(PARAMS)
    with pytest.raises(ParameterError, match="none of the road inputs"):
        simulate(ct.ss([[-1]], [[1]], [[1]], [[0]], inputs="u", outputs="y"), prof)
    with pytest.raises(ParameterError, match="not in system"):
        simulate(bus, prof, outputs=["z_nowhere"])
    with pytest.raises(ParameterError, match=r"forces\['driver'\]: expected shape \(100,\)"):
        simulate(bus, prof, forces={"driver": np.zeros(5)})
    with pytest.raises(ParameterError, match="input 'seat9' not in system"):
        simulate(bus, prof, forces={"seat9": 0.0})
    with pytest.raises(ParameterError, match="continuous-time"):
        simulate(ct.c2d(quarter_car(), 1e-3), prof)
    with pytest.raises(ParameterError, match="RoadProfile"):
        simulate(bus, prof.as_inputs())
    uneven = synthesize(paper_road(), np.sort(np.random.default_rng(0).uniform(0, 1, 50)), rng=1)
    with pytest.raises(ParameterError, match="must be uniform"):
        simulate(bus, uneven)


def test_seat_statistics_closed_forms():
    # a hand-made response: z = 0.01 sin(2π·2t), a = 3 sin(2π·5t) over 10 s at 500 Hz
    fs, T = 500.0, 10.0
    t = np.arange(int(T * fs)) / fs
    z = 0.01 * np.sin(2 * np.pi * 2 * t)
    a = 3.0 * np.sin(2 * np.pi * 5 * t)
    resp = ct.TimeResponseData(t, np.vstack([z, a]), output_labels=["z_driver", "a_driver"], issiso=False)
    from busctrl.analysis.comfort import wk_weighting
    from busctrl.analysis.simulation import seat_statistics

    s = seat_statistics(resp, ["driver"], settle_s=5.0)["driver"]
    assert s["displacement_rms_m"] == pytest.approx(0.01 / np.sqrt(2), rel=1e-12)
    assert s["acceleration_peak_m_s2"] == pytest.approx(3.0, rel=1e-12)
    # from rest, after 5 s the weighted sine is in steady state to ~1e-5 (see test_comfort)
    assert s["weighted_acceleration_rms_m_s2"] == pytest.approx(3 * abs(wk_weighting(5.0)) / np.sqrt(2), rel=1e-4)
    assert s["comfort_reaction"] == "very uncomfortable to extremely uncomfortable"  # 2.2 m/s²
    with pytest.raises(ParameterError, match="settle_s"):
        seat_statistics(resp, ["driver"], settle_s=20.0)


def test_cli_simulate_json_matches_the_library(capsys, tmp_path):
    import json

    from busctrl.analysis.simulation import seat_statistics
    from busctrl.cli import main

    png = tmp_path / "sim.png"
    args = ["simulate", "--json", "--absorbers", "paper", "--duration", "4", "--seed", "2", "--settle", "0",
            "--compare", "--plot", str(png)]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert png.stat().st_size > 0
    t = np.arange(4001) / 1000.0
    prof = synthesize(paper_road(), t, rng=2)
    resp = simulate(build_bus(PARAMS, PAPER_ABSORBERS), prof)
    lib = seat_statistics(resp)
    for seat in ("driver", "p1", "p2"):
        for key in ("displacement_rms_m", "acceleration_peak_m_s2", "vdv_m_s1_75", "travel_rms_m"):
            assert out["seats"][seat][key] == pytest.approx(lib[seat][key], rel=1e-9)
        z = np.asarray(resp.outputs)[resp.output_labels.index(f"z_{seat}")]
        assert out["seats"][seat]["displacement_rms_m"] == pytest.approx(np.sqrt(np.mean(z**2)), rel=1e-9)
    assert set(out["seats_without_absorbers"]) == {"driver", "p1", "p2"}


def test_cli_simulate_rejects_bad_input(capsys):
    from busctrl.cli import main

    assert main(["simulate", "--duration", "-1"]) == 2
    assert "--duration" in capsys.readouterr().err
    assert main(["simulate", "--absorbers", "maybe"]) == 2
