"""Exceptions raised by busctrl."""

from __future__ import annotations

__all__ = ["ParameterError", "ValidityWarning"]


class ParameterError(ValueError):
    """A physical or numerical parameter is invalid.

    The message always names the offending parameter, the value received and the
    expected unit or range, e.g. ``"body_mass = -1.0 kg: must be a positive finite
    number"``.
    """


class ValidityWarning(UserWarning):
    """An answer was computed but may not mean what it says.

    E.g. a simulated statistic whose standard error exceeds a few per cent (the record is too
    short for the modes' bandwidths), a linear answer outside the range where the linear
    model holds (the wheels would leave the road), or a frequency grid too coarse for the
    least damped mode. The message states the number and what would make it valid. The
    command line prints it as one ``warning:`` line on stderr.
    """
