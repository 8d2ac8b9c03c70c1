"""An H∞ seat controller: generalized plant, reduced design model, synthesis and its check.

Generalized plant
-----------------
:func:`generalized_plant` builds, from the road-driven bus
(:func:`busctrl.analysis.covariance.road_driven_system` of the seat-port bus), the partitioned plant
that :func:`control.hinfsyn` and :func:`control.h2syn` take::

    [z]   [P11 P12] [w]        w = [noise_left, noise_right, sensor_noise_<y1>, ...]
    [y] = [P21 P22] [u]        u = [force_<seat>]

* exogenous inputs ``w``: the road's unit-intensity white noises, then one unit-intensity
  noise per measured signal, scaled by that sensor's noise intensity ``std·√dt``
  (:class:`~busctrl.controllers.lqg.SensorNoise`, as :func:`~busctrl.controllers.lqg.lqg_closed_loop`
  models it);
* performance outputs ``z``: ``perf_aw_<seat>`` = ``weighted_acceleration · aw_<seat>``,
  ``perf_travel_<seat>`` = ``travel · travel_<seat>``, ``perf_force_<seat>`` =
  ``force · force_<seat>`` (weights of :class:`HinfWeights`, each in 1/(unit of its signal):
  the outputs are dimensionless);
* measured outputs ``y``: seat signals at the actuated seat (default ``a_<seat>`` [m/s²] and
  ``travel_<seat>`` [m]) plus their sensor noise;
* control input ``u``: the seat force ``force_<seat>`` [N].

``nmeas = len(y)`` and ``ncon = 1``. ``D22`` is *not* zero when the seat acceleration is
measured: the force acts on the seat mass directly, ``a_<seat> = … + force_<seat>/m_seat``,
so ``D22 = 1/m_seat`` [m/s² per N] in the acceleration row (zero in the travel and
travel-rate rows). :func:`control.h2syn` (SLICOT ``sb10hd``) assumes ``D22 = 0``. SLICOT's
``sb10ad`` behind :func:`control.hinfsyn` handles ``D22``: on the default design model its
controller for the plant with ``D22`` equals, to 1e-11 in the achieved norms, its controller
for the plant without ``D22`` put through the exact loop shift ``y0 = y − D22 u`` (design
``K0`` on ``y0``, then ``K = K0 (I + D22 K0)⁻¹``). This module's own synthesis
(:func:`central_controller`) needs ``D22 = 0`` and uses that loop shift; every loop is
checked on the full plant with ``D22`` in place (:func:`hinf_closed_loop`).

Synthesis
---------
:func:`hinf_design` does not take γ from :func:`control.hinfsyn`: SLICOT's ``sb10ad`` lowers
γ by bisection until the closed loop *loses stability*, not until the Riccati conditions
fail, and on this plant returns a γ its own controller does not achieve (paper's bus,
seat p1, default 30-state design model, measured with python-control 0.10.2 and slycot:
γ = 0.0562 returned, 0.172 achieved by its controller on the full 92-state plant).
Instead the optimal γ of the design model is found by bisection on the exact conditions
of Doyle, Glover, Khargonekar and Francis (1989)
(:func:`central_controller`: Hamiltonians without imaginary-axis eigenvalues, ``X, Y ≥ 0``,
``ρ(XY) < γ²``), and the central controller is built at 2 % above it (0.1 s per γ): at p1
γ_opt = 0.1036, γ = 0.1056, achieved on the full plant 0.1040.
``hinf_design(..., slicot_check=True)`` reports ``hinfsyn``'s figures alongside.

Reduced design model
--------------------
The full plant has ~80 states (Padé order 18 for the axle delay): ``hinfsyn`` on it takes
minutes. The design model uses a low Padé order (default 6) and balanced truncation
(:func:`control.balred`) of the scaled plant to ``order`` states (default 30). Two
reduction errors are reported, as H∞ norms (frequency sweep) of differences in the scaled
channels (measurements in units of their sensor-noise intensity): the balanced truncation
alone (design model minus reduced model; 0.0098 at p1, against γ ≈ 0.106) and the whole
reduction (full plant minus reduced model; ≈ 41 at p1, so nearly all of it from the
Padé-6 delay, amplified by the noise scaling of the measurements). What matters is the
loop: on the paper's bus the default design's γ and the norm achieved on the full plant agree within 2 % at every
seat, while Padé order 4 with 24 states gives +26 % at p1 (the peak moves to 8 Hz, where
a 4th-order Padé delay is wrong) and Padé 6 with 24 states −32 %.

Check
-----
The controller is closed around the *full* generalized plant (default Padé order, no
reduction) and the achieved H∞ norm from ``w`` to ``z`` is computed by a dense,
pole-resolving frequency sweep (:func:`hinf_norm`) and cross-checked with
:func:`control.linfnorm` (SLICOT ``ab13dd``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
import scipy.linalg

from busctrl.analysis.covariance import NOISE_INPUTS, check_stable, road_driven_system
from busctrl.controllers.lqg import SensorNoise
from busctrl.controllers.lqr import is_stable
from busctrl.errors import ParameterError
from busctrl.parallel import single_threaded_blas
from busctrl.road.profiles import paper_road

__all__ = ["HinfWeights", "HinfDesign", "MEASUREMENTS", "generalized_plant", "reduce_plant", "hinf_design",
           "hinf_closed_loop", "hinf_norm", "central_controller", "seat_device"]

#: Seat signals the controller may measure (seat-local names). ``a``, ``travel`` and ``a_base``
#: take their noise from :class:`~busctrl.controllers.lqg.SensorNoise`; ``v`` [m/s] and
#: ``travel_rate`` [m/s] need an explicit ``noise_std`` (SensorNoise has no velocity sensor).
MEASUREMENTS: tuple[str, ...] = ("a", "travel", "a_base", "v", "travel_rate")


@dataclass(frozen=True)
class HinfWeights:
    """Performance weights of the generalized plant, each in 1/(unit of its signal).

    The defaults are the square roots of the LQR's default weights
    (:class:`~busctrl.controllers.lqr.LQRWeights`): 1 per m/s² on ``aw``, √0.05 / 10 mm on
    the travel, √0.02 / 100 N on the force.

    Attributes
    ----------
    weighted_acceleration : float
        On ``aw_<seat>`` [1/(m/s²)].
    travel : float
        On ``travel_<seat>`` [1/m].
    force : float
        On ``force_<seat>`` [1/N]; must be > 0 (``D12`` of full column rank).
    """

    weighted_acceleration: float = 1.0
    travel: float = float(np.sqrt(0.05) / 0.01)
    force: float = float(np.sqrt(0.02) / 100.0)

    def __post_init__(self) -> None:
        for name in ("weighted_acceleration", "travel", "force"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ParameterError(f"HinfWeights.{name} = {v!r}: must be a finite number >= 0 "
                                     "(1/unit of the signal)")
        if not self.force > 0:
            raise ParameterError(f"HinfWeights.force = {self.force!r} 1/N: must be > 0 (D12 needs full rank)")


def _finite(x: float) -> float | None:
    """``x``, or ``None`` (JSON ``null``) if it is not finite (an unstable loop has no H∞ norm)."""
    return float(x) if np.isfinite(x) else None


def _noise_intensity(kind: str, noise: SensorNoise, noise_std: Mapping[str, float]) -> float:
    """Noise intensity ``std·√dt`` of a measured seat signal (``noise_std`` first, then ``noise``)."""
    if kind in noise_std:
        std = float(noise_std[kind])
        if not (np.isfinite(std) and std > 0):
            raise ParameterError(f"noise_std[{kind!r}] = {noise_std[kind]!r}: expected a positive RMS noise "
                                 "in the signal's unit (m/s² for a, m for travel, m/s for v and travel_rate)")
    elif kind in ("a", "travel", "a_base"):
        std = noise.std(kind)
    else:
        raise ParameterError(f"measurement {kind!r}: give its sensor noise RMS as noise_std={{{kind!r}: ...}} "
                             "[m/s] (SensorNoise has no velocity sensor)")
    return std * np.sqrt(noise.dt)


def generalized_plant(plant: ct.StateSpace, seat: str, *, measurements: Sequence[str] = ("a", "travel"),
                      weights: HinfWeights | None = None, noise: SensorNoise | None = None,
                      noise_inputs: Sequence[str] = NOISE_INPUTS,
                      noise_std: Mapping[str, float] | None = None) -> ct.StateSpace:
    """The partitioned plant ``(w, u) -> (z, y)`` for :func:`control.hinfsyn` (see the module docstring).

    Parameters
    ----------
    plant : control.StateSpace
        Road-driven bus (:func:`busctrl.analysis.covariance.road_driven_system` of
        :func:`~busctrl.controllers.devices.seat_port_bus`): inputs ``noise_left``,
        ``noise_right``, ``force_<seat>``; outputs ``aw_<seat>``, ``travel_<seat>`` and the
        measured seat signals.
    seat : str
        The actuated (and measured) seat.
    measurements : sequence of str
        Seat-local signals measured at ``seat`` (from :data:`MEASUREMENTS`).
    weights : HinfWeights, optional
    noise : SensorNoise, optional
        Sensor noise RMS at its sample rate; the intensity is ``std·√dt``.
    noise_inputs : sequence of str
        The road's unit-intensity white noises.
    noise_std : mapping, optional
        RMS sensor noise per measurement at ``noise``'s sample rate, in the signal's unit;
        overrides ``noise`` and is required for ``v`` and ``travel_rate``.

    Returns
    -------
    control.StateSpace
        Inputs ``noise_left``, ``noise_right``, ``sensor_noise_<y>`` (per measurement),
        ``force_<seat>``; outputs ``perf_aw_<seat>``, ``perf_travel_<seat>``,
        ``perf_force_<seat>``, then the measurements ``<signal>_<seat>``; the plant's states.
        Attributes ``nmeas`` (number of measurements), ``ncon`` (1), ``nexo``, ``nperf``,
        ``D22`` (ndarray, shape (nmeas, 1), [unit of y per N]) and ``seat``.
    """
    weights = HinfWeights() if weights is None else weights
    noise = SensorNoise() if noise is None else noise
    bad = [m for m in measurements if m not in MEASUREMENTS]
    if bad or not measurements or len(set(measurements)) != len(measurements):
        raise ParameterError(f"measurements = {list(measurements)!r}: expected distinct seat signals from "
                             f"{list(MEASUREMENTS)}")
    force = f"force_{seat}"
    labels_in, labels_out = list(plant.input_labels), list(plant.output_labels)
    if force not in labels_in:
        raise ParameterError(f"seat = {seat!r}: the plant has no input {force!r}")
    y_names = [f"{m}_{seat}" for m in measurements]
    need = [f"aw_{seat}", f"travel_{seat}", *y_names]
    missing = [n for n in need if n not in labels_out] + [n for n in noise_inputs if n not in labels_in]
    if missing:
        raise ParameterError(f"plant lacks the signals {missing} (build it with road_driven_system)")
    A, B, C, D = (np.asarray(m, float) for m in (plant.A, plant.B, plant.C, plant.D))
    iw = [labels_in.index(n) for n in noise_inputs]
    iu = labels_in.index(force)
    i_aw, i_tr = labels_out.index(f"aw_{seat}"), labels_out.index(f"travel_{seat}")
    iy = [labels_out.index(n) for n in y_names]
    ny, nw = len(iy), len(iw)
    n_noise = np.diag([_noise_intensity(m, noise, noise_std or {}) for m in measurements])
    B1 = np.hstack([B[:, iw], np.zeros((A.shape[0], ny))])
    B2 = B[:, [iu]]
    C1 = np.vstack([weights.weighted_acceleration * C[i_aw], weights.travel * C[i_tr], np.zeros(A.shape[0])])
    D11 = np.vstack([weights.weighted_acceleration * D[i_aw, iw], weights.travel * D[i_tr, iw], np.zeros(nw)])
    D11 = np.hstack([D11, np.zeros((3, ny))])
    D12 = np.array([[weights.weighted_acceleration * D[i_aw, iu]], [weights.travel * D[i_tr, iu]],
                    [weights.force]])
    C2 = C[iy]
    D21 = np.hstack([D[np.ix_(iy, iw)], n_noise])
    D22 = D[np.ix_(iy, [iu])]
    P = ct.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]), np.block([[D11, D12], [D21, D22]]),
              inputs=[*noise_inputs, *[f"sensor_noise_{n}" for n in y_names], force],
              outputs=[f"perf_aw_{seat}", f"perf_travel_{seat}", f"perf_force_{seat}", *y_names],
              states=list(plant.state_labels), name=f"generalized_plant_{seat}")
    _attach(P, seat, ny, nw + ny, D22)
    return P


def _attach(P: ct.StateSpace, seat: str, nmeas: int, nexo: int, D22: np.ndarray) -> None:
    P.seat, P.nmeas, P.ncon, P.nexo, P.nperf, P.D22 = seat, nmeas, 1, nexo, P.noutputs - nmeas, D22


def _copy_labels(sys: ct.StateSpace, like: ct.StateSpace, name: str) -> ct.StateSpace:
    """``sys`` with ``like``'s input and output names (balred and friends drop them)."""
    out = ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=list(like.input_labels), outputs=list(like.output_labels),
                name=name)
    _attach(out, like.seat, like.nmeas, like.nexo, np.asarray(out.D)[like.nperf:, like.nexo:])
    return out


def _scalings(P: ct.StateSpace) -> tuple[np.ndarray, np.ndarray]:
    """Input and output scale factors that make every channel of ``P`` dimensionless.

    ``u`` in units of ``1/weights.force`` (so that ``perf_force = u_n``), each measurement in
    units of its sensor noise intensity (so that its noise enters with gain 1).
    """
    D = np.asarray(P.D, float)
    su = np.ones(P.ninputs)
    su[P.nexo:] = 1.0 / D[P.nperf - 1, P.nexo:]  # force weight
    sy = np.ones(P.noutputs)
    sy[P.nperf:] = np.diag(D[P.nperf:, P.nexo - P.nmeas:P.nexo])  # sensor noise intensities
    return su, sy


def _scaled(P: ct.StateSpace, su: np.ndarray, sy: np.ndarray) -> ct.StateSpace:
    out = ct.ss(P.A, np.asarray(P.B) * su, np.asarray(P.C) / sy[:, None],
                np.asarray(P.D) * su[None, :] / sy[:, None], inputs=list(P.input_labels),
                outputs=list(P.output_labels), states=list(P.state_labels), name=P.name)
    _attach(out, P.seat, P.nmeas, P.nexo, np.asarray(out.D)[P.nperf:, P.nexo:])
    return out


def hinf_norm(sys: ct.StateSpace, *, n_grid: int = 2000, f_range_hz: tuple[float, float] = (1e-3, 1e3)
              ) -> tuple[float, float]:
    """Peak largest singular value of a stable ``sys`` over frequency, and where: ``(norm, omega_rad_s)``.

    A log grid of ``n_grid`` points over ``f_range_hz`` plus, for every pole ``p`` with
    ``|Im p|`` in range, the points ``|Im p| + k·|Re p|`` (``k`` in −2…2) that resolve its
    resonance; the best point is then refined by golden-section search between its
    neighbours.
    """
    check_stable(sys)
    A = np.asarray(sys.A, float)
    lo, hi = 2 * np.pi * np.asarray(f_range_hz, float)
    grid = [np.geomspace(lo, hi, n_grid), [0.0]]
    p = np.linalg.eigvals(A)
    for k in (-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0):
        w = np.abs(p.imag) + k * np.abs(p.real)
        grid.append(w[(w > lo) & (w < hi)])
    omega = np.unique(np.concatenate(grid))
    _, B, C, D = _ssdata(sys)
    eye = np.eye(A.shape[0])

    def sigma(w: float | np.ndarray) -> np.ndarray:
        # C (jωI − A)⁻¹ B + D by dense LU solves (no eigenvectors: the plant's are ill-conditioned)
        w = np.atleast_1d(np.asarray(w, float))
        out = []
        for i in range(0, len(w), 128):
            M = 1j * w[i:i + 128, None, None] * eye[None] - A[None]
            H = C[None] @ np.linalg.solve(M, np.broadcast_to(B, (len(M), *B.shape))) + D[None]
            out.append(np.linalg.svd(H, compute_uv=False)[:, 0])
        return np.concatenate(out)

    with single_threaded_blas():  # small LU solves: threads only contend
        s = sigma(omega)
        j = int(np.argmax(s))
        a, b = omega[max(j - 1, 0)], omega[min(j + 1, len(omega) - 1)]
        g = (np.sqrt(5) - 1) / 2
        for _ in range(40):
            c, d = b - g * (b - a), a + g * (b - a)
            if sigma(c)[0] > sigma(d)[0]:
                b = d
            else:
                a = c
        w_best = 0.5 * (a + b)
        s_best = float(sigma(w_best)[0])
    return (s_best, float(w_best)) if s_best >= s[j] else (float(s[j]), float(omega[j]))


def reduce_plant(P: ct.StateSpace, order: int, *, error: bool = True) -> tuple[ct.StateSpace, float]:
    """Balanced truncation of ``P`` to ``order`` states, in the scaled channels; names kept.

    Returns ``(P_red, error)`` with ``P_red`` in physical units and ``error`` the H∞ norm of
    ``P − P_red`` in the dimensionless channels of :func:`_scalings` (by :func:`hinf_norm`;
    NaN if ``error`` is False).
    """
    su, sy = _scalings(P)
    Ps = _scaled(P, su, sy)
    if not (isinstance(order, (int, np.integer)) and 0 < order < P.nstates):
        raise ParameterError(f"order = {order!r}: expected an integer between 1 and {P.nstates - 1} states")
    Rs = ct.balred(Ps, int(order))
    err = hinf_norm(_plain_ss(Ps) - _plain_ss(Rs))[0] if error else float("nan")
    R = ct.ss(Rs.A, np.asarray(Rs.B) / su, np.asarray(Rs.C) * sy[:, None],
              np.asarray(Rs.D) / su[None, :] * sy[:, None])
    return _copy_labels(R, P, f"{P.name}_reduced"), float(err)


@dataclass(frozen=True)
class HinfDesign:
    """An H∞ seat controller and its check on the full plant.

    Attributes
    ----------
    controller : control.StateSpace
        From the measured signals (``<signal>_<seat>``, physical units) to ``force_<seat>`` [N].
    seat : str
    measurements : tuple of str
        Seat-local measured signals.
    gamma : float
        The γ of the central controller (dimensionless): ``(1 + margin)`` times the optimal γ of the
        reduced design model, found by bisection on the exact conditions (:func:`central_controller`);
        not :func:`control.hinfsyn`'s (that one is in ``slicot`` when asked for).
    achieved_norm : float
        H∞ norm of the full closed loop ``w -> z`` (:func:`hinf_norm`).
    achieved_norm_linfnorm : float
        The same by :func:`control.linfnorm` (SLICOT ``ab13dd``), as a cross-check (NaN
        unless requested).
    peak_frequency_hz : float
        Where the full loop's peak is.
    reduced_order, full_order : int
        States of the design model and of the full generalized plant.
    pade_order : int
        Padé order of the design model's axle delays.
    reduction_error : float
        H∞ norm of (full − reduced) generalized plant in scaled channels (Padé order and truncation).
    stable : bool
        The full closed loop (plant and controller) is strictly stable.
    max_pole_real_rad_s : float
        Largest real part of the full closed loop's poles.
    gamma_optimal : float
        The smallest γ achievable on the design model (bisection); ``gamma`` is a margin above it.
    slicot : dict
        With ``slicot_check``: :func:`control.hinfsyn`'s γ on the same design model and the
        H∞ norm its controller achieves on the full plant.
    truncation_error : float
        H∞ norm of (design model − reduced model) in scaled channels: the balanced truncation alone.
    weights : HinfWeights
    """

    controller: ct.StateSpace
    seat: str
    measurements: tuple[str, ...]
    gamma: float
    achieved_norm: float
    achieved_norm_linfnorm: float
    peak_frequency_hz: float
    reduced_order: int
    full_order: int
    pade_order: int
    reduction_error: float
    stable: bool
    max_pole_real_rad_s: float
    gamma_optimal: float = float("nan")
    slicot: dict[str, float] = field(default_factory=dict)
    truncation_error: float = float("nan")
    weights: HinfWeights = field(default_factory=HinfWeights)

    def details(self) -> dict[str, Any]:
        """Plain JSON numbers for a comparison's ``details``."""
        out = {"seat": self.seat, "measurements": [f"{m}_{self.seat}" for m in self.measurements],
               "gamma": self.gamma, "achieved_hinf_norm": _finite(self.achieved_norm),
               "gamma_vs_achieved_percent": _finite(100.0 * (self.achieved_norm / self.gamma - 1.0)),
               "peak_frequency_hz": _finite(self.peak_frequency_hz), "reduced_order": self.reduced_order,
               "full_order": self.full_order, "design_pade_order": self.pade_order,
               "reduction_error_hinf": self.reduction_error,
               "truncation_error_hinf": _finite(self.truncation_error), "controller_states": self.controller.nstates,
               "max_pole_real_rad_s": self.max_pole_real_rad_s, "gamma_optimal": self.gamma_optimal,
               **self.slicot, "weights": dict(self.weights.__dict__)}
        if np.isfinite(self.achieved_norm_linfnorm):
            out["achieved_hinf_norm_linfnorm"] = self.achieved_norm_linfnorm
        return out


def hinf_closed_loop(P: ct.StateSpace, K: ct.StateSpace) -> ct.StateSpace:
    """Lower LFT of the generalized plant ``P`` (with its ``D22``) and controller ``K`` (``y -> u``).

    ``u = Ck xk + Dk y``, ``y = C2 x + D21 w + D22 u``: the algebraic loop is solved
    exactly (``(I − Dk D22)`` must be invertible). States ``[x, xk]``; inputs ``w``, outputs ``z``.
    """
    ne, nz, nm = P.nexo, P.nperf, P.nmeas
    A, B, C, D = (np.asarray(m, float) for m in (P.A, P.B, P.C, P.D))
    B1, B2, C1, C2 = B[:, :ne], B[:, ne:], C[:nz], C[nz:]
    D11, D12, D21, D22 = D[:nz, :ne], D[:nz, ne:], D[nz:, :ne], D[nz:, ne:]
    Ak, Bk, Ck, Dk = (np.asarray(m, float) for m in (K.A, K.B, K.C, K.D))
    if Bk.shape[1] != nm or Ck.shape[0] != B2.shape[1]:
        raise ParameterError(f"controller has {Bk.shape[1]} inputs and {Ck.shape[0]} outputs; the plant "
                             f"{nm} measurements and {B2.shape[1]} controls")
    M = np.linalg.inv(np.eye(B2.shape[1]) - Dk @ D22)  # u = M (Ck xk + Dk C2 x + Dk D21 w)
    Ux, Uk, Uw = M @ Dk @ C2, M @ Ck, M @ Dk @ D21
    Yx, Yk, Yw = C2 + D22 @ Ux, D22 @ Uk, D21 + D22 @ Uw
    Acl = np.block([[A + B2 @ Ux, B2 @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
    Bcl = np.vstack([B1 + B2 @ Uw, Bk @ Yw])
    Ccl = np.hstack([C1 + D12 @ Ux, D12 @ Uk])
    Dcl = D11 + D12 @ Uw
    return ct.ss(Acl, Bcl, Ccl, Dcl, inputs=list(P.input_labels[:ne]), outputs=list(P.output_labels[:nz]),
                 name="hinf_closed_loop")


def _without_D22(P: ct.StateSpace) -> ct.StateSpace:
    D = np.array(P.D, float)
    D[P.nperf:, P.nexo:] = 0.0
    out = ct.ss(P.A, P.B, P.C, D, inputs=list(P.input_labels), outputs=list(P.output_labels), name=P.name)
    _attach(out, P.seat, P.nmeas, P.nexo, np.zeros_like(P.D22))
    return out


def _riccati_hinf(Hm: np.ndarray, n: int) -> np.ndarray | None:
    """Stabilising solution of an H∞ Riccati equation from its Hamiltonian (ordered Schur form).

    ``None`` if the Hamiltonian has eigenvalues on (within ``1e-9·‖H‖`` of) the imaginary
    axis or the stable subspace is not a graph (``U1`` singular).
    """
    lam = np.linalg.eigvals(Hm)
    if np.min(np.abs(lam.real)) < 1e-9 * np.linalg.norm(Hm, 1):
        return None
    _T, Z, sdim = scipy.linalg.schur(Hm, sort="lhp")
    if sdim != n:
        return None
    U1, U2 = Z[:n, :n], Z[n:, :n]
    if np.linalg.cond(U1) > 1e12:
        return None
    X = np.linalg.solve(U1.T, U2.T).T  # U2 U1⁻¹
    return (X + X.T) / 2


def central_controller(Ps: ct.StateSpace, gamma: float) -> ct.StateSpace | None:
    """The central H∞ controller of a normalised plant at level ``gamma``, or ``None`` if γ is not achievable.

    The plant must be in the normalised form of Doyle, Glover, Khargonekar and Francis (1989):
    ``D11 = 0``, ``D22 = 0``, ``D12ᵀ [C1 D12] = [0 I]``, ``D21 [B1ᵀ D21ᵀ] = [0 I]`` (the
    generalized plant of this module after :func:`_scalings`, with ``D22`` removed). γ is
    achievable iff the two Hamiltonians have no imaginary-axis eigenvalues, their
    stabilising solutions ``X, Y ≥ 0`` and ``ρ(XY) < γ²``; the controller (``y -> u``,
    strictly proper) is ``ẋk = (A + γ⁻² B1 B1ᵀ X + B2 F + Z L C2) xk − Z L y``, ``u = F xk``,
    with ``F = −B2ᵀ X``, ``L = −Y C2ᵀ``, ``Z = (I − γ⁻² Y X)⁻¹``.
    """
    A, B, C, _D = _ssdata(Ps)
    ne, nz, n = Ps.nexo, Ps.nperf, A.shape[0]
    B1, B2, C1, C2 = B[:, :ne], B[:, ne:], C[:nz], C[nz:]
    g2 = float(gamma) ** 2
    X = _riccati_hinf(np.block([[A, B1 @ B1.T / g2 - B2 @ B2.T], [-C1.T @ C1, -A.T]]), n)
    Y = None if X is None else _riccati_hinf(np.block([[A.T, C1.T @ C1 / g2 - C2.T @ C2], [-B1 @ B1.T, -A]]), n)
    if X is None or Y is None:
        return None
    tol = 1e-9
    if (np.min(np.linalg.eigvalsh(X)) < -tol * np.max(np.abs(X))
            or np.min(np.linalg.eigvalsh(Y)) < -tol * np.max(np.abs(Y))
            or np.max(np.abs(np.linalg.eigvals(X @ Y))) >= g2 * (1 - 1e-9)):
        return None
    Z = np.linalg.inv(np.eye(n) - Y @ X / g2)
    F, L = -B2.T @ X, -Y @ C2.T
    Ak = A + B1 @ B1.T @ X / g2 + B2 @ F + Z @ L @ C2
    return ct.ss(Ak, -Z @ L, F, np.zeros((F.shape[0], L.shape[1])))


def _check_normalised(Ps: ct.StateSpace) -> None:
    _A, B, C, D = _ssdata(Ps)
    ne, nz = Ps.nexo, Ps.nperf
    B1, C1 = B[:, :ne], C[:nz]
    D11, D12, D21, D22 = D[:nz, :ne], D[:nz, ne:], D[nz:, :ne], D[nz:, ne:]
    scale = max(1.0, float(np.max(np.abs(D))))
    for what, M, ref in (("D11", D11, 0), ("D22", D22, 0), ("D12ᵀD12 − I", D12.T @ D12, np.eye(D12.shape[1])),
                         ("D21D21ᵀ − I", D21 @ D21.T, np.eye(D21.shape[0])), ("D12ᵀC1", D12.T @ C1, 0),
                         ("B1D21ᵀ", B1 @ D21.T, 0)):
        if np.max(np.abs(M - ref)) > 1e-9 * scale * max(1.0, float(np.max(np.abs(M)))):
            raise ParameterError(f"generalized plant is not in the normalised H-infinity form: {what} != 0 "
                                 "(a measurement with road-noise feedthrough, or a performance output fed "
                                 "through by the force?)")


def _gamma_iteration(Ps: ct.StateSpace, rtol: float = 2e-3) -> float:
    """Smallest achievable γ of the normalised plant, by bisection on :func:`central_controller`."""
    hi = 1.0
    while central_controller(Ps, hi) is None:
        hi *= 4.0
        if hi > 1e12:
            raise ParameterError("no H-infinity controller found for any gamma up to 1e12: is the plant "
                                 "stabilisable and detectable from the seat force and the measurements?")
    lo = 0.0
    while lo == 0.0 or hi / lo > 1.0 + rtol:
        mid = hi / 4.0 if lo == 0.0 else np.sqrt(lo * hi)
        if mid < 1e-12:
            return hi
        if central_controller(Ps, mid) is None:
            lo = mid
        else:
            hi = mid
    return hi


def hinf_design(bus: ct.StateSpace, seat: str, *, measurements: Sequence[str] = ("a", "travel"),
                weights: HinfWeights | None = None, noise: SensorNoise | None = None,
                design_pade_order: int = 6, order: int = 30, margin: float = 0.02, road: Any = None,
                full_plant: ct.StateSpace | None = None, cross_check: bool = False,
                slicot_check: bool = False) -> HinfDesign:
    """Design an H∞ seat controller on a reduced model and check it on the full plant.

    Steps: the generalized plant (:func:`generalized_plant`) of the road-driven bus with
    Padé order ``design_pade_order``; balanced truncation to ``order`` states
    (:func:`reduce_plant`); scaling to the normalised form; the optimal γ of the reduced
    model by bisection (:func:`central_controller`) and the central controller at
    ``γ = (1 + margin)·γ_opt`` (a slightly suboptimal controller is well conditioned; at
    γ_opt itself the Riccati solutions blow up); ``D22`` put back by the loop shift; the
    loop closed around the *full* generalized plant and its H∞ norm computed by
    :func:`hinf_norm` (and, with ``cross_check``, :func:`control.linfnorm`).

    Why not :func:`control.hinfsyn` alone: see the module docstring (its γ on the default
    design model is 0.058; its controller achieves 0.118 there and 0.167 on the full plant).
    With ``slicot_check`` its figures are computed and reported alongside.

    Parameters
    ----------
    bus : control.StateSpace
        The bus with its road inputs (:func:`~busctrl.controllers.devices.seat_port_bus`,
        outputs possibly restricted to the reported seats); the road-driven plants are
        built from it by :func:`busctrl.analysis.covariance.road_driven_system`.
    seat : str
        Actuated and measured seat.
    measurements, weights, noise
        As for :func:`generalized_plant`.
    design_pade_order : int
        Padé order of the axle delays in the design model.
    order : int
        States of the balanced-truncated design model.
    margin : float
        Relative γ margin above the optimum of the design model (>= 0).
    road : road object, optional
        The paper's road by default (:func:`busctrl.road.profiles.paper_road`).
    full_plant : control.StateSpace, optional
        The full road-driven plant (default Padé orders), if already built.
    cross_check : bool
        Also compute the full loop's H∞ norm by :func:`control.linfnorm` (SLICOT ``ab13dd``,
        about 10 s on the ~110-state loop); otherwise ``achieved_norm_linfnorm`` is NaN.
    slicot_check : bool
        Also run :func:`control.hinfsyn` on the design model (seconds) and report its γ and
        the H∞ norm its controller achieves on the full plant.

    Returns
    -------
    HinfDesign

    Raises
    ------
    ParameterError
        For a bad ``margin`` / ``order`` or if no stabilising controller exists.
    """
    if not (np.isfinite(margin) and margin >= 0):
        raise ParameterError(f"margin = {margin!r}: expected a finite relative gamma margin >= 0")
    road = paper_road() if road is None else road
    meas = tuple(measurements)
    kw: dict[str, Any] = {"measurements": meas, "weights": weights, "noise": noise}
    full = road_driven_system(bus, road) if full_plant is None else full_plant
    P_full = generalized_plant(full, seat, **kw)
    P_design = generalized_plant(road_driven_system(bus, road, pade_order=int(design_pade_order)), seat, **kw)
    P_red, truncation_error = reduce_plant(P_design, order)
    su, sy = _scalings(P_full)
    reduction_error, _ = hinf_norm(_plain_ss(_scaled(P_full, su, sy)) - _plain_ss(_scaled(P_red, su, sy)))
    Ps = _scaled(_without_D22(P_red), su, sy)
    _check_normalised(Ps)
    gamma_opt = _gamma_iteration(Ps)
    gamma = gamma_opt * (1.0 + margin)
    Kn = central_controller(Ps, gamma)
    if Kn is None:  # admissibility is monotone in exact arithmetic; allow for rounding
        gamma *= 1.01
        Kn = central_controller(Ps, gamma)
    if Kn is None:
        raise ParameterError(f"no H-infinity controller at gamma = {gamma:.4g} for seat {seat!r}")
    K = _physical_controller(Kn, P_full, su, sy, seat, meas)
    cl = hinf_closed_loop(P_full, K)
    poles = np.linalg.eigvals(np.asarray(cl.A, float))
    stable = is_stable(cl)
    achieved, w_peak, cross = float("inf"), float("nan"), float("nan")
    if stable:
        achieved, w_peak = hinf_norm(cl)
        if cross_check:
            cross = float(ct.linfnorm(cl)[0])
    slicot: dict[str, float] = {}
    if slicot_check:
        Kd, _, g_sl, _ = ct.hinfsyn(Ps, P_red.nmeas, P_red.ncon)
        cl_d = hinf_closed_loop(P_full, _physical_controller(Kd, P_full, su, sy, seat, meas))
        slicot = {"hinfsyn_gamma": float(g_sl),
                  "hinfsyn_achieved_hinf_norm": hinf_norm(cl_d)[0] if is_stable(cl_d) else float("inf")}
    return HinfDesign(K, seat, meas, float(gamma), float(achieved), cross, w_peak / (2 * np.pi),
                      int(P_red.nstates), int(P_full.nstates), int(design_pade_order), float(reduction_error),
                      stable, float(np.max(poles.real)), float(gamma_opt), slicot, float(truncation_error),
                      HinfWeights() if weights is None else weights)


def _plain_ss(sys: ct.StateSpace) -> ct.StateSpace:
    return ct.ss(*_ssdata(sys))


def _physical_controller(Kn: ct.StateSpace, P: ct.StateSpace, su: np.ndarray, sy: np.ndarray, seat: str,
                         meas: Sequence[str]) -> ct.StateSpace:
    """``Kn`` (scaled, designed without ``D22``) in physical units, ``D22`` put back by the loop shift."""
    su_u, sy_y = su[P.nexo:], sy[P.nperf:]
    K0 = ct.ss(Kn.A, np.asarray(Kn.B) / sy_y[None, :], np.asarray(Kn.C) * su_u[:, None],
               np.asarray(Kn.D) * su_u[:, None] / sy_y[None, :])
    # u = K0 (y − D22 u)  =>  K = K0 (I + D22 K0)⁻¹: negative feedback of D22 around K0
    K = ct.feedback(K0, ct.ss([], [], [], P.D22), sign=-1)
    return ct.ss(K.A, K.B, K.C, K.D, inputs=[f"{m}_{seat}" for m in meas], outputs=[f"force_{seat}"],
                 name=f"hinf_{seat}")


def _ssdata(sys: ct.StateSpace) -> tuple[np.ndarray, ...]:
    return tuple(np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))


def seat_device(design: HinfDesign) -> ct.StateSpace:
    """The controller as a seat device system: seat-local inputs (``a``, ``travel``...), output ``force``."""
    K = design.controller
    return ct.ss(K.A, K.B, K.C, K.D, inputs=list(design.measurements), outputs=["force"], name="hinf")
