"""Put the sections' outputs together: their numbers and figures in one context, and the report's Markdown.

Sections run in different worker processes cannot see each other's numbers and figures;
:func:`merge` finds the clashes (one figure file saved by two sections, one number
recorded twice) and makes the sections concerned not computed. :func:`renderable` does
the same for a section whose text cannot be shown, :func:`remove_unclaimed_figures`
deletes what sections that could not be computed left behind, and :func:`report_markdown`
writes the report: its head (naming the sections not computed), the contents, every
section, the build times.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import stat
from collections.abc import Sequence
from pathlib import Path

import busctrl
from busctrl.model.parameters import BusParameters
from busctrl.report.context import FigureRecord, ReportContext
from busctrl.report.markdown import escape_inline, heading_anchor, markdown_to_html
from busctrl.report.run import SectionOutput, not_computed_output, reason

__all__ = ["PAPER_TITLE", "utc_now", "merge", "renderable", "remove_unclaimed_figures", "report_markdown"]

PAPER_TITLE = ("Design of optimum vibration absorbers for a bus vehicle to suppress unwanted vibrations "
               "against harmonic and random road excitations")


def utc_now() -> str:
    """The time now, UTC, to the second (``2026-05-09 07:35:25 UTC``)."""
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")


def merge(outputs: list[SectionOutput], ctx: ReportContext) -> list[SectionOutput]:
    """Put the sections' numbers and figures into ``ctx``; return the outputs, conflicting ones as not computed.

    A figure file saved by two sections (one overwrote the other's) makes both not
    computed; a number recorded by an earlier section, or under the report's own prefix
    ``report.``, makes the later section not computed.

    Parameters
    ----------
    outputs : list of SectionOutput
        Every section's output, in report order.
    ctx : ReportContext
        The report's context; receives the records and figures of the sections kept.

    Returns
    -------
    list of SectionOutput
        ``outputs``, with the conflicting ones replaced by not-computed outputs.
    """
    savers: dict[str, list[str]] = {}
    for o in outputs:
        for fig in o.figures:
            savers.setdefault(fig.filename, []).append(o.name)
    recorded_by: dict[str, str] = {}
    merged = []
    for o in outputs:
        why = None
        shared = next((f.filename for f in o.figures if len(savers[f.filename]) > 1), None)
        key = next((k for k in o.records if k in recorded_by or k.startswith("report.")), None)
        if shared is not None:
            other = next(n for n in savers[shared] if n != o.name)
            why = f"it saves the figure {shared}, which the section {other!r} saves too"
        elif key is not None:
            why = (f"it records {key!r}, which the section {recorded_by[key]!r} records too" if key in recorded_by
                   else f"it records {key!r}; names starting with 'report.' belong to the report itself")
        if why is not None:
            merged.append(not_computed_output(o.name, o.title, why, o.seconds))
            continue
        for k, value in o.records.items():
            ctx.records[k] = value
            recorded_by[k] = o.name
        ctx.figures.extend(o.figures)
        merged.append(o)
    return merged


def renderable(output: SectionOutput, folder: Path) -> SectionOutput:
    """``output``, or not computed if its Markdown cannot be converted (an image that is not in ``folder``)."""
    if output.not_computed is not None:
        return output
    try:
        markdown_to_html(output.body, base_dir=folder)
    except Exception as exc:
        return not_computed_output(output.name, output.title, f"its text could not be shown ({reason(exc)})",
                                   output.seconds)
    return output


def remove_unclaimed_figures(folder: Path, figures: Sequence[FigureRecord], markdown: str) -> None:
    """Delete PNG files in the (temporary) ``folder`` that no written section saved or shows.

    They are what sections that could not be computed left behind: a worker process
    that died in the middle of a section, or two sections saving the same file.
    """
    claimed = {f.filename for f in figures}
    for name in os.listdir(folder):
        if name.lower().endswith(".png") and name not in claimed and f"]({name})" not in markdown:
            with contextlib.suppress(OSError):
                if stat.S_ISREG(os.lstat(folder / name).st_mode):
                    os.unlink(folder / name)


def report_markdown(outputs: Sequence[SectionOutput], ctx: ReportContext, seconds: float) -> str:
    """The report's Markdown: the head, the contents, every section's body, the build times.

    Parameters
    ----------
    outputs : sequence of SectionOutput
        Every section, in report order; the head names those not computed, and why, before
        the contents.
    ctx : ReportContext
        The report's context (its bus parameters, seed and mode are stated in the head).
    seconds : float
        The build's time so far [s].

    Returns
    -------
    str
        Markdown.
    """
    not_computed = [(o.title, o.not_computed) for o in outputs if o.not_computed is not None]
    failed = {title for title, _ in not_computed}
    head = _head(ctx, seconds, len(outputs), not_computed) + _contents([o.title for o in outputs], failed)
    parts = ["\n".join(head) + "\n"]
    for o in outputs:
        parts.append(f"## {o.title}\n\n{o.body.strip()}\n")
    parts.append("## Build\n\n" + ReportContext.table(
        ["section", "time [s]"], [[o.name, o.seconds] for o in outputs], digits=3))
    return "\n".join(parts)


def _head(ctx: ReportContext, seconds: float, n_sections: int, not_computed: Sequence[tuple[str, str]]) -> list[str]:
    """The report's first lines: what it is, how it was made, and the sections not computed (title, reason)."""
    default = ctx.params == BusParameters()
    head = [
        "# busctrl: reproduction of the paper",
        "",
        f"*{PAPER_TITLE}*, reproduced from first principles by busctrl {busctrl.__version__} "
        f"(python-control) on {utc_now()}.",
        "",
        f"Bus parameters: {'the paper’s (Tables 1-3)' if default else 'user-supplied (--params)'}; "
        f"random-road seed {ctx.seed}; {'FAST MODE (tests only: coarse grids)' if ctx.fast else 'full report'}; "
        f"built in {seconds:.1f} s."
        + ("" if default else " The sentences of the text describe the paper's bus; with other parameters, "
           "trust the numbers and the figures, which are computed."),
        "",
        "Frequencies: the paper's figures and Table 4 label rad/s as Hz (see *Errata and discrepancies*); "
        "here every frequency axis is in rad/s with the equivalent Hz on a secondary axis.",
        "",
    ]
    if not_computed:
        n = len(not_computed)
        head += [f"**Incomplete report: {n} of {n_sections} section{'s' if n_sections != 1 else ''} could not be "
                 f"computed** (the other sections are complete):", ""]
        head += [f"- [{title}](#{heading_anchor(title)}): {escape_inline(why)}." for title, why in not_computed]
        head += [""]
    return head


def _contents(titles: Sequence[str], failed: set[str]) -> list[str]:
    """The list of contents, the sections not computed marked so."""
    return ["## Contents", ""] + [f"- [{title}](#{heading_anchor(title)})"
                                  + (" (not computed)" if title in failed else "") for title in titles]
