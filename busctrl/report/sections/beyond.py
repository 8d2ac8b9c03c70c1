"""Report section "Beyond the paper": absorbers designed for the damped bus on the random road.

Everything here is computed by :mod:`busctrl.design` on the report's bus: the H2 design
with the RMS-acceleration objective against eq. 24, the default Wk-weighted design, a
frequency-response and PSD comparison, how the absorbers' benefit grows as the suspension
damping falls, seat design against absorbers, a mass trade study, the parameter
sensitivities and the classical checks.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from busctrl.analysis.seatrms import seat_rms
from busctrl.design.coupling import SpectralEvaluator
from busctrl.design.den_hartog import (
    den_hartog_harmonic,
    h2_white_noise_force,
    nishihara_asami_harmonic,
    optimize_sdof_h2,
    optimize_sdof_hinf,
)
from busctrl.design.h2 import h2_absorbers
from busctrl.design.seat import seat_design
from busctrl.design.sensitivity import weighted_acceleration_sensitivity
from busctrl.design.trade import mass_trade_study
from busctrl.metrics import ACCELERATION_RMS, STROKE_RMS, WEIGHTED_ACCELERATION_RMS
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.model.seat_chain import seat_elements
from busctrl.model.vehicle_io import as_vehicle
from busctrl.plots.seats import add_hz_axis

ORDER = 55
TITLE = "Beyond the paper"

_ACC = ACCELERATION_RMS
_AW = WEIGHTED_ACCELERATION_RMS
#: Fractions of the paper's suspension damping for the damping sweep (0: the paper's undamped model).
DAMPING_FRACTIONS = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)


def _evaluator(ctx) -> SpectralEvaluator:
    return ctx.cached("beyond.evaluator", lambda: SpectralEvaluator(ctx.params, n_freq=1001 if ctx.fast else 2001))


def _h2_against_eq24(ctx, ev, design) -> str:
    none = ev.rms(None)
    paper = ev.rms(PAPER_ABSORBERS)
    h2 = ev.rms(design.absorbers)
    rows, sentences = [], []
    for s in SEAT_NAMES:
        before = none[s][_ACC]
        cut_paper = 100 * (before - paper[s][_ACC]) / before
        cut_h2 = 100 * (before - h2[s][_ACC]) / before
        ratio = cut_h2 / cut_paper if cut_paper > 0 else float("inf")
        key = f"beyond.h2_vs_eq24.{s}"
        ctx.record(f"{key}.acceleration_rms_none_m_s2", before)
        ctx.record(f"{key}.acceleration_rms_eq24_m_s2", paper[s][_ACC])
        ctx.record(f"{key}.acceleration_rms_h2_m_s2", h2[s][_ACC])
        ctx.record(f"{key}.reduction_eq24_percent", cut_paper)
        ctx.record(f"{key}.reduction_h2_percent", cut_h2)
        ctx.record(f"{key}.reduction_ratio", ratio)
        rows.append([s, before, paper[s][_ACC], h2[s][_ACC], cut_paper, cut_h2, ratio])
        sentences.append(f"- {s}: the H2 absorber cuts the RMS acceleration by {cut_h2:.0f} % where eq. 24 cuts "
                         f"{cut_paper:.1f} % ({ratio:.0f} times as much).")
    return ctx.table(["seat", "no absorber [m/s²]", "eq. 24 [m/s²]", "H2 [m/s²]", "eq. 24 cut [%]",
                      "H2 cut [%]", "H2 cut / eq. 24 cut"], rows,
                     formats=[None, ".4f", ".4f", ".4f", ".1f", ".1f", ".1f"]) + "\n" + "\n".join(sentences) + "\n"


def damping_sweep(vehicle=None, absorber_sets=None, fractions=DAMPING_FRACTIONS) -> dict:
    """RMS seat acceleration cut by fixed absorbers as the suspension damping is scaled down.

    Parameters
    ----------
    vehicle : Vehicle or BusParameters, optional
        The bus (the paper's by default); every axle's suspension damping is multiplied
        by each fraction (0: no suspension dampers, the paper's "undamped model").
    absorber_sets : dict of str to dict of str to Absorber
        Named absorber designs, held fixed over the sweep.
    fractions : sequence of float
        Fractions of the vehicle's suspension damping [-], each in [0, 1].

    Returns
    -------
    dict
        ``{"fractions": [...], design: {seat: [cut in % per fraction]}}``, the cut being
        ``100·(1 − a_rms(with)/a_rms(without))`` on the paper's random road (spectral method).
    """
    v = as_vehicle(vehicle)
    paths = v.expand_path("axles.*.suspension_damping")
    out: dict = {"fractions": [float(f) for f in fractions]}
    out.update({name: {s: [] for s in v.seat_names if s in ab} for name, ab in absorber_sets.items()})
    for frac in fractions:
        vv = v.without_suspension_damping() if frac == 0 else v.with_values({p: frac * v.value(p) for p in paths})
        bare = seat_rms(vv)
        for name, ab in absorber_sets.items():
            with_ab = seat_rms(Bus(vv, ab))
            for s in out[name]:
                out[name][s].append(100.0 * (1.0 - with_ab[s][_ACC] / bare[s][_ACC]))
    return out


def _damping_section(ctx, h2_design) -> str:
    fractions = (0.0, 0.02, 0.1, 0.5, 1.0) if ctx.fast else DAMPING_FRACTIONS
    sets = {"eq. 24 (tuned on the undamped model)": dict(PAPER_ABSORBERS),
            "H2 (tuned on the damped bus)": h2_design.absorbers}
    sweep = ctx.cached("beyond.damping_sweep", lambda: damping_sweep(ctx.params, sets, fractions))
    ctx.record("beyond.damping_sweep.fractions", sweep["fractions"])
    fig, axes = plt.subplots(1, 3, figsize=(12.0, 3.8), sharey=True, constrained_layout=True)
    x = np.array(sweep["fractions"])
    for (name, cuts), style, key in zip(((n, sweep[n]) for n in sets), ("o-", "s--"), ("eq24", "h2"), strict=True):
        for ax, s in zip(axes, SEAT_NAMES, strict=True):
            ctx.record(f"beyond.damping_sweep.{key}.{s}.reduction_percent", cuts[s])
            ax.plot(x, cuts[s], style, label=name, ms=4)
    for ax, s in zip(axes, SEAT_NAMES, strict=True):
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set_xlim(0, 1.05)
        ax.set_title(f"seat {s}", fontsize=10)
        ax.set_xlabel("suspension damping / the paper's value [-]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("cut of RMS seat acceleration [%]")
    axes[0].legend(fontsize=8)
    image = ctx.save_figure(fig, "beyond_damping_sweep.png",
                            "Cut of the RMS seat acceleration by fixed absorbers (eq. 24 and the H2 design of this "
                            "section) as every suspension damper is scaled from the paper's value (1) down to zero "
                            "(the paper's undamped model), paper's random road at 80 km/h; the axis is linear "
                            "below 0.01 and logarithmic above.")
    e, h = sweep[next(iter(sets))], sweep[list(sets)[1]]
    at = {f: i for i, f in enumerate(sweep["fractions"])}
    eq24_steps = ", ".join(f"{e['p1'][at[f]]:.1f} % at {f:g}×" for f in (1.0, 0.1, 0.02) if f in at)
    return (
        "### Why the absorbers matter so little on the real bus\n\n"
        "The paper's suspension dampers are strong: on the bus as built the body's heave, pitch and roll modes "
        "have damping ratios of about 0.4 to 0.7, and an absorber tuned to them has little resonance left to "
        "work on. Scaling every suspension damper from the paper's value down to zero, with the absorbers held "
        "as designed:\n\n" + image +
        f"\nEq. 24 cuts p1's RMS acceleration by {eq24_steps} of the paper's damping, and by {e['p1'][0]:.0f} % "
        "without suspension dampers: its benefit grows as the damping falls, but becomes large only when the body "
        "modes are nearly undamped, which is the model the paper tuned it on. The H2 absorbers, tuned for the "
        f"damped bus near the seats' own resonances, do best on that bus (p1 {h['p1'][-1]:.0f} %) and lose most of "
        "their effect at intermediate damping, where lightly damped body modes they are not tuned to dominate "
        f"(p1 {min(h['p1']):.0f} % at worst). An absorber helps the bus it was tuned for.\n"
    )


def _designs_table(ctx, ev, designs: dict[str, dict]) -> str:
    rows = []
    for label, absorbers in designs.items():
        strokes = ev.rms(absorbers, quantities=(STROKE_RMS,))
        for s in SEAT_NAMES:
            a = absorbers[s]
            f_a = np.sqrt(a.stiffness / a.mass) / (2 * np.pi)
            zeta = a.damping / (2 * np.sqrt(a.stiffness * a.mass))
            rows.append([label, s, a.mass, a.stiffness, a.damping, f_a, zeta, 1e3 * strokes[s][STROKE_RMS]])
    return ctx.table(["design", "seat", "m [kg]", "k [N/m]", "c [N·s/m]", "f_a [Hz]", "ζ_a [-]",
                      "stroke RMS [mm]"], rows,
                     formats=[None, None, ".1f", ".0f", ".1f", ".3f", ".3f", ".1f"])


def _response_figures(ctx, ev, designs: dict[str, dict]) -> str:
    f = ev.f_hz
    w = 2 * np.pi * f
    omega2 = w**2
    fig, axes = plt.subplots(2, 3, figsize=(12.0, 6.5), sharex=True)
    for label, absorbers in designs.items():
        r = ev.response(seat_elements(ev.vehicle, absorbers))
        for i in range(len(SEAT_NAMES)):
            frf = omega2 * np.abs(r.seat[0, i] + r.seat[1, i])  # in-phase tracks: the harmonic road's shape
            psd = omega2**2 * (np.abs(r.seat[0, i]) ** 2 + np.abs(r.seat[1, i]) ** 2) * ev.psd
            axes[0, i].loglog(w, frf, label=label)
            axes[1, i].loglog(w, psd, label=label)
    for i, s in enumerate(SEAT_NAMES):
        axes[0, i].set_title(f"seat {s}")
        axes[0, i].set_ylabel("|a_seat| per m of road [(m/s²)/m]")
        axes[1, i].set_ylabel("seat acceleration PSD [(m/s²)²/Hz]")
        axes[1, i].set_xlabel("frequency ω [rad/s]")
        for ax, decades in zip(axes[:, i], (3, 5)):
            ax.set_xlim(2 * np.pi * 0.5, 2 * np.pi * 20.0)
            ax.set_ylim(bottom=ax.get_ylim()[1] / 10**decades)  # keep the resonances readable
            ax.grid(True, which="both", alpha=0.3)
    for ax in axes[0]:
        add_hz_axis(ax)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Damped bus: no absorbers, the paper's eq. 24 and the H2 design (RMS acceleration objective)")
    fig.tight_layout()
    return ctx.save_figure(fig, "beyond_frequency_response.png",
                           "Seat acceleration frequency response (top: both tracks in phase, per metre of road) and "
                           "its PSD (per Hz) under the paper's random road at 80 km/h (bottom), against ω in rad/s "
                           "(Hz on top), damped bus, without absorbers, with eq. 24 and with the H2 design.")


def _seat_section(ctx, ev, absorber) -> str:
    alone = seat_design(evaluator=ev, n_starts=0)
    both = seat_design(evaluator=ev, with_absorbers=True, n_starts=0)
    rows = []
    for key, label, d in (("seat_alone", "seat cushion alone", alone),
                          ("absorber_alone", "absorber alone (paper's masses)", absorber),
                          ("seat_and_absorber", "seat cushion and absorber", both)):
        cuts = d.reduction_percent()
        for s in SEAT_NAMES:
            ctx.record(f"beyond.seat.{key}.{s}.reduction_percent", cuts[s])
        rows.append([label, *(cuts[s] for s in SEAT_NAMES),
                     ", ".join(f"{d.vehicle.seat(s).stiffness:.0f} / {d.vehicle.seat(s).damping:.0f}"
                               for s in SEAT_NAMES)])
    table = ctx.table(["design", "driver cut [%]", "p1 cut [%]", "p2 cut [%]",
                       "seat k_s [N/m] / c_s [N·s/m] (driver, p1, p2)"], rows,
                      formats=[None, ".1f", ".1f", ".1f", None])
    return (
        "### Seat design against absorbers\n\n"
        "The seat cushion's stiffness and damping, optimised within 0.5-2× the bus's stiffness and 0.25-4× its "
        "damping for the Wk-weighted RMS acceleration (all three seats), against the H2 absorbers with the seats "
        "as built, and both together:\n\n" + table +
        "\nThe cushion optimum sits on the soft stiffness bound (a softer seat isolates better; seat travel, "
        "not modelled as a constraint here, is what limits it in practice), so the seat-alone numbers depend on "
        "the bounds chosen. An absorber of the paper's masses adds to a redesigned seat.\n"
    )


def _trade_section(ctx, ev) -> str:
    masses = np.array([2.0, 10.0, 30.0]) if ctx.fast else np.array([1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0])
    study = mass_trade_study(None, masses, objective="acceleration", evaluator=ev, n_starts=0, progress=False)
    ctx.record("beyond.trade.masses_kg", masses)
    for s in SEAT_NAMES:
        ctx.record(f"beyond.trade.{s}.reduction_percent", study.reduction_percent[s])
    image = ctx.save_figure(study.plot(), "beyond_mass_trade.png",
                            "Reduction of RMS seat acceleration by H2-optimal absorbers against the absorber mass "
                            "under each seat (damped bus, paper's random road at 80 km/h).")
    return "### Absorber mass trade study\n\n" + image


def _sensitivity_section(ctx, ev) -> str:
    result = weighted_acceleration_sensitivity(evaluator=ev)
    rows = []
    for name, s in result.sorted_rows()[:12]:
        rows.append([name, result.values[name], result.units[name], *(s[seat] for seat in SEAT_NAMES)])
        ctx.record(f"beyond.sensitivity.{name}", s)
    image = ctx.save_figure(result.plot(top=15), "beyond_sensitivity.png",
                            "Normalised sensitivity d ln(a_w)/d ln(p) of each seat's Wk-weighted RMS acceleration "
                            "to the 15 most influential bus and seat parameters (damped bus, no absorbers).")
    return ("### Which parameters matter\n\n"
            "Normalised sensitivities d ln(a_w)/d ln(p) (analytic adjoint derivatives, checked against finite "
            "differences in the tests; +1 means a 1 % increase of p raises a_w by 1 %), damped bus without "
            "absorbers, the 12 largest:\n\n"
            + ctx.table(["parameter", "value", "unit", "driver", "p1", "p2"], rows,
                        formats=[None, "g", None, "+.3f", "+.3f", "+.3f"])
            + "\n" + image + "\n`busctrl sensitivity` prints the full table.\n")


def _den_hartog_section(ctx) -> str:
    rows = []
    for mu in (0.005, 0.05, 0.1):
        num = optimize_sdof_hinf(mu)
        dh, exact = den_hartog_harmonic(mu), nishihara_asami_harmonic(mu)
        rows.append([f"harmonic (minimax), μ = {mu:g}", f"{dh[0]:.5f} / {dh[1]:.5f}",
                     f"{exact[0]:.5f} / {exact[1]:.5f}", f"{num.f:.5f} / {num.zeta:.5f}"])
        ctx.record(f"beyond.den_hartog.hinf_mu_{mu:g}", {"f": num.f, "zeta": num.zeta})
    for mu in (0.05, 0.1):
        num = optimize_sdof_h2(mu)
        cf = h2_white_noise_force(mu)
        rows.append([f"white-noise force (H2), μ = {mu:g}", f"{cf[0]:.5f} / {cf[1]:.5f}", "(same, exact)",
                     f"{num.f:.5f} / {num.zeta:.5f}"])
        ctx.record(f"beyond.den_hartog.h2_mu_{mu:g}", {"f": num.f, "zeta": num.zeta})
    return ("### Check against the classical optima\n\n"
            "An absorber on an undamped single-DOF primary, tuning ratio f and damping ratio ζ (closed form / "
            "numerical optimiser): Den Hartog f = 1/(1+μ), ζ = sqrt(3μ/(8(1+μ)³)); its ζ is an approximation, "
            "Nishihara & Asami (2002) give the exact minimax optimum, which the optimiser reproduces; for a "
            "white-noise force f = sqrt(1+μ/2)/(1+μ), ζ = sqrt(μ(1+3μ/4)/(4(1+μ)(1+μ/2))) is exact.\n\n"
            + ctx.table(["problem", "classical f / ζ", "exact f / ζ", "numerical f / ζ"], rows))


def build(ctx) -> str:
    ev = _evaluator(ctx)
    acc = h2_absorbers(objective="acceleration", evaluator=ev, n_starts=1)
    wk = h2_absorbers(objective="weighted_acceleration", evaluator=ev, n_starts=0, start=acc.absorbers)
    for label, d in (("acceleration", acc), ("weighted_acceleration", wk)):
        for s, a in d.absorbers.items():
            ctx.record(f"beyond.h2_{label}.{s}", a.as_json())
    aw_none, aw_paper, aw_h2 = ev.rms(None), ev.rms(PAPER_ABSORBERS), ev.rms(wk.absorbers)
    aw_rows = []
    for s in SEAT_NAMES:
        b = aw_none[s][_AW]
        aw_rows.append([s, b, 100 * (b - aw_paper[s][_AW]) / b, 100 * (b - aw_h2[s][_AW]) / b])
        ctx.record(f"beyond.h2_weighted_acceleration.{s}.reduction_percent", aw_rows[-1][3])
    designs = {"eq. 24 (paper)": dict(PAPER_ABSORBERS), "H2, RMS acceleration": acc.absorbers,
               "H2, Wk-weighted RMS acceleration": wk.absorbers}
    frf_designs = {"no absorbers": {}, "eq. 24 (paper)": dict(PAPER_ABSORBERS),
                   "H2, RMS acceleration": acc.absorbers}
    ctx.record("beyond.h2_acceleration.optimizer_success", bool(acc.optimizer_result.success))

    def span(absorbers, what):
        v = [np.sqrt(a.stiffness / a.mass) / (2 * np.pi) if what == "f" else
             a.damping / (2 * np.sqrt(a.stiffness * a.mass)) for a in absorbers.values()]
        return f"{min(v):.3g}-{max(v):.3g}"

    tuning = (f"\nThe H2 absorbers are tuned to f_a = {span(acc.absorbers, 'f')} Hz with damping ratios "
              f"ζ_a = {span(acc.absorbers, 'z')}, near the seats' own resonances on the damped bus; eq. 24's are "
              f"tuned to {span(PAPER_ABSORBERS, 'f')} Hz with ζ_a = {span(PAPER_ABSORBERS, 'z')}.\n\n")
    return (
        "The paper tunes its absorbers on the **undamped** model, one parameter at a time, against the peak "
        "displacement under a harmonic road. On the bus as built (suspension dampers in place) under the paper's "
        "own random road (eq. 23, 80 km/h) those absorbers change the seat accelerations by only a few percent. "
        "Absorbers of the **same masses** whose stiffness and damping are chosen for the damped bus and the "
        "random road (`busctrl optimize --method h2`, jointly over all three absorbers, multi-start L-BFGS-B, "
        "evaluated by seat-port impedance coupling) do many times better.\n\n"
        "### H2 absorbers against eq. 24 (RMS seat acceleration)\n\n"
        + _h2_against_eq24(ctx, ev, acc) + "\n"
        "### The designs\n\n"
        + _designs_table(ctx, ev, designs)
        + tuning
        + "With the default objective (ISO 2631-1 Wk-weighted RMS acceleration):\n\n"
        + ctx.table(["seat", "a_w without absorbers [m/s²]", "eq. 24 cut [%]", "H2 (Wk) cut [%]"], aw_rows,
                    formats=[None, ".4f", ".1f", ".1f"])
        + "\n" + _response_figures(ctx, ev, frf_designs) + "\n"
        + _damping_section(ctx, acc) + "\n"
        + _seat_section(ctx, ev, wk) + "\n"
        + _trade_section(ctx, ev) + "\n"
        + _sensitivity_section(ctx, ev) + "\n"
        + _den_hartog_section(ctx)
    )
