"""Measured profile files: reading, units, resampling, writing, and the refusal of bad files."""

from __future__ import annotations

import re

import numpy as np
import pytest

from busctrl.errors import ParameterError
from busctrl.road.measured import MeasuredProfile, read_profile, write_profile


def _write(tmp_path, text: str, name: str = "road.csv", encoding: str = "utf-8"):
    path = tmp_path / name
    path.write_text(text, encoding=encoding)
    return path


def test_two_tracks_in_metres(tmp_path):
    path = _write(tmp_path, "# a comment\nx_m,left_m,right_m\n0,0.001,-0.002\n0.25,0.002,0.0\n\n0.5,0.003,0.001\n")
    p = read_profile(path)
    assert p.dx_m == pytest.approx(0.25, rel=1e-15)  # one rounding of 0.5/2
    np.testing.assert_array_equal(p.left_m, [0.001, 0.002, 0.003])
    np.testing.assert_array_equal(p.right_m, [-0.002, 0.0, 0.001])
    np.testing.assert_array_equal(p.track("right"), p.right_m)
    assert p.n_samples == 3 and p.length_m == pytest.approx(0.5, rel=1e-15)
    np.testing.assert_allclose(p.x_m, [0, 0.25, 0.5], rtol=1e-15)
    assert p.tracks == ("left", "right") and p.notes == () and p.source == str(path)


@pytest.mark.parametrize(("sep", "header"), [(",", "x_ft,z_in"), (";", "x_ft;z_in"), ("\t", "x_ft\tz_in"),
                                             ("  ", "x_ft   z_in")])
def test_units_and_delimiters(tmp_path, sep, header):
    # 1 ft = 0.3048 m and 1 in = 0.0254 m exactly (international yard and pound, 1959)
    body = "\n".join(f"{k}{sep}{0.5 * k}" for k in range(4))
    p = read_profile(_write(tmp_path, f"{header}\n{body}\n"))
    assert p.dx_m == pytest.approx(0.3048, rel=1e-14)  # a few roundings of the unit conversion
    np.testing.assert_allclose(p.left_m, 0.0254 * 0.5 * np.arange(4), rtol=1e-14)
    np.testing.assert_array_equal(p.left_m, p.right_m)  # z: both tracks alike


def test_millimetres_decimal_comma_and_bom(tmp_path):
    text = "\ufeff# exported by a spreadsheet\nx_m;left_mm;right_mm;\n0;1,5;2,0;\n0,1;2,5;3,0;\n"
    p = read_profile(_write(tmp_path, text))
    np.testing.assert_allclose(p.left_m, [1.5e-3, 2.5e-3], rtol=1e-15)
    np.testing.assert_allclose(p.right_m, [2.0e-3, 3.0e-3], rtol=1e-15)


def test_origin_is_the_first_sample(tmp_path):
    p = read_profile(_write(tmp_path, "x_m,z_m\n100,0\n100.5,1e-3\n101,0\n"))
    assert p.dx_m == pytest.approx(0.5, rel=1e-12)
    assert any("100 m" in n for n in p.notes)


def test_irregular_spacing_is_resampled_linearly_and_says_so(tmp_path):
    rng = np.random.default_rng(3)
    x = np.cumsum(np.r_[0.0, rng.uniform(0.048, 0.052, 400)])
    z = 0.01 * np.sin(2 * np.pi * x / 7.0)
    p = read_profile(_write(tmp_path, "x_m,z_m\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(x.tolist(), z.tolist()))))
    assert p.dx_m == pytest.approx(np.median(np.diff(x)), rel=1e-15)
    assert p.x_m[-1] <= x[-1] and x[-1] - p.x_m[-1] < p.dx_m
    # the resampled values are the linear interpolation of the file's samples (independent: numpy.interp)
    np.testing.assert_allclose(p.left_m, np.interp(p.x_m, x, z), rtol=0, atol=1e-15)
    assert len(p.notes) == 1 and re.search(r"resampled from irregular spacing \(0\.048\d*–0\.05\d* m\)", p.notes[0])


def test_rounded_distances_count_as_uniform(tmp_path):
    # 0.05 m spacing printed with 4 decimals: exact to 5e-5 m, i.e. within 0.1 % of a step of its grid point
    x = np.arange(50) * 0.05
    p = read_profile(_write(tmp_path, "x_m,z_m\n" + "\n".join(f"{a:.4f},0" for a in x)))
    assert p.notes == () and p.n_samples == 50


def test_write_and_read_back_is_exact(tmp_path):
    rng = np.random.default_rng(1)
    p = MeasuredProfile(dx_m=0.05, left_m=rng.normal(0, 1e-3, 300), right_m=rng.normal(0, 1e-3, 300),
                        source="synthetic", notes=("a note",))
    path = tmp_path / "out.csv"
    write_profile(p, path)
    q = read_profile(path)
    np.testing.assert_array_equal(q.left_m, p.left_m)  # 17 significant digits: exact
    np.testing.assert_array_equal(q.right_m, p.right_m)
    assert q.dx_m == pytest.approx(0.05, rel=1e-13)  # x printed exactly; dx is their mean step
    write_profile(p, path, unit="mm")
    q = read_profile(path)
    np.testing.assert_allclose(q.left_m, p.left_m, rtol=1e-15, atol=0)  # one rounding in each conversion


@pytest.mark.parametrize(("text", "pattern"), [
    ("0,1\n1,2\n", r"line 1, column 1: '0' is a number.*header"),
    ("# only a comment\n", r"line 1: no header"),
    ("x_m,left_m,rite_m\n0,0,0\n", r"line 1, column 3: unknown column 'rite_m'"),
    ("x_m,left_furlong,right_m\n0,0,0\n", r"line 1, column 2 \(left_furlong\): unknown unit 'furlong'"),
    ("x_m,left_m\n0,0\n1,0\n", r"line 1: no right_<unit> column"),
    ("x_m,z_m,left_m\n0,0,0\n", r"line 1: the header has z and left/right"),
    ("left_m,right_m\n0,0\n", r"line 1: no distance column"),
    ("x_m,z_m\n0,0\n1,0\n# c\n0.5,0\n", r"line 5, column 1 \(x_m\): distance 0.5 m after 1 m"),
    ("x_m,z_m\n0,0\n1,0\n1,0\n", r"line 4, column 1 \(x_m\): distance 1 m after 1 m"),
    ("x_m,left_m,right_m\n0,0,0\n1,,0\n", r"line 3, column 2 \(left_m\): empty cell \(a gap"),
    ("x_m,left_m,right_m\n0,0,0\n1,0,nan\n", r"line 3, column 3 \(right_m\): 'nan' \(a gap"),
    ("x_m,left_m,right_m\n0,0,0\n1,0,abc\n", r"line 3, column 3 \(right_m\): 'abc' is not a number"),
    ("x_m,left_m,right_m\n0,0,0\n1,0\n", r"line 3, column 3 \(right_m\): missing cell"),
    ("x_m,z_m\n0,0\n", r"line 2: 1 sample\(s\); a profile needs at least 2"),
    ("x_m,z_m\n", r"line 1: 0 sample\(s\)"),
])
def test_bad_files_name_the_line_and_column(tmp_path, text, pattern):
    path = _write(tmp_path, text)
    with pytest.raises(ParameterError, match=re.escape(str(path)) + ", " + pattern):
        read_profile(path)


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(ParameterError, match="no such profile file"):
        read_profile(tmp_path / "absent.csv")
    path = tmp_path / "bin.csv"
    path.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(ParameterError, match="not a UTF-8 text file"):
        read_profile(path)


def test_profile_validation():
    with pytest.raises(ParameterError, match="dx_m = -1"):
        MeasuredProfile(dx_m=-1, left_m=[0, 0], right_m=[0, 0], source="s")
    with pytest.raises(ParameterError, match=r"right_m\[1\] = nan"):
        MeasuredProfile(dx_m=1, left_m=[0, 0], right_m=[0, np.nan], source="s")
    with pytest.raises(ParameterError, match="same length"):
        MeasuredProfile(dx_m=1, left_m=[0, 0, 0], right_m=[0, 0], source="s")
    with pytest.raises(ParameterError, match="at least 2"):
        MeasuredProfile(dx_m=1, left_m=[0], right_m=[0], source="s")
    p = MeasuredProfile(dx_m=1, left_m=[0, 1], right_m=[0, 2], source="s")
    with pytest.raises(ParameterError, match="track = 'middle'"):
        p.track("middle")
    assert not p.left_m.flags.writeable
