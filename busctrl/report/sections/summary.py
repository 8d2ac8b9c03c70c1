"""Report section: what is reproduced, in one table, before the details."""

from __future__ import annotations

import numpy as np

from busctrl.analysis.modes import PAPER_TABLE4_RAD_S, modal_analysis
from busctrl.metrics import ACCELERATION_RMS
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.parameters import SEAT_NAMES
from busctrl.report.sections.paper_design import paper_design
from busctrl.report.sections.paper_random_absorbers import rms_statistics

ORDER = 5
TITLE = "Summary"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"


def build(ctx) -> str:
    omega = modal_analysis(ctx.params).omega_rad_s
    worst = float(np.max(np.abs(omega - PAPER_TABLE4_RAD_S) / PAPER_TABLE4_RAD_S))
    ours = paper_design(ctx).absorbers
    rows = []
    for seat in SEAT_NAMES:
        a, p = ours[seat], PAPER_ABSORBERS[seat]
        cut = {}
        for damped in (False, True):
            none = rms_statistics(ctx, "none", None, damped)[seat][ACCELERATION_RMS]
            eq24 = rms_statistics(ctx, "eq24", dict(PAPER_ABSORBERS), damped)[seat][ACCELERATION_RMS]
            cut[damped] = ctx.record(f"summary.eq24_acceleration_rms_change_percent.{seat}."
                                     f"{'damped' if damped else 'undamped'}", 100.0 * (eq24 - none) / none)
        rows.append([seat, f"{p.mass:g} kg, {p.stiffness:g} N/m", f"{a.mass:g} kg, {a.stiffness:g} N/m",
                     cut[False], cut[True]])
    return (
        "- **Natural frequencies (Table 4)**: reproduced to "
        f"{100 * ctx.record('summary.table4_max_rel_diff', worst):.1f} % "
        "(the printed digit), once read in rad/s, not the Hz the paper prints.\n"
        "- **Harmonic response (Figs 6, 7, 10, 11)** and **random road (Figs 4, 5, 12, 13)**: regenerated from "
        "the first-principles model; bands labelled Hz in the paper are rad/s.\n"
        "- **Absorber design (Figs 8, 9, eq. 24)**: the paper's sweep, re-run:\n\n"
        + ctx.table(["seat", "eq. 24", "busctrl (paper's method)", "RMS acc. change, eq. 24, undamped [%]",
                     "RMS acc. change, eq. 24, damped [%]"], rows, formats=[None, None, None, "+.1f", "+.1f"])
        + "\nThe paper's large reductions hold on its undamped model only; on the damped bus (the bus as built) "
          "its absorbers change the RMS seat acceleration by a few percent. Every discrepancy, with both numbers, "
          "is listed under *Errata and discrepancies*.\n"
    )
