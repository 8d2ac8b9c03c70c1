"""A robust seat controller: one design for several occupant masses at once (multi-model).

What was chosen and why: a seat-local active controller
``force = −(c_sky·v + c_rel·travel_rate + k_rel·travel)`` (the seat's absolute velocity and its
travel, both measured at the seat: no road preview, no model of the rest of the bus in the
controller), whose three gains minimise the *worst* over a set of models, the occupant's mass
at several values of its range, of the LQR's quadratic cost
(:class:`~busctrl.controllers.lqr.LQRWeights`: Wk-weighted acceleration, travel and force, each
normalised). The worst of the models is minimised by Nelder–Mead (:func:`scipy.optimize.minimize`)
on the covariance of each model (:func:`control.lyap`, the road's full spectrum, the design
model's low Padé order: design only). D–K iteration was not used: no maintained Python package
offers μ-synthesis (python-control has H∞ synthesis but no D–K), and a three-gain controller
designed multi-model is what a seat supplier can tune and certify. The nominal design of the same
structure (one model, the nominal occupant) is returned beside it, so that the worst cases of both
can be compared over the range (:func:`busctrl.controllers.uncertainty.worst_case`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.optimize

from busctrl.analysis.covariance import road_driven_system
from busctrl.controllers.devices import SeatDevice, seat_port_bus
from busctrl.controllers.lqr import LQRWeights
from busctrl.controllers.plants import _reported
from busctrl.controllers.uncertainty import UncertainParameter
from busctrl.errors import ParameterError
from busctrl.model.vehicle import Vehicle

__all__ = ["RobustSeatDesign", "robust_seat_design", "seat_feedback"]

#: Measured seat signals of the controller, and the scale of each gain in the optimisation.
_SIGNALS = ("v", "travel_rate", "travel")
_SCALE = np.array([1e3, 1e3, 1e4])  # N·s/m, N·s/m, N/m
#: Padé order of the design models (the seat-local controller does not use the rear road).
DESIGN_PADE_ORDER = 6


def seat_feedback(gains: Sequence[float], *, label: str = "") -> SeatDevice:
    """The device ``force = −(c_sky·v + c_rel·travel_rate + k_rel·travel)`` with ``gains = (c_sky, c_rel, k_rel)``
    [N·s/m, N·s/m, N/m]."""
    g = -np.asarray(gains, float).reshape(1, 3)
    sys = ct.ss(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((1, 0)), g, inputs=list(_SIGNALS), outputs=["force"],
                name="seat_feedback")
    return SeatDevice(sys, label=label or "seat feedback (c_sky={:.0f}, c_rel={:.0f}, k_rel={:.0f})".format(*gains))


@dataclass(frozen=True)
class RobustSeatDesign:
    """A multi-model seat design and the nominal design of the same structure.

    Attributes
    ----------
    seat : str
    gains, nominal_gains : ndarray, shape (3,)
        ``(c_sky, c_rel, k_rel)`` [N·s/m, N·s/m, N/m] of the robust and of the nominal design.
    model_values : tuple of float
        The uncertain parameter's values of the design models.
    cost, nominal_cost : ndarray
        The LQR cost of each design model under the robust and the nominal gains (the robust design
        minimises the largest).
    parameter : UncertainParameter
    """

    seat: str
    gains: np.ndarray
    nominal_gains: np.ndarray
    model_values: tuple[float, ...]
    cost: np.ndarray
    nominal_cost: np.ndarray
    parameter: UncertainParameter

    def device(self) -> SeatDevice:
        """The robust controller as a seat device."""
        return seat_feedback(self.gains, label="robust seat feedback (multi-model)")

    def nominal_device(self) -> SeatDevice:
        """The nominal design of the same structure."""
        return seat_feedback(self.nominal_gains, label="nominal seat feedback")


def _model_matrices(vehicle: Vehicle, seat: str, road: object, weights: LQRWeights):
    """``(A, B_w, B_f, C_m, C_z, D_z)`` of one design model; ``z`` the normalised cost outputs."""
    bus = _reported(seat_port_bus(vehicle), [seat], vehicle)
    m = road_driven_system(bus, road, vehicle=vehicle, pade_order=DESIGN_PADE_ORDER)
    out, inp = list(m.output_labels), list(m.input_labels)
    A, B, C, D = (np.asarray(x, float) for x in (m.A, m.B, m.C, m.D))
    iw = [inp.index("noise_left"), inp.index("noise_right")]
    jf = inp.index(f"force_{seat}")
    im = [out.index(f"{s}_{seat}") for s in _SIGNALS]
    if np.any(D[im, jf]):
        raise ParameterError(f"seat {seat!r}: the measured signals have a force feedthrough")
    w = np.sqrt([weights.weighted_acceleration, weights.travel / weights.travel_ref_m ** 2])
    iz = [out.index(f"aw_{seat}"), out.index(f"travel_{seat}")]
    return A, B[:, iw], B[:, jf:jf + 1], C[im], w[:, None] * C[iz], w[:, None] * D[iz, jf:jf + 1]


def _cost(gains: np.ndarray, mats, force_weight: float) -> float:
    """LQR cost ``E[z_aw² + z_travel² + r·force²]`` of one model under ``gains``; ``inf`` if unstable."""
    A, Bw, Bf, Cm, Cz, Dz = mats
    K = -gains.reshape(1, 3)
    Acl = A + Bf @ K @ Cm
    if np.max(np.linalg.eigvals(Acl).real) >= -1e-9:
        return np.inf
    X = ct.lyap(Acl, Bw @ Bw.T)
    Czc = Cz + Dz @ K @ Cm
    Kc = K @ Cm
    return float(np.trace(Czc @ X @ Czc.T) + force_weight * float((Kc @ X @ Kc.T)[0, 0]))


def robust_seat_design(seat: str, parameter: UncertainParameter, *, vehicle: Vehicle, road: object,
                       n_models: int = 3, weights: LQRWeights | None = None,
                       start: Sequence[float] = (1500.0, 0.0, 0.0)) -> RobustSeatDesign:
    """Design the seat feedback for ``n_models`` values of ``parameter`` at once, and nominally.

    Parameters
    ----------
    seat : str
    parameter : UncertainParameter
        E.g. :func:`~busctrl.controllers.uncertainty.parse_range` of ``"seats.p1.mass=50:120"``.
    vehicle : Vehicle
        The nominal vehicle.
    road : road object
    n_models : int
        Design models, evenly spaced over the range (ends included), at least 2.
    weights : LQRWeights, optional
        The cost (the comparison's LQR weights by default).
    start : (float, float, float)
        Starting gains [N·s/m, N·s/m, N/m] (a sky damper).

    Returns
    -------
    RobustSeatDesign
    """
    if not (isinstance(n_models, int) and n_models >= 2):
        raise ParameterError(f"n_models = {n_models!r}: need a whole number >= 2")
    w = LQRWeights() if weights is None else weights
    r = w.force / w.force_ref_N ** 2
    values = tuple(float(x) for x in np.linspace(parameter.low, parameter.high, n_models))
    models = [_model_matrices(vehicle.with_values({parameter.path: x}), seat, road, w) for x in values]
    nominal = [_model_matrices(vehicle, seat, road, w)]

    def worst(x: np.ndarray, mats: list) -> float:
        c = max(_cost(x * _SCALE, m, r) for m in mats)
        return c if np.isfinite(c) else 1e12

    def solve(x0: np.ndarray, mats: list) -> np.ndarray:
        simplex = np.vstack([x0, x0 + 0.5 * np.eye(3)])  # steps of 500 N·s/m, 500 N·s/m, 5 kN/m
        opts = {"xatol": 1e-3, "fatol": 1e-9, "maxfev": 400, "initial_simplex": simplex}
        return scipy.optimize.minimize(worst, x0, args=(mats,), method="Nelder-Mead", options=opts).x

    g_nom = solve(np.asarray(start, float) / _SCALE, nominal)
    g_rob = solve(g_nom, models)
    cost = np.array([_cost(g_rob * _SCALE, m, r) for m in models])
    cost_nom = np.array([_cost(g_nom * _SCALE, m, r) for m in models])
    return RobustSeatDesign(seat, g_rob * _SCALE, g_nom * _SCALE, values, cost, cost_nom, parameter)
