"""``busctrl compare`` and its API refuse impossible requests in one line, before any work."""

from __future__ import annotations

import dataclasses

import control as ct
import pytest
from _cli import assert_refused

from busctrl.controllers.comparison import BYTES_PER_COMPARISON_SAMPLE, compare_strategies
from busctrl.controllers.lqr import lqr_design
from busctrl.errors import ParameterError
from busctrl.limits import MEMORY_LIMIT_BYTES
from busctrl.model.vehicle_io import paper_bus


def _refused(capsys, argv, *needles):
    return assert_refused(capsys, ["compare", "--seats", "p1", "--seeds", "1", *argv], *needles)


@pytest.mark.parametrize("argv, needles", [
    (["--duration", "inf"], ("--duration", "inf", "s")),
    (["--duration", "nan"], ("--duration", "nan", "s")),
    # 1e9 s at 1000 Hz = 1e12 samples: far beyond the memory limit.
    (["--duration", "1e9"], ("--duration 1e+09 s", "--sample-rate-hz 1000 Hz", "memory")),
    (["--sample-rate-hz", "1e9"], ("--sample-rate-hz 1e+09 Hz", "memory")),
    (["--sample-rate-hz", "inf"], ("--sample-rate-hz", "inf", "Hz")),
    # The paper's road reaches 50 Hz: 10 Hz sampling would alias it (Nyquist 2 x 50 Hz).
    (["--sample-rate-hz", "10"], ("--sample-rate-hz 10 Hz", "100 Hz")),
    (["--strategies", ","], ("--strategies ','", "passive")),
    (["--strategies", " "], ("--strategies ' '",)),
])
def test_compare_cli_refusals(capsys, argv, needles):
    _refused(capsys, argv, *needles)


def test_compare_cli_refuses_a_plot_folder(capsys, tmp_path):
    _refused(capsys, ["--plot", str(tmp_path)], "--plot", "is a folder")
    _refused(capsys, ["--plot", str(tmp_path / "missing" / "x.png")], "--plot", "does not exist")


def test_memory_estimate_is_below_the_limit_for_the_default_run():
    # The default run (16 s at 1000 Hz, 3 seeds) must stay allowed; 1e9 s must not.
    assert 16 * 1000 * 3 * BYTES_PER_COMPARISON_SAMPLE < MEMORY_LIMIT_BYTES
    assert 1e9 * 1000 * BYTES_PER_COMPARISON_SAMPLE > MEMORY_LIMIT_BYTES


@pytest.mark.parametrize("kwargs, needles", [
    ({"sample_rate_hz": 10}, ("sample_rate_hz = 10 Hz", "100 Hz")),
    ({"sample_rate_hz": float("inf")}, ("sample_rate_hz = inf Hz",)),
    ({"sample_rate_hz": float("nan")}, ("sample_rate_hz = nan Hz",)),
    ({"duration_s": float("inf")}, ("duration_s = inf s",)),
    ({"duration_s": 1e9}, ("duration_s = 1e+09 s", "sample_rate_hz = 1000 Hz", "memory")),
    ({"strategies": []}, ("strategies",)),
    # arguments of the wrong kind are refused by name whatever strategies run
    ({"seeds": 5}, ("seeds = 5", "sequence of integers", "range(1, 6)")),
    ({"seeds": [1.5]}, ("seeds = [1.5]",)),
    ({"lqr_weights": 5}, ("lqr_weights = 5", "LQRWeights")),
    ({"sensor_noise": "low"}, ("sensor_noise = 'low'", "SensorNoise")),
    ({"semi_active_law": "sky"}, ("semi_active_law = 'sky'", "skyhook")),
])
def test_compare_strategies_refusals(kwargs, needles):
    kwargs = {"strategies": ["passive"], "seeds": [1], "duration_s": 5.0} | kwargs
    with pytest.raises(ParameterError) as exc:
        compare_strategies(["p1"], **kwargs)
    for needle in needles:
        assert needle in str(exc.value)


@pytest.mark.parametrize("plant, needle", [("x", "plant = 'x' (str)"), (None, "plant = None"),
                                           (ct.tf([1.0], [1.0, 1.0], name="G"), "TransferFunction 'G'")])
def test_lqr_design_refuses_a_non_state_space(plant, needle):
    with pytest.raises(ParameterError, match=r"expected a control\.StateSpace") as exc:
        lqr_design(plant)
    assert needle in str(exc.value)


def test_a_vehicle_without_seats_is_refused_by_name():
    bare = dataclasses.replace(paper_bus(), seats=())
    with pytest.raises(ParameterError, match="has no seats"):
        compare_strategies(vehicle=bare, strategies=["passive"], seeds=[1], duration_s=5.0)
