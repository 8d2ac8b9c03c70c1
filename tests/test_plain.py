"""busctrl.plain: the one conversion to JSON types, and its three users."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from busctrl import PAPER_ABSORBERS
from busctrl.plain import plain


def test_numpy_values_become_python_values_of_the_same_kind():
    out = plain({"a": np.float64(0.25), "n": np.int64(3), "ok": np.bool_(False), "x": np.float32(0.5)})
    assert out == {"a": 0.25, "n": 3, "ok": False, "x": 0.5}
    # the kind is kept: a numpy boolean is a bool (not the integer 0), a numpy integer an int
    assert type(out["ok"]) is bool and type(out["n"]) is int and type(out["a"]) is float


def test_nested_containers_keys_and_as_json():
    out = plain({1: [np.arange(3), (np.float64(1.5), None, "s")], "abs": PAPER_ABSORBERS["p1"]})
    assert out == {"1": [[0, 1, 2], [1.5, None, "s"]],
                   "abs": {"mass_kg": 10.0, "stiffness_N_m": 620.0, "damping_N_s_m": 10.0}}
    assert json.loads(json.dumps(out, allow_nan=False)) == out  # plain JSON, round trip exact


def test_non_finite_numbers_pass_through_for_the_caller_to_refuse():
    out = plain([np.float64(np.nan), np.inf])
    assert math.isnan(out[0]) and out[1] == math.inf
    with pytest.raises(ValueError):
        json.dumps(out, allow_nan=False)
