"""The road-driven bus of the controller tests, and a time simulation of its closed loops.

:func:`road_plant` is the one place the tests build the ~90-state design plant.
:func:`simulated_rms` steps a loop with busctrl's own fixed-step stepper
(:func:`busctrl.controllers.stepping.run_closed_loop`), independently of the covariance
(Lyapunov) figures it is compared with.
"""

from __future__ import annotations

import inspect

import control as ct
import numpy as np

from busctrl import BusParameters
from busctrl.analysis.covariance import road_driven_system
from busctrl.controllers.devices import seat_port_bus
from busctrl.controllers.stepping import discretize, run_closed_loop
from busctrl.road.profiles import paper_road


def road_plant(bus: ct.StateSpace | None = None, params: BusParameters | None = None) -> ct.StateSpace:
    """``road_driven_system`` of ``bus`` (default: the seat-port bus of ``params``) on the paper's road."""
    params = BusParameters() if params is None else params
    bus = seat_port_bus(params) if bus is None else bus
    if "wheelbase" in inspect.signature(road_driven_system).parameters:
        return road_driven_system(bus, paper_road(), wheelbase=params.wheelbase)
    return road_driven_system(bus, paper_road())  # the bus carries its geometry


def flat_white_noise(rng: np.random.Generator, n_channels: int, n: int) -> np.ndarray:
    """Unit-variance sequences, shape ``(n_channels, n)``, periodic with period ``n``.

    Every channel has a flat periodogram with random phases, on its own interleaved set
    of frequency bins (channel ``j`` on bins ``1 + j, 1 + j + n_channels, ...``), so that
    over one period the channels are exactly uncorrelated and each has a flat spectrum: the
    RMS of a linear response over one period is its spectral integral, without the
    several-percent scatter of a Gaussian record of the same length.
    """
    nb = n // 2 + 1
    X = np.zeros((n_channels, nb), complex)
    for j in range(n_channels):
        X[j, 1 + j:nb - 1:n_channels] = np.exp(2j * np.pi * rng.random(len(range(1 + j, nb - 1, n_channels))))
    x = np.fft.irfft(X, n, axis=1)
    return x / np.sqrt(np.mean(x ** 2, axis=1, keepdims=True))


def simulated_rms(plant: ct.StateSpace, outputs: list[str], forces: list[str], controller_factory, *,
                  seeds=(1, 2, 3), duration_s: float = 30.0, settle_s: float = 4.0, dt: float = 1e-3,
                  noise_inputs=("noise_left", "noise_right")) -> np.ndarray:
    """RMS of ``outputs`` and ``forces`` over one noise period, per seed: shape ``(n_seeds, n_out + n_f)``.

    The plant's unit-intensity noise inputs are :func:`flat_white_noise` of variance
    ``1/dt`` (first-order hold between samples, as the stepper does for road inputs),
    periodically extended by ``settle_s`` in front so that the analysed ``duration_s``
    is one full period in steady state. ``controller_factory(rng, n_steps)`` returns the
    stepper's controller ``(k, y, x) -> u``.
    """
    dp = discretize(plant, dt, road_inputs=list(noise_inputs), force_inputs=forces)
    n, n0 = round(duration_s / dt), round(settle_s / dt)
    io = dp.output_index(outputs)
    out = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        w = flat_white_noise(rng, len(noise_inputs), n) / np.sqrt(dt)
        y, u = run_closed_loop(dp, np.hstack([w[:, n - n0:], w]), controller_factory(rng, n + n0))
        out.append(np.sqrt(np.mean(np.vstack([y[io], u])[:, n0:] ** 2, axis=1)))
    return np.array(out)
