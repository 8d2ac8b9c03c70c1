"""Write a report folder, atomically, and never delete what it did not write.

:func:`build_report` runs every section of :mod:`busctrl.report.sections` (or the
ones given) into a fresh temporary folder *next to* the target (``.NAME.partial-*``,
holding :data:`OWNER`, the building process), writes ``report.md``, the self-contained
``report.html``, ``numbers.json`` (every recorded number) and the marker file
:data:`MARKER` (JSON, with the list of every file the report wrote), and only then
moves the folder into place.

A section that fails never costs the others their work. A section that raises (any
:class:`Exception`, in this process or in a worker process), or whose worker process
dies, is written in its place as one paragraph saying that it could not be computed
and why (the exception's type and the first line of its message); its numbers and
figures are dropped, the report's head lists it, ``numbers.json`` names it
(``report.sections_not_computed``, and ``report.not_computed.SECTION`` with the
reason), :attr:`ReportResult.not_computed` holds it, and every other section is
written and moved into place as usual (``busctrl reproduce`` then exits with status 1).
When a worker process dies, the groups of sections it took down with it are run again,
each in a worker of its own, so that only the group whose worker dies again is lost.
Only an interruption aborts a build: ``KeyboardInterrupt`` (Ctrl-C), or ``SIGTERM``
(:class:`ReportStopped`); then the temporary folder is removed and an existing report
at the target is left untouched.

An existing target is replaced only if it is an empty folder, or a busctrl report whose
marker (a regular file, not a symbolic link) lists every file in it; a folder with any
other file (notes added to a report, a forged marker) is refused with ``FileExistsError``.
Of the replaced report only the listed files are deleted.

A report replaces an earlier one by two renames (``NAME`` -> ``.NAME.old-*``, then the
temporary folder -> ``NAME``). Every build first recovers from an earlier build that
died: a ``.NAME.old-*`` left by a dead process is moved back to ``NAME`` if ``NAME`` is
missing (else removed), and ``.NAME.partial-*`` folders whose owner is dead are removed.
Worker processes die with the building process (``PR_SET_PDEATHSIG`` on Linux, and a
parent check everywhere); ``SIGTERM`` stops a build cleanly (:class:`ReportStopped`).
A worker process makes no named semaphore (tqdm gets a thread lock, progress goes
through a pipe), so a killed worker leaves none behind for the resource tracker to
report as leaked; every worker pool is shut down and joined before :func:`build_report`
returns or raises.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import importlib
import importlib.util
import json
import os
import re
import shutil
import signal
import stat
import sys
import tempfile
import threading
import time
import types
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from busctrl.errors import ParameterError
from busctrl.model.parameters import BusParameters
from busctrl.report.context import FigureRecord, ReportContext
from busctrl.report.markdown import escape_inline, html_document, markdown_to_html

__all__ = ["MARKER", "OWNER", "REPORT_FILES", "ReportResult", "ReportSectionError", "ReportStopped", "build_report",
           "default_jobs", "is_report_folder"]

#: Marker file identifying a folder written by ``busctrl reproduce``.
MARKER = ".busctrl-report"
#: File inside a temporary ``.NAME.partial-*`` folder: the PID (and start time) of the process building it.
OWNER = ".busctrl-owner"
#: Files every report folder holds besides the figures.
REPORT_FILES: tuple[str, ...] = ("report.md", "report.html", "numbers.json", MARKER)

PAPER_TITLE = ("Design of optimum vibration absorbers for a bus vehicle to suppress unwanted vibrations "
               "against harmonic and random road excitations")


class ReportSectionError(RuntimeError):
    """Kept for code that catches it: :func:`build_report` no longer raises it.

    A section that fails is written as "could not be computed" and listed in
    :attr:`ReportResult.not_computed`; the other sections are written as usual.
    """


class ReportStopped(KeyboardInterrupt):
    """The build was stopped by ``SIGTERM``; the worker processes and the temporary folder are gone."""


#: Errors a section may raise because of user-supplied bus parameters (a singular matrix, an unstable or
#: undamped system, a range that collapses); with such parameters the paragraph that replaces the section
#: says so ("could not be computed with these bus parameters").
_COMPUTATION_ERRORS: tuple[type[BaseException], ...] = (ValueError, ArithmeticError, RuntimeWarning)


@dataclass(frozen=True)
class ReportResult:
    """What :func:`build_report` wrote.

    Attributes
    ----------
    path : pathlib.Path
        The report folder.
    records : dict
        Every number recorded by the sections (also in ``numbers.json``).
    figures : tuple of str
        PNG file names, in order.
    seconds : float
        Wall-clock time of the build [s].
    section_seconds : dict of str to float
        Time per section [s].
    not_computed : dict of str to str
        Sections that could not be computed (the section raised, or its worker process
        died), by module name, in report order, and why (the exception's type and the first
        line of its message); the report says the same in their place. Empty when the
        report is complete.
    """

    path: Path
    records: dict[str, Any]
    figures: tuple[str, ...]
    seconds: float
    section_seconds: dict[str, float]
    not_computed: dict[str, str] = field(default_factory=dict)


def is_report_folder(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a folder written by :func:`build_report`.

    It holds :data:`MARKER` as a regular file (not a symbolic link) with the list of the
    files the report wrote.
    """
    return Path(path).is_dir() and _read_marker(Path(path)) is not None


def _read_marker(folder: Path) -> dict[str, Any] | None:
    """The marker's contents, or None if it is missing, a symbolic link, or not a report's marker."""
    try:
        fd = os.open(folder / MARKER, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            return None
        text = f.read(1_000_000)
    try:
        marker = json.loads(text)
    except ValueError:
        return None
    files = marker.get("files") if isinstance(marker, dict) else None
    if (marker.get("generator") if isinstance(marker, dict) else None) != "busctrl reproduce" or not (
            isinstance(files, list) and all(isinstance(n, str) and _plain_name(n) for n in files)):
        return None
    return marker


def _plain_name(name: str) -> bool:
    return name not in ("", ".", "..") and "/" not in name and (os.altsep is None or os.altsep not in name) \
        and os.sep not in name


def _foreign_entries(folder: Path, marker: dict[str, Any]) -> list[str]:
    """Entries of a report folder its marker does not list (or that are not regular files)."""
    listed = {*marker["files"], MARKER, OWNER}
    foreign = []
    for name in sorted(os.listdir(folder)):
        if name not in listed or not stat.S_ISREG(os.lstat(folder / name).st_mode):
            foreign.append(name)
    return foreign


def _check_target(out: Path) -> None:
    if not out.exists() and not out.is_symlink():
        return
    if not out.is_dir() or out.is_symlink():
        raise FileExistsError(f"{out}: exists and is not a folder; refusing to overwrite it")
    if not os.listdir(out):
        return
    marker = _read_marker(out)
    if marker is None:
        raise FileExistsError(f"{out}: exists and is not a busctrl report (no valid {MARKER} file); refusing to "
                              "overwrite it, choose another --out")
    foreign = _foreign_entries(out, marker)
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise FileExistsError(f"{out}: holds files the report did not write ({shown}); refusing to overwrite it, "
                              "move them elsewhere or choose another --out")


def _remove_report(folder: Path) -> bool:
    """Delete a replaced report: only the files its marker lists, then the folder if empty.

    Returns False (and leaves the folder, with a warning) when anything else is in it.
    """
    marker = _read_marker(folder)
    names = [*marker["files"], OWNER, MARKER] if marker is not None else []
    for name in names:
        path = folder / name
        with contextlib.suppress(FileNotFoundError):
            if stat.S_ISREG(os.lstat(path).st_mode):
                os.unlink(path)
    try:
        os.rmdir(folder)
    except OSError:
        warnings.warn(f"{folder}: kept, it holds files the report did not write", stacklevel=3)
        return False
    return True


# ---------------------------------------------------------------- owners of temporary folders
def _process_start(pid: int) -> str | None:
    """Start time of process ``pid`` (clock ticks since boot, Linux), to tell a reused PID; None if unknown."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return fields[19].decode() if len(fields) > 19 else None


def _alive(pid: int, start: str | None) -> bool:
    """Whether process ``pid`` (started at ``start``, if known) still runs (zombies do not)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
        if fields[0] in (b"Z", b"X") or (start is not None and fields[19].decode() != start):
            return False
    except (OSError, IndexError):
        pass
    return True


def _token() -> str:
    return f"{os.getpid()}-{_process_start(os.getpid()) or 'x'}"


def _recover(out: Path) -> None:
    """Undo what a build that died left next to ``out``: restore or clean ``.old-*``, clean ``.partial-*``."""
    parent = out.parent
    try:
        names = os.listdir(parent)
    except OSError:
        return
    old_re = re.compile(rf"^\.{re.escape(out.name)}\.old-(\d+)-(\d+|x)-[A-Za-z0-9_]+$")
    partial_prefix = f".{out.name}.partial-"
    olds = []
    for name in names:
        path = parent / name
        try:
            st = os.lstat(path)
        except OSError:
            continue
        if not stat.S_ISDIR(st.st_mode):
            continue
        match = old_re.match(name)
        if match is not None:
            if not _alive(int(match[1]), None if match[2] == "x" else match[2]):
                olds.append((st.st_mtime, path))
        elif name.startswith(partial_prefix) and re.fullmatch(r"[A-Za-z0-9_]+", name[len(partial_prefix):]):
            try:
                owner = json.loads((path / OWNER).read_text(encoding="utf-8"))
                alive = _alive(int(owner["pid"]), owner.get("start"))
            except (OSError, ValueError, KeyError, TypeError):
                alive = time.time() - st.st_mtime < 60.0  # no owner yet (just created) or unreadable
            if not alive:
                shutil.rmtree(path, ignore_errors=True)
    for _, path in sorted(olds, reverse=True):  # the newest first: the report that was being replaced
        if not out.exists() and not out.is_symlink():
            os.replace(path, out)  # a build died between its two renames: the earlier report comes back
        elif is_report_folder(path) and not _foreign_entries(path, _read_marker(path) or {"files": []}):
            _remove_report(path)


def default_jobs() -> int:
    """Worker processes used by default: the CPUs available to this process, at most 4."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        n = os.cpu_count() or 1
    return max(1, min(4, n))


def build_report(
    out: str | os.PathLike[str],
    *,
    params: BusParameters | None = None,
    seed: int = 2024,
    fast: bool = False,
    progress: bool = True,
    sections: Sequence[Any] | None = None,
    jobs: int | None = 0,
) -> ReportResult:
    """Build the report into folder ``out``.

    Parameters
    ----------
    out : path
        Target folder; created, or replaced if it is an earlier report or empty.
    params : BusParameters, optional
        The bus (the paper's by default).
    seed : int
        Seed of every random road realisation (:attr:`ReportContext.seed`).
    fast : bool
        Coarser grids and shorter records, for tests only.
    progress : bool
        Show a tqdm progress bar (on stderr) over the sections.
    sections : sequence of modules, optional
        Section objects with ``ORDER``, ``TITLE``, ``build``; by default those
        discovered in :mod:`busctrl.report.sections`.
    jobs : int or None
        ``0`` (the default here) runs every section in this process, in order, with one
        shared :class:`ReportContext`. ``N >= 1`` runs them in ``N`` fresh (spawned)
        worker processes, each with a single-threaded BLAS (a threaded BLAS on these small
        matrices is many times slower on a busy machine): the sections of one *group*
        (optional module attribute ``GROUP: str``; a section without one is a group of its
        own) run in order in one worker and share its context's
        :meth:`~ReportContext.cached` values; groups are started latest ``ORDER`` first.
        ``None``: :func:`default_jobs`. The report is the same either way (every section is
        deterministic given ``seed``); sections that are not importable modules always run
        in this process.

    Returns
    -------
    ReportResult
        Where the report is, its numbers, figures and timings, and the sections that could
        not be computed (:attr:`ReportResult.not_computed`; empty if the report is complete).
        A section that raises (or whose worker process dies) does not stop the build: it is
        written as a paragraph saying it could not be computed and why, and the rest of the
        report is written as usual.

    Raises
    ------
    FileExistsError
        ``out`` exists and is not a busctrl report (nor an empty folder).
    KeyboardInterrupt
        The build was interrupted (Ctrl-C; :class:`ReportStopped` for ``SIGTERM``); nothing
        is written at ``out`` and an earlier report there is left untouched.
    """
    from busctrl.report.sections import discover_sections

    start = time.perf_counter()
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed = {seed!r}: must be a whole number >= 0")
    if jobs is not None and (isinstance(jobs, bool) or int(jobs) != jobs or jobs < 0):
        raise ParameterError(f"jobs = {jobs!r}: must be a whole number >= 0 (0: no worker processes)")
    out = Path(out).absolute()
    _recover(out)
    _check_target(out)
    mods = list(discover_sections() if sections is None else sorted(sections, key=lambda m: m.ORDER))
    jobs = default_jobs() if jobs is None else int(jobs)
    params = BusParameters() if params is None else params
    out.parent.mkdir(parents=True, exist_ok=True)
    with _stop_on_sigterm():
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
        try:
            pid = os.getpid()
            (tmp / OWNER).write_text(json.dumps({"pid": pid, "start": _process_start(pid)}) + "\n",
                                     encoding="utf-8")
            groups = _groups(mods)
            if jobs >= 1 and all(_importable(m) for m in mods):
                outputs = _run_parallel(groups, tmp, params, seed, fast, jobs, progress)
            else:
                outputs = _run_group(mods, ReportContext(tmp, params=params, seed=seed, fast=fast), progress)
            order = {_name(m): i for i, m in enumerate(mods)}
            outputs.sort(key=lambda o: order[o.name])
            outputs = [_renderable(o, tmp) for o in outputs]
            ctx = ReportContext(tmp, params=params, seed=seed, fast=fast)
            outputs = _merge(outputs, ctx)
            _remove_unclaimed_figures(tmp, ctx.figures, "\n".join(o.body for o in outputs))
            not_computed = {o.name: o.not_computed for o in outputs if o.not_computed is not None}
            for name, reason in not_computed.items():
                ctx.record(f"report.not_computed.{name}", reason)
            ctx.record("report.sections_not_computed", list(not_computed))
            timing = {o.name: o.seconds for o in outputs}
            seconds = time.perf_counter() - start
            markdown = _assemble([(o.title, o.body) for o in outputs], ctx, seconds, timing,
                                 [(o.title, o.not_computed) for o in outputs if o.not_computed is not None])
            (tmp / "report.md").write_text(markdown, encoding="utf-8")
            (tmp / "report.html").write_text(html_document(markdown, title="busctrl: reproduction of the paper",
                                                           base_dir=tmp), encoding="utf-8")
            (tmp / "numbers.json").write_text(json.dumps(ctx.records, indent=1, allow_nan=True), encoding="utf-8")
            written = sorted(n for n in os.listdir(tmp) if n not in (OWNER, MARKER))
            (tmp / MARKER).write_text(json.dumps({"generator": "busctrl reproduce", "seed": seed, "fast": fast,
                                                  "written_utc": _now(), "files": written}) + "\n",
                                      encoding="utf-8")
            _move_into_place(tmp, out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    return ReportResult(out, dict(ctx.records), tuple(f.filename for f in ctx.figures),
                        time.perf_counter() - start, timing, not_computed)


#: While ``"swapping"``, SIGTERM waits for the two renames of :func:`_move_into_place` to end.
_SIGTERM_STATE: dict[str, bool] = {"swapping": False, "pending": False}


@contextlib.contextmanager
def _stop_on_sigterm():
    """In the main thread, turn SIGTERM into :class:`ReportStopped` (unless the program handles SIGTERM itself)."""
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield
        return

    def stop(signum: int, frame: Any) -> None:
        if _SIGTERM_STATE["swapping"]:
            _SIGTERM_STATE["pending"] = True  # the report is being moved into place: let it finish
            return
        raise ReportStopped("stopped by SIGTERM")

    _SIGTERM_STATE.update(swapping=False, pending=False)
    signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


@dataclass(frozen=True)
class _SectionOutput:
    name: str
    title: str
    body: str
    records: dict[str, Any]
    figures: tuple[FigureRecord, ...]
    seconds: float
    not_computed: str | None = None


def _name(mod: Any) -> str:
    return getattr(mod, "__name__", str(mod)).rsplit(".", 1)[-1]


def _importable(mod: Any) -> bool:
    return isinstance(mod, types.ModuleType) and importlib.util.find_spec(mod.__name__) is not None


def _groups(mods: list[Any]) -> list[list[Any]]:
    groups: dict[str, list[Any]] = {}
    for m in mods:
        groups.setdefault(getattr(m, "GROUP", None) or f"__{_name(m)}", []).append(m)
    return list(groups.values())


def _reason(exc: BaseException) -> str:
    """Why a section could not be computed, in one line: the exception's type and its message's first line."""
    lines = str(exc).strip().splitlines()
    text = " ".join(lines[0].split()).rstrip(".") if lines else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _not_computed_text(reason: str, *, with_params: bool = False) -> str:
    """The paragraph written in place of a section that could not be computed."""
    because = " with these bus parameters" if with_params else ""
    return f"**This section could not be computed{because}:** {escape_inline(reason)}.\n"


def _not_computed_output(name: str, title: str, reason: str, seconds: float = 0.0, *,
                         with_params: bool = False) -> _SectionOutput:
    """A section that could not be computed: the paragraph saying why, no numbers, no figures."""
    return _SectionOutput(name, title, _not_computed_text(reason, with_params=with_params), {}, (), seconds, reason)


def _run_group(mods: Sequence[Any], ctx: ReportContext, progress: bool,
               notify: Any = None) -> list[_SectionOutput]:
    """Run ``mods`` in order on ``ctx``; each section's own records and figures are kept apart.

    A section that raises an :class:`Exception` (or returns something other than a ``str``)
    is kept as a paragraph saying it could not be computed and why (:func:`_reason`); its
    records, figures and open matplotlib figures are dropped, and the next section runs.
    ``KeyboardInterrupt`` (and so :class:`ReportStopped`) propagates. ``notify(name)``
    (optional) is called after each section, for a progress display elsewhere. Without
    ``progress`` no tqdm bar is made at all (in a worker process, tqdm's lock would be a
    named semaphore; see :func:`_init_worker`).
    """
    user_params = ctx.params != BusParameters()
    outputs = []
    with contextlib.ExitStack() as stack:
        bar = None
        if progress:
            from tqdm import tqdm

            bar = stack.enter_context(tqdm(total=len(mods), desc="busctrl reproduce", unit="section"))
        for mod in mods:
            name = _name(mod)
            if bar is not None:
                bar.set_postfix_str(name)
            n_records, n_figures = len(ctx.records), len(ctx.figures)
            open_figures = _open_figures()
            t0 = time.perf_counter()
            try:
                body = mod.build(ctx)
                if not isinstance(body, str):
                    raise TypeError(f"the section returned {type(body).__name__} instead of its text")
            except Exception as exc:
                for key in list(ctx.records)[n_records:]:
                    del ctx.records[key]
                for fig in ctx.figures[n_figures:]:
                    with contextlib.suppress(OSError):
                        os.unlink(ctx.out_dir / fig.filename)
                del ctx.figures[n_figures:]
                _close_figures_except(open_figures)
                outputs.append(_not_computed_output(
                    name, mod.TITLE, _reason(exc), time.perf_counter() - t0,
                    with_params=user_params and isinstance(exc, _COMPUTATION_ERRORS)))
            else:
                records = dict(list(ctx.records.items())[n_records:])
                outputs.append(_SectionOutput(name, mod.TITLE, body, records, tuple(ctx.figures[n_figures:]),
                                              time.perf_counter() - t0))
            if bar is not None:
                bar.update(1)
            if notify is not None:
                notify(name)
    return outputs


def _merge(outputs: list[_SectionOutput], ctx: ReportContext) -> list[_SectionOutput]:
    """Put the sections' numbers and figures into ``ctx``; return the outputs, conflicting ones as not computed.

    Sections run in different worker processes cannot see each other's numbers and
    figures. A figure file saved by two sections (one overwrote the other's) makes both
    not computed; a number recorded by an earlier section, or under the report's own
    prefix ``report.``, makes the later section not computed.
    """
    savers: dict[str, list[str]] = {}
    for o in outputs:
        for fig in o.figures:
            savers.setdefault(fig.filename, []).append(o.name)
    recorded_by: dict[str, str] = {}
    merged = []
    for o in outputs:
        reason = None
        shared = next((f.filename for f in o.figures if len(savers[f.filename]) > 1), None)
        key = next((k for k in o.records if k in recorded_by or k.startswith("report.")), None)
        if shared is not None:
            other = next(n for n in savers[shared] if n != o.name)
            reason = f"it saves the figure {shared}, which the section {other!r} saves too"
        elif key is not None:
            reason = (f"it records {key!r}, which the section {recorded_by[key]!r} records too" if key in recorded_by
                      else f"it records {key!r}; names starting with 'report.' belong to the report itself")
        if reason is not None:
            merged.append(_not_computed_output(o.name, o.title, reason, o.seconds))
            continue
        for k, value in o.records.items():
            ctx.records[k] = value
            recorded_by[k] = o.name
        ctx.figures.extend(o.figures)
        merged.append(o)
    return merged


def _renderable(output: _SectionOutput, tmp: Path) -> _SectionOutput:
    """``output``, or not computed if its Markdown cannot be converted (an image that is not there)."""
    if output.not_computed is not None:
        return output
    try:
        markdown_to_html(output.body, base_dir=tmp)
    except Exception as exc:
        return _not_computed_output(output.name, output.title, f"its text could not be shown ({_reason(exc)})",
                                    output.seconds)
    return output


def _remove_unclaimed_figures(tmp: Path, figures: Sequence[FigureRecord], markdown: str) -> None:
    """Delete PNG files in the temporary folder that no written section saved or shows.

    They are what sections that could not be computed left behind: a worker process
    that died in the middle of a section, or two sections saving the same file.
    """
    claimed = {f.filename for f in figures}
    for name in os.listdir(tmp):
        if name.lower().endswith(".png") and name not in claimed and f"]({name})" not in markdown:
            with contextlib.suppress(OSError):
                if stat.S_ISREG(os.lstat(tmp / name).st_mode):
                    os.unlink(tmp / name)


def _open_figures() -> set[int]:
    plt = sys.modules.get("matplotlib.pyplot")
    return set(plt.get_fignums()) if plt is not None else set()


def _close_figures_except(keep: set[int]) -> None:
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        for num in set(plt.get_fignums()) - keep:
            plt.close(num)


def _worker(module_names: list[str], out_dir: str, params: BusParameters, seed: int,
            fast: bool) -> list[_SectionOutput]:
    """Entry point of a worker process: run one group of sections."""
    mods = [importlib.import_module(n) for n in module_names]
    _limit_blas_threads()  # again: the sections' imports may have loaded another BLAS
    channel = _WORKER_STATE.get("progress")
    return _run_group(mods, ReportContext(Path(out_dir), params=params, seed=seed, fast=fast), progress=False,
                      notify=None if channel is None else channel.send)


_WORKER_STATE: dict[str, Any] = {}


def _limit_blas_threads() -> None:
    """One BLAS thread in this (worker) process, for every BLAS loaded so far (numpy's, scipy's)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")


def _die_with_parent(parent_pid: int) -> None:
    """Make this worker die when process ``parent_pid`` does, even by ``kill -9``.

    On Linux the kernel sends SIGKILL when the parent exits (``prctl(PR_SET_PDEATHSIG)``);
    everywhere, a daemon thread checks every second that the parent is still this process's
    parent (and the check runs once at once, for a parent that died before this line).
    """
    if sys.platform.startswith("linux"):
        import ctypes

        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    if os.getppid() != parent_pid:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="busctrl-parent-watch", daemon=True).start()


def _init_worker(progress: Any, parent_pid: int) -> None:
    """Initialise a worker process; ``progress`` is the write end of the pipe of section names.

    A worker creates no named semaphore, so that none is left behind when it is killed (a
    failed, stopped or broken build kills its workers): in a spawned process
    ``multiprocessing`` locks are named semaphores that only the process itself unlinks, at
    a normal exit, and the resource tracker reported those of killed workers as "leaked
    semaphore objects". So tqdm (which makes such a lock for its bars, even disabled ones)
    gets a thread lock here, and progress goes through a pipe, not a
    ``multiprocessing.Queue`` (a message this small is written to a pipe in one piece, so
    the workers need no lock to share it; and the parent's queue lived, and kept its
    semaphores, as long as the traceback of a failed build).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group: the parent stops the pool
    _die_with_parent(parent_pid)
    from tqdm import tqdm

    tqdm.set_lock(threading.RLock())  # not tqdm's default multiprocessing lock: a named semaphore here
    import matplotlib
    import scipy.linalg  # noqa: F401  (loads scipy's BLAS, so that the limit below reaches it)

    matplotlib.use("Agg")
    # one BLAS thread per worker: the workers already share the CPUs, and a threaded BLAS on
    # small matrices is many times slower on an oversubscribed machine
    _limit_blas_threads()
    _WORKER_STATE["progress"] = progress


def _stop_pool(pool: Any) -> None:
    """Kill the pool's worker processes now (an error or SIGTERM: no result of theirs is wanted)."""
    if hasattr(pool, "kill_workers"):  # Python >= 3.14
        with contextlib.suppress(Exception):  # e.g. already shut down
            pool.kill_workers()
        return
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            process.kill()


def _exit_description(processes: Sequence[Any]) -> str:
    """How the worker processes of a pool ended, in plain words ("killed by signal SIGKILL")."""
    codes = [p.exitcode for p in processes if getattr(p, "exitcode", None) not in (None, 0)]
    if not codes:
        return ""
    code = codes[0]
    if code < 0:
        try:
            return f" (killed by signal {signal.Signals(-code).name})"
        except ValueError:
            return f" (killed by signal {-code})"
    return f" (exit status {code})"


def _run_parallel(groups: list[list[Any]], tmp: Path, params: BusParameters, seed: int, fast: bool, jobs: int,
                  progress: bool) -> list[_SectionOutput]:
    """Run the groups in ``jobs`` spawned worker processes; return every section's output.

    A group whose worker raised outside a section (its modules failed to import, say) is
    written as not computed. A worker that dies breaks its pool, and with it every group
    not finished yet: those are run again, each in a single-worker pool of its own (``jobs``
    at a time), and a group whose own worker dies again is written as not computed. On
    any ``BaseException`` (Ctrl-C, SIGTERM) the workers are killed at once. Every pool is
    shut down and joined, and the progress pipe closed, before this returns or raises.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    mp = multiprocessing.get_context("spawn")
    reader, writer = mp.Pipe(duplex=False)
    pools: list[Any] = []

    def new_pool(workers: int) -> Any:
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp, initializer=_init_worker,
                                   initargs=(writer, os.getpid()))
        pools.append(pool)
        return pool

    def submit(pool: Any, i: int) -> Any:
        return pool.submit(_worker, [m.__name__ for m in groups[i]], str(tmp), params, seed, fast)

    results: dict[int, list[_SectionOutput]] = {}
    total = sum(len(g) for g in groups)
    if progress:
        from tqdm import tqdm

        bar: Any = tqdm(total=total, desc="busctrl reproduce", unit="section")
    else:
        bar = _NoBar(total)
    try:
        started = sorted(range(len(groups)), key=lambda i: -groups[i][0].ORDER)  # the heavier analyses come later
        pool = new_pool(min(jobs, len(groups)))
        lost = _collect({submit(pool, i): i for i in started}, groups, results, reader, bar)
        pool.shutdown(wait=True)  # after a death: every worker of the broken pool is gone before a rerun
        while lost:
            bar.n = sum(len(groups[i]) for i in results)  # the groups run again count again
            bar.refresh()
            batch, lost = lost[:jobs], lost[jobs:]
            solo = {i: new_pool(1) for i in batch}
            futures = {submit(solo[i], i): i for i in batch}
            workers = {i: list((getattr(solo[i], "_processes", None) or {}).values()) for i in batch}
            died = _collect(futures, groups, results, reader, bar)
            for i in batch:
                solo[i].shutdown(wait=True)
            for i in died:
                reason = f"the worker process computing it stopped unexpectedly{_exit_description(workers[i])}"
                results[i] = [_not_computed_output(_name(m), m.TITLE, reason) for m in groups[i]]
        bar.update(bar.total - bar.n)  # progress messages still in flight
    except BaseException:
        for pool in pools:  # before the temporary folder is removed: no worker may write into it afterwards
            _stop_pool(pool)
        raise
    finally:
        bar.close()
        for pool in pools:
            pool.shutdown(wait=True, cancel_futures=True)
        reader.close()
        writer.close()
    return [o for i in sorted(results) for o in results[i]]


class _NoBar:
    """Stands for the tqdm bar without ``progress``: no tqdm at all, so no tqdm lock either."""

    def __init__(self, total: int) -> None:
        self.n, self.total = 0, total

    def update(self, n: int = 1) -> None:
        self.n += n

    def set_postfix_str(self, text: str) -> None:
        pass

    def refresh(self) -> None:
        pass

    def close(self) -> None:
        pass


def _collect(futures: dict[Any, int], groups: list[list[Any]], results: dict[int, list[_SectionOutput]],
             reader: Any, bar: Any) -> list[int]:
    """Wait for ``futures`` (future -> group index), filling ``results``; return the groups lost to a dead worker.

    Meanwhile the section names the workers send through ``reader`` advance ``bar``.
    """
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    lost = []
    pending = set(futures)
    while pending:
        done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
        while reader.poll():  # sections finished in the workers
            name = reader.recv()
            if bar.n < bar.total:
                bar.update(1)
            bar.set_postfix_str(name)
        for fut in done:
            i = futures[fut]
            exc = fut.exception()
            if isinstance(exc, BrokenProcessPool):
                lost.append(i)
            elif exc is not None and not isinstance(exc, Exception):  # KeyboardInterrupt, SystemExit: as here
                raise exc
            elif exc is not None:  # outside any section: the group's modules did not import, say
                results[i] = [_not_computed_output(_name(m), m.TITLE, _reason(exc)) for m in groups[i]]
            else:
                results[i] = fut.result()
    return sorted(lost, key=lambda i: -groups[i][0].ORDER)


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")


def _move_into_place(tmp: Path, out: Path) -> None:
    """Rename ``tmp`` to ``out``; an earlier report at ``out`` goes to ``.NAME.old-PID-START-*`` meanwhile.

    A build that dies between the two renames leaves the earlier report in ``.old-*``, which the next
    build puts back (:func:`_recover`). A SIGTERM arriving meanwhile waits until both are done, and the
    build then completes (the report is in place).
    """
    _SIGTERM_STATE["swapping"] = True
    try:
        if not out.exists() and not out.is_symlink():
            os.replace(tmp, out)
            old = None
        else:
            _check_target(out)  # re-check: it may have changed while the report was built
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-{_token()}-", dir=out.parent))
            os.rmdir(old)
            os.replace(out, old)
            try:
                os.replace(tmp, out)
            except BaseException:
                os.replace(old, out)
                raise
        with contextlib.suppress(FileNotFoundError):
            os.unlink(out / OWNER)
    finally:
        _SIGTERM_STATE["swapping"] = False
    if old is not None:
        _remove_report(old)


def _assemble(bodies: list[tuple[str, str]], ctx: ReportContext, seconds: float, timing: dict[str, float],
              not_computed: Sequence[tuple[str, str]] = ()) -> str:
    """The report's Markdown: the head, the contents, every section's body, the build times.

    ``not_computed`` lists ``(title, reason)`` of the sections that could not be computed;
    the head names them, and why, before the contents.
    """
    import busctrl

    default = ctx.params == BusParameters()
    head = [
        "# busctrl: reproduction of the paper",
        "",
        f"*{PAPER_TITLE}*, reproduced from first principles by busctrl {busctrl.__version__} "
        f"(python-control) on {_now()}.",
        "",
        f"Bus parameters: {'the paper’s (Tables 1-3)' if default else 'user-supplied (--params)'}; "
        f"random-road seed {ctx.seed}; {'FAST MODE (tests only: coarse grids)' if ctx.fast else 'full report'}; "
        f"built in {seconds:.1f} s."
        + ("" if default else " The sentences of the text describe the paper's bus; with other parameters, "
           "trust the numbers and the figures, which are computed."),
        "",
        "Frequencies: the paper's figures and Table 4 label rad/s as Hz (see *Errata and discrepancies*); "
        "here every frequency axis is in rad/s with the equivalent Hz on a secondary axis.",
        "",
    ]
    if not_computed:
        n = len(not_computed)
        head += [f"**Incomplete report: {n} of {len(bodies)} section{'s' if len(bodies) != 1 else ''} could not be "
                 f"computed** (the other sections are complete):", ""]
        head += [f"- [{title}](#{_anchor(title)}): {escape_inline(reason)}." for title, reason in not_computed]
        head += [""]
    failed = {title for title, _ in not_computed}
    head += [
        "## Contents",
        "",
    ]
    head += [f"- [{title}](#{_anchor(title)})" + (" (not computed)" if title in failed else "") for title, _ in bodies]
    parts = ["\n".join(head) + "\n"]
    for title, body in bodies:
        parts.append(f"## {title}\n\n{body.strip()}\n")
    parts.append("## Build\n\n" + ReportContext.table(
        ["section", "time [s]"], [[k, v] for k, v in timing.items()], digits=3))
    return "\n".join(parts)


def _anchor(title: str) -> str:
    import re

    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")
