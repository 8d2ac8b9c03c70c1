"""Write a complete report folder, atomically.

:func:`build_report` runs every section of :mod:`busctrl.report.sections` (or the
ones given) into a fresh temporary folder *next to* the target, writes ``report.md``,
the self-contained ``report.html``, ``numbers.json`` (every recorded number) and the
marker file :data:`MARKER`, and only then moves the folder into place. A section that
raises aborts the whole report: the temporary folder is removed, an existing report at
the target is left untouched, and :class:`ReportSectionError` names the section.

An existing target is replaced only if it is a busctrl report (it holds
:data:`MARKER`) or an empty folder; anything else is refused with ``FileExistsError``.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import shutil
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from busctrl.parameters import BusParameters
from busctrl.report.context import ReportContext
from busctrl.report.markdown import html_document

__all__ = ["MARKER", "REPORT_FILES", "ReportResult", "ReportSectionError", "build_report", "is_report_folder"]

#: Marker file identifying a folder written by ``busctrl reproduce``.
MARKER = ".busctrl-report"
#: Files every report folder holds besides the figures.
REPORT_FILES: tuple[str, ...] = ("report.md", "report.html", "numbers.json", MARKER)

PAPER_TITLE = ("Design of optimum vibration absorbers for a bus vehicle to suppress unwanted vibrations "
               "against harmonic and random road excitations")


class ReportSectionError(RuntimeError):
    """A report section raised; the message names the section, the cause is chained."""


@dataclass(frozen=True)
class ReportResult:
    """What :func:`build_report` wrote.

    Attributes
    ----------
    path : pathlib.Path
        The report folder.
    records : dict
        Every number recorded by the sections (also in ``numbers.json``).
    figures : tuple of str
        PNG file names, in order.
    seconds : float
        Wall-clock time of the build [s].
    section_seconds : dict of str to float
        Time per section [s].
    """

    path: Path
    records: dict[str, Any]
    figures: tuple[str, ...]
    seconds: float
    section_seconds: dict[str, float]


def is_report_folder(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a folder written by :func:`build_report` (holds :data:`MARKER`)."""
    return (Path(path) / MARKER).is_file()


def _check_target(out: Path) -> None:
    if not out.exists() and not out.is_symlink():
        return
    if not out.is_dir() or out.is_symlink():
        raise FileExistsError(f"{out}: exists and is not a folder; refusing to overwrite it")
    if not is_report_folder(out) and any(out.iterdir()):
        raise FileExistsError(f"{out}: exists and is not a busctrl report (no {MARKER} file); refusing to "
                              "overwrite it, choose another --out")


def build_report(
    out: str | os.PathLike[str],
    *,
    params: BusParameters | None = None,
    seed: int = 2024,
    fast: bool = False,
    progress: bool = True,
    sections: Sequence[Any] | None = None,
) -> ReportResult:
    """Build the report into folder ``out``.

    Parameters
    ----------
    out : path
        Target folder; created, or replaced if it is an earlier report or empty.
    params : BusParameters, optional
        The bus (the paper's by default).
    seed : int
        Seed of every random road realisation (:attr:`ReportContext.seed`).
    fast : bool
        Coarser grids and shorter records, for tests only.
    progress : bool
        Show a tqdm progress bar (on stderr) over the sections.
    sections : sequence of modules, optional
        Section objects with ``ORDER``, ``TITLE``, ``build``; by default those
        discovered in :mod:`busctrl.report.sections`.

    Returns
    -------
    ReportResult

    Raises
    ------
    FileExistsError
        ``out`` exists and is not a busctrl report (nor an empty folder).
    ReportSectionError
        A section raised; nothing is written at ``out``.
    """
    from tqdm import tqdm

    from busctrl.report.sections import discover_sections

    start = time.perf_counter()
    out = Path(out).absolute()
    _check_target(out)
    mods = list(discover_sections() if sections is None else sorted(sections, key=lambda m: m.ORDER))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        ctx = ReportContext(tmp, params=BusParameters() if params is None else params, seed=seed, fast=fast)
        bodies: list[tuple[str, str]] = []
        timing: dict[str, float] = {}
        with tqdm(mods, desc="busctrl reproduce", unit="section", disable=not progress) as bar:
            for mod in bar:
                name = getattr(mod, "__name__", str(mod)).rsplit(".", 1)[-1]
                bar.set_postfix_str(name)
                t0 = time.perf_counter()
                try:
                    body = mod.build(ctx)
                except Exception as exc:
                    raise ReportSectionError(f"report section {name!r} ({mod.TITLE}) failed: "
                                             f"{type(exc).__name__}: {exc}") from exc
                if not isinstance(body, str):
                    raise ReportSectionError(f"report section {name!r} returned {type(body).__name__}, not str")
                timing[name] = time.perf_counter() - t0
                bodies.append((mod.TITLE, body))
        seconds = time.perf_counter() - start
        markdown = _assemble(bodies, ctx, seconds, timing)
        (tmp / "report.md").write_text(markdown, encoding="utf-8")
        (tmp / "report.html").write_text(html_document(markdown, title="busctrl: reproduction of the paper",
                                                       base_dir=tmp), encoding="utf-8")
        (tmp / "numbers.json").write_text(json.dumps(ctx.records, indent=1, allow_nan=True), encoding="utf-8")
        (tmp / MARKER).write_text(json.dumps({"generator": "busctrl reproduce", "seed": seed, "fast": fast,
                                              "written_utc": _now()}) + "\n", encoding="utf-8")
        _move_into_place(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ReportResult(out, dict(ctx.records), tuple(f.filename for f in ctx.figures),
                        time.perf_counter() - start, timing)


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")


def _move_into_place(tmp: Path, out: Path) -> None:
    if not out.exists():
        os.replace(tmp, out)
        return
    _check_target(out)  # re-check: it may have changed while the report was built
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
    os.rmdir(old)
    os.replace(out, old)
    try:
        os.replace(tmp, out)
    except BaseException:
        os.replace(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _assemble(bodies: list[tuple[str, str]], ctx: ReportContext, seconds: float, timing: dict[str, float]) -> str:
    import busctrl

    default = ctx.params == BusParameters()
    head = [
        "# busctrl: reproduction of the paper",
        "",
        f"*{PAPER_TITLE}*, reproduced from first principles by busctrl {busctrl.__version__} "
        f"(python-control) on {_now()}.",
        "",
        f"Bus parameters: {'the paper’s (Tables 1-3, per MODEL.md)' if default else 'user-supplied (--params)'}; "
        f"random-road seed {ctx.seed}; {'FAST MODE (tests only: coarse grids)' if ctx.fast else 'full report'}; "
        f"built in {seconds:.1f} s."
        + ("" if default else " The sentences of the text describe the paper's bus; with other parameters, "
           "trust the numbers and the figures, which are computed."),
        "",
        "Frequencies: the paper's figures and Table 4 label rad/s as Hz (see *Errata and discrepancies*); "
        "here every frequency axis is in rad/s with the equivalent Hz on a secondary axis.",
        "",
        "## Contents",
        "",
    ]
    head += [f"- [{title}](#{_anchor(title)})" for title, _ in bodies]
    parts = ["\n".join(head) + "\n"]
    for title, body in bodies:
        parts.append(f"## {title}\n\n{body.strip()}\n")
    parts.append("## Build\n\n" + ReportContext.table(
        ["section", "time [s]"], [[k, v] for k, v in timing.items()], digits=3))
    return "\n".join(parts)


def _anchor(title: str) -> str:
    import re

    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")
