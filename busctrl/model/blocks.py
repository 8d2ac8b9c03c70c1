"""The physical building blocks of the bus, each a python-control system.

Two kinds of block make up the whole vehicle:

* a **rigid body** (:func:`rigid_body`): masses and inertias, whose generalised
  coordinates ``q`` are its states. It accepts vertical forces at named attachment
  points and reports the vertical displacement, velocity and acceleration of each point.
  A point whose vertical displacement is ``v·q`` receives the generalised force ``v·f``
  (virtual work), so a force ``f`` at that point gives ``M q̈ = v f``. The bus body
  (heave, roll, pitch), each axle (heave, roll), each seat mass and each absorber mass
  is one such block.
* a massless **spring-damper** (:func:`spring_damper`): a static block that turns the
  motion of its two ends into the force it transmits,
  ``force = k·δ + c·δ̇`` with ``δ = z_top − z_bottom`` (extension positive). It pulls
  its top end down and its bottom end up with that force. Suspensions, tyres, seat
  cushions and absorber springs are such blocks.

All displacements are measured from static equilibrium, so gravity does not appear.

Signal conventions
------------------
A rigid body named ``body`` with points ``p`` has inputs ``f_<element>`` (one per
element attached to it) and outputs ``<dof>``, ``<dof>_rate`` for each degree of freedom
and ``z_<p>``, ``v_<p>``, ``a_<p>`` for each point. A spring-damper has inputs ``z_top``,
``v_top``, ``z_bottom``, ``v_bottom`` and outputs ``force``, ``deflection``,
``deflection_rate``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

__all__ = ["Attachment", "rigid_body", "spring_damper"]


@dataclass(frozen=True)
class Attachment:
    """A force entering a rigid body at one of its points.

    Attributes
    ----------
    signal : str
        Name of the block input carrying the force [N].
    point : str
        Name of the point where it acts.
    sign : float
        +1 if a positive signal pushes the point up, −1 if it pulls it down.
    """

    signal: str
    point: str
    sign: float


def rigid_body(
    name: str,
    dofs: Sequence[str],
    inertia: Sequence[float],
    points: Mapping[str, Sequence[float]],
    attachments: Sequence[Attachment],
) -> ct.StateSpace:
    """A rigid body (or point mass) moving in the vertical directions ``dofs``.

    Parameters
    ----------
    name : str
        System name, used in interconnection strings (``"body.z_seat_driver"``).
    dofs : sequence of str, length n
        Names of the generalised coordinates, e.g. ``("z_body", "roll_body",
        "pitch_body")``. Units: m for heave, rad for rotations.
    inertia : sequence of float, length n
        Mass [kg] or moment of inertia [kg·m²] belonging to each coordinate.
    points : mapping of str to sequence of float (length n)
        Kinematic row ``v`` of each attachment point: its vertical displacement is
        ``v·q`` [m]. For the bus body ``v = (1, y, −x)``.
    attachments : sequence of Attachment
        The forces acting on the body.

    Returns
    -------
    control.StateSpace
        States ``q`` then ``q̇`` (named ``<dof>`` and ``<dof>_rate``); inputs the
        attachment signals [N]; outputs ``<dof>``, ``<dof>_rate``, and ``z_<point>`` [m],
        ``v_<point>`` [m/s], ``a_<point>`` [m/s²] for each point.
    """
    n = len(dofs)
    m_inv = np.diag(1.0 / np.asarray(inertia, dtype=float))
    point_names = list(points)
    kin = np.array([points[p] for p in point_names], dtype=float).reshape(len(point_names), n)
    # Generalised force of each input: column j is sign_j · v_(point of j).
    gen_force = np.array([a.sign * np.asarray(points[a.point], float) for a in attachments]).reshape(-1, n).T
    zero, eye = np.zeros((n, n)), np.eye(n)
    a_mat = np.block([[zero, eye], [zero, zero]])
    b_mat = np.vstack([np.zeros((n, len(attachments))), m_inv @ gen_force])
    # q, q̇, point displacement, point velocity, point acceleration (= v M⁻¹ Σ f).
    c_mat = np.vstack([np.hstack([eye, zero]), np.hstack([zero, eye]),
                       np.hstack([kin, 0 * kin]), np.hstack([0 * kin, kin]),
                       np.zeros((len(point_names), 2 * n))])
    d_mat = np.vstack([np.zeros((2 * n + 2 * len(point_names), len(attachments))),
                       kin @ m_inv @ gen_force])
    outputs = ([*dofs] + [f"{d}_rate" for d in dofs] + [f"z_{p}" for p in point_names]
               + [f"v_{p}" for p in point_names] + [f"a_{p}" for p in point_names])
    return ct.ss(a_mat, b_mat, c_mat, d_mat, name=name,
                 inputs=[a.signal for a in attachments], outputs=outputs,
                 states=[*dofs] + [f"{d}_rate" for d in dofs])


def spring_damper(name: str, stiffness: float, damping: float) -> ct.StateSpace:
    """A massless linear spring [N/m] and viscous damper [N·s/m] in parallel.

    Returns
    -------
    control.StateSpace
        Static (no states). Inputs ``z_top``, ``v_top``, ``z_bottom``, ``v_bottom``
        [m, m/s]; outputs ``force = k·δ + c·δ̇`` [N], ``deflection = δ`` [m] and
        ``deflection_rate = δ̇`` [m/s] with ``δ = z_top − z_bottom``.
    """
    k, c = float(stiffness), float(damping)
    d_mat = np.array([[k, c, -k, -c], [1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, -1.0]])
    return ct.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((3, 0)), d_mat, dt=0, name=name,
                 inputs=["z_top", "v_top", "z_bottom", "v_bottom"],
                 outputs=["force", "deflection", "deflection_rate"])
