"""Fast, exact time simulation of a linear system driven by a road profile.

:func:`simulate` drives any continuous-time :class:`control.StateSpace` whose inputs
include the road inputs of :func:`busctrl.build_bus` (``road_<wheel>`` [m],
``road_rate_<wheel>`` [m/s]) with a :class:`~busctrl.road.RoadProfile`, plus optional
named inputs such as seat forces, and returns a :class:`control.TimeResponseData`.

Method: the input is taken as linear between samples (first-order hold, the same
assumption as :func:`control.forced_response`), and the system is discretised exactly in
modal coordinates. With ``A = VΛV⁻¹`` and ``η = V⁻¹x``, every mode obeys

.. math::

    \\eta_{k+1} = e^{\\lambda h}\\eta_k + h\\,[\\varphi_1(\\lambda h) - \\varphi_2(\\lambda h)]\\,g_k
                + h\\,\\varphi_2(\\lambda h)\\,g_{k+1},
    \\qquad g = (V^{-1}B)\\,u,

with ``φ1(z) = (e^z − 1)/z`` and ``φ2(z) = (e^z − 1 − z)/z²`` (Taylor series for small
``|z|``). Each recurrence is a first-order IIR filter run along time by
:func:`scipy.signal.lfilter` (one call per complex-conjugate pair of modes), so there is no
Python loop over time steps. Outputs are ``y = Re(2·CV η) + D u`` over one mode of each
pair, computed block by block (16 384 samples) with single-threaded BLAS. On the 13-DOF
bus it agrees with :func:`control.forced_response` to about 2e-13 relative to each
output's peak; for 100 s at 1 kHz it was 7-11 times faster with all 45 outputs and 12-30
times faster for the nine seat outputs on a shared two-core machine (benchmark
``time_simulation``; the numbers move with machine load, because writing and copying the
output arrays is memory-bound while forced_response's per-step loop is not).

If ``A`` is defective or its eigenvectors are badly conditioned, :func:`simulate` falls
back to :func:`control.forced_response` (same result, slower). The time grid must be
uniform.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor

import control as ct
import numpy as np
import scipy.signal

from busctrl.errors import ParameterError
from busctrl.road import RoadProfile, _uniform_step

__all__ = ["modal_foh_response", "seat_statistics", "simulate"]

_MAX_EIGVEC_CONDITION = 1e8
_CHUNK = 16_384  # samples per block (cache-sized; one progress-bar step per block)
_POOL: ThreadPoolExecutor | None = None


@functools.cache
def _openblas_set_threads_local():
    """numpy's bundled OpenBLAS ``openblas_set_num_threads_local`` (thread-local), or None."""
    import ctypes
    import glob

    root = os.path.dirname(np.__file__)
    patterns = [os.path.join(root, os.pardir, "numpy.libs", "*openblas*"), os.path.join(root, ".dylibs", "*openblas*")]
    for path in (p for pattern in patterns for p in glob.glob(pattern)):
        try:
            fn = ctypes.CDLL(path).openblas_set_num_threads_local
        except (OSError, AttributeError):
            continue
        fn.restype, fn.argtypes = ctypes.c_int, [ctypes.c_int]
        return fn
    return None


@contextlib.contextmanager
def _single_threaded_blas():
    """Run this thread's BLAS calls on one thread.

    The block products here are mid-sized; OpenBLAS would spread each over all cores and, on
    a busy machine, its spinning threads make them 10x slower. Thread-local, so other threads
    are unaffected; a no-op when numpy's BLAS is not a recent OpenBLAS.
    """
    fn = _openblas_set_threads_local()
    previous = fn(1) if fn is not None else None
    try:
        yield
    finally:
        if fn is not None:
            fn(previous)


def _pool() -> ThreadPoolExecutor:
    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1)))
    return _POOL


def _phi12(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``φ1(z) = (e^z−1)/z`` and ``φ2(z) = (e^z−1−z)/z²`` accurately for complex ``z``."""
    z = np.asarray(z, dtype=complex)
    phi1 = np.empty_like(z)
    phi2 = np.empty_like(z)
    small = np.abs(z) < 0.5
    zs = z[small]
    # Taylor: φ1 = Σ z^j/(j+1)!, φ2 = Σ z^j/(j+2)!; 0.5^20/20! < 1e-24
    term1 = np.ones_like(zs)
    term2 = np.full_like(zs, 0.5)
    s1, s2 = term1.copy(), term2.copy()
    for j in range(1, 22):
        term1 = term1 * zs / (j + 1)
        term2 = term2 * zs / (j + 2)
        s1 += term1
        s2 += term2
    phi1[small], phi2[small] = s1, s2
    zl = z[~small]
    e = np.exp(zl)
    phi1[~small] = (e - 1) / zl
    phi2[~small] = (e - 1 - zl) / zl**2
    return phi1, phi2


def modal_foh_response(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, u: np.ndarray,
                       dt: float, *, x0: np.ndarray | None = None, return_states: bool = False,
                       progress: bool = False) -> tuple[np.ndarray, np.ndarray | None] | None:
    """Exact first-order-hold response of ``x' = Ax + Bu, y = Cx + Du`` by modal recurrences.

    Parameters
    ----------
    A, B, C, D : ndarray
        Real state-space matrices, shapes (n, n), (n, m), (p, n), (p, m).
    u : ndarray, shape (m, n_t)
        Input samples at ``t_k = t_0 + k·dt``, linear in between.
    dt : float
        Time step [s].
    x0 : ndarray, shape (n,), optional
        Initial state (zero by default).
    return_states : bool
        Also return the state trajectory, shape (n, n_t).
    progress : bool
        Show a tqdm progress bar over blocks of samples.

    Returns
    -------
    (y, x) : ndarray (p, n_t) and ndarray (n, n_t) or None
        ``y`` is a transposed (Fortran-ordered) view of time-major storage. Or ``None`` when
        ``A`` is not safely diagonalisable (the caller then falls back).
    """
    n = A.shape[0]
    n_t = u.shape[1]
    x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
    if n == 0:
        return D @ u, (np.zeros((0, n_t)) if return_states else None)
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    if not np.isfinite(cond) or cond > _MAX_EIGVEC_CONDITION:
        return None
    lam, V = lam.astype(complex), V.astype(complex)  # eig returns real arrays when all modes are real
    # one mode per conjugate pair (weight 2), real modes weight 1
    keep = lam.imag >= 0
    pos = lam.imag > 0
    if np.count_nonzero(pos) != np.count_nonzero(lam.imag < 0):
        return None
    weight = np.where(pos, 2.0, 1.0)[keep]
    Vinv = np.linalg.inv(V)
    lam_k = lam[keep]
    Bm = (Vinv @ B)[keep]  # (r, m)
    eta0 = (Vinv @ x0)[keep]
    CV = (C @ V)[:, keep] * weight  # (p, r)
    VV = V[:, keep] * weight
    phi1, phi2 = _phi12(lam_k * dt)
    E = np.exp(lam_k * dt)
    beta1 = dt * phi2  # weight of g_{k+1}
    beta0 = dt * (phi1 - phi2)  # weight of g_k
    # outputs stored time-major, (n_t, p): each block's product lands contiguously (no extra copy)
    y_tm = np.empty((n_t, C.shape[0]))
    cols_d = np.flatnonzero(np.any(D != 0, axis=0))  # inputs with a feedthrough (few on the bus)
    B_stack = np.vstack([Bm.real, Bm.imag])  # g = Bm u from one real product
    r = lam_k.size
    # y = [Re CV, −Im CV, D_used] @ [Re η; Im η; u_used]: one contiguous real product per block
    C_stack = np.hstack([CV.real, -CV.imag, D[:, cols_d]])
    V_stack = np.hstack([VV.real, -VV.imag])
    x = np.zeros((n, n_t)) if return_states else None
    starts = range(0, n_t, _CHUNK)
    if progress:
        from tqdm.auto import tqdm

        starts = tqdm(starts, total=math.ceil(n_t / _CHUNK), desc="simulate", unit="block", leave=False)
    eta_last = eta0.copy()  # η at the last sample of the previous block
    g_last = np.zeros(r, dtype=complex)  # g at that sample
    n_workers = _pool()._max_workers
    groups = [g for g in np.array_split(np.arange(r), min(n_workers, r)) if g.size]
    for block, start in enumerate(starts):
        stop = min(start + _CHUNK, n_t)
        ub = u[:, start:stop]
        G = B_stack @ ub
        g = np.empty((r, stop - start), dtype=complex)
        g.real, g.imag = G[:r], G[r:]
        parts = np.empty((2 * r + cols_d.size, stop - start))
        parts[2 * r:] = ub[cols_d]

        def run_group(j: int, g=g, parts=parts, first=block == 0) -> None:
            for i in groups[j]:
                if first:  # η_0 is x0's modal coordinate
                    zi = [eta_last[i] - beta1[i] * g[i, 0]]
                else:  # continue the recurrence across the block boundary
                    zi = [E[i] * eta_last[i] + beta0[i] * g_last[i]]
                eta_i, _ = scipy.signal.lfilter([beta1[i], beta0[i]], [1.0, -E[i]], g[i], zi=zi)
                eta_last[i], g_last[i] = eta_i[-1], g[i, -1]
                parts[i], parts[r + i] = eta_i.real, eta_i.imag

        # lfilter releases the GIL: independent groups of modes run on a few threads
        list(_pool().map(run_group, range(len(groups))))
        yb = y_tm[start:stop]
        np.matmul(parts.T, C_stack.T, out=yb)
        if x is not None:
            x[:, start:stop] = V_stack @ parts[:2 * r]
    return y_tm.T, x


def _input_matrix(sys: ct.StateSpace, profile: RoadProfile,
                  forces: Mapping[str, Sequence[float] | np.ndarray | float] | None) -> np.ndarray:
    labels = list(sys.input_labels)
    n_t = profile.t.size
    u = np.zeros((len(labels), n_t))
    road_names = [f"road_{w}" for w in profile.wheels] + [f"road_rate_{w}" for w in profile.wheels]
    road_rows = list(profile.displacement) + list(profile.velocity)  # views, no copy
    used = 0
    for name, row in zip(road_names, road_rows, strict=True):
        if name in labels:
            u[labels.index(name)] = row
            used += 1
    if used == 0:
        raise ParameterError(f"sys {sys.name!r} has none of the road inputs {road_names}; inputs: {labels}")
    for key, value in (forces or {}).items():
        name = key if key in labels else f"force_{key}"
        if name not in labels:
            raise ParameterError(f"forces: input {key!r} not in system {sys.name!r}; inputs: {labels}")
        if name in road_names:
            raise ParameterError(f"forces: {key!r} is a road input; it comes from the profile")
        v = np.broadcast_to(np.asarray(value, dtype=float), (n_t,)) if np.ndim(value) == 0 else np.asarray(
            value, dtype=float)
        if v.shape != (n_t,):
            raise ParameterError(f"forces[{key!r}]: expected shape ({n_t},) to match profile.t, got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise ParameterError(f"forces[{key!r}]: values must be finite [N]")
        u[labels.index(name)] = v
    return u


def simulate(
    sys: ct.StateSpace,
    profile: RoadProfile,
    *,
    outputs: Sequence[str] | None = None,
    forces: Mapping[str, Sequence[float] | np.ndarray | float] | None = None,
    x0: Sequence[float] | np.ndarray | None = None,
    return_states: bool = False,
    progress: bool = False,
) -> ct.TimeResponseData:
    """Time response of ``sys`` to a road profile under all four wheels.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system with (some of) the inputs ``road_fl..rr`` [m] and
        ``road_rate_fl..rr`` [m/s], e.g. :func:`busctrl.build_bus`. Inputs not given are 0.
    profile : RoadProfile
        From :func:`busctrl.road.synthesize`; its ``t`` is the time grid.
    outputs : sequence of str, optional
        Output names to return; all by default.
    forces : mapping of str to array_like, optional
        Other inputs by name, e.g. ``{"force_driver": f}`` or ``{"driver": f}`` [N],
        each a scalar or shape (n_t,).
    x0 : array_like, shape (n_states,), optional
        Initial state; zero (the bus at rest) by default.
    return_states : bool
        Keep the state trajectory in the result (memory ``n_states·n_t``).
    progress : bool
        tqdm progress bar over blocks of 16 384 samples (for long records).

    Returns
    -------
    control.TimeResponseData
        ``time`` (n_t,), ``outputs`` (n_outputs, n_t), ``inputs`` (n_inputs, n_t), never
        squeezed; signals by name, e.g. ``resp.outputs[resp.output_labels.index("a_driver")]``
        or ``resp.to_pandas()["a_driver"]``.

    Raises
    ------
    ParameterError
        If ``sys`` is not a continuous ``StateSpace``, has no road input, an output or force
        name is unknown, or a force has the wrong length.

    Examples
    --------
    >>> import numpy as np
    >>> from busctrl import build_bus
    >>> from busctrl.road import paper_road, synthesize
    >>> from busctrl.simulation import simulate
    >>> prof = synthesize(paper_road(), np.arange(0, 2, 1e-3), wheelbase=5.65, rng=0)
    >>> resp = simulate(build_bus(), prof, outputs=["z_driver", "a_driver"])
    >>> resp.outputs.shape
    (2, 2000)
    """
    if not isinstance(sys, ct.StateSpace) or not sys.isctime(strict=True):
        raise ParameterError(f"sys = {sys!r}: expected a continuous-time control.StateSpace")
    if not isinstance(profile, RoadProfile):
        raise ParameterError(f"profile = {profile!r}: expected a busctrl.road.RoadProfile")
    labels = list(sys.output_labels)
    if outputs is None:
        out_idx = list(range(len(labels)))
    else:
        outputs = [outputs] if isinstance(outputs, str) else list(outputs)
        missing = [o for o in outputs if o not in labels]
        if missing:
            raise ParameterError(f"outputs {missing} not in system {sys.name!r}; available: {labels}")
        out_idx = [labels.index(o) for o in outputs]
    u = _input_matrix(sys, profile, forces)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    C, D = C[out_idx], D[out_idx]
    if x0 is not None:
        x0 = np.asarray(x0, dtype=float).reshape(-1)
        if x0.shape != (A.shape[0],):
            raise ParameterError(f"x0: expected shape ({A.shape[0]},), got {x0.shape}")
    t = profile.t
    dt = _uniform_step(t)
    if dt is None:
        raise ParameterError("profile.t: the time grid must be uniform (equally spaced to 1e-9 of a step) "
                             "and have at least 2 samples")
    with _single_threaded_blas():
        result = modal_foh_response(A, B, C, D, u, dt, x0=x0, return_states=return_states, progress=progress)
    if result is None:  # defective or ill-conditioned modes: python-control's own (looping) solver
        sub = ct.ss(A, B, C, D)
        r = ct.forced_response(sub, t, u, X0=0.0 if x0 is None else x0, return_x=True)
        y = np.asarray(r.outputs).reshape(len(out_idx), t.size)
        x = np.asarray(r.states).reshape(A.shape[0], t.size) if return_states else None
    else:
        y, x = result
    return ct.TimeResponseData(
        t, y, states=x, inputs=u,
        output_labels=[labels[i] for i in out_idx],
        input_labels=list(sys.input_labels),
        state_labels=list(sys.state_labels) if x is not None else None,
        issiso=False, squeeze=False, return_x=return_states,
        title=f"Road response of {sys.name}", sysname=sys.name,
    )


def seat_statistics(response: ct.TimeResponseData, seats: Sequence[str] | None = None, *,
                    settle_s: float = 0.0) -> dict[str, dict[str, float | str | None]]:
    """Per-seat statistics of a simulated record (from ``t0 + settle_s`` on).

    Needs the outputs ``z_<seat>`` and ``a_<seat>`` (and uses ``travel_<seat>`` if present).

    Returns
    -------
    dict
        ``{seat: {"displacement_rms_m", "displacement_peak_m", "acceleration_rms_m_s2",
        "acceleration_peak_m_s2", "weighted_acceleration_rms_m_s2" (Wk), "vdv_m_s1_75" (Wk),
        "mtvv_m_s2" (Wk, 1 s), "crest_factor" (Wk), "comfort_reaction", ["travel_rms_m"]}}``.
        Peaks are of ``|signal|``; MTVV is None for a record shorter than 1 s and the crest
        factor None for a zero signal. The Wk weighting is applied to the whole record (from rest)
        before the settling time is cut off.
    """
    from busctrl.comfort import comfort_reaction, crest_factor, mtvv, vdv, weight_signal
    from busctrl.parameters import SEAT_NAMES

    seats = list(SEAT_NAMES if seats is None else seats)
    t = np.asarray(response.time)
    dt = _uniform_step(t)
    if dt is None:
        raise ParameterError("response.time: the time grid must be uniform")
    fs = 1.0 / dt
    if not (math.isfinite(settle_s) and 0 <= settle_s < t[-1] - t[0]):
        raise ParameterError(f"settle_s = {settle_s!r} s: must be >= 0 and shorter than the record")
    keep = t >= t[0] + settle_s - 1e-9 * dt
    labels = list(response.output_labels)
    y = np.asarray(response.outputs)

    def signal(name: str) -> np.ndarray:
        if name not in labels:
            raise ParameterError(f"output {name!r} not in the response; available: {labels}")
        return y[labels.index(name)]

    stats: dict[str, dict[str, float | str | None]] = {}
    for seat in seats:
        z, a = signal(f"z_{seat}"), signal(f"a_{seat}")
        aw = weight_signal(a, fs, "k")[keep]
        z, a = z[keep], a[keep]
        a_w = float(np.sqrt(np.mean(aw**2)))
        entry: dict[str, float | str | None] = {
            "displacement_rms_m": float(np.sqrt(np.mean(z**2))),
            "displacement_peak_m": float(np.max(np.abs(z))),
            "acceleration_rms_m_s2": float(np.sqrt(np.mean(a**2))),
            "acceleration_peak_m_s2": float(np.max(np.abs(a))),
            "weighted_acceleration_rms_m_s2": a_w,
            "vdv_m_s1_75": float(vdv(aw, fs, None)),
            "mtvv_m_s2": float(mtvv(aw, fs, None)) if aw.size >= round(fs) else None,
            "crest_factor": float(crest_factor(aw, fs, None)) if a_w > 0 else None,
            "comfort_reaction": comfort_reaction(a_w),
        }
        if f"travel_{seat}" in labels:
            entry["travel_rms_m"] = float(np.sqrt(np.mean(signal(f"travel_{seat}")[keep] ** 2)))
        stats[seat] = entry
    return stats
