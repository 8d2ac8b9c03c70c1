"""Write the shipped example OpenCRG road again: ``python -m busctrl.roads._make_crg``.

``synthetic_street_hump.crg`` is **synthetic** (its comment block says so): 80 m at 0.1 m spacing of an
ISO 8608 class B road (waviness 2, ``G_d(n0) = 64e-6 m³``, 0.02-4 cycle/m, 2000 harmonics with seeded random
phases), the two tracks sharing 70 % of their variance, with a TRL circular hump (3.7 m, 75 mm) from 30 m on
both tracks; long sections at ``v = ±1 m`` (the paper's bus), OpenCRG text format LRFI (single precision).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from busctrl.road.crg import write_crg
from busctrl.road.events import Hump
from busctrl.road.measured import MeasuredProfile
from busctrl.road.profiles import harmonic_sum, iso8608_road, road_harmonics

__all__ = ["example_street", "main"]

SEED = 2027
COMMENTS = (
    "SYNTHETIC example road, not a measurement: 80 m of an ISO 8608 class B profile",
    "(band 0.02-4 cycle/m, tracks 70 % common), with a TRL circular hump 3.7 m long",
    "and 75 mm high from u = 30 m on both tracks; tracks at v = +-1 m.",
)


def example_street() -> MeasuredProfile:
    """The example's profile (double precision; the file holds it in single precision)."""
    dx, length = 0.1, 80.0
    x = np.arange(round(length / dx) + 1) * dx
    road = iso8608_road("B", 1.0, band_hz=(0.02, 4.0))  # at 1 m/s the band in Hz is the band in cycle/m
    n, amp = road_harmonics(road, 2000)
    phases = np.random.default_rng(SEED).uniform(0, 2 * np.pi, (3, n.size))
    common, own_left, own_right = (harmonic_sum((amp * np.exp(1j * p))[None, :], n, x)[0] for p in phases)
    hump = Hump(shape="circular", length=3.7, height=0.075, at=30.0).elevation(x)
    left = np.sqrt(0.7) * common + np.sqrt(0.3) * own_left + hump
    right = np.sqrt(0.7) * common + np.sqrt(0.3) * own_right + hump
    return MeasuredProfile(dx, left, right, source="synthetic city street")


def main() -> None:
    write_crg(example_street(), Path(__file__).with_name("synthetic_street_hump.crg"), fmt="LRFI", comments=COMMENTS)


if __name__ == "__main__":
    main()
