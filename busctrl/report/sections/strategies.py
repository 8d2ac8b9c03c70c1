"""Report section: seat strategies compared (passive ... LQG), from ``busctrl compare``."""

from __future__ import annotations

from typing import Any

from busctrl.controllers.compare import comparison_caption, stability_line, verdicts
from busctrl.controllers.comparison import compare_strategies
from busctrl.controllers.evaluation import METRICS
from busctrl.metrics import FORCE_RMS, MEAN_POWER, TRAVEL_RMS, VDV

ORDER = 60
TITLE = "Strategy comparison: passive, absorbers, semi-active, LQR and LQG seats"


def build(ctx: Any) -> str:
    seeds = (ctx.seed,) if ctx.fast else tuple(ctx.seed + k for k in range(3))
    duration = 6.0 if ctx.fast else 16.0
    comp = ctx.cached("strategies_comparison",
                      lambda: compare_strategies(vehicle=ctx.params, seeds=seeds, duration_s=duration))
    parts = [
        "Every strategy acts on the same bus (the paper's, damped) under the paper's random road at 80 km/h. "
        "Linear strategies are evaluated exactly by covariance of the road-driven model (shaping filter, Padé "
        f"delay of the rear axle, Wk filters; `control.lyap`); every strategy is also simulated on the same "
        f"{len(seeds)} synthesized road(s) of {duration:g} s (eqs 19-22, seeds {list(seeds)}), which gives the "
        "semi-active results (mean ± spread over seeds) and every VDV. Power is the mean power the device absorbs "
        "(negative: injected).\n",
    ]
    parts.append("Strategies:\n\n" + "\n".join(f"- `{n}`: {r.description}" for n, r in comp.results.items()) + "\n")
    headers = ["strategy", "method", "a_w RMS [m/s²]", "a RMS [m/s²]", "travel RMS [mm]", "force RMS [N]",
               "mean power [W]", "VDV [m/s^1.75]"]
    for seat in comp.seats:
        rows = []
        for name, r in comp.results.items():
            if not r.stable:
                rows.append([name, "unstable", "-", "-", "-", "-", "-", "-"])
                continue
            m = r.metrics[seat]
            for key in (*METRICS, VDV):
                ctx.record(f"strategies.{name}.{seat}.{key}", m[key])
            rows.append([name, "covariance" if r.linear else "simulation", m[METRICS[0]], m[METRICS[1]],
                         1e3 * m[TRAVEL_RMS], m[FORCE_RMS], m[MEAN_POWER], m[VDV]])
        parts.append(f"### Seat {seat}\n\n" + ctx.table(headers, rows))
    if "best_passive_seat" in comp.results:
        d = comp.results["best_passive_seat"].details["damping_N_s_m"]
        parts.append("Best constant seat damping within the semi-active range: "
                     + ", ".join(f"{s} {ctx.record(f'strategies.best_passive_seat.{s}.damping_N_s_m', v):.0f} N·s/m"
                                 for s, v in d.items()) + ".\n")
    for name, r in comp.results.items():
        ctx.record(f"strategies.{name}.stable", bool(r.stable))
    parts.append(stability_line(comp).capitalize() + ".\n")
    ref = comp.reference()
    if ref is not None:
        for name, seats in comp.relative_to_reference().items():
            for seat, pct in seats.items():
                ctx.record(f"strategies.{name}.{seat}.weighted_acceleration_lower_than_{ref}_percent", pct)
        parts.append(f"### Compared with `{ref}`\n\n"
                     "How much lower (better) or higher (worse) each strategy's Wk-weighted RMS seat acceleration "
                     f"is than `{ref}`'s:\n\n" + "\n".join(f"- {line}" for line in verdicts(comp)) + "\n")
    fig = comp.plot()
    parts.append(ctx.save_figure(fig, "strategies_comparison.png", comparison_caption(comp)))
    return "\n".join(parts)
