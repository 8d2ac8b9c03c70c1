"""The spectral engines on a measured road: through its track spectral matrix, cross-spectrum included.

A measured road (:class:`busctrl.road.driven.MeasuredRoad`) has correlated tracks; the validated
route for its seat statistics is :func:`busctrl.seat_rms` (spectral, through
:func:`busctrl.road.inputs.track_power`, checked against time simulation in test_road_drive.py).
Every other engine must agree with it, and stay unchanged on a random road of independent tracks.
"""

from __future__ import annotations

import numpy as np
import pytest

from busctrl import Bus, comfort_map, seat_rms
from busctrl.metrics import WEIGHTED_ACCELERATION_RMS
from busctrl.road.measured import example_profile_path
from busctrl.road.profiles import paper_road
from busctrl.road.spec import make_road

SPEED = 50 / 3.6  # [m/s]
#: Both routes integrate adaptively to a relative variance tolerance of 1e-3 (comfort_map's default
#: rtol, seat_rms's 0.1 %): each RMS is within ~5e-4 of its converged value, so two routes on
#: different grids agree within 2·5e-4; 2e-3 leaves room for the two grids' different refinements.
ROUTE_RTOL = 2e-3


@pytest.fixture(scope="module")
def measured():
    return make_road(str(example_profile_path("iso_c_200m")), SPEED)


@pytest.fixture(scope="module")
def city():
    """The city street: its tracks are markedly correlated (coherence up to ~0.35 in its band)."""
    return make_road(str(example_profile_path("city_street_300m")), SPEED)


def test_comfort_map_on_measured_road_matches_seat_rms(measured):
    bus = Bus()
    m = comfort_map(bus, measured, nx=3, ny=2)
    ref = seat_rms(bus, measured)
    for seat, stats in m.seats.items():
        for key, value in stats.items():
            assert value == pytest.approx(ref[seat][key], rel=ROUTE_RTOL), (seat, key)
    assert np.all(np.isfinite(m.floor_weighted_acceleration_rms_m_s2))
    assert m.floor_weighted_acceleration_rms_m_s2.min() > 0


def test_comfort_map_cross_terms_matter(city):
    """Dropping the cross-spectrum (tracks taken independent) changes the answer: the path is used."""
    bus, measured = Bus(), city

    class Independent:  # the measured road's own track PSDs, its cross-spectrum dropped
        speed, band_hz = measured.speed, measured.band_hz

        def track_psd_matrix(self, f_hz):
            G = measured.track_psd_matrix(f_hz).copy()
            G[0, 1] = G[1, 0] = 0.0
            return G

        def psd(self, f_hz):
            raise AssertionError("not used")

    with_cross = comfort_map(bus, measured, nx=2, ny=2).seats
    without = comfort_map(bus, Independent(), nx=2, ny=2).seats
    diff = max(abs(with_cross[s][WEIGHTED_ACCELERATION_RMS] / without[s][WEIGHTED_ACCELERATION_RMS] - 1)
               for s in with_cross)
    assert diff > 10 * ROUTE_RTOL


def test_comfort_map_on_power_law_road_matches_seat_rms():
    """A random road of independent tracks: the map agrees with seat_rms as before."""
    bus, road = Bus(), paper_road()
    m = comfort_map(bus, road, nx=2, ny=2)
    ref = seat_rms(bus, road)
    for seat, stats in m.seats.items():
        assert stats[WEIGHTED_ACCELERATION_RMS] == pytest.approx(ref[seat][WEIGHTED_ACCELERATION_RMS], rel=ROUTE_RTOL)


@pytest.mark.parametrize("speed_kmh", [30.0, 50.0, 80.0])
def test_band_edges_are_inside_the_band(speed_kmh):
    """The road's own band edges [Hz] map back into its band in spatial frequency despite rounding."""
    road = make_road(str(example_profile_path("iso_c_200m")), speed_kmh / 3.6)
    G = road.track_psd_matrix(np.array(road.band_hz))
    assert np.all(G[0, 0].real > 0) and np.all(G[1, 1].real > 0)


# --- the sweep ---------------------------------------------------------------------------------
def test_sweep_takes_a_profile_file_rebuilt_per_speed():
    from busctrl import comfort_sweep
    from busctrl.analysis.bodyseat import STATISTICS

    bus, path = Bus(), str(example_profile_path("iso_c_200m"))
    r = comfort_sweep(bus, speeds_kmh=[30, 50], roads=[path, "johannesson"], executor="serial", progress=False)
    rows = r.rows[r.rows["road"] == path]
    assert len(rows) == 2 * len(bus.vehicle.seats)
    for speed_kmh, part in rows.groupby("speed_kmh"):
        ref = seat_rms(bus, make_road(path, speed_kmh / 3.6))  # the road rebuilt at this speed
        for _, row in part.iterrows():
            for key in STATISTICS:
                # as test_sweep.py: the sweep's one fixed grid (density 4) against seat_rms converged to
                # 0.1 % in variance; 2e-3 in RMS covers both
                assert row[key] == pytest.approx(ref[row["seat"]][key], rel=2e-3), (speed_kmh, row["seat"], key)


def test_sweep_cli_takes_a_profile_file(capsys):
    import json

    from busctrl.cli import main

    path = str(example_profile_path("city_street_300m"))
    assert main(["sweep", "--roads", path, "--speeds-kmh", "40", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert path in json.dumps(out)


@pytest.mark.parametrize(("road", "reason"), [
    ("hump:shape=circular,height=0.075,at=5", "road events are transient"),
    ("no-such-road.csv", "no-such-road.csv"),
    ("iso-Z", "unknown road"),
])
def test_sweep_refusals_say_why(road, reason):
    from busctrl import comfort_sweep
    from busctrl.errors import ParameterError

    with pytest.raises(ParameterError, match=reason):
        comfort_sweep(Bus(), speeds_kmh=[50], roads=[road], executor="serial", progress=False)


# --- the designs' evaluator --------------------------------------------------------------------
def test_spectral_evaluator_on_measured_road_matches_seat_rms(city):
    from busctrl.design.coupling import SpectralEvaluator

    bus = Bus()  # no absorbers: the evaluator's bare seats are seat_rms's
    ev = SpectralEvaluator(bus, road=city)
    got = ev.rms()
    ref = seat_rms(bus, city)
    for seat, stats in got.items():
        for key in (WEIGHTED_ACCELERATION_RMS, "acceleration_rms_m_s2", "displacement_rms_m", "travel_rms_m"):
            # the evaluator's fixed 2001-point log-Simpson grid against seat_rms converged to 0.1 % in
            # variance (5e-4 in RMS); 2e-3 covers both
            assert stats[key] == pytest.approx(ref[seat][key], rel=2e-3), (seat, key)


def test_spectral_evaluator_refuses_independent_track_sums_on_measured_road(city):
    from busctrl.design.coupling import SpectralEvaluator
    from busctrl.errors import ParameterError

    ev = SpectralEvaluator(Bus(), road=city)
    with pytest.raises(ParameterError, match="correlated"):
        ev.variance(np.ones(ev.f_hz.size))


def test_spectral_evaluator_on_power_law_road_matches_seat_rms():
    from busctrl.design.coupling import SpectralEvaluator

    bus, road = Bus(), paper_road()
    got = SpectralEvaluator(bus, road=road).rms()
    ref = seat_rms(bus, road)
    for seat, stats in got.items():
        assert stats[WEIGHTED_ACCELERATION_RMS] == pytest.approx(ref[seat][WEIGHTED_ACCELERATION_RMS], rel=2e-3)
