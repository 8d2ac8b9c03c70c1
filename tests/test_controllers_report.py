"""The strategy-comparison report section: its recorded numbers are the library's."""

from __future__ import annotations

import pytest

from busctrl.controllers.strategies import compare_strategies
from busctrl.report.context import ReportContext
from busctrl.report.sections import strategies


def test_strategies_section(tmp_path):
    ctx = ReportContext(tmp_path, fast=True)
    # A small comparison (one seat, one short road) pre-cached under the section's key, so
    # the test checks the section's tables and records without the full computation.
    comp = ctx.cached("strategies_comparison", lambda: compare_strategies(
        ("p1",), strategies=("passive", "best_passive_seat", "semi_active", "lqr"), seeds=(1,), duration_s=5.0))
    text = strategies.build(ctx)
    assert text.count("### Seat") == 1
    for name, r in comp.results.items():
        for key, value in r.metrics["p1"].items():
            assert ctx.records[f"strategies.{name}.p1.{key}"] == pytest.approx(value, rel=1e-15)
    # Plain comparisons with the reference, no verdict words.
    assert "lqr is" in text and "better than best_passive_seat on p1" in text
    assert "PASS" not in text and "FAIL" not in text
    assert (tmp_path / "strategies_comparison.png").stat().st_size > 0
    assert "UNSTABLE" not in text
