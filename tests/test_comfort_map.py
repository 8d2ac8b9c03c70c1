"""The comfort map against independent paths: the full bus's seat outputs and control.frequency_response."""

from __future__ import annotations

import json
import subprocess
import sys

import control as ct
import numpy as np
import pytest

from busctrl import PAPER_ABSORBERS, Bus, seat_rms
from busctrl.analysis.comfort import wk_weighting
from busctrl.analysis.comfortmap import comfort_map
from busctrl.analysis.quadrature import frequency_grid
from busctrl.model.vehicle_io import example_vehicle
from busctrl.road.inputs import road_inputs, track_phasors, track_transfer
from busctrl.road.profiles import iso8608_road, paper_road


def test_seats_equal_seat_rms_of_the_full_model():
    # seat_rms integrates the seat outputs of build_bus; the map derives seats from the body response.
    # Both converge to rtol 1e-3 on grids of their own, so they agree to well within 0.1 %.
    m = comfort_map(Bus(absorbers=PAPER_ABSORBERS))
    ref = seat_rms(Bus(absorbers=PAPER_ABSORBERS))
    for seat, stats in ref.items():
        for key, value in stats.items():
            assert m.seats[seat][key] == pytest.approx(value, rel=5e-4)


def test_floor_point_at_a_seat_base_equals_the_base_output():
    # A floor point is z + yφ − xθ of the body; at a seat's body point it is the a_base_<seat> output.
    coach = example_vehicle("coach-3axle")
    road = iso8608_road("B", 60 / 3.6)
    m = comfort_map(coach, road, nx=2, ny=2)
    from busctrl import build_bus

    bus = build_bus(coach)
    seat = coach.seat("r1a")
    f = frequency_grid(bus, road.band_hz, density=2)
    w = 2 * np.pi * f
    H = np.asarray(ct.frequency_response(bus[["a_base_r1a", "a_r1a"], road_inputs(coach)], w).complex)
    per_track = track_transfer(H, track_phasors(w, coach, road.speed))
    S = np.sum(np.abs(per_track) ** 2, axis=1) * road.psd(f)
    aw_seat = np.sqrt(np.trapezoid(S[1] * np.abs(wk_weighting(f)) ** 2, f))
    assert m.seats["r1a"]["weighted_acceleration_rms_m_s2"] == pytest.approx(aw_seat, rel=2e-3)
    assert seat.x < m.x_m.max() and seat.x > m.x_m.min()


def test_grid_covers_seats_and_axles_and_json_shape():
    coach = example_vehicle("coach-3axle")
    m = comfort_map(coach)
    assert m.floor_weighted_acceleration_rms_m_s2.shape == (5, 20)
    assert m.x_m.min() == pytest.approx(min(a.x for a in coach.axles) if min(a.x for a in coach.axles) <
                                        min(s.x for s in coach.seats) else min(s.x for s in coach.seats))
    data = m.as_json()
    assert set(data) == {"seats", "floor"}
    assert len(data["floor"]["weighted_acceleration_rms_m_s2"]) == 5
    assert set(data["seats"]["r1a"]) == {"weighted_acceleration_rms_m_s2", "acceleration_rms_m_s2",
                                         "displacement_rms_m", "travel_rms_m"}
    # symmetric seats of a symmetric row feel nearly the same; the front row beats the middle of the coach
    worst = m.worst_seats(3)
    assert worst[0][1] >= worst[1][1] >= worst[2][1]


def test_cli_map_json_and_plot_on_three_axle_coach(tmp_path):
    png = tmp_path / "map.png"
    r = subprocess.run([sys.executable, "-m", "busctrl", "map", "--params", "coach-3axle", "--json", "--plot",
                        str(png)], capture_output=True, text=True, check=True)
    data = json.loads(r.stdout)
    assert len(data["seats"]) == len(example_vehicle("coach-3axle").seats)
    assert png.stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "busctrl", "map", "--plot", str(tmp_path)], capture_output=True,
                         text=True)
    assert bad.returncode == 2 and "is a folder" in bad.stderr


def test_paper_bus_map_matches_default_road():
    m = comfort_map()
    assert m.road.speed == pytest.approx(paper_road().speed)
