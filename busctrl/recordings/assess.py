"""The assessments of an evaluated seat: ISO 2631-1 Annex B health zones and Directive 2002/44/EC exposure.

Health (ISO 2631-1 §7, Annex B): each axis is assessed on its own, with the multiplying
factors ``k = 1.4, 1.4, 1.0`` (x, y, z, seated); the axis with the largest ``k·a_w`` is the
one assessed. The health guidance caution zone for a daily exposure ``T`` is, by
equation (B.1) (``a_w·T^½`` constant), ``0.45-0.90 m/s²`` at 8 h, i.e.
``[0.45, 0.90]·(8 h/T)^½``; by the VDV (B.2, ``a_w·T^¼`` constant) ``8.5-17 m/s^1.75``.

Directive 2002/44/EC (Article 3, Annex B): ``A(8) = max(1.4·a_wx, 1.4·a_wy, a_wz)·(T/8 h)^½``
against the exposure action value 0.5 m/s² and the limit value 1.15 m/s²; the daily VDV,
``max_k(k·VDV_k)·(T/T_record)^¼``, against 9.1 and 21 m/s^1.75.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

__all__ = [
    "DIRECTIVE_A8_M_S2",
    "DIRECTIVE_VDV_M_S1_75",
    "HEALTH_FACTORS",
    "HEALTH_ZONE_A8_M_S2",
    "HEALTH_ZONE_VDV_M_S1_75",
    "daily_exposure",
    "health_zone",
]

#: ISO 2631-1 §7.2.3 multiplying factors for health, seated (seat surface).
HEALTH_FACTORS: dict[str, float] = {"x": 1.4, "y": 1.4, "z": 1.0}
#: ISO 2631-1 Annex B health guidance caution zone at 8 h [m/s²] (eq. B.1).
HEALTH_ZONE_A8_M_S2: tuple[float, float] = (0.45, 0.90)
#: ISO 2631-1 Annex B caution zone of the VDV [m/s^1.75] (eq. B.2).
HEALTH_ZONE_VDV_M_S1_75: tuple[float, float] = (8.5, 17.0)
#: Directive 2002/44/EC Article 3: whole-body exposure action and limit values, A(8) [m/s²].
DIRECTIVE_A8_M_S2: tuple[float, float] = (0.5, 1.15)
#: Directive 2002/44/EC Article 3: the same as VDV [m/s^1.75].
DIRECTIVE_VDV_M_S1_75: tuple[float, float] = (9.1, 21.0)


def _zone(value: float, lower: float, upper: float) -> str:
    if value < lower:
        return "below the health guidance caution zone"
    if value <= upper:
        return "in the health guidance caution zone (potential health risks)"
    return "above the health guidance caution zone (health risks likely)"


def _against(value: float, action: float, limit: float) -> str:
    if value < action:
        return "below the exposure action value"
    if value <= limit:
        return "at or above the exposure action value, below the limit value"
    return "above the exposure limit value"


def health_zone(a_w: Mapping[str, float], vdv: Mapping[str, float], exposure_h: float,
                record_s: float) -> dict[str, object]:
    """ISO 2631-1 Annex B zone of the worst axis, by the RMS (B.1) and by the VDV (B.2).

    Parameters
    ----------
    a_w, vdv : mapping of axis to float
        Weighted RMS [m/s²] and VDV [m/s^1.75] of each recorded axis.
    exposure_h : float
        Daily exposure [h].
    record_s : float
        Duration of the record [s] (the VDV is scaled to the day by ``(T/T_record)^¼``).
    """
    axis = max(a_w, key=lambda k: HEALTH_FACTORS[k] * a_w[k])
    ka = HEALTH_FACTORS[axis] * a_w[axis]
    scale = math.sqrt(8.0 / exposure_h)
    lo, hi = (z * scale for z in HEALTH_ZONE_A8_M_S2)
    vaxis = max(vdv, key=lambda k: HEALTH_FACTORS[k] * vdv[k])
    day_vdv = HEALTH_FACTORS[vaxis] * vdv[vaxis] * (exposure_h * 3600.0 / record_s) ** 0.25
    return {
        "axis": axis, "k_a_w_m_s2": ka, "zone_lower_m_s2": lo, "zone_upper_m_s2": hi,
        "zone": _zone(ka, lo, hi),
        "vdv_axis": vaxis, "daily_vdv_m_s1_75": day_vdv,
        "zone_vdv": _zone(day_vdv, *HEALTH_ZONE_VDV_M_S1_75),
    }


def daily_exposure(a_w: Mapping[str, float], vdv: Mapping[str, float], exposure_h: float,
                   record_s: float) -> dict[str, object]:
    """Directive 2002/44/EC daily exposure A(8) and daily VDV, each against its action and limit values."""
    a8 = max(HEALTH_FACTORS[k] * v for k, v in a_w.items()) * math.sqrt(exposure_h / 8.0)
    day_vdv = max(HEALTH_FACTORS[k] * v for k, v in vdv.items()) * (exposure_h * 3600.0 / record_s) ** 0.25
    return {
        "a8_m_s2": a8, "a8_assessment": _against(a8, *DIRECTIVE_A8_M_S2),
        "vdv_m_s1_75": day_vdv, "vdv_assessment": _against(day_vdv, *DIRECTIVE_VDV_M_S1_75),
    }
