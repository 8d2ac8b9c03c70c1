"""The strategy-comparison report section: its recorded numbers are the library's."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl.controllers.comparison import compare_strategies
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


# ---------------------------------------------------------------------- the strategies figure
@pytest.fixture(scope="module")
def small_comparison():
    return compare_strategies(("p1",), strategies=("passive", "paper_absorber", "best_passive_seat",
                                                    "semi_active_skyhook", "semi_active", "lqr"),
                              seeds=(1,), duration_s=5.0)


def test_band_average_keeps_a_flat_density_and_the_variance():
    from busctrl.controllers.compare import band_average

    f = np.arange(0.0, 100.0, 0.125)  # Welch grid of an 8 s segment [Hz]
    f_b, p_b = band_average(f, np.full_like(f, 3.0), (0.5, 50.0), per_octave=6)
    np.testing.assert_allclose(p_b, 3.0)
    assert np.all((f_b >= 0.5) & (f_b <= 50.0)) and np.all(np.diff(f_b) > 0)
    # A 1/f² density: each band's mean times its number of bins adds up to the band's variance.
    p = np.zeros_like(f)
    p[1:] = 1.0 / f[1:] ** 2
    keep = (f >= 0.5) & (f <= 50.0)
    lo_edges = np.geomspace(0.5, 50.0, int(np.ceil(6 * np.log2(100))) + 1)
    counts = np.histogram(f[keep], bins=lo_edges)[0]
    _, p_b = band_average(f, p, (0.5, 50.0), per_octave=6)
    assert np.sum(p_b * counts[counts > 0]) * 0.125 == pytest.approx(np.sum(p[keep]) * 0.125, rel=1e-12)


def test_shown_strategies_are_the_reference_and_the_best_of_each_family(small_comparison):
    from busctrl.controllers.compare import shown_strategies

    comp = small_comparison
    aw = {n: r.metrics["p1"]["weighted_acceleration_rms_m_s2"] for n, r in comp.results.items()}
    best = [min(names, key=aw.__getitem__) for names in (("paper_absorber", "best_passive_seat"),
                                                         ("semi_active_skyhook", "semi_active"), ("lqr",))]
    assert shown_strategies(comp, "p1") == ["passive", *best]


def test_strategies_figure_is_readable(small_comparison):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from busctrl.controllers.compare import comparison_caption, shown_strategies
    from busctrl.plots.comparison import plot_comparison

    comp = small_comparison
    fig = comp.plot()  # the result's own plot draws the figure of busctrl.plots.comparison
    assert plot_comparison.__module__ == "busctrl.plots.comparison"
    try:
        ax_p, ax_t = fig.axes[0], fig.axes[1]
        shown = shown_strategies(comp, "p1")
        # One solid Welch line per shown strategy, one dashed model line per linear one among them.
        solid = [ln for ln in ax_p.get_lines() if ln.get_linestyle() == "-"]
        dashed = [ln for ln in ax_p.get_lines() if ln.get_linestyle() == "--"]
        assert len(solid) == len(shown) == len(ax_t.get_lines())
        assert len(dashed) == sum(comp.results[n].linear for n in shown)
        # The legend names every drawn strategy; the figure legend explains the line styles.
        assert [t.get_text().split(" (")[0] for t in ax_t.get_legend().get_texts()] == shown
        styles = " ".join(t.get_text() for leg in fig.legends for t in leg.get_texts())
        assert "solid" in styles and "Welch" in styles and "dashed" in styles and "model PSD" in styles
        # About six decades of PSD; rad/s at the bottom over the road band (0.5-50 Hz), Hz on top.
        lo, hi = ax_p.get_ylim()
        assert 5.5 <= np.log10(hi / lo) <= 6.5
        assert "rad/s" in ax_p.get_xlabel()
        np.testing.assert_allclose(ax_p.get_xlim(), (2 * np.pi * 0.5, 2 * np.pi * 50.0))
        assert any("Hz" in child.get_xlabel() for child in ax_p.child_axes)
        caption = comparison_caption(comp)
        assert all(n in caption for n in shown) and "dashed" in caption
    finally:
        plt.close(fig)
