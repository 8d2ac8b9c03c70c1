"""The seat absorber: a mass on a spring and damper hung under a seat, and absorber files.

An :class:`Absorber` is frozen and validated (SI units: kg, N/m, N·s/m). The paper's
optimum set (eq. 24) is :data:`PAPER_ABSORBERS`. Absorbers are attached to a vehicle's
seats by name: a mapping ``{seat name: Absorber}``, checked against the vehicle by
:meth:`busctrl.model.vehicle.Vehicle.check_absorbers`.

Absorber file format (one table per seat)::

    [driver]
    mass = 15.0       # kg
    stiffness = 410.0 # N/m
    damping = 10.0    # N*s/m
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from busctrl.errors import ParameterError
from busctrl.model.quantities import NONNEGATIVE, Validated, quantity
from busctrl.model.toml_files import read_toml, write_atomic

__all__ = ["Absorber", "PAPER_ABSORBERS", "load_absorbers", "save_absorbers"]

_KEYS = ("mass", "stiffness", "damping")


@dataclass(frozen=True)
class Absorber(Validated):
    """A mass-spring-damper vibration absorber hung under a seat.

    Attributes
    ----------
    mass : float
        Absorber mass [kg], > 0.
    stiffness : float
        Spring between absorber and seat mass [N/m], > 0.
    damping : float
        Damper between absorber and seat mass [N·s/m], >= 0.

    Examples
    --------
    >>> from busctrl import Absorber
    >>> a = Absorber(mass=10.0, stiffness=620.0, damping=10.0)
    >>> round(a.natural_frequency, 3)  # sqrt(k/m) [rad/s]
    7.874
    >>> a.as_json()
    {'mass_kg': 10.0, 'stiffness_N_m': 620.0, 'damping_N_s_m': 10.0}
    """

    mass: float = quantity("kg", "absorber mass", symbol="m_ex")
    stiffness: float = quantity("N/m", "absorber spring", symbol="k_ex")
    damping: float = quantity("N·s/m", "absorber damper", NONNEGATIVE, symbol="c_ex")

    @property
    def natural_frequency(self) -> float:
        """Natural frequency of the absorber on a fixed base, ``sqrt(k/m)`` [rad/s]."""
        return math.sqrt(self.stiffness / self.mass)

    def as_json(self) -> dict[str, float]:
        """The absorber as plain floats named with their SI units, as every JSON output writes it.

        Returns
        -------
        dict
            ``{"mass_kg": m [kg], "stiffness_N_m": k [N/m], "damping_N_s_m": c [N·s/m]}``.
        """
        return {"mass_kg": self.mass, "stiffness_N_m": self.stiffness, "damping_N_s_m": self.damping}


#: The paper's optimum absorbers, eq. (24), keyed by seat name.
PAPER_ABSORBERS: Mapping[str, Absorber] = MappingProxyType(
    {
        "driver": Absorber(mass=15.0, stiffness=410.0, damping=10.0),
        "p1": Absorber(mass=10.0, stiffness=620.0, damping=10.0),
        "p2": Absorber(mass=10.0, stiffness=620.0, damping=10.0),
    }
)


def load_absorbers(path: str | os.PathLike[str]) -> dict[str, Absorber]:
    """Read absorbers from TOML: one table per seat with ``mass``, ``stiffness``, ``damping``.

    The tables may also sit under an ``[absorbers]`` table (see the module notes for the format).

    Parameters
    ----------
    path : str or os.PathLike
        The absorber file.

    Returns
    -------
    dict
        Seat name to :class:`Absorber`, in file order.

    Raises
    ------
    ParameterError
        If the file cannot be read, holds no absorbers, or a table has an unknown or
        missing key or an invalid value; the message names the file and the table.
    """
    data = read_toml(path)
    data = data.get("absorbers", data)
    if not isinstance(data, dict) or not data:
        raise ParameterError(f"{path}: no absorbers; an absorber file holds one table per seat, "
                             "e.g. [driver] with mass, stiffness, damping")
    out = {}
    for name, table in data.items():
        if not isinstance(table, dict):
            raise ParameterError(f"{path}: [{name}] must be a table with mass, stiffness, damping")
        unknown = sorted(set(table) - set(_KEYS))
        missing = sorted(set(_KEYS) - set(table))
        if unknown or missing:
            raise ParameterError(
                f"{path}: [{name}] has unknown keys {unknown} / missing keys {missing}; "
                "expected mass [kg], stiffness [N/m], damping [N·s/m]"
            )
        try:
            out[name] = Absorber(**table)
        except ParameterError as exc:
            raise ParameterError(f"{path}: [{name}] {exc}") from None
    return out


def save_absorbers(absorbers: Mapping[str, Absorber], path: str | os.PathLike[str]) -> None:
    """Write absorbers as TOML (the format of :func:`load_absorbers`), atomically.

    Parameters
    ----------
    absorbers : Mapping[str, Absorber]
        Seat name to absorber.
    path : str or os.PathLike
        The file to write.

    Raises
    ------
    ParameterError
        If ``absorbers`` is not a mapping of seat names to :class:`Absorber`, or the file
        cannot be written.
    """
    lines = ["# busctrl seat absorbers, SI units"]
    if not isinstance(absorbers, Mapping) or not all(isinstance(a, Absorber) for a in absorbers.values()):
        raise ParameterError(f"absorbers = {absorbers!r}: expected a mapping of seat name to Absorber")
    for name, a in absorbers.items():
        lines += [f"[{name}]", f"mass = {a.mass!r}  # [kg]", f"stiffness = {a.stiffness!r}  # [N/m]",
                  f"damping = {a.damping!r}  # [N·s/m]", ""]
    write_atomic(path, "\n".join(lines))
