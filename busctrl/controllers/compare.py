"""Presenting a strategy comparison: a text table, a plot, and plain comparisons with the reference."""

from __future__ import annotations

from typing import Any

from busctrl.controllers.strategies import Comparison
from busctrl.metrics import ACCELERATION_RMS, FORCE_RMS, MEAN_POWER, TRAVEL_RMS, VDV, WEIGHTED_ACCELERATION_RMS

__all__ = ["format_table", "plot_comparison", "verdicts", "stability_line"]

_COLUMNS = (
    ("a_w [m/s²]", WEIGHTED_ACCELERATION_RMS, 1.0, "{:.3f}"),
    ("a [m/s²]", ACCELERATION_RMS, 1.0, "{:.3f}"),
    ("travel [mm]", TRAVEL_RMS, 1e3, "{:.2f}"),
    ("force [N]", FORCE_RMS, 1.0, "{:.1f}"),
    ("power [W]", MEAN_POWER, 1.0, "{:+.2f}"),
    ("VDV [m/s^1.75]", VDV, 1.0, "{:.3f}"),
)


def format_table(comp: Comparison) -> str:
    """A text table per seat and strategy (RMS values; power absorbed, negative = injected)."""
    lines = [f"vehicle: {comp.vehicle_name}"] if comp.vehicle_name else []
    head = f"{'strategy':<21} {'method':<10} " + " ".join(f"{h:>15}" for h, *_ in _COLUMNS)
    for seat in comp.seats:
        lines += [f"seat {seat}", head]
        for name, r in comp.results.items():
            if not r.stable:
                lines.append(f"{name:<21} {'-':<10} UNSTABLE closed loop (not evaluated)")
                continue
            m = r.metrics[seat]
            cells = []
            for _, key, scale, fmt in _COLUMNS:
                text = fmt.format(m[key] * scale)
                std = r.simulation[seat].get(key + "_std") if not r.linear else None
                cells.append(f"{text + (f'±{std * scale:.2g}' if std else ''):>15}")
            method = "covariance" if r.linear else "simulation"
            lines.append(f"{name:<21} {method:<10} " + " ".join(cells))
        lines.append("")
    lines.append(f"simulation: {len(comp.seeds)} road(s) (seeds {list(comp.seeds)}), {comp.duration_s:g} s at "
                 f"{comp.sample_rate_hz:g} Hz; VDV always from simulation; ± is the spread over seeds")
    lines.append(stability_line(comp))
    lines += verdicts(comp)
    return "\n".join(lines)


def stability_line(comp: Comparison) -> str:
    """Closed-loop stability of every strategy, with the margin where there is a design."""
    parts = []
    for name, r in comp.results.items():
        d = r.details
        if "max_pole_real_rad_s" in d:
            extra = f" (largest pole real part {d['max_pole_real_rad_s']:.3g} rad/s)"
        elif "max_estimator_pole_abs" in d:
            extra = (f" (discrete regulator |z| <= {d['max_regulator_pole_abs']:.6f}, "
                     f"estimator |z| <= {d['max_estimator_pole_abs']:.6f})")
        else:
            extra = ""
        parts.append(f"{name} {'stable' if r.stable else 'UNSTABLE'}{extra}")
    return "closed-loop stability: " + "; ".join(parts)


def verdicts(comp: Comparison) -> list[str]:
    """Plain comparisons with the reference strategy, one sentence per strategy and seat.

    E.g. ``"semi_active_skyhook is 7.5 % better than best_passive_seat on p1 (Wk-weighted RMS
    acceleration 1.62 vs 1.75 m/s²)"``.
    """
    ref = comp.reference()
    if ref is None:
        return []
    out = []
    key = WEIGHTED_ACCELERATION_RMS
    for name, seats in comp.relative_to_reference(key).items():
        for seat, pct in seats.items():
            word = "better" if pct >= 0 else "worse"
            out.append(f"{name} is {abs(pct):.1f} % {word} than {ref} on {seat} (Wk-weighted RMS acceleration "
                       f"{comp.results[name].metrics[seat][key]:.3g} vs {comp.results[ref].metrics[seat][key]:.3g} "
                       "m/s²)")
    return out


#: Strategies drawn in the time-history panels (all are drawn in the PSD panels).
HISTORY_STRATEGIES: tuple[str, ...] = ("passive", "best_passive_seat", "semi_active", "lqr")


def plot_comparison(comp: Comparison, *, window_s: tuple[float, float] | None = None) -> Any:
    """Wk-weighted acceleration PSDs (left) and time histories (right), one row per seat.

    PSDs: thin lines are Welch estimates from the simulation (first road), dashed lines
    the closed-loop frequency-response PSD of the linear strategies.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = len(comp.seats)
    fig, axes = plt.subplots(n, 2, figsize=(13, 3.2 * n), squeeze=False)
    t0, t1 = window_s if window_s is not None else (comp.duration_s - 4.0, comp.duration_s)
    for i, seat in enumerate(comp.seats):
        ax_p, ax_t = axes[i]
        for k, (name, r) in enumerate(comp.results.items()):
            if seat not in r.psd:
                continue
            color = f"C{k}"
            f, p = r.psd[seat]
            keep = (f >= 0.3) & (f <= 50)
            ax_p.loglog(f[keep], p[keep], label=name, lw=0.8, color=color, alpha=0.6)
            if seat in r.model_psd:
                ax_p.loglog(*r.model_psd[seat], lw=1.6, ls="--", color=color)
            if name in HISTORY_STRATEGIES:
                t, aw = r.history[seat]
                sel = (t >= t0) & (t <= t1)
                ax_t.plot(t[sel], aw[sel], label=name, lw=0.9, color=color)
        ax_p.set(xlabel="frequency [Hz]", ylabel="PSD of a_w [(m/s²)²/Hz]", title=f"{seat}: Wk-weighted acceleration")
        ax_t.set(xlabel="time [s]", ylabel="a_w [m/s²]", title=f"{seat}: time history (seed {comp.seeds[0]})")
        ax_p.grid(True, which="both", alpha=0.3)
        ax_t.grid(True, alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return fig
