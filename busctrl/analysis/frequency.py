"""Fast frequency responses of linear systems, and the bus's response to the harmonic road.

busctrl's one frequency-response engine is :class:`ModalResponse`: it evaluates
``H(jω) = C (jωI − A)⁻¹ B + D`` at many frequencies at once by modal superposition.
``A`` is diagonalised once, ``A = V Λ V⁻¹``, so that
``H(jω) = (C V) diag(1/(jω − λ)) (V⁻¹ B) + D`` costs ``O(n)`` per frequency and
input-output pair instead of an ``O(n³)`` solve, and a :class:`ModalResponse` built once
evaluates ``H`` (or ``H·u`` for given input phasors, :meth:`ModalResponse.apply`) on as
many frequency grids as wanted. When ``A`` is defective or its eigenvectors are badly
conditioned, it falls back to batched LU solves. Both agree with
:func:`control.frequency_response` to about 1e-12 relative on the bus.

:func:`frequency_response` is the python-control-native form: it returns a
:class:`control.FrequencyResponseData` with the system's signal names, which
:func:`control.bode_plot` and the rest of python-control take as they are.

The harmonic road has the same amplitude at every wheel, left and right in phase, each
axle delayed by exactly its distance behind the front axle over the speed. Its input
vector, with the road-rate inputs ``jω·r``, is
:func:`busctrl.road.inputs.harmonic_road_input`.
"""

from __future__ import annotations

from collections.abc import Sequence

import control as ct
import numpy as np

from busctrl.analysis.seatamplitude import SeatAmplitudes
from busctrl.errors import ParameterError
from busctrl.limits import check_frequency_response
from busctrl.model.bus import BusLike, as_bus, bus_system
from busctrl.model.vehicle import Vehicle
from busctrl.road.inputs import harmonic_road_input, road_inputs, vehicle_of
from busctrl.road.profiles import PAPER_SPEED
from busctrl.signals import describe_system, signal_indices

__all__ = [
    "HARMONIC_AMPLITUDE",
    "HARMONIC_ROAD_INPUT",
    "HarmonicRoadResponse",
    "ModalResponse",
    "frequency_response",
    "harmonic_road_input",
    "harmonic_road_phasors",
    "harmonic_road_response",
    "seat_displacement_amplitude",
    "check_omega",
]

#: The paper's harmonic road amplitude, 2 cm [m].
HARMONIC_AMPLITUDE: float = 0.02
#: Name of the one input of :func:`harmonic_road_response`'s result.
HARMONIC_ROAD_INPUT: str = "harmonic_road"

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


class ModalResponse:
    """A continuous-time system's frequency response, diagonalised once and evaluated many times.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (``dt = 0``).
    inputs, outputs : sequence of str, optional
        Names of the inputs and outputs to evaluate; all by default.

    Attributes
    ----------
    input_labels, output_labels : list of str
        The selected signals, in the order of every result.
    poles : ndarray of complex, shape (n_states,)
        Eigenvalues of ``A`` [rad/s].
    modal : bool
        ``True`` when the modal form is used, ``False`` for the LU fallback (defective or
        badly conditioned eigenvectors, condition number >= 1e8).

    Examples
    --------
    >>> from busctrl import build_bus
    >>> from busctrl.analysis.frequency import ModalResponse
    >>> resp = ModalResponse(build_bus(), inputs=["road_front_left"], outputs=["z_driver", "z_p1"])
    >>> resp([1.0, 10.0]).shape
    (2, 1, 2)
    """

    def __init__(self, sys: ct.StateSpace, *, inputs: Sequence[str] | None = None,
                 outputs: Sequence[str] | None = None) -> None:
        if not isinstance(sys, ct.StateSpace) or not sys.isctime():
            raise ParameterError(f"sys = {describe_system(sys)}: expected a continuous-time control.StateSpace")
        i_out = signal_indices(sys.output_labels, outputs, "output", sys.name)
        i_in = signal_indices(sys.input_labels, inputs, "input", sys.name)
        self.name: str = sys.name
        self.input_labels: list[str] = [sys.input_labels[i] for i in i_in]
        self.output_labels: list[str] = [sys.output_labels[i] for i in i_out]
        A = np.asarray(sys.A, dtype=float)
        self._B = np.asarray(sys.B, dtype=float)[:, i_in]
        self._C = np.asarray(sys.C, dtype=float)[i_out, :]
        self._D = np.asarray(sys.D, dtype=float)[np.ix_(i_out, i_in)]
        self._A = A
        if A.shape[0] == 0:
            self.poles, self.modal = np.zeros(0, dtype=complex), True
            self._CV = np.zeros((len(i_out), 0), dtype=complex)
            self._WB = np.zeros((0, len(i_in)), dtype=complex)
        else:
            lam, V = np.linalg.eig(A)
            self.poles = lam
            self.modal = bool(np.linalg.cond(V) < _MAX_EIGVEC_CONDITION)
            if self.modal:
                self._CV = self._C @ V
                self._WB = np.linalg.solve(V, self._B)
        if self.modal:
            residues = self._CV[:, None, :] * self._WB.T[None, :, :]  # (p, m, n)
            self._residues = residues.reshape(len(i_out) * len(i_in), self.poles.size)

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_outputs, n_inputs)`` of the selected sub-system."""
        return len(self.output_labels), len(self.input_labels)

    def __call__(self, omega: Sequence[float] | np.ndarray) -> np.ndarray:
        """``H(jω)``, complex, shape (n_outputs, n_inputs, n_freq) (never squeezed).

        ``H[i, j, k]`` is output ``i`` per unit input ``j`` at ``omega[k]`` [rad/s]; the
        layout of ``control.FrequencyResponseData.frdata``.
        """
        w = check_omega(omega)
        p, m = self.shape
        check_frequency_response(f"omega ({w.size} frequencies)", w.size, self.poles.size, p, m, modal=self.modal)
        s = 1j * w
        if self.modal:
            resolvent = 1.0 / (s[None, :] - self.poles[:, None])  # (n, n_freq)
            H = (self._residues @ resolvent).reshape(p, m, w.size)
        else:  # defective or nearly so: solve (sI − A) X = B for every frequency
            n = self._A.shape[0]
            X = np.linalg.solve(s[:, None, None] * np.eye(n) - self._A, np.broadcast_to(self._B, (w.size, n, m)))
            H = np.einsum("in,knj->ijk", self._C, X)
        return H + self._D[:, :, None]

    def apply(self, omega: Sequence[float] | np.ndarray, u: np.ndarray) -> np.ndarray:
        """Output phasors ``y(ω_k) = H(jω_k) u(ω_k)`` for input phasors ``u``, shape (n_outputs, n_freq).

        Cheaper than forming ``H``: ``O(n·(n_in + n_out))`` per frequency.

        Parameters
        ----------
        omega : array_like, shape (n_freq,)
            Frequencies [rad/s].
        u : array_like of complex, shape (n_inputs, n_freq)
            Input phasors [input units], in the order of :attr:`input_labels`.
        """
        w = check_omega(omega)
        m = len(self.input_labels)
        check_frequency_response(f"omega ({w.size} frequencies)", w.size, self.poles.size, len(self.output_labels), 1,
                                 modal=self.modal)
        u = np.asarray(u)
        if u.shape != (m, w.size):
            raise ParameterError(f"u: expected input phasors of shape (n_inputs, n_freq) = {(m, w.size)}, "
                                 f"got {u.shape}")
        s = 1j * w
        if self.modal:
            q = (self._WB @ u) / (s[None, :] - self.poles[:, None])  # modal coordinates (n, n_freq)
            y = self._CV @ q
        else:
            n = self._A.shape[0]
            x = np.linalg.solve(s[:, None, None] * np.eye(n) - self._A, (self._B @ u).T[:, :, None])[:, :, 0]
            y = self._C @ x.T
        return y + self._D @ u

    def frd(self, omega: Sequence[float] | np.ndarray) -> ct.FrequencyResponseData:
        """:meth:`__call__` as a :class:`control.FrequencyResponseData` with the signal names."""
        w = check_omega(omega)
        return ct.frd(self(w), w, inputs=self.input_labels, outputs=self.output_labels, name=self.name)


def frequency_response(
    bus: BusLike | ct.StateSpace,
    omega: Sequence[float] | np.ndarray,
    *,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> ct.FrequencyResponseData:
    """Frequency response of the bus (or any continuous-time system), by modal superposition.

    The same result as :func:`control.frequency_response` on the sub-system
    ``sys[outputs, inputs]``, much faster for many frequencies (:class:`ModalResponse`).

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, control.StateSpace, optional
        The bus (:class:`~busctrl.Bus`; a vehicle is built into one, ``None`` is the
        paper's bus), or any continuous-time python-control system (a closed loop).
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s].
    inputs, outputs : sequence of str, optional
        Names of the inputs and outputs to evaluate; all by default.

    Returns
    -------
    control.FrequencyResponseData
        Named like ``sys`` and its signals; ``.frdata[i, j, k]`` (complex, shape
        (n_outputs, n_inputs, n_freq), never squeezed) is output ``i`` per unit input ``j``
        at ``omega[k]``. Plot it with :func:`control.bode_plot`. For the bare array, use
        :class:`ModalResponse`.

    Examples
    --------
    >>> from busctrl import Bus, frequency_response
    >>> H = frequency_response(Bus(), [1.0, 10.0], inputs=["road_front_left"], outputs=["z_driver"])
    >>> H.frdata.shape, H.output_labels
    ((1, 1, 2), ['z_driver'])
    """
    return ModalResponse(bus_system(bus), inputs=inputs, outputs=outputs).frd(omega)


class HarmonicRoadResponse:
    """Output phasors under the harmonic road, set up once and evaluated on many frequency grids.

    The harmonic road's input vector is, per distinct axle delay ``τ_d``,
    ``e^{−jωτ_d}·(r_d + jω·ṙ_d)``: the wheels that share a delay are summed once here, in
    the modal coordinates of a :class:`ModalResponse`, so an evaluation costs
    ``O(n·(n_delays + n_outputs))`` per frequency (two distinct delays on a two-axle bus).

    Parameters
    ----------
    sys : Bus, vehicle, control.StateSpace or ModalResponse
        The bus (a vehicle is built into one), a system with the road inputs of ``vehicle``,
        or a :class:`ModalResponse` over exactly those inputs (``inputs=road_inputs(vehicle)``).
    outputs : sequence of str, optional
        Output names (for a system; all by default).
    vehicle : Vehicle, optional
        Where the axles are; by default ``sys.vehicle``.
    speed : float
        Forward speed [m/s], > 0.
    amplitude : float
        Road amplitude [m] at every wheel, >= 0.

    Attributes
    ----------
    output_labels : list of str
    poles : ndarray of complex
        The system's poles [rad/s].
    """

    def __init__(self, sys: BusLike | ct.StateSpace | ModalResponse, outputs: Sequence[str] | None = None, *,
                 vehicle: Vehicle | None = None, speed: float = PAPER_SPEED,
                 amplitude: float = HARMONIC_AMPLITUDE) -> None:
        if isinstance(sys, ModalResponse):
            if vehicle is None:
                raise ParameterError("vehicle: a ModalResponse does not carry its vehicle; pass vehicle=")
            v = vehicle_of(None, vehicle)
            if outputs is not None and list(outputs) != sys.output_labels:
                raise ParameterError(f"outputs = {list(outputs)}: this ModalResponse evaluates {sys.output_labels}")
            if sys.input_labels != road_inputs(v):
                raise ParameterError(f"sys: this ModalResponse's inputs {sys.input_labels[:2]} ... are not the road "
                                     f"inputs of {v.name!r}; build it with inputs=road_inputs(vehicle)")
            engine = sys
        else:
            sys = bus_system(sys)
            v = vehicle_of(sys, vehicle)
            engine = ModalResponse(sys, inputs=road_inputs(v), outputs=outputs)
        harmonic_road_input([0.0], v, speed=speed, amplitude=amplitude)  # checks speed and amplitude
        self.engine, self.vehicle = engine, v
        self.speed, self.amplitude = float(speed), float(amplitude)
        self.output_labels = engine.output_labels
        self.poles = engine.poles
        wheel_delay = v.wheel_delays(self.speed)
        tau = np.array([wheel_delay[w] for w in v.wheel_names])
        self._delays = np.unique(tau)  # (n_d,)
        group = (tau[None, :] == self._delays[:, None]).astype(float).T * self.amplitude  # (n_wheels, n_d)
        if engine.modal:
            n_w = tau.size
            self._rd = engine._WB[:, :n_w] @ group, engine._WB[:, n_w:] @ group  # displacement, rate (n, n_d)
            self._dd = engine._D[:, :n_w] @ group, engine._D[:, n_w:] @ group  # feedthrough (p, n_d)

    def __call__(self, omega: Sequence[float] | np.ndarray) -> np.ndarray:
        """Output phasors [output unit], complex, shape (n_outputs, n_freq), at ``omega`` [rad/s]."""
        w = check_omega(omega)
        engine = self.engine
        if not engine.modal:
            return engine.apply(w, harmonic_road_input(w, self.vehicle, speed=self.speed, amplitude=self.amplitude))
        s = 1j * w
        # the phase is reduced modulo 2π before the exponential, for accuracy at high ωτ
        e = np.exp(-1j * np.mod(self._delays[:, None] * w[None, :], 2 * np.pi))  # (n_d, n_freq)
        q = (self._rd[0] @ e + (self._rd[1] @ e) * s) / (s[None, :] - engine.poles[:, None])
        return engine._CV @ q + self._dd[0] @ e + (self._dd[1] @ e) * s


def harmonic_road_phasors(
    sys: BusLike | ct.StateSpace | ModalResponse,
    omega: Sequence[float] | np.ndarray,
    outputs: Sequence[str] | None = None,
    *,
    vehicle: Vehicle | None = None,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
) -> np.ndarray:
    """Output phasors under the harmonic road as a bare array: the engine behind :func:`harmonic_road_response`.

    Parameters are those of :class:`HarmonicRoadResponse` plus ``omega`` [rad/s],
    shape (n_freq,); for repeated evaluations build a :class:`HarmonicRoadResponse` once.

    Returns
    -------
    ndarray of complex, shape (n_outputs, n_freq)
        Output phasors [output units]; take ``abs`` for the amplitude.
    """
    return HarmonicRoadResponse(sys, outputs, vehicle=vehicle, speed=speed, amplitude=amplitude)(omega)


def harmonic_road_response(
    bus: BusLike | ct.StateSpace,
    omega: Sequence[float] | np.ndarray,
    outputs: Sequence[str],
    *,
    vehicle: Vehicle | None = None,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
) -> ct.FrequencyResponseData:
    """Complex steady-state amplitude of ``outputs`` under the harmonic road: busctrl's one harmonic-road entry point.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, control.StateSpace, optional
        The bus (:class:`~busctrl.Bus`; a vehicle is built into one, ``None`` is the
        paper's bus), or a system with its road inputs (a closed loop: then ``vehicle=``).
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s].
    outputs : sequence of str
        Output names.
    vehicle : Vehicle, optional
        Where the axles are; by default the bus's.
    speed : float
        Forward speed [m/s].
    amplitude : float
        Road amplitude [m] at every wheel.

    Returns
    -------
    control.FrequencyResponseData
        One input, :data:`HARMONIC_ROAD_INPUT` (``"harmonic_road"``: the road of
        ``amplitude`` m at ``speed``), the outputs named ``outputs``.
        ``.frdata[i, 0, k]`` is output ``i``'s phasor [output unit] at ``omega[k]``
        (not per metre: the amplitude is included); take ``abs`` for the amplitude, or
        plot it with :func:`control.bode_plot`. The bare array (n_outputs, n_freq) is
        :func:`harmonic_road_phasors`.

    Examples
    --------
    >>> from busctrl import Bus, harmonic_road_response
    >>> r = harmonic_road_response(Bus(), [1.0, 8.0], ["z_driver", "z_p1"])
    >>> r.frdata.shape, r.input_labels
    ((2, 1, 2), ['harmonic_road'])
    """
    if isinstance(outputs, str):
        outputs = [outputs]
    w = check_omega(omega)
    sys = bus_system(bus)
    z = harmonic_road_phasors(sys, w, outputs, vehicle=vehicle, speed=speed, amplitude=amplitude)
    return ct.frd(z[:, None, :], w, inputs=[HARMONIC_ROAD_INPUT], outputs=list(outputs),
                  name=f"{sys.name}_harmonic_road")


def seat_displacement_amplitude(
    bus: BusLike,
    omega: Sequence[float] | np.ndarray,
    *,
    speed: float = PAPER_SPEED,
    amplitude: float = HARMONIC_AMPLITUDE,
) -> SeatAmplitudes:
    """Seat displacement amplitude [m] under the harmonic road, keyed by seat name.

    A convenience over :func:`harmonic_road_response`: ``|z_<seat>|`` of every seat, the
    data behind the paper's Figs 6, 7, 10 and 11.

    Parameters
    ----------
    bus : Bus, Vehicle, BusParameters, file or example name, or None
        The bus with its absorbers; a vehicle is built into one, ``None`` is the paper's bus.
    omega : array_like, shape (n_freq,)
        Frequencies [rad/s].
    speed : float
        Forward speed [m/s].
    amplitude : float
        Road amplitude [m] at every wheel.

    Returns
    -------
    SeatAmplitudes
        An immutable mapping ``{seat: |z_seat|}`` [m], read-only arrays of shape (n_freq,),
        for every seat of the vehicle, with ``omega_rad_s``, ``speed_m_s``,
        ``road_amplitude_m``, ``.as_json()``, ``.to_frame()`` and ``.plot()``
        (:class:`busctrl.analysis.seatamplitude.SeatAmplitudes`).
    """
    b = as_bus(bus)
    seats = b.vehicle.seat_names
    w = check_omega(omega)
    z = harmonic_road_phasors(b.system, w, [f"z_{s}" for s in seats], speed=speed, amplitude=amplitude)
    return SeatAmplitudes(w, {seat: np.abs(z[i]) for i, seat in enumerate(seats)}, speed_m_s=speed,
                          road_amplitude_m=amplitude)
