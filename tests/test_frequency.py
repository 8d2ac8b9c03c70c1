"""Fast frequency response and the harmonic road."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from busctrl import PAPER_ABSORBERS, Bus, BusParameters, ParameterError, build_bus, seat_displacement_amplitude
from busctrl.analysis.frequency import (
    HARMONIC_ROAD_INPUT,
    ModalResponse,
    frequency_response,
    harmonic_road_input,
    harmonic_road_phasors,
    harmonic_road_response,
)
from busctrl.model.vehicle_io import paper_bus
from busctrl.plots.frequency import bode, physical_response, plot_seat_amplitude


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


@pytest.mark.parametrize("damped", [True, False])
def test_fast_frequency_response_equals_python_control(damped):
    sys = _model(Bus(absorbers=PAPER_ABSORBERS), damped).system
    omega = np.logspace(-1, 3, 1000)
    fast = ModalResponse(sys)(omega)
    ref = ct.frequency_response(sys, omega).complex
    assert fast.shape == ref.shape == (sys.noutputs, sys.ninputs, omega.size)
    scale = np.abs(ref).max(axis=2, keepdims=True)
    mask = scale[..., 0] > 0
    assert np.max((np.abs(fast - ref) / np.where(scale > 0, scale, 1.0))[mask]) < 1e-9


def test_fallback_path_for_a_defective_matrix():
    # A Jordan block: modal superposition is impossible, the batched solve must be used.
    sys = ct.ss([[-1.0, 1.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    omega = np.array([0.0, 0.5, 2.0])
    exact = 1.0 / (1j * omega + 1.0) ** 2  # 1/(s+1)²
    engine = ModalResponse(sys)
    assert not engine.modal
    np.testing.assert_allclose(engine(omega)[0, 0], exact, rtol=1e-12)
    np.testing.assert_allclose(engine.apply(omega, np.ones((1, 3)))[0], exact, rtol=1e-12)


def test_harmonic_road_delay_is_exact():
    omega = np.array([0.0, 3.0, 17.0])
    u = harmonic_road_input(omega, paper_bus(), speed=20.0, amplitude=0.02)
    np.testing.assert_allclose(u[0], 0.02)
    np.testing.assert_allclose(u[1], 0.02)
    np.testing.assert_allclose(u[2], 0.02 * np.exp(-1j * omega * 5.65 / 20.0), rtol=1e-15)
    np.testing.assert_allclose(u[4:], 1j * omega * u[:4], rtol=1e-15)


def test_zero_frequency_response_is_the_road_amplitude():
    amp = seat_displacement_amplitude(Bus(absorbers=PAPER_ABSORBERS), [0.0])
    for seat in ("driver", "p1", "p2"):
        assert amp[seat][0] == pytest.approx(0.02, rel=1e-12)  # rigid lift by 2 cm


def test_roll_vanishes_for_a_symmetric_bus_on_the_symmetric_road():
    # Seats on the centre line make the bus left-right symmetric; the harmonic road is too.
    p = BusParameters(driver_seat_y=0.0, p1_seat_y=0.0, p2_seat_y=0.0)
    z = harmonic_road_phasors(build_bus(p), np.linspace(1, 60, 50), ["roll_body", "roll_front_axle", "pitch_body"],
                              vehicle=p)
    # Roll is not excited (round-off only), pitch is.
    assert np.abs(z[:2]).max() < 1e-12 * np.abs(z[2]).max()
    # The paper's seats are off the centre line, so its bus does roll on the same road.
    z = harmonic_road_phasors(build_bus(), np.linspace(1, 60, 50), ["roll_body", "pitch_body"])
    assert np.abs(z[0]).max() > 1e-3 * np.abs(z[1]).max()


def test_wheelbase_filter_zero_in_pitch_free_heave():
    """At ω l/V = π the rear wheels are in antiphase: a pure axle-heave output sees the sum of both axles."""
    p = BusParameters()
    speed = 80 / 3.6
    omega = np.array([np.pi * speed / p.wheelbase])
    phys = physical_response(build_bus(p), omega, ["road_front_left", "harmonic_road"], ["z_front_axle"],
                             vehicle=p, speed=speed)
    H = phys.frdata[0]
    # harmonic_road = fl + fr + e^{-jπ}(rl + rr); check against the sum of the four wheel responses.
    wheels = ["road_front_left", "road_front_right", "road_rear_left", "road_rear_right"]
    four = physical_response(build_bus(p), omega, wheels, ["z_front_axle"])
    c = four.frdata[0]
    np.testing.assert_allclose(H[1], c[0] + c[1] - c[2] - c[3], rtol=1e-10)


def test_frequency_response_errors():
    bus = build_bus()
    with pytest.raises(ParameterError, match=r"output\(s\) \['z_nowhere'\] not in system"):
        frequency_response(bus, [1.0], outputs=["z_nowhere"])
    with pytest.raises(ParameterError, match=r"omega = -1\.0 rad/s"):
        frequency_response(bus, [1.0, -1.0])
    with pytest.raises(ParameterError, match="continuous-time") as err:
        frequency_response(ct.ss(bus.A, bus.B, bus.C, bus.D, 0.01, name="sampled_bus"), [1.0])
    # the message names the system, its type and its sampling time, never its printout (tens of kB)
    assert len(str(err.value)) < 300
    assert "StateSpace 'sampled_bus' (discrete, dt = 0.01 s)" in str(err.value)
    with pytest.raises(ParameterError, match=r"speed = 0\.0 m/s"):
        harmonic_road_input([1.0], paper_bus(), speed=0.0, amplitude=0.02)


def test_bode_and_amplitude_plots_draw_what_was_asked():
    bus = build_bus()
    cplt = bode(bus, ["road_front_left", "force_p1"], ["a_p1"], np.logspace(0, 2, 50), hz=True,
                natural_frequencies=[10.0, 21.2])
    assert cplt.axes.shape == (2, 2)
    omega = np.linspace(0.1, 30, 100)
    fig = plot_seat_amplitude(omega, {"damped": seat_displacement_amplitude(None, omega)})
    assert len(fig.axes) == 3


def test_frequency_response_is_python_control_data_with_the_signal_names():
    bus = build_bus(absorbers=PAPER_ABSORBERS)
    omega = np.logspace(0, 2, 40)
    resp = frequency_response(bus, omega, inputs=["road_front_left", "force_p1"], outputs=["z_p1", "a_p1"])
    assert isinstance(resp, ct.FrequencyResponseData)
    assert resp.input_labels == ["road_front_left", "force_p1"]
    assert resp.output_labels == ["z_p1", "a_p1"]
    np.testing.assert_array_equal(resp.omega, omega)
    # the same numbers as python-control's own response of the sub-system (independent evaluation)
    ref = ct.frequency_response(bus[["z_p1", "a_p1"], ["road_front_left", "force_p1"]], omega)
    np.testing.assert_allclose(resp.frdata, ref.frdata, rtol=1e-9, atol=1e-12 * np.abs(ref.frdata).max())
    # python-control's plotting and indexing take it as it is
    cplt = ct.bode_plot(resp)
    assert cplt.lines.shape == (4, 2)
    assert resp["a_p1", "force_p1"].frdata.shape == (1, 1, omega.size)


def test_modal_response_is_reusable_and_apply_equals_h_times_u():
    bus = build_bus(absorbers=PAPER_ABSORBERS)
    engine = ModalResponse(bus, inputs=["road_front_left", "road_rate_front_left"], outputs=["z_driver", "z_p2"])
    rng = np.random.default_rng(3)
    for omega in (np.linspace(0.5, 30, 7), np.array([2.0, 80.0])):
        u = rng.standard_normal((2, omega.size)) + 1j * rng.standard_normal((2, omega.size))
        H = engine(omega)
        np.testing.assert_allclose(engine.apply(omega, u), np.einsum("ijk,jk->ik", H, u), rtol=1e-12)
    with pytest.raises(ParameterError, match=r"shape \(n_inputs, n_freq\)"):
        engine.apply([1.0], np.ones((3, 1)))


def test_harmonic_road_response_is_named_data_and_equals_the_summed_wheels():
    bus = build_bus()
    omega = np.array([0.5, 4.0, 9.0])
    resp = harmonic_road_response(bus, omega, ["z_driver", "pitch_body"], speed=15.0, amplitude=0.01)
    assert isinstance(resp, ct.FrequencyResponseData)
    assert resp.input_labels == [HARMONIC_ROAD_INPUT] and resp.output_labels == ["z_driver", "pitch_body"]
    # independent: python-control's response to each wheel, each wheel delayed by (x_front - x)/V
    v = paper_bus()
    wheels = v.wheel_names
    H = ct.frequency_response(bus[["z_driver", "pitch_body"], [f"road_{w}" for w in wheels]
                                  + [f"road_rate_{w}" for w in wheels]], omega).frdata
    delays = v.wheel_delays(15.0)
    d = np.array([np.exp(-1j * omega * delays[w]) for w in wheels])
    expected = 0.01 * (np.einsum("ijk,jk->ik", H[:, :4], d) + np.einsum("ijk,jk->ik", H[:, 4:], 1j * omega * d))
    np.testing.assert_allclose(resp.frdata[:, 0], expected, rtol=1e-9)
    ct.bode_plot(resp)


def test_a_reused_engine_must_cover_the_road_inputs():
    bus = build_bus()
    engine = ModalResponse(bus, inputs=["road_front_left"], outputs=["z_p1"])
    with pytest.raises(ParameterError, match="road inputs"):
        harmonic_road_phasors(engine, [1.0], vehicle=paper_bus())
    with pytest.raises(ParameterError, match="vehicle"):
        harmonic_road_phasors(engine, [1.0])


def test_response_psd_is_a_named_labelled_result():
    from busctrl.analysis.psd import psd_values, response_psd, track_transfer
    from busctrl.road.profiles import paper_road

    bus, road = build_bus(), paper_road()
    f = np.array([0.7, 2.0, 5.0, 11.0])
    psd = response_psd(bus, f, ["z_p1", "aw_p1", "pitch_body"], road)
    assert psd.names == ("z_p1", "aw_p1", "pitch_body")
    assert psd.units == ("m²/Hz", "(m/s²)²/Hz", "rad²/Hz")
    np.testing.assert_array_equal(psd.f_hz, f)
    # exact: response_psd wraps this same call of psd_values (same system, grid, outputs and road)
    np.testing.assert_array_equal(psd.values, psd_values(bus, f, ["z_p1", "aw_p1", "pitch_body"], road))
    # independent: both tracks' |H|² times the road PSD
    H = track_transfer(bus, f, ["z_p1"], speed=road.speed)[0]
    np.testing.assert_allclose(psd["z_p1"], (np.abs(H[0]) ** 2 + np.abs(H[1]) ** 2) * road.psd(f), rtol=1e-12)
    # the array-like behaviour of the earlier bare result
    np.testing.assert_array_equal(np.asarray(psd), psd.values)
    np.testing.assert_array_equal(psd[1], psd.values[1])
    assert [row.shape for row in psd] == [(4,)] * 3 and len(psd) == 3 and psd.shape == (3, 4)
    assert psd.variance()["z_p1"] == pytest.approx(np.trapezoid(psd.values[0], f), rel=1e-12)
    ax = psd.plot()
    assert [line.get_label() for line in ax.get_lines()] == list(psd.names)
    np.testing.assert_allclose(ax.get_lines()[0].get_xdata(), 2 * np.pi * f)  # rad/s at the bottom
    with pytest.raises(ParameterError, match="'a_p9' not in this PSD"):
        psd["a_p9"]
