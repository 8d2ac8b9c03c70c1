"""OpenCRG road files (``.crg``): the two wheel tracks of a scanned road surface, read and written.

OpenCRG (ASAM) stores a road surface as a grid of elevations over road coordinates: ``u`` along a
reference line, ``v`` across it (positive to the left), plus the reference line's own slope and
banking. busctrl drives a vehicle straight along the reference line, so a wheel whose tyre is at
``y`` left of the vehicle's centre line runs on the long section at ``v = y``: the left track at
``v = +half_track``, the right at ``v = −half_track`` (the vehicle's front axle's tyre half-track by
default; the surface is interpolated between the file's long sections). The track elevation is
the surface's full elevation there (grid value plus the reference line's elevation and banking,
after the file's own modifiers, ``$ROAD_CRG_MODS``, as a driving simulator evaluates it). OpenCRG's
default modifiers, used when a file has none, only move the road's start to the origin (an offset
of every elevation by one constant); they are not applied, so a profile written and read back is
the same profile.

Reading and writing go through `pyopencrg <https://pypi.org/project/pyopencrg/>`_, a pure-Python
reader and writer of all four OpenCRG data formats (binary KRBI/KDBI, text LRFI/LDFI) whose
evaluation follows the official C library's; it needs nothing but numpy, so it installs anywhere
(``pip install busctrl[crg]``), where ``pycrg`` needs the ASAM C library built for the platform.
It is an optional dependency: only this module imports it.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from busctrl.errors import ParameterError
from busctrl.model.vehicle_io import as_vehicle
from busctrl.road.measured import MeasuredProfile

__all__ = ["DEFAULT_HALF_TRACK_M", "EXAMPLE_CRG", "read_crg", "write_crg", "half_track_of"]

#: Half-track used when no vehicle is given [m]: the paper's bus (tyres 1.0 m either side).
DEFAULT_HALF_TRACK_M: float = 1.0

#: The shipped example (synthetic, labelled so in its comment block): 80 m of an ISO 8608 class B road at
#: 0.1 m spacing, tracks at v = ±1 m, with a 75 mm TRL circular hump from 30 m.
EXAMPLE_CRG: Path = Path(__file__).resolve().parent.parent / "roads" / "synthetic_street_hump.crg"

_FORMATS = ("LDFI", "LRFI", "KDBI", "KRBI")


def _pyopencrg() -> Any:
    # optional dependency (the crg extra), imported where it is needed
    try:
        import pyopencrg
    except ImportError:
        raise ParameterError("reading or writing .crg files needs pyopencrg: pip install 'busctrl[crg]' "
                             "(or pip install pyopencrg)") from None
    return pyopencrg


def half_track_of(vehicle: Any) -> float:
    """The tyre half-track of ``vehicle``'s front axle [m] (where its wheels run across the road)."""
    v = as_vehicle(vehicle)
    front = max(v.axles, key=lambda a: a.x)
    return float(front.tyre_half_track)


def _check_half_track(half_track_m: float) -> float:
    try:
        h = float(half_track_m)
    except (TypeError, ValueError):
        h = float("nan")
    if not (math.isfinite(h) and h > 0):
        raise ParameterError(f"half_track_m = {half_track_m!r} m: must be a positive finite number")
    return h


def read_crg(path: str | os.PathLike, *, half_track_m: float = DEFAULT_HALF_TRACK_M) -> MeasuredProfile:
    """The two wheel tracks of an OpenCRG file, at ``v = ±half_track_m`` from its reference line.

    Parameters
    ----------
    path : str or path-like
        The ``.crg`` file (any OpenCRG data format).
    half_track_m : float
        Lateral offset of each wheel track from the reference line [m] (left ``+``, right ``−``).

    Returns
    -------
    MeasuredProfile
        Sampled at the file's ``u`` increment from its first cross section (distance 0 there).

    Raises
    ------
    ParameterError
        No such file, a file pyopencrg refuses (its reason, with the file name), a track outside the
        file's lateral extent, or no data (NaN) on a track, naming the distance.
    """
    h = _check_half_track(half_track_m)
    name = os.fspath(path)
    if not Path(name).is_file():
        raise ParameterError(f"{name}: no such OpenCRG file")
    crg = _pyopencrg()
    try:
        road = crg.read(name)
        if road.mods:  # the file's own modifiers (scale, shift, fill), as a simulator applies them
            road = road.apply_mods()
    except (ValueError, OSError) as exc:  # pyopencrg's format and check errors are ValueErrors
        raise ParameterError(f"{name}: not a readable OpenCRG file ({exc})") from None
    v_min, v_max = float(np.min(road.v)), float(np.max(road.v))
    if not (v_min <= -h and h <= v_max):
        raise ParameterError(f"{name}: half_track_m = {h:g} m: the wheel tracks at v = ±{h:g} m lie outside the "
                             f"file's long sections ({v_min:g} m to {v_max:g} m)")
    u = float(road.u_start) + float(road.u_inc) * np.arange(int(road.nu))
    tracks = {}
    for side, v in (("left", h), ("right", -h)):
        z = np.asarray(road.uv_to_z(u, np.full(u.size, v)), dtype=float)
        bad = np.flatnonzero(~np.isfinite(z))
        if bad.size:
            raise ParameterError(f"{name}: the {side} track (v = {v:g} m) has no data at u = {u[bad[0]]:g} m "
                                 f"({bad.size} samples); fill the file's holes first")
        tracks[side] = z
    notes = (f"OpenCRG file, wheel tracks at v = ±{h:g} m from the reference line",)
    if float(road.u_start) != 0.0:
        notes += (f"distance measured from the first cross section (u = {float(road.u_start):g} m)",)
    return MeasuredProfile(dx_m=float(road.u_inc), left_m=tracks["left"], right_m=tracks["right"], source=name,
                           notes=notes)


def write_crg(profile: MeasuredProfile, path: str | os.PathLike, *, half_track_m: float = DEFAULT_HALF_TRACK_M,
              fmt: str = "LDFI", comments: tuple[str, ...] = ()) -> None:
    """Write ``profile`` as an OpenCRG file: a straight flat reference line, the tracks at ``v = ±half_track_m``.

    Parameters
    ----------
    profile : MeasuredProfile
    path : str or path-like
        The ``.crg`` file to write (overwritten).
    half_track_m : float
        Lateral offset of each track [m]; the file holds two long sections, right then left.
    fmt : {"LDFI", "LRFI", "KDBI", "KRBI"}
        OpenCRG data format: text double precision (default, exact to ~1e-15 m), text single,
        binary double, binary single.
    comments : tuple of str
        Lines of the file's comment block (the profile's source and notes are added).
    """
    if not isinstance(profile, MeasuredProfile):
        raise ParameterError(f"profile = {profile!r}: expected a busctrl.road.measured.MeasuredProfile")
    h = _check_half_track(half_track_m)
    if fmt not in _FORMATS:
        raise ParameterError(f"fmt = {fmt!r}: expected one of {', '.join(_FORMATS)}")
    crg = _pyopencrg()
    z = np.column_stack([profile.right_m, profile.left_m])  # long sections ordered right (v < 0) to left
    lines = [*comments, f"source: {profile.source}", *profile.notes, "written by busctrl"]
    road = crg.CrgRoad(z, u_inc=profile.dx_m, v=[-h, h], comments=lines)
    road.save(os.fspath(path), fmt=fmt)
