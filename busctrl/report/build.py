"""Build the report: run every section, assemble the text, and write the folder atomically.

:func:`build_report` runs every section of :mod:`busctrl.report.sections` (or the ones
given) into a fresh temporary folder *next to* the target, writes ``report.md``, the
self-contained ``report.html``, ``numbers.json`` (every recorded number) and the marker
file (the list of every file the report wrote), and only then moves the folder into place.
The work is shared out as follows, one idea per module:

=================================  ===================================================
:mod:`busctrl.report.folder`       the folder: marker, owner, refusal of a folder that
                                   is not a report, atomic replace, recovery
:mod:`busctrl.report.run`          running sections in this process; a section that
                                   raises is kept as "not computed"
:mod:`busctrl.report.workers`      running section groups in worker processes, and
                                   surviving a worker's death
:mod:`busctrl.report.assemble`     merging the sections' numbers and figures, the
                                   report's Markdown
:mod:`busctrl.parallel`            process pools, BLAS threads, SIGTERM (all of busctrl)
=================================  ===================================================

The safety properties, all kept by :func:`build_report`:

- **A failing section costs only itself.** A section that raises (any
  :class:`Exception`, in this process or in a worker process), or whose worker process
  dies, is written in its place as one paragraph saying that it could not be computed and
  why (the exception's type and the first line of its message); its numbers and figures
  are dropped, the report's head lists it, ``numbers.json`` names it
  (``report.sections_not_computed``, and ``report.not_computed.SECTION`` with the reason),
  :attr:`ReportResult.not_computed` holds it, and every other section is written and moved
  into place as usual (``busctrl reproduce`` then exits with status 1). When a worker
  process dies, the groups of sections it took down with it are run again, each in a
  worker of its own, so that only the group whose worker dies again is lost.
- **Only an interruption aborts a build:** ``KeyboardInterrupt`` (Ctrl-C; ``busctrl
  reproduce`` exits with 130), or ``SIGTERM`` (:class:`ReportStopped`; exit status 143);
  then the temporary folder is removed and an existing report at the target is left
  untouched.
- **Never delete what it did not write.** An existing target is replaced only if it is an
  empty folder, or a busctrl report whose marker (a regular file, not a symbolic link)
  lists every file in it; a folder with any other file (notes added to a report, a forged
  marker) is refused with ``FileExistsError`` (exit status 2). Of the replaced report only
  the listed files are deleted.
- **Atomic replace, and recovery from a dead build.** A report replaces an earlier one by
  two renames (``NAME`` -> ``.NAME.old-*``, then the temporary folder -> ``NAME``). Every
  build first recovers from an earlier build that died: a ``.NAME.old-*`` left by a dead
  process is moved back to ``NAME`` if ``NAME`` is missing (else removed), and
  ``.NAME.partial-*`` folders whose owner is dead are removed.
- **Workers die with the building process** (``PR_SET_PDEATHSIG`` on Linux, and a parent
  check everywhere); ``SIGTERM`` stops a build cleanly (:class:`ReportStopped`). A worker
  process makes no named semaphore (tqdm gets a thread lock, progress goes through a
  pipe), so a killed worker leaves none behind for the resource tracker to report as
  leaked; every worker pool is shut down and joined before :func:`build_report` returns
  or raises.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import busctrl.report.sections as _sections  # looked up at each build: tests replace discover_sections
from busctrl.errors import ParameterError
from busctrl.model.parameters import BusParameters
from busctrl.parallel import stop_on_sigterm
from busctrl.report.assemble import merge, remove_unclaimed_figures, renderable, report_markdown, utc_now
from busctrl.report.context import ReportContext
from busctrl.report.folder import check_target, move_into_place, new_partial_folder, recover, write_marker
from busctrl.report.markdown import html_document
from busctrl.report.run import SectionOutput, is_importable, run_sections, section_groups, section_name
from busctrl.report.workers import default_jobs, run_in_workers

__all__ = ["ReportResult", "ReportSectionError", "ReportStopped", "build_report"]


class ReportSectionError(RuntimeError):
    """Kept for code that catches it: :func:`build_report` no longer raises it.

    A section that fails is written as "could not be computed" and listed in
    :attr:`ReportResult.not_computed`; the other sections are written as usual.
    """


class ReportStopped(KeyboardInterrupt):
    """The build was stopped by ``SIGTERM``; the worker processes and the temporary folder are gone."""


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
        ``None``: :func:`~busctrl.report.workers.default_jobs`. The report is the same
        either way (every section is deterministic given ``seed``); sections that are not
        importable modules always run in this process.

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
    start = time.perf_counter()
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed = {seed!r}: must be a whole number >= 0")
    if jobs is not None and (isinstance(jobs, bool) or int(jobs) != jobs or jobs < 0):
        raise ParameterError(f"jobs = {jobs!r}: must be a whole number >= 0 (0: no worker processes)")
    out = Path(out).absolute()
    recover(out)
    check_target(out)
    mods = list(_sections.discover_sections() if sections is None else sorted(sections, key=lambda m: m.ORDER))
    jobs = default_jobs() if jobs is None else int(jobs)
    params = BusParameters() if params is None else params
    out.parent.mkdir(parents=True, exist_ok=True)
    with stop_on_sigterm(ReportStopped):
        tmp = new_partial_folder(out)
        try:
            if jobs >= 1 and all(is_importable(m) for m in mods):
                outputs = run_in_workers(section_groups(mods), tmp, params, seed, fast, jobs, progress)
            else:
                outputs = run_sections(mods, ReportContext(tmp, params=params, seed=seed, fast=fast), progress)
            ctx = ReportContext(tmp, params=params, seed=seed, fast=fast)
            outputs = _write_report(tmp, ctx, mods, outputs, start)
            move_into_place(tmp, out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    not_computed = {o.name: o.not_computed for o in outputs if o.not_computed is not None}
    return ReportResult(out, dict(ctx.records), tuple(f.filename for f in ctx.figures),
                        time.perf_counter() - start, {o.name: o.seconds for o in outputs}, not_computed)


def _write_report(tmp: Path, ctx: ReportContext, mods: Sequence[Any], outputs: list[SectionOutput],
                  start: float) -> list[SectionOutput]:
    """Write the report's files into ``tmp`` from the sections' ``outputs``; return them as written.

    The outputs are put in report order (that of ``mods``); a section whose text cannot be
    shown, or whose numbers or figures clash with another's, becomes not computed
    (:func:`~busctrl.report.assemble.merge`); ``ctx`` receives the numbers and figures of
    the others, and the list of those not computed. Figures nobody claims are deleted, then
    ``report.md``, ``report.html``, ``numbers.json`` and the marker are written.
    """
    order = {section_name(m): i for i, m in enumerate(mods)}
    outputs = sorted(outputs, key=lambda o: order[o.name])
    outputs = merge([renderable(o, tmp) for o in outputs], ctx)
    remove_unclaimed_figures(tmp, ctx.figures, "\n".join(o.body for o in outputs))
    not_computed = {o.name: o.not_computed for o in outputs if o.not_computed is not None}
    for name, why in not_computed.items():
        ctx.record(f"report.not_computed.{name}", why)
    ctx.record("report.sections_not_computed", list(not_computed))
    markdown = report_markdown(outputs, ctx, time.perf_counter() - start)
    (tmp / "report.md").write_text(markdown, encoding="utf-8")
    (tmp / "report.html").write_text(html_document(markdown, title="busctrl: reproduction of the paper",
                                                   base_dir=tmp), encoding="utf-8")
    (tmp / "numbers.json").write_text(json.dumps(ctx.records, indent=1, allow_nan=True), encoding="utf-8")
    write_marker(tmp, seed=ctx.seed, fast=ctx.fast, written_utc=utc_now())
    return outputs
