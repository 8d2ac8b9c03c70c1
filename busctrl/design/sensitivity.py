"""Normalised sensitivity of every seat's Wk-weighted RMS acceleration to every bus parameter.

For seat ``s`` and parameter ``p`` (every field of :class:`~busctrl.BusParameters`),

.. math::

    S_{s,p} = \\frac{\\partial \\ln a_{w,s}}{\\partial \\ln p}
            = \\frac{p}{2\\,a_{w,s}^2} \\frac{\\partial a_{w,s}^2}{\\partial p},
    \\qquad a_{w,s}^2 = \\sum_t \\sum_k w_k\\, |W_k(f_k)\\,ω_k^2\\, X_{s,t}(ω_k)|^2\\,Φ(f_k),

on the grid and quadrature of :class:`~busctrl.design.coupling.SpectralEvaluator` (so
``a_w`` is the same number as everywhere else in busctrl).

Derivatives are analytic (adjoint). With ``D(ω) = K − ω² M + jω C`` and the track forces
``F_t = (K_r + jω C_r) r_t``, ``X_t = D⁻¹ F_t``; because M, C and K are symmetric,
``∂X_{s,t} = y_sᵀ (∂F_t − ∂D X_t)`` with ``y_s = D⁻¹ e_s``, so one batched solve with
five right-hand sides per frequency serves all parameters. ``∂M``, ``∂C``, ``∂K``,
``∂K_r``, ``∂C_r`` come from :func:`busctrl.matrices.assemble` by central differences,
which are exact here (to round-off) because every matrix entry is at most quadratic in
any single parameter (stiffness and damping linearly, lever arms squared). The wheelbase
delay ``exp(−jω l/V)`` is differentiated analytically for ``a`` and ``b``.
:func:`finite_difference_sensitivity` is the independent check used by the tests.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from busctrl.design.coupling import SpectralEvaluator, track_inputs
from busctrl.errors import ParameterError
from busctrl.matrices import assemble
from busctrl.parameters import SEAT_NAMES, Absorber, BusParameters, check_absorbers

__all__ = ["SensitivityResult", "weighted_acceleration_sensitivity", "finite_difference_sensitivity",
           "full_model_weighted_rms"]

_WHEELBASE_FIELDS = ("front_axle_distance", "rear_axle_distance")


@dataclass(frozen=True)
class SensitivityResult:
    """Normalised sensitivities ``d ln a_w / d ln p`` per seat and parameter.

    Attributes
    ----------
    parameters : tuple of str
        Field names of :class:`~busctrl.BusParameters`, in field order.
    values : dict of str to float
        Parameter values [SI].
    units : dict of str to str
    sensitivity : ndarray, shape (n_parameters, 3)
        ``S[p, s]`` for seats in ``SEAT_NAMES`` order [-].
    weighted_rms_m_s2 : dict of str to float
        The objective ``a_w`` per seat [m/s²].
    """

    parameters: tuple[str, ...]
    values: dict[str, float]
    units: dict[str, str]
    sensitivity: np.ndarray
    weighted_rms_m_s2: dict[str, float]

    def sorted_rows(self) -> list[tuple[str, dict[str, float]]]:
        """``(parameter, {seat: S})`` sorted by the largest ``|S|`` over the seats, descending."""
        order = np.argsort(-np.abs(self.sensitivity).max(axis=1), kind="stable")
        return [(self.parameters[i], dict(zip(SEAT_NAMES, self.sensitivity[i].tolist()))) for i in order]

    def table(self, top: int | None = None) -> str:
        """The sorted table as text."""
        rows = self.sorted_rows()[:top]
        lines = ["d ln(a_w) / d ln(p): Wk-weighted RMS seat acceleration, random road",
                 f"{'parameter':<30} {'value':>12} {'unit':<7} " + " ".join(f"{s:>9}" for s in SEAT_NAMES)]
        for name, s in rows:
            lines.append(f"{name:<30} {self.values[name]:>12.6g} {self.units[name]:<7} "
                         + " ".join(f"{s[seat]:>9.4f}" for seat in SEAT_NAMES))
        return "\n".join(lines)

    def as_json(self) -> dict[str, Any]:
        """``{"weighted_rms_m_s2": {...}, "sensitivity": [{"parameter", "value", "unit", seats...}]}``, sorted."""
        return {"objective": "weighted_acceleration", "weighted_rms_m_s2": dict(self.weighted_rms_m_s2),
                "sensitivity": [{"parameter": n, "value": self.values[n], "unit": self.units[n], **s}
                                for n, s in self.sorted_rows()]}

    def plot(self, ax: Any = None, *, top: int = 15) -> Any:
        """Grouped horizontal bar chart of the ``top`` parameters; returns the figure."""
        import matplotlib.pyplot as plt

        rows = self.sorted_rows()[:top][::-1]
        if ax is None:
            fig, ax = plt.subplots(figsize=(7.5, 0.35 * len(rows) + 1.5))
        else:
            fig = ax.figure
        y = np.arange(len(rows))
        height = 0.8 / len(SEAT_NAMES)
        for j, seat in enumerate(SEAT_NAMES):
            ax.barh(y + (j - 1) * height, [r[1][seat] for r in rows], height=height, label=seat)
        ax.set_yticks(y, [r[0] for r in rows], fontsize=8)
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_xlabel("normalised sensitivity d ln(a_w) / d ln(p) [-]")
        ax.set_title("Sensitivity of Wk-weighted RMS seat acceleration (random road)")
        ax.legend(title="seat", fontsize=8)
        fig.tight_layout()
        return fig


def _system(params: BusParameters, absorbers: dict[str, Absorber], suspension_damping: bool):
    m = assemble(params, absorbers, suspension_damping=suspension_damping)
    return m.mass, m.damping, m.stiffness, m.road_stiffness, m.road_damping


def _prepare(evaluator: SpectralEvaluator, params: BusParameters, absorbers: dict[str, Absorber]):
    omega = 2 * np.pi * evaluator.f_hz
    mass, damping, stiffness, k_r, c_r = _system(params, absorbers, evaluator.suspension_damping)
    jw = 1j * omega[:, None, None]
    dyn = stiffness + jw * damping + jw**2 * mass  # (n_f, n, n)
    r = track_inputs(omega, wheelbase=params.wheelbase, speed=evaluator.road.speed)  # (2, 4, n_f)
    force = np.einsum("dw,twn->ndt", k_r, r) + jw * np.einsum("dw,twn->ndt", c_r, r)  # (n_f, n, 2)
    return omega, dyn, r, force


def full_model_weighted_rms(evaluator: SpectralEvaluator, params: BusParameters | None = None,
                            absorbers: Mapping[str, Absorber] | None = None) -> dict[str, float]:
    """``a_w`` per seat from the assembled M, C, K (no coupling), on the evaluator's grid [m/s²]."""
    p = evaluator.params if params is None else params
    _, dyn, _, force = _prepare(evaluator, p, check_absorbers(absorbers))
    x = np.linalg.solve(dyn, force)[:, :3, :]  # (n_f, seat, track); seats are the first three DOFs
    h = x * evaluator._wk[:, None, None]
    ms = (np.abs(h) ** 2).sum(axis=2).T @ evaluator._weight
    return dict(zip(SEAT_NAMES, np.sqrt(ms).tolist()))


def weighted_acceleration_sensitivity(
    params: BusParameters | None = None,
    absorbers: Mapping[str, Absorber] | None = None,
    *,
    suspension_damping: bool = True,
    road: Any = None,
    n_freq: int | None = None,
    parameters: Sequence[str] | None = None,
    evaluator: SpectralEvaluator | None = None,
) -> SensitivityResult:
    """Analytic normalised sensitivities of each seat's Wk-weighted RMS acceleration.

    Parameters
    ----------
    params : BusParameters, optional
        The bus (the paper's by default).
    absorbers : mapping of seat name to Absorber, optional
        Absorbers fitted (none by default).
    suspension_damping : bool
        ``False`` for the undamped model (the suspension dampers' sensitivities are then 0).
    road : road object, optional
        ``busctrl.road.paper_road()`` by default.
    n_freq : int, optional
        Grid of the evaluator (default: :class:`~busctrl.design.coupling.SpectralEvaluator`'s).
    parameters : sequence of str, optional
        Field names to differentiate (default: every field).
    evaluator : SpectralEvaluator, optional
        Reuse one (its bus, road and grid win).

    Returns
    -------
    SensitivityResult
    """
    ev = evaluator or SpectralEvaluator(params, road=road, suspension_damping=suspension_damping, n_freq=n_freq)
    p = ev.params
    absorbers = check_absorbers(absorbers)
    names = tuple(f.name for f in dataclasses.fields(BusParameters)) if parameters is None else tuple(parameters)
    values = p.as_dict()
    unknown = [n for n in names if n not in values]
    if unknown:
        raise ParameterError(f"parameters: unknown BusParameters field(s) {unknown}")
    omega, dyn, r, force = _prepare(ev, p, absorbers)
    n_dof = dyn.shape[1]
    rhs = np.concatenate([np.broadcast_to(np.eye(n_dof)[:, :3], (omega.size, n_dof, 3)), force], axis=2)
    sol = np.linalg.solve(dyn, rhs)
    y, x = sol[:, :, :3], sol[:, :, 3:]  # adjoint vectors (D symmetric) and the track responses
    c = ev._wk  # (n_f,) weighted-acceleration factor on seat displacement
    h = x[:, :3, :] * c[:, None, None]  # (n_f, seat, track)
    ms = (np.abs(h) ** 2).sum(axis=2).T @ ev._weight  # (3,)
    jw = 1j * omega[:, None, None]
    out = np.zeros((len(names), 3))
    for i, name in enumerate(names):
        value = values[name]
        if value == 0.0:
            continue  # d ln a_w / d ln p = p · (...) = 0
        step = 1e-3 * abs(value)
        plus = _system(p.replace(**{name: value + step}), absorbers, ev.suspension_damping)
        minus = _system(p.replace(**{name: value - step}), absorbers, ev.suspension_damping)
        d_mass, d_damp, d_stiff, d_kr, d_cr = ((a - b) / (2 * step) for a, b in zip(plus, minus))
        d_dyn = d_stiff + jw * d_damp + jw**2 * d_mass
        d_force = np.einsum("dw,twn->ndt", d_kr, r) + jw * np.einsum("dw,twn->ndt", d_cr, r)
        if name in _WHEELBASE_FIELDS:  # d exp(−jω l/V)/dl on the rear wheels
            dr = r * (-1j * omega / ev.road.speed)[None, None, :]
            dr[:, :2] = 0.0
            k_r, c_r = _system(p, absorbers, ev.suspension_damping)[3:]
            d_force = d_force + np.einsum("dw,twn->ndt", k_r, dr) + jw * np.einsum("dw,twn->ndt", c_r, dr)
        residual = d_force - d_dyn @ x  # (n_f, n, 2)
        dx = np.einsum("nds,ndt->nst", y, residual)  # (n_f, seat, track)
        dms = (2.0 * np.real(np.conj(h) * dx * c[:, None, None])).sum(axis=2).T @ ev._weight
        out[i] = value * dms / (2.0 * ms)
    return SensitivityResult(parameters=names, values={n: values[n] for n in names},
                             units={n: BusParameters.units()[n] for n in names}, sensitivity=out,
                             weighted_rms_m_s2=dict(zip(SEAT_NAMES, np.sqrt(ms).tolist())))


def finite_difference_sensitivity(evaluator: SpectralEvaluator, name: str,
                                  absorbers: Mapping[str, Absorber] | None = None, *,
                                  relative_step: float = 1e-4) -> dict[str, float]:
    """``d ln a_w / d ln p`` of one parameter by central differences of the full-model RMS."""
    p = evaluator.params
    value = p.as_dict()[name]
    step = relative_step * abs(value)
    up = full_model_weighted_rms(evaluator, p.replace(**{name: value + step}), absorbers)
    down = full_model_weighted_rms(evaluator, p.replace(**{name: value - step}), absorbers)
    return {s: float(value * (np.log(up[s]) - np.log(down[s])) / (2 * step)) for s in SEAT_NAMES}
