"""Sphinx extension: generate the docs' figures and tables from busctrl at build time.

Nothing generated is committed. On ``builder-inited`` this writes into
``docs/_generated/``:

``dof.png``
    The degrees of freedom: side and rear views drawn from :class:`busctrl.BusParameters`.
``block_diagram.png``
    The interconnection of python-control blocks, drawn from :func:`busctrl.model.layout.bus_layout`.
``elements.md``, ``blocks.md``, ``table4.md``, ``parameters.md``, ``paper_design.md``, ``rms_paper.md``,
    ``covariance_model.md``, ``wk_table.md``, ``cli.md``,
    ``api_toplevel.rst``
    Tables included by the model and reproduction pages, computed by busctrl.

The pages include them with relative paths (``../_generated/...`` from a page in a folder,
``_generated/...`` from the top level).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Rectangle

OUT_DIR_NAME = "_generated"


# --- drawing helpers ------------------------------------------------------------------
def _spring(ax, x, y0, y1, *, width=0.12, turns=5, color="k", lw=1.0):
    """A vertical zig-zag spring from (x, y0) to (x, y1)."""
    n = 2 * turns
    ys = np.linspace(y0, y1, n + 3)
    xs = np.full_like(ys, x)
    xs[2:-2:2] += width
    xs[3:-2:2] -= width
    ax.plot(xs, ys, color=color, lw=lw, solid_joinstyle="miter")


def _damper(ax, x, y0, y1, *, width=0.09, color="k", lw=1.0):
    """A vertical dashpot from (x, y0) to (x, y1)."""
    ym = 0.5 * (y0 + y1)
    h = 0.18 * abs(y1 - y0)
    ax.plot([x, x], [y0, ym - 0.3 * h], color=color, lw=lw)
    ax.plot([x - width, x - width, x + width, x + width], [ym + h, ym - h, ym - h, ym + h], color=color, lw=lw)
    ax.plot([x - 0.7 * width, x + 0.7 * width], [ym + 0.2 * h] * 2, color=color, lw=lw)
    ax.plot([x, x], [ym + 0.2 * h, y1], color=color, lw=lw)


def _spring_damper(ax, x, y0, y1, *, gap=0.16, damped=True, color="k"):
    if damped:
        _spring(ax, x - gap, y0, y1, color=color)
        _damper(ax, x + gap, y0, y1, color=color)
        ax.plot([x - gap, x + gap], [y0, y0], color=color, lw=1.0)
        ax.plot([x - gap, x + gap], [y1, y1], color=color, lw=1.0)
    else:
        _spring(ax, x, y0, y1, color=color)


def _arrow(ax, x, y, dy, label, *, color="C3", dx_label=0.08):
    ax.add_patch(FancyArrowPatch((x, y), (x, y + dy), arrowstyle="-|>", mutation_scale=10, color=color, lw=1.3))
    ax.text(x + dx_label, y + dy, label, color=color, fontsize=11.5, va="center")


def _rotation(ax, x, y, r, label, *, color="C0"):
    ax.add_patch(FancyArrowPatch((x + r, y), (x, y + r), connectionstyle="arc3,rad=0.45", arrowstyle="-|>",
                                 mutation_scale=10, color=color, lw=1.3))
    ax.text(x + 0.8 * r, y + 0.8 * r, label, color=color, fontsize=12.5)


def _kc_label(k: float, c: float) -> str:
    """Two-line label of a spring-damper: stiffness in N/m, damping in N·s/m."""
    def num(x: float) -> str:
        return f"{x:,.0f}".replace(",", "\u2009") if abs(x) >= 1000 else f"{x:.4g}"

    return f"k = {num(k)} N/m\nc = {num(c)} N·s/m"


# --- the degrees-of-freedom figure ----------------------------------------------------------
def dof_figure(path: Path) -> None:
    """Side and rear views of the 13-DOF bus, positions to scale from BusParameters."""
    import busctrl

    p = busctrl.BusParameters()
    a, b = p.front_axle_distance, p.rear_axle_distance
    fig, (side, rear) = plt.subplots(1, 2, figsize=(13.5, 5.6), gridspec_kw={"width_ratios": [2.4, 1]})

    # side view: x forward to the right
    x_rear, x_front = -b - 4.9, a + 2.6
    floor, roof = 1.3, 3.6
    side.add_patch(Rectangle((x_rear, floor), x_front - x_rear, roof - floor, fc="0.93", ec="k", lw=1.2))
    side.plot([x_rear - 0.3, x_front + 0.3], [-0.25, -0.25], color="0.4", lw=2)
    side.plot(0, 1.9, "k+", ms=10)
    side.text(-0.1, 1.72, "CG", fontsize=10.5, ha="right")
    _arrow(side, 0.0, 1.9, 0.7, "z", dx_label=-0.3)
    _rotation(side, -1.7, 2.0, 0.45, "θ")
    for name, x_axle, label in (("front", a, "z₁, φ₁"), ("rear", -b, "z₂, φ₂")):
        side.add_patch(Rectangle((x_axle - 0.35, 0.45), 0.7, 0.22, fc="0.6", ec="k"))
        _spring_damper(side, x_axle, 0.67, floor)
        _spring_damper(side, x_axle, -0.25, 0.45, damped=True, color="0.35")
        _arrow(side, x_axle + 0.45, 0.56, 0.45, label)
        ks, cs = getattr(p, f"{name}_suspension_stiffness"), getattr(p, f"{name}_suspension_damping")
        kt, ct_ = getattr(p, f"{name}_tyre_stiffness"), getattr(p, f"{name}_tyre_damping")
        side.text(x_axle - 0.42, 0.5 * (0.67 + floor), _kc_label(ks, cs), ha="right", va="center",
                  fontsize=8.5, color="0.15")
        side.text(x_axle - 0.42, 0.1, _kc_label(kt, ct_), ha="right", va="center", fontsize=8.5, color="0.35")
        side.text(x_axle, -0.55, f"{name} axle\nx = {x_axle:+.2f} m", ha="center", va="top", fontsize=10.5)
    for seat, sym in (("driver", "z_v"), ("p1", "z_p1"), ("p2", "z_p2")):
        s = p.seat(seat)
        _spring_damper(side, s.x, floor, floor + 0.75, gap=0.12)
        side.add_patch(Rectangle((s.x - 0.3, floor + 0.75), 0.6, 0.3, fc="C1", ec="k"))
        _spring_damper(side, s.x, floor + 1.05, floor + 1.55, gap=0.1, color="C2")
        side.add_patch(Rectangle((s.x - 0.2, floor + 1.55), 0.4, 0.2, fc="C2", ec="k", alpha=0.7))
        if seat == "driver":  # keep the label inside the body outline
            _arrow(side, s.x - 0.38, floor + 0.9, 0.45, sym, dx_label=-0.45)
        else:
            _arrow(side, s.x + 0.38, floor + 0.9, 0.45, sym)
        side.text(s.x, roof + 0.1, f"{seat}\nx = {s.x:+.2f} m\n{_kc_label(s.stiffness, s.damping)}",
                  ha="center", va="bottom", fontsize=10.5)
    side.text(x_rear + 0.1, roof - 0.25, "body: z, φ, θ", fontsize=11.5)
    s_d = p.seat("driver")
    side.text(s_d.x - 0.3, floor + 1.65, "absorber (13-DOF)", color="C2", fontsize=10.5, ha="right", va="center")
    _arrow(side, x_front + 0.2, -0.25, 0.0, "")
    side.annotate("", xy=(x_front + 0.9, 0.1), xytext=(x_front + 0.1, 0.1),
                  arrowprops={"arrowstyle": "-|>", "color": "k"})
    side.text(x_front + 0.5, 0.2, "x, V", ha="center", fontsize=11.5)
    side.text(0.5 * (x_rear + x_front), -1.35, "road r(t); rear wheels see it l/V later", ha="center",
              va="top", fontsize=10.5, color="0.3")
    side.set(xlim=(x_rear - 0.5, x_front + 1.2), ylim=(-1.8, roof + 1.9), aspect="equal",
             title=f"side view (wheelbase l = {p.wheelbase:.2f} m)")
    side.axis("off")

    # rear view: y to the left, drawn with the vehicle's left on the left (view from behind)
    def Y(y: float) -> float:
        return -y

    half = 1.35
    rear.add_patch(Rectangle((-half, floor), 2 * half, roof - floor, fc="0.93", ec="k", lw=1.2))
    rear.add_patch(Rectangle((-1.15, 0.45), 2.3, 0.22, fc="0.6", ec="k"))
    rear.plot([-1.6, 1.6], [-0.25, -0.25], color="0.4", lw=2)
    e, f = p.front_suspension_half_track, p.front_tyre_half_track
    for side_sign in (1.0, -1.0):
        _spring_damper(rear, Y(side_sign * e), 0.67, floor, gap=0.1)
        _spring_damper(rear, Y(side_sign * f), -0.25, 0.45, gap=0.1, color="0.35")
    for seat in ("driver", "p1", "p2"):
        s = p.seat(seat)
        rear.add_patch(Rectangle((Y(s.y) - 0.1, floor + 0.75), 0.2, 0.3, fc="C1", ec="k"))
        rear.plot([Y(s.y)] * 2, [floor, floor + 0.75], color="k", lw=1)
        rear.text(Y(s.y), floor + {"p1": 1.15, "driver": 1.45, "p2": 1.8}[seat], f"{seat} (y = {s.y:+.2f} m)",
                  ha="center", fontsize=9.5)
    _rotation(rear, 0.55, 3.05, 0.3, "φ")
    _rotation(rear, 0.0, 0.56, 0.3, "φ₁")
    rear.text(0, -0.4, f"front axle: suspension at ±e₁ = ±{e:.2f} m,\ntyres at ±f₁ = ±{f:.2f} m", ha="center",
              va="top", fontsize=10.5)
    rear.text(-half, roof + 0.1, "← left (y > 0)", fontsize=10.5)
    rear.set(xlim=(-1.8, 1.8), ylim=(-1.8, roof + 1.9), aspect="equal", title="rear view (from behind)")
    rear.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --- the block diagram -------------------------------------------------------------------
def _body_x(body, params) -> tuple[float, float]:
    """Drawing position (x centre, width) of a body box."""
    if body.name == "body":
        return 0.0, 11.0
    if body.name.endswith("_axle"):
        x = params.front_axle_distance if body.name.startswith("front") else -params.rear_axle_distance
        return x, 2.2
    seat = body.name.split("_", 1)[1]
    return params.seat(seat).x, 1.6


def block_diagram(path: Path) -> None:
    """Draw the blocks of build_bus(absorbers=PAPER_ABSORBERS) and how they are connected."""
    import busctrl
    from busctrl.model.layout import ROAD, bus_layout

    p = busctrl.BusParameters()
    layout = bus_layout(p, busctrl.PAPER_ABSORBERS)
    rows = {"absorber": 4.0, "seat": 3.0, "body": 2.0, "front": 0.8, "rear": 0.8}
    pos = {}
    fig, ax = plt.subplots(figsize=(14, 8))
    for body in layout.bodies:
        x, wdt = _body_x(body, p)
        y = rows[body.name.split("_")[0]]
        pos[body.name] = (x, y)
        ax.add_patch(FancyBboxPatch((x - wdt / 2, y - 0.2), wdt, 0.4, boxstyle="round,pad=0.02", fc="#dbe8f5",
                                    ec="k"))
        ax.text(x, y, f"{body.name}\n" + ", ".join(body.dofs), ha="center", va="center", fontsize=9)
    for el in layout.elements:
        top_body = next(b for b in layout.bodies if b.name == el.top[0])
        x_top = _element_x(el, top_body, p)
        y_top = pos[el.top[0]][1] - 0.2
        if el.bottom[0] == ROAD:
            y_bot = -0.4
            ax.text(x_top, y_bot - 0.08, f"road_{el.bottom[1]}\nroad_rate_{el.bottom[1]}", ha="center", va="top",
                    fontsize=8, color="C3")
        else:
            y_bot = pos[el.bottom[0]][1] + 0.2
        ax.annotate("", xy=(x_top, y_bot), xytext=(x_top, y_top),
                    arrowprops={"arrowstyle": "<|-|>", "color": "0.35", "lw": 0.9, "mutation_scale": 7})
        ym = 0.5 * (y_top + y_bot)
        ax.text(x_top, ym, f"{el.name}\n{_kc_label(el.stiffness, el.damping)}", ha="center", va="center",
                fontsize=7.5, bbox={"boxstyle": "round,pad=0.15", "fc": "#fff3d6", "ec": "0.5", "lw": 0.5})
    for seat in busctrl.SEAT_NAMES:
        x, y = pos[f"seat_{seat}"]
        ax.annotate(f"force_{seat}", xy=(x + 0.8, y), xytext=(x + 1.7, y + 0.35), fontsize=9, color="C3",
                    arrowprops={"arrowstyle": "-|>", "color": "C3", "lw": 0.8})
    ax.set(xlim=(-7.5, 7.5), ylim=(-1.0, 4.5))
    ax.set_title("build_bus(absorbers=PAPER_ABSORBERS): rigid-body blocks (blue) joined through spring-damper "
                 "blocks (yellow)\nby control.interconnect; each element reads the motion of its two ends and "
                 "returns its force (k in N/m, c in N·s/m); red: external inputs", fontsize=11)
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _element_x(el, top_body, params) -> float:
    """Drawing x of an element: where it attaches, spread apart left/right."""
    v = top_body.points[el.top[1]]
    if top_body.name == "body":
        x, y = -v[2], v[1]
    elif top_body.name.endswith("_axle"):
        x = params.front_axle_distance if top_body.name.startswith("front") else -params.rear_axle_distance
        y = v[1]
    else:
        return params.seat(top_body.name.split("_", 1)[1]).x
    return x + 0.9 * np.sign(y) * (1.0 if abs(y) > 0.75 else 0.6) if el.name.startswith(("susp", "tyre")) else x


# --- tables ------------------------------------------------------------------------------
def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def tables(out: Path) -> None:
    import busctrl
    from busctrl.analysis.modes import PAPER_TABLE4_RAD_S
    from busctrl.model.bus import bus_blocks
    from busctrl.model.layout import bus_layout

    p = busctrl.BusParameters()
    layout = bus_layout(p, busctrl.PAPER_ABSORBERS)
    rows = []
    for el in layout.elements:
        rows.append([f"`{el.name}`", f"`{'.'.join(el.top)}`", f"`{'.'.join(el.bottom)}`", f"{el.stiffness:g}",
                     f"{el.damping:g}"])
    (out / "elements.md").write_text(
        _md_table(["element", "top end (body.point)", "bottom end", "k [N/m]", "c [N·s/m]"], rows), "utf-8")

    rows = []
    for blk in bus_blocks(layout):
        rows.append([f"`{blk.name}`", str(blk.nstates), ", ".join(f"`{u}`" for u in blk.input_labels),
                     str(blk.noutputs)])
    (out / "blocks.md").write_text(_md_table(["block", "states", "inputs", "outputs"], rows), "utf-8")

    m10 = busctrl.modal_analysis()
    m13 = busctrl.modal_analysis(busctrl.Bus(absorbers=busctrl.PAPER_ABSORBERS))
    rows = []
    for n, (paper, w, f, d) in enumerate(zip(PAPER_TABLE4_RAD_S, m10.omega_rad_s, m10.f_hz, m10.dominant_dof,
                                             strict=True), start=1):
        rows.append([str(n), f"{paper:.1f}", f"{w:.2f}", f"{f:.3f}", d])
    text = _md_table(["mode", "paper Table 4 (printed \"Hz\")", "model ω [rad/s]", "model f [Hz]",
                      "dominant DOF"], rows)
    text += "\n13-DOF model with the eq. 24 absorbers:\n\n"
    text += _md_table(["mode", "ω [rad/s]", "f [Hz]", "dominant DOF"],
                      [[str(n), f"{w:.2f}", f"{f:.3f}", d] for n, (w, f, d) in
                       enumerate(zip(m13.omega_rad_s, m13.f_hz, m13.dominant_dof, strict=True), start=1)])
    (out / "table4.md").write_text(text, "utf-8")

    import dataclasses

    rows = [[f"`{f.name}`", f.metadata["symbol"], f"{getattr(p, f.name):g}", f.metadata["unit"],
             f.metadata["doc"]] for f in dataclasses.fields(p)]
    (out / "parameters.md").write_text(_md_table(["field", "paper symbol", "value", "unit", "meaning"], rows),
                                       "utf-8")


def reproduction_tables(out: Path) -> None:
    """The paper's absorber sweep against eq. 24, and RMS with and without the eq. 24 absorbers."""
    import busctrl
    from busctrl.analysis.seatrms import seat_rms
    from busctrl.design.paper import paper_optimization

    result = paper_optimization(busctrl.Bus().undamped())  # the paper's protocol, on its undamped model
    rows = []
    for seat in busctrl.SEAT_NAMES:
        a, b = result.absorbers[seat], result.paper[seat]
        diff = 100 * (a.stiffness / b.stiffness - 1)
        rows.append([seat, f"{a.stiffness:.0f}", f"{b.stiffness:.0f}", f"{diff:+.1f} %", f"{a.mass:.1f}",
                     f"{b.mass:.1f}", f"{a.damping:g}"])
    (out / "paper_design.md").write_text(
        _md_table(["seat", "k model [N/m]", "k eq. 24 [N/m]", "difference", "m model [kg]", "m eq. 24 [kg]",
                   "c [N·s/m]"], rows), "utf-8")

    rows = []
    for damped in (False, True):
        bus = busctrl.Bus() if damped else busctrl.Bus().undamped()
        before = seat_rms(bus)
        after = seat_rms(bus.with_absorbers(busctrl.PAPER_ABSORBERS))
        for seat in busctrl.SEAT_NAMES:
            cells = ["damped" if damped else "undamped", seat]
            for key in ("displacement_rms_m", "acceleration_rms_m_s2", "weighted_acceleration_rms_m_s2"):
                b, a = before[seat][key], after[seat][key]
                scale = 1000.0 if key == "displacement_rms_m" else 1.0
                cells.append(f"{scale * b:.3g} → {scale * a:.3g} ({100 * (a / b - 1):+.1f} %)")
            rows.append(cells)
    (out / "rms_paper.md").write_text(
        _md_table(["model", "seat", "displacement RMS [mm]", "acceleration RMS [m/s²]", "Wk-weighted RMS [m/s²]"],
                  rows), "utf-8")


def theory_tables(out: Path) -> None:
    """The covariance method's approximations at three speeds, and |Wk| at the standard's frequencies."""
    from busctrl.analysis.comfort import wk_weighting
    from busctrl.analysis.covariance import covariance_model_summary
    from busctrl.road.profiles import paper_road

    rows = []
    for speed_kmh in (50.0, 80.0, 110.0):
        m = covariance_model_summary(paper_road(speed_kmh / 3.6))
        rows.append([f"{speed_kmh:.0f}", f"{m['shaping_order']}", f"{m['fit_max_error_db']:.3f}",
                     f"{1000 * m['delay_s']:.1f}", f"{m['pade_order']}",
                     f"{abs(m['pade_phase_error_deg']):.2f} at {m['pade_check_hz']:g} Hz"])
    (out / "covariance_model.md").write_text(
        _md_table(["speed [km/h]", "shaping filter poles", "fit max error [dB]", "delay l/V [ms]", "Padé order",
                   "Padé phase error [deg]"], rows), "utf-8")

    # ISO 2631-1:1997 Table 3 (weighting factors x1000 in the standard), at nominal band frequencies.
    iso = {0.5: 0.418, 1.0: 0.482, 2.0: 0.531, 4.0: 0.967, 5.0: 1.039, 6.3: 1.054, 8.0: 1.036, 12.5: 0.902,
           16.0: 0.768, 31.5: 0.405, 63.0: 0.186}
    f = np.array(list(iso))
    w = np.abs(wk_weighting(f))
    (out / "wk_table.md").write_text(
        _md_table(["f [Hz]", *[f"{x:g}" for x in f]],
                  [["busctrl: magnitude of Wk", *[f"{x:.3f}" for x in w]],
                   ["ISO 2631-1 Table 3", *[f"{x:.3f}" for x in iso.values()]]]), "utf-8")


def cli_reference(out: Path) -> None:
    """``busctrl --help`` and every subcommand's ``--help``, as Markdown code blocks."""
    import argparse
    import os

    from busctrl.cli import build_parser

    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal width; fix it for the page
    try:
        parser = build_parser()
        parts = ["```text", parser.format_help().rstrip(), "```", ""]
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        for name, subparser in sorted(sub.choices.items()):
            parts += [f"## `busctrl {name}`", "", "```text", subparser.format_help().rstrip(), "```", ""]
    finally:
        if saved is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = saved
    (out / "cli.md").write_text("\n".join(parts), "utf-8")


def api_toplevel(out: Path) -> None:
    """A table of the names ``busctrl`` exports and where each is documented (reST list-table)."""
    import importlib
    import inspect
    import pkgutil

    import busctrl

    modules = [importlib.import_module(m.name) for m in pkgutil.walk_packages(busctrl.__path__, "busctrl.")
               if not m.name.rsplit(".", 1)[-1].startswith("_") and ".cli." not in m.name]
    lines = [".. list-table::", "   :header-rows: 1", "   :widths: 30 70", "", "   * - name", "     - documented as"]
    for name in busctrl.__all__:
        obj = getattr(busctrl, name)
        if inspect.isclass(obj):
            ref = f":class:`{obj.__module__}.{obj.__qualname__}`"
        elif inspect.isfunction(obj):
            ref = f":func:`{obj.__module__}.{obj.__qualname__}`"
        else:
            home = next((m.__name__ for m in modules if name in getattr(m, "__all__", ()) and getattr(m, name) is obj),
                        None)
            ref = f":data:`{home}.{name}`" if home else "``busctrl." + name + "``"
        lines += [f"   * - ``busctrl.{name}``", f"     - {ref}"]
    (out / "api_toplevel.rst").write_text("\n".join(lines) + "\n", "utf-8")


def generate(app) -> None:
    out = Path(app.srcdir) / OUT_DIR_NAME
    out.mkdir(exist_ok=True)
    dof_figure(out / "dof.png")
    block_diagram(out / "block_diagram.png")
    tables(out)
    reproduction_tables(out)
    theory_tables(out)
    cli_reference(out)
    api_toplevel(out)


def setup(app):
    # Before autosummary (priority 500) so that generated files exist when pages are read.
    app.connect("builder-inited", generate, priority=100)
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True}


if __name__ == "__main__":  # python docs/_ext/busctrl_docgen.py OUT_DIR [--svg]: the same files, outside Sphinx
    import sys

    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / OUT_DIR_NAME
    target.mkdir(parents=True, exist_ok=True)
    suffix = ".svg" if "--svg" in sys.argv else ".png"
    dof_figure(target / f"dof{suffix}")
    block_diagram(target / f"block_diagram{suffix}")
    tables(target)
    reproduction_tables(target)
    theory_tables(target)
    cli_reference(target)
    api_toplevel(target)
    print(f"wrote {sorted(p.name for p in target.iterdir())} to {target}")
