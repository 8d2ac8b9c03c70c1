"""The Bus object: one immutable vehicle-with-absorbers, its system, and its changed copies."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from busctrl import PAPER_ABSORBERS, Bus, build_bus
from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.bus import as_bus
from busctrl.model.vehicle_io import example_vehicle


def test_the_system_is_build_bus_of_the_same_arguments():
    bus = Bus(absorbers=PAPER_ABSORBERS)
    ref = build_bus(absorbers=PAPER_ABSORBERS)
    # The same cached interconnection, copied: the same numbers by construction.
    for m in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(bus.system, m), getattr(ref, m))
    assert bus.system.output_labels == ref.output_labels and bus.system.input_labels == ref.input_labels
    assert bus.seat_names == ("driver", "p1", "p2")


def test_undamped_removes_only_the_suspension_dampers():
    bus = Bus()
    damped, undamped = bus.matrices(), bus.undamped().matrices()
    np.testing.assert_array_equal(damped.mass, undamped.mass)
    np.testing.assert_array_equal(damped.stiffness, undamped.stiffness)
    # The difference of C is the four suspension dampers: symmetric, positive semi-definite, rank 4
    # (each adds c·v·vᵀ; the paper's bus has four, on independent deflection directions).
    dC = damped.damping - undamped.damping
    np.testing.assert_allclose(dC, dC.T, atol=0)
    eig = np.linalg.eigvalsh(dC)
    assert eig.min() > -1e-9 * eig.max()
    assert np.sum(eig > 1e-9 * eig.max()) == 4
    assert bus.undamped().damped() == bus


def test_poles_equal_the_second_order_model():
    # Two independent paths: the interconnected blocks' poles and the quadratic eigenvalue
    # problem of the directly assembled M, C, K (its companion pencil).
    bus = Bus(absorbers=PAPER_ABSORBERS)
    m = bus.matrices()
    n = m.mass.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(m.mass, m.stiffness), -np.linalg.solve(m.mass, m.damping)]])
    expected = np.sort_complex(scipy.linalg.eigvals(A))
    poles = np.sort_complex(bus.system.poles())
    np.testing.assert_allclose(poles, expected, rtol=1e-9)  # two eigen-solvers of one spectrum: round-off


def test_with_values_changes_the_vehicle_and_the_absorbers_by_path():
    bus = Bus(absorbers=PAPER_ABSORBERS)
    changed = bus.with_values({"seats.p1.damping": 300.0, "absorbers.driver.stiffness": 450.0})
    assert changed.vehicle.seat("p1").damping == 300.0
    assert changed.absorbers["driver"].stiffness == 450.0
    assert changed.absorbers["p1"] == bus.absorbers["p1"]
    assert bus.vehicle.seat("p1").damping == 220.0  # the original is unchanged
    with pytest.raises(ParameterError, match=r"seats\.p9\.damping"):
        bus.with_values({"seats.p9.damping": 1.0})
    with pytest.raises(ParameterError, match=r"absorbers\.p1\.mass: .*-1"):
        bus.with_values({"absorbers.p1.mass": -1.0})
    with pytest.raises(ParameterError, match=r"absorbers\.p1\.mass.*no absorber parameter"):
        Bus().with_values({"absorbers.p1.mass": 10.0})


def test_immutable_hashable_and_order_free():
    a = Bus(absorbers={"p2": PAPER_ABSORBERS["p2"], "driver": PAPER_ABSORBERS["driver"]})
    b = Bus(absorbers={"driver": PAPER_ABSORBERS["driver"], "p2": PAPER_ABSORBERS["p2"]})
    assert a == b and hash(a) == hash(b) and list(a.absorbers) == ["driver", "p2"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.suspension_damping = False  # type: ignore[misc]
    with pytest.raises(TypeError):
        a.absorbers["p1"] = PAPER_ABSORBERS["p1"]  # type: ignore[index]
    assert a.with_absorbers(None).absorbers == {}
    assert "absorbers: driver, p2" in repr(a)


def test_any_vehicle_and_clear_refusals():
    coach = Bus("coach-3axle")
    assert coach.vehicle == example_vehicle("coach-3axle")
    assert as_bus(coach) is coach and as_bus(None) == Bus()
    with pytest.raises(ParameterError, match="absorbers given with a Bus"):
        as_bus(coach, {"p1": Absorber(10.0, 600.0, 10.0)})
    with pytest.raises(ParameterError, match="p7"):
        Bus(absorbers={"p7": Absorber(10.0, 600.0, 10.0)})
    with pytest.raises(ParameterError, match="suspension_damping"):
        Bus(suspension_damping="yes")  # type: ignore[arg-type]
