"""Road-driven state-space model of the bus, stationary covariance and H2 norms.

:func:`road_driven_system` puts the road in front of the bus as linear systems driven by
white noise, and ISO 2631-1 Wk filters behind its seat accelerations::

    noise_left  ─► G(s) ─► road_<front>_left ─┬───────────────► bus ─► z_s, a_s, ...
                                              ├► Padé(τ_2) ─► road_<axle 2>_left
                                              └► Padé(τ_3) ─► road_<axle 3>_left ...
    noise_right ─► G(s) ─► road_<front>_right ─┬ ... (the same for the right track)
    force_<seat> ──────────────────────────────────────────►     a_s ─► Wk(s) ─► aw_s

(each road signal with its rate ``road_rate_<wheel>``). ``G`` is
:func:`busctrl.road.shaping.road_shaping_filter` (left and right tracks independent, each its
own copy), each axle behind the front-most one gets its own Padé approximation of its
delay ``τ_a = (x_front − x_a)/V`` (:func:`busctrl.road.shaping.wheelbase_delay`), and ``Wk``
:func:`busctrl.analysis.comfort.wk_filter`. The noises are **unit-intensity** white noise
(``E[w(t)w(t+τ)ᵀ] = I δ(τ)``), so the stationary state covariance solves

.. math::

    A X + X A^T + B_w B_w^T = 0 \\qquad (\\text{control.lyap}),

and an output ``y = C x`` has variance ``C X Cᵀ``: the two-sided integral
``∫|H(jω)|² dω/2π``, i.e. the squared H2 norm from the noises to ``y``.

Band limiting
-------------
The road PSD is defined on its band only (0.5–50 Hz for the paper) and the spectral
method (:mod:`busctrl.analysis.spectral`) integrates over that band. :func:`stationary_covariance`
with ``band_hz`` returns the covariance of the same process restricted to the band, from
the frequency-limited Gramian (Gawronski, *Advanced Structural Dynamics and Active
Control of Structures*, 2004, §2.8):

.. math::

    X_{[\\omega_1, \\omega_2]} = (S_2 - S_1) X + X (S_2 - S_1)^T,\\qquad
    S(\\omega) = \\operatorname{Re} \\frac{j}{2\\pi}
        \\log\\big((A + j\\omega I)(A - j\\omega I)^{-1}\\big),

with ``X`` from :func:`control.lyap`. So both methods integrate the same band; they differ
only by the shaping filter's fit error and the Padé phase error.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import control as ct
import numpy as np
import scipy.linalg

from busctrl.analysis.comfort import wk_filter
from busctrl.analysis.seatstats import SeatStatistics
from busctrl.errors import ParameterError
from busctrl.metrics import (
    ACCELERATION_RMS,
    DISPLACEMENT_RMS,
    ROAD_BAND,
    TRAVEL_RMS,
    WEIGHTED_ACCELERATION_RMS,
    StationaryRMS,
)
from busctrl.model.bus import BusLike, bus_system
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.inputs import road_inputs, vehicle_of
from busctrl.road.shaping import (
    DEFAULT_PADE_FREQUENCY_HZ,
    DEFAULT_SHAPING_ORDER,
    check_road,
    delay_phase_error_deg,
    fit_road_psd,
    pade_order_for,
    road_shaping_filter,
    wheelbase_delay,
)
from busctrl.signals import describe_system, signal_indices

__all__ = [
    "NOISE_INPUTS",
    "road_driven_system",
    "stationary_covariance",
    "output_covariance",
    "output_rms",
    "h2_norm",
    "check_stable",
    "covariance_seat_rms",
    "covariance_model_summary",
]

#: Names of the white-noise inputs of :func:`road_driven_system` (unit intensity).
NOISE_INPUTS: tuple[str, ...] = ("noise_left", "noise_right")

# An eigenvalue with real part above -_MARGIN·max(1, |λ|) counts as marginal.
_MARGIN = 1e-10


def _track_delay(delay: ct.StateSpace, front: str, rear: str, name: str) -> ct.StateSpace:
    """The delay applied to a road displacement and, exactly, to its rate.

    With ``x' = A x + B r``, ``r_d = C x + D r`` the delayed rate is
    ``ṙ_d = C A x + C B r + D ṙ`` (no differentiation of noise: ``r`` is the shaping
    filter's output, whose rate is its own strictly proper output ``ṙ``).
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (delay.A, delay.B, delay.C, delay.D))
    Bx = np.hstack([B, np.zeros_like(B)])
    Cx = np.vstack([C, C @ A])
    Dx = np.array([[D[0, 0], 0.0], [(C @ B)[0, 0], D[0, 0]]])
    return ct.ss(A, Bx, Cx, Dx, inputs=[f"road_{front}", f"road_rate_{front}"],
                 outputs=[f"road_{rear}", f"road_rate_{rear}"],
                 states=[f"x{k + 1}" for k in range(A.shape[0])], name=name)


def _relabel(sys: ct.StateSpace, *, inputs: list[str], outputs: list[str], name: str) -> ct.StateSpace:
    # interconnect prefixes each state with its block's name: road_left_x1, wk_p1_x2, ...
    return ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=inputs, outputs=outputs,
                 states=[f"x{k + 1}" for k in range(sys.nstates)], name=name)


def road_driven_system(
    bus: BusLike | ct.StateSpace,
    road: object,
    *,
    vehicle: Vehicle | None = None,
    pade_order: int | None = None,
    shaping_order: int = DEFAULT_SHAPING_ORDER,
    name: str = "road_driven_bus",
) -> ct.StateSpace:
    """The bus driven by white noise through the road shaping filters and axle delays.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, control.StateSpace, optional
        The bus (:class:`~busctrl.Bus`; a vehicle is built into one, ``None`` is the paper's
        bus), or a system with its signals (inputs ``road_<wheel>``, ``road_rate_<wheel>``,
        ``force_<seat>``; outputs including ``a_<seat>``), e.g. a closed loop.
    road : road object
        ``.psd``, ``.band_hz``, ``.speed`` (:mod:`busctrl.road.profiles`), e.g.
        :func:`busctrl.road.profiles.paper_road`.
    vehicle : Vehicle, optional
        Where the axles are; by default the bus's (needed only for a system that lost it).
    pade_order : int, optional
        Order of every Padé delay; by default each axle's own
        :func:`busctrl.road.shaping.pade_order_for` (phase error below 1° up to 15 Hz: order
        18 for the paper's 5.65 m at 80 km/h).
    shaping_order : int
        Poles of each road shaping filter.
    name : str
        Name of the system.

    Returns
    -------
    control.StateSpace
        Inputs ``noise_left``, ``noise_right`` (unit-intensity white noise), then
        ``force_<seat>`` [N]. Outputs: every output of ``bus``, then ``aw_<seat>``
        (Wk-weighted seat acceleration [m/s²]) for each seat, then the road signals
        ``road_<wheel>`` [m] and ``road_rate_<wheel>`` [m/s]. States: the bus's, then
        ``road_left_x*``, ``road_right_x*``, ``delay_<axle>_left_x*``,
        ``delay_<axle>_right_x*``, ``wk_<seat>_x*``. Attributes (lost if the system is
        transformed): ``vehicle``, ``shaping_fit`` (:class:`busctrl.road.shaping.ShapingFit`),
        ``pade_order`` (per delayed axle), ``band_hz``.

    Examples
    --------
    >>> from busctrl import Bus
    >>> from busctrl.road.profiles import paper_road
    >>> from busctrl.analysis.covariance import road_driven_system, output_rms
    >>> sys = road_driven_system(Bus(), paper_road())
    >>> sys.input_labels[:2]
    ['noise_left', 'noise_right']
    >>> rms = output_rms(sys, ["aw_driver"], band_hz=(0.5, 50.0))
    """
    bus = bus_system(bus)
    if not bus.isctime():
        raise ParameterError(f"bus: expected a continuous-time system, got {describe_system(bus)}")
    band = check_road(road)
    v = vehicle_of(bus, vehicle)
    needed = road_inputs(v)
    missing = [s for s in needed if s not in bus.input_labels]
    if missing:
        raise ParameterError(f"bus {bus.name!r} lacks road input(s) {missing}; build it with busctrl.build_bus")
    delays = v.wheel_delays(float(road.speed))  # type: ignore[attr-defined]
    shaping = road_shaping_filter(road, order=shaping_order)
    wk = ct.tf2ss(wk_filter())

    blocks: list[ct.StateSpace] = [bus]
    orders: dict[str, int] = {}
    for side in ("left", "right"):
        wheels = sorted((w for w in v.wheels if w.side == side), key=lambda w: delays[w.name])
        front = wheels[0].name
        blocks.append(_relabel(shaping, inputs=[f"noise_{side}"],
                               outputs=[f"road_{front}", f"road_rate_{front}"], name=f"road_{side}"))
        for w in wheels[1:]:
            order = pade_order_for(delays[w.name]) if pade_order is None else pade_order
            orders[w.axle] = order
            blocks.append(_track_delay(wheelbase_delay(delays[w.name], order=order), front, w.name,
                                       f"delay_{w.name}"))
    seats = [s for s in v.seat_names if f"a_{s}" in bus.output_labels]
    for seat in seats:
        blocks.append(_relabel(wk, inputs=[f"a_{seat}"], outputs=[f"aw_{seat}"], name=f"wk_{seat}"))
    forces = [u for u in bus.input_labels if u.startswith("force_")]
    outputs = list(bus.output_labels) + [f"aw_{s}" for s in seats] + needed
    sys = ct.interconnect(blocks, inplist=list(NOISE_INPUTS) + forces, outlist=outputs,
                          inputs=list(NOISE_INPUTS) + forces, outputs=outputs, name=name)
    # interconnect prefixes states with block names; the bus's own states keep their names (z_body, ...)
    states = list(bus.state_labels) + list(sys.state_labels[bus.nstates:])
    sys = ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=sys.input_labels, outputs=sys.output_labels,
                states=states, name=name)
    sys.vehicle = v
    sys.shaping_fit = shaping.shaping_fit
    sys.pade_order = orders
    sys.band_hz = band
    return sys


def check_stable(sys: ct.StateSpace) -> None:
    """Raise :class:`ParameterError` unless ``sys`` is continuous-time and strictly stable.

    A pole with real part above ``-1e-10·max(1, |λ|)`` counts as marginal (an integrator,
    an undamped mode): its stationary covariance and H2 norm are infinite, and
    :func:`control.system_norm` would return ``inf`` with only a warning.
    """
    if not isinstance(sys, ct.StateSpace) or not sys.isctime():
        raise ParameterError(f"sys = {describe_system(sys)}: expected a continuous-time control.StateSpace")
    if sys.nstates == 0:
        return
    lam = np.linalg.eigvals(np.asarray(sys.A, dtype=float))
    margin = _MARGIN * np.maximum(1.0, np.abs(lam))
    worst = int(np.argmax(lam.real + margin))
    if lam[worst].real > margin[worst]:
        raise ParameterError(f"system {sys.name!r} is unstable (pole {lam[worst]:.6g} rad/s): "
                             "no stationary covariance, infinite H2 norm and RMS")
    if lam[worst].real > -margin[worst]:
        raise ParameterError(f"system {sys.name!r} is marginally stable (pole {lam[worst]:.6g} rad/s): "
                             "stationary covariance, H2 norm and RMS are infinite (a mode without damping: "
                             "give the suspension, tyres or seats some damping)")


def _noise_inputs(sys: ct.StateSpace, inputs: Sequence[str] | None) -> list[int]:
    if inputs is None:
        inputs = [u for u in NOISE_INPUTS if u in sys.input_labels] or None
    return signal_indices(sys.input_labels, inputs, "input", sys.name)


def _band_operator(A: np.ndarray, omega_lo: float, omega_hi: float) -> np.ndarray:
    """``S(ω_hi) − S(ω_lo)`` with ``S(ω) = Re (j/2π) log((A + jωI)(A − jωI)⁻¹)``.

    The two matrices ``M(ω)`` are rational functions of ``A`` and commute, and for a
    stable ``A`` the arguments of their eigenvalues lie in ``(−π, 0)``, so
    ``log M(ω_hi) − log M(ω_lo) = log(M(ω_hi) M(ω_lo)⁻¹)``: one matrix logarithm.
    """
    n = A.shape[0]
    eye = np.eye(n)

    def cayley(omega: float) -> np.ndarray:  # (A + jω)(A − jω)⁻¹
        return np.linalg.solve((A - 1j * omega * eye).T, (A + 1j * omega * eye).T).T

    M = cayley(omega_hi)
    if omega_lo > 0:
        M = np.linalg.solve(cayley(omega_lo).T, M.T).T
    with warnings.catch_warnings():
        # scipy warns when its error estimate exceeds 1000·eps (seen: ~4e-13 on the bus);
        # the result is checked against quadrature in tests/test_covariance.py.
        warnings.filterwarnings("ignore", message="logm result may be inaccurate")
        log_m = scipy.linalg.logm(M)
    return (1j / (2 * np.pi) * log_m).real


def _check_band(band_hz: Sequence[float]) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band_hz)
    except (TypeError, ValueError):
        raise ParameterError(f"band_hz = {band_hz!r}: expected (f_min, f_max) in Hz") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
        raise ParameterError(f"band_hz = ({lo!r}, {hi!r}) Hz: need 0 <= f_min < f_max, both finite")
    return lo, hi


def stationary_covariance(
    sys: ct.StateSpace,
    *,
    inputs: Sequence[str] | None = None,
    band_hz: Sequence[float] | None = None,
) -> np.ndarray:
    """Stationary state covariance under unit-intensity white noise on ``inputs``.

    Parameters
    ----------
    sys : control.StateSpace
        Strictly stable, continuous time.
    inputs : sequence of str, optional
        The white-noise inputs; by default :data:`NOISE_INPUTS` when ``sys`` has them,
        else all inputs.
    band_hz : (float, float), optional
        Restrict the noise to this band [Hz] (frequency-limited Gramian, see module
        notes); ``None`` for the full spectrum.

    Returns
    -------
    ndarray, shape (n_states, n_states)
        ``X`` with ``A X + X Aᵀ + B Bᵀ = 0`` (:func:`control.lyap`), or its band-limited
        part; symmetric.

    Raises
    ------
    ParameterError
        If ``sys`` is not strictly stable (see :func:`check_stable`) or an input is unknown.
    """
    check_stable(sys)
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float)[:, _noise_inputs(sys, inputs)]
    if A.shape[0] == 0:
        return np.zeros((0, 0))
    # Balance first: an exact diagonal similarity by powers of two, A_b = D⁻¹ A D. A loop that
    # mixes slow road states (~0.1 rad/s) with fast estimator poles (~1500 rad/s) otherwise
    # loses about 3 digits in the Lyapunov solution, and the result depends on the BLAS
    # thread count. X = D X_b D is then exact.
    _, (d, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A_b = A / d[:, None] * d[None, :]
    B_b = B / d[:, None]
    Q = B_b @ B_b.T
    X = ct.lyap(A_b, (Q + Q.T) / 2)
    X = (X + X.T) / 2
    if band_hz is not None:
        lo, hi = _check_band(band_hz)
        S = _band_operator(A_b, 2 * np.pi * lo, 2 * np.pi * hi)
        X = S @ X + X @ S.T
        X = (X + X.T) / 2
    return X * d[:, None] * d[None, :]


def _white_noise_inputs(sys: ct.StateSpace, inputs: Sequence[str] | None, what: str) -> list[str]:
    """The unit-intensity white-noise inputs of ``sys``: ``inputs``, or by default its :data:`NOISE_INPUTS`.

    A system without the noise inputs of :func:`road_driven_system` has none that busctrl
    knows to be white noise (the bare bus's inputs are road displacements [m], rates
    [m/s] and forces [N]), so it needs ``inputs=``.
    """
    if not isinstance(sys, ct.StateSpace) or not sys.isctime():
        raise ParameterError(f"sys = {describe_system(sys)}: expected a continuous-time control.StateSpace")
    if inputs is None:
        found = [u for u in NOISE_INPUTS if u in sys.input_labels]
        if not found:
            shown = list(sys.input_labels[:4]) + (["..."] if sys.ninputs > 4 else [])
            raise ParameterError(
                f"inputs: {what} of system {sys.name!r} needs its white-noise inputs, and it has none of "
                f"{list(NOISE_INPUTS)} (those of road_driven_system); its inputs {shown} are physical signals, "
                "not unit-intensity white noise. Drive the bus with busctrl.analysis.covariance.road_driven_system, "
                "or name the inputs that are unit-intensity white noise with inputs=[...]")
        return found
    if isinstance(inputs, str):
        inputs = [inputs]
    idx = signal_indices(sys.input_labels, inputs, "input", sys.name)
    return [sys.input_labels[i] for i in idx]


def _default_band(sys: ct.StateSpace, band_hz: Sequence[float] | str | None) -> tuple[float, float] | None:
    """``band_hz`` resolved: :data:`~busctrl.metrics.ROAD_BAND` is the band ``sys`` carries (else None)."""
    if isinstance(band_hz, str):
        if band_hz != ROAD_BAND:
            raise ParameterError(f"band_hz = {band_hz!r}: expected (f_min, f_max) in Hz, None (full spectrum) "
                                 f"or {ROAD_BAND!r} (the road's band, the default)")
        band = getattr(sys, "band_hz", None)
        return None if band is None else _check_band(band)
    return None if band_hz is None else _check_band(band_hz)


def output_covariance(
    sys: ct.StateSpace,
    outputs: Sequence[str] | None = None,
    *,
    inputs: Sequence[str] | None = None,
    band_hz: Sequence[float] | str | None = ROAD_BAND,
) -> np.ndarray:
    """Covariance of ``outputs`` under unit-intensity white noise on ``inputs``, shape (n_out, n_out).

    Parameters
    ----------
    sys : control.StateSpace
        Strictly stable, continuous time.
    outputs : sequence of str, optional
        All outputs by default.
    inputs : sequence of str, optional
        The unit-intensity white-noise inputs; by default :data:`NOISE_INPUTS` (those of
        :func:`road_driven_system`). A system without them needs ``inputs=``.
    band_hz : (float, float), None or "road"
        Band of the noise [Hz]. The default, ``"road"``, is the road's band when ``sys``
        carries it (``road_driven_system`` sets ``sys.band_hz``; 0.5-50 Hz for the paper's
        road), else the full spectrum; ``None`` is the full spectrum.

    Raises
    ------
    ParameterError
        For a system without white-noise inputs and no ``inputs=``, an output with direct
        feedthrough from a noise input (infinite variance), or as :func:`stationary_covariance`.
    """
    noise = _white_noise_inputs(sys, inputs, "the covariance")
    band = _default_band(sys, band_hz)
    i_out = signal_indices(sys.output_labels, outputs, "output", sys.name)
    i_in = signal_indices(sys.input_labels, noise, "input", sys.name)
    D = np.asarray(sys.D, dtype=float)[np.ix_(i_out, i_in)]
    if np.any(D != 0):
        bad = [sys.output_labels[i_out[r]] for r in np.nonzero(np.any(D != 0, axis=1))[0]]
        raise ParameterError(f"output(s) {bad} of {sys.name!r} have direct feedthrough from white noise: "
                             "infinite variance (filter the noise first)")
    X = stationary_covariance(sys, inputs=noise, band_hz=band)
    C = np.asarray(sys.C, dtype=float)[i_out]
    Y = C @ X @ C.T
    return (Y + Y.T) / 2


def output_rms(
    sys: ct.StateSpace,
    outputs: Sequence[str],
    *,
    inputs: Sequence[str] | None = None,
    band_hz: Sequence[float] | str | None = ROAD_BAND,
) -> StationaryRMS:
    """RMS of each output [its unit] under unit-intensity white noise: ``sqrt(diag(C X Cᵀ))``.

    By default over the road's band when ``sys`` carries it (as ``seat_rms`` with every
    method), from the white-noise inputs :data:`NOISE_INPUTS` only; see
    :func:`output_covariance` for the parameters.

    Returns
    -------
    StationaryRMS
        A dict ``{output: RMS}`` that also states ``.band_hz`` (None: full spectrum),
        ``.band`` (in words) and ``.inputs`` (the noises counted).

    Examples
    --------
    >>> from busctrl import build_bus
    >>> from busctrl.road.profiles import paper_road
    >>> from busctrl.analysis.covariance import road_driven_system, output_rms
    >>> rms = output_rms(road_driven_system(build_bus(), paper_road()), ["aw_driver"])
    >>> rms.band, rms.inputs
    ('0.5-50 Hz', ('noise_left', 'noise_right'))
    """
    if isinstance(outputs, str):
        outputs = [outputs]
    noise = _white_noise_inputs(sys, inputs, "the RMS")
    band = _default_band(sys, band_hz)
    Y = output_covariance(sys, outputs, inputs=noise, band_hz=band)
    return StationaryRMS({name: float(math.sqrt(max(Y[k, k], 0.0))) for k, name in enumerate(outputs)},
                         band_hz=band, inputs=tuple(noise))


def h2_norm(
    sys: ct.StateSpace,
    *,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> float:
    """H2 norm ``sqrt(trace(C X Cᵀ))`` from the controllability Gramian ``X`` (:func:`control.lyap`).

    Over the full spectrum (a norm is not band-limited; for the road's band use
    :func:`output_rms`).

    Parameters
    ----------
    sys : control.StateSpace
        Strictly stable, continuous time.
    inputs : sequence of str, optional
        The unit-intensity white-noise inputs; by default :data:`NOISE_INPUTS` (those of
        :func:`road_driven_system`: never its force inputs). A system without them needs
        ``inputs=``.
    outputs : sequence of str, optional
        All outputs by default.

    Returns
    -------
    float
        ``‖G‖₂`` [output unit per unit-intensity input]; equals
        ``control.system_norm(G, p=2)`` for the same sub-system.

    Raises
    ------
    ParameterError
        For a system without white-noise inputs and no ``inputs=``, an unstable or
        marginally stable system or a direct feedthrough (the H2 norm is infinite;
        :func:`control.system_norm` would return ``inf`` with a warning).
    """
    noise = _white_noise_inputs(sys, inputs, "the H2 norm")
    i_out = signal_indices(sys.output_labels, outputs, "output", sys.name)
    Y = output_covariance(sys, [sys.output_labels[i] for i in i_out], inputs=noise, band_hz=None)
    return float(math.sqrt(max(np.trace(Y), 0.0)))


def covariance_seat_rms(
    bus: ct.StateSpace,
    road: object,
    *,
    vehicle: Vehicle | None = None,
    pade_order: int | None = None,
    shaping_order: int = DEFAULT_SHAPING_ORDER,
    band_limited: bool = True,
) -> SeatStatistics:
    """Seat RMS values from the stationary covariance of :func:`road_driven_system`.

    Parameters
    ----------
    bus : control.StateSpace
        From :func:`busctrl.build_bus`.
    road : road object
        See :func:`road_driven_system`.
    vehicle : Vehicle, optional
        Where the axles are; by default the vehicle ``bus`` was built from.
    pade_order, shaping_order : int
        See :func:`road_driven_system`.
    band_limited : bool
        Integrate over the road band only (default; what the spectral method does) or
        over the shaping filter's full spectrum.

    Returns
    -------
    SeatStatistics
        ``{seat: {"displacement_rms_m", "acceleration_rms_m_s2",
        "weighted_acceleration_rms_m_s2", "travel_rms_m"}}`` for each seat of the bus,
        ``method="covariance"``, ``band_hz`` the road's band (``None`` when not
        ``band_limited``).
    """
    sys = road_driven_system(bus, road, vehicle=vehicle, pade_order=pade_order, shaping_order=shaping_order)
    seats = [s for s in sys.vehicle.seat_names if f"aw_{s}" in sys.output_labels]
    names = [f"{q}_{s}" for s in seats for q in ("z", "a", "aw", "travel")]
    band = sys.band_hz if band_limited else None
    rms = output_rms(sys, names, band_hz=band)
    table = {s: {DISPLACEMENT_RMS: rms[f"z_{s}"], ACCELERATION_RMS: rms[f"a_{s}"],
                 WEIGHTED_ACCELERATION_RMS: rms[f"aw_{s}"], TRAVEL_RMS: rms[f"travel_{s}"]} for s in seats}
    return SeatStatistics(table, method="covariance", band_hz=band, road=road)


def covariance_model_summary(road: object, *, vehicle: Vehicle | None = None, pade_order: int | None = None,
                             shaping_order: int = DEFAULT_SHAPING_ORDER) -> dict[str, float]:
    """The approximations of the covariance method, for reports and ``busctrl rms --compare``.

    Returns
    -------
    dict
        ``shaping_order`` (poles per track), ``fit_max_error_db`` and ``fit_rms_error_db``
        (``10 log10(2|G|²/Φ)`` over the road band [dB]), ``band_min_hz``, ``band_max_hz``,
        ``delay_s`` (the longest axle delay, rear-most axle behind the front-most),
        ``pade_order`` (of that delay), ``pade_check_hz`` (15 Hz: above the frequency below
        which 99.9 % of every seat statistic's variance lies) and ``pade_phase_error_deg``
        (the largest phase error of any axle's delay there [deg]).
    """
    lo, hi = check_road(road)
    fit = fit_road_psd(road, order=shaping_order)
    v = as_vehicle(vehicle)
    delays = sorted({d for d in v.wheel_delays(float(road.speed)).values() if d > 0})  # type: ignore[attr-defined]
    orders = [pade_order_for(d) if pade_order is None else pade_order for d in delays]
    errors = [float(abs(delay_phase_error_deg(d, o, [DEFAULT_PADE_FREQUENCY_HZ])[0])) for d, o in zip(delays, orders)]
    return {"shaping_order": fit.order, "fit_max_error_db": fit.max_error_db, "fit_rms_error_db": fit.rms_error_db,
            "band_min_hz": lo, "band_max_hz": hi, "delay_s": delays[-1], "pade_order": orders[-1],
            "pade_check_hz": DEFAULT_PADE_FREQUENCY_HZ, "pade_phase_error_deg": max(errors)}
