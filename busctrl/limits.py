"""Size limits: estimate the memory a request needs before allocating it, and refuse too much.

Every large array busctrl allocates grows with one argument (record length times
sampling rate, number of frequencies, number of road harmonics, number of designs).
:func:`check_memory` compares an estimate of the bytes needed with
:data:`MEMORY_LIMIT_BYTES` and raises :class:`~busctrl.errors.ParameterError` naming the
argument, the size asked and the limit, so a mistyped ``--duration 1e9`` ends in one line
instead of an out-of-memory kill. The per-item costs below are measured peak resident
sizes of the paper's bus (rounded up about twofold, so other vehicles fit too).
"""

from __future__ import annotations

import math

from busctrl.errors import ParameterError

__all__ = ["MEMORY_LIMIT_BYTES", "BYTES_PER_SAMPLE", "BYTES_PER_FREQUENCY", "BYTES_PER_HARMONIC",
           "MAX_DESIGNS", "check_memory", "check_count", "format_bytes"]

#: Largest working memory one request may ask for [bytes] (4 GiB).
MEMORY_LIMIT_BYTES: int = 4 * 2**30

#: Time simulation and road synthesis: bytes per time sample (measured: about 450).
BYTES_PER_SAMPLE: int = 1024

#: Frequency response: bytes per frequency point (measured: about 700 for the bus with absorbers).
BYTES_PER_FREQUENCY: int = 2048

#: Road synthesis: bytes per road harmonic (measured: about 900).
BYTES_PER_HARMONIC: int = 2048

#: Largest number of separate designs one trade study runs (each is a full H2 optimisation).
MAX_DESIGNS: int = 10_000


def format_bytes(n_bytes: float) -> str:
    """``n_bytes`` in B, KiB, MiB, GiB, TiB or PiB, three significant digits."""
    if not math.isfinite(n_bytes):
        return "an unbounded amount"
    value = float(n_bytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if value < 1024:
            return f"{value:.3g} {unit}"
        value /= 1024
    return f"{value:.3g} PiB"


def check_memory(what: str, n_items: float, bytes_per_item: float, *, hint: str = "",
                 limit: float | None = None) -> int:
    """Refuse a request whose estimated memory exceeds the limit; return ``n_items`` as an int.

    Parameters
    ----------
    what : str
        The argument(s) that set the size, as the user wrote them (e.g.
        ``"--duration 1e9 s at --sample-rate-hz 1000 Hz"``).
    n_items : float
        Number of items (samples, frequencies, harmonics) asked for; may be ``inf`` or NaN.
    bytes_per_item : float
        Estimated bytes per item [B].
    hint : str
        What the user can do instead (appended to the message).
    limit : float, optional
        [B]; default :data:`MEMORY_LIMIT_BYTES`.

    Raises
    ------
    ParameterError
        If ``n_items * bytes_per_item`` exceeds the limit, or ``n_items`` is not finite.
    """
    limit = MEMORY_LIMIT_BYTES if limit is None else limit
    need = float(n_items) * float(bytes_per_item)
    if not (math.isfinite(need) and need <= limit):
        count = f"{float(n_items):.3g}" if math.isfinite(n_items) else "unbounded"
        raise ParameterError(f"{what}: {count} points need about {format_bytes(need)} of memory, more than the "
                             f"limit of {format_bytes(limit)}" + (f"; {hint}" if hint else ""))
    return int(n_items)


def check_count(what: str, n_items: float, limit: int, *, unit: str = "items", hint: str = "") -> int:
    """Refuse more than ``limit`` items (work that grows with a count, not with memory)."""
    if not (math.isfinite(float(n_items)) and n_items <= limit):
        count = f"{float(n_items):.3g}" if math.isfinite(float(n_items)) else "unbounded"
        raise ParameterError(f"{what}: {count} {unit}, more than the limit of {limit}"
                             + (f"; {hint}" if hint else ""))
    return int(n_items)
