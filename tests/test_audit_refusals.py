"""Refusals that say what is wrong: one line naming the argument, key or file and why (exit 2)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests._cli import assert_refused

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "busctrl" / "vehicles" / "paper_bus.toml"


def test_utf8_bom(tmp_path, capsys):
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + PAPER.read_bytes())
    assert_refused(capsys, ["rms", "--params", str(bom)], "bom.toml", "byte-order mark")


def test_empty_params(capsys):
    assert_refused(capsys, ["rms", "--params", ""], "--params ''", "empty file name")


@pytest.mark.parametrize("argv, needles", [
    (["rms", "--speed-kmh", "1e-6"], ("--speed-kmh 1e-06", "plausible speeds")),
    (["frf", "--omega", "1", "--speed-kmh", "1e-300"], ("--speed-kmh 1e-300",)),
    (["rms", "--speed-kmh", "1e6"], ("--speed-kmh 1000000.0",)),
    (["rms", "--method", "simulation", "--duration", "0.001"], ("--duration 0.001", "at least 2 s")),
    (["optimize", "--method", "hinf", "--band-rad-s", "0.1:1e9"], ("--band-rad-s", "at most 1e4 rad/s")),
    (["frf", "--omega", "1", "--plot", "x.toml"], ("--plot", "x.toml", "not an image file name")),
    (["road", "--sample-rate-hz", "10"], ("--sample-rate-hz 10", "aliased")),
    (["optimize", "--method", "h2", "--mass-kg", "1e9"], ("1e+09 kg", "more than the seat's own mass")),
])
def test_unclear_refusals_now_say_why(capsys, argv, needles):
    assert_refused(capsys, argv, *needles)


def test_vehicle_file_as_absorbers(capsys):
    assert_refused(capsys, ["frf", "--omega", "1", "--absorbers", str(PAPER)], "--absorbers", "is a vehicle file",
                   "--params")


def _seats_changed(tmp_path: Path, old: str, new: str) -> str:
    text = PAPER.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "v.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return str(path)


def test_seat_outside_the_body(tmp_path, capsys):
    far = _seats_changed(tmp_path, "x = 0.50 ", "x = 500.0 ")
    assert_refused(capsys, ["rms", "--params", far], "seat 'p1'", "x = 500", "outside the body")
    wide = _seats_changed(tmp_path, "y = -0.80", "y = -50.0")
    assert_refused(capsys, ["rms", "--params", wide], "seat 'p1'", "y = -50", "outside the body")


@pytest.mark.parametrize("command", [["simulate", "--duration", "2"], ["rms"], ["frf", "--omega", "1"],
                                     ["sweep", "--speeds-kmh", "80"]])
def test_vehicle_without_seats_is_named(tmp_path, capsys, command):
    path = tmp_path / "zeroseats.toml"
    path.write_text(PAPER.read_text(encoding="utf-8").split("[[seats]]")[0], encoding="utf-8")
    assert_refused(capsys, [*command, "--params", str(path)], "has no seats")


def test_closed_stdout_is_an_error():
    # `busctrl modes >&-`: printing to a closed stdout must not exit 0 having written nothing
    done = subprocess.run([sys.executable, "-m", "busctrl", "modes"], stdout=None, stderr=subprocess.PIPE,
                          text=True, close_fds=True, pass_fds=(), env=None, cwd=ROOT,
                          preexec_fn=lambda: __import__("os").close(1))
    assert done.returncode == 2
    assert "standard output is closed" in done.stderr
