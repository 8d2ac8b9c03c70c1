"""Report section: the 10-DOF bus under the harmonic road (the paper's Figs 6 and 7)."""

from __future__ import annotations

import numpy as np

from busctrl.analysis.frequency import HARMONIC_AMPLITUDE, seat_displacement_amplitude
from busctrl.analysis.modes import modal_analysis
from busctrl.design.paper import peak_seat_amplitude, resonance_grid
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.plots.seats import add_hz_axis, mark_frequencies, seat_figure
from busctrl.road.profiles import PAPER_SPEED

ORDER = 20
TITLE = "Harmonic road, 10-DOF bus (Figs 6 and 7)"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"


def response_grid(params, absorbers, band, *, fast: bool) -> np.ndarray:
    """A grid resolving the peaks of both the undamped and the damped model in ``band`` [rad/s]."""
    bus = Bus(params, absorbers or {})
    poles = np.concatenate([modal_analysis(b).poles for b in (bus.undamped(), bus)])
    return resonance_grid(poles, band, coarse_step=0.2 if fast else 0.05, pole_points=9 if fast else 17)


def build(ctx) -> str:
    p = ctx.params
    bus = Bus(p)
    modes = modal_analysis(bus)
    # Fig. 6: undamped model over 0-100 rad/s, natural frequencies marked
    w6 = response_grid(p, None, (0.0, 100.0), fast=ctx.fast)
    undamped = seat_displacement_amplitude(bus.undamped(), w6)
    fig, axes = seat_figure("Fig. 6 — seat displacement amplitude, undamped 10-DOF model, harmonic road "
                            f"({100 * HARMONIC_AMPLITUDE:.0f} cm, {3.6 * PAPER_SPEED:.0f} km/h)")
    for seat, ax in axes.items():
        ax.semilogy(w6, undamped[seat], color="C0", lw=1.0, label="undamped 10-DOF")
        mark_frequencies(ax, modes.omega_rad_s, label="undamped natural frequencies (Table 4)")
        ax.set_ylabel("amplitude [m]")
        ax.set_xlim(0, 100)
    axes["p2"].set_xlabel("frequency ω [rad/s]  (the paper's axis says Hz)")
    axes["driver"].legend(fontsize=8, loc="upper right")
    add_hz_axis(axes["driver"])
    fig6 = ctx.save_figure(fig, "fig06_frf_undamped_10dof.png",
                           "Fig. 6: seat displacement amplitude of the undamped 10-DOF bus under the 2 cm harmonic "
                           "road, 0-100 rad/s (log scale); dotted lines are the natural frequencies of Table 4.")
    # Fig. 7: undamped vs damped, 0-30 rad/s
    w7 = response_grid(p, None, (0.0, 30.0), fast=ctx.fast)
    curves = {d: seat_displacement_amplitude(bus if d else bus.undamped(), w7) for d in (False, True)}
    fig, axes = seat_figure("Fig. 7 — seat displacement amplitude, 10-DOF model, undamped vs damped suspension")
    for seat, ax in axes.items():
        ax.semilogy(w7, curves[False][seat], color="C0", lw=1.0, label="undamped (suspension dampers zero)")
        ax.semilogy(w7, curves[True][seat], color="C1", lw=1.2, ls="--", label="damped (the real bus)")
        ax.set_ylabel("amplitude [m]")
        ax.set_xlim(0, 30)
    axes["p2"].set_xlabel("frequency ω [rad/s]  (the paper's axis says Hz)")
    axes["driver"].legend(fontsize=8, loc="upper right")
    add_hz_axis(axes["driver"])
    fig7 = ctx.save_figure(fig, "fig07_frf_undamped_vs_damped.png",
                           "Fig. 7: seat displacement amplitude over 0-30 rad/s, undamped (solid) and damped "
                           "(dashed) 10-DOF bus, 2 cm harmonic road at 80 km/h (log scale).")
    rows = []
    for seat in SEAT_NAMES:
        pk = {d: peak_seat_amplitude(bus if d else bus.undamped())[seat] for d in (False, True)}
        for d, label in ((False, "undamped"), (True, "damped")):
            ctx.record(f"harmonic.peak_10dof.{label}.{seat}.amplitude_m", pk[d].amplitude_m)
            ctx.record(f"harmonic.peak_10dof.{label}.{seat}.omega_rad_s", pk[d].omega_rad_s)
        rows.append([seat, pk[False].amplitude_m, pk[False].omega_rad_s, pk[True].amplitude_m, pk[True].omega_rad_s,
                     pk[False].amplitude_m / pk[True].amplitude_m])
    return (
        "The harmonic road is 2 cm at every wheel, left and right in phase, the rear wheels delayed by l/V, "
        "at 80 km/h; the tyre dampers see the road's velocity. *Undamped* means the four suspension dampers "
        "are zero; seat and tyre damping stay. Curves are evaluated on a grid that includes "
        "every damped natural frequency and points across each resonance, so the lightly damped peaks "
        "(damping ratios down to 5e-4) are drawn at their true height.\n\n"
        f"{fig6}\n{fig7}\n"
        "Largest seat displacement amplitude over 0-30 rad/s (resolved at every resonance, "
        "`busctrl.design.paper.peak_seat_amplitude`):\n\n"
        + ctx.table(["seat", "undamped peak [m]", "at ω [rad/s]", "damped peak [m]", "at ω [rad/s]",
                     "undamped / damped"], rows)
        + "\nWithout suspension damping the body heave, pitch and roll modes (6.4-7.9 rad/s) have damping ratios "
          "of 5e-4 to 4e-3 and the seats' peak amplitudes are metres for a 2 cm road: the paper's undamped model "
          "is a resonance-dominated idealisation, which is why its absorber design (next sections) behaves so "
          "differently on the damped bus.\n"
    )
