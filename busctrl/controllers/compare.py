"""Presenting a strategy comparison: a text table, a plot, and plain comparisons with the reference."""

from __future__ import annotations

import numpy as np

from busctrl.controllers.comparison import Comparison
from busctrl.metrics import ACCELERATION_RMS, FORCE_RMS, MEAN_POWER, TRAVEL_RMS, VDV, WEIGHTED_ACCELERATION_RMS

__all__ = ["format_table", "verdicts", "stability_line", "shown_strategies", "family_of",
           "comparison_caption", "band_average", "FAMILIES", "FAMILY_COLORS"]

_COLUMNS = (
    ("a_w [m/s²]", WEIGHTED_ACCELERATION_RMS, 1.0, "{:.3f}"),
    ("a [m/s²]", ACCELERATION_RMS, 1.0, "{:.3f}"),
    ("travel [mm]", TRAVEL_RMS, 1e3, "{:.2f}"),
    ("force [N]", FORCE_RMS, 1.0, "{:.1f}"),
    ("power [W]", MEAN_POWER, 1.0, "{:+.2f}"),
    ("VDV [m/s^1.75]", VDV, 1.0, "{:.3f}"),
)


def format_table(comp: Comparison) -> str:
    """A text table per seat and strategy (RMS values; power absorbed, negative = injected)."""
    lines = [f"vehicle: {comp.vehicle_name}"] if comp.vehicle_name else []
    head = f"{'strategy':<21} {'method':<10} " + " ".join(f"{h:>15}" for h, *_ in _COLUMNS)
    for seat in comp.seats:
        lines += [f"seat {seat}", head]
        for name, r in comp.results.items():
            if not r.stable:
                lines.append(f"{name:<21} {'-':<10} UNSTABLE closed loop (not evaluated)")
                continue
            m = r.metrics[seat]
            cells = []
            for _, key, scale, fmt in _COLUMNS:
                text = fmt.format(m[key] * scale)
                std = r.simulation[seat].get(key + "_std") if not r.linear else None
                cells.append(f"{text + (f'±{std * scale:.2g}' if std else ''):>15}")
            method = "covariance" if r.linear else "simulation"
            lines.append(f"{name:<21} {method:<10} " + " ".join(cells))
        lines.append("")
    lines.append(f"simulation: {len(comp.seeds)} road(s) (seeds {list(comp.seeds)}), {comp.duration_s:g} s at "
                 f"{comp.sample_rate_hz:g} Hz; VDV always from simulation; ± is the spread over seeds")
    lines.append(stability_line(comp))
    lines += verdicts(comp)
    return "\n".join(lines)


def stability_line(comp: Comparison) -> str:
    """Closed-loop stability of every strategy, with the margin where there is a design."""
    parts = []
    for name, r in comp.results.items():
        d = r.details
        if "max_pole_real_rad_s" in d:
            extra = f" (largest pole real part {d['max_pole_real_rad_s']:.3g} rad/s)"
        elif "max_estimator_pole_abs" in d:
            extra = (f" (discrete regulator |z| <= {d['max_regulator_pole_abs']:.6f}, "
                     f"estimator |z| <= {d['max_estimator_pole_abs']:.6f})")
        else:
            extra = ""
        parts.append(f"{name} {'stable' if r.stable else 'UNSTABLE'}{extra}")
    return "closed-loop stability: " + "; ".join(parts)


def verdicts(comp: Comparison) -> list[str]:
    """Plain comparisons with the reference strategy, one sentence per strategy and seat.

    E.g. ``"semi_active_skyhook is 7.5 % better than best_passive_seat on p1 (Wk-weighted RMS
    acceleration 1.62 vs 1.75 m/s²)"``.
    """
    ref = comp.reference()
    if ref is None:
        return []
    out = []
    key = WEIGHTED_ACCELERATION_RMS
    for name, seats in comp.relative_to_reference(key).items():
        for seat, pct in seats.items():
            word = "better" if pct >= 0 else "worse"
            out.append(f"{name} is {abs(pct):.1f} % {word} than {ref} on {seat} (Wk-weighted RMS acceleration "
                       f"{comp.results[name].metrics[seat][key]:.3g} vs {comp.results[ref].metrics[seat][key]:.3g} "
                       "m/s²)")
    return out


#: Strategy families of the figure: each panel shows the passive reference and the best
#: (lowest Wk-weighted RMS seat acceleration) stable strategy of each family.
FAMILIES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("passive device", ("paper_absorber", "optimal_absorber", "best_passive_seat")),
    ("semi-active", ("semi_active_skyhook", "semi_active", "semi_active_absorber")),
    ("active", ("lqr", "lqg")),
)
#: The reference drawn in every panel (the vehicle as built).
REFERENCE = "passive"
_OTHER = "other device"
#: The colour of each family in the comparison figure (:func:`busctrl.plots.comparison.plot_comparison`).
FAMILY_COLORS = {REFERENCE: "0.35", "passive device": "C0", "semi-active": "C2", "active": "C3", _OTHER: "C4"}
#: Frequency range of the PSD panels [Hz] (the road's band) and the decades shown below the peak.
PSD_BAND_HZ: tuple[float, float] = (0.5, 50.0)
PSD_DECADES: float = 6.0
#: Bands per octave in which the Welch estimates are averaged for the figure.
PSD_BANDS_PER_OCTAVE: int = 6


def band_average(f_hz: np.ndarray, psd: np.ndarray, band_hz: tuple[float, float] = PSD_BAND_HZ,
                 per_octave: int = PSD_BANDS_PER_OCTAVE) -> tuple[np.ndarray, np.ndarray]:
    """Average a PSD in fractional-octave bands (a smoother estimate for plotting).

    Parameters
    ----------
    f_hz, psd : ndarray, shape (n,)
        Frequencies [Hz] and one-sided PSD (any unit per Hz).
    band_hz : (float, float)
        Frequency range kept [Hz].
    per_octave : int
        Bands per octave; a band holding no frequency of ``f_hz`` is left out.

    Returns
    -------
    f_mean, psd_mean : ndarray, shape (m,)
        Mean frequency [Hz] and mean PSD of the frequencies in each band (the band's
        share of the variance is kept: mean density times the same bandwidth).
    """
    f_hz, psd = np.asarray(f_hz, float), np.asarray(psd, float)
    lo, hi = band_hz
    n_bands = max(1, int(np.ceil(per_octave * np.log2(hi / lo))))
    edges = np.geomspace(lo, hi, n_bands + 1)
    keep = (f_hz >= lo) & (f_hz <= hi)
    idx = np.clip(np.searchsorted(edges, f_hz[keep], side="right") - 1, 0, n_bands - 1)
    count = np.bincount(idx, minlength=n_bands)
    used = count > 0
    f_mean = np.bincount(idx, f_hz[keep], n_bands)[used] / count[used]
    p_mean = np.bincount(idx, psd[keep], n_bands)[used] / count[used]
    return f_mean, p_mean


def family_of(name: str) -> str:
    """The family of a strategy name (:data:`FAMILIES`); ``"passive"`` is the reference."""
    if name == REFERENCE:
        return REFERENCE
    for family, names in FAMILIES:
        if name in names:
            return family
    return _OTHER


def shown_strategies(comp: Comparison, seat: str) -> list[str]:
    """The strategies :func:`~busctrl.plots.comparison.plot_comparison` draws for ``seat``, reference first.

    The passive reference (if it was run), then for each family (:data:`FAMILIES`, then
    any other device) the stable strategy with the lowest Wk-weighted RMS acceleration of
    ``seat``.
    """
    best: dict[str, tuple[float, str]] = {}
    for name, r in comp.results.items():
        if not r.stable or seat not in r.metrics:
            continue
        fam = family_of(name)
        value = r.metrics[seat][WEIGHTED_ACCELERATION_RMS]
        if fam not in best or value < best[fam][0]:
            best[fam] = (value, name)
    order = [REFERENCE, *(f for f, _ in FAMILIES), _OTHER]
    return [best[f][1] for f in order if f in best]


def comparison_caption(comp: Comparison) -> str:
    """A caption for the figure of ``comp`` (:meth:`Comparison.plot`): what is drawn, per seat."""
    shown = "; ".join(f"{seat}: {', '.join(shown_strategies(comp, seat))}" for seat in comp.seats)
    return ("Wk-weighted seat acceleration on the same road, for the passive bus and the best strategy of each "
            "family (lowest Wk-weighted RMS; " + shown + "). Left: PSDs, solid the Welch estimate from the "
            f"simulation (seed {comp.seeds[0]}, 1/{PSD_BANDS_PER_OCTAVE}-octave band averages), dashed the model "
            "PSD of the linear strategies; frequency in rad/s, Hz on top. Right: the last 4 s of the same record.")
