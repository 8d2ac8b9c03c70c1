"""Comfort map of a three-axle coach: busctrl's engine against control.frequency_response of the whole bus.

Both integrate the same PSDs on the same refined grids (busctrl.analysis.quadrature.integrate_psd); the
alternative takes every seat's and the body's outputs from ``control.frequency_response`` of
the interconnected bus. The interconnection itself is built once, outside the timing. The entry
also reports busctrl's seconds for vehicles with 3, 13, 49 and 100 seats (the coach's seats first,
then extra rows), which should grow about linearly.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import control as ct
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import best_time

from busctrl import build_bus, comfort_map, example_vehicle
from busctrl.analysis.comfort import wk_weighting
from busctrl.analysis.quadrature import integrate_psd
from busctrl.model.vehicle import Seat
from busctrl.road.inputs import road_inputs, track_phasors, track_transfer
from busctrl.road.profiles import paper_road

NAME = "comfort_map"


def _with_seats(n: int):
    coach = example_vehicle("coach-3axle")
    seats = list(coach.seats[:n])
    row = 0
    while len(seats) < n:  # extra rows on an upper deck's footprint (distinct body points)
        for y in (0.95, 0.5, -0.5, -0.95):
            if len(seats) < n:
                seats.append(Seat(f"u{row}{len(seats)}", 4.4 - 0.8 * row, y + 0.01, 90.0, 4.0e4, 220.0))
        row += 1
    return dataclasses.replace(coach, seats=tuple(seats))


def _reference(bus, vehicle, road, nx=20, ny=5):
    """The same map with every seat's outputs from control.frequency_response of the full bus."""
    from busctrl.analysis.comfortmap import floor_grid

    x_m, y_m = floor_grid(vehicle, nx, ny)
    fx, fy = np.meshgrid(x_m, y_m)
    points = np.stack([np.ones(fx.size), fy.ravel(), -fx.ravel()])
    seats = vehicle.seat_names
    outs = ["z_body", "roll_body", "pitch_body"] + [f"z_{s}" for s in seats] + [f"travel_{s}" for s in seats]
    sub = bus[outs, road_inputs(vehicle)]

    def psd(f):
        w = 2 * np.pi * f
        H = np.asarray(ct.frequency_response(sub, w).complex)
        per_track = track_transfer(H, track_phasors(w, vehicle, road.speed))
        wk_acc = -(w**2) * np.asarray(wk_weighting(f))
        floor = np.einsum("dp,dtk->ptk", points, per_track[:3])
        z, travel = per_track[3:3 + len(seats)], per_track[3 + len(seats):]
        rows = [np.sum(np.abs(h) ** 2, axis=1) for h in (floor * wk_acc, z * wk_acc, z * -(w**2), z, travel)]
        return np.concatenate(rows) * road.psd(f)[None, :]

    variance, _, _ = integrate_psd(psd, bus, road.band_hz)
    return np.sqrt(variance)


def run() -> dict:
    road = paper_road()
    coach = example_vehicle("coach-3axle")
    bus = build_bus(coach)  # built (and cached) outside the timing, for both
    t_ours, m = best_time(lambda: comfort_map(coach, road), repeat=3)
    t_ref, ref = best_time(lambda: _reference(bus, coach, road), repeat=1, min_total=0.0)
    ours = np.concatenate([m.floor_weighted_acceleration_rms_m_s2.ravel()]
                          + [np.array([m.seats[s][k] for s in coach.seat_names])
                             for k in ("weighted_acceleration_rms_m_s2", "acceleration_rms_m_s2",
                                       "displacement_rms_m", "travel_rms_m")])
    seconds = {}
    for n in (3, 13, 49, 100):
        v = _with_seats(n)
        build_bus(v)
        seconds[str(n)] = best_time(lambda v=v: comfort_map(v, road), repeat=3)[0]
    return {"ratio": t_ref / t_ours, "baseline": "control.frequency_response of the whole bus, same integration",
            "max_rel_diff": float(np.max(np.abs(ours - ref) / np.abs(ref))), "seats": len(coach.seats),
            "floor_points": int(m.floor_weighted_acceleration_rms_m_s2.size), "busctrl_s": t_ours,
            "control_s": t_ref, "seconds_by_seats": seconds}
