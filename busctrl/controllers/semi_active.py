"""Semi-active dampers: skyhook, groundhook and hybrid laws, continuous and on-off.

A semi-active damper can only choose its damping coefficient ``c(t)`` within
``[c_min, c_max]`` (``c_min ≥ 0``); its force is always ``force = −c(t)·v_rel`` with
``v_rel`` the relative velocity across it. The power it absorbs, ``−force·v_rel =
c·v_rel² ≥ 0``, is therefore never negative: the device is dissipative *by
construction*, whatever the law asks for.

Laws (``v_up`` the mass above the damper, ``v_low`` the one below, ``v_rel = v_up − v_low``):

skyhook
    Emulate a damper ``c_sky`` from the upper mass to the sky (desired force on the upper
    mass ``−c_sky·v_up``): ``c = c_sky·v_up/v_rel`` when ``v_up·v_rel > 0``, else ``c_min``.
groundhook
    Emulate a damper ``c_ground`` from the lower mass to the ground (desired force on the
    lower mass ``−c_ground·v_low``): ``c = −c_ground·v_low/v_rel`` when ``v_low·v_rel < 0``.
hybrid
    ``c = α·c_skyhook + (1 − α)·c_groundhook`` (each part zero where its condition fails).

clipped-optimal (:func:`clipped_damping`)
    Track a desired (e.g. LQR) force ``f_des``: ``c = −f_des/v_rel`` when that is
    positive (the force is dissipative), else ``c_min`` (Dyke et al., 1996). It needs the
    desired force from a state-feedback design, so it lives in the comparison's
    ``semi_active`` strategy (:mod:`busctrl.controllers.registry`,
    :mod:`busctrl.controllers.state_feedback`) rather than as a seat-local device.

``on_off=True`` replaces each requested coefficient by ``c_max`` wherever it is positive
(the classical two-state damper). The result is always clipped to ``[c_min, c_max]``.

At the seat port the upper mass is the seat (``v``), the lower one the body point
(``v_base``), ``v_rel = travel_rate``. At the absorber port the upper mass is the absorber
(``v_absorber``), the lower one the seat (``v``), ``v_rel = stroke_rate``; the groundhook
law there damps the *seat* (the primary mass), the usual semi-active absorber law.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np

from busctrl.controllers.devices import SeatDevice
from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.parameters import BusParameters
from busctrl.model.vehicle import Vehicle
from busctrl.model.vehicle_io import as_vehicle

__all__ = ["LAWS", "damping_command", "clipped_damping", "semi_active_damper", "semi_active_absorber",
           "damping_range"]

LAWS: tuple[str, ...] = ("skyhook", "groundhook", "hybrid")


def damping_command(law: str, v_up: np.ndarray, v_low: np.ndarray, v_rel: np.ndarray, *, c_min: float,
                    c_max: float, c_sky: float = 0.0, c_ground: float = 0.0, alpha: float = 0.5,
                    on_off: bool = False) -> np.ndarray:
    """Damping coefficient [N·s/m] chosen by a semi-active law, clipped to ``[c_min, c_max]``.

    Parameters
    ----------
    law : {"skyhook", "groundhook", "hybrid"}
    v_up, v_low, v_rel : array_like [m/s]
        Upper-mass, lower-mass and relative velocity (same shape).
    c_min, c_max : float
        Damping range [N·s/m], ``0 ≤ c_min ≤ c_max``.
    c_sky, c_ground : float
        Gains of the ideal sky / ground dampers [N·s/m].
    alpha : float
        Hybrid weight in [0, 1] (1 is pure skyhook).
    on_off : bool
        Two-state damper: ``c_max`` wherever the law asks for damping, else ``c_min``.
    """
    if law not in LAWS:
        raise ParameterError(f"law = {law!r}: expected one of {LAWS}")
    v_up, v_low, v_rel = (np.asarray(a, float) for a in (v_up, v_low, v_rel))
    safe = np.where(v_rel == 0.0, 1.0, v_rel)
    weight_sky = {"skyhook": 1.0, "groundhook": 0.0, "hybrid": alpha}[law]
    c = np.zeros(np.broadcast(v_up, v_low, v_rel).shape)
    # A tiny relative velocity makes the ideal coefficient overflow; any term of at least c_max/weight
    # already saturates the damper, so each term is capped there (same result, no inf or NaN).
    with np.errstate(over="ignore", divide="ignore"):
        if weight_sky > 0.0:
            sky = np.where(v_up * v_rel > 0.0, c_sky * v_up / safe, 0.0)
            c = c + weight_sky * np.minimum(sky, c_max / weight_sky)
        if weight_sky < 1.0:
            ground = np.where(v_low * v_rel < 0.0, -c_ground * v_low / safe, 0.0)
            c = c + (1.0 - weight_sky) * np.minimum(ground, c_max / (1.0 - weight_sky))
    if on_off:
        c = np.where(c > 0.0, c_max, c_min)
    return np.clip(c, c_min, c_max)


def clipped_damping(f_desired: np.ndarray, v_rel: np.ndarray, *, c_min: float | np.ndarray,
                    c_max: float | np.ndarray) -> np.ndarray:
    """Clipped-optimal damping [N·s/m]: the coefficient closest to realising ``f_desired``.

    ``c = clip(−f_desired/v_rel, c_min, c_max)`` where ``f_desired·v_rel < 0``, else
    ``c_min``; the damper force is then ``−c·v_rel`` (dissipative whatever ``f_desired``).

    Parameters
    ----------
    f_desired : array_like [N]
        Desired force (up on the upper mass).
    v_rel : array_like [m/s]
        Relative velocity across the damper.
    c_min, c_max : float or array_like [N·s/m]
    """
    f, v = np.asarray(f_desired, float), np.asarray(v_rel, float)
    safe = np.where(v == 0.0, 1.0, v)
    c = np.where(f * v < 0.0, -f / safe, 0.0)
    return np.clip(c, c_min, c_max)


def _check_range(c_min: float, c_max: float) -> tuple[float, float]:
    c_min, c_max = float(c_min), float(c_max)
    if not (math.isfinite(c_min) and math.isfinite(c_max) and 0.0 <= c_min <= c_max):
        raise ParameterError(f"damping range [c_min, c_max] = [{c_min}, {c_max}] N·s/m: need 0 <= c_min <= c_max")
    return c_min, c_max


def damping_range(seat: str, vehicle: Vehicle | BusParameters | None = None, *, zeta_min: float = 0.05,
                  zeta_max: float = 1.0) -> tuple[float, float]:
    """The default semi-active range of a seat damper [N·s/m]: damping ratios ``zeta_min..zeta_max``.

    ``c = 2·ζ·sqrt(k·m)`` with the seat's cushion stiffness ``k`` [N/m] and mass ``m``
    [kg] (``vehicle.seat(seat)``; any vehicle, the paper's bus by default). With the
    paper's bus: driver 100-2000 N·s/m, passengers 190-3795 N·s/m.
    """
    s = as_vehicle(vehicle).seat(seat)
    c_crit = 2.0 * math.sqrt(s.stiffness * s.mass)
    return zeta_min * c_crit, zeta_max * c_crit


def _law_system(law: str, up: str, low: str, rel: str, *, c_min: float, c_max: float, c_sky: float,
                c_ground: float, alpha: float, on_off: bool, name: str) -> ct.NonlinearIOSystem:
    if law not in LAWS:
        raise ParameterError(f"law = {law!r}: expected one of {LAWS}")
    if not 0.0 <= alpha <= 1.0:
        raise ParameterError(f"alpha = {alpha!r}: the hybrid weight must be in [0, 1]")
    params = dict(c_min=c_min, c_max=c_max, c_sky=c_sky, c_ground=c_ground, alpha=alpha)

    def force(t: float, x: np.ndarray, u: np.ndarray, p: dict) -> np.ndarray:
        c = damping_command(law, u[0], u[1], u[2], on_off=on_off, **{k: p[k] for k in params})
        return np.atleast_1d(-c * u[2])

    return ct.nlsys(None, force, inputs=[up, low, rel], outputs=["force"], params=params, name=name)


def semi_active_damper(seat: str, law: str = "skyhook", *, vehicle: Vehicle | BusParameters | None = None,
                       c_min: float | None = None, c_max: float | None = None, c_sky: float | None = None,
                       c_ground: float | None = None, alpha: float = 0.5, on_off: bool = False) -> SeatDevice:
    """A semi-active seat damper replacing the seat's passive damper.

    Parameters
    ----------
    seat : str
        Seat name (for the default range).
    law : {"skyhook", "groundhook", "hybrid"}
    vehicle : Vehicle or BusParameters, optional
        The vehicle of that seat (the paper's bus by default).
    c_min, c_max : float, optional
        Damping range [N·s/m]; default :func:`damping_range`.
    c_sky, c_ground : float, optional
        Ideal damper gains [N·s/m]; default ``c_max``.
    alpha : float
        Hybrid weight.
    on_off : bool
        Two-state instead of continuous.

    Returns
    -------
    SeatDevice
        A static ``control.nlsys`` with inputs ``v``, ``v_base``, ``travel_rate`` and output
        ``force = −c(t)·travel_rate`` [N]; the bus is built with zero cushion damping.
    """
    lo, hi = damping_range(seat, vehicle)
    c_min, c_max = _check_range(lo if c_min is None else c_min, hi if c_max is None else c_max)
    c_sky = c_max if c_sky is None else float(c_sky)
    c_ground = c_max if c_ground is None else float(c_ground)
    system = _law_system(law, "v", "v_base", "travel_rate", c_min=c_min, c_max=c_max, c_sky=c_sky,
                         c_ground=c_ground, alpha=alpha, on_off=on_off, name="semi_active_damper")
    label = f"{law} ({'on-off' if on_off else 'continuous'})"
    return SeatDevice(system, cushion_damping=0.0, label=label, vectorized=True,
                      info=dict(c_min_N_s_m=c_min, c_max_N_s_m=c_max, c_sky_N_s_m=c_sky,
                                c_ground_N_s_m=c_ground, alpha=alpha))


def semi_active_absorber(absorber: Absorber, law: str = "groundhook", *, c_min: float | None = None,
                         c_max: float | None = None, c_sky: float | None = None, c_ground: float | None = None,
                         alpha: float = 0.5, on_off: bool = False) -> SeatDevice:
    """An absorber whose damper is controllable within ``[c_min, c_max]``.

    The absorber's mass and spring are built into the bus (with zero passive damping);
    the device supplies ``force = −c(t)·stroke_rate`` between absorber and seat (up on the
    absorber, down on the seat). Default range: ``0`` to the critical damping
    ``2·sqrt(k·m)`` of the absorber on a fixed base [N·s/m]; default law: groundhook on the
    seat (the primary mass).
    """
    c_crit = 2.0 * math.sqrt(absorber.stiffness * absorber.mass)
    c_min, c_max = _check_range(0.0 if c_min is None else c_min, c_crit if c_max is None else c_max)
    c_sky = c_max if c_sky is None else float(c_sky)
    c_ground = c_max if c_ground is None else float(c_ground)
    system = _law_system(law, "v_absorber", "v", "stroke_rate", c_min=c_min, c_max=c_max, c_sky=c_sky,
                         c_ground=c_ground, alpha=alpha, on_off=on_off, name="semi_active_absorber")
    passive = Absorber(absorber.mass, absorber.stiffness, 0.0)
    return SeatDevice(system, port="absorber", absorber=passive, vectorized=True,
                      label=f"semi-active absorber, {law} ({'on-off' if on_off else 'continuous'})",
                      info=dict(c_min_N_s_m=c_min, c_max_N_s_m=c_max, mass_kg=absorber.mass,
                                stiffness_N_m=absorber.stiffness))
