"""The one road parser: names, files, events, compositions, refusals, and the track sum of the engines."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl import build_bus
from busctrl.analysis.psd import psd_values, track_transfer
from busctrl.analysis.sweepgrid import make_sweep_road
from busctrl.cli import main
from busctrl.errors import ParameterError
from busctrl.road.driven import EventRoad, MeasuredRoad
from busctrl.road.events import Hump, Pothole
from busctrl.road.inputs import track_power
from busctrl.road.measured import MeasuredProfile, write_profile
from busctrl.road.profiles import ISO8608Road, JohannessonRoad, iso8608_road, paper_road, synthesize
from busctrl.road.spec import make_road


def test_names_give_todays_roads():
    assert make_road("johannesson", 20.0) == paper_road(20.0)
    assert make_road("iso-c", 15.0) == iso8608_road("C", 15.0)
    assert isinstance(make_road("iso-H", 15.0), ISO8608Road)
    # the sweep's roads come from the same parser
    assert make_sweep_road("iso-B", 10.0) == iso8608_road("B", 10.0)
    assert isinstance(make_sweep_road("johannesson", 10.0), JohannessonRoad)


def test_file_event_and_composition(tmp_path):
    rng = np.random.default_rng(11)
    prof = MeasuredProfile(0.05, rng.normal(0, 2e-3, 400), rng.normal(0, 2e-3, 400), source="test")
    path = tmp_path / "street.csv"
    write_profile(prof, path)
    road = make_road(str(path), 10.0)
    assert isinstance(road, MeasuredRoad) and road.length_m == pytest.approx(399 * 0.05)
    event = make_road("hump:shape=parabolic,height=0.08,at=3", 10.0)
    assert isinstance(event, EventRoad) and event.events == (Hump(shape="parabolic", height=0.08, at=3.0),)
    both = make_road(f"{path}+pothole:length=0.5,depth=0.03,at=4,track=left+hump:at=1e+1", 10.0)
    assert isinstance(both.base, MeasuredProfile) and both.length_m == road.length_m
    assert [e.kind for e in both.events] == ["pothole", "hump"]
    assert both.events[0] == Pothole(length=0.5, depth=0.03, at=4.0, track="left")
    assert both.events[1].at == 10.0  # "1e+1": a '+' not followed by an event kind stays in the number


def test_random_base_under_an_event_is_the_synthesized_road():
    """iso-C+EVENT: the front wheels see synthesize's random road (same seed, same harmonics) plus the event,
    relative to its value at the start; the sums agree to rounding (FFT evaluation, ~1e-13 of the amplitude)."""
    speed = 12.0
    road = make_road("iso-C+hump:height=0.05,at=30", speed, seed=5)
    t = np.arange(0, 4, 1e-3)
    ours = road.drive(t)
    ref = synthesize(iso8608_road("C", speed), t, rng=5)
    hump = Hump(height=0.05, at=30.0).elevation(speed * t)
    for i, wheel in enumerate(ref.wheels):
        if wheel.startswith("front"):
            expected = ref.displacement[i] - ref.displacement[i, 0] + hump
            assert np.max(np.abs(ours.displacement[i] - expected)) < 1e-12 * np.max(np.abs(ref.displacement))


def test_track_power_keeps_todays_numbers():
    """For a PowerLawRoad track_power is Σ|H_i|²·psd: the engines' numbers stay what they were (<= 1e-12)."""
    bus = build_bus()
    f = np.geomspace(0.5, 30, 50)
    road = paper_road()
    outputs = ["a_driver", "z_p1", "travel_p2"]
    H = track_transfer(bus, f, outputs, speed=road.speed)
    before = np.sum(np.abs(H) ** 2, axis=1) * road.psd(f)[None, :]
    assert np.max(np.abs(psd_values(bus, f, outputs, road) - before) / np.max(before, axis=1)[:, None]) <= 1e-12
    assert np.max(np.abs(track_power(H, road, f) - before)) <= 1e-12 * np.max(before)


def test_track_power_with_a_spectral_matrix():
    """Σ_ij H_i G_ij H_j*: fully correlated equal tracks (G = psd·[[1,1],[1,1]]) give |H_l + H_r|²·psd."""
    rng = np.random.default_rng(2)
    H = rng.normal(size=(3, 2, 7)) + 1j * rng.normal(size=(3, 2, 7))
    psd = rng.uniform(1, 2, 7)

    class Correlated:
        def track_psd_matrix(self, f):
            return np.ones((2, 2, 1)) * psd[None, None, :]

    expected = np.abs(H[:, 0] + H[:, 1]) ** 2 * psd
    assert np.allclose(track_power(H, Correlated(), np.arange(7.0)), expected, rtol=1e-13, atol=0)


@pytest.mark.parametrize(("argv", "words"), [
    (["simulate", "--road", "hump:height=abc"], ["height", "m"]),
    (["simulate", "--road", "hump:lenght=3"], ["lenght", "length [m]"]),
    (["simulate", "--road", "pothole:depth=40mm,at=0.05"], ["at", "m"]),
    (["simulate", "--road", "iso-C+table:plateau=-1"], ["plateau", "m"]),
    (["simulate", "--road", "nowhere.csv"], ["nowhere.csv", "no such"]),
    (["rms", "--road", "gravel"], ["gravel", "iso-A"]),
    (["rms", "--road", "hump:height=0.05"], ["no stationary PSD", "simulate"]),
    (["map", "--road", "step:height=0.02"], ["no stationary PSD", "simulate"]),
    (["simulate", "--road", "hump:height=0.05", "--duration", "5", "--speed-kmh", "-3"], ["--speed-kmh", "km/h"]),
])
def test_bad_roads_exit_2_with_one_line(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    for word in words:
        assert word in err


def test_a_run_longer_than_the_profile_is_refused_with_both_lengths(tmp_path, capsys):
    prof = MeasuredProfile(0.1, np.zeros(201), np.zeros(201), source="flat")
    path = tmp_path / "flat.csv"
    write_profile(prof, path)
    assert main(["simulate", "--road", str(path), "--speed-kmh", "36", "--duration", "3"]) == 2
    err = capsys.readouterr().err
    assert "30 m" in err and "20 m" in err  # 3 s at 10 m/s, and the profile's 20 m
    with pytest.raises(ParameterError, match="longer than the road profile"):
        make_road(str(path), 10.0).drive(np.arange(0, 2.5, 0.01))
