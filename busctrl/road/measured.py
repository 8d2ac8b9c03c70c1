"""Measured road profiles: a longitudinal elevation per wheel track, read from a delimited text file.

A profile file is delimited text (comma, semicolon, tab or whitespace, sniffed from the header)
with ``#`` comment lines allowed anywhere. Its first other line is a header naming the columns:

- the distance along the road, ``x_<unit>`` (e.g. ``x_m``, ``x_ft``);
- the elevation of each wheel track, ``left_<unit>`` and ``right_<unit>``, or a single
  ``z_<unit>`` for a road whose two tracks are alike.

Units are the suffix: ``m``, ``cm``, ``mm``, ``um``, ``km``, ``in``, ``ft``, ``mi``; everything is
converted to metres. Distance must increase strictly from row to row; it is measured from the first
sample (a file starting at ``x = 1200 m`` gives a profile starting at 0, and a note says so).
Irregular spacing (a profilometer triggered by time, a survey by hand) is resampled to the median
spacing by linear interpolation, and a note says so; the notes travel with the profile into every
result made from it (``busctrl road`` prints them). No warning is raised: the notes are the record.

Bad files are refused with :class:`~busctrl.errors.ParameterError` naming the file, the line
(1-based, counting every physical line) and the column: no header, an unknown column or unit,
a distance that does not increase, an empty cell or ``nan`` (a gap: fill it or cut the file;
busctrl does not invent road), a non-numeric cell, a row with too few cells, a single sample.
A UTF-8 byte-order mark (spreadsheets write one) is ignored.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from busctrl.errors import ParameterError
from busctrl.road.inputs import TRACKS

__all__ = ["LENGTH_UNITS", "MeasuredProfile", "read_profile", "write_profile"]

#: Length units a column name may end with, and their value in metres.
LENGTH_UNITS: dict[str, float] = {
    "m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "km": 1e3,
    "in": 0.0254, "ft": 0.3048, "mi": 1609.344,  # international inch, foot and mile (exact)
}

#: The position error, as a fraction of the spacing, below which a grid counts as uniform. Files print
#: distances rounded (e.g. ``0.150``); a sample 0.1 % of a step off its grid point changes the elevation
#: by 0.1 % of one step's change, far below any profilometer's resolution.
_UNIFORM_TOL = 1e-3

_QUANTITIES = ("x", "left", "right", "z")


@dataclass(frozen=True)
class MeasuredProfile:
    """A longitudinal road profile per wheel track, uniformly spaced from distance 0.

    Parameters
    ----------
    dx_m : float
        Sample spacing [m], > 0.
    left_m, right_m : numpy.ndarray
        Elevation of the left and the right wheel track [m], shape ``(n,)``, ``n ≥ 2``, finite.
        Sample ``k`` is at distance ``k·dx_m``.
    source : str
        The file name or a description.
    notes : tuple of str
        What was done to the data on the way in (resampling, a shifted origin, ...).
    """

    dx_m: float
    left_m: np.ndarray
    right_m: np.ndarray
    source: str = "profile"
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        try:
            dx = float(self.dx_m)
        except (TypeError, ValueError):
            dx = float("nan")
        if not (math.isfinite(dx) and dx > 0):
            raise ParameterError(f"dx_m = {self.dx_m!r} m: the sample spacing must be a positive finite number")
        object.__setattr__(self, "dx_m", dx)
        arrays = {}
        for name in ("left_m", "right_m"):
            a = np.array(getattr(self, name), dtype=float)  # a copy: the profile owns its samples
            if a.ndim != 1 or a.size < 2:
                raise ParameterError(f"{name}: expected a 1-D array of at least 2 elevations [m], "
                                     f"got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                k = int(np.flatnonzero(~np.isfinite(a))[0])
                raise ParameterError(f"{name}[{k}] = {float(a[k])!r} m: elevations must be finite")
            a.setflags(write=False)
            arrays[name] = a
        if arrays["left_m"].shape != arrays["right_m"].shape:
            raise ParameterError(f"left_m has {arrays['left_m'].size} samples, right_m {arrays['right_m'].size}: "
                                 "the two tracks must have the same length")
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        object.__setattr__(self, "source", str(self.source))
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes))

    @property
    def n_samples(self) -> int:
        """Number of samples per track."""
        return int(self.left_m.size)

    @property
    def x_m(self) -> np.ndarray:
        """Distance of each sample from the first [m], shape ``(n,)``."""
        return np.arange(self.n_samples) * self.dx_m

    @property
    def length_m(self) -> float:
        """Distance from the first sample to the last [m], ``(n − 1)·dx_m``."""
        return (self.n_samples - 1) * self.dx_m

    @property
    def tracks(self) -> tuple[str, ...]:
        """The track names, ``("left", "right")``."""
        return TRACKS

    def track(self, name: str) -> np.ndarray:
        """The elevation [m] of track ``name`` (``"left"`` or ``"right"``), shape ``(n,)``."""
        if name == "left":
            return self.left_m
        if name == "right":
            return self.right_m
        raise ParameterError(f"track = {name!r}: expected one of {', '.join(TRACKS)}")

    @property
    def elevation_m(self) -> np.ndarray:
        """Both tracks [m], shape ``(2, n)``, rows in the order of :attr:`tracks`."""
        return np.vstack([self.left_m, self.right_m])


def _sniff_delimiter(header: str) -> str | None:
    """The delimiter of the header line (``None``: runs of whitespace)."""
    for delimiter in (";", "\t", ","):
        if delimiter in header:
            return delimiter
    return None


def _split(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return line.split()
    cells = [c.strip() for c in line.split(delimiter)]
    while len(cells) > 1 and cells[-1] == "":  # a trailing delimiter (spreadsheets write one)
        cells.pop()
    return cells


def _parse_header(cells: list[str], where: str) -> list[tuple[str, float]]:
    """``(quantity, metres per unit)`` per column of the header."""
    columns = []
    for j, cell in enumerate(cells, start=1):
        name = cell.strip().strip('"').strip("'")
        quantity, _, unit = name.rpartition("_")
        quantity, unit = quantity.lower(), unit.lower().replace("µ", "u")
        try:
            float(name)
            numeric = True
        except ValueError:
            numeric = False
        if numeric:
            raise ParameterError(f"{where}, column {j}: {name!r} is a number; the first line that is not a # comment "
                                 "must be a header such as x_m,left_m,right_m or x_m,z_m")
        if quantity not in _QUANTITIES:
            raise ParameterError(f"{where}, column {j}: unknown column {name!r}; expected x_<unit>, left_<unit>, "
                                 f"right_<unit> or z_<unit> with <unit> one of {', '.join(LENGTH_UNITS)}")
        if unit not in LENGTH_UNITS:
            raise ParameterError(f"{where}, column {j} ({name}): unknown unit {unit!r}; expected one of "
                                 f"{', '.join(LENGTH_UNITS)}")
        if any(q == quantity for q, _ in columns):
            raise ParameterError(f"{where}, column {j} ({name}): a second {quantity} column")
        columns.append((quantity, LENGTH_UNITS[unit]))
    names = {q for q, _ in columns}
    if "x" not in names:
        raise ParameterError(f"{where}: no distance column x_<unit> in the header {','.join(cells)!r}")
    if "z" in names and names & {"left", "right"}:
        raise ParameterError(f"{where}: the header has z and left/right columns; give either z (both tracks alike) "
                             "or left and right")
    if "z" not in names and names != {"x", "left", "right"}:
        missing = ", ".join(sorted({"left", "right"} - names))
        raise ParameterError(f"{where}: no {missing}_<unit> column; give both left and right, or a single z")
    return columns


def _parse_cell(text: str, delimiter: str | None, where: str) -> float:
    if text == "":
        raise ParameterError(f"{where}: empty cell (a gap in the profile); fill it or cut the file there")
    try:
        value = float(text)
    except ValueError:
        if delimiter == ";" and "," in text:  # decimal comma, written with semicolon-delimited files
            try:
                value = float(text.replace(",", "."))
            except ValueError:
                value = None
        else:
            value = None
    if value is None:
        raise ParameterError(f"{where}: {text!r} is not a number")
    if not math.isfinite(value):
        raise ParameterError(f"{where}: {text!r} (a gap in the profile); fill it or cut the file there")
    return value


def _read_rows(path: Path) -> tuple[list[str], list[tuple[str, float]], np.ndarray, list[int]]:
    """Header cells, columns, the table (rows × columns, SI) and each row's line number."""
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # -sig: a byte-order mark is dropped
    except FileNotFoundError:
        raise ParameterError(f"{name}: no such profile file") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{name}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise ParameterError(f"{name}: cannot read the profile file ({exc.strerror})") from None
    header = None
    rows: list[list[float]] = []
    line_numbers: list[int] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if header is None:
            delimiter = _sniff_delimiter(line)
            header = _split(line, delimiter)
            columns = _parse_header(header, f"{name}, line {number}")
            continue
        cells = _split(line, delimiter)
        if len(cells) < len(columns):
            raise ParameterError(f"{name}, line {number}, column {len(cells) + 1} ({header[len(cells)]}): missing "
                                 f"cell ({len(cells)} cells, the header has {len(columns)} columns)")
        if len(cells) > len(columns):
            raise ParameterError(f"{name}, line {number}, column {len(columns) + 1}: {len(cells)} cells, the header "
                                 f"has {len(columns)} columns")
        rows.append([_parse_cell(c, delimiter, f"{name}, line {number}, column {j} ({header[j - 1]})")
                     for j, c in enumerate(cells, start=1)])
        line_numbers.append(number)
    if header is None:
        raise ParameterError(f"{name}, line 1: no header (the file is empty or has only # comments); expected "
                             "a header such as x_m,left_m,right_m")
    if len(rows) < 2:
        where = f"line {line_numbers[0]}" if rows else f"line {len(text.splitlines()) or 1}"
        raise ParameterError(f"{name}, {where}: {len(rows)} sample(s); a profile needs at least 2")
    table = np.asarray(rows) * np.array([scale for _, scale in columns])
    return header, columns, table, line_numbers


def read_profile(path: str | os.PathLike) -> MeasuredProfile:
    """Read a measured road profile from a delimited text file (format in the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The profile file.

    Returns
    -------
    MeasuredProfile
        Elevations per track [m], uniformly spaced from distance 0; ``notes`` say what was resampled
        or shifted.

    Raises
    ------
    ParameterError
        A bad file, naming the file, the line and the column.
    """
    path = Path(path)
    header, columns, table, lines = _read_rows(path)
    index = {q: j for j, (q, _) in enumerate(columns)}
    jx = index["x"]
    x = table[:, jx]
    steps = np.diff(x)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise ParameterError(f"{path}, line {lines[k]}, column {jx + 1} ({header[jx]}): distance "
                             f"{x[k]:.12g} m after {x[k - 1]:.12g} m; distance must increase from row to row")
    left = table[:, index.get("left", index.get("z"))]
    right = table[:, index.get("right", index.get("z"))]
    notes = []
    if x[0] != 0:
        notes.append(f"distance measured from the first sample, at {x[0]:.12g} m in the file")
    x = x - x[0]
    dx_mean = x[-1] / (x.size - 1)
    if np.max(np.abs(x - dx_mean * np.arange(x.size))) <= _UNIFORM_TOL * dx_mean:
        return MeasuredProfile(dx_m=dx_mean, left_m=left, right_m=right, source=str(path), notes=tuple(notes))
    dx = float(np.median(steps))
    n = int(np.floor(x[-1] / dx * (1 + 1e-12))) + 1  # the last grid point at or just before the last sample
    grid = dx * np.arange(n)
    notes.append(f"resampled from irregular spacing ({steps.min():.6g}–{steps.max():.6g} m) to {dx:.6g} m, "
                 "the median spacing, by linear interpolation")
    return MeasuredProfile(dx_m=dx, left_m=np.interp(grid, x, left), right_m=np.interp(grid, x, right),
                           source=str(path), notes=tuple(notes))


def write_profile(profile: MeasuredProfile, path: str | os.PathLike, *, unit: str = "m") -> None:
    """Write ``profile`` as a comma-delimited file that :func:`read_profile` reads back.

    The header comments give the source and the notes; the columns are ``x_m``, ``left_<unit>``
    and ``right_<unit>``, numbers with 17 significant digits (a round trip is exact in ``m``, and
    within a rounding of the unit conversion in any other unit).

    Parameters
    ----------
    profile : MeasuredProfile
        The profile.
    path : str or os.PathLike
        The file to write (overwritten).
    unit : str
        Unit of the elevation columns, one of :data:`LENGTH_UNITS` (default ``"m"``).
    """
    if unit not in LENGTH_UNITS:
        raise ParameterError(f"unit = {unit!r}: expected one of {', '.join(LENGTH_UNITS)}")
    scale = LENGTH_UNITS[unit]
    lines = [f"# road profile: {profile.source}"]
    lines += [f"# {note}" for note in profile.notes]
    lines.append(f"x_m,left_{unit},right_{unit}")
    data = np.column_stack([profile.x_m, profile.left_m / scale, profile.right_m / scale])
    lines += [f"{x!r},{left!r},{right!r}" for x, left, right in data.tolist()]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
