"""Natural frequencies, mode shapes and damped poles of the bus.

Undamped modes solve the symmetric generalised eigenproblem ``K φ = ω² M φ`` of
:func:`busctrl.model.matrices.assemble` (mass-normalised, ``φᵀ M φ = 1``). Each mode is named
after its *dominant degree of freedom*, the coordinate holding the largest share of
the mode's kinetic energy ``m_i φ_i²``: unlike the largest displacement, that compares
heave (m) and rotation (rad) fairly.

Damped poles are the eigenvalues of the state-space model, with their damping ratios
``ζ = −Re λ / |λ|``.

Note the units: the paper's Table 4 prints its natural frequencies as "Hz"; they are
in rad/s (see *Reproducing the paper* in the documentation). :data:`PAPER_TABLE4_RAD_S` holds them as printed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from busctrl.model.bus import BusLike, as_bus
from busctrl.model.layout import dof_label
from busctrl.plain import plain

__all__ = ["ModalAnalysis", "modal_analysis", "PAPER_TABLE4_RAD_S"]

#: Table 4 of the paper, as printed (labelled Hz there, but in rad/s).
PAPER_TABLE4_RAD_S: tuple[float, ...] = (6.4, 6.9, 7.9, 10.2, 21.2, 21.3, 56.2, 59.7, 78.8, 85.4)


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes of one bus configuration.

    Attributes
    ----------
    dofs : tuple of str, length n
        Coordinate names (the order of :func:`busctrl.model.matrices.assemble`).
    omega_rad_s : ndarray, shape (n,)
        Undamped natural frequencies, ascending [rad/s].
    shapes : ndarray, shape (n, n)
        Mass-normalised mode shapes, one per column [m or rad per √(kg)].
    energy_fraction : ndarray, shape (n, n)
        Share of each coordinate (row) in each mode's kinetic energy (column); columns
        sum to 1.
    poles : ndarray of complex, shape (2n,)
        Poles of the damped state-space model [rad/s], sorted by ``|λ|``.
    """

    dofs: tuple[str, ...]
    omega_rad_s: np.ndarray
    shapes: np.ndarray
    energy_fraction: np.ndarray
    poles: np.ndarray

    @property
    def f_hz(self) -> np.ndarray:
        """Undamped natural frequencies [Hz]."""
        return self.omega_rad_s / (2 * np.pi)

    @property
    def dominant_dof(self) -> list[str]:
        """Readable name of each mode's dominant coordinate (e.g. ``"body pitch"``)."""
        return [dof_label(self.dofs[i]) for i in np.argmax(self.energy_fraction, axis=0)]

    @property
    def damping_ratio(self) -> np.ndarray:
        """Damping ratio of each pole, ``−Re λ / |λ|``."""
        return -self.poles.real / np.abs(self.poles)

    @property
    def damped_frequency_rad_s(self) -> np.ndarray:
        """Damped natural frequency ``|Im λ|`` of each pole [rad/s]."""
        return np.abs(self.poles.imag)

    def as_json(self) -> dict[str, Any]:
        """The modes in plain JSON types.

        ``{"omega_rad_s", "f_hz", "modes": [{"omega_rad_s", "f_hz", "dominant_dof"}, ...] (what
        ``busctrl modes --json`` prints), "dofs", "energy_fraction" (rows: coordinates, columns:
        modes), "shapes" (likewise, mass-normalised), "poles": {"real", "imag"} [rad/s],
        "damping_ratio"}``.
        """
        return plain({
            "omega_rad_s": self.omega_rad_s, "f_hz": self.f_hz,
            "modes": [{"omega_rad_s": w, "f_hz": f, "dominant_dof": d}
                      for w, f, d in zip(self.omega_rad_s, self.f_hz, self.dominant_dof)],
            "dofs": self.dofs, "energy_fraction": self.energy_fraction, "shapes": self.shapes,
            "poles": {"real": self.poles.real, "imag": self.poles.imag}, "damping_ratio": self.damping_ratio,
        })

    def to_frame(self) -> Any:
        """The undamped modes as a :class:`pandas.DataFrame`, one row per mode.

        Columns ``mode`` (1, 2, ... in ascending frequency), ``omega_rad_s``, ``f_hz``,
        ``dominant_dof`` (readable) and one column per coordinate with its share of the
        mode's kinetic energy [-] (the rows sum to 1).
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        frame = pd.DataFrame({"mode": np.arange(1, self.omega_rad_s.size + 1), "omega_rad_s": self.omega_rad_s,
                              "f_hz": self.f_hz, "dominant_dof": self.dominant_dof})
        energy = pd.DataFrame(self.energy_fraction.T, columns=[f"energy_{d}" for d in self.dofs])
        return pd.concat([frame, energy], axis=1)

    def table(self) -> str:
        """A plain-text table of the undamped modes."""
        lines = [f"{'mode':>4}  {'omega [rad/s]':>13}  {'f [Hz]':>8}  dominant degree of freedom"]
        for i, (w, f, d) in enumerate(zip(self.omega_rad_s, self.f_hz, self.dominant_dof), start=1):
            lines.append(f"{i:>4}  {w:>13.2f}  {f:>8.3f}  {d}")
        return "\n".join(lines)


def modal_analysis(bus: BusLike = None) -> ModalAnalysis:
    """Undamped modes and damped poles of the bus.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus with its absorbers (:class:`~busctrl.Bus`); a vehicle is built into one,
        ``None`` is the paper's bus. Whether it is damped (:meth:`~busctrl.Bus.undamped`)
        affects only the poles; the undamped natural frequencies ignore all damping.

    Examples
    --------
    >>> from busctrl import Bus, PAPER_ABSORBERS, modal_analysis
    >>> m = modal_analysis()
    >>> [round(float(w), 1) for w in m.omega_rad_s[:3]]
    [6.4, 6.9, 7.9]
    >>> modal_analysis(Bus(absorbers=PAPER_ABSORBERS)).omega_rad_s.size
    13
    """
    model = as_bus(bus).matrices()
    omega2, shapes = scipy.linalg.eigh(model.stiffness, model.mass)
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    energy = np.diag(model.mass)[:, None] * shapes**2
    energy /= energy.sum(axis=0, keepdims=True)
    poles = np.linalg.eigvals(model.state_space().A)
    poles = poles[np.lexsort((poles.imag, np.abs(poles)))]
    return ModalAnalysis(model.dofs, omega, shapes, energy, poles)
