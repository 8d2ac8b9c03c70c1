"""A seat chain on a moving body point: occupant-seat mass, cushion and an optional absorber.

Design loops, the comfort map and the sweep all need what hangs on a seat's body point as
a function of frequency. An absorber on seat mass ``x_s`` obeys
``−ω² m_a x_a = −κ_a (x_a − x_s)`` with ``κ_a = k_a + jω c_a``, so ``x_a = T_a x_s``,
``T_a = κ_a / (κ_a − ω² m_a)``, and the force it puts on the seat is
``f = κ_a (x_a − x_s) = −Z_a x_s`` with

.. math::

    Z_a(ω) = \\frac{(k_a + jωc_a)(−ω² m_a)}{−ω² m_a + jωc_a + k_a}.

The seat mass obeys ``−ω² m_s x_s = −κ_s (x_s − x_b) − Z_a x_s`` (``κ_s = k_s + jω c_s``),
so ``x_s = T_s x_b`` with ``T_s = κ_s / (κ_s − ω² m_s + Z_a)``, and the cushion pushes
the body point up with ``κ_s (x_s − x_b) = −Z_s x_b``, ``Z_s = κ_s (1 − T_s)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from busctrl.model.absorber import Absorber
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle

__all__ = ["SeatElements", "seat_elements", "seat_chain"]


@dataclass(frozen=True)
class SeatElements:
    """What hangs on one seat-base point: occupant-seat mass, cushion and an optional absorber.

    Attributes
    ----------
    mass : float
        Seat plus occupant mass ``m_s`` [kg].
    stiffness, damping : float
        Cushion ``k_s`` [N/m] and ``c_s`` [N·s/m].
    absorber : Absorber or None
        Absorber hung under the seat mass.
    """

    mass: float
    stiffness: float
    damping: float
    absorber: Absorber | None = None


def seat_elements(vehicle: Vehicle | None = None,
                  absorbers: Mapping[str, Absorber] | None = None) -> dict[str, SeatElements]:
    """The :class:`SeatElements` of every seat of ``vehicle`` with ``absorbers`` (by seat name)."""
    v = as_vehicle(vehicle)
    absorbers = v.check_absorbers(absorbers)
    return {s.name: SeatElements(s.mass, s.stiffness, s.damping, absorbers.get(s.name)) for s in v.seats}


def seat_chain(omega: np.ndarray, chains: list[SeatElements]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Transmissibilities of seat chains on a moving base point (see the module notes).

    Parameters
    ----------
    omega : ndarray, shape (n,)
        Frequencies [rad/s].
    chains : list of SeatElements, length n_s

    Returns
    -------
    t_s : ndarray of complex, shape (n_s, n)
        Seat-mass displacement per unit base displacement, ``κ_s / (κ_s − ω² m_s + Z_a)``.
    t_a : ndarray of complex, shape (n_s, n)
        Absorber-mass displacement per unit seat-mass displacement (1 without an absorber).
    z_s : ndarray of complex, shape (n_s, n)
        The chain's driving-point dynamic stiffness on the base, ``κ_s (1 − T_s)`` [N/m].
    """
    jw, w2 = 1j * omega, omega**2
    col = np.array([[c.mass, c.stiffness, c.damping] for c in chains]).reshape(-1, 3)[:, :, None]
    kappa_s = col[:, 1] + jw * col[:, 2]  # (n_s, n)
    t_a = np.ones((len(chains), jw.size), dtype=complex)
    z_a = np.zeros((len(chains), jw.size), dtype=complex)
    fitted = [i for i, c in enumerate(chains) if c.absorber is not None]
    if fitted:
        ab = np.array([[chains[i].absorber.mass, chains[i].absorber.stiffness,  # type: ignore[union-attr]
                        chains[i].absorber.damping] for i in fitted])[:, :, None]  # type: ignore[union-attr]
        kappa_a = ab[:, 1] + jw * ab[:, 2]
        t_a[fitted] = kappa_a / (kappa_a - w2 * ab[:, 0])
        z_a[fitted] = -w2 * ab[:, 0] * t_a[fitted]  # = κ_a (−ω² m_a) / (κ_a − ω² m_a)
    t_s = kappa_s / (kappa_s - w2 * col[:, 0] + z_a)
    return t_s, t_a, kappa_s * (1.0 - t_s)
