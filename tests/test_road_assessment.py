"""busctrl road FILE: the analysis of a measured road (library result, JSON, frame, figure, command line)."""

from __future__ import annotations

import json

import matplotlib
import numpy as np
import pytest

from busctrl.cli import main
from busctrl.errors import ParameterError
from busctrl.metrics import ELEVATION_RMS, IRI, MRI
from busctrl.road.assessment import analyze_road
from busctrl.road.iri import iri
from busctrl.road.iso8608_fit import fit_iso8608
from busctrl.road.measured import EXAMPLE_PROFILES, MeasuredProfile, example_profile, example_profile_path

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def iso_c():
    return example_profile("iso_c_200m")


def test_examples_are_small_synthetic_and_what_they_say(iso_c):
    for name in EXAMPLE_PROFILES:
        path = example_profile_path(name)
        assert path.stat().st_size < 200_000
        assert "SYNTHETIC" in path.read_text(encoding="utf-8").splitlines()[0]
    assert iso_c.dx_m == pytest.approx(0.05, rel=1e-12) and iso_c.length_m == pytest.approx(200.0, rel=1e-12)
    # generated at class C's geometric mean (w = 2): classed C per track
    for track in iso_c.tracks:
        assert fit_iso8608(iso_c.track(track), iso_c.dx_m).road_class == "C"
    street = example_profile("city_street_300m")
    assert all(fit_iso8608(street.track(t), street.dx_m).road_class == "A" for t in street.tracks)
    with pytest.raises(ParameterError, match="example profile = 'moon'"):
        example_profile("moon")


def test_analysis_per_track_and_segment(iso_c):
    a = analyze_road(iso_c, segment_m=50.0)
    for name, t in a.tracks.items():
        y = iso_c.track(name)
        assert t.iri_m_km == pytest.approx(iri(y, iso_c.dx_m), rel=1e-12)  # segments' weighted mean = whole
        np.testing.assert_allclose([s.iri_m_km for s in t.segments], iri(y, iso_c.dx_m, segment_m=50.0), rtol=1e-14)
        assert [s.start_m for s in t.segments] == pytest.approx([0, 50, 100, 150])
        # RMS after a linear trend is removed (independent: numpy least squares)
        x = iso_c.x_m
        trend = np.polyval(np.polyfit(x, y, 1), x)
        assert t.rms_m == pytest.approx(np.sqrt(np.mean((y - trend) ** 2)), rel=1e-9)
        assert t.rms_band_cpm == pytest.approx((1 / 200.0, 10.0))
        assert t.iso8608.road_class == "C"
    assert a.mri_m_km == pytest.approx(np.mean([t.iri_m_km for t in a.tracks.values()]), rel=1e-15)
    out = a.as_json()
    json.dumps(out, allow_nan=False)  # plain JSON
    assert out[MRI] == a.mri_m_km and out["tracks"]["left"][IRI] == a.tracks["left"].iri_m_km
    frame = a.to_frame()
    assert len(frame) == 2 * (1 + 4) and set(frame["segment"]) == {"all", "1", "2", "3", "4"}
    assert frame.loc[(frame.track == "right") & (frame.segment == "all"), ELEVATION_RMS].item() == a.tracks[
        "right"].rms_m
    fig = a.plot()
    assert len(fig.axes) >= 3
    matplotlib.pyplot.close(fig)


def test_a_short_segment_says_why_it_has_no_class():
    rng = np.random.default_rng(0)
    y = np.cumsum(rng.normal(0, 1e-3, 2401))  # 120 m at 5 cm: the last 20 m segment is too short for a class
    a = analyze_road(MeasuredProfile(dx_m=0.05, left_m=y, right_m=y, source="test"), segment_m=100.0)
    last = a.tracks["left"].segments[-1]
    assert last.iso8608 is None and "more than an octave above n0" in last.iso8608_note
    assert last.as_json()["iso8608"] is None
    with pytest.raises(ParameterError, match="segment_m = -5"):
        analyze_road(a.profile, segment_m=-5)


def test_cli_json_is_the_analysis(tmp_path, capsys):
    png = tmp_path / "road.png"
    assert main(["road", "iso_c_200m", "--json", "--segment-m", "50", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = analyze_road(example_profile("iso_c_200m"), segment_m=50.0).as_json()
    assert out["tracks"]["left"][IRI] == pytest.approx(expected["tracks"]["left"][IRI], rel=1e-15)
    assert out["tracks"]["right"]["iso8608"]["road_class"] == "C"
    assert len(out["tracks"]["right"]["segments"]) == 4
    assert png.stat().st_size > 0


def test_cli_text_and_notes(tmp_path, capsys):
    rng = np.random.default_rng(1)
    x = np.cumsum(np.r_[0.0, rng.uniform(0.09, 0.11, 1500)])
    path = tmp_path / "survey.csv"
    path.write_text("x_m\tz_in\n" + "\n".join(f"{a:.4f}\t{b:.5f}" for a, b in zip(x, np.cumsum(rng.normal(0, 0.02,
                                                                                                    x.size)))))
    assert main(["road", str(path)]) == 0
    text = capsys.readouterr().out
    assert "note: resampled from irregular spacing" in text
    assert "MRI" in text and "ISO 8608: class" in text and "per 100 m segment" in text


@pytest.mark.parametrize(("text", "message"), [
    ("x_m,left_mm,right_mm\n0,1,2\n0.1,1,x\n", "line 3, column 3 (right_mm): 'x' is not a number"),
    ("0,1\n1,2\n", "line 1, column 1: '0' is a number"),
    ("x_m,z_m\n0,0\n", "line 2: 1 sample(s)"),
])
def test_cli_refuses_bad_files_in_one_line(tmp_path, capsys, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    assert main(["road", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{path}, {message}" in err


def test_a_synthesized_class_c_road_is_classed_c(capsys):
    # busctrl's own synthesis (eqs 19-22) read along the road: 60 s at 80 km/h is 1.3 km
    assert main(["road", "--road", "iso-C", "--duration", "60", "--json", "--seed", "4"]) == 0
    out = json.loads(capsys.readouterr().out)["iso8608"]
    for side in ("left", "right"):
        fit = out[side]
        assert fit["road_class"] == "C"
        # within the stated scatter (3 σ of ln G_d(n0); the band stays inside the road's 0.0225-2.25 cycle/m)
        assert abs(np.log(fit["gd_n0_m3"] / 256e-6)) < 3 * fit["gd_n0_rel_std"]
        assert fit["band_cpm"][1] <= 2.25
