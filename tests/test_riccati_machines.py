"""Riccati solutions that do not depend on the machine's rounding.

Another machine (another BLAS kernel, thread count or library build) rounds the same
operations differently. On the bus's hardest equations that alone decided whether
scipy's balanced solver returned a residual of 4e-9 or raised "Reordering of (A, B)
failed", and SLICOT left residuals from 2e-6 to 5e-2. These tests change the rounding on
purpose, in ways that leave the mathematical problem the same:

- a permutation of the states (exact in floating point: every solver then works on the
  same numbers in another order);
- an orthogonal change of coordinates close to the identity, ``U = expm(θ K)`` with ``K``
  a random skew-symmetric matrix of unit norm and ``θ = 1e-6``: every entry of every matrix
  changes in its last ~30 bits, so no rounding of the original is repeated, while states of
  very different scales (metres, m/s, Padé states; the Kalman covariance's diagonal spans
  1e-17 to 67) are not mixed beyond what double precision can represent. A large random
  rotation does mix them, and then no method can recover the covariance's small entries
  from the rotated data (measured: residuals stall at 1e-8 to 1e-7);
- every solver start on its own (scipy balanced, unbalanced, SLICOT, Newton from the zero
  gain), each refined by Newton's method.

Each variant must reach the relative residual :data:`RESIDUAL_TOL` (1e-8) with a stable
closed loop, and the gains mapped back to the original coordinates must agree to 1e-6
(measured spread: at most 3e-8).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from _road_plant import road_plant

import busctrl.controllers.lqg as lqg_module
import busctrl.controllers.lqr as lqr_module
from busctrl.analysis.covariance import road_driven_system
from busctrl.controllers import riccati
from busctrl.controllers.devices import seat_port_bus
from busctrl.controllers.lqg import lqg_design
from busctrl.controllers.lqr import LQRWeights, lqr_design
from busctrl.controllers.riccati import RESIDUAL_TOL, riccati_residual, solve_riccati
from busctrl.model.vehicle_io import example_vehicle
from busctrl.road.profiles import paper_road

GAIN_RTOL = 1e-6  # the bound; the measured spread over all variants is 3e-8


def _capture(monkeypatch, run) -> list[dict]:
    """The Riccati equations ``run()`` poses, with the name of each design and its solution."""
    seen: list[dict] = []

    def recording(A, B, Q, R, S=None, *, discrete=False, what="", tol=RESIDUAL_TOL):
        sol = solve_riccati(A, B, Q, R, S, discrete=discrete, what=what, tol=tol)
        seen.append(dict(A=np.array(A, float), B=np.array(B, float), Q=np.array(Q, float), R=np.array(R, float),
                         S=np.zeros(np.shape(B)) if S is None else np.array(S, float), discrete=discrete, what=what,
                         solution=sol))
        return sol

    def recording_kalman(A, G, C, W, V, *, discrete=False, what="Kalman filter", tol=RESIDUAL_TOL):
        A, G, C = (np.asarray(m, float) for m in (A, G, C))
        sol = recording(A.T, C.T, G @ np.asarray(W, float) @ G.T, V, discrete=discrete, what=what, tol=tol)
        return sol.gain.T, sol

    monkeypatch.setattr(lqr_module, "solve_riccati", recording)
    monkeypatch.setattr(lqg_module, "kalman_gain", recording_kalman)
    run()
    monkeypatch.undo()
    return seen


@pytest.fixture(scope="module")
def paper_plant():
    return road_plant()


@pytest.fixture(scope="module")
def hard_cases(paper_plant):
    """The paper bus's hard equations: LQG with sensors on one, two and every seat (regulator,
    discrete and continuous filter)."""
    mp = pytest.MonkeyPatch()
    cases = {}
    for label, seats, sensors in (("one seat", "p1", None), ("two seats", "p1", ["p1", "p2"]),
                                  ("every seat", ["driver", "p1", "p2"], None)):
        for eq in _capture(mp, lambda s=seats, x=sensors: lqg_design(paper_plant, seats=s, sensor_seats=x)):
            cases[f"{eq['what']}, sensors on {label}"] = eq
    return cases


@pytest.fixture(scope="module")
def coach_lqr():
    """The 3-axle coach's LQR (662 states): its equation and the solution the design used."""
    coach = example_vehicle("coach-3axle")
    plant = road_driven_system(seat_port_bus(coach), paper_road(), vehicle=coach)
    (eq,) = _capture(pytest.MonkeyPatch(), lambda: lqr_design(plant, seats=coach.seat_names[-1]))
    return eq


def _variants(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    M = rng.standard_normal((n, n))
    skew = (M - M.T) / np.linalg.norm(M - M.T, 2)
    return {"permuted states": np.eye(n)[rng.permutation(n)],
            "rotated states": scipy.linalg.expm(1e-6 * skew)}


def _solve_in(eq: dict, T: np.ndarray):
    """Solve in the coordinates ``x = T x̃`` (``T`` orthogonal); the gain mapped back to ``x``."""
    sol = solve_riccati(T.T @ eq["A"] @ T, T.T @ eq["B"], T.T @ eq["Q"] @ T, eq["R"], T.T @ eq["S"],
                        discrete=eq["discrete"], what=eq["what"])
    return sol, sol.gain @ T.T


def _assert_checked(sol, eq: dict, T: np.ndarray) -> None:
    assert sol.residual <= RESIDUAL_TOL
    # The residual again, in the original coordinates, from the mapped-back solution.
    X = T @ sol.X @ T.T
    assert riccati_residual(eq["A"], eq["B"], eq["Q"], eq["R"], X, eq["S"], discrete=eq["discrete"]) <= RESIDUAL_TOL
    poles = sol.poles
    assert (np.max(np.abs(poles)) < 1) if eq["discrete"] else (np.max(poles.real) < 0)


def test_the_hard_cases_are_all_there(hard_cases):
    whats = {name.split(",")[0] for name in hard_cases}
    assert whats == {"LQR", "discrete Kalman filter", "continuous Kalman filter"}
    assert len(hard_cases) == 9
    # Sizes: ~90-state road-driven plants with ‖A‖_F ≈ 8e6, the stiffness that made them hard.
    assert all(eq["A"].shape[0] > 70 for eq in hard_cases.values())
    assert min(np.linalg.norm(eq["A"]) for eq in hard_cases.values() if not eq["discrete"]) > 1e6


def test_same_gain_after_permutations_and_rotations(hard_cases):
    for name, eq in hard_cases.items():
        n = eq["A"].shape[0]
        base, K0 = eq["solution"], eq["solution"].gain
        _assert_checked(base, eq, np.eye(n))
        for how, T in _variants(n, seed=0).items():
            sol, K = _solve_in(eq, T)
            _assert_checked(sol, eq, T)
            err = np.linalg.norm(K - K0) / np.linalg.norm(K0)
            assert err <= GAIN_RTOL, f"{name}, {how}: gain differs by {err:.1e}"


def test_coach_lqr_same_gain_after_a_permutation(coach_lqr):
    # 662 states: one permuted solve (about 15 s on 2 cores) besides the design's own.
    eq, n = coach_lqr, coach_lqr["A"].shape[0]
    _assert_checked(eq["solution"], eq, np.eye(n))
    T = _variants(n, seed=4)["permuted states"]
    sol, K = _solve_in(eq, T)
    _assert_checked(sol, eq, T)
    K0 = eq["solution"].gain
    assert np.linalg.norm(K - K0) <= GAIN_RTOL * np.linalg.norm(K0)


def test_every_solver_start_reaches_the_same_gain(hard_cases, monkeypatch):
    for name, eq in hard_cases.items():
        n = eq["A"].shape[0]
        K0 = eq["solution"].gain
        for start in riccati._SOLVERS:
            monkeypatch.setattr(riccati, "_SOLVERS", (start,))
            try:
                sol, K = _solve_in(eq, np.eye(n))
            except riccati.ParameterError as exc:
                # scipy's and SLICOT's own solvers may fail outright on some kernels; the
                # zero-gain start (every plant here is open-loop stable) must not.
                assert start[0] != "newton-from-zero", f"{name}: {exc}"
                continue
            finally:
                monkeypatch.undo()
            _assert_checked(sol, eq, np.eye(n))
            assert sol.method == start[0]
            err = np.linalg.norm(K - K0) / np.linalg.norm(K0)
            assert err <= GAIN_RTOL, f"{name}, start {start[0]}: gain differs by {err:.1e}"


def test_lqr_with_a_cross_term_is_refined(paper_plant):
    # Acceleration weights give the cost a cross term N = Cᵀ W D (the force feeds the seat
    # acceleration through D); the solution must hold in permuted and rotated coordinates too.
    design = lqr_design(paper_plant, seats="p1", weights=LQRWeights(acceleration=1.0))
    assert np.any(design.N != 0)
    B = np.asarray(paper_plant.B)[:, [list(paper_plant.input_labels).index("force_p1")]]
    eq = dict(A=np.asarray(paper_plant.A, float), B=B, Q=design.Q, R=design.R, S=design.N, discrete=False, what="LQR")
    n = eq["A"].shape[0]
    for T in (np.eye(n), *_variants(n, 3).values()):
        sol, K = _solve_in(eq, T)
        _assert_checked(sol, eq, T)
        assert np.linalg.norm(K - design.gain) <= GAIN_RTOL * np.linalg.norm(design.gain)


def test_newton_refines_a_poor_start_and_stops_at_round_off():
    # A random stable 8-state LQR: a start 1 % off (stabilising) is refined to round-off;
    # Newton's method converges quadratically, so a handful of steps suffice.
    rng = np.random.default_rng(11)
    A = rng.standard_normal((8, 8)) - 4 * np.eye(8)
    B = rng.standard_normal((8, 2))
    Q, R = np.eye(8), np.eye(2)
    exact = scipy.linalg.solve_continuous_are(A, B, Q, R)
    assert riccati_residual(A, B, Q, R, 1.01 * exact) > 1e-3
    mp = pytest.MonkeyPatch()
    mp.setattr(riccati, "_SOLVERS", (("sloppy", lambda A, B, Q, R, S, discrete: 1.01 * exact),))
    try:
        sol = solve_riccati(A, B, Q, R)
    finally:
        mp.undo()
    assert sol.method == "sloppy" and 1 <= sol.newton_steps <= 8
    assert sol.residual < 1e-14  # round-off of an 8-state, unit-scaled problem
    np.testing.assert_allclose(sol.X, exact, rtol=1e-12, atol=1e-12 * np.abs(exact).max())


def test_a_non_stabilising_start_is_not_refined_and_failure_names_it(monkeypatch):
    # An unstable plant: the anti-stabilising solution of the same equation (the negative
    # root of the scalar ARE) is rejected, and with no other solver the error says why.
    a, b, q, r = 1.0, 1.0, 3.0, 1.0
    anti = r * (a - np.sqrt(a * a + b * b * q / r)) / b ** 2  # −1: a root, but A − BK = 3 > 0
    monkeypatch.setattr(riccati, "_SOLVERS", (("anti", lambda *args: np.array([[anti]])),
                                               ("newton-from-zero", riccati._open_loop)))
    with pytest.raises(riccati.ParameterError, match=r"LQR: no Riccati solver .*anti: relative residual "
                                                     r"0\.0e\+00 after 0 Newton steps, not stabilising; "
                                                     r"newton-from-zero: failed \(ValueError: A is not stable"):
        solve_riccati([[a]], [[b]], [[q]], [[r]], what="LQR")
