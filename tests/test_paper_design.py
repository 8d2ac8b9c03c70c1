"""The paper's absorber optimisation (Section 4) and ``busctrl optimize --method paper``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from busctrl.analysis.frequency import HARMONIC_AMPLITUDE, harmonic_road_input, seat_displacement_amplitude
from busctrl.analysis.modes import modal_analysis
from busctrl.cli import main
from busctrl.design.paper import (
    DEFAULT_MASS_GRID,
    DEFAULT_STIFFNESS_GRID,
    paper_optimization,
    peak_seat_amplitude,
    resonance_grid,
)
from busctrl.errors import ParameterError
from busctrl.model.absorber import PAPER_ABSORBERS, Absorber, load_absorbers
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES, BusParameters
from busctrl.road.profiles import PAPER_SPEED


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


@pytest.fixture(scope="module")
def result():
    return paper_optimization(Bus().undamped())


def _direct_amplitude(params, absorbers, omega, *, suspension_damping=False):
    """|z_seat| by a direct solve of (K − ω²M + jωC) q = (K_r + jωC_r) r: independent of the modal path."""
    m = _model(Bus(params, absorbers), suspension_damping).matrices()
    u = harmonic_road_input(omega, vehicle=params, speed=PAPER_SPEED, amplitude=HARMONIC_AMPLITUDE)
    s = 1j * omega
    Z = m.stiffness[None] - omega[:, None, None] ** 2 * m.mass[None] + s[:, None, None] * m.damping[None]
    n_w = m.road_stiffness.shape[1]
    F = np.einsum("nw,wk->kn", m.road_stiffness, u[:n_w]) + np.einsum("nw,wk->kn", m.road_damping, u[n_w:])
    q = np.linalg.solve(Z, F[:, :, None])[:, :, 0]
    return {seat: np.abs(q[:, m.index(f"z_{seat}")]) for seat in SEAT_NAMES}


# ------------------------------------------------------------------------ acceptance (issue 4)
def test_stiffness_optimum_within_10_percent_of_eq24(result):
    # within 10 % of the paper's 410, 620, 620 N/m (the first-principles model gives ~430, 610-630)
    for seat, k_paper in (("driver", 410.0), ("p1", 620.0), ("p2", 620.0)):
        assert abs(result.absorbers[seat].stiffness - k_paper) <= 0.10 * k_paper, seat


def test_passenger_masses_are_10_kg(result):
    # exact: the optimum is a point of the 0.5 kg mass grid
    assert result.absorbers["p1"].mass == 10.0
    assert result.absorbers["p2"].mass == 10.0


def test_driver_mass_is_reported_not_forced(result):
    # the model finds ~10 kg, not the paper's 15 kg (see the reproduction notes); 1 kg = two grid steps of slack
    assert abs(result.absorbers["driver"].mass - 10.0) <= 1.0
    assert result.paper["driver"].mass == 15.0  # eq. 24 kept beside it, unchanged


def test_damping_is_not_optimised(result):
    assert all(a.damping == 10.0 for a in result.absorbers.values())


def test_sweep_data_shapes_and_minima(result):
    assert result.stiffness_grid[0] == 100.0 and result.stiffness_grid[-1] == 1000.0
    for seat in SEAT_NAMES:
        assert result.stiffness_sweep[seat].shape == DEFAULT_STIFFNESS_GRID.shape
        assert result.mass_sweep[seat].shape == DEFAULT_MASS_GRID.shape
        # the optimum is the grid minimiser of that seat's curve (Figs 8 and 9)
        assert result.stiffness_grid[np.argmin(result.stiffness_sweep[seat])] == result.absorbers[seat].stiffness
        assert result.mass_grid[np.argmin(result.mass_sweep[seat])] == result.absorbers[seat].mass


def test_in_turn_optimum_is_a_fixed_point(result):
    # each seat's k is the best on the grid given the other absorbers: its neighbours are not better
    p = BusParameters()
    assert all(a.mass == result.initial_mass for a in result.absorbers.values())  # stage 2 kept m0
    for seat in SEAT_NAMES:
        here = peak_seat_amplitude(Bus(p, result.absorbers).undamped())[seat].amplitude_m
        for dk in (-10.0, 10.0):
            a = result.absorbers[seat]
            moved = {**result.absorbers, seat: Absorber(result.initial_mass, a.stiffness + dk, a.damping)}
            assert peak_seat_amplitude(Bus(p, moved).undamped())[seat].amplitude_m >= here, (seat, dk)


def test_simultaneous_protocol_differs_for_the_driver_only():
    r = paper_optimization(Bus().undamped(), stiffness_grid=np.arange(300.0, 801.0, 10.0),
                           mass_grid=np.arange(5.0, 20.5, 0.5), protocol="simultaneous")
    # passengers: the same values as the in-turn protocol to one grid step (the body couples seats weakly)
    assert abs(r.absorbers["p1"].stiffness - 620.0) <= 20.0
    assert abs(r.absorbers["p2"].stiffness - 620.0) <= 20.0
    assert r.absorbers["p1"].mass == r.absorbers["p2"].mass == 10.0
    # the driver's stiffness moves away from eq. 24 (its peak is set by the shared, mistuned passenger k)
    assert r.absorbers["driver"].stiffness > 450.0


# ------------------------------------------------------------------------ peak resolution
def test_resolution_check_far_below_0p1_percent(result):
    assert result.resolution_check < 1e-3


@pytest.mark.parametrize("absorbers", [None, dict(PAPER_ABSORBERS)], ids=["10dof", "eq24"])
def test_peak_matches_brute_force_dense_grid(absorbers):
    p = BusParameters()
    peaks = peak_seat_amplitude(Bus(p, absorbers or {}).undamped())
    # brute force: uniform 1e-3 rad/s over the band, then 1e-6 rad/s within ±0.01 rad/s of each sampled maximum
    coarse = np.arange(0.0, 30.0 + 1e-12, 1e-3)
    amp = _direct_amplitude(p, absorbers, coarse)
    for seat in SEAT_NAMES:
        w0 = coarse[np.argmax(amp[seat])]
        fine = np.clip(w0 + np.arange(-0.01, 0.01 + 1e-12, 1e-6), 0.0, 30.0)
        brute = max(amp[seat].max(), _direct_amplitude(p, absorbers, fine)[seat].max())
        # 1e-6 relative: the brute-force grid's own error for a peak 1e-6 rad/s apart is ~1e-7
        assert peaks[seat].amplitude_m == pytest.approx(brute, rel=1e-6), seat
        assert peaks[seat].amplitude_m >= brute * (1 - 1e-9)  # never below a sampled value


def test_peak_agrees_with_the_interconnected_model():
    # second model path: build_bus (control.interconnect) at the frequency the search found
    p = BusParameters()
    peaks = peak_seat_amplitude(Bus(p, PAPER_ABSORBERS))
    for seat in SEAT_NAMES:
        w = np.array([peaks[seat].omega_rad_s])
        ic = seat_displacement_amplitude(Bus(p, PAPER_ABSORBERS), w)[seat][0]
        assert ic == pytest.approx(peaks[seat].amplitude_m, rel=1e-9)  # both exact up to rounding


def test_uniform_grid_would_miss_the_undamped_peak():
    # why the resonance grid matters: a 0.01 rad/s uniform grid under-reads the undamped body peak
    p = BusParameters()
    uniform = np.arange(0.0, 30.0, 0.01)
    amp = _direct_amplitude(p, None, uniform)
    peaks = peak_seat_amplitude(Bus(p).undamped())
    assert amp["p2"].max() < 0.9 * peaks["p2"].amplitude_m


def test_resonance_grid_contains_every_damped_frequency_in_band():
    poles = modal_analysis(Bus().undamped()).poles
    grid = resonance_grid(poles, (0.0, 30.0))
    for w in np.abs(poles.imag):
        if w <= 30.0:
            assert np.min(np.abs(grid - w)) < 1e-12


# ------------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"stiffness_grid": [100.0]}, "stiffness_grid"),
        ({"stiffness_grid": [300.0, 200.0]}, "stiffness_grid"),
        ({"mass_grid": [-1.0, 2.0]}, "mass_grid"),
        ({"band": (30.0, 0.0)}, "band"),
        ({"protocol": "random"}, "protocol"),
        ({"initial_mass": 0.0}, "mass"),
        ({"damping": -1.0}, "damping"),
    ],
)
def test_bad_input_rejected(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        paper_optimization(Bus().undamped(), **kwargs)


def test_paper_method_refuses_a_vehicle_without_its_three_seats():
    from busctrl.model.vehicle_io import example_vehicle

    coach = example_vehicle("coach-3axle")  # a driver, but no seats p1, p2
    with pytest.raises(ParameterError, match="driver, p1 and p2"):
        paper_optimization(coach, stiffness_grid=[400.0, 500.0], mass_grid=[9.0, 10.0])
    with pytest.raises(ParameterError, match="'p1' or 'p2'"):
        peak_seat_amplitude(coach)


def test_paper_method_runs_on_the_paper_bus_as_a_vehicle_file_gives_it():
    from busctrl.model.vehicle_io import paper_bus

    # the same bus as the legacy flat parameters: the same peaks to round-off
    a = peak_seat_amplitude(Bus(paper_bus(), PAPER_ABSORBERS))
    b = peak_seat_amplitude(Bus(BusParameters(), PAPER_ABSORBERS))
    for seat in SEAT_NAMES:
        assert a[seat].amplitude_m == pytest.approx(b[seat].amplitude_m, rel=1e-12)


# ------------------------------------------------------------------------ CLI
def test_cli_json_matches_library(result, capsys, tmp_path):
    out = tmp_path / "abs.toml"
    assert main(["optimize", "--method", "paper", "--json", "--save", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"absorbers", "paper"}
    for part in ("absorbers", "paper"):
        assert set(doc[part]) == set(SEAT_NAMES)
        for seat in SEAT_NAMES:
            assert set(doc[part][seat]) == {"mass_kg", "stiffness_N_m", "damping_N_s_m"}
    for seat in SEAT_NAMES:  # exact: grid points and the fixed damping are picked, not computed
        a, b = result.absorbers[seat], PAPER_ABSORBERS[seat]
        assert doc["absorbers"][seat] == {"mass_kg": a.mass, "stiffness_N_m": a.stiffness, "damping_N_s_m": a.damping}
        assert doc["paper"][seat] == {"mass_kg": b.mass, "stiffness_N_m": b.stiffness, "damping_N_s_m": b.damping}
    assert load_absorbers(out) == result.absorbers


def test_cli_table_prints_eq24(capsys):
    assert main(["optimize", "--protocol", "simultaneous"]) == 0
    text = capsys.readouterr().out
    assert "eq.24" in text and "driver" in text and "410" in text


@pytest.mark.parametrize("argv", [
    ["optimize", "--method", "paper", "--seats", "p1"],
    ["optimize", "--method", "paper", "--params", "coach-3axle"],
])
def test_cli_paper_method_refuses_other_seats(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "driver, p1 and p2" in err and len(err.strip().splitlines()) == 1


def test_cli_accepts_only_known_methods(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["optimize", "--method", "genetic"])
    assert exc.value.code == 2
