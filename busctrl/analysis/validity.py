"""Whether an answer means what it says: the standard error of a simulated statistic, the linear model's range.

Two checks, each stated as a number and, past its threshold, a
:class:`~busctrl.errors.ValidityWarning`:

- **A simulated statistic's standard error** (:func:`record_standard_error`). For a
  stationary Gaussian response ``x`` the mean square estimated from a record of length
  ``T`` has variance ``(2/T)∫R²(τ)dτ`` (Bendat & Piersol, *Random Data*, §8.2). A lightly
  damped mode of natural frequency ``ω_n = 2πf`` and damping ratio ``ζ`` has
  ``R(τ) ≈ R(0)·e^{−ζω_n|τ|}·cos(ω_d τ)``, so ``∫R² dτ ≈ R(0)²/(2ζω_n)`` and the relative
  standard error of the variance is ``ε² = 1/sqrt(ζ·ω_n·T) = 1/sqrt(2·B_e·T)``, with
  ``B_e = πζf`` the mode's equivalent noise bandwidth [Hz]; that of the RMS is half of it,
  ``ε = 1/(2·sqrt(ζ·ω_n·T))``. The mode with the smallest ``ζω_n`` in the road band
  sets it (its response also takes ``1/(ζω_n)`` to settle). Above
  :data:`MAX_STANDARD_ERROR` a warning names the record length that would bring it there.
  The formula is that of a Gaussian random response. busctrl's simulated road is a
  random-phase multisine with exact amplitudes, one record long: once its line spacing
  ``1/T`` resolves the mode's bandwidth and the record is many ``1/(ζω_n)`` long, its
  scatter is smaller than the formula's, so the warning errs on the safe side (the paper's
  undamped bus, ζ ≈ 5e-4 at 1.25 Hz: 400 s, ε = 40 %, a_w of p2 3.59 against 6.76 m/s²
  spectral; 2000 s, ε = 18 %, 6.64 m/s²).
- **The linear model's range** (:func:`linear_validity`). The model is linear about the
  static equilibrium: it holds while every tyre stays on the road and every spring within
  its travel. With Gaussian responses, 3σ is exceeded 0.27 % of the time: a warning is
  given when a tyre's dynamic deflection 3σ exceeds its static deflection (the dynamic
  tyre load's 3σ exceeds the static load: the wheel would leave the road), or when a
  suspension's deflection or a seat's travel 3σ exceeds :data:`SUSPENSION_TRAVEL_M` or
  :data:`SEAT_TRAVEL_M` (typical bump-stop travels of a bus suspension and of a suspended
  seat; a vehicle file does not give them).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import control as ct
import numpy as np

from busctrl.errors import ValidityWarning

__all__ = ["MAX_STANDARD_ERROR", "SEAT_TRAVEL_M", "SUSPENSION_TRAVEL_M", "record_standard_error",
           "warn_standard_error", "static_tyre_deflections", "linear_validity"]

#: Relative standard error of a simulated RMS above which a warning is given (5 %).
MAX_STANDARD_ERROR: float = 0.05

#: Suspension deflection (3σ) beyond which a bus suspension meets its bump stops [m] (±100 mm).
SUSPENSION_TRAVEL_M: float = 0.10

#: Seat travel (3σ) beyond which a suspended seat meets its end stops [m] (±75 mm).
SEAT_TRAVEL_M: float = 0.075

#: Standard gravity [m/s²] (ISO 80000-3).
_G = 9.80665


def record_standard_error(poles: np.ndarray, band_hz: Sequence[float], duration_s: float) -> dict[str, float]:
    """Relative standard error of an RMS estimated from a record of ``duration_s`` (module notes).

    Parameters
    ----------
    poles : ndarray of complex
        The system's poles [rad/s].
    band_hz : (float, float)
        The road band [Hz]; modes outside it are not excited.
    duration_s : float
        Record length [s].

    Returns
    -------
    dict
        ``relative_standard_error`` (of an RMS, ``1/(2·sqrt(ζω_n T))``), and the mode that sets
        it: ``mode_hz``, ``damping_ratio``; the record length ``duration_needed_s`` that
        gives :data:`MAX_STANDARD_ERROR`. An error of 0 if no mode lies in the band.
    """
    lam = np.asarray(poles, dtype=complex)
    lam = lam[lam.imag > 0]
    f = np.abs(lam) / (2 * np.pi)
    inside = (f >= band_hz[0]) & (f <= band_hz[1])
    if not inside.any():
        return {"relative_standard_error": 0.0, "mode_hz": math.nan, "damping_ratio": math.nan,
                "duration_needed_s": 0.0}
    decay = -lam.real[inside]  # ζ·ω_n [1/s]
    k = int(np.argmin(decay))
    rate = max(float(decay[k]), 1e-300)
    return {"relative_standard_error": 1.0 / (2.0 * math.sqrt(rate * duration_s)),
            "mode_hz": float(f[inside][k]), "damping_ratio": rate / (2 * np.pi * float(f[inside][k])),
            "duration_needed_s": 1.0 / (4.0 * MAX_STANDARD_ERROR**2 * rate)}


def warn_standard_error(error: dict[str, float], duration_s: float, *, stacklevel: int = 2) -> None:
    """Warn when ``error`` (:func:`record_standard_error`) exceeds :data:`MAX_STANDARD_ERROR`."""
    eps = error["relative_standard_error"]
    if eps > MAX_STANDARD_ERROR:
        warnings.warn(f"the simulated statistics have a relative standard error of about {100 * eps:.3g} % "
                      f"({duration_s:g} s record; the mode at {error['mode_hz']:.3g} Hz has damping ratio "
                      f"{error['damping_ratio']:.2g}): not converged; a record of about "
                      f"{error['duration_needed_s']:.3g} s gives {100 * MAX_STANDARD_ERROR:g} %, or use the "
                      "spectral method", ValidityWarning, stacklevel=stacklevel + 1)


def static_tyre_deflections(bus: ct.StateSpace, stiffness: np.ndarray, mass: np.ndarray,
                            dofs: Sequence[str]) -> dict[str, float]:
    """Each tyre's static deflection under gravity [m], from ``K x = g·M·r`` (r: unit heave of every mass).

    Parameters
    ----------
    bus : control.StateSpace
        The bus (outputs ``deflection_tyre_<wheel>``, states named after ``dofs``).
    stiffness, mass : ndarray, shape (n_dofs, n_dofs)
        Its K and M (:func:`busctrl.model.matrices.assemble`).
    dofs : sequence of str
        Their degrees of freedom; those starting with ``z_`` are vertical translations.
    """
    r = np.array([1.0 if d.startswith("z_") else 0.0 for d in dofs])
    x = np.linalg.solve(stiffness, -_G * (mass @ r))  # gravity acts downwards (z up)
    state = np.zeros(bus.nstates)
    labels = list(bus.state_labels)
    for d, value in zip(dofs, x):
        state[labels.index(d)] = value
    out = {}
    for i, name in enumerate(bus.output_labels):
        if name.startswith("deflection_tyre_"):
            out[name.removeprefix("deflection_tyre_")] = abs(float(np.asarray(bus.C)[i] @ state))
    return out


def linear_validity(rms: dict[str, float], static: dict[str, float], *, stacklevel: int = 2) -> list[str]:
    """Warn for every response whose 3σ leaves the linear model's range (module notes); return the messages.

    Parameters
    ----------
    rms : dict
        RMS of the bus's outputs ``deflection_tyre_*``, ``deflection_susp_*`` and ``travel_*`` [m].
    static : dict
        :func:`static_tyre_deflections` [m].
    """
    messages = []
    lifted = [(w, 3 * rms[f"deflection_tyre_{w}"], s) for w, s in static.items()
              if f"deflection_tyre_{w}" in rms and 3 * rms[f"deflection_tyre_{w}"] > s]
    if lifted:
        w, dyn, s = max(lifted, key=lambda t: t[1] / t[2])
        messages.append(f"outside the linear model: the tyre deflection's 3σ {1e3 * dyn:.3g} mm exceeds the static "
                        f"deflection {1e3 * s:.3g} mm at {len(lifted)} wheel(s) (worst {w}): the dynamic tyre load "
                        "exceeds the static load and the wheels would leave the road")
    for prefix, limit, what in (("deflection_susp_", SUSPENSION_TRAVEL_M, "suspension deflection"),
                                ("travel_", SEAT_TRAVEL_M, "seat travel")):
        over = {k.removeprefix(prefix): 3 * v for k, v in rms.items() if k.startswith(prefix) and 3 * v > limit}
        if over:
            k = max(over, key=over.get)
            messages.append(f"outside the linear model: the {what}'s 3σ {1e3 * over[k]:.3g} mm exceeds "
                            f"±{1e3 * limit:g} mm (a typical end-stop travel) at {len(over)} place(s) (worst {k})")
    for text in messages:
        warnings.warn(text, ValidityWarning, stacklevel=stacklevel + 1)
    return messages
