"""Write a complete report folder, atomically.

:func:`build_report` runs every section of :mod:`busctrl.report.sections` (or the
ones given) into a fresh temporary folder *next to* the target, writes ``report.md``,
the self-contained ``report.html``, ``numbers.json`` (every recorded number) and the
marker file :data:`MARKER`, and only then moves the folder into place. A section that
raises aborts the whole report: the temporary folder is removed, an existing report at
the target is left untouched, and :class:`ReportSectionError` names the section.

An existing target is replaced only if it is a busctrl report (it holds
:data:`MARKER`) or an empty folder; anything else is refused with ``FileExistsError``.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import importlib.util
import json
import os
import shutil
import tempfile
import time
import types
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from busctrl.parameters import BusParameters
from busctrl.report.context import FigureRecord, ReportContext
from busctrl.report.markdown import html_document

__all__ = ["MARKER", "REPORT_FILES", "ReportResult", "ReportSectionError", "build_report", "default_jobs",
           "is_report_folder"]

#: Marker file identifying a folder written by ``busctrl reproduce``.
MARKER = ".busctrl-report"
#: Files every report folder holds besides the figures.
REPORT_FILES: tuple[str, ...] = ("report.md", "report.html", "numbers.json", MARKER)

PAPER_TITLE = ("Design of optimum vibration absorbers for a bus vehicle to suppress unwanted vibrations "
               "against harmonic and random road excitations")


class ReportSectionError(RuntimeError):
    """A report section raised; the message names the section, the cause is chained."""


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
    """

    path: Path
    records: dict[str, Any]
    figures: tuple[str, ...]
    seconds: float
    section_seconds: dict[str, float]


def is_report_folder(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a folder written by :func:`build_report` (holds :data:`MARKER`)."""
    return (Path(path) / MARKER).is_file()


def _check_target(out: Path) -> None:
    if not out.exists() and not out.is_symlink():
        return
    if not out.is_dir() or out.is_symlink():
        raise FileExistsError(f"{out}: exists and is not a folder; refusing to overwrite it")
    if not is_report_folder(out) and any(out.iterdir()):
        raise FileExistsError(f"{out}: exists and is not a busctrl report (no {MARKER} file); refusing to "
                              "overwrite it, choose another --out")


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
        Where the report is, its numbers, figures and timings.

    Raises
    ------
    FileExistsError
        ``out`` exists and is not a busctrl report (nor an empty folder).
    ReportSectionError
        A section raised; nothing is written at ``out``.
    """
    from busctrl.report.sections import discover_sections

    start = time.perf_counter()
    out = Path(out).absolute()
    _check_target(out)
    mods = list(discover_sections() if sections is None else sorted(sections, key=lambda m: m.ORDER))
    jobs = default_jobs() if jobs is None else int(jobs)
    params = BusParameters() if params is None else params
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        groups = _groups(mods)
        if jobs >= 1 and all(_importable(m) for m in mods):
            outputs = _run_parallel(groups, tmp, params, seed, fast, jobs, progress)
        else:
            outputs = _run_group(mods, ReportContext(tmp, params=params, seed=seed, fast=fast), progress)
        order = {_name(m): i for i, m in enumerate(mods)}
        outputs.sort(key=lambda o: order[o.name])
        ctx = ReportContext(tmp, params=params, seed=seed, fast=fast)
        for o in outputs:  # merge, refusing a number or a figure claimed by two sections
            for key, value in o.records.items():
                if key in ctx.records:
                    raise ReportSectionError(f"report section {o.name!r} recorded {key!r}, already recorded")
                ctx.records[key] = value
            for fig in o.figures:
                if any(f.filename == fig.filename for f in ctx.figures):
                    raise ReportSectionError(f"report section {o.name!r} saved {fig.filename!r}, already saved")
                ctx.figures.append(fig)
        timing = {o.name: o.seconds for o in outputs}
        seconds = time.perf_counter() - start
        markdown = _assemble([(o.title, o.body) for o in outputs], ctx, seconds, timing)
        (tmp / "report.md").write_text(markdown, encoding="utf-8")
        (tmp / "report.html").write_text(html_document(markdown, title="busctrl: reproduction of the paper",
                                                       base_dir=tmp), encoding="utf-8")
        (tmp / "numbers.json").write_text(json.dumps(ctx.records, indent=1, allow_nan=True), encoding="utf-8")
        (tmp / MARKER).write_text(json.dumps({"generator": "busctrl reproduce", "seed": seed, "fast": fast,
                                              "written_utc": _now()}) + "\n", encoding="utf-8")
        _move_into_place(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ReportResult(out, dict(ctx.records), tuple(f.filename for f in ctx.figures),
                        time.perf_counter() - start, timing)


@dataclass(frozen=True)
class _SectionOutput:
    name: str
    title: str
    body: str
    records: dict[str, Any]
    figures: tuple[FigureRecord, ...]
    seconds: float


def _name(mod: Any) -> str:
    return getattr(mod, "__name__", str(mod)).rsplit(".", 1)[-1]


def _importable(mod: Any) -> bool:
    return isinstance(mod, types.ModuleType) and importlib.util.find_spec(mod.__name__) is not None


def _groups(mods: list[Any]) -> list[list[Any]]:
    groups: dict[str, list[Any]] = {}
    for m in mods:
        groups.setdefault(getattr(m, "GROUP", None) or f"__{_name(m)}", []).append(m)
    return list(groups.values())


def _run_group(mods: Sequence[Any], ctx: ReportContext, progress: bool,
               notify: Any = None) -> list[_SectionOutput]:
    """Run ``mods`` in order on ``ctx``; each section's own records and figures are kept apart.

    ``notify(name)`` (optional) is called after each section, for a progress display elsewhere.
    """
    from tqdm import tqdm

    outputs = []
    with tqdm(mods, desc="busctrl reproduce", unit="section", disable=not progress) as bar:
        for mod in bar:
            name = _name(mod)
            bar.set_postfix_str(name)
            n_records, n_figures = len(ctx.records), len(ctx.figures)
            t0 = time.perf_counter()
            try:
                body = mod.build(ctx)
            except Exception as exc:
                raise ReportSectionError(f"report section {name!r} ({mod.TITLE}) failed: "
                                         f"{type(exc).__name__}: {exc}") from exc
            if not isinstance(body, str):
                raise ReportSectionError(f"report section {name!r} returned {type(body).__name__}, not str")
            records = dict(list(ctx.records.items())[n_records:])
            outputs.append(_SectionOutput(name, mod.TITLE, body, records, tuple(ctx.figures[n_figures:]),
                                          time.perf_counter() - t0))
            if notify is not None:
                notify(name)
    return outputs


def _worker(module_names: list[str], out_dir: str, params: BusParameters, seed: int,
            fast: bool) -> list[_SectionOutput]:
    """Entry point of a worker process: run one group of sections."""
    mods = [importlib.import_module(n) for n in module_names]
    queue = _WORKER_STATE.get("progress")
    return _run_group(mods, ReportContext(Path(out_dir), params=params, seed=seed, fast=fast), progress=False,
                      notify=None if queue is None else queue.put)


_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


_WORKER_STATE: dict[str, Any] = {}


def _init_worker(progress_queue: Any) -> None:
    import matplotlib

    matplotlib.use("Agg")
    _WORKER_STATE["progress"] = progress_queue


def _run_parallel(groups: list[list[Any]], tmp: Path, params: BusParameters, seed: int, fast: bool, jobs: int,
                  progress: bool) -> list[_SectionOutput]:
    import multiprocessing
    from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait

    from tqdm import tqdm

    outputs: list[_SectionOutput] = []
    started = sorted(groups, key=lambda g: -g[0].ORDER)  # later sections tend to be the heavier analyses
    # one BLAS thread per worker: the workers already share the CPUs, and a threaded BLAS on
    # small matrices is many times slower on an oversubscribed machine
    saved = {k: os.environ.get(k) for k in _THREAD_VARIABLES}
    os.environ.update(dict.fromkeys(_THREAD_VARIABLES, "1"))
    try:
        mp = multiprocessing.get_context("spawn")
        queue = mp.Queue()
        pool = ProcessPoolExecutor(max_workers=min(jobs, len(groups)), mp_context=mp, initializer=_init_worker,
                                   initargs=(queue,))
        for _ in range(min(jobs, len(groups))):  # start the workers now, while the variables are set
            pool.submit(int)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    bar = tqdm(total=sum(len(g) for g in groups), desc="busctrl reproduce", unit="section", disable=not progress)
    try:
        futures = {pool.submit(_worker, [m.__name__ for m in g], str(tmp), params, seed, fast): g for g in started}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.25, return_when=FIRST_EXCEPTION)
            while not queue.empty():  # sections finished in the workers
                bar.update(1)
                bar.set_postfix_str(queue.get())
            for fut in done:
                exc = fut.exception()
                if exc is not None:
                    if isinstance(exc, ReportSectionError):
                        raise exc
                    names = [_name(m) for m in futures[fut]]
                    raise ReportSectionError(f"report sections {names} failed in a worker process: "
                                             f"{type(exc).__name__}: {exc}") from exc
                outputs.extend(fut.result())
        bar.update(bar.total - bar.n)  # progress messages still in flight
    finally:
        bar.close()
        pool.shutdown(wait=True, cancel_futures=True)  # on an error, running groups finish first
        queue.close()
    return outputs


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")


def _move_into_place(tmp: Path, out: Path) -> None:
    if not out.exists():
        os.replace(tmp, out)
        return
    _check_target(out)  # re-check: it may have changed while the report was built
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
    os.rmdir(old)
    os.replace(out, old)
    try:
        os.replace(tmp, out)
    except BaseException:
        os.replace(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _assemble(bodies: list[tuple[str, str]], ctx: ReportContext, seconds: float, timing: dict[str, float]) -> str:
    import busctrl

    default = ctx.params == BusParameters()
    head = [
        "# busctrl: reproduction of the paper",
        "",
        f"*{PAPER_TITLE}*, reproduced from first principles by busctrl {busctrl.__version__} "
        f"(python-control) on {_now()}.",
        "",
        f"Bus parameters: {'the paper’s (Tables 1-3, per MODEL.md)' if default else 'user-supplied (--params)'}; "
        f"random-road seed {ctx.seed}; {'FAST MODE (tests only: coarse grids)' if ctx.fast else 'full report'}; "
        f"built in {seconds:.1f} s."
        + ("" if default else " The sentences of the text describe the paper's bus; with other parameters, "
           "trust the numbers and the figures, which are computed."),
        "",
        "Frequencies: the paper's figures and Table 4 label rad/s as Hz (see *Errata and discrepancies*); "
        "here every frequency axis is in rad/s with the equivalent Hz on a secondary axis.",
        "",
        "## Contents",
        "",
    ]
    head += [f"- [{title}](#{_anchor(title)})" for title, _ in bodies]
    parts = ["\n".join(head) + "\n"]
    for title, body in bodies:
        parts.append(f"## {title}\n\n{body.strip()}\n")
    parts.append("## Build\n\n" + ReportContext.table(
        ["section", "time [s]"], [[k, v] for k, v in timing.items()], digits=3))
    return "\n".join(parts)


def _anchor(title: str) -> str:
    import re

    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")
