"""What each nonlinear element did during a transient run: contact, peak force, travel used, lift-off."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from busctrl.plain import plain

if TYPE_CHECKING:  # typing only: the element set lives in the engine module
    import pandas as pd

    from busctrl.analysis.transient import ElementSet

__all__ = ["ElementEntry", "ElementReport", "element_report"]


@dataclass(frozen=True)
class ElementEntry:
    """One element's record.

    Attributes
    ----------
    name : str
        ``bump_stop_<wheel>``, ``rebound_stop_<wheel>``, ``end_stop_<seat>``,
        ``damper_curve_<wheel>``, ``spring_curve_<wheel>`` or ``tyre_<wheel>``.
    kind : str
        ``"bump_stop"``, ``"rebound_stop"``, ``"end_stop"``, ``"damper_curve"``, ``"spring_curve"``, ``"tyre_lift_off"``.
    part : str
        The wheel or seat.
    contact_s : float
        Total time in contact (stops) or lifted off (tyres) [s], counted in samples.
    first_contact_s : float or None
        When contact (or lift-off) first began [s], interpolated between samples; None if never.
    peak_force_n : float
        Largest magnitude of the element's extra force [N] (a stop's contact force; a curve's
        difference from the linear element; a tyre's pull it could not give).
    travel_used : float or None
        Largest travel towards the stop over its clearance [-] (1 = contact); None for curves and tyres.
    """

    name: str
    kind: str
    part: str
    contact_s: float
    first_contact_s: float | None
    peak_force_n: float
    travel_used: float | None


@dataclass(frozen=True)
class ElementReport:
    """Every element's :class:`ElementEntry` of one run."""

    entries: tuple[ElementEntry, ...]

    def __getitem__(self, name: str) -> ElementEntry:
        for e in self.entries:
            if e.name == name:
                return e
        raise KeyError(f"{name!r}: elements are {[e.name for e in self.entries]}")

    def as_json(self) -> list[dict[str, Any]]:
        """One JSON-ready dict per element."""
        return plain([asdict(e) for e in self.entries])

    def to_frame(self) -> pd.DataFrame:
        """A table with one row per element, indexed by name."""
        import pandas as pd  # optional at import time: pandas is only needed for tables

        return pd.DataFrame([asdict(e) for e in self.entries]).set_index("name")


def _first_crossing(t: np.ndarray, margin: np.ndarray) -> float | None:
    """The first time ``margin`` (positive in contact) crosses zero upwards, linearly interpolated [s]."""
    hit = np.flatnonzero(margin > 0)
    if hit.size == 0:
        return None
    k = int(hit[0])
    if k == 0:
        return float(t[0])
    a, b = margin[k - 1], margin[k]
    return float(t[k - 1] + (t[k] - t[k - 1]) * (-a) / (b - a))


def _stop_entry(name: str, kind: str, part: str, t: np.ndarray, travel: np.ndarray, clearance: float,
                stiffness: float) -> ElementEntry:
    margin = travel - clearance
    dt = float(t[1] - t[0])
    return ElementEntry(name, kind, part, float(np.count_nonzero(margin > 0) * dt), _first_crossing(t, margin),
                        float(stiffness * max(np.max(margin), 0.0)), float(np.max(travel) / clearance))


def element_report(elements: ElementSet, t: np.ndarray, d: np.ndarray, v: np.ndarray, f: np.ndarray
                   ) -> ElementReport:
    """The report of a run from the element coordinates ``d`` [m], rates ``v`` [m/s] and forces ``f`` [N]."""
    entries: list[ElementEntry] = []
    dt = float(t[1] - t[0])
    for i, (label, kind) in enumerate(zip(elements.labels, elements.kinds, strict=True)):
        if kind == "seat":
            travel = np.abs(d[i])
            entries.append(_stop_entry(f"end_stop_{label}", "end_stop", label, t, travel,
                                       float(elements.rebound_clearance[i]), float(elements.rebound_stiffness[i])))
            continue
        if kind == "tyre":
            _, k_t, c_t, load = next(x for x in elements.tyre if x[0] == i)
            margin = k_t * d[i] + c_t * v[i] - load
            entries.append(ElementEntry(f"tyre_{label}", "tyre_lift_off", label,
                                        float(np.count_nonzero(margin > 0) * dt), _first_crossing(t, margin),
                                        float(np.max(np.abs(f[i]))), None))
            continue
        for key, travel in (("bump", -d[i]), ("rebound", d[i])):
            clearance = float(getattr(elements, f"{key}_clearance")[i])
            if np.isfinite(clearance):
                entries.append(_stop_entry(f"{key}_stop_{label}", f"{key}_stop", label, t, travel, clearance,
                                           float(getattr(elements, f"{key}_stiffness")[i])))
        for key, table, x in (("spring_curve", elements.spring, d[i]), ("damper_curve", elements.damper, v[i])):
            for row, curve, lin in table:
                if row == i:
                    extra = curve(x) - (float(curve(0.0)) if key == "spring_curve" else 0.0) - lin * x
                    entries.append(ElementEntry(f"{key}_{label}", key, label, 0.0, None,
                                                float(np.max(np.abs(extra))), None))
    return ElementReport(tuple(entries))
