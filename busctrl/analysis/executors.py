"""Where a sweep's batches run: this process, local worker processes, or a Dask cluster.

:func:`run_batches` calls ``fn(ctx, batch)`` for every batch and hands each result to
``done`` as it arrives (in completion order, not submission order):

- ``"serial"``: in this process, in order;
- ``"local"``: worker processes (:class:`concurrent.futures.ProcessPoolExecutor`; one
  worker, or one batch, runs in this process);
- ``"dask"``: a :class:`dask.distributed.LocalCluster` started for the run;
- ``"dask://HOST:PORT"``: a running Dask scheduler (busctrl must be installed on its
  workers).

``fn`` and ``ctx`` must pickle (a module-level function and a plain dataclass). Local
worker processes come from :func:`busctrl.parallel.process_pool` (forked on Linux): they
ignore Ctrl-C, which the parent handles (a :class:`KeyboardInterrupt` cancels the batches
not yet started and propagates), die with the parent and run single-threaded BLAS.
"""

from __future__ import annotations

import concurrent.futures as cf
import importlib.util
import sys
from collections.abc import Callable, Sequence
from typing import Any

from busctrl.errors import ParameterError
from busctrl.parallel import kill_workers, process_pool

__all__ = ["check_executor", "run_batches"]


def check_executor(executor: str, what: str = "executor") -> str:
    """Return ``executor`` if it names one of the executors and, for Dask, Dask is installed.

    Parameters
    ----------
    executor : str
        ``"serial"``, ``"local"``, ``"dask"`` or ``"dask://HOST:PORT"``.
    what : str
        The argument's name in error messages.

    Raises
    ------
    ParameterError
        For an unknown executor, a malformed address, or Dask asked for but not installed.
    """
    if executor in ("serial", "local", "dask") or (isinstance(executor, str) and executor.startswith("dask://")):
        if executor.startswith("dask") and importlib.util.find_spec("distributed") is None:
            raise ParameterError(f"{what} = {executor!r}: Dask is not installed; install the optional extra "
                                 "with: pip install 'busctrl[distributed]'")
        if executor.startswith("dask://") and not _valid_address(executor):
            raise ParameterError(f"{what} = {executor!r}: expected dask://HOST:PORT")
        return executor
    raise ParameterError(f"{what} = {executor!r}: expected local, dask, dask://HOST:PORT or serial")


def _valid_address(address: str) -> bool:
    host, _, port = address.removeprefix("dask://").rpartition(":")
    return bool(host) and port.isdigit() and 0 < int(port) < 65536


def run_batches(fn: Callable[[Any, Any], Any], ctx: Any, batches: Sequence[Any], done: Callable[[Any], None], *,
                executor: str, workers: int, timeout_s: float) -> None:
    """Call ``fn(ctx, batch)`` for every batch where ``executor`` says, passing each result to ``done``.

    Parameters
    ----------
    fn : callable
        ``fn(ctx, batch) -> result``; module-level (it is pickled for the workers).
    ctx : object
        What every batch needs (sent once to each Dask worker).
    batches : sequence
        The batches, each a picklable object.
    done : callable
        ``done(result)``, called in this process as each batch finishes.
    executor : str
        As :func:`check_executor`.
    workers : int
        Worker processes for ``"local"`` (at most one per batch) and ``"dask"``.
    timeout_s : float
        How long to wait for a ``dask://`` scheduler [s].
    """
    if executor == "serial" or (executor == "local" and (workers == 1 or len(batches) == 1)):
        for batch in batches:
            done(fn(ctx, batch))
    elif executor == "local":
        _run_local(fn, ctx, batches, done, min(workers, len(batches)))
    else:
        _run_dask(fn, ctx, batches, done, executor, workers, timeout_s)


def _run_local(fn: Callable[[Any, Any], Any], ctx: Any, batches: Sequence[Any], done: Callable[[Any], None],
               workers: int) -> None:
    # fork on Linux: a worker starts in ms, not ~3 s importing busctrl anew, and this parent sets no signal handler
    pool = process_pool(workers, start_method="fork" if sys.platform.startswith("linux") else "spawn")
    futures = [pool.submit(fn, ctx, b) for b in batches]
    try:
        for fut in cf.as_completed(futures):
            done(fut.result())
    except BaseException:  # Ctrl-C or an error: no running batch's result is wanted, stop at once
        for fut in futures:
            fut.cancel()
        kill_workers(pool)  # a batch may run for tens of seconds: waiting for it made Ctrl-C take 25-32 s
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _dask_client(executor: str, workers: int, timeout_s: float) -> tuple[Any, Any]:
    # Dask is an optional dependency (pip install 'busctrl[distributed]'): imported only when asked for
    from distributed import Client, LocalCluster

    if executor == "dask":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), cluster
    address = executor.removeprefix("dask://")
    try:
        client = Client(address, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError) as exc:
        raise ParameterError(f"--executor {executor}: no Dask scheduler answers at {address} within "
                             f"{timeout_s:g} s ({type(exc).__name__})") from None
    return client, None


def _run_dask(fn: Callable[[Any, Any], Any], ctx: Any, batches: Sequence[Any], done: Callable[[Any], None],
              executor: str, workers: int, timeout_s: float) -> None:
    # Dask is an optional dependency: imported only when asked for
    from distributed import as_completed

    client, cluster = _dask_client(executor, workers, timeout_s)
    futures: list[Any] = []
    try:
        ctx_future = client.scatter(ctx, broadcast=True)
        futures = client.map(fn, [ctx_future] * len(batches), batches, pure=False)
        for fut in as_completed(futures):
            done(fut.result())
    except BaseException:
        if futures:
            client.cancel(futures)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
