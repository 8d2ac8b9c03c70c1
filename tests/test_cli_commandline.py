"""One command line: --version, bare busctrl, --json everywhere, --speed-kmh on frf, simulate's settling."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from busctrl import __version__
from busctrl.cli import build_parser, main


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"busctrl {__version__}"


def test_bare_busctrl_prints_usage_and_commands(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: busctrl") and "Traceback" not in err
    for command in ("frf", "modes", "rms", "simulate", "reproduce", "optimize"):
        assert f"\n    {command}" in err


def _subcommands():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sub.choices


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_every_command_takes_params_and_json_and_no_abbreviations(name):
    sub = _subcommands()[name]
    options = {o for a in sub._actions for o in a.option_strings}
    assert {"--params", "--json"} <= options, name
    assert sub.allow_abbrev is False


@pytest.mark.parametrize("name", ["rms", "simulate", "road", "map", "sensitivity", "trade", "optimize"])
def test_random_road_commands_take_road_and_speed(name):
    options = {o for a in _subcommands()[name]._actions for o in a.option_strings}
    assert {"--road", "--speed-kmh"} <= options


def test_frf_speed_sets_the_delay(capsys):
    from busctrl import seat_displacement_amplitude

    assert main(["frf", "--omega", "2,5,9", "--speed-kmh", "40", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    lib = seat_displacement_amplitude(None, np.array([2.0, 5.0, 9.0]), speed=40 / 3.6)
    for seat, amp in lib.items():
        np.testing.assert_allclose(out["seats"][seat]["displacement_m"], amp, rtol=1e-12)
    at_80 = seat_displacement_amplitude(None, np.array([5.0]))["p1"][0]
    assert abs(out["seats"]["p1"]["displacement_m"][1] - at_80) > 1e-4  # the speed matters


def test_simulate_drops_a_settling_time_by_default(capsys):
    from busctrl.analysis.simulation import seat_statistics, simulate
    from busctrl.model.bus import build_bus
    from busctrl.road.profiles import paper_road, synthesize

    assert main(["simulate", "--duration", "3", "--sample-rate-hz", "400", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["settle_s"] == 20.0 and out["duration_s"] == pytest.approx(3.0)
    # the same by hand: 23 s from rest, the first 20 s left out
    t = np.arange(23 * 400 + 1) / 400
    resp = simulate(build_bus(), synthesize(paper_road(), t, rng=0))
    lib = seat_statistics(resp, settle_s=20.0)
    for seat in ("driver", "p1", "p2"):
        assert out["seats"][seat]["weighted_acceleration_rms_m_s2"] == pytest.approx(
            lib[seat]["weighted_acceleration_rms_m_s2"], rel=1e-9)
    assert main(["simulate", "--duration", "3", "--sample-rate-hz", "400"]) == 0
    assert "after 20 s of settling (left out)" in capsys.readouterr().out


def test_reproduce_json_summarises_what_was_written(capsys, monkeypatch, tmp_path):
    import busctrl.report.build as build

    def fake_build(out, **kwargs):
        return build.ReportResult(path=Path(out), records={}, figures=("fig4.png", "fig5.png"), seconds=1.25,
                                  section_seconds={}, not_computed={"beyond": "why"})

    monkeypatch.setattr(build, "build_report", fake_build)
    # A section not computed: the report is written but incomplete, which exits 1.
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--json", "--no-progress"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["report_html"] == str(tmp_path / "r" / "report.html")
    assert out["figures"] == ["fig4.png", "fig5.png"] and out["not_computed"] == {"beyond": "why"}


def test_frf_summarises_the_true_peaks(capsys, tmp_path):
    # The table's 0.5 rad/s rows miss the undamped peaks; the summary is taken on a grid through every
    # resonance and must equal the paper method's zoomed peak search (an independent peak finder).
    import json

    from busctrl import Bus
    from busctrl.cli import main
    from busctrl.design.paper import peak_seat_amplitude

    png = tmp_path / "frf.png"
    assert main(["frf", "--omega", "0:30:0.5", "--undamped", "--json", "--plot", str(png)]) == 0
    peaks = json.loads(capsys.readouterr().out)["peaks"]
    ref = peak_seat_amplitude(Bus().undamped(), band=(0.0, 30.0))
    for seat, pk in ref.items():
        assert peaks[seat]["displacement_m"] == pytest.approx(pk.amplitude_m, rel=1e-3)
        assert peaks[seat]["omega_rad_s"] == pytest.approx(pk.omega_rad_s, rel=1e-3)
    assert main(["frf", "--omega", "1,2", "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert f"wrote {png}" in out and "peaks between 1 and 2 rad/s" in out
