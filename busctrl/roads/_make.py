"""Write the example road profiles of :mod:`busctrl.roads` again: ``python -m busctrl.roads._make``.

Each track is a Gaussian random profile of one-sided displacement PSD ``G_d(n) = G_d(n0)(n/n0)^−w``
(ISO 8608, ``n0 = 0.1 cycle/m``), synthesised by FFT: every bin ``n_k = k/L`` gets a complex Gaussian
coefficient of variance ``G_d(n_k)·Δn/2``. The two tracks share a common part with coherence
``γ²(n) = exp(−n/n_c)`` (long waves under both wheels alike, short ones independent), so each track
keeps the PSD ``G_d`` and the pair the cross-spectrum ``γ·G_d``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _track_pair(gd_n0_m3: float, waviness: float, length_m: float, dx_m: float, coherence_cpm: float,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    n_samples = round(length_m / dx_m) + 1
    n = np.fft.rfftfreq(n_samples, dx_m)
    g = np.zeros_like(n)
    g[1:] = gd_n0_m3 * (n[1:] / 0.1) ** -waviness
    gamma = np.sqrt(np.exp(-n / coherence_cpm))

    def draw():
        return (rng.normal(size=n.size) + 1j * rng.normal(size=n.size)) * np.sqrt(g * n[1] / 4)

    common, left, right = draw(), draw(), draw()
    pair = [gamma * common + np.sqrt(1 - gamma**2) * own for own in (left, right)]
    return tuple(np.fft.irfft(c, n_samples) * n_samples for c in pair)


def _write(name: str, header: list[str], dx_m: float, left: np.ndarray, right: np.ndarray) -> None:
    lines = [f"# {h}" for h in header] + ["x_m,left_mm,right_mm"]
    lines += [f"{k * dx_m:.2f},{1e3 * a:.3f},{1e3 * b:.3f}" for k, (a, b) in enumerate(zip(left, right))]
    (HERE / name).write_text("\n".join(lines) + "\n", encoding="utf-8")


def main() -> None:
    rng = np.random.default_rng(20261221)
    left, right = _track_pair(256e-6, 2.0, 200.0, 0.05, 0.05, rng)
    _write("iso_c_200m.csv", [
        "SYNTHETIC road profile (not measured): ISO 8608 class C, G_d(n0) = 256e-6 m^3 at n0 = 0.1 cycle/m, w = 2,",
        "Gaussian, by FFT; the tracks share their long waves (coherence^2 = exp(-n / 0.05 cycle/m)).",
        "200 m at 0.05 m spacing; elevations in mm to 1 um. Written by python -m busctrl.roads._make (seed 20261221).",
    ], 0.05, left, right)
    left, right = _track_pair(8e-6, 2.5, 300.0, 0.1, 0.05, rng)
    _write("city_street_300m.csv", [
        "SYNTHETIC road profile (not measured): a smooth city street, ISO 8608 class A,",
        "G_d(n0) = 8e-6 m^3 at n0 = 0.1 cycle/m, w = 2.5 (smooth asphalt: little short-wave roughness),",
        "Gaussian, by FFT; the tracks share their long waves (coherence^2 = exp(-n / 0.05 cycle/m)).",
        "300 m at 0.1 m spacing; elevations in mm to 1 um. Written by python -m busctrl.roads._make (seed 20261221).",
    ], 0.1, left, right)


if __name__ == "__main__":
    main()
