"""busctrl sweep: agreement with seat_rms, executors, samples, refusals, files and the command line."""

from __future__ import annotations

import dataclasses
import importlib.util
import json

import numpy as np
import pandas as pd
import pytest

from busctrl import PAPER_ABSORBERS, Bus, paper_bus, seat_rms
from busctrl.analysis.bodyseat import STATISTICS
from busctrl.analysis.sweep import comfort_sweep
from busctrl.analysis.sweepgrid import sweep_samples
from busctrl.analysis.sweepresult import SweepInterrupted
from busctrl.cli import main
from busctrl.errors import ParameterError
from busctrl.road.profiles import iso8608_road, paper_road

HAVE_DASK = importlib.util.find_spec("distributed") is not None

KEYS = ["speed_kmh", "road", "load", "sample", "seat"]


def _with_empty_masses():
    """The paper's bus with empty masses for the passenger seats (its file has none)."""
    bus = paper_bus()
    seats = tuple(dataclasses.replace(s, empty_mass=20.0) if s.name != "driver" else s for s in bus.seats)
    return dataclasses.replace(bus, seats=seats)


def _stats(result):
    return result.rows[list(STATISTICS)].to_numpy(dtype=float)


@pytest.fixture(scope="module")
def sampled():
    """A small sampled sweep, serially, one batch."""
    return comfort_sweep(Bus(_with_empty_masses(), PAPER_ABSORBERS), speeds_kmh=[50, 100],
                         roads=["johannesson", "iso-B"], loads=["full", "empty"],
                         vary="body.mass=0.1,seats.*.damping=0.3", samples=4, seed=7,
                         executor="serial")


# --- physics: agreement with seat_rms and convergence --------------------------------------------
def test_points_agree_with_seat_rms(sampled):
    # seat_rms builds the bus by control.interconnect and refines its grid until every variance is
    # converged to 0.1 %; the sweep assembles M, C, K and integrates on one fixed grid.
    nominal = sampled.vehicle
    rows = sampled.rows
    picks = rows[((rows["sample"] == 0) & (rows["load"] == "full") & (rows["speed_kmh"] == 50))
                 | ((rows["sample"] == 3) & (rows["load"] == "empty") & (rows["speed_kmh"] == 100)
                    & (rows["road"] == "iso-B"))]
    checked = 0
    for (speed, road, load, _sample), part in picks.groupby(["speed_kmh", "road", "load", "sample"]):
        values = {p: float(part[p].iloc[0]) for p in sampled.vary}  # the row alone rebuilds its vehicle
        vehicle = nominal.with_values(values).with_load(load)
        r = paper_road(speed / 3.6) if road == "johannesson" else iso8608_road(road, speed / 3.6)
        ref = seat_rms(Bus(vehicle, PAPER_ABSORBERS), r)
        for _, row in part.iterrows():
            for key in STATISTICS:
                assert row[key] == pytest.approx(ref[row["seat"]][key], rel=2e-3)
                checked += 1
    assert checked == 3 * 4 * 3


def test_three_axle_coach_agrees_with_seat_rms():
    # three axles (two delays), seats with empty masses, both load cases, an ISO road
    from busctrl import example_vehicle

    coach = example_vehicle("coach-3axle")
    small = dataclasses.replace(coach, seats=(coach.seats[0], coach.seats[5], coach.seats[-1]))
    r = comfort_sweep(small, speeds_kmh=[90], roads=["iso-C"], loads=["full", "empty"], executor="serial")
    for load in ("full", "empty"):
        ref = seat_rms(small.with_load(load), iso8608_road("C", 90 / 3.6))
        for _, row in r.rows[r.rows["load"] == load].iterrows():
            for key in STATISTICS:
                assert row[key] == pytest.approx(ref[row["seat"]][key], rel=2e-3)


def test_fixed_grid_is_converged():
    kw = dict(speeds_kmh=[30, 120], roads=["johannesson"], executor="serial")
    coarse = comfort_sweep(Bus(absorbers=PAPER_ABSORBERS), density=4, **kw)
    fine = comfort_sweep(Bus(absorbers=PAPER_ABSORBERS), density=8, **kw)
    np.testing.assert_allclose(_stats(coarse), _stats(fine), rtol=1e-4)


def test_iso_classes_scale_by_two():
    # ISO 8608 classes are a factor 4 apart in PSD (same waviness): every RMS doubles from class to class.
    r = comfort_sweep(speeds_kmh=[70], roads=["iso-A", "iso-B", "iso-C"], executor="serial")
    a, b, c = (_stats(r)[r.rows["road"] == k] for k in ("iso-A", "iso-B", "iso-C"))
    np.testing.assert_allclose(b / a, 2.0, rtol=1e-12)
    np.testing.assert_allclose(c / b, 2.0, rtol=1e-12)


def test_empty_load_changes_only_with_empty_masses(sampled):
    rows = sampled.rows
    full = rows[rows["load"] == "full"][STATISTICS[0]].to_numpy()
    empty = rows[rows["load"] == "empty"][STATISTICS[0]].to_numpy()
    assert np.max(np.abs(full / empty - 1)) > 0.01  # 90 kg -> 20 kg on p1 and p2
    plain = comfort_sweep(speeds_kmh=[80], loads=["full", "empty"], executor="serial")  # no empty_mass in the file
    s = _stats(plain)
    # exact: both loads are the same vehicle, evaluated by the same code on one BLAS thread, serially
    np.testing.assert_array_equal(s[plain.rows["load"] == "full"], s[plain.rows["load"] == "empty"])


# --- the samples ----------------------------------------------------------------------------------
def test_latin_hypercube_samples():
    bus = paper_bus()
    vary = {"body.mass": 0.1, "seats.p1.damping": 0.3}
    n = 20
    values = sweep_samples(bus, vary, n, seed=3)
    nominal = np.array([bus.value(p) for p in vary])
    np.testing.assert_array_equal(values[0], nominal)  # exact: sample 0 is the nominal values, stored
    u = (values[1:] / nominal - 1.0) / np.array(list(vary.values()))  # in [-1, 1)
    assert np.all(np.abs(u) <= 1.0)
    # one sample in each of the n equal-probability strata of every parameter
    for j in range(len(vary)):
        strata = np.floor((u[:, j] + 1.0) / 2.0 * n).astype(int)
        assert sorted(strata) == list(range(n))
    np.testing.assert_array_equal(values, sweep_samples(bus, vary, n, seed=3))  # same seed, same arithmetic: exact
    assert not np.allclose(values, sweep_samples(bus, vary, n, seed=4))


def test_rows_record_the_varied_values(sampled):
    rows = sampled.rows
    paths = list(sampled.vary)
    assert paths == ["body.mass", "seats.driver.damping", "seats.p1.damping", "seats.p2.damping"]
    assert list(rows.columns) == [*KEYS, *STATISTICS, *paths]
    expected = sweep_samples(sampled.vehicle, sampled.vary, 4, seed=7)
    for i in range(5):
        got = rows[rows["sample"] == i][paths].to_numpy()
        # exact: the rows store the values of this same seed
        np.testing.assert_array_equal(got, np.broadcast_to(expected[i], got.shape))
    assert len(rows) == 5 * 2 * 2 * 2 * 3


# --- executors: identical results whatever runs them ---------------------------------------------
EQUIV = dict(bus=Bus(absorbers=PAPER_ABSORBERS), speeds_kmh=[40, 90], roads=["johannesson", "iso-C"],
             loads=["full"], vary="body.mass=0.15,axles.*.suspension_damping=0.2", samples=5, seed=1)


@pytest.fixture(scope="module")
def serial_reference():
    return comfort_sweep(**EQUIV, executor="serial", batch_size=1000)


@pytest.mark.parametrize("batch_size", [1, 3, None])
def test_local_processes_equal_serial(serial_reference, batch_size):
    r = comfort_sweep(**EQUIV, executor="local", workers=2, batch_size=batch_size)
    pd.testing.assert_frame_equal(r.rows[KEYS], serial_reference.rows[KEYS])
    np.testing.assert_allclose(_stats(r), _stats(serial_reference), rtol=1e-12, atol=0)


def test_serial_batches_equal(serial_reference):
    r = comfort_sweep(**EQUIV, executor="serial", batch_size=7)
    np.testing.assert_allclose(_stats(r), _stats(serial_reference), rtol=1e-12, atol=0)


@pytest.mark.skipif(not HAVE_DASK, reason="dask.distributed is not installed")
def test_dask_local_cluster_equals_serial(serial_reference):
    r = comfort_sweep(**EQUIV, executor="dask", workers=1, batch_size=4)  # one worker: a fast start
    pd.testing.assert_frame_equal(r.rows[KEYS], serial_reference.rows[KEYS])
    np.testing.assert_allclose(_stats(r), _stats(serial_reference), rtol=1e-12, atol=0)


def test_interrupt_keeps_finished_points():
    calls = []

    def stop(done, total):
        calls.append(done)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(SweepInterrupted) as info:
        comfort_sweep(speeds_kmh=[40, 80, 120], roads=["johannesson", "iso-B"], executor="serial", batch_size=2,
                      callback=stop)
    partial = info.value.result
    assert not partial.complete and partial.n_points == 6 and partial.n_points_done == 4
    full = comfort_sweep(speeds_kmh=[40, 80, 120], roads=["johannesson", "iso-B"], executor="serial")
    # exact: the same points, each evaluated by the same code on one BLAS thread (single_threaded_blas in
    # _run_batch), only cut into other batches, serially in this process
    np.testing.assert_array_equal(_stats(partial), _stats(full)[: 4 * 3])


# --- refusals -------------------------------------------------------------------------------------
@pytest.mark.parametrize(("kwargs", "named"), [
    ({"vary": "body.mas=0.1"}, "body.mass"),
    ({"vary": "body.mass=0"}, "between 0 and 1"),
    ({"vary": "body.mass=1"}, "between 0 and 1"),
    ({"vary": "body.mass=-0.2"}, "between 0 and 1"),
    ({"vary": {"seats.*.damping": 0.1, "seats.p1.damping": 0.2}}, "twice"),
    ({"speeds_kmh": [80, 0]}, "speeds_kmh"),
    ({"speeds_kmh": [-10]}, "speeds_kmh"),
    ({"roads": ["iso-Q"]}, "roads"),
    ({"loads": ["half"]}, "loads"),
    ({"samples": -1}, "samples"),
    ({"executor": "threads"}, "executor"),
    ({"seats": ["p7"]}, "seats"),
])
def test_bad_arguments_are_refused(kwargs, named):
    with pytest.raises(ParameterError, match=named):
        comfort_sweep(executor=kwargs.pop("executor", "serial"), **kwargs)


def test_dask_missing_is_one_clear_error(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "distributed" else real(name, *a))
    with pytest.raises(ParameterError, match=r"busctrl\[distributed\]"):
        comfort_sweep(executor="dask")


@pytest.mark.skipif(not HAVE_DASK, reason="dask.distributed is not installed")
def test_unreachable_scheduler(tmp_path, capsys):
    out = tmp_path / "x.parquet"
    assert main(["sweep", "--executor", "dask://127.0.0.1:9", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--executor" in err
    assert not out.exists()


@pytest.mark.parametrize(("args", "named"), [
    (["--vary", "body.mas=0.1"], "--vary"),
    (["--vary", "body.mass=1.5"], "--vary"),
    (["--speeds-kmh", "0,80"], "--speeds-kmh"),
    (["--speeds-kmh", "fast"], "--speeds-kmh"),
    (["--roads", "gravel"], "--roads"),
    (["--loads", "full,half"], "--loads"),
    (["--out", "/no/such/folder/x.parquet"], "--out"),
    (["--out", "OUT.txt"], "--out"),
])
def test_cli_refusals(tmp_path, capsys, args, named):
    args = [a.replace("OUT", str(tmp_path / "x")) for a in args]
    assert main(["sweep", "--executor", "local", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and named in err
    assert list(tmp_path.iterdir()) == []


# --- files, JSON, plot ---------------------------------------------------------------------------
@pytest.mark.parametrize("ext", ["parquet", "csv"])
def test_file_round_trip(sampled, tmp_path, ext):
    path = tmp_path / f"sweep.{ext}"
    sampled.to_file(path)
    back = pd.read_parquet(path) if ext == "parquet" else pd.read_csv(path)
    assert list(back.columns) == list(sampled.rows.columns)
    pd.testing.assert_frame_equal(back, sampled.rows, check_dtype=False, check_exact=ext == "parquet", rtol=1e-15)
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # no temporary file left


def test_failed_write_leaves_nothing(sampled, tmp_path, monkeypatch):
    path = tmp_path / "sweep.parquet"

    def boom(self, *args, **kwargs):
        with open(args[0], "w") as fh:
            fh.write("half")
        raise OSError("disk full")

    monkeypatch.setattr(pd.DataFrame, "to_parquet", boom)
    with pytest.raises(OSError):
        sampled.to_file(path)
    assert list(tmp_path.iterdir()) == []


def test_summary_matches_the_rows(sampled):
    summary = sampled.summary()
    rows = sampled.rows[sampled.rows["sample"] > 0]
    for seat in sampled.seats:
        x = rows[rows["seat"] == seat][STATISTICS[0]].to_numpy()
        s = summary[seat][STATISTICS[0]]
        assert s["mean"] == pytest.approx(np.mean(x), rel=1e-12)
        assert s["std"] == pytest.approx(np.std(x, ddof=1), rel=1e-12)
        assert s["p95"] == pytest.approx(np.quantile(x, 0.95), rel=1e-12)
        assert s["worst"]["value"] == np.max(x) and s["n"] == x.size  # exact: the largest value, picked
        worst = rows[(rows["seat"] == seat) & (rows[STATISTICS[0]] == np.max(x))].iloc[0]
        assert (s["worst"]["road"], s["worst"]["sample"]) == (worst["road"], worst["sample"])


def test_cli_json_out_and_plot(tmp_path, capsys):
    out, png = tmp_path / "s.csv", tmp_path / "s.png"
    code = main(["sweep", "--executor", "local", "--workers", "2", "--speeds-kmh", "60,100", "--roads",
                 "johannesson,iso-A", "--vary", "body.mass=0.1", "--samples", "3", "--seats", "p1,p2",
                 "--out", str(out), "--plot", str(png), "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["rows"]) == 4 * 2 * 2 * 2
    assert {"body.mass", "speed_kmh", "road", "load", "sample", "seat", *STATISTICS} <= set(data["rows"][0])
    assert set(data["summary"]) == {"p1", "p2"}
    table = pd.read_csv(out)
    np.testing.assert_allclose(table[STATISTICS[0]], [r[STATISTICS[0]] for r in data["rows"]], rtol=1e-15)
    assert png.stat().st_size > 10_000


def test_cli_interrupt_writes_the_finished_rows(tmp_path, capsys, monkeypatch, sampled):
    import busctrl.analysis.sweep as sweep_module

    partial = dataclasses.replace(sampled, rows=sampled.rows.iloc[:12], n_points_done=4)

    def interrupted(*args, **kwargs):
        raise SweepInterrupted(partial)

    monkeypatch.setattr(sweep_module, "comfort_sweep", interrupted)
    out = tmp_path / "result.parquet"
    assert main(["sweep", "--out", str(out)]) == 130
    assert "interrupted after 4 of" in capsys.readouterr().err
    assert not out.exists()  # partial rows go beside --out, never to it
    assert len(pd.read_parquet(tmp_path / "result.partial.parquet")) == 12


def test_plot_has_a_panel_per_road(sampled):
    fig = sampled.plot()
    panels = [ax for ax in fig.axes if ax.get_title().startswith("road")]
    assert [ax.get_title() for ax in panels] == ["road johannesson", "road iso-B"]


def test_parameter_correlations(sampled):
    corr = sampled.parameter_correlations()
    assert set(corr.index) == set(sampled.vary) and list(corr.columns) == list(sampled.seats)
    assert np.all(np.abs(corr.to_numpy()) <= 1.0)
    # the seat's own damping drives its a_w more than another seat's damping does
    assert abs(corr.loc["seats.p1.damping", "p1"]) > abs(corr.loc["seats.driver.damping", "p1"])


def test_no_batch_dependence_of_point_order():
    r = comfort_sweep(speeds_kmh=[40, 80], roads=["iso-A"], loads=["full"], executor="serial", batch_size=1)
    assert r.rows["speed_kmh"].tolist() == [40.0] * 3 + [80.0] * 3
    assert r.rows["seat"].tolist() == ["driver", "p1", "p2"] * 2
