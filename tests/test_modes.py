"""Natural frequencies and modes: the paper's Table 4 (in rad/s) and the 13-DOF model."""

from __future__ import annotations

import numpy as np
import pytest

from busctrl import PAPER_ABSORBERS, Bus, modal_analysis
from busctrl.analysis.modes import PAPER_TABLE4_RAD_S


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


def test_table4_to_the_printed_digit_in_rad_s():
    modes = modal_analysis()
    # Table 4 prints one decimal: round half to even is irrelevant here (no .x5 ties).
    assert tuple(np.round(modes.omega_rad_s, 1)) == PAPER_TABLE4_RAD_S
    np.testing.assert_allclose(modes.f_hz, modes.omega_rad_s / (2 * np.pi), rtol=1e-15)


def test_13dof_has_13_modes_and_keeps_the_axle_modes():
    base = modal_analysis()
    modes = modal_analysis(Bus(absorbers=PAPER_ABSORBERS))
    assert modes.omega_rad_s.size == 13 and len(modes.dofs) == 13
    # The axle modes (56-86 rad/s) are far from the ~5-8 rad/s absorbers: unchanged to 0.1%.
    np.testing.assert_allclose(modes.omega_rad_s[-4:], base.omega_rad_s[-4:], rtol=1e-3)
    assert set(modes.dominant_dof) >= {"driver absorber", "p1 absorber", "p2 absorber"}


def test_dominant_dofs_are_physical():
    names = modal_analysis().dominant_dof
    assert names[:6] == ["body pitch", "body roll", "body heave", "driver seat", "p1 seat", "p2 seat"]
    assert names[6:] == ["front axle heave", "rear axle heave", "front axle roll", "rear axle roll"]


def test_mode_shapes_are_mass_normalised_and_energy_fractions_sum_to_one():
    modes = modal_analysis(Bus(absorbers=PAPER_ABSORBERS))
    from busctrl import assemble

    m = assemble(absorbers=PAPER_ABSORBERS)
    np.testing.assert_allclose(modes.shapes.T @ m.mass @ modes.shapes, np.eye(13), atol=1e-12)
    np.testing.assert_allclose(modes.shapes.T @ m.stiffness @ modes.shapes, np.diag(modes.omega_rad_s**2),
                               rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(modes.energy_fraction.sum(axis=0), 1.0, rtol=1e-14)


@pytest.mark.parametrize("damped", [True, False])
def test_damped_poles_match_the_interconnected_system(damped):
    modes = modal_analysis(_model(Bus(), damped))
    poles = np.sort_complex(_model(Bus(), damped).system.poles())
    np.testing.assert_allclose(np.sort_complex(modes.poles), poles, rtol=1e-9)
    assert np.all(modes.poles.real < 0)  # stable
    assert np.all((modes.damping_ratio > 0) & (modes.damping_ratio < 1.0 + 1e-12))


def test_undamped_model_poles_approach_natural_frequencies():
    """With only seat and tyre damping left, each pole sits close to an undamped frequency."""
    modes = modal_analysis(Bus().undamped())
    wd = np.sort(np.unique(np.round(modes.damped_frequency_rad_s, 6)))
    # Body modes and passenger seats are lightly damped (ζ < 0.1), so |Im λ| is within 1% of ω_n.
    # (The driver's seat, ζ = 750 / (2·sqrt(10⁴·100)) = 0.375, is not.)
    for w in modes.omega_rad_s[[0, 1, 2, 4, 5]]:
        assert np.min(np.abs(wd - w)) / w < 0.01
