"""Selecting a system's signals by name."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from busctrl.errors import ParameterError

__all__ = ["describe_system", "signal_indices", "signal_unit"]

_MAX_NAME = 60

# Units of busctrl's signal names by prefix (longest match first): build_bus's outputs and
# inputs, road_driven_system's aw_<seat> and noises.
_UNITS_BY_PREFIX: tuple[tuple[str, str], ...] = (
    ("travel_rate_", "m/s"), ("stroke_rate_", "m/s"), ("road_rate_", "m/s"), ("deflection_", "m"),
    ("z_base_", "m"), ("v_base_", "m/s"), ("a_base_", "m/s²"), ("z_absorber_", "m"), ("v_absorber_", "m/s"),
    ("travel_", "m"), ("stroke_", "m"), ("roll_", "rad"), ("pitch_", "rad"), ("force_", "N"), ("road_", "m"),
    ("noise_", "√Hz⁻¹ (unit-intensity white noise)"), ("aw_", "m/s²"), ("z_", "m"), ("v_", "m/s"), ("a_", "m/s²"),
)


def signal_unit(name: str) -> str:
    """SI unit of a busctrl signal from its name (``"a_p1"`` -> ``"m/s²"``); ``""`` if unknown.

    Examples
    --------
    >>> from busctrl.signals import signal_unit
    >>> signal_unit("aw_driver"), signal_unit("pitch_body"), signal_unit("road_rate_front_left")
    ('m/s²', 'rad', 'm/s')
    """
    for prefix, unit in _UNITS_BY_PREFIX:
        if name.startswith(prefix):
            return unit
    return ""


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
