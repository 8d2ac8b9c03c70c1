"""The "Beyond the paper" report section: builds, and states the library's numbers."""

from __future__ import annotations

import pytest

from busctrl.design.coupling import SpectralEvaluator
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.parameters import SEAT_NAMES
from busctrl.report.context import ReportContext
from busctrl.report.sections import beyond


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("beyond")
    ctx = ReportContext(out, fast=True)
    return ctx, beyond.build(ctx)


def test_beyond_section_builds_and_records(built):
    ctx, text = built
    assert "### H2 absorbers against eq. 24" in text
    for f in ctx.figures:
        assert (ctx.out_dir / f.filename).stat().st_size > 1000
    ev = SpectralEvaluator(n_freq=1001)
    eq24 = ev.rms(PAPER_ABSORBERS)
    for seat, factor in (("driver", 3.0), ("p1", 5.0), ("p2", 5.0)):
        assert ctx.records[f"beyond.h2_vs_eq24.{seat}.reduction_ratio"] >= factor
        # the number in the report is the library's (same grid as the fast report: round-off only)
        assert ctx.records[f"beyond.h2_vs_eq24.{seat}.acceleration_rms_eq24_m_s2"] == pytest.approx(
            eq24[seat]["acceleration_rms_m_s2"], rel=1e-12)


def test_beyond_speaks_plainly(built):
    _, text = built
    for word in ("acceptance", "PASS", "FAIL", "required", "issue"):
        assert word not in text, word
    assert "the H2 absorber cuts the RMS acceleration by" in text


def test_damping_sweep_ends_agree_with_independent_evaluations(built):
    ctx, _ = built
    fractions = ctx.records["beyond.damping_sweep.fractions"]
    assert fractions[0] == 0.0 and fractions[-1] == 1.0  # exact: the section's own constants
    # at the paper's damping: the seat-port coupling evaluator (another integrator) gives the same cut
    ev = SpectralEvaluator(n_freq=2001)
    none, eq24 = ev.rms(None), ev.rms(PAPER_ABSORBERS)
    for seat in SEAT_NAMES:
        cuts = ctx.records[f"beyond.damping_sweep.eq24.{seat}.reduction_percent"]
        a0, a1 = none[seat]["acceleration_rms_m_s2"], eq24[seat]["acceleration_rms_m_s2"]
        assert cuts[-1] == pytest.approx(100 * (1 - a1 / a0), abs=0.2)
        # without suspension dampers the absorbers tuned on that model do far more
        assert cuts[0] > 5 * cuts[-1]
