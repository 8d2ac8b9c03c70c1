"""Selecting a system's signals by name."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from busctrl.errors import ParameterError

__all__ = ["describe_system", "signal_indices", "signal_unit"]

_MAX_NAME = 60

#: SI unit of busctrl's signals by name prefix; :func:`signal_unit` takes the longest prefix
#: that matches, so ``stroke_rate_`` wins over ``stroke_`` whatever the order here.
#: Outputs of :func:`busctrl.build_bus` (:mod:`busctrl.model.bus`), of
#: :func:`busctrl.controllers.devices.seat_port_bus` (``v_absorber_``, ``stroke_rate_``) and of
#: :func:`busctrl.analysis.covariance.road_driven_system` (``aw_``, ``road_``, ``road_rate_``);
#: inputs ``road_``, ``road_rate_``, ``force_`` (also ``force_absorber_``) and ``noise_``.
_UNITS_BY_PREFIX: dict[str, str] = {
    "z_": "m", "v_": "m/s", "a_": "m/s²",                       # seat mass, body, axles
    "z_base_": "m", "v_base_": "m/s", "a_base_": "m/s²",        # the body point under a seat
    "z_absorber_": "m", "v_absorber_": "m/s",                   # absorber mass
    "travel_": "m", "travel_rate_": "m/s",                      # seat relative to its base
    "stroke_": "m", "stroke_rate_": "m/s",                      # absorber relative to its seat
    "deflection_": "m",                                         # suspension, tyre
    "roll_": "rad", "pitch_": "rad",
    "force_": "N",
    "aw_": "m/s²",                                              # ISO 2631-1 Wk-weighted acceleration
    "road_": "m", "road_rate_": "m/s",
    # unit-intensity white noise, E[w(t) w(t+τ)] = δ(τ) with δ in 1/s: w in s^-½ = √Hz
    "noise_": "√Hz",
}

#: Whole names that are no prefix: the pseudo input of the paper's all-wheel harmonic road
#: (:data:`busctrl.analysis.frequency.HARMONIC_ROAD_INPUT`), per metre of road.
_UNITS_BY_NAME: dict[str, str] = {"harmonic_road": "m"}


def signal_unit(name: str) -> str:
    """SI unit of a busctrl signal from its name (``"a_p1"`` -> ``"m/s²"``); ``""`` if unknown.

    The one unit table of busctrl: the plots' axis labels and the PSD units of
    :class:`busctrl.analysis.psd.ResponsePSD` come from here.

    Parameters
    ----------
    name : str
        An input or output label of a busctrl system, e.g. ``"stroke_rate_p1"``.

    Returns
    -------
    str
        The unit (``"m"``, ``"m/s"``, ``"m/s²"``, ``"rad"``, ``"N"``, ``"√Hz"``), or ``""``
        for a name not in the table (e.g. ``perf_*``, ``sensor_noise_*``): callers show
        ``""`` as "unit unknown" (:func:`busctrl.metrics.psd_unit` gives ``"unit²/Hz"``).
        For input and output labels only: a state label's ``_rate`` suffix is not read
        (``"z_body_rate"`` gives ``"m"``).

    Examples
    --------
    >>> from busctrl.signals import signal_unit
    >>> signal_unit("aw_driver"), signal_unit("pitch_body"), signal_unit("road_rate_front_left")
    ('m/s²', 'rad', 'm/s')
    >>> signal_unit("stroke_rate_p1"), signal_unit("stroke_p1"), signal_unit("harmonic_road")
    ('m/s', 'm', 'm')
    >>> signal_unit("perf_aw_driver")
    ''
    """
    if name in _UNITS_BY_NAME:
        return _UNITS_BY_NAME[name]
    matches = [prefix for prefix in _UNITS_BY_PREFIX if name.startswith(prefix)]
    return _UNITS_BY_PREFIX[max(matches, key=len)] if matches else ""


def describe_system(sys: Any) -> str:
    """A short description of ``sys`` for error messages: its type, name and time base.

    Never the system's printout (a state-space system's ``repr`` lists every matrix: tens
    of kilobytes for the bus). At most about 120 characters.

    Examples
    --------
    >>> import control as ct
    >>> from busctrl.signals import describe_system
    >>> describe_system(ct.ss([[-1.0]], [[1.0]], [[1.0]], 0, 0.01, name="G"))
    "StateSpace 'G' (discrete, dt = 0.01 s)"
    >>> describe_system(3.0)
    'float'
    """
    kind = type(sys).__name__
    name = getattr(sys, "name", None)
    if not isinstance(name, str):
        return kind
    if len(name) > _MAX_NAME:
        name = name[:_MAX_NAME - 3] + "..."
    out = f"{kind} {name!r}"
    dt = getattr(sys, "dt", None)
    if dt is True:
        out += " (discrete, unspecified dt)"
    elif isinstance(dt, (int, float)) and not isinstance(dt, bool) and dt != 0:
        out += f" (discrete, dt = {dt:g} s)"
    return out


def signal_indices(labels: Sequence[str], wanted: Sequence[str] | str | None, kind: str,
                   sysname: str) -> list[int]:
    """Positions of the signals ``wanted`` among ``labels`` (all of them for ``None``).

    Parameters
    ----------
    labels : sequence of str
        A system's ``input_labels``, ``output_labels`` or ``state_labels``.
    wanted : str, sequence of str or None
        The names asked for, in the order wanted.
    kind : str
        ``"input"``, ``"output"``, ... for the error message.
    sysname : str
        The system's name, for the error message.

    Raises
    ------
    ParameterError
        Naming every missing signal and listing the available ones.
    """
    labels = list(labels)
    if wanted is None:
        return list(range(len(labels)))
    if isinstance(wanted, str):
        wanted = [wanted]
    missing = [w for w in wanted if w not in labels]
    if missing:
        raise ParameterError(f"{kind}(s) {missing} not in system {sysname!r}; available: {labels}")
    return [labels.index(w) for w in wanted]
