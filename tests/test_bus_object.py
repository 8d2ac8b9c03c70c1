"""The Bus object: one immutable vehicle-with-absorbers, its system, and its changed copies."""

from __future__ import annotations

import dataclasses
import inspect
import pickle

import numpy as np
import pytest
import scipy.linalg

import busctrl
from busctrl import PAPER_ABSORBERS, Bus, build_bus
from busctrl.analysis.bodyseat import STATISTICS
from busctrl.analysis.covariance import road_driven_system
from busctrl.design.h2 import check_design_vehicle
from busctrl.errors import ParameterError
from busctrl.model.absorber import Absorber
from busctrl.model.bus import as_bus
from busctrl.model.layout import bus_layout
from busctrl.model.matrices import assemble
from busctrl.model.vehicle_io import example_vehicle, paper_bus
from busctrl.plain import plain
from busctrl.plots.psd import plot_seat_psd
from busctrl.road.profiles import paper_road, synthesize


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
    with pytest.raises(TypeError, match=r"undamped\(\)"):
        Bus(suspension_damping=False)  # type: ignore[call-arg]  # damping is not a constructor argument


# --- every entry point takes a Bus, a vehicle or None ----------------------------------------------
# Each call below is one public analysis or design on the paper's bus without absorbers, given three
# ways: Bus(), the Vehicle, None. The bus is built from the argument before any arithmetic, so the three
# answers are one computation; 1e-12 relative allows only for BLAS scheduling in the last bits.
_ROAD = paper_road()
_W = np.array([1.0, 7.88, 21.0])  # rad/s: below, at and above the body and seat resonances


def _frd(r):
    return np.asarray(r.frdata)


ENTRY_POINTS = {
    "modal_analysis": (lambda b: busctrl.modal_analysis(b), lambda r: np.concatenate([r.omega_rad_s, np.abs(r.poles)])),
    "frequency_response": (lambda b: busctrl.frequency_response(b, _W, inputs=["road_front_left"],
                                                                outputs=["z_p1"]), _frd),
    "harmonic_road_response": (lambda b: busctrl.harmonic_road_response(b, _W, ["z_p1", "a_driver"]), _frd),
    "seat_displacement_amplitude": (lambda b: busctrl.seat_displacement_amplitude(b, _W), None),
    "peak_seat_amplitude": (lambda b: busctrl.peak_seat_amplitude(b, coarse_step=0.5, pole_points=5),
                            lambda r: {s: [p.amplitude_m, p.omega_rad_s] for s, p in r.items()}),
    "seat_rms": (lambda b: busctrl.seat_rms(b, _ROAD), dict),
    "compare_methods": (lambda b: busctrl.compare_methods(b, _ROAD, methods=("spectral",)), lambda r: r.rows()),
    "spectral_rms": (lambda b: busctrl.spectral_rms(b, ["aw_p1", "z_driver"], _ROAD), None),
    "response_psd": (lambda b: busctrl.response_psd(b, [1.0, 3.4], ["a_p1", "aw_p1"], _ROAD), lambda r: r.values),
    "road_driven_system": (lambda b: road_driven_system(b, _ROAD, pade_order=2), lambda r: r.A),
    "comfort_map": (lambda b: busctrl.comfort_map(b, _ROAD, nx=2, ny=2), lambda r: r.as_json()),
    "comfort_sweep": (lambda b: busctrl.comfort_sweep(b, speeds_kmh=[80], roads=["iso-B"], executor="serial"),
                      lambda r: r.rows[list(STATISTICS)].to_numpy(dtype=float)),
    "simulate": (lambda b: busctrl.simulate(b, synthesize(_ROAD, np.arange(0.0, 0.5, 1e-3), rng=0,
                                                          n_harmonics=50), outputs=["a_p1"]),
                 lambda r: r.outputs),
    "h2_absorbers": (lambda b: busctrl.h2_absorbers(b, seats=["p1"], masses={"p1": 10.0}, n_starts=0, n_freq=201),
                     lambda r: r.as_json()),
    "hinf_absorbers": (lambda b: busctrl.hinf_absorbers(b, seats=["p1"], masses={"p1": 10.0}, n_starts=0,
                                                        step_rad_s=1.0, band_rad_s=(1.0, 30.0)), lambda r: r.as_json()),
    "paper_optimization": (lambda b: busctrl.paper_optimization(b, stiffness_grid=[500.0, 600.0],
                                                        mass_grid=[9.0, 10.0]),
                           lambda r: {s: [a.mass, a.stiffness] for s, a in r.absorbers.items()}),
    "seat_design": (lambda b: busctrl.seat_design(b, seats=["p1"], n_starts=0, n_freq=201), lambda r: r.as_json()),
    "weighted_acceleration_sensitivity": (lambda b: busctrl.weighted_acceleration_sensitivity(
        b, parameters=["seats.p1.damping", "body.mass"], n_freq=201), lambda r: r.sensitivity),
    "mass_trade_study": (lambda b: busctrl.mass_trade_study(b, [10.0], seats=["p1"], n_starts=0, progress=False,
                                                            n_freq=201), lambda r: r.reduction_percent),
    "check_design_vehicle": (lambda b: check_design_vehicle(b), lambda r: [r is None]),
    "plot_seat_psd": (lambda b: plot_seat_psd(b, _ROAD, f_hz=np.array([1.0, 3.4])),
                      lambda ax: [line.get_ydata() for line in ax.get_lines()]),
}


def _numbers(x):
    """Every number in a result, flattened in a fixed order (dicts by key, sequences in order)."""
    x = plain(x)
    if isinstance(x, dict):
        return [v for k in sorted(x) for v in _numbers(x[k])]
    if isinstance(x, (list, tuple)):
        return [v for item in x for v in _numbers(item)]
    if isinstance(x, complex):
        return [x.real, x.imag]
    return [float(x)] if isinstance(x, (int, float)) else []


@pytest.mark.parametrize("name", list(ENTRY_POINTS))
def test_every_entry_point_takes_a_bus_a_vehicle_or_none(name):
    call, pick = ENTRY_POINTS[name]
    pick = pick or (lambda r: r)
    by_bus, by_vehicle, by_none = (_numbers(pick(call(b))) for b in (Bus(), paper_bus(), None))
    assert by_bus, name  # something was compared
    np.testing.assert_allclose(by_vehicle, by_bus, rtol=1e-12, atol=0)
    np.testing.assert_allclose(by_none, by_bus, rtol=1e-12, atol=0)


def test_the_bus_carries_its_absorbers_into_every_analysis():
    # the same numbers as the absorbers on the vehicle built by hand: seat_rms of Bus(v, absorbers) is the
    # spectral integral of build_bus(v, absorbers)'s seat outputs (a second route to the same system)
    bus = Bus(paper_bus(), PAPER_ABSORBERS)
    rms = busctrl.seat_rms(bus, _ROAD)
    direct = busctrl.spectral_rms(build_bus(paper_bus(), PAPER_ABSORBERS), ["aw_p1", "z_driver"], _ROAD)
    # one integral, over other sets of outputs (other BLAS shapes): round-off, 1e-12
    assert rms["p1"]["weighted_acceleration_rms_m_s2"] == pytest.approx(direct["aw_p1"], rel=1e-12)
    assert rms["driver"]["displacement_rms_m"] == pytest.approx(direct["z_driver"], rel=1e-12)
    assert busctrl.modal_analysis(bus).omega_rad_s.size == 13  # 10 DOF + three absorbers


def test_a_conservative_bus_has_undamped_modes():
    # Physical law: with every damper removed (suspension by bus.undamped(), seats and tyres by their values)
    # the system is conservative; its poles are ±jω at exactly the undamped natural frequencies, ζ = 0.
    v = paper_bus()
    paths = [*v.expand_path("seats.*.damping"), *v.expand_path("axles.*.tyre_damping")]
    bus = Bus(v.with_values(dict.fromkeys(paths, 0.0)), PAPER_ABSORBERS).with_values(
        {f"absorbers.{s}.damping": 0.0 for s in PAPER_ABSORBERS}).undamped()
    m = busctrl.modal_analysis(bus)
    # eigenvalues of a real matrix whose exact ones are imaginary: round-off of order 1e-14·|λ|
    np.testing.assert_allclose(m.damping_ratio, 0.0, atol=1e-9)
    np.testing.assert_allclose(np.sort(m.damped_frequency_rad_s)[::2], m.omega_rad_s, rtol=1e-9)
    # and the damped paper bus is not conservative: every pole strictly in the left half-plane
    assert np.all(busctrl.modal_analysis(Bus()).damping_ratio > 1e-4)


def test_undamped_bus_poles_are_the_quadratic_eigenvalues_of_its_m_c_k():
    # an independent path: the QZ eigenvalues of the pencil of λ²M + λC + K with the suspension
    # dampers zeroed in the vehicle itself (Vehicle.without_suspension_damping), against the poles of
    # bus.undamped() (the flag); and the damped bus's against its own M, C, K
    for bus, vehicle in ((Bus().undamped(), paper_bus().without_suspension_damping()), (Bus(), paper_bus())):
        m = Bus(vehicle).matrices()
        n = m.mass.shape[0]
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-m.stiffness, -m.damping]])
        b = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), m.mass]])
        expected = scipy.linalg.eig(a, b, right=False)
        poles = busctrl.modal_analysis(bus).poles
        assert poles.size == expected.size
        # two eigen-solvers (QZ on the pencil, QR on the state matrix) of one spectrum: each pole has its
        # match within round-off, 1e-9 relative (matched by distance: sorting would split conjugate pairs)
        gap = np.min(np.abs(poles[:, None] - expected[None, :]), axis=1) / np.abs(poles)
        assert gap.max() < 1e-9, gap.max()
    # the undamped model's seat response is that of the vehicle with zero suspension dampers
    w = np.array([7.88, 10.0])
    flag = busctrl.seat_displacement_amplitude(Bus().undamped(), w)
    zeroed = busctrl.seat_displacement_amplitude(paper_bus().without_suspension_damping(), w)
    for seat in flag:
        np.testing.assert_allclose(flag[seat], zeroed[seat], rtol=1e-12)  # one system built two ways


def test_damping_is_set_by_undamped_only_and_survives_copies_and_pickling():
    bus = Bus(absorbers=PAPER_ABSORBERS)
    undamped = bus.undamped()
    assert bus.suspension_damping is True and undamped.suspension_damping is False
    # part of equality and of the hash: the two models are different buses
    assert undamped != bus and undamped.damped() == bus and hash(undamped.damped()) == hash(bus)
    assert undamped == Bus(absorbers=PAPER_ABSORBERS).undamped()
    assert hash(undamped) == hash(Bus(absorbers=PAPER_ABSORBERS).undamped())
    assert "suspension damping off" in repr(undamped) and "suspension damping on" in repr(bus)
    # changed copies keep the model they came from
    assert undamped.with_absorbers(None).suspension_damping is False
    assert undamped.with_values({"absorbers.p1.mass": 12.0}).suspension_damping is False
    assert bus.with_values({"body.mass": 9000.0}).suspension_damping is True
    # the report caches buses: a pickled undamped bus comes back undamped, and equal
    restored = pickle.loads(pickle.dumps(undamped))
    assert restored.suspension_damping is False and restored == undamped
    assert pickle.loads(pickle.dumps(bus)).suspension_damping is True
    # built after unpickling, the system is the undamped one: no suspension damper in its M, C, K
    zeroed = Bus(paper_bus().without_suspension_damping(), PAPER_ABSORBERS).matrices()
    np.testing.assert_allclose(restored.matrices().damping, zeroed.damping,
                               atol=0)  # both zero the same four dampers and sum the same terms: no round-off


def test_model_builders_take_a_bus_and_no_damping_keyword():
    undamped = Bus(absorbers=PAPER_ABSORBERS).undamped()
    for function in (build_bus, assemble, bus_layout, Bus):
        assert "suspension_damping" not in inspect.signature(function).parameters, function
        with pytest.raises(TypeError, match=r"Bus\(vehicle, absorbers\)\.undamped\(\)"):
            function(None, None, suspension_damping=False)
        if function is not Bus:
            with pytest.raises(ParameterError, match="absorbers given with a Bus"):
                function(undamped, PAPER_ABSORBERS)
    # a Bus gives its absorbers and its damping: the suspension elements' dampers are zero, the
    # cushions, tyres and absorber springs keep the vehicle's values (read from the vehicle, not the code)
    layout = bus_layout(undamped)
    assert layout.seats_with_absorbers == tuple(PAPER_ABSORBERS)
    c = {el.name: el.damping for el in layout.elements}
    assert all(c[f"susp_{w}"] == 0.0 for w in undamped.vehicle.wheel_names)
    assert c["tyre_rear_left"] == undamped.vehicle.axle("rear").tyre_damping
    assert c["absorber_spring_p1"] == PAPER_ABSORBERS["p1"].damping
    # build_bus(bus) is the bus's system; assemble(bus) its matrices (each path against itself, cached)
    np.testing.assert_array_equal(build_bus(undamped).A, undamped.system.A)
    np.testing.assert_array_equal(assemble(undamped).damping, undamped.matrices().damping)
    # and the two paths agree on the undamped poles (independent: blocks vs direct M, C, K)
    p1 = np.sort_complex(build_bus(undamped).poles())
    p2 = np.sort_complex(assemble(undamped).state_space().poles())
    np.testing.assert_allclose(p1, p2, rtol=1e-9)  # two eigen-solves of one spectrum: round-off


def test_repeated_analyses_share_one_system():
    bus = Bus(absorbers=PAPER_ABSORBERS)
    assert bus.system is bus.system  # built once per bus
    assert as_bus(bus) is bus  # an analysis takes the bus as it is, builds nothing new
    assert busctrl.frequency_response(bus.system, _W).frdata.shape[2] == _W.size  # a system works as well


def test_old_call_styles_are_refused_clearly():
    with pytest.raises(ParameterError, match="absorbers in the bus"):
        busctrl.seat_rms(paper_bus(), dict(PAPER_ABSORBERS))  # the old seat_rms(vehicle, absorbers)
    with pytest.raises(ParameterError, match="chooses the absorbers"):
        busctrl.h2_absorbers(Bus(absorbers=PAPER_ABSORBERS), n_starts=0)
    with pytest.raises(ParameterError, match="not a python-control system"):
        busctrl.modal_analysis(build_bus())
    with pytest.raises(TypeError):
        busctrl.modal_analysis(None, suspension_damping=False)  # type: ignore[call-arg]
