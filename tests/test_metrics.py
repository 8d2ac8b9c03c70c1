"""One metric vocabulary, one band-limit default, white noise only."""

from __future__ import annotations

import math
import re

import control as ct
import numpy as np
import pytest
from _cli import assert_same_json

from busctrl import ParameterError, build_bus
from busctrl.analysis.covariance import NOISE_INPUTS, h2_norm, output_covariance, output_rms, road_driven_system
from busctrl.metrics import (
    METRICS,
    QUANTITIES,
    SEAT_RMS_STATISTICS,
    WEIGHTED_ACCELERATION_RMS,
    StationaryRMS,
    band_description,
    describe,
    key_for,
    metric,
    output_prefix,
    unit,
)
from busctrl.road.profiles import paper_road

# the unit each key spells out at its end, written independently of busctrl.metrics
_SUFFIX_UNITS = {"_m_s2": "m/s²", "_m": "m", "_N": "N", "_W": "W", "_m_s1_75": "m/s^1.75", "_MPa": "MPa"}


@pytest.fixture(scope="module")
def road_bus():
    return road_driven_system(build_bus(), paper_road())


def test_every_key_names_its_unit():
    for key, m in METRICS.items():
        assert m.key == key
        suffix = [s for s in _SUFFIX_UNITS if key.endswith(s)]
        if suffix:
            longest = max(suffix, key=len)
            assert m.unit == _SUFFIX_UNITS[longest], key
        else:  # a ratio or a label
            assert m.unit in ("-", ""), key
        assert describe(key) and unit(key) == m.unit
    assert unit(WEIGHTED_ACCELERATION_RMS) == "m/s²"
    assert key_for("weighted_acceleration") == "weighted_acceleration_rms_m_s2"
    assert output_prefix(WEIGHTED_ACCELERATION_RMS) == "aw"
    assert set(SEAT_RMS_STATISTICS) <= set(QUANTITIES.values())
    with pytest.raises(ParameterError, match="metric = 'a_w': unknown"):
        metric("a_w")
    with pytest.raises(ParameterError, match="quantity = 'jerk'"):
        key_for("jerk")


def test_the_libraries_results_use_the_vocabulary():
    from busctrl.analysis.bodyseat import STATISTICS
    from busctrl.analysis.seatrms import SEAT_STATISTICS
    from busctrl.analysis.simulation import seat_statistics
    from busctrl.controllers.evaluation import METRICS as STRATEGY_METRICS
    from busctrl.design.coupling import QUANTITIES as DESIGN_QUANTITIES

    assert set(SEAT_STATISTICS) == set(SEAT_RMS_STATISTICS)
    assert tuple(STATISTICS) == SEAT_RMS_STATISTICS
    assert set(STRATEGY_METRICS) <= set(METRICS)
    assert set(DESIGN_QUANTITIES.values()) <= set(METRICS)
    for key, prefix in SEAT_STATISTICS.items():
        assert output_prefix(key) == prefix
    # a simulated record's statistics: every key (but the text label) is in the vocabulary
    from busctrl import simulate, synthesize

    t = np.arange(1501) / 500.0
    stats = seat_statistics(simulate(build_bus(), synthesize(paper_road(), t, rng=1)))
    assert set(stats["p1"]) <= set(METRICS)


def test_output_rms_default_is_the_road_band_and_says_so(road_bus):
    rms = output_rms(road_bus, ["z_p1", "aw_p1"])
    assert isinstance(rms, StationaryRMS) and isinstance(rms, dict)
    assert rms.band_hz == (0.5, 50.0) == tuple(paper_road().band_hz)
    assert rms.band == "0.5-50 Hz"
    assert rms.inputs == NOISE_INPUTS
    assert "0.5-50 Hz" in repr(rms)
    explicit = output_rms(road_bus, ["z_p1", "aw_p1"], band_hz=(0.5, 50.0))
    # two calls of lyap + logm on 92 states: BLAS threading changes the last bits (1 vs 2-8 threads: 5e-15), 1e-12
    assert_same_json(dict(rms), dict(explicit), rel=1e-12)
    # the same band as seat_rms(method="covariance"): the same number
    from busctrl.analysis.seatrms import seat_rms

    assert rms["z_p1"] == pytest.approx(seat_rms(method="covariance")["p1"]["displacement_rms_m"], rel=1e-12)
    full = output_rms(road_bus, ["z_p1"], band_hz=None)
    assert full.band_hz is None and full.band.startswith("full spectrum")
    # the road's PSD rises steeply below 0.5 Hz, where the bus follows the road: much more displacement
    assert full["z_p1"] > 1.5 * rms["z_p1"]
    # variance is additive over bands: [0, 0.5] + [0.5, 50] + [50, inf) = full spectrum
    lo = output_rms(road_bus, ["z_p1"], band_hz=(0.0, 0.5))["z_p1"]
    hi = output_rms(road_bus, ["z_p1"], band_hz=(50.0, 1e9))["z_p1"]
    assert lo**2 + rms["z_p1"] ** 2 + hi**2 == pytest.approx(full["z_p1"] ** 2, rel=1e-6)
    # a system without a band: the full spectrum, and the result says so
    derived = ct.ss(road_bus.A, road_bus.B, road_bus.C, road_bus.D, inputs=road_bus.input_labels,
                    outputs=road_bus.output_labels)
    plain = output_rms(derived, ["z_p1"])
    assert plain.band_hz is None and plain["z_p1"] == pytest.approx(full["z_p1"], rel=1e-12)
    with pytest.raises(ParameterError, match="band_hz = 'band'"):
        output_rms(road_bus, ["z_p1"], band_hz="band")
    assert band_description((0.5, 50.0), road=paper_road()) == "0.5-50 Hz (the road's band)"


def test_only_white_noise_inputs_count(road_bus):
    outputs = ["aw_p1", "z_p1"]
    # independent: python-control's H2 norm of the sub-system from the two noises
    reference = ct.system_norm(road_bus[outputs, list(NOISE_INPUTS)], p=2)
    assert h2_norm(road_bus, outputs=outputs) == pytest.approx(reference, rel=1e-6)
    # the force inputs [N] are not noise: counting them (as before) gives another, larger "norm"
    with_forces = ct.system_norm(road_bus[outputs, :], p=2)
    assert with_forces > (1 + 1e-4) * reference
    every_input = h2_norm(road_bus, inputs=list(road_bus.input_labels), outputs=outputs)
    assert every_input == pytest.approx(with_forces, rel=1e-6)
    # a system without white-noise inputs: a clear refusal, naming what to do
    bus = build_bus()
    for call in (lambda: output_rms(bus, ["a_p1"]), lambda: h2_norm(bus, outputs=["a_p1"]),
                 lambda: output_covariance(bus, ["a_p1"])):
        with pytest.raises(ParameterError, match=re.escape("has none of ['noise_left', 'noise_right']")) as err:
            call()
        assert "road_driven_system" in str(err.value) and "inputs=" in str(err.value)
    # named explicitly, any input is taken as unit-intensity white noise (closed form of a first-order lag:
    # x' = -a x + w gives E[x²] = 1/(2a))
    lag = ct.ss([[-4.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["w"], outputs=["x"], name="lag")
    assert output_rms(lag, ["x"], inputs=["w"])["x"] == pytest.approx(math.sqrt(1 / 8), rel=1e-12)
    assert h2_norm(lag, inputs=["w"]) == pytest.approx(math.sqrt(1 / 8), rel=1e-12)


def test_errors_name_the_system_without_printing_it():
    bus = build_bus()
    sampled = ct.c2d(ct.ss(bus.A, bus.B, bus.C, bus.D, name="sampled_bus"), 0.01)
    assert len(repr(sampled)) > 10_000  # what an error must not embed
    from busctrl.analysis.covariance import check_stable
    from busctrl.analysis.frequency import frequency_response
    from busctrl.analysis.simulation import simulate

    for call in (lambda: frequency_response(sampled, [1.0]), lambda: output_rms(sampled, ["z_p1"], inputs=["u"]),
                 lambda: check_stable(sampled), lambda: simulate(sampled, None)):
        with pytest.raises(ParameterError) as err:
            call()
        assert len(str(err.value)) < 300
        assert "StateSpace" in str(err.value) and "dt = 0.01 s" in str(err.value)


def test_every_seat_result_states_its_band(capsys):
    # seat_rms, compare and simulate say which band their statistics cover: the road's (0.5-50 Hz here).
    import json

    from busctrl import paper_road, seat_rms
    from busctrl.cli import main

    band = list(paper_road().band_hz)
    for method in ("spectral", "covariance"):
        r = seat_rms(method=method)
        assert r.method == method and list(r.band_hz) == band and r.band == "0.5-50 Hz"
    assert main(["simulate", "--json", "--duration", "2", "--settle", "0"]) == 0
    assert json.loads(capsys.readouterr().out)["band_hz"] == band
    assert main(["compare", "--json", "--seats", "p1", "--strategies", "passive", "--seeds", "1",
                 "--duration", "5"]) == 0
    assert json.loads(capsys.readouterr().out)["band_hz"] == band
