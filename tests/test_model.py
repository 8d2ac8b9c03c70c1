"""The interconnected bus against the independent M, C, K assembly, and basic physics."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from busctrl import PAPER_ABSORBERS, Bus, BusParameters, ParameterError, build_bus
from busctrl.analysis.frequency import ModalResponse
from busctrl.model.blocks import Attachment, rigid_body, spring_damper


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


CONFIGS = [
    pytest.param({}, True, id="10dof-damped"),
    pytest.param({}, False, id="10dof-undamped"),
    pytest.param(dict(PAPER_ABSORBERS), True, id="13dof-damped"),
    pytest.param({"p1": PAPER_ABSORBERS["p1"]}, False, id="11dof-undamped"),
]


def _second_order_from_state_space(sys: ct.StateSpace, dofs: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """M⁻¹K and M⁻¹C read off the interconnected A, with states put in ``dofs`` order."""
    labels = list(sys.state_labels)
    pos = [labels.index(d) for d in dofs]
    vel = [labels.index(f"{d}_rate") for d in dofs]
    A = sys.A
    assert np.allclose(A[np.ix_(pos, vel)], np.eye(len(dofs)))  # q̇ = rate states
    return -A[np.ix_(vel, pos)], -A[np.ix_(vel, vel)]


@pytest.mark.parametrize(("absorbers", "damped"), CONFIGS)
def test_matrices_are_symmetric_and_definite(absorbers, damped):
    m = _model(Bus(absorbers=absorbers), damped).matrices()
    for name, mat in (("M", m.mass), ("C", m.damping), ("K", m.stiffness)):
        np.testing.assert_array_equal(mat, mat.T, err_msg=name)  # exact: sums of k·r rᵀ, and r_i r_j = r_j r_i
    # Eigenvalues relative to the largest: M > 0; C, K >= 0 (round-off ~1e-16 · max).
    assert np.linalg.eigvalsh(m.mass).min() > 0
    for mat in (m.damping, m.stiffness):
        eig = np.linalg.eigvalsh(mat)
        assert eig.min() >= -1e-12 * eig.max()
    # The bus is tied to the road by its tyres: K is positive definite.
    assert np.linalg.eigvalsh(m.stiffness).min() > 0


@pytest.mark.parametrize(("absorbers", "damped"), CONFIGS)
def test_blocks_give_the_same_second_order_model(absorbers, damped):
    sys = _model(Bus(absorbers=absorbers), damped).system
    m = _model(Bus(absorbers=absorbers), damped).matrices()
    m_inv_k, m_inv_c = _second_order_from_state_space(sys, m.dofs)
    m_inv = np.linalg.inv(m.mass)
    # Entries span ~1e0..1e4 1/s²; differences are pure round-off.
    np.testing.assert_allclose(m_inv_k, m_inv @ m.stiffness, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m_inv_c, m_inv @ m.damping, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize(("absorbers", "damped"), CONFIGS)
def test_two_paths_same_poles_and_frequency_response(absorbers, damped):
    sys = _model(Bus(absorbers=absorbers), damped).system
    ref = _model(Bus(absorbers=absorbers), damped).matrices().state_space()
    p1, p2 = np.sort_complex(sys.poles()), np.sort_complex(ref.poles())
    assert np.max(np.abs(p1 - p2) / np.abs(p2)) < 1e-9
    omega = np.logspace(-1, 3, 400)
    pairs = {"z_driver": "z_driver", "a_p1": "z_p1_acc", "v_p2": "z_p2_rate", "pitch_body": "pitch_body",
             "roll_rear_axle": "roll_rear_axle"}
    H1 = ct.frequency_response(sys[list(pairs), :], omega).complex
    H2 = ct.frequency_response(ref[list(pairs.values()), :], omega).complex
    # Relative to each channel's peak (some channels are structurally tiny).
    scale = np.abs(H2).max(axis=2, keepdims=True)
    assert np.max(np.abs(H1 - H2) / scale) < 1e-9


@pytest.mark.parametrize("absorbers", [{}, dict(PAPER_ABSORBERS)])
def test_constant_road_lift_translates_the_bus_rigidly(absorbers):
    sys = build_bus(absorbers=absorbers)
    u = np.zeros(sys.ninputs)
    wheels = ("front_left", "front_right", "rear_left", "rear_right")
    u[[sys.input_labels.index(f"road_{w}") for w in wheels]] = 0.01  # 1 cm, at rest
    y = dict(zip(sys.output_labels, ct.dcgain(sys) @ u))
    vertical = [n for n in y if n.startswith(("z_",))]
    assert {"z_driver", "z_p1", "z_p2", "z_body", "z_front_axle", "z_rear_axle", "z_base_p2"} <= set(vertical)
    for name in vertical:
        assert y[name] == pytest.approx(0.01, abs=1e-12), name
    for name in y:
        if name.startswith(("roll_", "pitch_", "travel_", "stroke_", "deflection_", "v_", "a_")):
            assert abs(y[name]) < 1e-12, name


def test_seat_force_is_internal():
    """An actuator force pushes seat and body apart: at rest nothing but the seat travel changes sign."""
    sys = build_bus()
    g = dict(zip(sys.output_labels, ct.dcgain(sys)[:, sys.input_labels.index("force_p1")]))
    # Static: the force compresses nothing but the cushion (internal force, no net load on the tyres).
    assert g["travel_p1"] == pytest.approx(1 / 40000.0, rel=1e-9)
    for w in ("front_left", "front_right", "rear_left", "rear_right"):
        assert abs(g[f"deflection_tyre_{w}"]) < 1e-15


def _single_seat(mass: float, k: float, c: float) -> ct.StateSpace:
    seat = rigid_body("seat", ("z",), (mass,), {"mass": (1.0,)}, [Attachment("f_cushion", "mass", -1.0)])
    cushion = spring_damper("cushion", k, c)
    return ct.interconnect(
        [seat, cushion],
        connections=[["cushion.z_top", "seat.z_mass"], ["cushion.v_top", "seat.v_mass"],
                     ["seat.f_cushion", "cushion.force"]],
        inplist=[["cushion.z_bottom"], ["cushion.v_bottom"]], inputs=["z_base", "v_base"],
        outlist=["seat.z_mass", "seat.a_mass"], outputs=["z", "a"], check_unused=False)


def test_single_seat_on_rigid_base_matches_closed_form_transmissibility():
    m, k, c = 100.0, 10000.0, 750.0  # the driver's seat
    sys = _single_seat(m, k, c)
    omega = np.linspace(0.0, 60.0, 601)
    H = ModalResponse(sys)(omega)
    T = H[0, 0] + 1j * omega * H[0, 1]  # base displacement with its rate
    # Exact: X/Y = (k + jωc) / (k − mω² + jωc); acceleration = −ω² X.
    exact = (k + 1j * omega * c) / (k - m * omega**2 + 1j * omega * c)
    np.testing.assert_allclose(T, exact, rtol=1e-12, atol=1e-14)
    A = H[1, 0] + 1j * omega * H[1, 1]
    np.testing.assert_allclose(A, -(omega**2) * exact, rtol=1e-12, atol=1e-12)


def test_build_bus_rejects_bad_arguments():
    with pytest.raises(ParameterError, match=r"expected a busctrl\.Vehicle"):
        build_bus({"body_mass": 1.0})
    with pytest.raises(ParameterError, match=r"absorbers\['rear'\]: not a seat of 'paper bus'"):
        build_bus(absorbers={"rear": PAPER_ABSORBERS["p1"]})


def test_named_signals():
    sys = build_bus(BusParameters(), PAPER_ABSORBERS)
    assert sys.nstates == 26 and sys.ninputs == 11
    for seat in ("driver", "p1", "p2"):
        for prefix in ("z", "v", "a", "travel", "z_base", "a_base", "stroke", "z_absorber"):
            assert f"{prefix}_{seat}" in sys.output_labels
        assert f"force_{seat}" in sys.input_labels
    assert {"z_body", "roll_body", "pitch_body", "deflection_susp_rear_right", "deflection_tyre_front_left"} <= set(
        sys.output_labels)
