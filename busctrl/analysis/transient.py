"""Time simulation of a vehicle with nonlinear elements: end stops, damper and spring curves, tyre lift-off.

:func:`simulate_transient` drives a vehicle whose file has nonlinear elements
(:mod:`busctrl.model.nonlinear`) over a road given as per-wheel displacement and velocity
records (the inputs ``road_<wheel>`` [m], ``road_rate_<wheel>`` [m/s] of
:func:`busctrl.build_bus`), and returns a :class:`control.TimeResponseData` with the
linear simulation's signal names plus an :class:`~busctrl.analysis.transient_result.ElementReport`
(attribute ``elements``).

Method. Every element acts along one coordinate ``d = C_d x + D_d u`` of the linear model
(a suspension, tyre deflection or seat travel) with a force ``f(d, ḋ)`` that is the
*difference* between the element's force and the linear spring and damper already in K
and C (zero inside a stop's clearance, ``curve(ḋ) − c·ḋ`` for a damper curve). By
superposition the state is ``x = x_road + z``: ``x_road`` is the linear vehicle's exact
response to the road (the linear engine, :func:`busctrl.analysis.simulation.modal_foh_response`),
and ``z`` obeys ``ż = A z + B_f f`` with the element forces as inputs at their attachment
points (``B_f = −M⁻¹ ∂d/∂q`` in the rate rows: a tension pulls the two ends together).
``z`` is stepped with the same exact discretisation, first-order hold on ``f``::

    z_k+1 = Φ z_k + G0 f_k + G1 f_k+1,

which is implicit in ``f_k+1`` through the element coordinates; it is solved at each step
by Newton's method on the acting elements only (the laws are piecewise linear, so one or
two iterations). A step in which any element
changes state (a stop's contact starts or ends, a curve passes a row, a tyre lifts or
lands) is redone in ``substeps`` equal sub-steps (default 16; the road's part of the
coordinates is interpolated linearly inside the step), so that the kink of the force at
contact is resolved to ``dt/substeps`` and an impact is not smeared.

Accuracy: the linear part is exact; the error is that of representing the element force
by straight lines between (sub-)steps, second order in the step: about
``(ω_c·dt)²/12`` relative, ``ω_c`` the contact frequency (``√(k_stop/m)``). Measured
against :func:`scipy.integrate.solve_ivp` (Radau, rtol 1e-10) at 1 kHz: peak accelerations
and VDV within 0.5 % on a quarter car and on the paper's bus with bump stops and a seat
end stop over a 75 mm hump (tests/test_transient.py). With no element active (every
amplitude inside its clearance, curves equal to the linear coefficients) every force is
zero and the result is the linear engine's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg

from busctrl.analysis.simulation import modal_foh_response
from busctrl.analysis.transient_result import ElementReport, element_report
from busctrl.errors import ParameterError
from busctrl.model.bus import Bus, as_bus
from busctrl.model.nonlinear import Curve
from busctrl.parallel import single_threaded_blas
from busctrl.road.profiles import _uniform_step

__all__ = ["ElementSet", "bus_elements", "nonlinear_response", "simulate_transient", "static_wheel_loads"]

_G = 9.80665  # m/s², standard gravity (ISO 80000-3)
_TOL = 1e-12  # relative change of the element forces at which an iteration has converged
_TOL_N = 1e-9  # and absolute [N]: round-off of a curve's force minus its linear part is ~1e-11 N


@dataclass(frozen=True)
class ElementSet:
    """Nonlinear elements along coordinates of a linear system, as flat arrays (one row per coordinate).

    Attributes
    ----------
    coordinates : tuple of str
        Output names of the coordinates ``d`` [m] (positive in extension).
    force_inputs : tuple of str
        Per coordinate, the system input that applies a force pushing its two ends apart [N]
        (the element's tension enters it with a minus sign).
    rebound_clearance, rebound_stiffness, bump_clearance, bump_stiffness : ndarray
        Stops in extension (``d > clearance``) and compression (``−d > clearance``) [m], [N/m];
        ``inf`` and 0 where there is none.
    spring, damper : tuple of (int, Curve, float)
        Curves of ``d`` and of ``ḋ``: (row, curve, linear coefficient already in the model).
    tyre : tuple of (int, float, float, float)
        Lift-off: (row, tyre stiffness [N/m], tyre damping [N·s/m], static load [N]).
    labels : tuple of str
        Per coordinate, the name of its element group (``front_left``, ``driver``) for reports.
    kinds : tuple of str
        Per coordinate: ``"suspension"``, ``"tyre"`` or ``"seat"``.
    """

    coordinates: tuple[str, ...]
    force_inputs: tuple[str, ...]
    rebound_clearance: np.ndarray
    rebound_stiffness: np.ndarray
    bump_clearance: np.ndarray
    bump_stiffness: np.ndarray
    spring: tuple[tuple[int, Curve, float], ...] = ()
    damper: tuple[tuple[int, Curve, float], ...] = ()
    tyre: tuple[tuple[int, float, float, float], ...] = ()
    labels: tuple[str, ...] = ()
    kinds: tuple[str, ...] = ()

    @property
    def size(self) -> int:
        """Number of coordinates."""
        return len(self.coordinates)


class _Tables:
    """Several piecewise-linear curves evaluated at once (padded breakpoints, no Python loop per curve)."""

    def __init__(self, rows: Sequence[int], curves: Sequence[Curve], linear: Sequence[float], offset: bool):
        self.rows = np.asarray(rows, dtype=int)
        n_pts = max((len(c.x) for c in curves), default=2)
        n = len(curves)
        self.x = np.zeros((n, n_pts))
        self.f = np.zeros((n, n_pts))
        self.slope = np.zeros((n, n_pts - 1))
        self.inner = np.full((n, max(n_pts - 2, 1)), np.inf)  # interior breakpoints, padded with +inf
        for i, c in enumerate(curves):
            m = len(c.x)
            self.x[i, :m], self.f[i, :m] = c.x, c.force
            self.slope[i, :m - 1] = c.slopes
            self.inner[i, :m - 2] = c.x[1:-1]
        self.base = np.array([float(c(0.0)) for c in curves]) if offset else np.zeros(n)
        self.linear = np.asarray(linear, dtype=float)
        self.index = np.arange(n)

    def segment(self, v: np.ndarray) -> np.ndarray:
        """Segment index of every curve at its value ``v``."""
        return np.count_nonzero(self.inner <= v[..., None], axis=-1)

    def extra(self, v: np.ndarray, seg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Curve force minus preload minus linear part, and its slope minus the linear coefficient."""
        s = self.slope[self.index, seg]
        return (self.f[self.index, seg] + s * (v - self.x[self.index, seg]) - self.base - self.linear * v,
                s - self.linear)


class _Forces:
    """The element forces ``f(d, ḋ)`` [N, tension positive] of an :class:`ElementSet`, vectorised."""

    def __init__(self, el: ElementSet):
        self.cr, self.kr = el.rebound_clearance, el.rebound_stiffness
        self.cb, self.kb = el.bump_clearance, el.bump_stiffness
        self.spring = _Tables([r for r, _, _ in el.spring], [c for _, c, _ in el.spring],
                              [k for _, _, k in el.spring], offset=True)
        self.damper = _Tables([r for r, _, _ in el.damper], [c for _, c, _ in el.damper],
                              [k for _, _, k in el.damper], offset=False)
        self.tyre_rows = np.array([t[0] for t in el.tyre], dtype=int)
        self.kt, self.ct, self.load = (np.array([t[i] for t in el.tyre], dtype=float) for i in (1, 2, 3))

    def state(self, d: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Which piece of every element's law applies (changes mark a kink inside a step)."""
        parts = [(d > self.cr).astype(np.int64) + 2 * (-d > self.cb)]
        if self.spring.rows.size:
            parts.append(self.spring.segment(d[..., self.spring.rows]))
        if self.damper.rows.size:
            parts.append(self.damper.segment(v[..., self.damper.rows]))
        if self.tyre_rows.size:
            r = self.tyre_rows
            parts.append((self.kt * d[..., r] + self.ct * v[..., r] > self.load).astype(np.int64))
        return np.concatenate(parts, axis=-1)

    def __call__(self, d: np.ndarray, v: np.ndarray, jac: bool = False
                 ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Forces and (``jac=True``) their derivatives by ``d`` and ``ḋ`` (diagonal).

        ``d`` and ``v`` have the elements along their last axis (one step, or time-major records).
        """
        over, under = d - self.cr, -d - self.cb
        f = self.kr * np.maximum(over, 0.0) - self.kb * np.maximum(under, 0.0)
        fd = self.kr * (over > 0) + self.kb * (under > 0) if jac else None
        fv = np.zeros_like(d) if jac else None
        for tab, x, deriv in ((self.spring, d, fd), (self.damper, v, fv)):
            if tab.rows.size:  # a coordinate has at most one curve of each kind: the rows are distinct
                e, s = tab.extra(x[..., tab.rows], tab.segment(x[..., tab.rows]))
                f[..., tab.rows] += e
                if deriv is not None:
                    deriv[..., tab.rows] += s
        if self.tyre_rows.size:
            r = self.tyre_rows
            lin = self.kt * d[..., r] + self.ct * v[..., r]
            lifted = lin > self.load
            f[..., r] += np.where(lifted, self.load - lin, 0.0)
            if jac:
                fd[..., r] += np.where(lifted, -self.kt, 0.0)
                fv[..., r] += np.where(lifted, -self.ct, 0.0)
        return f, fd, fv


def _foh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Φ = e^{Ah}``, ``G0``, ``G1`` of ``z+ = Φ z + G0 f_k + G1 f_k+1`` (f linear over the step), exactly."""
    n, m = B.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n], big[:n, n:n + m], big[n:n + m, n + m:] = A * h, B * h, np.eye(m)
    E = scipy.linalg.expm(big)
    phi, gam1, gam2 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    return phi, gam1 - gam2, gam2


def _solve_forces(forces: _Forces, d_free: np.ndarray, v_free: np.ndarray, S_d: np.ndarray, S_v: np.ndarray,
                  guess: np.ndarray) -> np.ndarray:
    """``f = forces(d_free + S_d f, v_free + S_v f)`` by Newton's method.

    The laws are piecewise linear, so a Newton step is exact once the pieces are right: usually
    one or two steps. Only the rows of elements that act enter the linear solve (the others'
    derivatives are zero: their rows of the Jacobian are the identity's).
    """
    f = guess
    for _ in range(50):
        new, fd, fv = forces(d_free + S_d @ f, v_free + S_v @ f, jac=True)
        r = new - f
        if np.max(np.abs(r), initial=0.0) <= _TOL_N + _TOL * np.max(np.abs(new), initial=0.0):
            return new
        act = np.flatnonzero((fd != 0) | (fv != 0))
        step = r.copy()
        if act.size:
            # J = I − diag(fd) S_d − diag(fv) S_v; rows outside `act` are the identity's, so their step is r
            J = -(fd[act, None] * S_d[act] + fv[act, None] * S_v[act])
            rhs = r[act] - J @ r + J[:, act] @ r[act]
            J_aa = J[:, act]
            J_aa[np.diag_indices(act.size)] += 1.0
            step[act] = np.linalg.solve(J_aa, rhs)
        f = f + step
    raise ParameterError("the element forces do not converge within a time step; the stops or curves are too "
                         "stiff for this step: use a shorter time step (a higher sample rate)")


@dataclass(frozen=True)
class _Stepper:
    """The exact FOH recurrence of ``ż = A z + B_f f`` at the step and at the sub-step, with the coordinates' maps."""

    phi: np.ndarray
    G0: np.ndarray
    G1: np.ndarray
    Cd: np.ndarray
    Cv: np.ndarray
    S_d: np.ndarray
    S_v: np.ndarray

    @classmethod
    def make(cls, A: np.ndarray, Bf: np.ndarray, Cd: np.ndarray, Cv: np.ndarray, h: float) -> _Stepper:
        phi, G0, G1 = _foh(A, Bf, h)
        return cls(phi, G0, G1, Cd, Cv, Cd @ G1, Cv @ G1)

    def step(self, forces: _Forces, z: np.ndarray, f: np.ndarray, d_road: np.ndarray, v_road: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One step from ``(z, f)`` with the road's coordinates ``d_road, v_road`` at its end."""
        zp = self.phi @ z + self.G0 @ f
        d_free, v_free = d_road + self.Cd @ zp, v_road + self.Cv @ zp
        f1 = _solve_forces(forces, d_free, v_free, self.S_d, self.S_v, f)
        return zp + self.G1 @ f1, f1, d_free + self.S_d @ f1, v_free + self.S_v @ f1


def _march(A: np.ndarray, Bf: np.ndarray, Cd: np.ndarray, Cv: np.ndarray, d_road: np.ndarray, v_road: np.ndarray,
           forces: _Forces, dt: float, substeps: int, progress: bool) -> tuple[np.ndarray, np.ndarray]:
    """The correction ``z`` (n, n_t) and the element forces ``f`` (n_e, n_t), stepping from the first contact on."""
    n, (n_e, n_t) = A.shape[0], d_road.shape
    Z, F = np.zeros((n, n_t)), np.zeros((n_e, n_t))
    active = np.flatnonzero(np.any(forces(d_road.T, v_road.T)[0] != 0.0, axis=1))
    if active.size == 0:
        return Z, F  # no element ever acts: the linear response is the answer
    full = _Stepper.make(A, Bf, Cd, Cv, dt)
    sub = _Stepper.make(A, Bf, Cd, Cv, dt / substeps)
    k0 = max(int(active[0]) - 1, 0)
    state = forces.state(d_road[:, k0], v_road[:, k0])
    steps = range(k0, n_t - 1)
    if progress:
        from tqdm.auto import tqdm  # start-up time: tqdm only when a bar is asked for

        steps = tqdm(steps, desc="transient", unit="step", leave=False, mininterval=0.5)
    for k in steps:
        z, f = Z[:, k], F[:, k]
        z1, f1, d1, v1 = full.step(forces, z, f, d_road[:, k + 1], v_road[:, k + 1])
        new_state = forces.state(d1, v1)
        if not np.array_equal(new_state, state):  # a kink inside the step: resolve it in sub-steps
            z1, f1 = z, f
            for j in range(1, substeps + 1):
                w = j / substeps
                z1, f1, d1, v1 = sub.step(forces, z1, f1, (1 - w) * d_road[:, k] + w * d_road[:, k + 1],
                                          (1 - w) * v_road[:, k] + w * v_road[:, k + 1])
            new_state = forces.state(d1, v1)
        Z[:, k + 1], F[:, k + 1], state = z1, f1, new_state
    return Z, F


def _rate_maps(sys: ct.StateSpace, Cd: np.ndarray, Dd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``ḋ = C_v x + D_v u`` for coordinates ``d = C_d x + D_d u`` whose feedthrough is road displacement only."""
    A, B = np.asarray(sys.A, float), np.asarray(sys.B, float)
    labels = list(sys.input_labels)
    Dv = Cd @ B
    for j in np.flatnonzero(np.any(Dd != 0, axis=0)):
        name = labels[j]
        rate = f"road_rate_{name[5:]}" if name.startswith("road_") else None
        if rate not in labels:
            raise ParameterError(f"element coordinates depend directly on input {name!r}; only road "
                                 "displacements (whose rates are road_rate_<wheel>) are supported")
        Dv[:, labels.index(rate)] += Dd[:, j]
    return Cd @ A, Dv


def nonlinear_response(sys: ct.StateSpace, u: np.ndarray, dt: float, elements: ElementSet, *,
                       x0: np.ndarray | None = None, substeps: int = 16, progress: bool = False
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The response of a linear system with nonlinear elements along some of its outputs.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system with the elements' coordinate outputs and force inputs.
    u : ndarray, shape (n_inputs, n_t)
        All inputs at ``t_k = k·dt``, linear in between (the element force inputs 0).
    dt : float
        Time step [s].
    elements : ElementSet
        The elements.
    x0 : ndarray, shape (n_states,), optional
        Initial state (zero by default).
    substeps : int
        Sub-steps of a step in which an element changes state.
    progress : bool
        tqdm progress bar over the steps.

    Returns
    -------
    y, x, d, v, f : ndarray
        Outputs (n_outputs, n_t), states (n, n_t), element coordinates [m], their rates [m/s]
        and forces [N, tension positive] (n_e, n_t).
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    outs, ins = list(sys.output_labels), list(sys.input_labels)
    rows = [outs.index(c) for c in elements.coordinates]
    cols = [ins.index(c) for c in elements.force_inputs]
    Cd, Dd = C[rows], D[rows]
    if np.any(Dd[:, cols] != 0) or np.any(Cd @ B[:, cols] != 0):
        raise ParameterError("an element's coordinate or its rate depends directly on an element force")
    Cv, Dv = _rate_maps(sys, Cd, Dd)
    with single_threaded_blas():
        result = modal_foh_response(A, B, C, D, u, dt, x0=x0, return_states=True)
    if result is None:  # defective modes: python-control's solver
        r = ct.forced_response(ct.ss(A, B, C, D), dt * np.arange(u.shape[1]), u,
                               X0=0.0 if x0 is None else x0, return_x=True)
        y, x = np.asarray(r.outputs).reshape(C.shape[0], -1), np.asarray(r.states).reshape(A.shape[0], -1)
    else:
        y, x = result
    d_road, v_road = Cd @ x + Dd @ u, Cv @ x + Dv @ u
    # a tension f pulls the ends together: the input that pushes them apart gets −f
    Z, F = _march(A, -B[:, cols], Cd, Cv, d_road, v_road, _Forces(elements), dt, int(substeps), progress)
    return y + C @ Z - D[:, cols] @ F, x + Z, d_road + Cd @ Z, v_road + Cv @ Z, F


def static_wheel_loads(bus: Bus) -> dict[str, float]:
    """Each tyre's static load [N] under gravity (g = 9.80665 m/s²), from the linear model's stiffness.

    The static deflection ``q_s = K⁻¹ Q_g`` (``Q_g`` the weight of every mass on its heave
    coordinate) gives each tyre's compression; on a level road the loads sum to the total weight.
    """
    model = bus.matrices()
    weight = np.array([-_G * model.mass[i, i] if dof.startswith("z_") else 0.0 for i, dof in enumerate(model.dofs)])
    q_s = np.linalg.solve(model.stiffness, weight)
    # the road input matrix K_r holds k·v for each tyre: its deflection is vᵀq (road at 0)
    return {w: float(-model.road_stiffness[:, j] @ q_s) for j, w in enumerate(model.wheels)}


def _feedthrough(sys: ct.StateSpace, B_new: np.ndarray) -> np.ndarray:
    """The outputs' direct response to new force inputs with state columns ``B_new``.

    Outputs with a direct term from a force or road rate are accelerations, ``y = L ẋ = L (A x + B u)``: ``L`` solved from
    ``L [A B] = [C D]`` (exact to round-off, checked) gives ``D_new = L B_new``.
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    # rows with a direct term from a force or a road rate (a road displacement's direct term is a deflection's)
    rates = [j for j, name in enumerate(sys.input_labels) if not (name.startswith("road_")
                                                                  and not name.startswith("road_rate_"))]
    rows = np.flatnonzero(np.any(D[:, rates] != 0, axis=1))
    D_new = np.zeros((C.shape[0], B_new.shape[1]))
    if rows.size:
        AB, target = np.hstack([A, B]), np.hstack([C[rows], D[rows]])
        L = np.linalg.lstsq(AB.T, target.T, rcond=None)[0].T
        if np.linalg.norm(L @ AB - target) > 1e-8 * np.linalg.norm(target):
            raise ParameterError("an output with a direct input term is not an acceleration; cannot place the "
                                 "element forces")
        D_new[rows] = L @ B_new
    return D_new


def bus_elements(bus: Bus) -> tuple[ct.StateSpace, ElementSet]:
    """The bus's system with a force input at every nonlinear element, and the elements.

    Suspension elements get inputs ``force_susp_<wheel>`` and tyres ``force_tyre_<wheel>``
    (pushing the element's ends apart [N]); a seat's end stop acts through ``force_<seat>``.
    """
    bus = as_bus(bus)
    v, sys, model = bus.vehicle, bus.system, bus.matrices()
    states, outs = list(sys.state_labels), list(sys.output_labels)
    C = np.asarray(sys.C, float)
    pos = [states.index(d) for d in model.dofs]
    rate = [states.index(f"{d}_rate") for d in model.dofs]
    m_inv = np.linalg.inv(model.mass)
    loads = static_wheel_loads(bus)
    rows: list[dict] = []
    for axle in v.axles:
        el = v.nonlinear.axle(axle.name)
        for w in (f"{axle.name}_left", f"{axle.name}_right"):
            if el.bump_stop or el.rebound_stop or el.damper_curve or el.spring_curve:
                rows.append(dict(coord=f"deflection_susp_{w}", port=f"force_susp_{w}", label=w, kind="suspension",
                                 bump=el.bump_stop, rebound=el.rebound_stop,
                                 spring=(el.spring_curve, axle.suspension_stiffness) if el.spring_curve else None,
                                 damper=((el.damper_curve, axle.suspension_damping if bus.suspension_damping else 0.0)
                                         if el.damper_curve else None)))
            if el.tyre_lift_off:
                rows.append(dict(coord=f"deflection_tyre_{w}", port=f"force_tyre_{w}", label=w, kind="tyre",
                                 tyre=(axle.tyre_stiffness, axle.tyre_damping, loads[w])))
    for seat in v.seats:
        stop = v.nonlinear.seat(seat.name).end_stop
        if stop is not None:
            rows.append(dict(coord=f"travel_{seat.name}", port=f"force_{seat.name}", label=seat.name, kind="seat",
                             bump=stop, rebound=stop))
    new_ports = [r for r in rows if r["port"] not in sys.input_labels]
    B_new = np.zeros((len(states), len(new_ports)))
    for j, r in enumerate(new_ports):
        g = C[outs.index(r["coord"])]
        B_new[rate, j] = m_inv @ g[pos]  # a push apart along d: generalised force +∂d/∂q
    aug = ct.ss(sys.A, np.hstack([sys.B, B_new]), sys.C, np.hstack([sys.D, _feedthrough(sys, B_new)]),
                inputs=list(sys.input_labels) + [r["port"] for r in new_ports], outputs=outs, states=states,
                name=sys.name)
    return aug, _element_set(rows)


def _element_set(rows: list[dict]) -> ElementSet:
    def stops(key: str) -> tuple[np.ndarray, np.ndarray]:
        return (np.array([r[key].clearance if r.get(key) else np.inf for r in rows]),
                np.array([r[key].stiffness if r.get(key) else 0.0 for r in rows]))

    (cr, kr), (cb, kb) = stops("rebound"), stops("bump")
    return ElementSet(
        coordinates=tuple(r["coord"] for r in rows), force_inputs=tuple(r["port"] for r in rows),
        rebound_clearance=cr, rebound_stiffness=kr, bump_clearance=cb, bump_stiffness=kb,
        spring=tuple((i, *r["spring"]) for i, r in enumerate(rows) if r.get("spring")),
        damper=tuple((i, *r["damper"]) for i, r in enumerate(rows) if r.get("damper")),
        tyre=tuple((i, *r["tyre"]) for i, r in enumerate(rows) if r.get("tyre")),
        labels=tuple(r["label"] for r in rows), kinds=tuple(r["kind"] for r in rows))


def _road_inputs(sys: ct.StateSpace, road: object, forces: Mapping[str, np.ndarray] | None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Time grid and input matrix from a road (``t``, ``displacement``, ``velocity``, ``wheels``) and forces."""
    try:
        t = np.asarray(road.t, dtype=float)  # type: ignore[attr-defined]
        disp, vel = np.asarray(road.displacement, float), np.asarray(road.velocity, float)  # type: ignore[attr-defined]
        wheels = tuple(road.wheels)  # type: ignore[attr-defined]
    except AttributeError:
        raise ParameterError(f"road = {road!r}: expected a road profile with t [s], displacement [m], velocity "
                             "[m/s] and wheels") from None
    labels = list(sys.input_labels)
    u = np.zeros((len(labels), t.size))
    for i, w in enumerate(wheels):
        for name, row in ((f"road_{w}", disp[i]), (f"road_rate_{w}", vel[i])):
            if name in labels:
                u[labels.index(name)] = row
    for key, value in (forces or {}).items():
        name = key if key in labels else f"force_{key}"
        if name not in labels or name.startswith("road"):
            raise ParameterError(f"forces: {key!r} is not a force input of {sys.name!r}")
        u[labels.index(name)] = np.broadcast_to(np.asarray(value, dtype=float), (t.size,))
    return t, u


def simulate_transient(bus: object, road: object, *, outputs: Sequence[str] | None = None,
                       forces: Mapping[str, np.ndarray] | None = None, x0: np.ndarray | None = None,
                       substeps: int = 16, progress: bool = False) -> ct.TimeResponseData:
    """Time response of a vehicle with nonlinear elements to a road.

    Parameters
    ----------
    bus : Bus, Vehicle, vehicle file or example name
        :func:`~busctrl.model.bus.as_bus`; its vehicle's nonlinear elements act (none: the
        linear answer).
    road : road profile
        Anything with ``t`` (n_t,) [s] on a uniform grid, ``displacement`` and ``velocity``
        (n_wheels, n_t) [m], [m/s] and ``wheels`` (names), e.g. a
        :class:`~busctrl.road.profiles.RoadProfile`.
    outputs : sequence of str, optional
        Output names (those of :func:`busctrl.build_bus`); all by default.
    forces : mapping of str to array_like, optional
        Seat actuator forces ``force_<seat>`` [N], scalars or (n_t,).
    x0 : ndarray, optional
        Initial state of :attr:`Bus.system` (zero: static equilibrium).
    substeps : int
        Sub-steps of a step in which an element changes state (contact starts or ends).
    progress : bool
        tqdm progress bar.

    Returns
    -------
    control.TimeResponseData
        Named outputs as :func:`~busctrl.analysis.simulation.simulate` gives them, never
        squeezed, with the attribute ``elements``: an
        :class:`~busctrl.analysis.transient_result.ElementReport` (contact time, peak stop
        force, travel used of each clearance, tyre lift-off duration per element).
    """
    bus = as_bus(bus)
    if not (isinstance(substeps, int) and 1 <= substeps <= 1000):
        raise ParameterError(f"substeps = {substeps!r}: expected an integer from 1 to 1000")
    sys, elements = bus_elements(bus)
    t, u = _road_inputs(sys, road, forces)
    dt = _uniform_step(t)
    if dt is None:
        raise ParameterError("road.t: the time grid must be uniform and have at least 2 samples")
    labels = list(sys.output_labels)
    keep = list(range(len(labels))) if outputs is None else [labels.index(o) for o in outputs if o in labels]
    if outputs is not None and len(keep) != len(outputs):
        raise ParameterError(f"outputs: {sorted(set(outputs) - set(labels))} not among {labels}")
    x0_full = None if x0 is None else np.asarray(x0, dtype=float).reshape(-1)
    y, x, d, v, f = nonlinear_response(sys, u, dt, elements, x0=x0_full, substeps=substeps, progress=progress)
    n_base = len(bus.system.input_labels)
    resp = ct.TimeResponseData(t, y[keep], inputs=u[:n_base], output_labels=[labels[i] for i in keep],
                               input_labels=list(sys.input_labels)[:n_base], issiso=False, squeeze=False,
                               title=f"Transient response of {sys.name}", sysname=sys.name)
    resp.elements = element_report(elements, t, d, v, f)
    resp.element_forces = f  # (n_e, n_t), tension positive [N], rows as resp.elements.coordinates
    return resp
