"""Report section: the paper's absorber optimisation (Figs 8 and 9, eq. 24)."""

from __future__ import annotations

import numpy as np

from busctrl.design.paper import DEFAULT_MASS_GRID, DEFAULT_STIFFNESS_GRID, paper_optimization
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.plots.seats import seat_figure

ORDER = 30
TITLE = "The paper's absorber optimisation (Figs 8 and 9, eq. 24)"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"


def grids(fast: bool) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness [N/m] and mass [kg] grids: the defaults, or coarse ones in fast (test) mode."""
    if fast:
        return np.arange(300.0, 800.0 + 1e-9, 10.0), np.arange(5.0, 20.0 + 1e-9, 1.0)
    return DEFAULT_STIFFNESS_GRID, DEFAULT_MASS_GRID


def paper_design(ctx):
    """The reproduced design (default protocol), shared through ``ctx.cached("paper_design", ...)``."""
    k_grid, m_grid = grids(ctx.fast)
    return ctx.cached("paper_design", lambda: paper_optimization(Bus(ctx.params).undamped(),
                                                                 stiffness_grid=k_grid, mass_grid=m_grid))


def simultaneous_design(ctx):
    """The design by the alternative, simultaneous reading of the protocol (cached)."""
    k_grid, m_grid = grids(ctx.fast)
    return ctx.cached("paper_design_simultaneous", lambda: paper_optimization(
        Bus(ctx.params).undamped(), stiffness_grid=k_grid, mass_grid=m_grid, protocol="simultaneous"))


def _sweep_figure(ctx, result, which: str):
    if which == "stiffness":
        grid, sweep, unit, fig_no = result.stiffness_grid, result.stiffness_sweep, "N/m", 8
        opt = result.optimum_stiffness
        paper = {s: a.stiffness for s, a in result.paper.items()}
        xlabel = "absorber stiffness k [N/m]"
        fixed = f"m = {result.initial_mass:g} kg, c = {result.damping:g} N·s/m"
    else:
        grid, sweep, unit, fig_no = result.mass_grid, result.mass_sweep, "kg", 9
        opt = result.optimum_mass
        paper = {s: a.mass for s, a in result.paper.items()}
        xlabel = "absorber mass m [kg]"
        fixed = "each absorber at its optimum k, c = 10 N·s/m"
    fig, axes = seat_figure(f"Fig. {fig_no} — largest seat displacement amplitude over 0-30 rad/s, undamped "
                            f"13-DOF model,\nagainst the absorber {which} ({fixed})", height=7.5)
    for seat, ax in axes.items():
        ax.plot(grid, sweep[seat], color="C0", marker=".", ms=3, lw=1.0, label="max amplitude over 0-30 rad/s")
        ax.axvline(opt[seat], color="C3", lw=1.2, label=f"optimum (busctrl): {opt[seat]:g} {unit}")
        ax.axvline(paper[seat], color="k", lw=1.0, ls="--", label=f"eq. 24 (paper): {paper[seat]:g} {unit}")
        ax.set_ylabel("max amplitude [m]")
        ax.legend(fontsize=8, loc="upper right")
    axes["p2"].set_xlabel(xlabel)
    return fig


def build(ctx) -> str:
    result = paper_design(ctx)
    other = simultaneous_design(ctx)
    fig8 = ctx.save_figure(_sweep_figure(ctx, result, "stiffness"), "fig08_stiffness_sweep.png",
                           "Fig. 8: largest displacement amplitude of each seat of the undamped 13-DOF bus over "
                           "0-30 rad/s against its absorber's stiffness (the other absorbers at their optimum); "
                           "solid line: the optimum found here, dashed: eq. 24.")
    fig9 = ctx.save_figure(_sweep_figure(ctx, result, "mass"), "fig09_mass_sweep.png",
                           "Fig. 9: the same against the absorber mass, each absorber at its optimum stiffness.")
    rows = []
    for seat in SEAT_NAMES:
        ours, paper, sim = result.absorbers[seat], result.paper[seat], other.absorbers[seat]
        for key, value in ours.as_json().items():
            ctx.record(f"design.optimum.{seat}.{key}", value)
        for key, value in (("mass_kg", sim.mass), ("stiffness_N_m", sim.stiffness)):
            ctx.record(f"design.simultaneous.{seat}.{key}", value)
        rows.append([seat, ours.mass, paper.mass, sim.mass, ours.stiffness, paper.stiffness, sim.stiffness,
                     100.0 * (ours.stiffness - paper.stiffness) / paper.stiffness, ours.damping])
    ctx.record("design.resolution_check", result.resolution_check)
    ctx.record("design.stiffness_passes", result.extra.get("stiffness_passes"))
    k_lo, k_hi, k_step = result.stiffness_grid[0], result.stiffness_grid[-1], np.diff(result.stiffness_grid)[0]
    m_lo, m_hi, m_step = result.mass_grid[0], result.mass_grid[-1], np.diff(result.mass_grid)[0]
    return (
        "**Protocol** (`busctrl.design.paper.paper_optimization`, `busctrl optimize --method paper`): all three "
        f"absorbers start at m = {result.initial_mass:g} kg, c = {result.damping:g} N·s/m. Stage 1 sweeps the "
        f"stiffness over {k_lo:g}-{k_hi:g} N/m in steps of {k_step:g} N/m; for each seat in turn its absorber's k "
        "is swept with the two other absorbers in place at their current values, and the seat keeps the k that "
        "minimises its largest displacement amplitude of the undamped model over 0-30 rad/s; the passes repeat "
        f"until no seat's optimum moves ({result.extra.get('stiffness_passes')} passes, starting from the "
        "simultaneous sweep). Stage 2 sweeps the mass the same way over "
        f"{m_lo:g}-{m_hi:g} kg in steps of {m_step:g} kg. Peaks are resolved at every resonance (sampling at every "
        "pole's damped frequency, then zooming in); making that sampling twice as fine changes the optimum "
        f"designs' peaks by {result.resolution_check:.1e} relative.\n\n"
        f"{fig8}\n{fig9}\n"
        "### Eq. 24 beside the reproduced optimum\n\n"
        + ctx.table(["seat", "m busctrl [kg]", "m eq. 24 [kg]", "m simultaneous [kg]", "k busctrl [N/m]",
                     "k eq. 24 [N/m]", "k simultaneous [N/m]", "k difference [%]", "c [N·s/m]"], rows,
                    formats=[None, "g", "g", "g", "g", "g", "g", "+.1f", "g"])
        + "\n*Simultaneous*: the alternative reading of the paper's text, in which the three absorbers share one "
          "k (then one m) at every point of the sweep and each seat keeps its own minimiser.\n\n"
        + _verdict(result, other)
    )


def _verdict(result, other) -> str:
    """Plain words on what is and is not reproduced, from the numbers (never assumed)."""
    k_step = float(np.diff(result.stiffness_grid)[0])
    words = []
    for seat in SEAT_NAMES:
        ours, paper = result.absorbers[seat], result.paper[seat]
        dk = 100.0 * (ours.stiffness - paper.stiffness) / paper.stiffness
        if abs(ours.stiffness - paper.stiffness) <= k_step:
            k_text = f"k = {ours.stiffness:g} N/m reproduces {paper.stiffness:g} N/m to one grid step"
        else:
            k_text = f"k = {ours.stiffness:g} N/m against {paper.stiffness:g} N/m ({dk:+.0f} %)"
        if ours.mass == paper.mass:
            m_text = f"m = {ours.mass:g} kg as in eq. 24"
        else:
            m_text = (f"m = {ours.mass:g} kg, **not** the paper's {paper.mass:g} kg (simultaneous reading: "
                      f"{other.absorbers[seat].mass:g} kg)")
        words.append(f"- **{seat}**: {k_text}; {m_text}.")
    return ("\n".join(words) + "\n\nWe report what the model gives and keep the paper's eq. 24 values, unchanged, "
            "for the figures that reproduce its Section 5.\n")
