"""The "Beyond the paper" report section: builds, and states the library's numbers."""

from __future__ import annotations

import pytest

from busctrl.design.coupling import SpectralEvaluator
from busctrl.parameters import PAPER_ABSORBERS
from busctrl.report.context import ReportContext
from busctrl.report.sections import beyond


def test_beyond_section_builds_and_records(tmp_path):
    ctx = ReportContext(tmp_path, fast=True)
    text = beyond.build(ctx)
    assert "### H2 absorbers against eq. 24" in text
    for f in ctx.figures:
        assert (tmp_path / f.filename).stat().st_size > 1000
    ev = SpectralEvaluator(n_freq=1001)
    eq24 = ev.rms(PAPER_ABSORBERS)
    for seat, factor in (("driver", 3.0), ("p1", 5.0), ("p2", 5.0)):
        assert ctx.records[f"beyond.acceptance.{seat}.reduction_ratio"] >= factor
        # the number in the report is the library's (same grid as the fast report: round-off only)
        assert ctx.records[f"beyond.acceptance.{seat}.acceleration_rms_eq24_m_s2"] == pytest.approx(
            eq24[seat]["acceleration_rms_m_s2"], rel=1e-12)
