"""Second-order matrices M, C, K of a vehicle, assembled directly from its geometry.

This is the independent check on :func:`busctrl.build_bus`: it never touches the
blocks or :func:`control.interconnect`. Every spring-damper whose deflection is
``vᵀq − r`` (``r`` the road, for a tyre) adds ``k·v·vᵀ`` to K and ``c·v·vᵀ`` to C and
``k·v`` (``c·v``) to the road input matrices, so that

.. math::

    M \\ddot q + C \\dot q + K q = K_r\\, r + C_r\\, \\dot r + F_u\\, u

with ``r`` the road displacement under every wheel (:attr:`busctrl.Vehicle.wheels`) and
``u`` the seat actuator forces. The degrees of freedom are ordered seats, body (heave,
roll, pitch), axles (heave, roll each), then the absorbers in seat order; for the paper's
bus that is the paper's order, :data:`PAPER_DOFS`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np
import scipy.linalg

from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.layout import bus_parts, refuses_suspension_damping
from busctrl.model.vehicle import Vehicle

__all__ = ["SecondOrderModel", "assemble", "check_conditioning", "PAPER_DOFS"]

#: The paper's 10 degrees of freedom, in its order.
PAPER_DOFS: tuple[str, ...] = (
    "z_driver", "z_p1", "z_p2", "z_body", "roll_body", "pitch_body",
    "z_front_axle", "roll_front_axle", "z_rear_axle", "roll_rear_axle",
)


@dataclass(frozen=True)
class SecondOrderModel:
    """``M q̈ + C q̇ + K q = K_r r + C_r ṙ + F_u u`` for one bus configuration.

    Attributes
    ----------
    dofs : tuple of str, length n
        Names of the coordinates ``q`` (m or rad).
    mass, damping, stiffness : ndarray, shape (n, n)
        M [kg, kg·m²], C [N·s/m ...], K [N/m ...]; symmetric.
    road_stiffness, road_damping : ndarray, shape (n, n_wheels)
        ``K_r`` and ``C_r``: generalised force per metre and per m/s of road under each
        wheel, in the order of ``wheels``.
    force_input : ndarray, shape (n, n_seats)
        ``F_u``: generalised force per newton of seat actuator force, in the order of
        ``seats``.
    wheels, seats : tuple of str
        Wheel and seat names.
    """

    dofs: tuple[str, ...]
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    road_stiffness: np.ndarray
    road_damping: np.ndarray
    force_input: np.ndarray
    wheels: tuple[str, ...] = ()
    seats: tuple[str, ...] = ()

    def index(self, dof: str) -> int:
        """Position of coordinate ``dof`` in ``q``."""
        return self.dofs.index(dof)

    def state_space(self) -> ct.StateSpace:
        """First-order form with states ``[q, q̇]`` and the same inputs as ``build_bus``.

        Outputs are the coordinates ``q`` (named as ``dofs``), their rates
        (``<dof>_rate``) and accelerations (``<dof>_acc``).
        """
        n = len(self.dofs)
        m_inv = np.linalg.inv(self.mass)
        a_mat = np.block([[np.zeros((n, n)), np.eye(n)], [-m_inv @ self.stiffness, -m_inv @ self.damping]])
        b_q = m_inv @ np.hstack([self.road_stiffness, self.road_damping, self.force_input])
        b_mat = np.vstack([np.zeros_like(b_q), b_q])
        c_mat = np.vstack([np.eye(2 * n), a_mat[n:]])
        d_mat = np.vstack([np.zeros((2 * n, b_q.shape[1])), b_q])
        inputs = ([f"road_{w}" for w in self.wheels] + [f"road_rate_{w}" for w in self.wheels]
                  + [f"force_{s}" for s in self.seats])
        outputs = [*self.dofs] + [f"{d}_rate" for d in self.dofs] + [f"{d}_acc" for d in self.dofs]
        return ct.ss(a_mat, b_mat, c_mat, d_mat, inputs=inputs, outputs=outputs,
                     states=[*self.dofs] + [f"{d}_rate" for d in self.dofs], name="bus_mck")


@refuses_suspension_damping
def assemble(vehicle: Any = None, absorbers: Mapping[str, Absorber] | None = None) -> SecondOrderModel:
    """Assemble M, C, K and the input matrices from the geometry.

    Parameters
    ----------
    vehicle : Bus, Vehicle, BusParameters, file or example name, optional
        A :class:`~busctrl.Bus` (its absorbers, and zero suspension damping if it is
        :meth:`~busctrl.Bus.undamped`: ``Bus(...).undamped().matrices()`` is the paper's
        "undamped model"), or a vehicle; the paper's bus by default.
    absorbers : mapping of seat name to Absorber, optional
        Only with a vehicle (as for :func:`busctrl.build_bus`).

    Raises
    ------
    ParameterError
        If ``absorbers`` are given with a :class:`~busctrl.Bus`, or the matrices are hopelessly
        conditioned (:func:`check_conditioning`).

    Examples
    --------
    >>> import numpy as np, scipy.linalg
    >>> from busctrl.model.matrices import assemble
    >>> m = assemble()
    >>> omega = np.sqrt(scipy.linalg.eigh(m.stiffness, m.mass, eigvals_only=True))
    >>> np.round(omega, 1)  # the paper's Table 4, in rad/s
    array([ 6.4,  6.9,  7.9, 10.2, 21.2, 21.3, 56.2, 59.7, 78.8, 85.4])
    """
    return _assemble(*bus_parts(vehicle, absorbers))


def _assemble(v: Vehicle, absorbers: Mapping[str, Absorber], suspension_damping: bool) -> SecondOrderModel:
    """:func:`assemble` of checked parts; ``suspension_damping=False`` zeroes every suspension damper."""
    absorbers = v.check_absorbers(absorbers)
    dofs = (*(f"z_{s}" for s in v.seat_names), "z_body", "roll_body", "pitch_body",
            *(d for a in v.axle_names for d in (f"z_{a}_axle", f"roll_{a}_axle")),
            *(f"z_absorber_{s}" for s in absorbers))
    n = len(dofs)
    idx = {d: i for i, d in enumerate(dofs)}
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    n_w = 2 * len(v.axles)
    K_r, C_r, F_u = np.zeros((n, n_w)), np.zeros((n, n_w)), np.zeros((n, len(v.seats)))

    def row(**coeffs: float) -> np.ndarray:
        r = np.zeros(n)
        for dof, c in coeffs.items():
            r[idx[dof]] += c
        return r

    def body_point(x: float, y: float) -> np.ndarray:  # z + y·φ − x·θ
        return row(z_body=1.0, roll_body=y, pitch_body=-x)

    def element(r: np.ndarray, k: float, c: float) -> None:
        with np.errstate(over="ignore", invalid="ignore"):  # overflow is refused by check_conditioning
            K[:] += k * np.outer(r, r)
            C[:] += c * np.outer(r, r)

    for dof, inertia in (("z_body", v.body.mass), ("roll_body", v.body.roll_inertia),
                         ("pitch_body", v.body.pitch_inertia)):
        M[idx[dof], idx[dof]] = inertia

    for j, s in enumerate(v.seats):
        M[idx[f"z_{s.name}"], idx[f"z_{s.name}"]] = s.mass
        relative = row(**{f"z_{s.name}": 1.0}) - body_point(s.x, s.y)
        element(relative, s.stiffness, s.damping)
        F_u[:, j] = relative  # up on the seat, down on the body
        if s.name in absorbers:
            ab = absorbers[s.name]
            M[idx[f"z_absorber_{s.name}"], idx[f"z_absorber_{s.name}"]] = ab.mass
            element(row(**{f"z_absorber_{s.name}": 1.0, f"z_{s.name}": -1.0}), ab.stiffness, ab.damping)

    for i, axle in enumerate(v.axles):
        z, phi = f"z_{axle.name}_axle", f"roll_{axle.name}_axle"
        M[idx[z], idx[z]] = axle.mass
        M[idx[phi], idx[phi]] = axle.roll_inertia
        c_s = axle.suspension_damping if suspension_damping else 0.0
        for side, wheel in ((1.0, 2 * i), (-1.0, 2 * i + 1)):
            e, f = side * axle.suspension_half_track, side * axle.tyre_half_track
            element(body_point(axle.x, e) - row(**{z: 1.0, phi: e}), axle.suspension_stiffness, c_s)
            tyre = row(**{z: 1.0, phi: f})
            element(tyre, axle.tyre_stiffness, axle.tyre_damping)  # deflection = vᵀq − r
            K_r[:, wheel] = axle.tyre_stiffness * tyre
            C_r[:, wheel] = axle.tyre_damping * tyre

    model = SecondOrderModel(dofs, M, C, K, K_r, C_r, F_u, v.wheel_names, v.seat_names)
    check_conditioning(model, v.name)
    return model


#: Largest ratio of the largest to the smallest eigenvalue of the mass matrix accepted.
MAX_MASS_CONDITION: float = 1e12
#: Largest ratio of the highest to the lowest undamped natural frequency accepted.
MAX_FREQUENCY_RATIO: float = 1e5


def check_conditioning(model: SecondOrderModel, name: str = "vehicle") -> None:
    """Refuse a model whose matrices make every answer numerically meaningless.

    In double precision (16 digits) a response mixes terms of the sizes of ``M``'s and
    ``K``'s eigenvalues; when masses and inertias span more than
    :data:`MAX_MASS_CONDITION` (12 orders of magnitude, e.g. a body of 1e-300 kg) or the
    natural frequencies more than :data:`MAX_FREQUENCY_RATIO` (eigenvalues 10 orders,
    e.g. a tyre of 1e-9 N/m), the results keep too few correct digits to mean anything
    (a static amplitude of 0.0235 m instead of the road's 0.02 m). Such values are almost
    always a unit mistake.

    Raises
    ------
    ParameterError
        Naming the vehicle, the span found and the limit.
    """
    mats = {"mass": model.mass, "stiffness": model.stiffness, "damping": model.damping,
            "road stiffness": model.road_stiffness, "road damping": model.road_damping}
    for what, mat in mats.items():
        if not np.all(np.isfinite(mat)):
            raise ParameterError(f"vehicle {name!r}: its {what} matrix is not finite (a position or parameter is "
                                 "too large, e.g. a seat 1e200 m from the centre of gravity); check the units")
    m_eig = np.linalg.eigvalsh(model.mass)
    if not m_eig[0] > 0 or m_eig[-1] / m_eig[0] > MAX_MASS_CONDITION:
        span = m_eig[-1] / m_eig[0] if m_eig[0] > 0 else np.inf
        raise ParameterError(f"vehicle {name!r}: its masses and inertias span a factor {span:.3g} (more than "
                             f"{MAX_MASS_CONDITION:.0e}), too badly conditioned for meaningful answers in double "
                             "precision; check the units of the masses and inertias")
    lam = scipy.linalg.eigh(model.stiffness, model.mass, eigvals_only=True)
    low, high = np.sqrt(max(lam[0], 0.0)), np.sqrt(max(lam[-1], 0.0))
    if not (low > 0 and high / low <= MAX_FREQUENCY_RATIO):
        raise ParameterError(f"vehicle {name!r}: its natural frequencies span {low:.3g} to {high:.3g} rad/s (a ratio "
                             f"above {MAX_FREQUENCY_RATIO:.0e}), too badly conditioned for meaningful answers in "
                             "double precision; check the units of the stiffnesses and masses (e.g. a tyre "
                             "stiffness of 1e-9 N/m)")
