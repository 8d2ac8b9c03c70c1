"""``busctrl optimize``: absorber design by the paper's method and beyond it.

Extending this command
----------------------
Methods are entries of :data:`METHODS`: a name maps to a :class:`Method` with

* ``add_arguments(parser)``: adds the method's own options (may be ``None``); options
  shared by several methods should be added once, in :func:`register`, guarded by a
  check that they are not already there;
* ``run(args, vehicle) -> dict``: runs the design on the :class:`~busctrl.model.vehicle.Vehicle`
  of ``--params`` (the paper's bus by default) and returns the JSON document, which
  must contain ``"absorbers"`` keyed by seat (``mass_kg``, ``stiffness_N_m``,
  ``damping_N_s_m``, see :func:`absorbers_json`) and may add keys (the beyond-the-paper
  methods add ``"objective"``: ``{seat: {"before": ..., "after": ...}}``);
* ``table(doc) -> str``: the human-readable form printed without ``--json``.

``--method`` accepts every name of :data:`METHOD_CHOICES`; a choice with no entry in
:data:`METHODS` yet exits with status 2 and says so. To add ``h2``, write
``_h2_method = Method(add_arguments=..., run=..., table=...)`` and put it in
``METHODS`` (or register it from another module with ``METHODS["h2"] = ...``).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from tqdm import tqdm

from busctrl.cli._common import (
    add_json_argument,
    add_params_argument,
    check_output_path,
    load_params,
    print_json,
    refuse_options,
)
from busctrl.cli._design_methods import beyond_methods
from busctrl.cli._files import check_output, check_same_output, write_output
from busctrl.design.paper import paper_optimization, paper_vehicle
from busctrl.errors import ParameterError
from busctrl.model.absorber import PAPER_ABSORBERS, Absorber, save_absorbers
from busctrl.model.bus import Bus
from busctrl.model.vehicle import Vehicle

__all__ = ["METHODS", "METHOD_CHOICES", "Method", "absorbers_json", "register", "run"]

#: Every name ``--method`` accepts (h2, hinf and seat live in :mod:`busctrl.cli._design_methods`).
METHOD_CHOICES: tuple[str, ...] = ("paper", "h2", "hinf", "seat")


@dataclass(frozen=True)
class Method:
    """One design method of ``busctrl optimize`` (module docstring)."""

    run: Callable[[argparse.Namespace, Vehicle], dict[str, Any]]
    table: Callable[[dict[str, Any]], str]
    add_arguments: Callable[[argparse.ArgumentParser], None] | None = None


def absorbers_json(absorbers: Mapping[str, Absorber]) -> dict[str, dict[str, float]]:
    """``{seat: {"mass_kg", "stiffness_N_m", "damping_N_s_m"}}`` for the JSON output."""
    return {seat: a.as_json() for seat, a in absorbers.items()}


def _json_to_absorbers(doc: Mapping[str, Mapping[str, float]]) -> dict[str, Absorber]:
    return {s: Absorber(v["mass_kg"], v["stiffness_N_m"], v["damping_N_s_m"]) for s, v in doc.items()}


# ---------------------------------------------------------------------------------------- paper
def _paper_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("--method paper")
    group.add_argument("--protocol", choices=("in_turn", "simultaneous"), default="in_turn",
                       help="how the seats are swept: in turn to a fixed point (default) or all three sharing "
                            "one value (see busctrl.design.paper)")


def _paper_run(args: argparse.Namespace, vehicle: Vehicle) -> dict[str, Any]:
    if getattr(args, "seats", None) is not None:
        raise ParameterError(f"--seats {args.seats}: --method paper designs the paper's three seats driver, p1 and p2 "
                             "and takes no --seats (use --method h2, hinf or seat to choose seats)")
    paper_vehicle(vehicle)  # refuse a vehicle without the paper's seats before the sweep starts
    with tqdm(desc="paper sweep", unit="design", disable=None, leave=False) as bar:
        # the paper's protocol scores its undamped model
        result = paper_optimization(Bus(vehicle).undamped(), protocol=args.protocol, progress=bar.update)
    return {"absorbers": absorbers_json(result.absorbers), "paper": absorbers_json(PAPER_ABSORBERS)}


def _paper_table(doc: dict[str, Any]) -> str:
    ours, paper = _json_to_absorbers(doc["absorbers"]), _json_to_absorbers(doc["paper"])
    lines = ["paper's method (undamped model, 0-30 rad/s peak), reproduced vs eq. 24",
             f"{'seat':<7} {'m [kg]':>8} {'eq.24':>7} {'k [N/m]':>9} {'eq.24':>7} {'c [N·s/m]':>10} {'eq.24':>7}"]
    for s in ours:
        a, b = ours[s], paper[s]
        lines.append(f"{s:<7} {a.mass:>8.1f} {b.mass:>7.1f} {a.stiffness:>9.0f} {b.stiffness:>7.0f} "
                     f"{a.damping:>10.1f} {b.damping:>7.1f}")
    return "\n".join(lines)


#: The dispatch table: method name -> Method. Developer C adds "h2", "hinf", "seat".
METHODS: dict[str, Method] = {
    "paper": Method(run=_paper_run, table=_paper_table, add_arguments=_paper_arguments),
}

METHODS.update(beyond_methods(Method))  # h2, hinf, seat: busctrl/cli/_design_methods.py


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "optimize", help="design seat absorbers (the paper's method, and beyond)",
        description="Design seat absorbers for the vehicle of --params (the paper's bus by default). "
                    "--method paper reproduces the paper's Section 4 sweep for its three seats driver, p1 and p2 "
                    "(stiffness 100-1000 N/m, then mass, minimising each seat's largest displacement amplitude "
                    "of the undamped model over 0-30 rad/s) and prints it beside eq. 24; --method h2, hinf and "
                    "seat design any seats of any vehicle (--seats).")
    parser.add_argument("--method", choices=METHOD_CHOICES, default="paper", help="design method (default: paper)")
    parser.add_argument("--save", metavar="FILE.toml", default=None,
                        help="also write the designed absorbers to a TOML file (busctrl.load_absorbers reads it)")
    add_params_argument(parser)
    add_json_argument(parser)
    for method in METHODS.values():
        if method.add_arguments is not None:
            method.add_arguments(parser)
    parser.set_defaults(func=run)


#: Method options: dest -> (flag, default), and the methods that read each (any other refuses it).
_OPTIONS: dict[str, tuple[str, Any]] = {
    "mass_kg": ("--mass-kg", None), "objective": ("--objective", None),
    "max_stroke_rms_m": ("--max-stroke-rms-m", None),
    "undamped": ("--undamped", False), "road": ("--road", "johannesson"), "speed_kmh": ("--speed-kmh", 80.0),
    "starts": ("--starts", None), "seed": ("--seed", 0), "band_rad_s": ("--band-rad-s", "0.1:30"),
    "with_absorbers": ("--with-absorbers", False), "protocol": ("--protocol", "in_turn")}
_USED_BY: dict[str, tuple[str, ...]] = {
    "mass_kg": ("h2", "hinf", "seat"), "objective": ("h2", "hinf", "seat"), "max_stroke_rms_m": ("h2", "hinf", "seat"),
    "undamped": ("h2", "hinf", "seat"), "road": ("h2", "seat"), "speed_kmh": ("h2", "hinf", "seat"),
    "starts": ("h2", "hinf", "seat"), "seed": ("h2", "hinf", "seat"), "band_rad_s": ("hinf",),
    "with_absorbers": ("seat",), "protocol": ("paper",)}


def _inputs(args: argparse.Namespace) -> list[tuple[str, str | None]]:
    return [("--params", getattr(args, "params", None))]


def run(args: argparse.Namespace) -> int:
    method = METHODS.get(args.method)
    if method is None:
        raise ParameterError(f"--method {args.method}: not implemented yet (available: {sorted(METHODS)})")
    refuse_options(args, {d: _OPTIONS[d] for d in _OPTIONS if args.method not in _USED_BY[d]},
                   f"does not apply to --method {args.method}")
    if args.save is not None:  # before the design runs: a bad path must not cost a whole optimisation
        check_output_path(args.save, "--save", "absorbers.toml")
        check_output(args.save, "--save", inputs=_inputs(args), example="absorbers.toml")
    if getattr(args, "save_params", None) is not None:
        if args.method != "seat":
            raise ParameterError(f"--save-params {args.save_params!r}: only --method seat designs a vehicle to save")
        check_output_path(args.save_params, "--save-params", "vehicle.toml")
        check_output(args.save_params, "--save-params", inputs=_inputs(args), example="vehicle.toml")
        if args.save is not None and check_same_output(args.save, args.save_params):
            raise ParameterError(f"--save-params {args.save_params!r}: is also the --save file; give two file names")
    doc = method.run(args, load_params(args))
    if args.save is not None:
        absorbers = _json_to_absorbers(doc["absorbers"])
        write_output(args.save, lambda tmp: save_absorbers(absorbers, tmp), option="--save", inputs=_inputs(args))
    if args.json:
        print_json(doc)
    else:
        print(method.table(doc))
    return 0
