"""Report section: the random road and the 10-DOF bus on it (the paper's Figs 4 and 5)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from busctrl.analysis.simulation import simulate
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.plots.seats import seat_figure
from busctrl.road.profiles import PAPER_SPEED, paper_road, synthesize

ORDER = 15
TITLE = "Random road, 10-DOF bus (Figs 4 and 5)"
#: Sections of one group run in one process and share ctx.cached results (see busctrl.report.build).
GROUP = "paper"

#: Length and sampling of the plotted records [s], [Hz].
RECORD_S, FAST_RECORD_S, SAMPLE_RATE_HZ = 20.0, 5.0, 1000.0


def road_profile(ctx):
    """The report's one road realisation (seed ``ctx.seed``), shared by Figs 4, 5, 12 and 13."""

    def make():
        t = np.arange(0.0, FAST_RECORD_S if ctx.fast else RECORD_S, 1.0 / SAMPLE_RATE_HZ)
        return synthesize(paper_road(PAPER_SPEED), t, vehicle=ctx.params, rng=ctx.rng(0))

    return ctx.cached("paper_road_profile", make)


def seat_time_response(ctx, absorbers, *, suspension_damping: bool):
    """Seat displacement and acceleration on the report's road, ``{signal: (n_t,)}``, cached."""

    key = f"paper_random_response.{suspension_damping}.{sorted((absorbers or {}).items())}"

    def make():
        bus = Bus(ctx.params, absorbers or {})
        bus = bus if suspension_damping else bus.undamped()
        outputs = [f"{q}_{s}" for s in SEAT_NAMES for q in ("z", "a")]
        resp = simulate(bus, road_profile(ctx), outputs=outputs)
        return {name: resp.outputs[resp.output_labels.index(name)] for name in outputs}

    return ctx.cached(key, make)


def build(ctx) -> str:
    prof = road_profile(ctx)
    t = prof.t
    fig, axs = plt.subplots(2, 1, figsize=(8.0, 5.5), sharex=True, constrained_layout=True)
    fig.suptitle("Fig. 4 — a random road profile (eqs 19-23, 80 km/h): front wheels (solid) and rear wheels "
                 f"(dashed, {1e3 * prof.delays['rear_left']:.0f} ms later)", fontsize=10)
    tracks = (("front_left", "rear_left", "left"), ("front_right", "rear_right", "right"))
    for ax, (front, rear, side) in zip(axs, tracks, strict=True):
        ax.plot(t, 100 * prof.wheel(front), color="C0", lw=0.8, label=f"front {side}")
        ax.plot(t, 100 * prof.wheel(rear), color="C1", lw=0.8, ls="--", label=f"rear {side}")
        ax.set_ylabel("road height [cm]")
        ax.set_title(f"{side} wheels", fontsize=9, loc="left")
        ax.legend(fontsize=8, loc="upper right")
        ax.grid(True, alpha=0.3)
    axs[-1].set_xlabel("time [s]")
    axs[-1].set_xlim(t[0], t[-1])
    fig4 = ctx.save_figure(fig, "fig04_random_road.png",
                           "Fig. 4: one realisation of the paper's random road under the left (top) and right "
                           "(bottom) wheels; each rear wheel repeats its front wheel l/V later.")
    rms_cm = ctx.record("random.road_rms_m", float(np.sqrt(prof.mean_square_exact()))) * 100
    peak_cm = ctx.record("random.road_peak_m", float(np.max(np.abs(prof.displacement)))) * 100

    responses = {d: seat_time_response(ctx, None, suspension_damping=d) for d in (True, False)}
    fig, axes = seat_figure("Fig. 5 — seat vertical displacement of the 10-DOF bus on the random road of Fig. 4, "
                            "from rest")
    for seat, ax in axes.items():
        ax.plot(t, 100 * responses[False][f"z_{seat}"], color="C0", lw=0.8, label="undamped model")
        ax.plot(t, 100 * responses[True][f"z_{seat}"], color="C1", lw=0.8, label="damped model (the real bus)")
        ax.set_ylabel("displacement [cm]")
    axes["p2"].set_xlabel("time [s]")
    axes["p2"].set_xlim(t[0], t[-1])
    axes["driver"].legend(fontsize=8, loc="upper right")
    fig5 = ctx.save_figure(fig, "fig05_random_seat_displacement.png",
                           "Fig. 5: seat displacement of the 10-DOF bus on the road of Fig. 4, undamped and damped "
                           "model, starting from rest.")
    return (
        "The road is the paper's eq. 23 PSD, Φ(Ω) = V^(w−1)·Φ0·(ν0/Ω)^w over 0.5-50 Hz with w = 2.2, ν0 = 1 "
        "cycle/m, Φ0 = 1.3e-6 m³ (the paper prints \"1.3\" with no unit) at V = 80 km/h, synthesised by eqs 19-22 "
        "(`busctrl.road.profiles.synthesize`, 2000 harmonics, random phases from seed "
        f"{ctx.seed}); left and right tracks independent, each rear wheel seeing its front wheel's profile "
        f"exactly l/V = {1e3 * prof.delays['rear_left']:.0f} ms later. This realisation has an RMS of "
        f"{rms_cm:.2f} cm and a "
        f"largest height of {peak_cm:.2f} cm, as the paper's Fig. 4 shows (about 1 cm RMS, peaks of 2-3 cm).\n\n"
        f"{fig4}\n{fig5}\n"
        "The bus starts at rest, so the records include the start-up transient; the undamped model's body modes "
        "(damping ratios of 5e-4 to 4e-3, decay times of minutes) never settle within them. The stationary RMS "
        "values further down are therefore computed from the response PSD, not from these records.\n"
    )
