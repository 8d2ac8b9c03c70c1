"""Fast modal frequency response against control.frequency_response (13-DOF bus, 10 000 frequencies).

busctrl: :func:`busctrl.analysis.frequency.frequency_response`, the public form (one modal
decomposition, the result as a named :class:`control.FrequencyResponseData`).
"""

from __future__ import annotations

import control as ct
import numpy as np
from _timing import best_time

from busctrl import PAPER_ABSORBERS, build_bus
from busctrl.analysis.frequency import ModalResponse, frequency_response

NAME = "frequency_response"


def run() -> dict:
    sys = build_bus(absorbers=PAPER_ABSORBERS)
    omega = np.linspace(0.1, 200.0, 10_000)
    t_fast, fast = best_time(lambda: frequency_response(sys, omega).frdata)
    t_engine, _ = best_time(lambda: ModalResponse(sys)(omega))  # the array engine busctrl's own paths use
    t_ref, ref = best_time(lambda: ct.frequency_response(sys, omega).frdata, repeat=3)
    scale = np.abs(ref).max(axis=2, keepdims=True)
    rel = np.abs(fast - ref) / np.where(scale > 0, scale, 1.0)
    return {
        "ratio": t_ref / t_fast,
        "baseline": f"control.frequency_response (slycot {'on' if ct.slycot_check() else 'off'}), "
                    f"{sys.noutputs}x{sys.ninputs} channels, 10000 frequencies",
        "max_rel_diff": float(rel.max()),
        # the public form builds a FrequencyResponseData (a 79 MB copy here); the array engine does not
        "ratio_array_engine": t_ref / t_engine,
    }
