"""Data safety: no command loses a file of the user's (``--out``, ``--save``, ``--save-params``, report folders).

Each test is one reproduction of the audit: the command must refuse (exit 2, one line naming
the file and why) before any work, or write through the safe-output rules of
:mod:`busctrl.cli._files`.
"""

from __future__ import annotations

import dataclasses
import json
import os
import stat

import pandas as pd
import pytest

from busctrl.analysis.sweep import comfort_sweep
from busctrl.analysis.sweepresult import SweepInterrupted
from busctrl.cli import main
from busctrl.cli._files import check_output, new_file_mode, partial_path, write_output
from busctrl.errors import ParameterError
from busctrl.model.vehicle_io import example_vehicle
from busctrl.report.folder import OWNER, recover
from tests._cli import assert_refused


@pytest.fixture(scope="module")
def small_sweep():
    return comfort_sweep(speeds_kmh=[80], roads=["iso-A"], executor="serial")


def _no_work(*args, **kwargs):  # the refusals must come before any computation
    raise AssertionError("the computation ran although the output path was refused")


def test_save_over_the_params_file_is_refused(tmp_path, capsys, monkeypatch):
    vehicle = tmp_path / "my.toml"
    example_vehicle("paper").to_toml(vehicle)
    before = vehicle.read_bytes()
    import busctrl.cli._design_methods as methods

    monkeypatch.setattr(methods, "h2_absorbers", _no_work)
    assert_refused(capsys, ["optimize", "--method", "h2", "--params", str(vehicle), "--save", str(vehicle)],
                   "--save", "my.toml", "--params")
    assert vehicle.read_bytes() == before


def test_save_over_a_hard_link_of_the_params_file_is_refused(tmp_path, capsys):
    vehicle = tmp_path / "my.toml"
    example_vehicle("paper").to_toml(vehicle)
    os.link(vehicle, tmp_path / "alias.toml")  # same inode, another name: realpath alone would not see it
    assert_refused(capsys, ["optimize", "--method", "h2", "--params", str(vehicle),
                            "--save", str(tmp_path / "alias.toml")], "--params")


def test_write_protected_out_is_refused_before_the_sweep(tmp_path, capsys, monkeypatch):
    import busctrl.analysis.sweep as sweep_module

    monkeypatch.setattr(sweep_module, "comfort_sweep", _no_work)
    ro = tmp_path / "ro.csv"
    ro.write_text("x\n")
    ro.chmod(0o444)
    assert_refused(capsys, ["sweep", "--out", str(ro)], "--out", "ro.csv", "write-protected")
    assert ro.read_text() == "x\n"


def test_write_protected_save_is_refused(tmp_path, capsys, monkeypatch):
    import busctrl.cli._design_methods as methods

    monkeypatch.setattr(methods, "h2_absorbers", _no_work)
    ro = tmp_path / "ro.toml"
    ro.write_text("x\n")
    ro.chmod(0o444)
    assert_refused(capsys, ["optimize", "--method", "h2", "--save", str(ro)], "--save", "ro.toml", "write-protected")


def test_unwritable_folder_is_named_before_the_work(tmp_path, capsys, monkeypatch):
    if os.geteuid() == 0:
        pytest.skip("root may write into any folder")
    import busctrl.analysis.sweep as sweep_module

    monkeypatch.setattr(sweep_module, "comfort_sweep", _no_work)
    folder = tmp_path / "locked"
    folder.mkdir(mode=0o555)
    assert_refused(capsys, ["sweep", "--out", str(folder / "x.csv")], "--out", "x.csv", "cannot create")


def test_a_fifo_as_out_is_refused(tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    with pytest.raises(ParameterError, match="not a regular file"):
        check_output(str(fifo), "--out")


def test_symlink_stays_a_link_and_its_target_is_written(tmp_path, small_sweep):
    target = tmp_path / "real.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target.name)
    write_output(str(link), small_sweep.to_file, option="--out")
    assert link.is_symlink() and os.readlink(link) == "real.csv"
    assert len(pd.read_csv(target)) == 3  # one row per seat of the paper's bus
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.csv", "real.csv"]  # no temporary left


def test_new_file_gets_the_umask_mode_and_an_old_one_keeps_its_mode(tmp_path, small_sweep):
    old = os.umask(0o027)
    try:
        assert new_file_mode() == 0o640  # 0o666 & ~0o027, what open() would give
        new = tmp_path / "new.parquet"
        write_output(str(new), small_sweep.to_file, option="--out")
        assert stat.S_IMODE(new.stat().st_mode) == 0o640  # not the 0600 of a temporary file
        kept = tmp_path / "kept.csv"
        kept.write_text("x\n")
        kept.chmod(0o664)
        write_output(str(kept), small_sweep.to_file, option="--out")
        assert stat.S_IMODE(kept.stat().st_mode) == 0o664
    finally:
        os.umask(old)


def test_cli_sweep_out_mode_and_symlink(tmp_path, capsys):
    old = os.umask(0o022)
    try:
        target = tmp_path / "real.csv"
        target.write_text("")
        link = tmp_path / "link.csv"
        link.symlink_to(target)
        assert main(["sweep", "--speeds-kmh", "80", "--roads", "iso-A", "--executor", "serial",
                     "--out", str(link)]) == 0
        assert link.is_symlink() and stat.S_IMODE(target.stat().st_mode) == 0o644
        assert len(pd.read_csv(target)) == 3
    finally:
        os.umask(old)


def test_interrupted_sweep_leaves_the_complete_earlier_result(tmp_path, capsys, monkeypatch, small_sweep):
    import busctrl.analysis.sweep as sweep_module

    out = tmp_path / "X.parquet"
    small_sweep.to_file(out)
    complete = pd.read_parquet(out)
    partial = dataclasses.replace(small_sweep, rows=small_sweep.rows.iloc[:1], n_points_done=1, n_points=3)

    def interrupted(*args, **kwargs):
        raise SweepInterrupted(partial)

    monkeypatch.setattr(sweep_module, "comfort_sweep", interrupted)
    assert main(["sweep", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert partial_path(str(out)) in err and partial_path(str(out)).endswith("X.partial.parquet")
    pd.testing.assert_frame_equal(pd.read_parquet(out), complete)
    assert len(pd.read_parquet(tmp_path / "X.partial.parquet")) == 1


def test_failed_write_keeps_the_earlier_file_and_names_the_users_path(tmp_path):
    out = tmp_path / "keep.csv"
    out.write_text("earlier\n")

    def broken(tmp: str) -> None:
        raise OSError(28, "No space left on device")

    with pytest.raises(ParameterError, match=r"--out '.*keep\.csv': cannot write \(No space left on device\)"):
        write_output(str(out), broken, option="--out")
    assert out.read_text() == "earlier\n"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.csv"]


def test_save_params_and_save_must_differ(tmp_path, capsys):
    same = str(tmp_path / "v.toml")
    assert_refused(capsys, ["optimize", "--method", "seat", "--save", same, "--save-params", same],
                   "--save-params", "--save")


def test_report_recovery_keeps_a_users_folder_named_like_a_partial(tmp_path):
    out = tmp_path / "rep"
    notes = tmp_path / ".rep.partial-mynotes"
    notes.mkdir()
    (notes / "notes.txt").write_text("mine\n")
    os.utime(notes, (0, 0))  # old: the former rule removed an owner-less folder after a minute
    dead = tmp_path / ".rep.partial-abc123"  # one busctrl made, whose builder is gone
    dead.mkdir()
    (dead / OWNER).write_text(json.dumps({"pid": 2**22 + 12345, "start": "1"}) + "\n")  # above pid_max
    recover(out)
    assert (notes / "notes.txt").read_text() == "mine\n"
    assert not dead.exists()
