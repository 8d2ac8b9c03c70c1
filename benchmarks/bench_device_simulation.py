"""The fast step loop against control.input_output_response: a stateful nonlinear seat device, 30 s.

The device is :class:`busctrl.controllers.sampled.SaturatedSkyhook` at seat p1 (a saturating
skyhook on a low-pass-filtered seat velocity, one state, 1 kHz), on the paper's bus driven
by a synthesized road under all four wheels. busctrl steps it with
:func:`busctrl.controllers.simulate_devices` (the step API: ``reset()``, ``step(v)``).
The baseline is the same sampled-data closed loop built in python-control: the bus
discretised exactly over the time step (road linear between samples, force held) as a
discrete ``StateSpace``, the device as the equivalent discrete ``nlsys``
(:meth:`SaturatedSkyhook.as_nlsys`), joined by :func:`control.interconnect` and run by
:func:`control.input_output_response`. ``max_rel_diff`` is the largest difference of any
output relative to that output's peak.
"""

from __future__ import annotations

import control as ct
import numpy as np
from _timing import best_time

from busctrl.controllers import simulate_devices
from busctrl.controllers.devices import SeatDevice, seat_port_bus
from busctrl.controllers.sampled import SaturatedSkyhook
from busctrl.controllers.stepping import discretize
from busctrl.model.vehicle_io import paper_bus
from busctrl.road.inputs import road_inputs
from busctrl.road.profiles import paper_road, synthesize

NAME = "device_simulation"


def reference_loop(vehicle, device: SaturatedSkyhook, dt: float, seat: str = "p1") -> ct.InputOutputSystem:
    """The sampled-data loop as a python-control interconnection (inputs: road samples and slopes)."""
    bus = seat_port_bus(vehicle)
    r = road_inputs(vehicle)
    dp = discretize(bus, dt, road_inputs=r, force_inputs=[f"force_{seat}"])
    slopes = [f"slope_{u}" for u in r]
    plant = ct.ss(dp.phi, np.hstack([dp.gamma_r, dp.gamma_r_slope, dp.gamma_u]), dp.C,
                  np.hstack([dp.D_r, np.zeros_like(dp.D_r), dp.D_u]), dt=dt, inputs=r + slopes + [f"force_{seat}"],
                  outputs=list(dp.outputs), name="bus")
    dev = device.as_nlsys(name="device")
    links = [["device.v", f"bus.v_{seat}"], [f"bus.force_{seat}", "device.force"]]
    return ct.interconnect([plant, dev], connections=links,
                           inplist=[f"bus.{u}" for u in r + slopes], inputs=r + slopes,
                           outlist=[f"bus.{o}" for o in dp.outputs] + ["device.force"],
                           outputs=[*list(dp.outputs), f"force_{seat}"], dt=dt, name="loop")


def run() -> dict:
    vehicle = paper_bus()
    dt = 1e-3
    t = np.arange(30_001) * dt  # 30 s at 1 kHz
    road = synthesize(paper_road(), t, vehicle=vehicle, rng=2026).as_inputs()
    device = SaturatedSkyhook(dt=dt)
    devices = {"p1": SeatDevice(None, stepper=device, cushion_damping=None, label="saturated skyhook")}
    simulate_devices(devices, road[:, :2000], t[:2000], vehicle)  # warm-up
    t_fast, fast = best_time(lambda: simulate_devices(devices, road, t, vehicle), repeat=5)
    loop = reference_loop(vehicle, device, dt)
    u = np.vstack([road, np.diff(road, axis=1, append=road[:, -1:])])
    t_ref, ref = best_time(lambda: ct.input_output_response(loop, t, u), repeat=2, min_total=0.0)
    names = list(ref.output_labels)
    y_ref = np.asarray(ref.outputs)
    y_fast = np.vstack([np.asarray(fast.outputs[list(fast.output_labels).index(n)]) for n in names])
    peak = np.max(np.abs(y_ref), axis=1)
    rel = np.max(np.abs(y_fast - y_ref), axis=1) / np.where(peak > 0, peak, 1.0)
    return {
        "ratio": t_ref / t_fast,
        "baseline": "control.input_output_response of the same sampled loop (discrete bus + nlsys device), "
                    "stateful saturating skyhook at p1, 30 s at 1 kHz",
        "max_rel_diff": float(np.max(rel)),
        "seconds": t_fast,
        "baseline_seconds": t_ref,
    }


if __name__ == "__main__":
    print(run())
