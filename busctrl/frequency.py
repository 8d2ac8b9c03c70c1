"""Fast frequency responses of linear systems, and the bus's response to the harmonic road.

:func:`frequency_response` evaluates ``H(jω) = C (jωI − A)⁻¹ B + D`` at many
frequencies at once by modal superposition: ``A`` is diagonalised once,
``A = V Λ V⁻¹``, so that ``H(jω) = (C V) diag(1/(jω − λ)) (V⁻¹ B) + D`` costs
``O(n)`` per frequency and input-output pair instead of an ``O(n³)`` solve. When ``A`` is
defective or its eigenvectors are badly conditioned, it falls back to batched LU solves.
Both agree with :func:`control.frequency_response` to about 1e-12 relative on the bus.

The harmonic road has the same amplitude at every wheel, left and right in phase, each
axle delayed by exactly its distance behind the front axle over the speed. Its input
vector, with the road-rate inputs ``jω·r``, is
:func:`busctrl.road_input.harmonic_road_input`.
"""

from __future__ import annotations

from collections.abc import Sequence

import control as ct
import numpy as np

from busctrl.errors import ParameterError
from busctrl.road_input import harmonic_road_input, road_inputs, vehicle_of
from busctrl.signals import signal_indices
from busctrl.vehicle import Vehicle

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
    >>> H = frequency_response(bus, [1.0, 10.0], inputs=["road_front_left"], outputs=["z_driver"])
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


def harmonic_road_response(
    sys: ct.StateSpace,
    omega: Sequence[float] | np.ndarray,
    outputs: Sequence[str],
    *,
    vehicle: Vehicle | None = None,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
) -> np.ndarray:
    """Complex steady-state amplitude of ``outputs`` under the harmonic road.

    Parameters
    ----------
    sys : control.StateSpace
        With the road inputs of :func:`busctrl.build_bus`.
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s].
    outputs : sequence of str
        Output names.
    vehicle : Vehicle, optional
        Where the axles are; by default the vehicle ``sys`` was built from.
    speed : float
        Forward speed [m/s].
    amplitude : float
        Road amplitude [m] at every wheel.

    Returns
    -------
    ndarray of complex, shape (n_outputs, n_freq)
        Output phasors [output units]; take ``abs`` for the amplitude.
    """
    v = vehicle_of(sys, vehicle)
    H = frequency_response(sys, omega, inputs=road_inputs(v), outputs=outputs)
    u = harmonic_road_input(omega, v, speed=speed, amplitude=amplitude)
    return np.einsum("ijk,jk->ik", H, u)


def seat_displacement_amplitude(
    omega: Sequence[float] | np.ndarray,
    vehicle: Vehicle | None = None,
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
        ``{seat: |z_seat|}`` [m] for every seat of the vehicle.
    """
    from busctrl.model import build_bus

    bus = build_bus(vehicle, absorbers, suspension_damping=suspension_damping)
    seats = bus.vehicle.seat_names
    z = harmonic_road_response(bus, omega, [f"z_{s}" for s in seats], speed=speed, amplitude=amplitude)
    return {seat: np.abs(z[i]) for i, seat in enumerate(seats)}
