"""Report section: the absorbers on the random road (the paper's Figs 12 and 13) and the RMS tables."""

from __future__ import annotations

from busctrl.analysis.seatrms import seat_rms
from busctrl.metrics import ACCELERATION_RMS, DISPLACEMENT_RMS, WEIGHTED_ACCELERATION_RMS
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.plots.seats import seat_figure
from busctrl.report.sections.paper_design import paper_design
from busctrl.report.sections.paper_random import road_profile, seat_time_response

ORDER = 45
TITLE = "The absorbers on the random road (Figs 12 and 13, RMS tables)"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"

#: Statistic key of busctrl.analysis.seatrms.seat_rms -> (table title, unit, scale, shown unit).
METRICS = {
    DISPLACEMENT_RMS: ("RMS seat displacement", "mm", 1e3),
    ACCELERATION_RMS: ("RMS seat acceleration", "m/s²", 1.0),
    WEIGHTED_ACCELERATION_RMS: ("ISO 2631-1 Wk-weighted RMS seat acceleration a_w", "m/s²", 1.0),
}
MODELS = (("undamped", False), ("damped", True))


def rms_statistics(ctx, name: str, absorbers, damped: bool) -> dict:
    """``busctrl.analysis.seatrms.seat_rms`` of one configuration, cached under ``random.rms.<name>.<damped>``."""

    bus = Bus(ctx.params, absorbers or {})
    return ctx.cached(f"random.rms.{name}.{damped}", lambda: seat_rms(bus if damped else bus.undamped()))


def _time_figure(ctx, quantity: str, fig_no: int) -> str:
    t = road_profile(ctx).t
    bare = seat_time_response(ctx, None, suspension_damping=False)
    with_abs = seat_time_response(ctx, dict(PAPER_ABSORBERS), suspension_damping=False)
    what, unit, scale = {"z": ("displacement", "cm", 100.0), "a": ("acceleration", "m/s²", 1.0)}[quantity]
    fig, axes = seat_figure(f"Fig. {fig_no} — seat vertical {what} of the undamped model on the random road of "
                            "Fig. 4, without and with the eq. 24 absorbers")
    for seat, ax in axes.items():
        ax.plot(t, scale * bare[f"{quantity}_{seat}"], color="C0", lw=0.7, ls="--", label="without absorber")
        ax.plot(t, scale * with_abs[f"{quantity}_{seat}"], color="C3", lw=0.7, label="with eq. 24 absorber")
        ax.set_ylabel(f"{what} [{unit}]")
    axes["p2"].set_xlabel("time [s]")
    axes["p2"].set_xlim(t[0], t[-1])
    axes["driver"].legend(fontsize=8, loc="upper right")
    return ctx.save_figure(fig, f"fig{fig_no:02d}_random_absorbers_{what}.png",
                           f"Fig. {fig_no}: seat {what} of the undamped bus on the same road realisation without "
                           "(dashed) and with (solid) the eq. 24 absorbers, from rest.")


def build(ctx) -> str:
    fig12 = _time_figure(ctx, "z", 12)
    fig13 = _time_figure(ctx, "a", 13)
    ours = paper_design(ctx).absorbers
    designs = (("none", None), ("eq24", dict(PAPER_ABSORBERS)), ("busctrl", ours))
    stats = {(label, name): rms_statistics(ctx, name, ab, damped) for label, damped in MODELS for name, ab in designs}
    tables = []
    for key, (title, unit, scale) in METRICS.items():
        rows = []
        for label, _ in MODELS:
            for seat in SEAT_NAMES:
                v = {name: ctx.record(f"random.rms.{label}.{name}.{seat}.{key}", stats[(label, name)][seat][key])
                     for name, _ in designs}
                ch = {name: ctx.record(f"random.rms.{label}.{name}.{seat}.{key}_change_percent",
                                       100.0 * (v[name] - v["none"]) / v["none"]) for name in ("eq24", "busctrl")}
                rows.append([label, seat, scale * v["none"], scale * v["eq24"], ch["eq24"], scale * v["busctrl"],
                             ch["busctrl"]])
        tables.append(f"### {title}\n\n" + ctx.table(
            ["model", "seat", f"no absorber [{unit}]", f"eq. 24 [{unit}]", "change [%]",
             f"busctrl optimum [{unit}]", "change [%]"], rows, formats=[None, None, None, None, "+.1f", None, "+.1f"]))
    # a second, independent method on the configuration the conclusions rest on
    cov = seat_rms(Bus(ctx.params, PAPER_ABSORBERS), method="covariance")
    check_rows = []
    for seat in SEAT_NAMES:
        a = stats[("damped", "eq24")][seat][WEIGHTED_ACCELERATION_RMS]
        b = ctx.record(f"random.rms.damped.eq24.{seat}.weighted_acceleration_rms_m_s2_covariance",
                       cov[seat][WEIGHTED_ACCELERATION_RMS])
        check_rows.append([seat, a, b, 100.0 * (b - a) / a])
    drop = {seat: -ctx.records[f"random.rms.damped.eq24.{seat}.acceleration_rms_m_s2_change_percent"]
            for seat in SEAT_NAMES}
    drop_u = {seat: -ctx.records[f"random.rms.undamped.eq24.{seat}.acceleration_rms_m_s2_change_percent"]
              for seat in SEAT_NAMES}
    return (
        f"{fig12}\n{fig13}\n"
        "The tables give the stationary RMS response on the paper's random road (80 km/h, both tracks, exact "
        "wheelbase delay), from the response PSD integrated over 0.5-50 Hz to 0.1 % "
        "(`busctrl.analysis.seatrms.seat_rms`, method \"spectral\"); *busctrl optimum* is the design reproduced by "
        "the paper's method above.\n\n"
        + "\n".join(tables)
        + "\n### Second method\n\nThe Wk-weighted RMS acceleration of the damped bus with the eq. 24 absorbers, "
          "by the spectral integral and by the stationary covariance (`control.lyap`) of the bus driven by "
          "shaping filters fitted to the road PSD, with a Padé wheelbase delay:\n\n"
        + ctx.table(["seat", "spectral [m/s²]", "covariance [m/s²]", "difference [%]"], check_rows,
                    formats=[None, None, None, "+.2f"])
        + "\n**What this shows.** On the undamped model the eq. 24 absorbers cut RMS seat acceleration by "
          + ", ".join(f"{s} {drop_u[s]:.0f} %" for s in SEAT_NAMES)
          + "; on the damped bus, the bus as built, by only "
          + ", ".join(f"{s} {drop[s]:.1f} %" for s in SEAT_NAMES)
          + ". The paper's large reductions belong to its undamped idealisation; the sections "
            "beyond the paper show what absorbers tuned on the damped bus achieve.\n"
    )
