"""Validated SI quantities: dataclass fields that carry their unit, and the check every value passes.

A field made with :func:`quantity` records its SI unit, a short description and the range
its values must lie in (:data:`POSITIVE`, :data:`NONNEGATIVE` or :data:`FINITE`). A frozen
dataclass that mixes in :class:`Validated` checks and normalises every such field to a
float when it is made, raising :class:`~busctrl.ParameterError` naming the field, the
value and its unit. The vehicle's parts (:mod:`busctrl.model.vehicle`), the absorber
(:mod:`busctrl.model.absorber`) and the paper's flat parameter set
(:mod:`busctrl.model.parameters`) are all built this way, so a value is checked, and an
invalid one reported, the same way everywhere.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from busctrl.errors import ParameterError

__all__ = ["POSITIVE", "NONNEGATIVE", "FINITE", "quantity", "check_number", "Validated"]

#: Range kind: a strictly positive finite number.
POSITIVE = "positive"
#: Range kind: a finite number >= 0.
NONNEGATIVE = "nonnegative"
#: Range kind: any finite number (signed coordinates).
FINITE = "finite"

_RANGE_TEXT = {
    POSITIVE: "must be a positive finite number",
    NONNEGATIVE: "must be a finite number >= 0",
    FINITE: "must be a finite number",
}


def quantity(unit: str, doc: str, kind: str = POSITIVE, *, default: Any = dataclasses.MISSING,
             symbol: str | None = None) -> Any:
    """A dataclass field holding a number in ``unit``, checked by :class:`Validated`.

    Parameters
    ----------
    unit : str
        SI unit, e.g. ``"N/m"``.
    doc : str
        Short description (documentation tables use it).
    kind : {POSITIVE, NONNEGATIVE, FINITE}
        Range the value must lie in.
    default : float or None, optional
        Default value; ``None`` makes the quantity optional (``None`` is then accepted).
    symbol : str, optional
        The paper's symbol, e.g. ``"c_sv"``.

    Returns
    -------
    dataclasses.Field
        With ``metadata`` keys ``unit``, ``doc``, ``kind`` (and ``symbol`` if given).
    """
    metadata = {"unit": unit, "doc": doc, "kind": kind}
    if symbol is not None:
        metadata["symbol"] = symbol
    return dataclasses.field(default=default, metadata=metadata)


def check_number(where: str, value: Any, unit: str, kind: str) -> float:
    """Return ``value`` as a float, or raise :class:`ParameterError` naming ``where``.

    Parameters
    ----------
    where : str
        What the value is, for the message (``"body_mass"``, ``"seat 'p1'.damping"``).
    value : Any
        A Python or numpy real number; ``bool`` is refused.
    unit : str
        Its SI unit, for the message.
    kind : {POSITIVE, NONNEGATIVE, FINITE}
        Range it must lie in.

    Returns
    -------
    float
        ``value`` in ``unit``.

    Raises
    ------
    ParameterError
        If ``value`` is not a number, not finite (an integer beyond the float range counts
        as not finite), or outside ``kind``'s range.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(f"{where} = {value!r} ({type(value).__name__}): expected a number in {unit}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the float range (e.g. 340 digits)
        raise ParameterError(f"{where} = {str(value)[:12]}... ({len(str(value))} digits) {unit}: "
                             f"{_RANGE_TEXT[kind]}") from None
    ok = math.isfinite(number) and (kind == FINITE or (kind == NONNEGATIVE and number >= 0.0)
                                    or (kind == POSITIVE and number > 0.0))
    if not ok:
        raise ParameterError(f"{where} = {number!r} {unit}: {_RANGE_TEXT[kind]}")
    return number


class Validated:
    """Mixin for frozen dataclasses: every :func:`quantity` field is checked and made a float.

    A field without a unit (a name) is left to the class; an optional quantity (default
    ``None``) may be ``None``. Messages name the field as ``<prefix>.<field>`` where the
    class's :meth:`_where` gives a prefix (``"body"``, ``"seat 'p1'"``), else as the field.
    """

    def _where(self) -> str:
        """Prefix of the field names in messages; empty: the field name alone."""
        return ""

    def __post_init__(self) -> None:
        prefix = self._where()
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            if "unit" not in f.metadata:
                continue
            value = getattr(self, f.name)
            if value is None and f.default is None:
                continue
            where = f"{prefix}.{f.name}" if prefix else f.name
            object.__setattr__(self, f.name, check_number(where, value, f.metadata["unit"], f.metadata["kind"]))

    def replace(self, **changes: Any) -> Any:
        """Return a validated copy with some fields changed.

        Parameters
        ----------
        **changes : float
            New values by field name, in the fields' SI units.

        Returns
        -------
        Same type as ``self``

        Raises
        ------
        ParameterError
            If a name is not a field, or a new value is invalid.
        """
        names = {f.name for f in dataclasses.fields(self)}  # type: ignore[arg-type]
        unknown = sorted(set(changes) - names)
        if unknown:
            raise ParameterError(
                f"unknown {type(self).__name__} parameter(s) {unknown}; valid names: {sorted(names)}"
            )
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    @classmethod
    def units(cls) -> dict[str, str]:
        """Field name to its SI unit (quantities only)."""
        return {f.name: f.metadata["unit"] for f in dataclasses.fields(cls) if "unit" in f.metadata}  # type: ignore[arg-type]
