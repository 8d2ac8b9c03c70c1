"""Every command on the illustrative three-axle coach (in one process, so the coach is built once)."""

from __future__ import annotations

import json

import pytest

from busctrl.cli import main
from busctrl.model.vehicle_io import example_vehicle

COACH = example_vehicle("coach-3axle")

COMMANDS = {
    "modes": [],
    "frf": ["--omega", "2,6,20"],
    "rms": [],
    "road": ["--duration", "4"],
    "simulate": ["--duration", "4"],
    "map": ["--nx", "4", "--ny", "3"],
    "optimize": ["--method", "h2", "--seats", "r3b", "--starts", "0"],
    "sensitivity": ["--seats", "r3b", "--parameters", "seats.r3b.damping,axles.tag.suspension_damping"],
    "trade": ["--seats", "r3b", "--masses-kg", "5,10"],
    "compare": ["--seats", "r3b", "--strategies", "passive,semi_active_skyhook", "--seeds", "1", "--duration", "6"],
    "sweep": ["--speeds-kmh", "60,90", "--roads", "iso-B", "--samples", "0", "--executor", "serial"],
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_command_runs_on_the_coach(command, capsys):
    assert main([command, "--params", "coach-3axle", "--json", *COMMANDS[command]]) == 0
    out = json.loads(capsys.readouterr().out)
    text = json.dumps(out)
    # Each command speaks of the coach's own names: its tag axle's wheels, or one of its seats.
    assert any(name in text for name in ("tag_left", "r3b", "r1a", "tag axle", "drive")), command


def test_reproduce_refuses_the_coach_in_one_line(capsys, tmp_path):
    assert main(["reproduce", "--params", "coach-3axle", "--out", str(tmp_path / "r"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "paper's layout" in err


def test_simulate_plot_on_the_coach_draws_its_own_seats(capsys, tmp_path):
    png = tmp_path / "seats.png"
    assert main(["simulate", "--params", "coach-3axle", "--duration", "3", "--settle", "0", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000
    from busctrl.plots.road import MAX_DEFAULT_SEATS

    assert "r1a" in capsys.readouterr().out and MAX_DEFAULT_SEATS == 6
