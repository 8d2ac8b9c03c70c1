"""Exceptions raised by busctrl."""

from __future__ import annotations

__all__ = ["ParameterError"]


class ParameterError(ValueError):
    """A physical or numerical parameter is invalid.

    The message always names the offending parameter, the value received and the
    expected unit or range, e.g. ``"body_mass = -1.0 kg: must be a positive finite
    number"``.
    """
