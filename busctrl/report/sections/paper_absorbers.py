"""Report section: the absorbers under the harmonic road (the paper's Figs 10 and 11) and peak tables."""

from __future__ import annotations

from busctrl.analysis.frequency import seat_displacement_amplitude
from busctrl.analysis.modes import modal_analysis
from busctrl.design.paper import peak_seat_amplitude
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.plots.seats import add_hz_axis, mark_frequencies, seat_figure
from busctrl.report.sections.paper_design import paper_design
from busctrl.report.sections.paper_harmonic import response_grid

ORDER = 40
TITLE = "The absorbers under the harmonic road (Figs 10 and 11)"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"

MODELS = (("undamped", False), ("damped", True))


def _figure(ctx, damped: bool, fig_no: int) -> str:
    p = ctx.params
    label = "damped" if damped else "undamped"
    # each curve on a grid that resolves its own poles: the 10-DOF peaks lie between the 13-DOF ones
    w_bare = response_grid(p, None, (0.0, 30.0), fast=ctx.fast)
    w_abs = response_grid(p, PAPER_ABSORBERS, (0.0, 30.0), fast=ctx.fast)
    bare_bus, abs_bus = Bus(p), Bus(p, PAPER_ABSORBERS)
    if not damped:
        bare_bus, abs_bus = bare_bus.undamped(), abs_bus.undamped()
    bare = seat_displacement_amplitude(bare_bus, w_bare)
    with_abs = seat_displacement_amplitude(abs_bus, w_abs)
    for seat in SEAT_NAMES:  # what the figure draws, checked against the peak table in the tests
        ctx.record(f"harmonic.fig{fig_no:02d}.drawn_peak.none.{seat}_m", float(bare[seat].max()))
        ctx.record(f"harmonic.fig{fig_no:02d}.drawn_peak.eq24.{seat}_m", float(with_abs[seat].max()))
    fig, axes = seat_figure(f"Fig. {fig_no} — seat displacement amplitude, {label} model, without and with the "
                            "eq. 24 absorbers (harmonic road, 2 cm, 80 km/h)")
    w10 = [x for x in modal_analysis(Bus(p)).omega_rad_s if x <= 30]
    w13 = [x for x in modal_analysis(Bus(p, PAPER_ABSORBERS)).omega_rad_s if x <= 30]
    for seat, ax in axes.items():
        ax.semilogy(w_bare, bare[seat], color="C0", lw=1.0, label="10-DOF, no absorber")
        ax.semilogy(w_abs, with_abs[seat], color="C3", lw=1.2, ls="--", label="13-DOF, eq. 24 absorbers")
        if not damped:
            mark_frequencies(ax, w10, label="natural frequencies, 10-DOF", color="C0")
            mark_frequencies(ax, w13, label="natural frequencies, 13-DOF", color="C3", ls="-.")
        ax.set_ylabel("amplitude [m]")
        ax.set_xlim(0, 30)
    axes["p2"].set_xlabel("frequency ω [rad/s]  (the paper's axis says Hz)")
    axes["driver"].legend(fontsize=7, loc="upper right")
    add_hz_axis(axes["driver"])
    marks = " Vertical lines: undamped natural frequencies of the 10-DOF and 13-DOF models." if not damped else ""
    return ctx.save_figure(fig, f"fig{fig_no:02d}_absorbers_{label}.png",
                           f"Fig. {fig_no}: seat displacement amplitude of the {label} bus without (solid) and with "
                           f"(dashed) the eq. 24 absorbers, 0-30 rad/s, log scale.{marks}")


def build(ctx) -> str:
    p = ctx.params
    ours = paper_design(ctx).absorbers
    fig10 = _figure(ctx, False, 10)
    fig11 = _figure(ctx, True, 11)
    rows = []
    for label, damped in MODELS:
        buses = {name: Bus(p, ab or {}) for name, ab in (("none", None), ("eq24", PAPER_ABSORBERS), ("busctrl", ours))}
        peaks = {name: peak_seat_amplitude(bus if damped else bus.undamped()) for name, bus in buses.items()}
        for seat in SEAT_NAMES:
            vals = {name: ctx.record(f"harmonic.peak.{label}.{name}.{seat}_m", peaks[name][seat].amplitude_m)
                    for name in peaks}
            change = {name: ctx.record(f"harmonic.peak.{label}.{name}.{seat}_change_percent",
                                       100.0 * (vals[name] - vals["none"]) / vals["none"])
                      for name in ("eq24", "busctrl")}
            rows.append([label, seat, vals["none"], vals["eq24"], change["eq24"], vals["busctrl"],
                         change["busctrl"]])
    return (
        "The 13-DOF bus carries the paper's eq. 24 absorbers (driver 15 kg, 410 N/m; passengers 10 kg, 620 N/m; "
        "c = 10 N·s/m) under each seat.\n\n"
        f"{fig10}\n{fig11}\n"
        "### Peak seat displacement amplitude, 0-30 rad/s, harmonic road\n\n"
        "Resolved at every resonance; *busctrl optimum* is the design of the previous section.\n\n"
        + ctx.table(["model", "seat", "no absorber [m]", "eq. 24 [m]", "change [%]", "busctrl optimum [m]",
                     "change [%]"], rows, formats=[None, None, None, None, "+.1f", None, "+.1f"])
        + "\nOn the undamped model, the model the absorbers were tuned on, they cut the peaks by a large factor; on "
          "the damped bus the peaks are already two orders of magnitude lower and the absorbers change them "
          "far less.\n"
    )
