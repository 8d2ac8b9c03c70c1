"""Fast frequency responses of linear systems, and the bus's response to the harmonic road.

:func:`frequency_response` evaluates ``H(jω) = C (jωI − A)⁻¹ B + D`` at many
frequencies at once by modal superposition: ``A`` is diagonalised once,
``A = V Λ V⁻¹``, so that ``H(jω) = (C V) diag(1/(jω − λ)) (V⁻¹ B) + D`` costs
``O(n)`` per frequency and input-output pair instead of an ``O(n³)`` solve. When ``A`` is
defective or its eigenvectors are badly conditioned, it falls back to batched LU solves.
Both agree with :func:`control.frequency_response` to about 1e-12 relative on the bus.

The harmonic road (``MODEL.md`` item 4) has the same amplitude at every wheel, left and
right in phase, the rear wheels delayed by exactly ``l/V``. Its input vector, with the
road-rate inputs ``jω·r``, is :func:`harmonic_road_input`.
"""

from __future__ import annotations

from collections.abc import Sequence

import control as ct
import numpy as np

from busctrl.errors import ParameterError
from busctrl.layout import WHEELS
from busctrl.parameters import SEAT_NAMES
from busctrl.signals import signal_indices

__all__ = [
    "PAPER_SPEED",
    "HARMONIC_AMPLITUDE",
    "frequency_response",
    "harmonic_road_input",
    "harmonic_road_response",
    "seat_displacement_amplitude",
    "check_omega",
]

#: The paper's speed, 80 km/h [m/s].
PAPER_SPEED: float = 80.0 / 3.6
#: The paper's harmonic road amplitude, 2 cm [m].
HARMONIC_AMPLITUDE: float = 0.02

_MAX_EIGVEC_CONDITION = 1e8


def check_omega(omega: Sequence[float] | np.ndarray, name: str = "omega") -> np.ndarray:
    """Return ``omega`` as a 1-D float array of finite, non-negative frequencies [rad/s]."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or w.size == 0:
        raise ParameterError(f"{name}: expected a non-empty 1-D array of frequencies [rad/s], got shape {w.shape}")
    bad = ~np.isfinite(w) | (w < 0)
    if bad.any():
        raise ParameterError(f"{name} = {float(w[bad][0])!r} rad/s: frequencies must be finite and >= 0")
    return w


def frequency_response(
    sys: ct.StateSpace,
    omega: Sequence[float] | np.ndarray,
    *,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> np.ndarray:
    """Complex frequency response of a continuous-time state-space system.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (``dt = 0``).
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s].
    inputs, outputs : sequence of str, optional
        Names of the inputs and outputs to evaluate; all by default.

    Returns
    -------
    ndarray of complex, shape (n_outputs, n_inputs, n_freq)
        ``H[i, j, k]`` is output ``i`` per unit input ``j`` at ``omega[k]``; the same
        layout as :func:`control.frequency_response` (never squeezed).

    Examples
    --------
    >>> import numpy as np, control as ct
    >>> from busctrl import build_bus
    >>> from busctrl.frequency import frequency_response
    >>> bus = build_bus()
    >>> H = frequency_response(bus, [1.0, 10.0], inputs=["road_fl"], outputs=["z_driver"])
    >>> H.shape
    (1, 1, 2)
    """
    if not isinstance(sys, ct.StateSpace) or not sys.isctime():
        raise ParameterError(f"sys = {sys!r}: expected a continuous-time control.StateSpace")
    w = check_omega(omega)
    i_out = signal_indices(sys.output_labels, outputs, "output", sys.name)
    i_in = signal_indices(sys.input_labels, inputs, "input", sys.name)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    B, C, D = B[:, i_in], C[i_out, :], D[np.ix_(i_out, i_in)]
    s = 1j * w
    if A.shape[0] == 0:
        return np.repeat(D[:, :, None].astype(complex), w.size, axis=2)
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < _MAX_EIGVEC_CONDITION:
        CV = C @ V
        WB = np.linalg.solve(V, B)
        resolvent = 1.0 / (s[None, :] - lam[:, None])  # (n, n_freq)
        residues = CV[:, None, :] * WB.T[None, :, :]  # (p, m, n)
        H = (residues.reshape(-1, lam.size) @ resolvent).reshape(len(i_out), len(i_in), w.size)
    else:  # defective or nearly so: solve (sI − A) X = B for every frequency
        n = A.shape[0]
        X = np.linalg.solve(s[:, None, None] * np.eye(n) - A, np.broadcast_to(B, (w.size, *B.shape)))
        H = np.einsum("in,knj->ijk", C, X)
    H += D[:, :, None]
    return H


def harmonic_road_input(
    omega: Sequence[float] | np.ndarray,
    *,
    wheelbase: float,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
) -> np.ndarray:
    """Complex amplitudes of the road inputs for the paper's harmonic road.

    ``r_front = A``, ``r_rear = A·exp(−jω l/V)`` on both sides, and the road-rate
    inputs ``jω·r``.

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s].
    wheelbase : float
        ``l`` [m].
    speed : float
        Forward speed ``V`` [m/s], > 0.
    amplitude : float
        Road amplitude ``A`` [m].

    Returns
    -------
    ndarray of complex, shape (8, n_freq)
        In the order of :func:`busctrl.model.road_inputs`: ``road_fl, road_fr, road_rl,
        road_rr, road_rate_fl, ..., road_rate_rr``.
    """
    w = check_omega(omega)
    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError(f"speed = {speed!r} m/s: must be a positive finite number")
    delay = np.exp(-1j * w * wheelbase / speed)
    r = amplitude * np.vstack([np.ones_like(delay), np.ones_like(delay), delay, delay])
    return np.vstack([r, 1j * w * r])


def harmonic_road_response(
    sys: ct.StateSpace,
    omega: Sequence[float] | np.ndarray,
    outputs: Sequence[str],
    *,
    wheelbase: float,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
) -> np.ndarray:
    """Complex steady-state amplitude of ``outputs`` under the harmonic road.

    Returns
    -------
    ndarray of complex, shape (n_outputs, n_freq)
        Output phasors [output units]; take ``abs`` for the amplitude.
    """
    road = [f"road_{w}" for w in WHEELS] + [f"road_rate_{w}" for w in WHEELS]
    H = frequency_response(sys, omega, inputs=road, outputs=outputs)
    u = harmonic_road_input(omega, wheelbase=wheelbase, speed=speed, amplitude=amplitude)
    return np.einsum("ijk,jk->ik", H, u)


def seat_displacement_amplitude(
    omega: Sequence[float] | np.ndarray,
    params=None,
    absorbers=None,
    *,
    suspension_damping: bool = True,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
) -> dict[str, np.ndarray]:
    """Seat displacement amplitude [m] under the harmonic road, keyed by seat name.

    The data behind the paper's Figs 6, 7, 10 and 11. Parameters are as for
    :func:`busctrl.build_bus`, plus the road's ``speed`` [m/s] and ``amplitude`` [m].

    Returns
    -------
    dict of str to ndarray, shape (n_freq,)
        ``{"driver": |z_driver|, "p1": |z_p1|, "p2": |z_p2|}`` [m].
    """
    from busctrl.model import build_bus
    from busctrl.parameters import BusParameters

    params = BusParameters() if params is None else params
    bus = build_bus(params, absorbers, suspension_damping=suspension_damping)
    z = harmonic_road_response(bus, omega, [f"z_{s}" for s in SEAT_NAMES], wheelbase=params.wheelbase,
                               speed=speed, amplitude=amplitude)
    return {seat: np.abs(z[i]) for i, seat in enumerate(SEAT_NAMES)}
