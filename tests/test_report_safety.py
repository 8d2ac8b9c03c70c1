"""``busctrl reproduce`` never deletes what it did not write, recovers from a crash, leaves no process behind,
and never loses the sections that succeeded."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import types
from pathlib import Path

import pytest

import busctrl.report.sections as sections_pkg
from busctrl.cli import main
from busctrl.errors import ParameterError
from busctrl.model.parameters import BusParameters
from busctrl.report.build import build_report
from busctrl.report.folder import MARKER, OWNER, is_report_folder, process_start, recover


def _section(order, title="Fake", body="text\n", error=None, figure=False):
    def build(ctx):
        ctx.record(f"fake.{order}", order)
        if figure:
            import matplotlib.pyplot as plt

            ctx.save_figure(plt.figure(), f"fake{order}.png", "A figure.")
        if error is not None:
            raise error
        return body

    return types.SimpleNamespace(ORDER=order, TITLE=f"{title} {order}", build=build, __name__=f"fake{order}")


def _dead_pid() -> int:
    """The PID of a process that has exited (and been reaped)."""
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# ------------------------------------------------------------------ refusals
def test_an_empty_marker_does_not_make_a_folder_a_report(tmp_path, capsys, monkeypatch):
    out = tmp_path / "v"
    out.mkdir()
    (out / "p.txt").write_text("x\n")
    (out / MARKER).touch()
    assert not is_report_folder(out)
    with pytest.raises(FileExistsError, match="not a busctrl report"):
        build_report(out, progress=False, sections=[_section(1)])
    monkeypatch.setattr(sections_pkg, "discover_sections", lambda: [_section(1)])
    assert main(["reproduce", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a busctrl report" in err
    assert (out / "p.txt").read_text() == "x\n"
    assert _names(out) == [MARKER, "p.txt"]
    assert _names(tmp_path) == ["v"]


def test_a_report_with_added_notes_is_not_overwritten(tmp_path, capsys, monkeypatch):
    out = tmp_path / "rep"
    build_report(out, progress=False, sections=[_section(1, body="first\n")])
    marker = json.loads((out / MARKER).read_text())
    assert marker["files"] == sorted(set(_names(out)) - {MARKER})  # the marker lists what was written
    (out / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match=r"did not write \(notes\.txt\)"):
        build_report(out, progress=False, sections=[_section(1, body="second\n")])
    monkeypatch.setattr(sections_pkg, "discover_sections", lambda: [_section(1)])
    assert main(["reproduce", "--out", str(out), "--no-progress"]) == 2
    assert "notes.txt" in capsys.readouterr().err
    assert (out / "notes.txt").read_text() == "mine"
    assert "first" in (out / "report.md").read_text()
    assert _names(tmp_path) == ["rep"]


def test_a_folder_added_to_a_report_is_not_overwritten(tmp_path):
    out = tmp_path / "rep"
    build_report(out, progress=False, sections=[_section(1)])
    (out / "report.md").unlink()  # a missing report file is fine, an extra folder is not
    (out / "drafts").mkdir()
    with pytest.raises(FileExistsError, match="drafts"):
        build_report(out, progress=False, sections=[_section(1)])
    assert (out / "drafts").is_dir()


def test_a_symlinked_marker_is_not_followed(tmp_path):
    real = tmp_path / "real"
    build_report(real, progress=False, sections=[_section(1)])
    out = tmp_path / "v"
    out.mkdir()
    (out / "p.txt").write_text("x")
    (out / MARKER).symlink_to(real / MARKER)
    marker = json.loads((real / MARKER).read_text())
    marker["files"].append("p.txt")  # even a marker that lists the file does not count through a link
    (real / MARKER).write_text(json.dumps(marker))
    assert not is_report_folder(out)
    with pytest.raises(FileExistsError, match="not a busctrl report"):
        build_report(out, progress=False, sections=[_section(1)])
    assert (out / "p.txt").read_text() == "x"


def test_replacing_a_report_deletes_only_its_own_files(tmp_path):
    out = tmp_path / "rep"
    build_report(out, progress=False, sections=[_section(1, figure=True)])
    assert "fake1.png" in json.loads((out / MARKER).read_text())["files"]
    build_report(out, progress=False, sections=[_section(2)])
    assert "fake1.png" not in _names(out) and OWNER not in _names(out)
    assert _names(tmp_path) == ["rep"]


# ------------------------------------------------------------------ crash recovery
def test_a_crash_between_the_two_renames_is_recovered(tmp_path):
    out = tmp_path / "rep"
    build_report(out, progress=False, sections=[_section(1, body="old report\n")])
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    # what a build killed between its two renames leaves: the old report aside, the new one complete
    pid = _dead_pid()
    old = tmp_path / f".rep.old-{pid}-x-abcd1234"
    os.replace(out, old)
    partial = tmp_path / ".rep.partial-efgh5678"
    build_report(tmp_path / "elsewhere", progress=False, sections=[_section(1, body="new report\n")])
    os.replace(tmp_path / "elsewhere", partial)
    (partial / OWNER).write_text(json.dumps({"pid": pid, "start": None}))
    recover(out)
    assert _names(tmp_path) == ["rep"]  # the earlier report is back, the dead build's folder is gone
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    # and the next build simply replaces it
    build_report(out, progress=False, sections=[_section(1, body="next report\n")])
    assert "next report" in (out / "report.md").read_text()
    assert _names(tmp_path) == ["rep"]


def test_an_old_report_left_after_a_complete_swap_is_cleaned(tmp_path):
    out = tmp_path / "rep"
    build_report(tmp_path / "leftover", progress=False, sections=[_section(1)])
    os.replace(tmp_path / "leftover", tmp_path / f".rep.old-{_dead_pid()}-x-abcd1234")
    build_report(out, progress=False, sections=[_section(1)])
    assert _names(tmp_path) == ["rep"]


def test_a_live_build_keeps_its_folders(tmp_path):
    out = tmp_path / "rep"
    partial = tmp_path / ".rep.partial-live0000"
    partial.mkdir()
    (partial / OWNER).write_text(json.dumps({"pid": os.getpid(), "start": process_start(os.getpid())}))
    old = tmp_path / f".rep.old-{os.getpid()}-{process_start(os.getpid()) or 'x'}-live0000"
    old.mkdir()
    build_report(out, progress=False, sections=[_section(1)])
    assert partial.is_dir() and old.is_dir()  # another (here: this) live process owns them


# ------------------------------------------------------------------ arguments and sections that cannot be computed
def test_a_bad_seed_is_refused_before_any_work(tmp_path, capsys, monkeypatch):
    ran = []
    monkeypatch.setattr(sections_pkg, "discover_sections", lambda: ran.append(1) or [_section(1)])
    t0 = time.perf_counter()
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--seed", "-1", "--no-progress"]) == 2
    assert time.perf_counter() - t0 < 2.0 and not ran
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seed" in err and "Traceback" not in err
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--jobs", "0", "--no-progress"]) == 2
    assert "--jobs" in capsys.readouterr().err
    with pytest.raises(ParameterError, match="seed"):
        build_report(tmp_path / "r", seed=-1, progress=False, sections=[_section(1)])
    assert _names(tmp_path) == []


def test_a_section_the_parameters_break_is_reported_not_fatal(tmp_path):
    params = BusParameters().replace(p1_seat_damping=300.0)  # user-supplied
    broken = _section(2, error=ParameterError("driver seat damping bounds = (0.0, 0.0) N·s/m: need 0 < low <= high"),
                      figure=True)
    result = build_report(tmp_path / "rep", params=params, progress=False,
                          sections=[_section(1, body="fine\n"), broken, _section(3, body="also fine\n")])
    md = (result.path / "report.md").read_text()
    assert "fine" in md and "also fine" in md
    reason = "ParameterError: driver seat damping bounds = (0.0, 0.0) N·s/m: need 0 < low <= high"
    sentence = f"**This section could not be computed with these bus parameters:** {reason}."
    assert sentence in md and "Fake 2" in md.split("## Contents")[0]
    assert result.not_computed == {"fake2": reason}
    numbers = json.loads((result.path / "numbers.json").read_text())
    assert "fake.2" not in numbers and "fake.1" in numbers and numbers["report.not_computed.fake2"] == reason
    assert numbers["report.sections_not_computed"] == ["fake2"]
    assert "fake2.png" not in _names(result.path)  # its half-made figure is gone


def test_only_a_computational_error_with_other_parameters_is_blamed_on_them(tmp_path):
    # with the paper's bus every error is a bug; with others, only a computational error may be their doing
    for params, error in ((None, ValueError("singular")),
                          (BusParameters().replace(p1_seat_damping=300.0), KeyError("x"))):
        result = build_report(tmp_path / "rep", params=params, progress=False,
                              sections=[_section(1), _section(2, error=error, figure=True)])
        md = (result.path / "report.md").read_text()
        assert f"**This section could not be computed:** {type(error).__name__}: {error}." in md
        assert "with these bus parameters:**" not in md
        assert list(result.not_computed) == ["fake2"] and "fake.1" in result.records
        assert _names(tmp_path) == ["rep"] and "fake2.png" not in _names(result.path)


# ------------------------------------------------------------------ processes die with the build
SLOW_SECTION = """
import os, time
ORDER = {order}
TITLE = "Slow {order}"

def build(ctx):
    open(os.path.join(os.environ["BUSCTRL_TEST_PIDS"], str(os.getpid())), "w").close()
    for _ in range(1200):  # at most 60 s; the test stops it long before
        time.sleep(0.05)
    return "slow\\n"
"""

DRIVER = """
import sys

if __name__ == "__main__":  # the spawned workers import this file too
    import busctrl.report.sections as sections_pkg
    import busctrl_slow_a, busctrl_slow_b
    from busctrl.cli import main

    sections_pkg.discover_sections = lambda: [busctrl_slow_a, busctrl_slow_b]
    sys.exit(main(["reproduce", "--out", sys.argv[1], "--no-progress", "--jobs", "2"]))
"""


def _children(pid: int) -> set[int]:
    """PIDs whose parent is ``pid`` (the workers and multiprocessing's resource tracker)."""
    found = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat", "rb") as f:
                    fields = f.read().rsplit(b")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.add(int(entry))
    return found


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            return f.read().rsplit(b")", 1)[1].split()[0] not in (b"Z", b"X")
    except OSError:
        return False


@pytest.fixture
def slow_build(tmp_path):
    """Start ``busctrl reproduce`` on two slow sections in two workers; yield (process, out, worker pids)."""
    code = tmp_path / "code"
    code.mkdir()
    for order, name in ((1, "a"), (2, "b")):
        (code / f"busctrl_slow_{name}.py").write_text(textwrap.dedent(SLOW_SECTION.format(order=order)))
    (code / "driver.py").write_text(DRIVER)
    pids = tmp_path / "pids"
    pids.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(code), os.environ.get("PYTHONPATH", "")]),
               BUSCTRL_TEST_PIDS=str(pids))
    out = tmp_path / "rep"
    proc = subprocess.Popen([sys.executable, str(code / "driver.py"), str(out)], env=env, stderr=subprocess.PIPE,
                            text=True)
    children: set[int] = set()
    try:
        deadline = time.monotonic() + 60
        while len(list(pids.iterdir())) < 2:  # both workers are inside their section
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() < deadline, "the workers did not start"
            time.sleep(0.05)
        children = _children(proc.pid)
        workers = {int(p.name) for p in pids.iterdir()}
        assert workers <= children
        yield proc, out, children
    finally:
        for pid in children | {proc.pid}:  # never leave a process behind, whatever happened
            if _running(pid):
                os.kill(pid, signal.SIGKILL)
        proc.wait(10)


def _wait_gone(pids: set[int], seconds: float = 10.0) -> set[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        alive = {p for p in pids if _running(p)}
        if not alive:
            return alive
        time.sleep(0.05)
    return {p for p in pids if _running(p)}


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_leaves_no_process_and_the_next_build_cleans_up(slow_build, tmp_path):
    proc, out, children = slow_build
    assert len(children) >= 3  # two workers and the resource tracker
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    assert _wait_gone(children) == set()
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".rep.partial-")]
    assert len(leftovers) == 1  # a kill -9 cannot clean up; the next build does
    build_report(out, progress=False, sections=[_section(1)])
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".rep.")]
    assert is_report_folder(out)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigterm_stops_the_build_cleanly(slow_build, tmp_path):
    proc, out, children = slow_build
    os.kill(proc.pid, signal.SIGTERM)
    assert proc.wait(15) == 128 + signal.SIGTERM
    err = proc.stderr.read()
    assert err.splitlines() == ["busctrl reproduce: stopped by SIGTERM; no report written"]  # nothing else:
    assert "leaked semaphore" not in err  # the killed workers left no semaphore to the resource tracker
    assert _wait_gone(children) == set()
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".rep.")]  # no partial folder left


BROKEN_SECTIONS = {
    "busctrl_part_ok": """
ORDER = 1
TITLE = "Fine"

def build(ctx):
    import matplotlib.pyplot as plt

    ctx.record("part.ok", 1.0)
    return "fine text\\n\\n" + ctx.save_figure(plt.figure(), "part_ok.png", "A figure.")
""",
    "busctrl_part_dies": """
import os, signal
ORDER = 2
TITLE = "Dies"

def build(ctx):  # what the kernel's out-of-memory killer does
    import matplotlib.pyplot as plt

    ctx.save_figure(plt.figure(), "part_dies.png", "Never shown.")
    os.kill(os.getpid(), signal.SIGKILL)
""",
    "busctrl_part_raises": """
ORDER = 3
TITLE = "Raises"

def build(ctx):
    ctx.record("part.raises", 1.0)
    raise ArithmeticError("a Riccati equation has no stabilising solution\\nsecond line")
""",
}

BROKEN_DRIVER = """
import sys

if __name__ == "__main__":
    import busctrl.report.sections as sections_pkg
    import busctrl_part_ok, busctrl_part_dies, busctrl_part_raises
    from busctrl.cli import main

    sections_pkg.discover_sections = lambda: [busctrl_part_ok, busctrl_part_dies, busctrl_part_raises]
    sys.exit(main(["reproduce", "--out", sys.argv[1], "--no-progress", "--jobs", "2"]))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_dying_worker_and_a_failing_section_do_not_cost_the_other_sections(tmp_path):
    code = tmp_path / "code"
    code.mkdir()
    for name, text in BROKEN_SECTIONS.items():
        (code / f"{name}.py").write_text(textwrap.dedent(text))
    (code / "driver.py").write_text(BROKEN_DRIVER)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(code), os.environ.get("PYTHONPATH", "")]))
    out = tmp_path / "rep"
    proc = subprocess.run([sys.executable, str(code / "driver.py"), str(out)], env=env, capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.splitlines() == [
        "busctrl reproduce: section 'busctrl_part_dies' could not be computed: the worker process computing it "
        f"stopped unexpectedly (killed by signal SIGKILL); the other sections were written to {out}",
        "busctrl reproduce: section 'busctrl_part_raises' could not be computed: ArithmeticError: a Riccati "
        f"equation has no stabilising solution; the other sections were written to {out}",
    ]  # and so no "leaked semaphore" warning, and no traceback
    assert is_report_folder(out) and _names(tmp_path) == ["code", "rep"]
    assert _names(out) == [MARKER, "numbers.json", "part_ok.png", "report.html", "report.md"]  # no half-made figure
    md = (out / "report.md").read_text()
    assert "fine text" in md and "![A figure.](part_ok.png)" in md
    assert "- [Dies](#dies) (not computed)" in md
    numbers = json.loads((out / "numbers.json").read_text())
    assert numbers["part.ok"] == 1.0 and "part.raises" not in numbers
    assert numbers["report.sections_not_computed"] == ["busctrl_part_dies", "busctrl_part_raises"]
    assert "part_ok.png" in json.loads((out / MARKER).read_text())["files"]
