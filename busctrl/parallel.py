"""Process pools, BLAS threads and SIGTERM: the one place busctrl sets them up.

Three jobs, each done one way:

- **BLAS threads.** :func:`single_threaded_blas` runs a block on one BLAS thread (every
  BLAS loaded: numpy's, scipy's, slycot's), through :mod:`threadpoolctl`. The limit is
  process-wide, so the context is reference-counted and thread-safe: set by the first
  thread to enter, lifted by the last to leave. :func:`limit_blas_threads` sets the limit
  for good (a worker process). The small and mid-sized matrices of this package gain
  nothing from a threaded BLAS, and on a busy machine its spinning threads make them many
  times slower.
- **Process pools.** :func:`process_pool` is a :class:`~concurrent.futures.ProcessPoolExecutor`
  of *spawned* processes by default (no fork of a process that runs threads; ``start_method="fork"``
  for a parent that safely may: the sweep), each initialised by
  :func:`init_worker`: it ignores Ctrl-C (the parent stops the pool), dies with its parent
  (:func:`die_with_parent`), runs single-threaded BLAS and makes no named semaphore (tqdm
  gets a thread lock), so that a killed worker leaves none behind for the resource tracker
  to report as leaked. :func:`kill_workers` ends a pool's workers at once,
  :func:`pool_processes` and :func:`exit_description` tell how they ended.
- **SIGTERM.** Within :func:`stop_on_sigterm`, ``SIGTERM`` raises an exception in the main
  thread (``kill`` stops a program as cleanly as Ctrl-C does), except inside
  :func:`shielded_from_sigterm`, where it does not interrupt what must complete (two renames).
  :data:`SIGTERM_EXIT_STATUS` is the exit status of a program so stopped.

This module imports nothing from busctrl but :mod:`busctrl.errors`: every layer may use it.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from threadpoolctl import ThreadpoolController
from tqdm import tqdm

from busctrl.errors import ParameterError

__all__ = ["single_threaded_blas", "limit_blas_threads", "available_cpus", "process_pool", "init_worker",
           "die_with_parent", "kill_workers", "pool_processes", "exit_description", "stop_on_sigterm",
           "shielded_from_sigterm", "SIGTERM_EXIT_STATUS"]

#: Exit status of a program stopped by ``SIGTERM`` (the shell's ``128 + 15``).
SIGTERM_EXIT_STATUS = 128 + int(signal.SIGTERM)

# ---------------------------------------------------------------- BLAS threads
_BLAS_LOCK = threading.Lock()
_BLAS_USERS = 0  # threads inside single_threaded_blas
_BLAS_LIMITS: Any = None  # the threadpoolctl limiter while any thread is inside
_CONTROLLER: tuple[int, ThreadpoolController] | None = None  # (len(sys.modules) when made, controller)


def _blas_controller() -> ThreadpoolController:
    """A :class:`threadpoolctl.ThreadpoolController` of the libraries loaded so far.

    Finding the libraries costs milliseconds, limiting them microseconds: the controller is
    kept, and made again only after a module was imported (a BLAS is loaded by importing an
    extension module: numpy, scipy.linalg, slycot). Call with ``_BLAS_LOCK`` held.
    """
    global _CONTROLLER
    n_modules = len(sys.modules)
    if _CONTROLLER is None or _CONTROLLER[0] != n_modules:
        _CONTROLLER = (n_modules, ThreadpoolController())
    return _CONTROLLER[1]


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run BLAS calls on one thread while any thread is inside this context.

    The limit (``threadpoolctl``, ``user_api="blas"``: every BLAS loaded) is process-wide,
    not per thread: it is set by the first thread to enter and the original limits are
    restored by the last to leave, so a thread leaving never lifts it while another is
    still inside (a plain nested ``threadpool_limits`` per thread would). Other threads of
    the process also run single-threaded BLAS meanwhile. Entering costs microseconds.

    Examples
    --------
    >>> import numpy as np
    >>> from busctrl.parallel import single_threaded_blas
    >>> with single_threaded_blas():
    ...     x = np.linalg.solve(np.eye(3), np.ones(3))
    >>> x.tolist()
    [1.0, 1.0, 1.0]
    """
    global _BLAS_USERS, _BLAS_LIMITS
    with _BLAS_LOCK:
        if _BLAS_USERS == 0:
            _BLAS_LIMITS = _blas_controller().limit(limits=1, user_api="blas")
        _BLAS_USERS += 1
    try:
        yield
    finally:
        with _BLAS_LOCK:
            _BLAS_USERS -= 1
            if _BLAS_USERS == 0 and _BLAS_LIMITS is not None:
                _BLAS_LIMITS.restore_original_limits()
                _BLAS_LIMITS = None


def limit_blas_threads(threads: int = 1) -> None:
    """Limit every BLAS loaded so far to ``threads`` threads, for the rest of this process.

    For a worker process (:func:`init_worker` calls it); call it again after imports that
    may load another BLAS. Elsewhere use :func:`single_threaded_blas`, which restores the
    limits afterwards.

    Parameters
    ----------
    threads : int
        Threads per BLAS library, >= 1.

    Raises
    ------
    ParameterError
        ``threads`` is not a whole number >= 1.
    """
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ParameterError(f"threads = {threads!r}: must be a whole number >= 1")
    with _BLAS_LOCK:
        _blas_controller().limit(limits=threads, user_api="blas")  # not restored: for good


# ---------------------------------------------------------------- process pools
def available_cpus() -> int:
    """The CPUs this process may run on (its affinity mask on Linux), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def process_pool(workers: int, *, initializer: Callable[..., object] | None = None,
                 initargs: tuple[Any, ...] = (), start_method: str = "spawn") -> ProcessPoolExecutor:
    """A pool of ``workers`` processes (spawned by default), each set up by :func:`init_worker`.

    Parameters
    ----------
    workers : int
        Worker processes, >= 1.
    initializer : callable, optional
        Run in each worker after :func:`init_worker`, as ``initializer(*initargs)``; like
        the arguments, it must be picklable (a module-level function).
    initargs : tuple
        Its arguments.
    start_method : {"spawn", "fork", "forkserver"}
        How the workers start (:mod:`multiprocessing`). ``"spawn"``: a fresh interpreter
        that inherits nothing of this process (not a lock another of its threads held, nor
        a signal handler such as :func:`stop_on_sigterm`'s, nor matplotlib's state); the
        report's workers need that, and each pays for importing busctrl anew (about 3 s).
        ``"fork"``: a copy of this process, started in milliseconds; only for a process
        that runs no other thread and has set no signal handler of its own (the sweep's
        batches), and only on Linux (not on Windows, unsafe on macOS).

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
        Shut it down (``shutdown(wait=True)``) before the program exits; on an error or an
        interruption, :func:`kill_workers` first.

    Raises
    ------
    ParameterError
        ``workers`` is not a whole number >= 1, or ``start_method`` is not one of this
        platform's (:func:`multiprocessing.get_all_start_methods`).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"workers = {workers!r}: must be a whole number >= 1")
    methods = multiprocessing.get_all_start_methods()
    if start_method not in methods:
        raise ParameterError(f"start_method = {start_method!r}: expected one of {', '.join(methods)}")
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(start_method),
                               initializer=init_worker, initargs=(os.getpid(), initializer, initargs))


def init_worker(parent_pid: int, initializer: Callable[..., object] | None = None,
                initargs: tuple[Any, ...] = ()) -> None:
    """Set up a worker process of :func:`process_pool`, then run ``initializer(*initargs)``.

    Ctrl-C is ignored (it reaches the whole process group: the parent stops the pool); the
    worker dies with process ``parent_pid`` (:func:`die_with_parent`); tqdm gets a thread
    lock; every BLAS runs on one thread (the workers already share the CPUs).

    A worker makes no named semaphore, so that none is left behind when it is killed: in a
    spawned process ``multiprocessing`` locks are named semaphores that only the process
    itself unlinks, at a normal exit, and the resource tracker reports those of killed
    workers as "leaked semaphore objects". tqdm makes such a lock for its bars (even
    disabled ones) unless it is given another; a worker that reports progress should write
    to a pipe (a short message is written to a pipe in one piece: no lock is needed), not to
    a ``multiprocessing.Queue``.

    Parameters
    ----------
    parent_pid : int
        The process that made the pool.
    initializer : callable, optional
        Further set-up of the caller's, run last.
    initargs : tuple
        Its arguments.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent_pid)
    tqdm.set_lock(threading.RLock())  # not tqdm's default multiprocessing lock: a named semaphore here
    import scipy.linalg  # noqa: F401  (loads scipy's BLAS, if not yet, so that the limit reaches it)

    limit_blas_threads(1)
    if initializer is not None:
        initializer(*initargs)


def die_with_parent(parent_pid: int) -> None:
    """Make this process die when process ``parent_pid`` does, even by ``kill -9``.

    On Linux the kernel sends SIGKILL when the parent exits (``prctl(PR_SET_PDEATHSIG)``);
    everywhere, a daemon thread checks every second that the parent is still this process's
    parent (and the check runs once at once, for a parent that died before this call).

    Parameters
    ----------
    parent_pid : int
        The parent's process ID.
    """
    if sys.platform.startswith("linux"):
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


def pool_processes(pool: ProcessPoolExecutor) -> list[Any]:
    """The pool's worker processes (:class:`multiprocessing.Process`) started so far."""
    return list((getattr(pool, "_processes", None) or {}).values())


def kill_workers(pool: ProcessPoolExecutor) -> None:
    """Kill the pool's worker processes now (an error or an interruption: no result of theirs is wanted).

    The pool must still be shut down (``shutdown(wait=True)``) to join them.
    """
    if hasattr(pool, "kill_workers"):  # Python >= 3.14
        with contextlib.suppress(Exception):  # e.g. already shut down
            pool.kill_workers()
        return
    for process in pool_processes(pool):
        with contextlib.suppress(Exception):
            process.kill()


def exit_description(processes: Sequence[Any]) -> str:
    """How worker processes ended, in plain words: ``" (killed by signal SIGKILL)"``, or ``""``.

    Parameters
    ----------
    processes : sequence of multiprocessing.Process
        E.g. :func:`pool_processes` of a pool whose worker died.

    Returns
    -------
    str
        The first abnormal end, with a leading space, in parentheses; empty if none.
    """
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


# ---------------------------------------------------------------- SIGTERM
_SHIELD = {"depth": 0}  # > 0: inside shielded_from_sigterm


@contextlib.contextmanager
def stop_on_sigterm(exception: Callable[[], BaseException]) -> Iterator[None]:
    """Within, ``SIGTERM`` raises ``exception()`` in the main thread.

    Only where this process may set the handler: in the main thread, and if the program
    handles ``SIGTERM`` in no way of its own (the handler is the default); elsewhere the
    block runs unchanged. The default handler is put back afterwards. Make ``exception``
    a :class:`KeyboardInterrupt` subclass, so that ``except Exception`` does not swallow it.

    Parameters
    ----------
    exception : callable
        Makes the exception to raise, e.g. an exception class.
    """
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield
        return

    def stop(signum: int, frame: Any) -> None:
        if _SHIELD["depth"] > 0:
            return  # what runs must complete (e.g. a report moved into place): the program then goes on
        raise exception()

    signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextlib.contextmanager
def shielded_from_sigterm() -> Iterator[None]:
    """Within, a ``SIGTERM`` caught by :func:`stop_on_sigterm` does not interrupt: the block completes.

    The signal is then dropped and the program goes on. Keep the block short: two renames,
    say.
    """
    _SHIELD["depth"] += 1
    try:
        yield
    finally:
        _SHIELD["depth"] -= 1
