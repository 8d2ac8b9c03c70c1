"""Report section: the paper's Table 4 (natural frequencies), in rad/s and Hz."""

from __future__ import annotations

from busctrl.analysis.modes import PAPER_TABLE4_RAD_S, modal_analysis
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.bus import Bus

ORDER = 10
TITLE = "Natural frequencies (Table 4)"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"


def build(ctx) -> str:
    modes = modal_analysis(ctx.params)
    rows = []
    for i, (w, f, dof, paper) in enumerate(zip(modes.omega_rad_s, modes.f_hz, modes.dominant_dof,
                                               PAPER_TABLE4_RAD_S, strict=True), start=1):
        rows.append([i, dof, ctx.record(f"table4.omega_rad_s.{i}", float(w)), paper,
                     100.0 * (w - paper) / paper, ctx.record(f"table4.f_hz.{i}", float(f))])
    ctx.record("table4.paper_printed", list(PAPER_TABLE4_RAD_S))
    worst = max(abs(r[4]) for r in rows)
    ctx.record("table4.max_abs_diff_percent", worst)
    with_abs = modal_analysis(Bus(ctx.params, PAPER_ABSORBERS))
    rows13 = [[i, dof, float(w), float(f)] for i, (w, f, dof) in
              enumerate(zip(with_abs.omega_rad_s, with_abs.f_hz, with_abs.dominant_dof, strict=True), start=1)]
    ctx.record("table4.omega_13dof_eq24_rad_s", with_abs.omega_rad_s)
    return (
        "Undamped natural frequencies of the 10-DOF bus, `sqrt(eig(K, M))` of the matrices assembled from the "
        "geometry (`busctrl.analysis.modes.modal_analysis`), beside the values the paper prints in Table 4. "
        "**The paper labels them Hz; they are rad/s** "
        + ("(they agree with ours to the printed digit in rad/s, whereas in Hz the bus's body modes would sit at "
           "6-10 Hz, far above a coach's ~1 Hz). " if worst < 1.0 else
           f"(with these bus parameters ours differ from them by up to {worst:.1f} %). ")
        +
        "The mode names are the degree of freedom with the largest share of the mode's kinetic energy.\n\n"
        + ctx.table(["mode", "dominant degree of freedom", "ω busctrl [rad/s]", "Table 4 as printed [\"Hz\"]",
                     "difference [%]", "f busctrl [Hz]"], rows, digits=4,
                    formats=[None, None, ".2f", ".1f", "+.2f", ".3f"])
        + f"\nLargest difference from the printed values: {worst:.2f} % (the printed values have one decimal).\n\n"
        "### With the eq. 24 absorbers (13-DOF)\n\n"
        "Not a table of the paper, but the natural frequencies marked in Fig. 10: the three absorber modes "
        "appear between 5 and 8 rad/s, around the body modes they are tuned against.\n\n"
        + ctx.table(["mode", "dominant degree of freedom", "ω [rad/s]", "f [Hz]"], rows13,
                    formats=[None, None, ".2f", ".3f"])
    )
