"""Option consistency: an option that does not apply is refused, naming why (exit 2, one line)."""

from __future__ import annotations

import pytest

from tests._cli import assert_refused


@pytest.mark.parametrize("argv, needles", [
    (["rms", "--duration", "-5"], ("--duration -5", "applies to --method simulation", "not spectral")),
    (["rms", "--sample-rate-hz", "nan"], ("--sample-rate-hz nan", "applies to --method simulation")),
    (["rms", "--method", "covariance", "--seed", "3"], ("--seed 3", "not covariance")),
    (["optimize", "--method", "h2", "--band-rad-s", "30:0.1"], ("--band-rad-s 30:0.1", "not apply to --method h2")),
    (["optimize", "--method", "h2", "--protocol", "simultaneous"], ("--protocol", "--method h2")),
    (["optimize", "--method", "h2", "--with-absorbers"], ("--with-absorbers", "--method h2")),
    (["optimize", "--method", "paper", "--mass-kg", "50"], ("--mass-kg 50", "--method paper")),
    (["optimize", "--method", "hinf", "--road", "iso-C"], ("--road iso-C", "--method hinf")),
    (["sweep", "--vary", "body.mass=0.1"], ("--vary", "samples")),
    (["sweep", "--samples", "3"], ("--samples", "identical")),
])
def test_inapplicable_options_are_refused(capsys, argv, needles):
    assert_refused(capsys, argv, *needles)
