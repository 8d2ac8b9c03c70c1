"""Every strategy scored on one reference plant, between the samples too, checked by independent paths.

The independent paths are the tests' own: a fine-step (0.05 ms) propagation of the covariance of
the periodic loop (the controller's own recursion, written here, on a plant with Padé delays of
order 48), a fine-step stochastic simulation of a small loop, and the covariance integral with
the exact delay ``e^{−jωτ}``.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from busctrl.analysis.comfort import wk_filter
from busctrl.analysis.covariance import road_driven_system
from busctrl.controllers import compare_strategies, equip
from busctrl.controllers.devices import as_seat_device, seat_port_bus
from busctrl.controllers.discretization import discrete_noise_covariance, hold_discretization
from busctrl.controllers.intersample import SampledController, sampled_loop_covariance
from busctrl.controllers.lqg import lqg_design
from busctrl.controllers.lqr import lqr_design
from busctrl.controllers.plants import _reported
from busctrl.controllers.reference import lqg_controller, lqr_controller, sampled_controller_metrics
from busctrl.controllers.sampled import sampled_covariance_metrics
from busctrl.controllers.state_feedback import _front_wheels, _road_observer
from busctrl.model.vehicle_io import paper_bus
from busctrl.road.profiles import paper_road
from busctrl.road.shaping import road_shaping_filter

AW = "weighted_acceleration_rms_m_s2"
DT = 2e-3          # the 2 ms device of the issue
FINE = 40          # 0.05 ms fine step
V = paper_bus()
ROAD = paper_road()


def _plant(order: int | None, seats=("p1",)) -> ct.StateSpace:
    return road_driven_system(_reported(seat_port_bus(V), list(seats), V), ROAD, vehicle=V, pade_order=order)


def _io(sys: ct.StateSpace, outputs, inputs):
    o, i = list(sys.output_labels), list(sys.input_labels)
    return [o.index(x) for x in outputs], [i.index(x) for x in inputs]


def _fine_periodic_rms(A, Bw, Bu, Cy, Dy, sample, n_ctrl, dt=DT, M=FINE, noise=None, instants=False):
    """RMS of ``y = Cy x + Dy u`` averaged over the period, by fine-step covariance propagation.

    ``sample(n)`` returns the (N × N) map of the state ``s = [x, c, u]`` (``c`` the controller's
    ``n_ctrl`` states) at a sample instant, and the map of the sensor noise (or None). Between
    samples ``x`` evolves exactly over M steps of ``dt/M`` with ``u`` held; the average is over
    the midpoints of the fine steps (the midpoint rule, error O((dt/M)²)).
    """
    n, nu = A.shape[0], Bu.shape[1]
    N = n + n_ctrl + nu
    h = dt / M

    def step(tau):
        Fh, Qh = discrete_noise_covariance(A, Bw, tau)
        _, Gh, _, _ = hold_discretization(A, tau, zoh=Bu)
        P = np.eye(N)
        P[:n, :n], P[:n, n + n_ctrl:] = Fh, Gh
        Q = np.zeros((N, N))
        Q[:n, :n] = Qh
        return P, Q

    Ph, Qh = step(h)
    Ph2, Qh2 = step(h / 2)
    T, Gn = sample(N)
    Per, Qper = np.eye(N), np.zeros((N, N))
    for _ in range(M):  # one period from just after a sample to just before the next
        Per, Qper = Ph @ Per, Ph @ Qper @ Ph.T + Qh
    Qs = Qper if Gn is None else Qper + Per @ Gn @ noise @ Gn.T @ Per.T
    X = ct.dlyap(Per @ T, (Qs + Qs.T) / 2)   # just before a sample
    P = T @ X @ T.T + (0 if Gn is None else Gn @ noise @ Gn.T)
    Cs = np.hstack([Cy, np.zeros((Cy.shape[0], n_ctrl)), Dy])
    if instants:  # at the sample instants only (the new force applied)
        return np.sqrt(np.diag(Cs @ P @ Cs.T))
    P = Ph2 @ P @ Ph2.T + Qh2
    acc = np.zeros((Cy.shape[0],) * 2)
    for _ in range(M):
        acc += Cs @ P @ Cs.T / M
        P = Ph @ P @ Ph.T + Qh
    return np.sqrt(np.diag(acc))


def _filtered_skyhook(dt: float) -> ct.StateSpace:
    lp = ct.ss([[-1 / 0.01]], [[1 / 0.01]], [[-1500.0]], [[0.0]], inputs=["v_p1"], outputs=["force_p1"])
    return ct.sample_system(lp, dt, method="zoh")


def test_intersample_covariance_equals_fine_step_propagation():
    # A 2 ms discrete filtered skyhook on the full bus: the lifted covariance (Gauss nodes) and the
    # test's own 0.05 ms propagation of the periodic loop agree; midpoint rule error (1/40)² ~ 6e-4
    # of the variance's variation over the period, so 2e-4 relative on the RMS. (The delay's Padé
    # order does not matter to this check: a low one keeps it fast.)
    plant = _plant(8)
    dev, _ = as_seat_device(_filtered_skyhook(DT), V)
    m, _ = sampled_covariance_metrics(plant, {"p1": dev}, ["p1"], DT, band_hz=None)
    A, B, C, D = (np.asarray(x) for x in (plant.A, plant.B, plant.C, plant.D))
    (iv, iaw, ia), (w1, w2, iu) = _io(plant, ["v_p1", "aw_p1", "a_p1"], ["noise_left", "noise_right", "force_p1"])
    sysd = dev.system
    a, b, c = float(sysd.A[0, 0]), float(sysd.B[0, 0]), float(sysd.C[0, 0])
    n = A.shape[0]

    def sample(N):
        T = np.zeros((N, N))
        T[:n, :n] = np.eye(n)
        meas = np.zeros(N)
        meas[:n], meas[N - 1] = C[iv], D[iv, iu]
        T[n] = b * meas
        T[n, n] += a
        T[N - 1, n] = c       # force from the state before its update
        return T, None

    rms = _fine_periodic_rms(A, B[:, [w1, w2]], B[:, [iu]], C[[iaw, ia]], D[np.ix_([iaw, ia], [iu])], sample, 1)
    assert m["p1"][AW] == pytest.approx(rms[0], rel=2e-4)
    assert m["p1"]["acceleration_rms_m_s2"] == pytest.approx(rms[1], rel=2e-4)
    # and differs from the value at the sample instants (what was reported before): the check has teeth
    at_instants = _fine_periodic_rms(A, B[:, [w1, w2]], B[:, [iu]], C[[ia]], D[np.ix_([ia], [iu])], sample, 1,
                                     instants=True)
    assert abs(at_instants[0] / m["p1"]["acceleration_rms_m_s2"] - 1) > 0.01


def test_intersample_covariance_equals_fine_step_simulation():
    # A 1-DOF seat on white-noise base acceleration with a 2 ms sampled damper, simulated at 0.05 ms
    # (the same loop, 400 records of 10 s): the lifted covariance lies within 4 standard errors of
    # the records' mean square (standard error from the records' spread).
    m_s, k_s, c_sky = 80.0, 8e3, 1200.0
    A = np.array([[0.0, 1.0], [-k_s / m_s, 0.0]])
    Bw, Bu = np.array([[0.0], [1.0]]), np.array([[0.0], [1.0 / m_s]])
    C, D = np.array([[-k_s / m_s, 0.0]]), np.array([[1.0 / m_s]])           # acceleration of the mass
    ctrl = SampledController(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[-c_sky]]),
                             np.array([[0.0, 1.0]]), np.zeros((1, 1)))
    Y, _ = sampled_loop_covariance(A, Bw, Bu, C, D, ctrl, DT)
    h = DT / FINE
    F, Q = discrete_noise_covariance(A, Bw, h)
    _, G, _, _ = hold_discretization(A, h, zoh=Bu)
    rng = np.random.default_rng(7)
    n_rec, n_per = 400, round(10.0 / DT)
    L = np.linalg.cholesky(Q + 1e-30 * np.eye(2))
    x, u = np.zeros((2, n_rec)), np.zeros((1, n_rec))
    ms = np.zeros(n_rec)
    for k in range(n_per):
        u = -c_sky * x[1:2]
        for _ in range(FINE):
            x_mid = x  # the midpoint value is approximated by the left end's next half step below
            x = F @ x + G @ u + L @ rng.standard_normal((2, n_rec))
            a = C @ (0.5 * (x_mid + x)) + D @ u
            if k >= n_per // 10:
                ms += a[0] ** 2
    ms /= (n_per - n_per // 10) * FINE
    se = np.std(ms, ddof=1) / np.sqrt(n_rec)
    assert abs(np.mean(ms) - Y[0, 0]) < 4 * se + 2e-3 * Y[0, 0]  # + the averaging of the two ends (O(h²))


def _exact_delay_aw(system: ct.StateSpace, seat: str, n_freq: int = 6000) -> float:
    # The test's own covariance integral with the exact rear delay: per side the front road from the
    # shaping filter, the rear road e^{−jωτ} times it; Wk applied in the frequency domain.
    lo, hi = ROAD.band_hz
    w = 2 * np.pi * np.geomspace(lo, hi, n_freq)
    shaping = road_shaping_filter(ROAD)
    s_road = np.asarray(ct.frequency_response(shaping[0, 0], w).complex).ravel()
    wk = np.asarray(ct.frequency_response(ct.tf2ss(wk_filter()), w).complex).ravel()
    delays = V.wheel_delays(ROAD.speed)
    total = np.zeros_like(w)
    for side in ("left", "right"):
        acc = np.zeros_like(w, dtype=complex)
        for wh in (x for x in V.wheels if x.side == side):
            g = (np.asarray(ct.frequency_response(system[f"a_{seat}", f"road_{wh.name}"], w).complex).ravel()
                 + 1j * w * np.asarray(ct.frequency_response(system[f"a_{seat}", f"road_rate_{wh.name}"],
                                                             w).complex).ravel())
            acc += g * np.exp(-1j * w * delays[wh.name])
        total += np.abs(acc * s_road * wk) ** 2
    # the same integral with the shaping filter alone, as road_driven_system normalises it
    return float(np.sqrt(np.trapezoid(total * w, np.log(w)) / np.pi))  # dω = ω d(log ω)


def test_continuous_device_score_equals_exact_delay_integral():
    # A continuous device (a filtered skyhook) joined by the test's own control.interconnect; its
    # busctrl score against the exact-delay covariance integral (6000 log-spaced frequencies,
    # trapezoidal: well below 0.1 % on this smooth integrand); within 0.5 % (the tolerance).
    lp = ct.ss([[-100.0]], [[100.0]], [[-1500.0]], [[0.0]], inputs=["v_p1"], outputs=["force_p1"], name="sky")
    bus = seat_port_bus(V)
    bus = ct.ss(bus.A, bus.B, bus.C, bus.D, inputs=bus.input_labels, outputs=bus.output_labels, name="bus")
    road_in = [u for u in bus.input_labels if u.startswith("road")]
    loop = ct.interconnect([bus, lp], connections=[["sky.v_p1", "bus.v_p1"], ["bus.force_p1", "sky.force_p1"]],
                           inplist=[f"bus.{u}" for u in road_in], inputs=road_in, outlist=["bus.a_p1"],
                           outputs=["a_p1"], check_unused=False)
    ref_passive = _exact_delay_aw(bus, "p1")
    comp = compare_strategies(["p1"], strategies={"passive": "passive", "sky": lp}, seeds=(1,), duration_s=5.0)
    # the integral's normalisation is the test's: calibrate it on the passive bus, then compare the ratio
    ratio_busctrl = comp.results["sky"].covariance["p1"][AW] / comp.results["passive"].covariance["p1"][AW]
    assert ratio_busctrl == pytest.approx(_exact_delay_aw(loop, "p1") / ref_passive, rel=5e-3)
    d = comp.results["sky"].details
    assert d["reference_pade_order"] == 36 and abs(d["pade_error_vs_exact_delay_percent"]["p1"]) < 0.05
    # the tidy table holds the same numbers: one headline a_w per strategy, the covariance's
    frame = comp.to_frame()
    assert list(frame.columns[:5]) == ["strategy", "seat", "metric", "value", "method"]
    head = frame[(frame.metric == AW) & frame.headline]
    assert sorted(head.strategy) == ["passive", "sky"] and set(head.method) == {"covariance"}
    assert float(head[head.strategy == "sky"].value.iloc[0]) == comp.results["sky"].metrics["p1"][AW]


def _lqr_case():
    design_model = _plant(None)
    design = lqr_design(design_model, seats=("p1",))
    return design_model, design


def test_lqr_score_equals_independent_loop_on_exact_delay_plant():
    # busctrl's LQR score (its controller as it runs, on the reference plant, Padé 36) against the
    # test's own recursion of the comparison's LQR (observer updated then gain, written here) on a
    # plant with Padé order 48, by 0.05 ms propagation at 1 kHz: within 0.5 % (the tolerance).
    fs = 1000.0
    model, design = _lqr_case()
    ref = _plant(36)
    front = [f"{q}_{w}" for w in _front_wheels(V) for q in ("road", "road_rate")]
    observer = _road_observer(model, fs, V)
    ctrl = lqr_controller(design.gain, list(model.state_labels), ref, observer, front, design.forces)
    m, _ = sampled_controller_metrics(ref, ctrl, design.forces, ["p1"], 1 / fs, band_hz=None)
    plant = _plant(48)
    A, B, C, D = (np.asarray(x) for x in (plant.A, plant.B, plant.C, plant.D))
    F_r, K_r, H_r, idx_r = observer
    labels = list(model.state_labels)
    idx_x = [i for i in range(len(labels)) if i not in set(idx_r)]
    sel = np.array([[1.0 if s == labels[i] else 0.0 for s in plant.state_labels] for i in idx_x])
    (iaw,), iw = _io(plant, ["aw_p1"], ["noise_left", "noise_right"])
    _, (iu,) = _io(plant, [], ["force_p1"])
    ifr, _ = _io(plant, front, [])
    n, nr = A.shape[0], F_r.shape[0]

    def sample(N):  # s = [x, x̂_r (updated), u]
        T = np.zeros((N, N))
        T[:n, :n] = np.eye(n)
        pred = np.zeros((nr, N))
        pred[:, n:n + nr] = F_r
        meas = np.zeros((4, N))
        meas[:, :n] = C[ifr]
        upd = pred + K_r @ (meas - H_r @ pred)
        T[n:n + nr] = upd
        T[N - 1] = -(design.gain[:, idx_x] @ sel @ np.eye(n, N) + design.gain[:, idx_r] @ upd)[0]
        return T, None

    rms = _fine_periodic_rms(A, B[:, iw], B[:, [iu]], C[[iaw]], D[np.ix_([iaw], [iu])], sample, nr, dt=1 / fs, M=20)
    assert m["p1"][AW] == pytest.approx(rms[0], rel=5e-3)


def test_lqg_score_equals_independent_loop_on_exact_delay_plant():
    # The same for the LQG: the test's own recursion of the filter (predict, update, gain) with its
    # sensor noise, on the Padé-48 plant; within 0.5 %.
    model = _plant(None)
    g = lqg_design(model, seats=("p1",))
    ref = _plant(36)
    m, _ = sampled_controller_metrics(ref, lqg_controller(g, ref), g.lqr.forces, ["p1"], g.dt, band_hz=None)
    plant = _plant(48)
    A, B, C, D = (np.asarray(x) for x in (plant.A, plant.B, plant.C, plant.D))
    (iaw,), iw = _io(plant, ["aw_p1"], ["noise_left", "noise_right"])
    _, (iu,) = _io(plant, [], ["force_p1"])
    isens, _ = _io(plant, list(g.sensors), [])
    n, nf, ny = A.shape[0], g.F.shape[0], len(isens)
    K = g.lqr.gain

    def sample(N):  # s = [x, x̂ (updated), u]
        T = np.zeros((N, N))
        T[:n, :n] = np.eye(n)
        pred = np.zeros((nf, N))
        pred[:, n:n + nf], pred[:, N - 1:] = g.F, g.G_u
        z = np.zeros((ny, N))
        z[:, :n], z[:, N - 1:] = C[isens], D[np.ix_(isens, [iu])] - g.D_u
        upd = pred + g.kalman_gain @ (z - g.H @ pred)
        T[n:n + nf], T[N - 1] = upd, -(K @ upd)[0]
        Gn = np.zeros((N, ny))
        Gn[n:n + nf] = g.kalman_gain
        Gn[N - 1] = -(K @ g.kalman_gain)[0]
        return T, Gn

    rms = _fine_periodic_rms(A, B[:, iw], B[:, [iu]], C[[iaw]], D[np.ix_([iaw], [iu])], sample, nf, dt=g.dt, M=20,
                             noise=np.diag(g.noise_std ** 2))
    assert m["p1"][AW] == pytest.approx(rms[0], rel=5e-3)


def test_band_limited_integral_tends_to_the_white_noise_covariance():
    # The band-limited path (frequency integral) against the Lyapunov path (white over all
    # frequencies) with a band wide enough to hold all but ~1e-4 of the variance: within 0.1 %.
    plant = _plant(None)
    dev, _ = as_seat_device(_filtered_skyhook(DT), V)
    wide, _ = sampled_covariance_metrics(plant, {"p1": dev}, ["p1"], DT, band_hz=(1e-4, 1e4))
    white, _ = sampled_covariance_metrics(plant, {"p1": dev}, ["p1"], DT, band_hz=None)
    assert wide["p1"][AW] == pytest.approx(white["p1"][AW], rel=1e-3)


def test_equip_accepts_raw_python_control_systems():
    # equip takes what compare_strategies takes: a continuous StateSpace with seat-named signals
    lp = ct.ss([[-100.0]], [[100.0]], [[-1500.0]], [[0.0]], inputs=["v"], outputs=["force"])
    eq = equip({"p1": lp}, V)
    assert "force_p1" in eq.output_labels and "force_p1" not in eq.input_labels


class _ClippedSkyhook:
    """A step device: force = −c·v held for 2 ms, clipped at ±150 N."""

    inputs = ("v",)
    dt = DT

    def reset(self) -> None:
        pass

    def step(self, m: np.ndarray) -> float:
        return float(np.clip(-1500.0 * m[0], -150.0, 150.0))


def test_clipped_step_device_simulation_is_continuous_time():
    # busctrl's simulation of a 2 ms clipped step device (1 kHz comparison, fine internal step) against
    # the test's own 0.05 ms simulation of the same loop on the same road (linear between its samples),
    # a_w from the continuous Wk states: within 0.5 % (the tolerance; the same road, so what
    # remains is the discretisation of the statistics, O(step²)).
    from busctrl.controllers.plants import road_input_plant
    from busctrl.controllers.stepping import discretize, run_closed_loop_batch
    from busctrl.road.inputs import road_inputs
    from busctrl.road.profiles import synthesize

    T = 12.0
    comp = compare_strategies(["p1"], strategies={"clip": _ClippedSkyhook()}, seeds=(1,), duration_s=T)
    r = comp.results["clip"]
    assert not r.linear and r.details["sample_rate_hz"] == {"p1": 500.0}
    bus = road_input_plant(_reported(seat_port_bus(V), ["p1"], V), vehicle=V)
    h = DT / FINE
    plant = discretize(bus, h, road_inputs=road_inputs(V), force_inputs=["force_p1"])
    t_c = np.arange(round(T * 1000)) / 1000
    prof = synthesize(ROAD, t_c, vehicle=V, rng=1).as_inputs()
    t = np.arange(round(T / h)) * h
    roads = np.stack([np.interp(t, t_c, x) for x in prof])[None]
    held = np.zeros((1, 1))

    def ctrl(k, y, x):
        if k % FINE == 0:
            held[0, 0] = np.clip(-1500.0 * y[0, 0], -150.0, 150.0)
        return held

    y, _, _ = run_closed_loop_batch(plant, roads, ctrl, measured=plant.output_index(["v_p1"]), outputs=["aw_p1"])
    keep = t >= 2.0
    aw_fine = float(np.sqrt(np.mean(y[0, 0, keep] ** 2)))
    assert r.simulation["p1"][AW] == pytest.approx(aw_fine, rel=5e-3)
