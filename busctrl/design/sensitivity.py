"""Normalised sensitivity of each seat's Wk-weighted RMS acceleration to every vehicle parameter.

For seat ``s`` and parameter ``p`` (named by its path in the vehicle file:
``body.mass``, ``axles.rear.suspension_damping``, ``seats.p1.damping``; see
:meth:`busctrl.model.vehicle.Vehicle.parameter_paths`),

.. math::

    S_{s,p} = \\frac{\\partial \\ln a_{w,s}}{\\partial \\ln p}
            = \\frac{p}{2\\,a_{w,s}^2} \\frac{\\partial a_{w,s}^2}{\\partial p},
    \\qquad a_{w,s}^2 = \\sum_t \\sum_k w_k\\, |W_k(f_k)\\,ω_k^2\\, X_{s,t}(ω_k)|^2\\,Φ(f_k),

on the grid and quadrature of :class:`~busctrl.design.coupling.SpectralEvaluator` (so
``a_w`` is the same number as everywhere else in busctrl).

Derivatives are analytic (adjoint). With ``D(ω) = K − ω² M + jω C`` and the track forces
``F_t = (K_r + jω C_r) r_t`` (``r_t``: every wheel on track ``t`` with its exact delay,
:func:`busctrl.road.inputs.track_phasors`), ``X_t = D⁻¹ F_t``; because M, C and K are
symmetric, ``∂X_{s,t} = y_sᵀ (∂F_t − ∂D X_t)`` with ``y_s = D⁻¹ e_s``, so one batched
solve with one right-hand side per seat and per track serves all parameters. ``∂M``,
``∂C``, ``∂K``, ``∂K_r``, ``∂C_r`` come from :func:`busctrl.model.matrices.assemble` of
:meth:`~busctrl.model.vehicle.Vehicle.with_values` copies by central differences, which are
exact here (to round-off) because every matrix entry is at most quadratic in any single
parameter (stiffness and damping linearly, lever arms squared). An axle's position also
moves its wheels' road delay ``τ = (x_front − x)/V``; that is differentiated analytically
(the front-most axle's position delays every other axle). Seat ``empty_mass`` values do
not enter the model (only :meth:`~busctrl.model.vehicle.Vehicle.with_load` uses them) and are
left out by default. :func:`finite_difference_sensitivity` is the independent check used
by the tests.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from busctrl.design.coupling import SpectralEvaluator
from busctrl.design.h2 import check_design_vehicle
from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.bus import Bus, BusLike, as_bus
from busctrl.model.matrices import assemble
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.inputs import track_phasors
from busctrl.road.shaping import check_road

__all__ = ["SensitivityResult", "weighted_acceleration_sensitivity", "finite_difference_sensitivity",
           "full_model_weighted_rms", "sensitivity_parameters"]


@dataclass(frozen=True)
class SensitivityResult:
    """Normalised sensitivities ``d ln a_w / d ln p`` per seat and parameter.

    Attributes
    ----------
    parameters : tuple of str
        Parameter paths (``"axles.rear.suspension_damping"``), in the vehicle's order.
    values : dict of str to float
        Parameter values [SI].
    units : dict of str to str
    seats : tuple of str
        The seats, in the vehicle's order (the columns of ``sensitivity``).
    sensitivity : ndarray, shape (n_parameters, n_seats)
        ``S[p, s]`` [-].
    weighted_rms_m_s2 : dict of str to float
        The objective ``a_w`` per seat [m/s²].
    """

    parameters: tuple[str, ...]
    values: dict[str, float]
    units: dict[str, str]
    sensitivity: np.ndarray
    weighted_rms_m_s2: dict[str, float]
    seats: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.seats:
            object.__setattr__(self, "seats", tuple(self.weighted_rms_m_s2))

    def sorted_rows(self) -> list[tuple[str, dict[str, float]]]:
        """``(parameter, {seat: S})`` sorted by the largest ``|S|`` over the seats, descending."""
        order = np.argsort(-np.abs(self.sensitivity).max(axis=1), kind="stable")
        return [(self.parameters[i], dict(zip(self.seats, self.sensitivity[i].tolist()))) for i in order]

    def table(self, top: int | None = None) -> str:
        """The sorted table as text."""
        rows = self.sorted_rows()[:top]
        width = max([30, *(len(n) for n, _ in rows)])
        lines = ["d ln(a_w) / d ln(p): Wk-weighted RMS seat acceleration, random road",
                 f"{'parameter':<{width}} {'value':>12} {'unit':<7} " + " ".join(f"{s:>9}" for s in self.seats)]
        for name, s in rows:
            lines.append(f"{name:<{width}} {self.values[name]:>12.6g} {self.units[name]:<7} "
                         + " ".join(f"{s[seat]:>9.4f}" for seat in self.seats))
        return "\n".join(lines)

    def as_json(self) -> dict[str, Any]:
        """``{"weighted_rms_m_s2": {...}, "sensitivity": [{"parameter", "value", "unit", seats...}]}``, sorted.

        ``"parameter"`` is the parameter's path (``"seats.p1.damping"``).
        """
        return {"objective": "weighted_acceleration", "weighted_rms_m_s2": dict(self.weighted_rms_m_s2),
                "sensitivity": [{"parameter": n, "value": self.values[n], "unit": self.units[n], **s}
                                for n, s in self.sorted_rows()]}

    def to_frame(self) -> Any:
        """A tidy :class:`pandas.DataFrame`: ``parameter, seat, metric, value, unit``, one row per parameter and seat.

        ``metric`` is ``"d_ln_aw_d_ln_p"`` (the normalised sensitivity), ``unit`` ``"-"``; in the
        order of :meth:`sorted_rows`.
        """
        import pandas as pd  # start-up time: pandas (~0.5 s) is imported only when a table is made

        rows = [(name, seat, "d_ln_aw_d_ln_p", float(value), "-") for name, s in self.sorted_rows()
                for seat, value in s.items()]
        return pd.DataFrame(rows, columns=["parameter", "seat", "metric", "value", "unit"])

    def plot(self, ax: Any = None, *, top: int = 15) -> Any:
        """Grouped horizontal bars of the ``top`` parameters (:func:`busctrl.plots.design.plot_sensitivity`).

        Returns
        -------
        matplotlib.figure.Figure
        """
        # a result's .plot(): busctrl.plots is the layer above, imported when a figure is asked for
        from busctrl.plots.design import plot_sensitivity

        return plot_sensitivity(self, ax, top=top)


def sensitivity_parameters(vehicle: Vehicle | BusParameters | None = None,
                           parameters: str | Sequence[str] | None = None) -> tuple[str, ...]:
    """Parameter paths to differentiate, in the vehicle's order.

    Parameters
    ----------
    vehicle : Vehicle or BusParameters, optional
        The paper's bus by default.
    parameters : str or sequence of str, optional
        Paths or patterns (``"seats.*.damping"``, :meth:`~busctrl.model.vehicle.Vehicle.expand_path`);
        default every path except the seats' ``empty_mass`` (not part of the model).

    Raises
    ------
    ParameterError
        For a path that names no parameter (with the closest valid paths).
    """
    v = as_vehicle(vehicle)
    if parameters is None:
        return tuple(q for q in v.parameter_paths() if not q.endswith(".empty_mass"))
    if isinstance(parameters, str):
        parameters = [parameters]
    wanted: set[str] = set()
    for pattern in parameters:
        wanted.update(v.expand_path(pattern))
    return tuple(q for q in v.parameter_paths() if q in wanted)


def _system(vehicle: Vehicle, absorbers: Mapping[str, Absorber], suspension_damping: bool):
    bus = Bus(vehicle, absorbers)
    m = (bus if suspension_damping else bus.undamped()).matrices()
    return m.mass, m.damping, m.stiffness, m.road_stiffness, m.road_damping


def _prepare(evaluator: SpectralEvaluator, vehicle: Vehicle, absorbers: Mapping[str, Absorber]):
    omega = 2 * np.pi * evaluator.f_hz
    mass, damping, stiffness, k_r, c_r = _system(vehicle, absorbers, evaluator.suspension_damping)
    jw = 1j * omega[:, None, None]
    dyn = stiffness + jw * damping + jw**2 * mass  # (n_f, n, n)
    r = track_phasors(omega, vehicle, evaluator.road.speed)[:, :k_r.shape[1]]  # (2, n_wheels, n_f)
    force = np.einsum("dw,twn->ndt", k_r, r) + jw * np.einsum("dw,twn->ndt", c_r, r)  # (n_f, n, 2)
    return omega, dyn, r, force


def _seat_dofs(vehicle: Vehicle, seats: Sequence[str]) -> list[int]:
    """Positions of the seats' coordinates ``z_<seat>`` in :func:`busctrl.model.matrices.assemble`'s ``dofs``."""
    dofs = assemble(vehicle, None).dofs
    return [dofs.index(f"z_{s}") for s in seats]


def full_model_weighted_rms(evaluator: SpectralEvaluator, vehicle: Vehicle | BusParameters | None = None,
                            absorbers: Mapping[str, Absorber] | None = None, *,
                            seats: Sequence[str] | None = None) -> dict[str, float]:
    """``a_w`` per seat from the assembled M, C, K (no coupling), on the evaluator's grid [m/s²].

    Parameters
    ----------
    evaluator : SpectralEvaluator
        Supplies the grid, quadrature, road and (unless ``vehicle`` is given) the vehicle.
    vehicle : Vehicle or BusParameters, optional
        Another vehicle on the same grid.
    absorbers : mapping of seat name to Absorber, optional
    seats : sequence of str, optional
        Seats to report (every seat of the vehicle by default).
    """
    v = evaluator.vehicle if vehicle is None else as_vehicle(vehicle)
    seats = v.check_seats(seats)
    _, dyn, _, force = _prepare(evaluator, v, v.check_absorbers(absorbers))
    x = np.linalg.solve(dyn, force)[:, _seat_dofs(v, seats), :]  # (n_f, seat, track)
    h = x * evaluator.weighted_acceleration[:, None, None]
    ms = evaluator.variance((np.abs(h) ** 2).sum(axis=2).T)
    return dict(zip(seats, np.sqrt(ms).tolist()))


def _delay_derivative(vehicle: Vehicle, path: str, r: np.ndarray, omega: np.ndarray, speed: float) -> np.ndarray | None:
    """``∂r/∂x`` of the track phasors ``r`` (2, n_wheels, n_f) for an axle position ``path``, else None."""
    parts = path.split(".")
    if len(parts) != 3 or parts[0] != "axles" or parts[2] != "x":
        return None
    name = parts[1]
    wheels = vehicle.wheels
    on_axle = np.array([vehicle.axle_names[i // 2] == name for i in range(len(wheels))])
    front = vehicle.axle(name).x == vehicle.front_axle_x
    # τ_w = (x_front − x_w)/V: moving the front axle delays every other wheel; another axle only its own
    dtau = np.where(on_axle, 0.0, 1.0 / speed) if front else np.where(on_axle, -1.0 / speed, 0.0)
    return r * (-1j * omega)[None, None, :] * dtau[None, :, None]


def weighted_acceleration_sensitivity(
    bus: BusLike = None,
    *,
    seats: Sequence[str] | None = None,
    road: Any = None,
    n_freq: int | None = None,
    parameters: str | Sequence[str] | None = None,
    evaluator: SpectralEvaluator | None = None,
) -> SensitivityResult:
    """Analytic normalised sensitivities of each seat's Wk-weighted RMS acceleration.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, optional
        The bus with its absorbers, damped or not (``bus.undamped()``: the suspension
        dampers' sensitivities are then 0); a vehicle is built into one; the paper's bus by
        default.
    seats : sequence of str, optional
        Seats whose comfort is differentiated, by name (default every seat).
    road : road object, optional
        ``busctrl.road.profiles.paper_road()`` by default.
    n_freq : int, optional
        Grid of the evaluator (default: :class:`~busctrl.design.coupling.SpectralEvaluator`'s).
    parameters : str or sequence of str, optional
        Parameter paths or patterns to differentiate (:func:`sensitivity_parameters`;
        default every parameter of the model).
    evaluator : SpectralEvaluator, optional
        Reuse one (its vehicle, damping, road and grid win over the bus's; the bus's absorbers
        are differentiated); only its grid and quadrature are used.

    Returns
    -------
    SensitivityResult
    """

    if evaluator is None and road is not None:
        check_road(road)
    b = as_bus(bus)
    ev = evaluator or SpectralEvaluator(b.with_absorbers(None), road=road, n_freq=n_freq, ports=())
    v = ev.vehicle
    seats = v.check_seats(seats)
    if not seats:
        raise ParameterError(f"seats: {v.name!r} has no seats to differentiate")
    absorbers = v.check_absorbers(b.absorbers)
    # a marginal mode makes a_w infinite and its logarithmic derivative meaningless
    check_design_vehicle(Bus(v, absorbers) if ev.suspension_damping else Bus(v, absorbers).undamped())
    names = sensitivity_parameters(v, parameters)
    omega, dyn, r, force = _prepare(ev, v, absorbers)
    n_dof, n_s = dyn.shape[1], len(seats)
    idx = _seat_dofs(v, seats)
    rhs = np.concatenate([np.broadcast_to(np.eye(n_dof)[:, idx], (omega.size, n_dof, n_s)), force], axis=2)
    sol = np.linalg.solve(dyn, rhs)
    y, x = sol[:, :, :n_s], sol[:, :, n_s:]  # adjoint vectors (D symmetric) and the track responses
    c = ev.weighted_acceleration  # (n_f,) weighted-acceleration factor on seat displacement
    h = x[:, idx, :] * c[:, None, None]  # (n_f, seat, track)
    ms = ev.variance((np.abs(h) ** 2).sum(axis=2).T)  # (n_seats,)
    jw = 1j * omega[:, None, None]
    k_r0, c_r0 = _system(v, absorbers, ev.suspension_damping)[3:]
    out = np.zeros((len(names), n_s))
    for i, name in enumerate(names):
        value = v.value(name)
        if value == 0.0:
            continue  # d ln a_w / d ln p = p · (...) = 0
        step = 1e-3 * abs(value)
        plus = _system(v.with_values({name: value + step}), absorbers, ev.suspension_damping)
        minus = _system(v.with_values({name: value - step}), absorbers, ev.suspension_damping)
        d_mass, d_damp, d_stiff, d_kr, d_cr = ((a - b) / (2 * step) for a, b in zip(plus, minus))
        dr = _delay_derivative(v, name, r, omega, ev.road.speed)
        # a parameter moves few matrix entries (entries it does not enter difference to exactly 0):
        # work on the rows of the equations it changes and the coordinates it couples
        d_q = (d_mass != 0) | (d_damp != 0) | (d_stiff != 0)
        changed = d_q.any(axis=1) | (d_kr != 0).any(axis=1) | (d_cr != 0).any(axis=1)
        if dr is not None:
            changed |= (k_r0 != 0).any(axis=1) | (c_r0 != 0).any(axis=1)
        rows, cols = np.flatnonzero(changed), np.flatnonzero(d_q.any(axis=0))
        if rows.size == 0:
            continue
        d_force = (np.einsum("dw,twn->ndt", d_kr[rows], r) + jw * np.einsum("dw,twn->ndt", d_cr[rows], r))
        if dr is not None:
            d_force = d_force + (np.einsum("dw,twn->ndt", k_r0[rows], dr)
                                 + jw * np.einsum("dw,twn->ndt", c_r0[rows], dr))
        block = np.ix_(rows, cols)
        d_dyn = d_stiff[block] + jw * d_damp[block] + jw**2 * d_mass[block]  # (n_f, rows, cols)
        residual = d_force - d_dyn @ x[:, cols, :]  # (n_f, rows, 2): ∂F − ∂D·X, zero on the other rows
        dx = np.einsum("nds,ndt->nst", y[:, rows, :], residual)  # (n_f, seat, track)
        dms = ev.variance((2.0 * np.real(np.conj(h) * dx * c[:, None, None])).sum(axis=2).T)
        out[i] = value * dms / (2.0 * ms)
    return SensitivityResult(parameters=names, values={n: v.value(n) for n in names},
                             units={n: v.unit(n) for n in names}, sensitivity=out,
                             weighted_rms_m_s2=dict(zip(seats, np.sqrt(ms).tolist())), seats=seats)


def finite_difference_sensitivity(evaluator: SpectralEvaluator, name: str,
                                  absorbers: Mapping[str, Absorber] | None = None, *,
                                  seats: Sequence[str] | None = None,
                                  relative_step: float = 1e-4) -> dict[str, float]:
    """``d ln a_w / d ln p`` of one parameter by central differences of the full-model RMS.

    Parameters
    ----------
    evaluator : SpectralEvaluator
        Supplies the vehicle, grid, quadrature and road.
    name : str
        Parameter path (``"axles.rear.suspension_damping"``).
    absorbers : mapping of seat name to Absorber, optional
    seats : sequence of str, optional
        Seats to report (every seat by default).
    relative_step : float
        Step as a fraction of the parameter's magnitude [-].
    """
    v = evaluator.vehicle
    value = v.value(name)
    step = relative_step * abs(value)
    up = full_model_weighted_rms(evaluator, v.with_values({name: value + step}), absorbers, seats=seats)
    down = full_model_weighted_rms(evaluator, v.with_values({name: value - step}), absorbers, seats=seats)
    return {s: float(value * (np.log(up[s]) - np.log(down[s])) / (2 * step)) for s in up}
