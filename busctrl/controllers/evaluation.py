"""Seat statistics of a strategy, computed the same way for every strategy, and the result that holds them.

*Covariance* (linear strategies): :func:`covariance_metrics`, exact stationary statistics
of a road-driven (closed-loop) system by :func:`busctrl.analysis.covariance.output_covariance`,
the road restricted to its band or over the shaping filter's full spectrum, plus any
white sensor noise over all frequencies; :func:`model_psd`, the model PSD of the
Wk-weighted seat acceleration of a loop driven by white noises.

*Simulation*: :func:`record_statistics` of one simulated record, by
:func:`busctrl.analysis.simulation.seat_statistics` (the Wk weighting applied to the whole
record from rest, then the first ``settle_s`` seconds cut), plus force RMS and mean power;
then mean and spread (standard deviation) over the records of several roads.

:class:`StrategyResult` holds one strategy's evaluation: covariance, simulation and the
headline numbers (covariance for linear strategies, simulation mean otherwise, the
simulation's VDV always).

Mean power ``mean_power_W = −E[force·travel_rate]`` is what the device absorbs (negative:
it injects energy).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
import scipy.signal

from busctrl.analysis.comfort import weight_signal
from busctrl.analysis.covariance import NOISE_INPUTS, output_covariance
from busctrl.analysis.frequency import ModalResponse
from busctrl.analysis.simulation import seat_statistics
from busctrl.metrics import ACCELERATION_RMS, FORCE_RMS, MEAN_POWER, TRAVEL_RMS, VDV, WEIGHTED_ACCELERATION_RMS

__all__ = ["METRICS", "MODEL_PSD_F_HZ", "StrategyResult", "covariance_metrics", "model_psd", "record_statistics"]

#: Metric keys per seat (JSON names, SI units in the names).
METRICS: tuple[str, ...] = (WEIGHTED_ACCELERATION_RMS, ACCELERATION_RMS, TRAVEL_RMS,
                            FORCE_RMS, MEAN_POWER)
#: Frequencies of the model PSDs (:attr:`StrategyResult.model_psd`, drawn by
#: :meth:`busctrl.controllers.comparison.Comparison.plot`) [Hz].
MODEL_PSD_F_HZ = np.geomspace(0.5, 50.0, 100)


@dataclass
class StrategyResult:
    """One strategy's evaluation.

    Attributes
    ----------
    name, description : str
    linear : bool
        Evaluated by covariance (headline numbers) as well as by simulation.
    stable : bool
        Closed-loop stability (always True for passive and semi-active devices, which
        are dissipative).
    covariance : dict or None
        ``{seat: {metric: value}}`` (linear strategies).
    simulation : dict
        ``{seat: {metric: mean, metric + "_std": spread, "vdv_m_s1_75": ..., ...}}``.
    metrics : dict
        The headline numbers: covariance for linear strategies, simulation mean otherwise,
        with the simulation's VDV added.
    details : dict
        Design data (damping values, poles, absorber designs...).
    psd : dict
        ``{seat: (f_hz, psd)}`` of the Wk-weighted seat acceleration (Welch, first seed).
    history : dict
        ``{seat: (t, a_w)}`` Wk-weighted acceleration time history (first seed).
    model_psd : dict
        ``{seat: (f_hz, psd)}``: one-sided model PSD of the Wk-weighted acceleration
        [(m/s²)²/Hz] (linear strategies).
    """

    name: str
    description: str
    linear: bool
    stable: bool = True
    covariance: dict[str, dict[str, float]] | None = None
    simulation: dict[str, dict[str, float]] = field(default_factory=dict)
    metrics: dict[str, dict[str, float]] = field(default_factory=dict)
    details: dict[str, Any] = field(default_factory=dict)
    psd: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)
    history: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)
    model_psd: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)


def covariance_metrics(sys: ct.StateSpace, seats: Sequence[str], *, noise_inputs: Sequence[str] = NOISE_INPUTS,
                       band_hz: Sequence[float] | None = None, white_inputs: Sequence[str] = (),
                       ports: Mapping[str, tuple[str, str]] | None = None) -> dict[str, dict[str, float]]:
    """Stationary seat statistics of a (closed-loop) road-driven system, by :mod:`busctrl.analysis.covariance`.

    Parameters
    ----------
    sys : control.StateSpace
        Strictly stable, with the unit-intensity ``noise_inputs`` and outputs ``aw_<s>``,
        ``a_<s>``, ``travel_<s>`` and, for seats with a device, its force and rate.
    seats : sequence of str
    noise_inputs : sequence of str
        The road's white noises (unit intensity).
    band_hz : (float, float), optional
        Restrict the road noises to the road's band [Hz] (what a synthesized road holds);
        ``None``: the shaping filter's full spectrum.
    white_inputs : sequence of str
        Further independent unit-intensity white noises over all frequencies (sensor
        noise of an estimator); their covariance adds to the road's.
    ports : mapping, optional
        ``{seat: (force_output, rate_output)}`` for the power ``−E[force·rate]``; by default
        ``force_<s>`` with ``travel_rate_<s>`` where ``sys`` has a ``force_<s>`` output.

    Returns
    -------
    dict
        ``{seat: {metric: value}}`` for :data:`METRICS` (seats without a force: zero force
        and power).

    Raises
    ------
    ParameterError
        If ``sys`` is not strictly stable (:func:`busctrl.analysis.covariance.check_stable`) or an output
        has white-noise feedthrough.
    """
    labels = list(sys.output_labels)
    if ports is None:
        ports = {s: (f"force_{s}", f"travel_rate_{s}") for s in seats if f"force_{s}" in labels}
    names: list[str] = []
    for s in seats:
        names += [f"aw_{s}", f"a_{s}", f"travel_{s}"]
        if s in ports:
            names += list(ports[s])
    names = list(dict.fromkeys(names))
    Y = output_covariance(sys, names, inputs=list(noise_inputs), band_hz=band_hz)
    if white_inputs:
        Y = Y + output_covariance(sys, names, inputs=list(white_inputs), band_hz=None)  # over all frequencies
    k = {n: i for i, n in enumerate(names)}

    def rms(n: str) -> float:
        return float(np.sqrt(max(Y[k[n], k[n]], 0.0)))

    out = {}
    for s in seats:
        res = {WEIGHTED_ACCELERATION_RMS: rms(f"aw_{s}"), ACCELERATION_RMS: rms(f"a_{s}"),
               TRAVEL_RMS: rms(f"travel_{s}"), FORCE_RMS: 0.0, MEAN_POWER: 0.0}
        if s in ports:
            f, r = ports[s]
            res[FORCE_RMS], res[MEAN_POWER] = rms(f), float(-Y[k[f], k[r]])
        out[s] = res
    return out


def model_psd(cl: ct.StateSpace, seat: str, noise_inputs: Sequence[str], f_hz: np.ndarray = MODEL_PSD_F_HZ
              ) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD [(m/s²)²/Hz] of ``aw_<seat>`` of a loop driven by unit-intensity white noises.

    For the LQR and LQG loops, whose controllers act on the road-model states and so have
    no road-input form for :func:`busctrl.analysis.psd.response_psd`: ``2·Σ|H(j2πf)|²`` over the
    noise inputs; ``∫ psd df`` over all frequencies is the covariance's variance.
    """
    H = ModalResponse(cl, inputs=list(noise_inputs),
                      outputs=[f"aw_{seat}"])(2 * np.pi * np.asarray(f_hz, float))
    H = np.asarray(H).reshape(len(noise_inputs), -1)
    return np.asarray(f_hz, float), 2.0 * np.sum(np.abs(H) ** 2, axis=0)


def _model_psds(cl: ct.StateSpace, seats: Sequence[str], noise_inputs: Sequence[str]
                ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """:func:`model_psd` of every seat in one frequency-response evaluation (python-control's)."""
    f = MODEL_PSD_F_HZ
    sub = cl[[f"aw_{s}" for s in seats], list(noise_inputs)]
    H = np.asarray(ct.frequency_response(sub, 2 * np.pi * f, squeeze=False).complex)
    return {s: (f, 2.0 * np.sum(np.abs(H[k]) ** 2, axis=0)) for k, s in enumerate(seats)}


def record_statistics(t: np.ndarray, outputs: Mapping[str, np.ndarray], seats: Sequence[str], settle_s: float,
                      ports: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None
                      ) -> dict[str, dict[str, float]]:
    """Seat statistics of one simulated record, by :func:`busctrl.analysis.simulation.seat_statistics`.

    Parameters
    ----------
    t : ndarray, shape (n_t,)
        Uniform time grid [s], starting from rest.
    outputs : mapping
        ``z_<s>`` [m], ``a_<s>`` [m/s²], ``travel_<s>`` [m] per seat (shape (n_t,)).
    seats : sequence of str
    settle_s : float
        Start-up time cut *after* the Wk weighting of the whole record [s].
    ports : mapping, optional
        ``{seat: (force, rate)}`` records [N], [m/s] for force RMS and absorbed power.

    Returns
    -------
    dict
        ``{seat: {METRICS..., "vdv_m_s1_75", "min_absorbed_power_W"}}``
        (``min_absorbed_power_W`` over the whole record).
    """
    ports = {} if ports is None else ports
    names = [f"{q}_{s}" for s in seats for q in ("z", "a", "travel")]
    resp = ct.TimeResponseData(np.asarray(t, float), np.vstack([outputs[n] for n in names]), None, None,
                               output_labels=names, issiso=False)
    stats = seat_statistics(resp, seats, settle_s=settle_s)
    keep = t >= t[0] + settle_s - 1e-9 * (t[1] - t[0])
    out = {}
    for s in seats:
        d = {k: float(stats[s][k]) for k in (WEIGHTED_ACCELERATION_RMS, ACCELERATION_RMS,
                                              TRAVEL_RMS, VDV)}
        if s in ports:
            f, r = (np.asarray(x, float) for x in ports[s])
            d[FORCE_RMS] = float(np.sqrt(np.mean(f[keep] ** 2)))
            d[MEAN_POWER] = float(-np.mean(f[keep] * r[keep]))
            d["min_absorbed_power_W"] = float(np.min(-f * r))
        else:
            d[FORCE_RMS] = d[MEAN_POWER] = d["min_absorbed_power_W"] = 0.0
        out[s] = d
    return out


def _aggregate(per_seed: list[dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    """Mean and spread (``<metric>_std``, sample standard deviation) over seeds; minimum of the minima."""
    out: dict[str, dict[str, float]] = {}
    for s in per_seed[0]:
        out[s] = {}
        for k in per_seed[0][s]:
            vals = np.array([r[s][k] for r in per_seed])
            if k == "min_absorbed_power_W":
                out[s][k] = float(np.min(vals))
                continue
            out[s][k] = float(np.mean(vals))
            out[s][k + "_std"] = float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0
    return out


def _welch_psd(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    return scipy.signal.welch(x, fs=fs, nperseg=min(len(x), int(8 * fs)))


def _keep_traces(res: StrategyResult, y: Mapping[str, np.ndarray], seats: Sequence[str], fs: float, n0: int,
                 t: np.ndarray) -> None:
    """Store the first record's Wk-weighted seat accelerations: Welch PSD after ``n0`` samples, time history."""
    for s in seats:
        a_w = weight_signal(y[f"a_{s}"], fs)
        res.psd[s] = _welch_psd(a_w[n0:], fs)
        res.history[s] = (t, a_w)


def _headline(res: StrategyResult, seats: Sequence[str]) -> dict[str, dict[str, float]]:
    """The headline numbers: covariance if linear (and evaluated), else the simulation mean; VDV simulated."""
    out = {}
    for s in seats:
        src = res.covariance[s] if (res.linear and res.covariance) else res.simulation[s]
        out[s] = {k: float(src[k]) for k in METRICS}
        out[s][VDV] = res.simulation[s][VDV] if res.simulation else float("nan")
    return out


