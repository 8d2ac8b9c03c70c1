"""The command line for the model: JSON equals the library, bad arguments exit 2 with one line."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from busctrl import PAPER_ABSORBERS, Bus, BusParameters, modal_analysis, seat_displacement_amplitude
from busctrl.cli import main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_modes_json_matches_library(capsys):
    data = _json(capsys, ["modes", "--json", "--absorbers", "paper"])
    modes = modal_analysis(Bus(absorbers=PAPER_ABSORBERS))
    # the command's eigen-decomposition (its own vehicle and absorbers) and the library's, again: round-off, 1e-12
    np.testing.assert_allclose(data["omega_rad_s"], modes.omega_rad_s, rtol=1e-12, atol=0)
    np.testing.assert_allclose(data["f_hz"], modes.f_hz, rtol=1e-12, atol=0)
    assert [m["dominant_dof"] for m in data["modes"]] == modes.dominant_dof
    assert data["omega_rad_s"] == sorted(data["omega_rad_s"])


def test_modes_table_prints_table4(capsys):
    assert main(["modes"]) == 0
    out = capsys.readouterr().out
    assert "6.36" in out and "85.44" in out and "body pitch" in out


def test_frf_json_matches_library(capsys, tmp_path):
    plot = tmp_path / "frf.png"
    data = _json(capsys, ["frf", "--omega", "0:30:0.5", "--undamped", "--absorbers", "paper", "--json",
                          "--plot", str(plot)])
    omega = np.arange(61) * 0.5
    np.testing.assert_allclose(data["omega_rad_s"], omega, rtol=1e-15)
    amp = seat_displacement_amplitude(Bus(absorbers=PAPER_ABSORBERS).undamped(), omega)
    for seat in ("driver", "p1", "p2"):
        # the command's modal response (its own vehicle, absorbers and speed) and the library's: round-off, 1e-12
        np.testing.assert_allclose(data["seats"][seat]["displacement_m"], amp[seat], rtol=1e-12, atol=0)
    assert plot.stat().st_size > 1000


def test_frf_hz_and_params_file(capsys, tmp_path):
    path = tmp_path / "bus.toml"
    p = BusParameters(driver_seat_stiffness=8000.0)
    p.to_toml(path)
    data = _json(capsys, ["frf", "--omega", "0.5,1", "--hz", "--params", str(path), "--json"])
    omega = 2 * np.pi * np.array([0.5, 1.0])
    np.testing.assert_allclose(data["omega_rad_s"], omega, rtol=1e-15)
    amp = seat_displacement_amplitude(p, omega)
    # the bus read back from the file by the command, the test's from BusParameters: round-off, 1e-12
    np.testing.assert_allclose(data["seats"]["driver"]["displacement_m"], amp["driver"], rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["frf", "--omega", "abc"], "expected numbers"),
        (["frf", "--omega", "1,-2"], "must be finite and >= 0"),
        (["frf", "--omega", "5:1:1"], "STOP >= START"),
        (["frf", "--omega", "1", "--absorbers", "maybe"], "expected none, paper or a .toml file"),
        (["modes", "--params", "/no/such/file.toml"], "no such vehicle file"),
        (["modes", "--no-such-flag"], "unrecognized arguments"),
        (["frf"], "required: --omega"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(capsys, argv, message):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_invalid_parameter_file_exits_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[bus]\nbody_mass = -1.0\n")
    proc = subprocess.run([sys.executable, "-m", "busctrl", "modes", "--params", str(path)],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"busctrl modes: error: {path}: body_mass = -1.0 kg: must be a positive finite number"
