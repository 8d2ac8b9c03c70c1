"""Second-order matrices M, C, K of the bus, assembled directly from the geometry.

This is the independent check on :func:`busctrl.build_bus`: it never touches the
blocks or :func:`control.interconnect`. Every spring-damper whose deflection is
``vᵀq − r`` (``r`` the road, for a tyre) adds ``k·v·vᵀ`` to K and ``c·v·vᵀ`` to C and
``k·v`` (``c·v``) to the road input matrices, so that

.. math::

    M \\ddot q + C \\dot q + K q = K_r\\, r + C_r\\, \\dot r + F_u\\, u

with ``r`` the four wheel road displacements (``fl, fr, rl, rr``) and ``u`` the three
seat actuator forces. The degrees of freedom are ordered as in the paper
(``MODEL.md``): ``z_driver, z_p1, z_p2, z_body, roll_body, pitch_body, z_front_axle,
roll_front_axle, z_rear_axle, roll_rear_axle``, then the absorbers in seat order.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import control as ct
import numpy as np

from busctrl.parameters import SEAT_NAMES, Absorber, BusParameters, check_absorbers

__all__ = ["SecondOrderModel", "assemble", "PAPER_DOFS"]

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
    road_stiffness, road_damping : ndarray, shape (n, 4)
        ``K_r`` and ``C_r``: generalised force per metre and per m/s of road under
        wheels ``fl, fr, rl, rr``.
    force_input : ndarray, shape (n, 3)
        ``F_u``: generalised force per newton of seat actuator force (driver, p1, p2).
    """

    dofs: tuple[str, ...]
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    road_stiffness: np.ndarray
    road_damping: np.ndarray
    force_input: np.ndarray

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
        wheels = ("fl", "fr", "rl", "rr")
        inputs = ([f"road_{w}" for w in wheels] + [f"road_rate_{w}" for w in wheels]
                  + [f"force_{s}" for s in SEAT_NAMES])
        outputs = [*self.dofs] + [f"{d}_rate" for d in self.dofs] + [f"{d}_acc" for d in self.dofs]
        return ct.ss(a_mat, b_mat, c_mat, d_mat, inputs=inputs, outputs=outputs,
                     states=[*self.dofs] + [f"{d}_rate" for d in self.dofs], name="bus_mck")


def assemble(
    params: BusParameters | None = None,
    absorbers: Mapping[str, Absorber] | None = None,
    *,
    suspension_damping: bool = True,
) -> SecondOrderModel:
    """Assemble M, C, K and the input matrices from the geometry.

    Parameters are as for :func:`busctrl.build_bus`.

    Examples
    --------
    >>> import numpy as np, scipy.linalg
    >>> from busctrl.matrices import assemble
    >>> m = assemble()
    >>> omega = np.sqrt(scipy.linalg.eigh(m.stiffness, m.mass, eigvals_only=True))
    >>> np.round(omega, 1)  # the paper's Table 4, in rad/s
    array([ 6.4,  6.9,  7.9, 10.2, 21.2, 21.3, 56.2, 59.7, 78.8, 85.4])
    """
    p = BusParameters() if params is None else params
    absorbers = check_absorbers(absorbers)
    dofs = PAPER_DOFS + tuple(f"z_absorber_{s}" for s in absorbers)
    n = len(dofs)
    idx = {d: i for i, d in enumerate(dofs)}
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    K_r, C_r, F_u = np.zeros((n, 4)), np.zeros((n, 4)), np.zeros((n, 3))

    def row(**coeffs: float) -> np.ndarray:
        v = np.zeros(n)
        for dof, c in coeffs.items():
            v[idx[dof]] += c
        return v

    def body_point(x: float, y: float) -> np.ndarray:  # z + y·φ − x·θ
        return row(z_body=1.0, roll_body=y, pitch_body=-x)

    def element(v: np.ndarray, k: float, c: float) -> None:
        K[:] += k * np.outer(v, v)
        C[:] += c * np.outer(v, v)

    for dof, inertia in (("z_body", p.body_mass), ("roll_body", p.body_roll_inertia),
                         ("pitch_body", p.body_pitch_inertia), ("z_front_axle", p.front_axle_mass),
                         ("roll_front_axle", p.front_axle_roll_inertia), ("z_rear_axle", p.rear_axle_mass),
                         ("roll_rear_axle", p.rear_axle_roll_inertia)):
        M[idx[dof], idx[dof]] = inertia

    for j, seat in enumerate(SEAT_NAMES):
        s = p.seat(seat)
        M[idx[f"z_{seat}"], idx[f"z_{seat}"]] = s.mass
        base = body_point(s.x, s.y)
        element(row(**{f"z_{seat}": 1.0}) - base, s.stiffness, s.damping)
        F_u[:, j] = row(**{f"z_{seat}": 1.0}) - base  # up on the seat, down on the body
        if seat in absorbers:
            ab = absorbers[seat]
            M[idx[f"z_absorber_{seat}"], idx[f"z_absorber_{seat}"]] = ab.mass
            element(row(**{f"z_absorber_{seat}": 1.0, f"z_{seat}": -1.0}), ab.stiffness, ab.damping)

    for axle, x, e, f, k_s, c_s, k_t, c_t, wheels in (
        ("front", p.front_axle_distance, p.front_suspension_half_track, p.front_tyre_half_track,
         p.front_suspension_stiffness, p.front_suspension_damping, p.front_tyre_stiffness,
         p.front_tyre_damping, (0, 1)),
        ("rear", -p.rear_axle_distance, p.rear_suspension_half_track, p.rear_tyre_half_track,
         p.rear_suspension_stiffness, p.rear_suspension_damping, p.rear_tyre_stiffness,
         p.rear_tyre_damping, (2, 3)),
    ):
        c_s = c_s if suspension_damping else 0.0
        for side, wheel in zip((1.0, -1.0), wheels):
            axle_susp = row(**{f"z_{axle}_axle": 1.0, f"roll_{axle}_axle": side * e})
            element(body_point(x, side * e) - axle_susp, k_s, c_s)
            axle_tyre = row(**{f"z_{axle}_axle": 1.0, f"roll_{axle}_axle": side * f})
            element(axle_tyre, k_t, c_t)  # deflection = vᵀq − r
            K_r[:, wheel] = k_t * axle_tyre
            C_r[:, wheel] = c_t * axle_tyre

    return SecondOrderModel(dofs, M, C, K, K_r, C_r, F_u)
