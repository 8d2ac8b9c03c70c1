"""Reading recordings: CSV with a header, and ASAM MDF through ``asammdf`` (the optional ``mdf`` extra).

CSV
---
Comment lines (``#``) may come first; ``# sample_rate_hz = 1000`` there gives the rate once
when there is no time column, ``# unit = g`` a unit for every channel. Then the header:
a time column ``t_s`` (optional) and one column per channel, named ``<point>_<axis>``
(``driver_z``, ``floor_r3_z``) or renamed by a mapping file, each with its unit in
brackets where it is not m/s² (``driver_z [g]``, ``floor_r3_z (mm/s^2)``). An empty cell is
a missing sample; a time step that skips samples is a gap in every channel. Neither is
filled in: the gaps stay NaN and are reported (:meth:`Recording.problems`).

Mapping file (TOML)
-------------------
::

    [channels]
    "Acc 1" = "driver_z"                                  # logger name -> busctrl name
    "Acc 2" = { name = "floor_r3_z", unit = "g", range = 5.0 }   # range in that unit

    [floor_under]
    driver = "floor_r3"                                   # the floor point under a seat

MDF
---
``.mf4``/``.mdf``: every channel the mapping names (or already named ``<point>_<axis>``) is
read with its own time base; channels at lower rates are resampled to the highest rate
(:func:`scipy.signal.resample_poly`, which band-limits), and the recording's notes say so.

Errors (a file that cannot be read as a recording) are :class:`~busctrl.errors.ParameterError`
naming the file, the channel and the line.
"""

from __future__ import annotations

import math
import os
import re
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import scipy.signal

from busctrl.errors import ParameterError
from busctrl.model.toml_files import read_toml
from busctrl.recordings.recording import Recording, split_channel

__all__ = ["G_M_S2", "UNITS", "read_csv", "read_mapping", "read_mdf", "read_recording"]

#: Standard acceleration of gravity [m/s²] (ISO 80000-3), for channels in g.
G_M_S2 = 9.80665
#: Accepted acceleration units and their factor to m/s².
UNITS: dict[str, float] = {"m/s^2": 1.0, "m/s²": 1.0, "m/s2": 1.0, "m s-2": 1.0, "g": G_M_S2,
                           "mm/s^2": 1e-3, "mm/s²": 1e-3, "mm/s2": 1e-3}
_HEADER_UNIT = re.compile(r"^\s*(?P<name>[^\[\(]+?)\s*(?:[\[\(](?P<unit>[^\]\)]*)[\]\)])?\s*$")
_TIME_NAMES = ("t_s", "t", "time", "time_s")


def _unit_factor(unit: str | None, where: str) -> float:
    if unit is None or unit.strip() == "":
        return 1.0
    key = unit.strip().lower().replace(" ", "")
    if key not in UNITS:
        raise ParameterError(f"{where}: unit {unit!r} is not an acceleration unit; expected one of "
                             f"m/s^2, g, mm/s^2")
    return UNITS[key]


def read_mapping(path: str | os.PathLike[str] | None) -> tuple[dict[str, dict[str, Any]], dict[str, str]]:
    """``({logger name: {"name", "unit", "range"}}, {seat: floor point})`` from a mapping file."""
    if path is None:
        return {}, {}
    data = read_toml(path)
    channels: dict[str, dict[str, Any]] = {}
    for raw, spec in dict(data.get("channels", {})).items():
        entry = {"name": spec} if isinstance(spec, str) else dict(spec)
        if "name" not in entry:
            raise ParameterError(f"{path}: [channels] {raw!r}: give the busctrl name (e.g. 'driver_z')")
        split_channel(entry["name"])
        channels[str(raw)] = entry
    floor = {str(k): str(v) for k, v in dict(data.get("floor_under", {})).items()}
    return channels, floor


def _preamble(path: Path) -> tuple[int, dict[str, str]]:
    """Number of leading comment lines and their ``key = value`` settings."""
    settings: dict[str, str] = {}
    n = 0
    with open(path, encoding="utf-8-sig") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            n += 1
            key, sep, value = line[1:].partition("=") if "=" in line else line[1:].partition(":")
            if sep:
                settings[key.strip().lower()] = value.strip()
    return n, settings


def _numeric_column(col: pd.Series, path: Path, name: str, first_line: int) -> np.ndarray:
    values = pd.to_numeric(col, errors="coerce").to_numpy(dtype=float)
    raw = col.astype(str).str.strip()
    bad = np.isnan(values) & (col.notna().to_numpy()) & (raw != "").to_numpy() & (raw.str.lower() != "nan").to_numpy()
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ParameterError(f"{path}: line {first_line + i}, channel {name!r}: {col.iloc[i]!r} is not a number")
    return values


def _time_grid(t: np.ndarray, path: Path, first_line: int) -> tuple[np.ndarray, float]:
    """Sample index of every row on a uniform grid, and the rate [Hz]; gaps leave indices out."""
    if np.any(~np.isfinite(t)):
        i = int(np.argmax(~np.isfinite(t)))
        raise ParameterError(f"{path}: line {first_line + i}, channel 't_s': missing time")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0)) + 1
        raise ParameterError(f"{path}: line {first_line + i}, channel 't_s': time {t[i]!r} s does not increase")
    step = float(np.median(dt))
    k = (t - t[0]) / step
    idx = np.rint(k).astype(np.int64)
    off = np.abs(k - idx) > 0.01
    if np.any(off):
        i = int(np.argmax(off))
        raise ParameterError(f"{path}: line {first_line + i}, channel 't_s': time {t[i]!r} s is not on the "
                             f"{step:g} s grid of the record (a uniform sample rate is needed)")
    return idx, 1.0 / step


def read_csv(path: str | os.PathLike[str], *, mapping: str | os.PathLike[str] | None = None,
             sample_rate_hz: float | None = None) -> Recording:
    """Read a CSV recording (module docstring for the format).

    Parameters
    ----------
    path : path
    mapping : path, optional
        Mapping file (TOML) renaming channels, giving units, sensor ranges, floor points.
    sample_rate_hz : float, optional
        The rate [Hz] when the file has no time column (overrides ``# sample_rate_hz``).

    Returns
    -------
    Recording
    """
    path = Path(path)
    rename, floor = read_mapping(mapping)
    n_comment, settings = _preamble(path)
    try:
        df = pd.read_csv(path, skiprows=n_comment, dtype=str, skip_blank_lines=False, encoding="utf-8-sig")
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path}: not a readable CSV recording ({str(exc).splitlines()[0]})") from None
    first_line = n_comment + 2  # 1-based line of the first data row
    default_unit = settings.get("unit")
    chans, ranges, t_col = {}, {}, None
    for col in df.columns:
        m = _HEADER_UNIT.match(str(col))
        raw, unit = (m.group("name"), m.group("unit")) if m else (str(col), None)
        if raw.lower() in _TIME_NAMES:
            t_col = _numeric_column(df[col], path, raw, first_line)
            continue
        spec = rename.get(raw, {"name": raw})
        where = f"{path}: line {n_comment + 1}, channel {raw!r}"
        try:
            name = split_channel(spec["name"])[0] + "_" + split_channel(spec["name"])[1]
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from None
        factor = _unit_factor(unit or spec.get("unit") or default_unit, where)
        chans[name] = _numeric_column(df[col], path, raw, first_line) * factor
        if "range" in spec:
            ranges[name] = float(spec["range"]) * factor
    if not chans:
        raise ParameterError(f"{path}: line {n_comment + 1}: no acceleration channel in the header")
    fs = sample_rate_hz if sample_rate_hz is not None else _float_setting(settings, path)
    t0 = 0.0
    if t_col is not None:
        idx, fs_t = _time_grid(t_col, path, first_line)
        t0 = float(t_col[0])
        if fs is not None and abs(fs - fs_t) > 1e-6 * fs:
            raise ParameterError(f"{path}: the sample rate given ({fs:g} Hz) is not that of 't_s' ({fs_t:.6g} Hz)")
        fs = fs_t
        if idx[-1] + 1 != idx.size:  # skipped samples: NaN where nothing was recorded
            for name, x in chans.items():
                full = np.full(idx[-1] + 1, np.nan)
                full[idx] = x
                chans[name] = full
    if fs is None:
        raise ParameterError(f"{path}: no 't_s' column and no sample rate (give '# sample_rate_hz = ...' or "
                             "--sample-rate-hz)")
    return Recording(chans, float(fs), t0, str(path), (), ranges, floor)


def _float_setting(settings: dict[str, str], path: Path) -> float | None:
    if "sample_rate_hz" not in settings:
        return None
    try:
        return float(settings["sample_rate_hz"])
    except ValueError:
        raise ParameterError(f"{path}: '# sample_rate_hz = {settings['sample_rate_hz']}' is not a number") from None


def _resample(x: np.ndarray, fs_from: float, fs_to: float, name: str, path: Path) -> np.ndarray:
    ratio = Fraction(fs_to / fs_from).limit_denominator(1000)
    if abs(float(ratio) - fs_to / fs_from) > 1e-9 * fs_to / fs_from:
        raise ParameterError(f"{path}: channel {name!r}: its rate {fs_from:g} Hz is no simple ratio of "
                             f"{fs_to:g} Hz; cannot resample it exactly")
    return scipy.signal.resample_poly(x, ratio.numerator, ratio.denominator)


def read_mdf(path: str | os.PathLike[str], *, mapping: str | os.PathLike[str] | None = None) -> Recording:
    """Read an ASAM MDF recording (``.mf4``, ``.mdf``) through ``asammdf`` (module docstring).

    Channels not in the mapping and not named ``<point>_<axis>`` are left out (a logger
    records much else); the notes list the resampled channels.
    """
    try:  # optional dependency: pip install 'busctrl[mdf]'
        from asammdf import MDF
    except ImportError:
        raise ParameterError(f"{path}: reading MDF needs asammdf (pip install 'busctrl[mdf]')") from None
    path = Path(path)
    rename, floor = read_mapping(mapping)
    try:
        mdf = MDF(str(path))
    except Exception as exc:  # asammdf raises many types for a file it cannot parse
        raise ParameterError(f"{path}: not a readable MDF file ({exc})") from None
    signals = {}
    for raw in mdf.channels_db:
        spec = rename.get(raw, {"name": raw})
        try:
            split_channel(spec["name"])
        except ParameterError:
            continue
        sig = mdf.get(raw)
        if sig.timestamps.size < 2:
            raise ParameterError(f"{path}: channel {raw!r}: fewer than 2 samples")
        factor = _unit_factor(spec.get("unit") or sig.unit, f"{path}: channel {raw!r}")
        signals[spec["name"]] = (np.asarray(sig.samples, float) * factor, np.asarray(sig.timestamps, float), raw, spec)
    mdf.close()
    if not signals:
        raise ParameterError(f"{path}: no channel named <point>_<axis> or named in the mapping file")
    return _on_one_grid(signals, path, floor)


def _on_one_grid(signals: dict[str, tuple], path: Path, floor: dict[str, str]) -> Recording:
    rates = {}
    for name, (_, t, raw, _) in signals.items():
        dt = np.diff(t)
        step = float(np.median(dt))
        gap = np.abs(dt - step) > 0.01 * step
        if np.any(gap):
            i = int(np.argmax(gap))
            raise ParameterError(f"{path}: channel {raw!r}, sample {i + 1}: time step {dt[i]:.6g} s where the "
                                 f"record's is {step:.6g} s (a gap or an irregular time base)")
        rates[name] = 1.0 / step
    fs = max(rates.values())
    notes, chans, ranges = [], {}, {}
    for name, (x, _t, raw, spec) in signals.items():
        if not math.isclose(rates[name], fs, rel_tol=1e-6):
            x = _resample(x, rates[name], fs, raw, path)
            notes.append(f"channel {name} resampled from {rates[name]:.6g} Hz to {fs:.6g} Hz (polyphase, band-limited)")
        chans[name] = x
        if "range" in spec:
            ranges[name] = float(spec["range"]) * _unit_factor(spec.get("unit"), str(path))
    n = min(x.size for x in chans.values())
    if any(x.size != n for x in chans.values()):
        notes.append(f"channels cut to the common length {n / fs:.6g} s")
    chans = {k: v[:n] for k, v in chans.items()}
    t0 = min(float(s[1][0]) for s in signals.values())
    return Recording(chans, fs, t0, str(path), tuple(notes), ranges, floor)


def read_recording(path: str | os.PathLike[str], *, mapping: str | os.PathLike[str] | None = None,
                   sample_rate_hz: float | None = None) -> Recording:
    """Read a CSV or MDF recording by its extension (``.csv``, ``.txt``; ``.mf4``, ``.mdf``)."""
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"{p}: no such file")
    if p.suffix.lower() in (".mf4", ".mdf", ".dat"):
        return read_mdf(p, mapping=mapping)
    return read_csv(p, mapping=mapping, sample_rate_hz=sample_rate_hz)
