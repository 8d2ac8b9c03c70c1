"""Resource limits: no request grows past :data:`busctrl.limits.MEMORY_LIMIT_BYTES`, blocks or runs away.

Each test is one runaway of the audit: it must be refused before the allocation (exit 2, one
line naming the argument), or answered within the limit; worker processes die with their
parent and Ctrl-C stops a sweep at once.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import pytest

from busctrl.analysis.executors import run_batches
from busctrl.analysis.frequency import frequency_response
from busctrl.cli import main
from busctrl.design.h2 import h2_absorbers
from busctrl.errors import ParameterError, ValidityWarning
from busctrl.limits import MAX_INTERCONNECT_STATES, MEMORY_LIMIT_BYTES, frequency_response_bytes
from busctrl.model.bus import build_bus
from tests._cli import assert_refused

ROOT = Path(__file__).resolve().parents[1]


def _peaks(capsys, argv):
    import json

    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)["peaks"]


def test_frf_wide_range_peak_search_stays_small(capsys):
    # the former peak search built a 0.05 rad/s grid over the whole range: 2e8 points, 17 GB
    tracemalloc.start()
    wide = _peaks(capsys, ["frf", "--omega", "1,1e7"])
    peak_bytes = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak_bytes < 200 * 2**20  # ~1e4 frequencies of a 20-state model: a few MB; 200 MB is a wide margin
    # every resonance of the bus lies below 4·max|λ|: the peaks over 1..1e7 are those over 1..200 rad/s
    narrow = _peaks(capsys, ["frf", "--omega", "1,200"])
    for seat, pk in narrow.items():
        # both grids put 17 points across ±4|Re λ| of each pole (a step of 0.5|Re λ|) but not the same
        # points: the peak of |H|² ∝ 1/(δ² + σ²) sampled within δ <= σ/4 is low by at most 1 - 1/(1 + 1/16) = 6 %
        assert wide[seat]["displacement_m"] == pytest.approx(pk["displacement_m"], rel=0.06)


@pytest.mark.parametrize("omega", ["1,1e20", "0:1e6:1e5", "1,1e300"])
def test_frf_huge_frequencies_answer_without_growing(capsys, omega):
    tracemalloc.start()
    peaks = _peaks(capsys, ["frf", "--omega", omega])
    assert tracemalloc.get_traced_memory()[1] < 200 * 2**20
    tracemalloc.stop()
    assert set(peaks) == {"driver", "p1", "p2"}


def _many_seats(tmp_path: Path, n: int) -> Path:
    text = (ROOT / "busctrl" / "vehicles" / "paper_bus.toml").read_text(encoding="utf-8").split("[[seats]]")[0]
    seats = "".join(f'[[seats]]\nname = "s{i}"\nx = {5 - 10 * i / (n - 1):.3f}\ny = {0.8 if i % 2 else -0.8}\n'
                    "mass = 80.0\nstiffness = 40000.0\ndamping = 220.0\n\n" for i in range(n))
    path = tmp_path / f"seats{n}.toml"
    path.write_text(text + seats, encoding="utf-8")
    return path


@pytest.mark.parametrize("command", [["rms"], ["map"], ["frf", "--omega", "1,10"], ["simulate"]])
def test_two_hundred_seats_refused_before_the_work(tmp_path, capsys, command):
    vehicle = _many_seats(tmp_path, 200)
    start = time.perf_counter()
    # 200 seats + 3 body + 4 axle DOFs = 207 DOFs, 414 states: above the limit of 240
    assert_refused(capsys, [*command, "--params", str(vehicle)], "200 seats", "414 states",
                   str(MAX_INTERCONNECT_STATES))
    assert time.perf_counter() - start < 10  # was ~70 s, then a 14 GB allocation; 10 s allows a busy machine


def test_optimize_starts_hundred_million_refused(capsys):
    assert_refused(capsys, ["optimize", "--method", "h2", "--starts", "100000000"], "--starts", "10000")


def test_api_frequency_response_refused_before_allocating():
    bus = build_bus()
    per = frequency_response_bytes(1, bus.nstates, bus.noutputs, bus.ninputs)
    n = int(MEMORY_LIMIT_BYTES / per) + 1  # one frequency past the limit (the full bus: all outputs x inputs)
    with pytest.raises(ParameterError, match=r"omega .* more than the limit"):
        frequency_response(bus, np.linspace(0.0, 100.0, n))
    with pytest.raises(ParameterError, match="omega"):
        frequency_response(bus, np.arange(3e7))  # the audit's call: 8.9 GiB asked before


def test_api_h2_n_freq_refused_or_warned():
    with pytest.raises(ParameterError, match="n_freq = 1000000000"):
        h2_absorbers(n_freq=10**9)
    with pytest.raises(ParameterError, match="n_freq"):
        h2_absorbers(n_freq="3")
    # the seats' ζ = 220/(2·sqrt(40000·90)) = 0.058 at 3.37 Hz: ln(band ratio)/ζ points needed, far above 3
    with pytest.warns(ValidityWarning, match=r"n_freq = 3: too coarse .* about \d+ points"):
        h2_absorbers(seats=["p1"], masses={"p1": 10.0}, n_starts=0, n_freq=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        h2_absorbers(seats=["p1"], masses={"p1": 10.0}, n_starts=0)  # the default grid resolves every mode


def test_params_fifo_is_refused_not_waited_on(tmp_path, capsys):
    fifo = tmp_path / "vehicle.toml"
    os.mkfifo(fifo)
    start = time.perf_counter()
    assert_refused(capsys, ["rms", "--params", str(fifo)], "vehicle.toml", "not a regular file")
    assert_refused(capsys, ["rms", "--params", "/dev/zero"], "/dev/zero", "not a regular file")
    assert time.perf_counter() - start < 10


# --- processes: Ctrl-C and the death of the parent --------------------------------------------
def _slow_batch(ctx, batch):
    """A batch that writes its worker's PID, then sleeps ``batch`` seconds."""
    Path(ctx, f"{os.getpid()}.pid").write_text("")
    time.sleep(batch)
    return batch


def test_ctrl_c_stops_local_batches_at_once(tmp_path):
    def done(result):
        raise KeyboardInterrupt  # Ctrl-C arriving while a 60 s batch still runs in the other worker

    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        run_batches(_slow_batch, str(tmp_path), [0.2, 60.0], done, executor="local", workers=2, timeout_s=1.0)
    assert time.perf_counter() - start < 2.0 + 0.2  # the requirement: 2 s (plus the first batch's 0.2 s)
    for pid in (int(p.stem) for p in tmp_path.glob("*.pid")):
        assert not _running(pid)


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_local_workers_die_with_their_parent(tmp_path, sig):
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(ROOT)!r})
        from tests.test_audit_resource_limits import _slow_batch
        from busctrl.analysis.executors import run_batches
        run_batches(_slow_batch, {str(tmp_path)!r}, [60.0, 60.0], lambda r: None, executor="local", workers=2,
                    timeout_s=1.0)
    """)
    parent = subprocess.Popen([sys.executable, "-c", script], env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        deadline = time.monotonic() + 60
        while len(list(tmp_path.glob("*.pid"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        workers = [int(p.stem) for p in tmp_path.glob("*.pid")]
        assert len(workers) == 2
        parent.send_signal(sig)
        parent.wait(10)
        deadline = time.monotonic() + 5.0  # the requirement: nothing left within 5 s
        while any(_running(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_running(w) for w in workers)
    finally:
        parent.kill()
        parent.wait()
