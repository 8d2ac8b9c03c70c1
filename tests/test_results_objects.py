"""Results are objects: seat statistics, harmonic-road amplitudes and peaks, method comparisons, modes.

Each result's ``.to_frame()`` carries the same numbers as its mapping access, ``.as_json()``
survives ``json.dumps``/``json.loads`` unchanged, ``.plot()`` draws a figure naming the seats,
and ``method``/``band_hz`` are what was asked. Two physics checks run against paths that share
no code with the library's: the seat's a_w against the ISO 2631-1 Wk-weighted PSD integrated
here with numpy, and the harmonic-road amplitude against python-control's frequency response.
"""

from __future__ import annotations

import json
import math
import pickle

import control as ct
import matplotlib.figure
import numpy as np
import pytest

import busctrl
from busctrl import PAPER_ABSORBERS, build_bus, paper_bus, seat_rms
from busctrl.analysis.methodcomparison import compare_methods
from busctrl.analysis.seatstats import SeatStatistics, SeatValues
from busctrl.analysis.simulation import seat_statistics
from busctrl.design.paper import SeatPeaks
from busctrl.metrics import (
    ACCELERATION_RMS,
    COMFORT_REACTION,
    DISPLACEMENT_RMS,
    MTVV,
    TRAVEL_RMS,
    VDV,
    WEIGHTED_ACCELERATION_RMS,
)
from busctrl.plain import plain
from busctrl.road.profiles import iso8608_road, paper_road

SEATS = ("driver", "p1", "p2")


def _frame_matches_mapping(result, frame) -> None:
    """Every row of a tidy frame is the mapping's value, and every numeric mapping value has a row."""
    n = 0
    for row in frame.itertuples(index=False):
        expected = result[row.seat][row.metric]
        if expected is None:
            assert math.isnan(row.value)
        else:
            assert row.value == expected  # the same float, only copied
        n += 1
    numeric = sum(1 for s in result for v in result[s].values() if not isinstance(v, str))
    assert n == numeric


def _json_round_trip(doc) -> None:
    assert json.loads(json.dumps(doc, allow_nan=False)) == doc


def _xtick_labels(fig: matplotlib.figure.Figure) -> list[str]:
    fig.canvas.draw()
    return [t.get_text() for t in fig.axes[0].get_xticklabels()]


@pytest.fixture(scope="module")
def spectral():
    return seat_rms()


def test_seat_rms_is_an_immutable_typed_mapping(spectral):
    assert isinstance(spectral, SeatStatistics) and not isinstance(spectral, dict)
    assert isinstance(spectral["p1"], SeatValues) and not isinstance(spectral["p1"], dict)
    assert spectral.seats == SEATS == tuple(spectral)
    assert set(spectral.statistics) == {DISPLACEMENT_RMS, ACCELERATION_RMS, WEIGHTED_ACCELERATION_RMS, TRAVEL_RMS}
    with pytest.raises(TypeError):
        spectral["p1"][WEIGHTED_ACCELERATION_RMS] = 0.0  # type: ignore[index]
    with pytest.raises(TypeError):
        spectral["p9"] = spectral["p1"]  # type: ignore[index]
    with pytest.raises(KeyError, match="p9"):
        spectral["p9"]
    # a copy that pickles (the report caches results across processes) is equal to the original
    again = pickle.loads(pickle.dumps(spectral))
    assert again == spectral and again.method == spectral.method and again.band_hz == spectral.band_hz


def test_seat_rms_states_method_band_road_and_speed(spectral):
    road = paper_road()
    assert spectral.method == "spectral"
    assert spectral.band_hz == road.band_hz == (0.5, 50.0)
    assert spectral.speed_m_s == pytest.approx(80 / 3.6, rel=1e-15)
    narrow = iso8608_road("C", 50 / 3.6, band_hz=(1.0, 20.0))
    r = seat_rms(road=narrow, method="covariance")
    assert r.method == "covariance" and r.band_hz == (1.0, 20.0) and r.road is narrow
    assert r.speed_m_s == pytest.approx(50 / 3.6, rel=1e-15)


def test_seat_rms_frame_json_and_plot(spectral):
    frame = spectral.to_frame()
    assert list(frame.columns) == ["seat", "metric", "value", "unit", "method"]
    _frame_matches_mapping(spectral, frame)
    assert set(frame["method"]) == {"spectral"}
    units = dict(zip(frame["metric"], frame["unit"]))
    assert units[WEIGHTED_ACCELERATION_RMS] == "m/s²" and units[DISPLACEMENT_RMS] == "m"
    doc = spectral.as_json()
    _json_round_trip(doc)
    assert doc["method"] == "spectral" and doc["band_hz"] == [0.5, 50.0]
    assert doc["seats"]["p2"][TRAVEL_RMS] == spectral["p2"][TRAVEL_RMS]
    assert doc["road"]["kind"] == "JohannessonRoad"
    assert plain(spectral) == doc  # the one JSON conversion asks the result, even though it is a mapping
    fig = spectral.plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    assert _xtick_labels(fig) == list(SEATS)
    heights = [p.get_height() for p in fig.axes[0].patches if p.get_width() < 1.0]  # bars, not the bands
    assert heights == pytest.approx([spectral[s][WEIGHTED_ACCELERATION_RMS] for s in SEATS], rel=1e-15)


def _wk_iso2631(f_hz: np.ndarray) -> np.ndarray:
    """ISO 2631-1:1997 Annex A, Wk: band limiting (0.4 Hz, 100 Hz), a-v transition, upward step (Table A.1)."""
    s = 2j * np.pi * f_hz
    w = lambda f: 2 * np.pi * f  # noqa: E731
    q = 1 / math.sqrt(2)
    high_pass = s**2 / (s**2 + w(0.4) * s / q + w(0.4) ** 2)
    low_pass = w(100.0) ** 2 / (s**2 + w(100.0) * s / q + w(100.0) ** 2)
    transition = (1 + s / w(12.5)) / (1 + s / (0.63 * w(12.5)) + (s / w(12.5)) ** 2)
    step = (s**2 + w(2.37) * s / 0.91 + w(2.37) ** 2) / (s**2 + w(3.35) * s / 0.91 + w(3.35) ** 2)
    return high_pass * low_pass * transition * step


def test_wk_of_this_test_is_iso2631_table3():
    # ISO 2631-1 Table 3 (x1000): Wk = 482 at 1 Hz, 1054 at 6.3 Hz, 418 at 0.5 Hz; three digits -> 1e-3 absolute
    assert np.abs(_wk_iso2631(np.array([1.0, 6.3, 0.5]))) == pytest.approx([0.482, 1.054, 0.418], abs=1e-3)


def test_aw_is_the_integral_of_the_weighted_psd(spectral):
    # Independent path: python-control's frequency response of a_p1 to each wheel's displacement and
    # rate input, each wheel delayed by its axle's distance over the speed, the two tracks independent
    # with the road's PSD each; Wk from the standard's formulas above; numpy trapezoid on 40 001
    # log-spaced points over 0.5-50 Hz.
    v, road, seat = paper_bus(), paper_road(), "p1"
    bus = build_bus()
    f = np.geomspace(*road.band_hz, 40_001)
    w = 2 * np.pi * f
    names = list(bus.input_labels)
    sub = bus[[bus.output_labels.index(f"a_{seat}")], list(range(len(names)))]
    H = np.asarray(ct.frequency_response(sub, w).frdata)[0]  # (n_inputs, n_freq)
    delays = v.wheel_delays(road.speed)
    track = {"left": np.zeros_like(w, dtype=complex), "right": np.zeros_like(w, dtype=complex)}
    for wheel in v.wheels:
        e = np.exp(-1j * w * delays[wheel.name])
        track[wheel.side] += (H[names.index(f"road_{wheel.name}")]
                              + 1j * w * H[names.index(f"road_rate_{wheel.name}")]) * e
    psd = np.asarray(road.psd(f)) * np.abs(_wk_iso2631(f)) ** 2 * (abs(track["left"]) ** 2 + abs(track["right"]) ** 2)
    a_w = math.sqrt(np.trapezoid(psd, f))
    # the library's integral is converged to rtol 1e-3 on the variance (about 5e-4 on the RMS); the
    # trapezoid here, with 1.2e-4 relative spacing against resonances at least 2 % wide, is far finer
    assert spectral[seat][WEIGHTED_ACCELERATION_RMS] == pytest.approx(a_w, rel=1e-3)


def test_simulation_method_states_itself_and_adds_vdv():
    r = seat_rms(method="simulation", duration_s=40.0, seed=3)
    assert r.method == "simulation" and r.band_hz == paper_road().band_hz
    assert all(VDV in r[s] for s in SEATS)
    _frame_matches_mapping(r, r.to_frame())
    _json_round_trip(r.as_json())


def test_seat_statistics_of_a_record():
    # A 0.8 s record of z = A sin(2π·5t) and a = z'' : RMS A/√2 and (2π·5)²A/√2 (closed form, whole periods);
    # shorter than 1 s, so MTVV is not defined (None, NaN in the frame); comfort_reaction is text, not a row
    fs, amp, f0 = 1000.0, 0.01, 5.0
    t = np.arange(800) / fs
    z = amp * np.sin(2 * np.pi * f0 * t)
    a = -((2 * np.pi * f0) ** 2) * z
    resp = ct.TimeResponseData(t, np.vstack([z, a]), None, None, output_labels=["z_p1", "a_p1"], issiso=False)
    r = seat_statistics(resp)
    assert r.method == "record" and r.band_hz == (0.0, fs / 2) and r.road is None and r.speed_m_s is None
    assert r["p1"][DISPLACEMENT_RMS] == pytest.approx(amp / math.sqrt(2), rel=1e-12)  # 4 whole periods: exact
    assert r["p1"][ACCELERATION_RMS] == pytest.approx((2 * np.pi * f0) ** 2 * amp / math.sqrt(2), rel=1e-12)
    assert r["p1"][MTVV] is None and isinstance(r["p1"][COMFORT_REACTION], str)
    frame = r.to_frame()
    _frame_matches_mapping(r, frame)
    assert COMFORT_REACTION not in set(frame["metric"])
    _json_round_trip(r.as_json())


def test_method_comparison_faces():
    cmp = compare_methods()
    assert cmp.methods == ("spectral", "covariance")
    assert all(isinstance(cmp.results[m], SeatStatistics) and cmp.results[m].method == m for m in cmp.methods)
    frame = cmp.to_frame()
    for m in cmp.methods:
        _frame_matches_mapping(cmp.results[m], frame[frame["method"] == m])
    _json_round_trip(plain(cmp.as_json()))
    fig = cmp.plot()
    assert _xtick_labels(fig) == list(SEATS)
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == list(cmp.methods)


def test_comfort_map_seats_are_seat_statistics():
    m = busctrl.comfort_map(nx=2, ny=2)
    assert isinstance(m.seats, SeatStatistics) and m.seats.method == "spectral" and m.seats.band_hz == m.band_hz
    _json_round_trip(m.as_json())


def test_seat_amplitudes_faces_and_physics():
    # Independent path: python-control's frequency response of z_<seat> to the road inputs, each wheel's
    # displacement and rate input driven by the 2 cm harmonic road delayed by its axle; same formula on
    # a different solver, so agreement to 1e-9 (both are direct solves of the same 20-state system)
    omega = np.array([2.0, 6.4, 7.9, 12.0, 60.0])
    amp = busctrl.seat_displacement_amplitude(None, omega)
    assert amp.seats == SEATS and amp.speed_m_s == pytest.approx(80 / 3.6) and amp.road_amplitude_m == 0.02
    assert not amp["p1"].flags.writeable
    v, bus = paper_bus(), build_bus()
    delays = v.wheel_delays(amp.speed_m_s)
    names = list(bus.input_labels)
    H = np.asarray(ct.frequency_response(bus, omega).frdata)
    for seat in SEATS:
        i = bus.output_labels.index(f"z_{seat}")
        z = sum((H[i, names.index(f"road_{w.name}")] + 1j * omega * H[i, names.index(f"road_rate_{w.name}")])
                * np.exp(-1j * omega * delays[w.name]) for w in v.wheels)
        np.testing.assert_allclose(amp[seat], 0.02 * np.abs(z), rtol=1e-9)
    frame = amp.to_frame()
    assert list(frame.columns) == ["seat", "omega_rad_s", "metric", "value", "unit", "method"]
    for row in frame.itertuples(index=False):
        assert row.value == amp[row.seat][list(omega).index(row.omega_rad_s)]
    _json_round_trip(amp.as_json())
    fig = amp.plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    assert [ax.get_ylabel().split()[0] for ax in fig.axes[: len(SEATS)]] == list(SEATS)


def test_seat_peaks_faces_and_physics():
    peaks = busctrl.peak_seat_amplitude(busctrl.Bus(absorbers=PAPER_ABSORBERS))
    assert isinstance(peaks, SeatPeaks) and peaks.seats == SEATS
    assert peaks.band_rad_s == (0.0, 30.0) and peaks.suspension_damping is True
    # a peak is a maximum: no point of a uniform 0.01 rad/s grid over the band lies above it (up to the
    # 1e-12 round-off between two evaluations of the same response)
    grid = np.arange(0.0, 30.0 + 1e-9, 0.01)
    curve = busctrl.seat_displacement_amplitude(busctrl.Bus(absorbers=PAPER_ABSORBERS), grid)
    for seat in SEATS:
        assert peaks[seat].amplitude_m >= curve[seat].max() * (1 - 1e-12)
        # and the grid's best point is within the grid's resolution of it (a resonance 0.01 rad/s
        # off its top loses at most a few 1e-3 of its height at the damping ratios here, > 0.05)
        assert peaks[seat].amplitude_m <= curve[seat].max() * (1 + 5e-3)
    frame = peaks.to_frame()
    for row in frame.itertuples(index=False):
        assert row.value == getattr(peaks[row.seat], row.metric)
    _json_round_trip(peaks.as_json())
    assert _xtick_labels(peaks.plot()) == list(SEATS)


def test_modal_analysis_faces():
    m = busctrl.modal_analysis()
    frame = m.to_frame()
    np.testing.assert_array_equal(frame["omega_rad_s"].to_numpy(), m.omega_rad_s)
    assert list(frame["dominant_dof"]) == m.dominant_dof
    # each mode's kinetic energy shares sum to 1 (by construction of the fractions; round-off only)
    np.testing.assert_allclose(frame.filter(like="energy_").sum(axis=1), 1.0, rtol=1e-12)
    doc = m.as_json()
    _json_round_trip(doc)
    assert len(doc["poles"]["real"]) == 2 * len(m.dofs)


class _Design:
    """Stands in for a DesignResult in the trade study's faces (only what they read)."""

    objective = "weighted_acceleration"
    vehicle = paper_bus()

    def as_json(self) -> dict:
        return {"method": "h2"}


def test_design_results_frames_and_figures():
    from busctrl.design.sensitivity import SensitivityResult
    from busctrl.design.trade import MassTradeStudy

    sens = SensitivityResult(parameters=("seats.p1.damping", "seats.p1.stiffness"),
                             values={"seats.p1.damping": 220.0, "seats.p1.stiffness": 5.0e4},
                             units={"seats.p1.damping": "N·s/m", "seats.p1.stiffness": "N/m"},
                             sensitivity=np.array([[0.1, -0.3], [0.5, 0.2]]),
                             weighted_rms_m_s2={"p1": 1.9, "p2": 2.0})
    frame = sens.to_frame()
    for row in frame.itertuples(index=False):
        assert row.value == sens.sensitivity[sens.parameters.index(row.parameter), sens.seats.index(row.seat)]
    assert len(frame) == sens.sensitivity.size
    fig = sens.plot()
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["p1", "p2"]
    trade = MassTradeStudy(masses_kg=np.array([5.0, 10.0]), designs=[_Design(), _Design()],  # type: ignore[list-item]
                           reduction_percent={"p1": np.array([3.0, 6.0]), "p2": np.array([2.0, 4.5])})
    frame = trade.to_frame()
    for row in frame.itertuples(index=False):
        assert row.value == trade.reduction_percent[row.seat][list(trade.masses_kg).index(row.mass_kg)]
    _json_round_trip(trade.as_json())
    fig = trade.plot()
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["p1", "p2"]
