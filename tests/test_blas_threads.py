"""Single-threaded BLAS through threadpoolctl: the limit, its restoration, and identical simulations.

The limit is :func:`busctrl.parallel.single_threaded_blas`, the one every module of busctrl uses.
"""

from __future__ import annotations

import sys
import threading
import types
from concurrent.futures import ThreadPoolExecutor

import control as ct
import numpy as np
import pytest
import scipy.linalg  # noqa: F401  (loads scipy's own OpenBLAS, which the limit must reach too)
from threadpoolctl import threadpool_info, threadpool_limits

import busctrl.analysis.simulation as simulation
from busctrl.analysis.simulation import modal_foh_response
from busctrl.errors import ParameterError
from busctrl.parallel import limit_blas_threads, single_threaded_blas


def _blas_threads() -> list[int]:
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


def test_limit_is_one_inside_and_restored_after():
    before = _blas_threads()
    assert before, "no BLAS found by threadpoolctl"
    with single_threaded_blas():
        assert _blas_threads() == [1] * len(before)
        with single_threaded_blas():  # nested
            assert _blas_threads() == [1] * len(before)
        assert _blas_threads() == [1] * len(before)
    assert _blas_threads() == before


def test_limit_holds_until_the_last_thread_leaves():
    # the limit is process-wide: a thread leaving must not lift it while another is still inside
    # (as in simulate: the calling thread enters first, the pool's threads enter and leave inside)
    before = _blas_threads()
    entered, left = threading.Event(), threading.Event()
    seen = {}

    def worker():
        with single_threaded_blas():
            seen["worker_inside"] = _blas_threads()
            entered.set()
        left.set()

    with single_threaded_blas():
        thread = threading.Thread(target=worker)
        thread.start()
        assert entered.wait(10) and left.wait(10)
        seen["after_worker_left"] = _blas_threads()
        thread.join(10)
    assert seen["worker_inside"] == [1] * len(before)
    assert seen["after_worker_left"] == [1] * len(before)
    assert _blas_threads() == before


def test_a_new_library_is_found_after_an_import(monkeypatch):
    # the controller is kept between entries (finding the libraries costs milliseconds) and made
    # again once a module was imported, which may have loaded another BLAS
    import busctrl.parallel as parallel

    with single_threaded_blas():
        first = parallel._CONTROLLER
    with single_threaded_blas():
        assert parallel._CONTROLLER is first  # nothing imported meanwhile
    monkeypatch.setitem(sys.modules, "busctrl_test_fake_module", types.ModuleType("busctrl_test_fake_module"))
    with single_threaded_blas():
        assert parallel._CONTROLLER is not first
        assert _blas_threads() == [1] * len(_blas_threads())


def test_a_permanent_limit_and_its_refusals():
    before = _blas_threads()
    saved = threadpool_limits(limits=None, user_api="blas")  # changes nothing; restores the limits of now
    try:
        limit_blas_threads(1)
        assert _blas_threads() == [1] * len(before)
        with single_threaded_blas():
            pass
        assert _blas_threads() == [1] * len(before)  # the context restores what it found: the permanent limit
    finally:
        saved.restore_original_limits()
    assert _blas_threads() == before
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ParameterError, match="threads"):
            limit_blas_threads(bad)


def _chain(n: int = 6) -> ct.StateSpace:
    """n masses in a chain on springs and dampers, the first on a tyre: 2n states, n modes."""
    rng = np.random.default_rng(0)
    m = rng.uniform(50.0, 500.0, n)
    k = rng.uniform(1e4, 2e5, n)
    c = rng.uniform(2e2, 2e3, n)
    K = np.zeros((n, n))
    Cd = np.zeros((n, n))
    for i in range(n):  # spring i joins mass i to mass i-1 (to the road for i = 0)
        K[i, i] += k[i]
        Cd[i, i] += c[i]
        if i:
            K[i - 1, i - 1] += k[i]
            Cd[i - 1, i - 1] += c[i]
            K[i, i - 1] = K[i - 1, i] = -k[i]
            Cd[i, i - 1] = Cd[i - 1, i] = -c[i]
    Minv = np.diag(1.0 / m)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ Cd]])
    B = np.zeros((2 * n, 2))
    B[n, 0], B[n, 1] = k[0] / m[0], c[0] / m[0]
    C = np.vstack([np.eye(2 * n), A[n:]])
    D = np.vstack([np.zeros((2 * n, 2)), B[n:]])
    return ct.ss(A, B, C, D, inputs=["road_fl", "road_rate_fl"], name="chain")


def _input(n_t: int, dt: float) -> np.ndarray:
    """A road height under the tyre (four sines) and its exact derivative, shape (2, n_t)."""
    t = np.arange(n_t) * dt
    u = np.zeros((2, n_t))
    for f, a, phi in zip([0.7, 1.9, 4.3, 9.1], [4e-3, 2e-3, 1e-3, 5e-4], [0.1, 1.2, 2.3, 3.4]):
        u[0] += a * np.sin(2 * np.pi * f * t + phi)
        u[1] += a * 2 * np.pi * f * np.cos(2 * np.pi * f * t + phi)
    return u


@pytest.mark.parametrize("workers", [1, 2, 4])
def test_the_thread_pool_gives_the_same_result_on_any_number_of_threads(monkeypatch, workers):
    # the modes are split into one group per pool thread, every product on single-threaded BLAS:
    # the outputs must not depend on the number of threads beyond rounding (the split changes the
    # row slices of one matrix product, hence a last-bit difference, ~3e-15 of the peak here, as
    # with the earlier thread-local OpenBLAS call)
    sys = _chain()
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    dt = 1e-3
    u = _input(40_000, dt)  # three blocks of 16 384 samples
    monkeypatch.setattr(simulation, "_POOL", ThreadPoolExecutor(max_workers=1))
    with single_threaded_blas():  # entered by the calling thread, as simulate does
        one, _ = modal_foh_response(A, B, C, D, u, dt)
    one = one.copy()
    pool = ThreadPoolExecutor(max_workers=workers)
    monkeypatch.setattr(simulation, "_POOL", pool)
    before = _blas_threads()
    with single_threaded_blas():
        many, _ = modal_foh_response(A, B, C, D, u, dt)
    pool.shutdown()
    assert _blas_threads() == before  # the limit is lifted afterwards
    peak = np.max(np.abs(one), axis=1)
    assert np.all(np.max(np.abs(many - one), axis=1) <= 1e-12 * peak)
    # and both are the first-order-hold solution of python-control's own (step-by-step) solver
    ref = ct.forced_response(sys, np.arange(u.shape[1]) * dt, u).outputs
    err = np.max(np.abs(many - ref), axis=1) / np.max(np.abs(ref), axis=1)
    assert np.all(err < 1e-9)
