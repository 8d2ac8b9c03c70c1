"""OpenCRG files: written and read back, the wheel tracks at the half-track, the shipped example, refusals;
a profile through CSV and through CRG drives the bus to the same seat accelerations."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pyopencrg")

from busctrl import build_bus
from busctrl.analysis.simulation import simulate
from busctrl.cli import main
from busctrl.errors import ParameterError
from busctrl.road.crg import EXAMPLE_CRG, half_track_of, read_crg, write_crg
from busctrl.road.events import Hump
from busctrl.road.measured import MeasuredProfile, read_profile, write_profile
from busctrl.road.spec import make_road


def _profile(n: int = 600, dx: float = 0.05) -> MeasuredProfile:
    rng = np.random.default_rng(42)
    left = np.cumsum(rng.normal(0, 1e-3, n))  # a rough, correlated-in-distance profile [m]
    right = 0.6 * left + np.cumsum(rng.normal(0, 6e-4, n))
    return MeasuredProfile(dx, left, right, source="random walk")


@pytest.mark.parametrize("fmt", ["LDFI", "KDBI"])
def test_written_and_read_back(tmp_path, fmt):
    """The double-precision formats keep every elevation to rounding (1e-15 m); spacing and length too."""
    prof = _profile()
    path = tmp_path / "road.crg"
    write_crg(prof, path, fmt=fmt, half_track_m=0.9)
    back = read_crg(path, half_track_m=0.9)
    assert back.dx_m == pytest.approx(prof.dx_m, rel=1e-15)
    assert back.n_samples == prof.n_samples
    assert np.max(np.abs(back.left_m - prof.left_m)) < 1e-14
    assert np.max(np.abs(back.right_m - prof.right_m)) < 1e-14


def test_tracks_at_the_half_track(tmp_path):
    """A surface linear across the road, z = a + b·v: the tracks read at v = ±h are a ± b·h exactly
    (bilinear interpolation between long sections is exact on a linear surface)."""
    import pyopencrg

    u = np.arange(101) * 0.1
    v = np.array([-1.5, -0.5, 0.5, 1.5])
    a = 0.01 * np.sin(u)
    b = 0.004
    road = pyopencrg.CrgRoad(a[:, None] + b * v[None, :], u_inc=0.1, v=v)
    path = tmp_path / "banked.crg"
    road.save(str(path), fmt="LDFI")
    prof = read_crg(path, half_track_m=1.1)
    assert np.allclose(prof.left_m, a + b * 1.1, rtol=0, atol=1e-15)
    assert np.allclose(prof.right_m, a - b * 1.1, rtol=0, atol=1e-15)
    with pytest.raises(ParameterError, match=r"outside the file's long sections \(-1.5 m to 1.5 m\)"):
        read_crg(path, half_track_m=1.6)


def test_csv_and_crg_drive_the_same_seat_accelerations(tmp_path):
    """The same profile written to CSV and to CRG, read back and driven: seat accelerations equal to 1e-9 of
    their peak (the files keep the elevations to ~1e-15 m; the simulation is linear in them)."""
    prof = _profile()
    write_profile(prof, tmp_path / "road.csv")
    write_crg(prof, tmp_path / "road.crg")
    bus = build_bus()
    seats = [f"a_{s}" for s in bus.vehicle.seat_names]
    t = np.arange(0, 2.5, 1e-3)  # 25 m of the 29.95 m profile at 10 m/s
    runs = []
    for name in ("road.csv", "road.crg"):
        road = make_road(str(tmp_path / name), 10.0, vehicle=bus.vehicle)
        runs.append(np.asarray(simulate(bus, road.drive(t, bus.vehicle), outputs=seats).outputs))
    peak = np.max(np.abs(runs[0]))
    assert peak > 0.1
    assert np.max(np.abs(runs[0] - runs[1])) <= 1e-9 * peak


def test_shipped_example():
    """The shipped file (synthetic, as its comment says): 80 m at 0.1 m; the TRL hump (75 mm, 3.7 m from 30 m)
    stands above the class B roughness: the crown region's mean rise against the 2 m before it is near 75 mm."""
    assert "SYNTHETIC" in EXAMPLE_CRG.read_text(errors="replace")[:300]
    prof = read_crg(EXAMPLE_CRG, half_track_m=half_track_of(None))
    assert prof.dx_m == pytest.approx(0.1) and prof.length_m == pytest.approx(80.0)
    x = prof.x_m
    crown = (x > 31.6) & (x < 32.1)
    before = (x > 28.0) & (x < 30.0)
    for track in (prof.left_m, prof.right_m):
        rise = track[crown].mean() - track[before].mean()
        # the hump's mean height over the crown window is 74.3 mm; the class B roughness (RMS ~6 mm over the
        # band, much less between points 2 m apart) moves it by a few mm
        assert 0.060 < rise < 0.090
    hump = Hump(length=3.7, height=0.075, at=30.0)
    assert float(hump.elevation(x[crown]).mean()) == pytest.approx(0.0743, abs=5e-4)


def test_simulate_over_the_shipped_crg(capsys):
    assert main(["simulate", "--road", str(EXAMPLE_CRG), "--speed-kmh", "30", "--json"]) == 0
    out = capsys.readouterr().out
    assert '"driver"' in out and '"vdv_m_s1_75"' in out


def test_bad_crg_files(tmp_path):
    with pytest.raises(ParameterError, match="no such OpenCRG file"):
        read_crg(tmp_path / "missing.crg")
    junk = tmp_path / "junk.crg"
    junk.write_text("this is not an OpenCRG file\n")
    with pytest.raises(ParameterError, match=r"junk\.crg: not a readable OpenCRG file"):
        read_crg(junk)
    with pytest.raises(ParameterError, match="half_track_m"):
        read_crg(EXAMPLE_CRG, half_track_m=-1)


def test_csv_written_from_a_crg_reads_the_same(tmp_path):
    """CRG -> CSV -> profile: the text file keeps the elevations (write_profile's digits) to 1e-12 m."""
    prof = read_crg(EXAMPLE_CRG)
    write_profile(prof, tmp_path / "example.csv")
    back = read_profile(tmp_path / "example.csv")
    assert np.max(np.abs(back.left_m - prof.left_m)) < 1e-12
