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
           "MAX_DESIGNS", "MAX_STARTS", "MAX_INTERCONNECT_STATES", "check_memory", "check_count", "format_bytes",
           "frequency_response_bytes", "check_frequency_response", "port_grid_bytes", "check_interconnect"]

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

#: Largest number of start points of one multistart design (each is a local optimisation of
#: 0.1-10 s: 10,000 starts are already hours; the start points themselves are small).
MAX_STARTS: int = 10_000

#: Largest model built as a python-control interconnection (:func:`busctrl.build_bus`) [states].
#: Building one costs time growing about as ``n_states**5`` (measured on this project's
#: reference machine: 114 states, a 50-seat vehicle, 1.2 s; 214 states, 100 seats, 28 s),
#: and a 200-seat vehicle's (414 states) runs for many minutes and then asks for over
#: 14 GB. The sweep and the designs work on the assembled matrices and have no such limit.
MAX_INTERCONNECT_STATES: int = 240

#: Bytes of one complex number (numpy ``complex128``).
_COMPLEX = 16

#: Temporaries numpy makes beside the result of a broadcast product (copies, the ``+ D``).
_TEMPORARIES = 3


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


def frequency_response_bytes(n_freq: float, n_states: int, n_outputs: int, n_inputs: int, *,
                             modal: bool = True) -> float:
    """Peak bytes of a frequency response on ``n_freq`` frequencies (``analysis.frequency.ModalResponse``).

    Modal form: the resolvent ``(n_states, n_freq)`` and ``H`` ``(n_outputs·n_inputs, n_freq)``,
    complex, with :data:`_TEMPORARIES` copies of ``H``. Without a modal form (defective
    eigenvectors) one ``(n_states, n_states)`` complex matrix per frequency is solved, twice held.

    Parameters
    ----------
    n_freq : float
        Frequencies (may be ``inf``).
    n_states, n_outputs, n_inputs : int
        The system's size.
    modal : bool
        Whether the modal form is used.

    Returns
    -------
    float
        [B].
    """
    per_frequency = n_states + _TEMPORARIES * n_outputs * n_inputs
    if not modal:
        per_frequency += 2 * n_states * n_states + n_states * n_inputs
    return float(n_freq) * _COMPLEX * per_frequency


def check_frequency_response(what: str, n_freq: float, n_states: int, n_outputs: int, n_inputs: int, *,
                             modal: bool = True, hint: str = "") -> int:
    """Refuse a frequency response whose :func:`frequency_response_bytes` exceed the limit; return ``n_freq``."""
    per = frequency_response_bytes(1, n_states, n_outputs, n_inputs, modal=modal)
    return check_memory(what, n_freq, per, hint=hint or "ask for fewer frequencies, outputs or inputs")


def port_grid_bytes(n_freq: float, n_ports: int) -> float:
    """Peak bytes of a design evaluator's grid (:class:`~busctrl.design.coupling.SpectralEvaluator`) [B].

    Per frequency: the receptance ``(n_ports, n_ports)`` and the track responses
    ``(2, 2, n_ports)``, complex, with :data:`_TEMPORARIES` copies, plus a dozen real arrays
    (grid, weights, PSD, weighting).
    """
    return float(n_freq) * (_TEMPORARIES * _COMPLEX * (n_ports * n_ports + 4 * n_ports + 4) + 12 * 8)


def check_interconnect(n_states: int, name: str, n_seats: int) -> None:
    """Refuse to build an interconnection of more than :data:`MAX_INTERCONNECT_STATES` states.

    Parameters
    ----------
    n_states : int
        States of the model (twice its degrees of freedom).
    name : str
        The vehicle's name, for the message.
    n_seats : int
        Its seats, for the message.

    Raises
    ------
    ParameterError
        Naming the vehicle, its size, the estimated build time and what to use instead.
    """
    if n_states <= MAX_INTERCONNECT_STATES:
        return
    minutes = 28.0 * (n_states / 214.0) ** 5 / 60.0  # the measured scaling of the docstring above
    raise ParameterError(f"vehicle {name!r}: {n_seats} seats give a model of {n_states} states; building its "
                         f"interconnected system would take about {minutes:.3g} min and many GB (the limit is "
                         f"{MAX_INTERCONNECT_STATES} states, about 100 seats); 'busctrl sweep' and the designs "
                         "evaluate any number of seats from the assembled matrices")
