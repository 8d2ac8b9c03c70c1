"""Report section: errata of the paper and the discrepancies between it and the model."""

from __future__ import annotations

import numpy as np

from busctrl.analysis.modes import PAPER_TABLE4_RAD_S, modal_analysis
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.parameters import SEAT_NAMES
from busctrl.report.sections.paper_design import paper_design, simultaneous_design

ORDER = 90
TITLE = "Errata and discrepancies"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"


def build(ctx) -> str:
    omega = modal_analysis(ctx.params).omega_rad_s
    table4 = np.asarray(PAPER_TABLE4_RAD_S)
    rel_rad = float(np.max(np.abs(omega - table4) / table4))
    rel_hz = float(np.max(np.abs(omega / (2 * np.pi) - table4) / table4))
    ctx.record("errata.table4_max_rel_diff_as_rad_s", rel_rad)
    ctx.record("errata.table4_max_rel_diff_as_hz", rel_hz)
    design = paper_design(ctx)
    ours = design.absorbers
    sim = simultaneous_design(ctx).absorbers
    rows = []
    for seat in SEAT_NAMES:
        for q, unit, mine, theirs in (("mass", "kg", ours[seat].mass, PAPER_ABSORBERS[seat].mass),
                                      ("stiffness", "N/m", ours[seat].stiffness, PAPER_ABSORBERS[seat].stiffness)):
            diff = 100.0 * (mine - theirs) / theirs
            verdict = "reproduced" if abs(diff) <= 2.0 else ("close (within 10 %)" if abs(diff) <= 10.0
                                                              else "**not reproduced**")
            rows.append([f"{seat} absorber {q} [{unit}]", theirs, mine, diff, verdict])
    return (
        "### Errata in the paper\n\n"
        "- **Table 4 is in rad/s, not Hz.** The printed values agree with the model's natural frequencies in rad/s "
        f"to {100 * rel_rad:.1f} % (the printed digit); read as Hz they would be off by a factor 2π "
        f"({100 * rel_hz:.0f} %). The bus's body modes are at 1.0-1.3 Hz, as expected of a coach on air springs.\n"
        "- **The \"0-30 Hz\" and \"0-100 Hz\" bands** of Figs 6-11 and of the optimisation (Section 4) are rad/s "
        "as well: the resonances the paper's figures show in \"0-30 Hz\" are the 6-22 rad/s modes of Table 4. "
        "This report uses 0-30 rad/s for the optimisation and the peak tables, and shows Hz on a secondary axis.\n"
        "- **The printed equations of motion (1)-(17) carry typos** (they were not used: the model is built from "
        "the geometry). Among them: damping coefficients in stiffness terms (eq. 7: "
        "`2e_2² b_z φ` in the roll stiffness, eq. 8: `2b² b_z θ` in the pitch stiffness); the wrong seat's "
        "coefficients and offsets (eq. 2 for passenger 1 uses the driver's `b_sv`, `c_sv` and `s_2`, `s_3`; "
        "eqs 3 and 14 for passenger 2 use `s_3`, `s_4` where its offsets `s_5`, `s_6` belong; eq. 14 couples to "
        "`z_p1`); front and rear terms exchanged in the axle equations (eq. 5 for the front axle carries the "
        "rear suspension `2b b_z θ̇ + 2b c_z θ`, eq. 6 for the rear axle the front `2a b_p`, `2a c_p`); wrong "
        "rates and tyres in the axle roll equations (eq. 9: `φ̇_2` and `f_1² b_zp` in the front-axle equation; "
        "eq. 10: `f_2² b_pp φ̇_1`); `sbb_z` for `2b b_z` in eq. 4; a garbled absorber term `− c_exv k_exv` in "
        "eq. 12 (it should be `− k_exv z_exv`, and the seat equations (12)-(14) must also gain `+ c_ex ż + k_ex z` "
        "of the seat); `m_p2 ż_p2` for `m_p2 z̈_p2` in eq. 14; and eqs 12-14 rename the seat stiffness `k` and "
        "damping `c`, while Table 3 calls them `c` and `b`.\n"
        "- **Table 1**: the row for b (\"Distance from the non-case to the bus center of gravity\") reads "
        "2.01 m and the following, garbled row 2.04 m. Only b = 2.04 m is consistent with the wheelbase: "
        f"a + b = 3.61 + 2.04 = {ctx.params.wheelbase:.2f} m = l. The row labelled e_1 appears twice; the "
        "second (0.80 m, rear axle) is e_2. r_a (0.30 m) is not used by the vertical model.\n"
        "- **Table 3**: b_1 is labelled \"shock-absorber stiffness\" with unit N·s/m (it is a damping); c_pp is "
        "labelled as the tyre stiffness of \"the front and the rear axle\" (the rear tyres are c_zp). The "
        "single-element values b_1, c_2, b_2 are not needed (the per-side equivalents are used).\n"
        "- **Section 2.1**: motion 10 (φ_2) is described as the *front* axle's roll; it is the rear axle's.\n"
        "- **Eq. 23**: Φ(ν0) = 1.3 is printed without a unit; 1.3e-6 m³ (1.3 cm³) gives the ~1 cm RMS, 2-3 cm "
        "peak profile of the paper's Fig. 4, which this report reproduces. 80 km/h is 22.22 m/s (printed 22.23).\n"
        "- **Section 3.1** calls the three seats a \"3-DOF model\" and the driver's seat Z_d (elsewhere Z_v).\n"
        "- **Fig. 10's legend** prints the same line style (--) for both curves.\n\n"
        "### What the model does not reproduce\n\n"
        "The paper's optimisation (Section 4), run on the first-principles model by the protocol of the "
        "optimisation section:\n\n"
        + ctx.table(["quantity", "paper (eq. 24)", "busctrl", "difference [%]", "verdict"], rows,
                    formats=[None, "g", "g", "+.1f", None])
        + "\n- The **driver's absorber mass** of 15 kg is not reproduced: the mass sweep on the undamped model gives "
          f"{ours['driver'].mass:g} kg (and {ours['driver'].stiffness:g} N/m, not 410 N/m). With the alternative "
          f"reading of the protocol (all absorbers sharing the swept value) the driver gets {sim['driver'].mass:g} kg "
          f"and {sim['driver'].stiffness:g} N/m (see the optimisation section). Nothing was tuned to close the gap.\n"
        "- The paper's Section 5 reports \"significant reductions\" of seat acceleration under the random road. "
          "That holds for its undamped model; on the damped bus (the bus as built) the eq. 24 absorbers change the "
          "RMS seat acceleration by only a few percent (the random-road tables above).\n"
        "- The paper's figures are not available as data, so the curves here are compared with its text (peak "
          "locations, the optimum, the qualitative effect of the absorbers), not point by point.\n"
    )
