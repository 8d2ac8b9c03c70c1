"""Run the report's section groups in worker processes, and survive a worker's death.

:func:`run_in_workers` runs each group of sections (:func:`busctrl.report.run.section_groups`)
in a pool of spawned worker processes (:func:`busctrl.parallel.process_pool`: each ignores
Ctrl-C, dies with the building process, runs single-threaded BLAS and makes no named
semaphore). The workers report each finished section through a pipe, which advances the
progress bar here. A group whose worker raised outside a section is written as not
computed; a worker that dies breaks its pool, and every group not finished yet is run
again, each in a single-worker pool of its own, so that only the group whose worker dies
again is lost. On any ``BaseException`` (Ctrl-C, SIGTERM) the workers are killed at once;
every pool is shut down and joined, and the pipe closed, before :func:`run_in_workers`
returns or raises.
"""

from __future__ import annotations

import importlib
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import matplotlib
from tqdm import tqdm

from busctrl.model.parameters import BusParameters
from busctrl.parallel import (
    available_cpus,
    exit_description,
    kill_workers,
    limit_blas_threads,
    pool_processes,
    process_pool,
)
from busctrl.report.context import ReportContext
from busctrl.report.run import SectionOutput, not_computed_output, reason, run_sections, section_name

__all__ = ["default_jobs", "run_in_workers"]


def default_jobs() -> int:
    """Worker processes used by default: the CPUs available to this process, at most 4."""
    return min(4, available_cpus())


def run_in_workers(groups: list[list[Any]], folder: Path, params: BusParameters, seed: int, fast: bool, jobs: int,
                   progress: bool) -> list[SectionOutput]:
    """Run the groups in ``jobs`` spawned worker processes; return every section's output.

    Parameters
    ----------
    groups : list of list of modules
        The sections by group, each an importable module; a group runs in order in one
        worker, on one :class:`~busctrl.report.context.ReportContext`. Groups are started
        latest ``ORDER`` first (the heavier analyses come later in the report).
    folder : pathlib.Path
        The temporary report folder the sections write their figures to.
    params : BusParameters
        The bus.
    seed : int
        The random roads' seed.
    fast : bool
        Coarse grids (tests).
    jobs : int
        Worker processes, >= 1.
    progress : bool
        Show a tqdm bar over the sections.

    Returns
    -------
    list of SectionOutput
        Every section's output, by group (in the order of ``groups``), in order within one.
    """
    reader, writer = multiprocessing.Pipe(duplex=False)
    pools: list[ProcessPoolExecutor] = []

    def new_pool(workers: int) -> ProcessPoolExecutor:
        pools.append(process_pool(workers, initializer=_init_report_worker, initargs=(writer,)))
        return pools[-1]

    def submit(pool: ProcessPoolExecutor, i: int) -> Future:
        return pool.submit(_worker, [m.__name__ for m in groups[i]], str(folder), params, seed, fast)

    results: dict[int, list[SectionOutput]] = {}
    total = sum(len(g) for g in groups)
    bar: Any = tqdm(total=total, desc="busctrl reproduce", unit="section") if progress else _NoBar(total)
    try:
        started = sorted(range(len(groups)), key=lambda i: -groups[i][0].ORDER)  # the heavier analyses come later
        pool = new_pool(min(jobs, len(groups)))
        lost = _collect({submit(pool, i): i for i in started}, groups, results, reader, bar)
        pool.shutdown(wait=True)  # after a death: every worker of the broken pool is gone before a rerun
        _rerun_lost(lost, groups, results, jobs, new_pool, submit, reader, bar)
        bar.update(bar.total - bar.n)  # progress messages still in flight
    except BaseException:
        for pool in pools:  # before the temporary folder is removed: no worker may write into it afterwards
            kill_workers(pool)
        raise
    finally:
        bar.close()
        for pool in pools:
            pool.shutdown(wait=True, cancel_futures=True)
        reader.close()
        writer.close()
    return [o for i in sorted(results) for o in results[i]]


def _rerun_lost(lost: list[int], groups: list[list[Any]], results: dict[int, list[SectionOutput]], jobs: int,
                new_pool: Callable[[int], ProcessPoolExecutor], submit: Callable[[ProcessPoolExecutor, int], Future],
                reader: Any, bar: Any) -> None:
    """Run each group a dead worker took down again, in a worker of its own (``jobs`` at a time).

    A group whose own worker dies again is written as not computed, saying how it died.
    """
    while lost:
        bar.n = sum(len(groups[i]) for i in results)  # the groups run again count again
        bar.refresh()
        batch, lost = lost[:jobs], lost[jobs:]
        solo = {i: new_pool(1) for i in batch}
        futures = {submit(solo[i], i): i for i in batch}
        workers = {i: pool_processes(solo[i]) for i in batch}
        died = _collect(futures, groups, results, reader, bar)
        for i in batch:
            solo[i].shutdown(wait=True)
        for i in died:
            why = f"the worker process computing it stopped unexpectedly{exit_description(workers[i])}"
            results[i] = [not_computed_output(section_name(m), m.TITLE, why) for m in groups[i]]


def _collect(futures: dict[Future, int], groups: list[list[Any]], results: dict[int, list[SectionOutput]],
             reader: Any, bar: Any) -> list[int]:
    """Wait for ``futures`` (future -> group index), filling ``results``; return the groups lost to a dead worker.

    Meanwhile the section names the workers send through ``reader`` advance ``bar``.
    """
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
                results[i] = [not_computed_output(section_name(m), m.TITLE, reason(exc)) for m in groups[i]]
            else:
                results[i] = fut.result()
    return sorted(lost, key=lambda i: -groups[i][0].ORDER)


class _NoBar:
    """Stands for the tqdm bar without ``progress``: no tqdm bar at all, so no tqdm lock either."""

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


# ---------------------------------------------------------------- in the worker processes
#: The worker's end of the progress pipe (set by :func:`_init_report_worker`).
_WORKER_STATE: dict[str, Any] = {}


def _init_report_worker(progress: Any) -> None:
    """Initialise a report worker (after :func:`busctrl.parallel.init_worker`).

    ``progress`` is the write end of the pipe of section names: a pipe, not a
    ``multiprocessing.Queue``, whose semaphores would be left behind by a killed worker
    (and the parent's queue kept them as long as the traceback of a failed build).
    """
    matplotlib.use("Agg")
    _WORKER_STATE["progress"] = progress


def _worker(module_names: Sequence[str], out_dir: str, params: BusParameters, seed: int,
            fast: bool) -> list[SectionOutput]:
    """Entry point of a worker process: run one group of sections."""
    mods = [importlib.import_module(n) for n in module_names]
    limit_blas_threads(1)  # again: the sections' imports may have loaded another BLAS
    channel = _WORKER_STATE.get("progress")
    notify: Callable[[str], object] | None = None if channel is None else channel.send
    return run_sections(mods, ReportContext(Path(out_dir), params=params, seed=seed, fast=fast), progress=False,
                        notify=notify)
