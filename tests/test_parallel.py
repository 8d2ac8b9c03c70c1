"""busctrl.parallel: the worker processes' set-up, how they ended, and SIGTERM as an exception.

(The BLAS limits are tested in test_blas_threads.py; workers dying with their parent, a
killed worker and SIGTERM during a build in test_report_safety.py.)
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
import types

import pytest
from threadpoolctl import threadpool_info

from busctrl.errors import ParameterError
from busctrl.parallel import (
    SIGTERM_EXIT_STATUS,
    available_cpus,
    exit_description,
    process_pool,
    shielded_from_sigterm,
    stop_on_sigterm,
)


class _Stopped(KeyboardInterrupt):
    pass


@pytest.mark.parametrize("start_method", ["spawn", "fork"])
def test_a_worker_runs_single_threaded_blas_and_ignores_ctrl_c(start_method):
    if start_method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {start_method} on this platform")
    pool = process_pool(1, start_method=start_method)
    try:
        info = pool.submit(threadpool_info).result(timeout=120)
        sigint = pool.submit(signal.getsignal, signal.SIGINT).result(timeout=60)
        ppid = pool.submit(os.getppid).result(timeout=60)
    finally:
        pool.shutdown(wait=True)
    blas = [lib["num_threads"] for lib in info if lib["user_api"] == "blas"]
    assert blas and blas == [1] * len(blas)
    assert sigint == signal.SIG_IGN
    assert ppid == os.getpid()


def test_a_pool_needs_a_worker():
    for bad in (0, -2, 1.0, True):
        with pytest.raises(ParameterError, match="workers"):
            process_pool(bad)
    with pytest.raises(ParameterError, match="start_method"):
        process_pool(1, start_method="thread")
    assert available_cpus() >= 1


def test_exit_description_names_the_signal_or_the_status():
    def procs(*codes):
        return [types.SimpleNamespace(exitcode=c) for c in codes]

    assert exit_description(procs(None, 0)) == ""
    assert exit_description(procs(0, -9)) == " (killed by signal SIGKILL)"
    assert exit_description(procs(3)) == " (exit status 3)"
    assert exit_description(procs(-200)) == " (killed by signal 200)"


@pytest.mark.skipif(signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL, reason="SIGTERM handled by the runner")
def test_sigterm_raises_but_not_in_a_shielded_block():
    with stop_on_sigterm(_Stopped):
        assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL  # else the signal below would end pytest
        with shielded_from_sigterm():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)  # the handler has run (in this, the main thread) and let the block go on
        with pytest.raises(_Stopped):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    assert SIGTERM_EXIT_STATUS == 128 + signal.SIGTERM
