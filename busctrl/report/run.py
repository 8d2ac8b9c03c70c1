"""Run report sections in this process: each one's text, numbers and figures, or why it could not be computed.

A section is a module (or any object) with ``ORDER``, ``TITLE`` and ``build(ctx) -> str``
(see :mod:`busctrl.report.context`). :func:`run_sections` runs some in order on one
:class:`~busctrl.report.context.ReportContext` and keeps each one's output apart
(:class:`SectionOutput`). A section that raises an :class:`Exception` never costs the
others their work: it is kept as one paragraph saying that it could not be computed and
why (:func:`reason`), without numbers or figures.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import sys
import time
import types
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from tqdm import tqdm

from busctrl.model.parameters import BusParameters
from busctrl.report.context import FigureRecord, ReportContext
from busctrl.report.markdown import escape_inline

__all__ = ["SectionOutput", "section_name", "is_importable", "section_groups", "reason", "not_computed_output",
           "run_sections"]

#: Errors a section may raise because of user-supplied bus parameters (a singular matrix, an unstable or
#: undamped system, a range that collapses); with such parameters the paragraph that replaces the section
#: says so ("could not be computed with these bus parameters").
_COMPUTATION_ERRORS: tuple[type[BaseException], ...] = (ValueError, ArithmeticError, RuntimeWarning)


@dataclass(frozen=True)
class SectionOutput:
    """What one section gave.

    Attributes
    ----------
    name : str
        The section's module name, last part (``paper_table4``).
    title : str
        Its heading.
    body : str
        Its Markdown text (or the paragraph saying it could not be computed).
    records : dict
        The numbers it recorded.
    figures : tuple of FigureRecord
        The figures it saved.
    seconds : float
        Its run time [s].
    not_computed : str or None
        Why it could not be computed; None if it was.
    """

    name: str
    title: str
    body: str
    records: dict[str, Any]
    figures: tuple[FigureRecord, ...]
    seconds: float
    not_computed: str | None = None


def section_name(mod: Any) -> str:
    """The last part of a section's module name (``busctrl.report.sections.errata`` -> ``errata``)."""
    return getattr(mod, "__name__", str(mod)).rsplit(".", 1)[-1]


def is_importable(mod: Any) -> bool:
    """Whether ``mod`` is a module another process can import by its name (and so run in a worker)."""
    return isinstance(mod, types.ModuleType) and importlib.util.find_spec(mod.__name__) is not None


def section_groups(mods: Sequence[Any]) -> list[list[Any]]:
    """The sections by group (module attribute ``GROUP``; a section without one is a group of its own), in order."""
    groups: dict[str, list[Any]] = {}
    for m in mods:
        groups.setdefault(getattr(m, "GROUP", None) or f"__{section_name(m)}", []).append(m)
    return list(groups.values())


def reason(exc: BaseException) -> str:
    """Why a section could not be computed, in one line: the exception's type and its message's first line."""
    lines = str(exc).strip().splitlines()
    text = " ".join(lines[0].split()).rstrip(".") if lines else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _not_computed_text(why: str, *, with_params: bool = False) -> str:
    """The paragraph written in place of a section that could not be computed."""
    because = " with these bus parameters" if with_params else ""
    return f"**This section could not be computed{because}:** {escape_inline(why)}.\n"


def not_computed_output(name: str, title: str, why: str, seconds: float = 0.0, *,
                        with_params: bool = False) -> SectionOutput:
    """A section that could not be computed: the paragraph saying why, no numbers, no figures.

    Parameters
    ----------
    name, title : str
        The section's name (:func:`section_name`) and heading.
    why : str
        The reason, one line (e.g. :func:`reason` of the exception).
    seconds : float
        Time spent on it [s].
    with_params : bool
        Say that it could not be computed *with these bus parameters* (user-supplied ones).

    Returns
    -------
    SectionOutput
    """
    return SectionOutput(name, title, _not_computed_text(why, with_params=with_params), {}, (), seconds, why)


def run_sections(mods: Sequence[Any], ctx: ReportContext, progress: bool,
                 notify: Callable[[str], object] | None = None) -> list[SectionOutput]:
    """Run ``mods`` in order on ``ctx``; each section's own records and figures are kept apart.

    A section that raises an :class:`Exception` (or returns something other than a ``str``)
    is kept as a paragraph saying it could not be computed and why (:func:`reason`); its
    records, figures and open matplotlib figures are dropped, and the next section runs.
    ``KeyboardInterrupt`` (and so :class:`~busctrl.report.build.ReportStopped`) propagates.

    Parameters
    ----------
    mods : sequence of modules
        The sections, in the order to run them.
    ctx : ReportContext
        Shared by them (their :meth:`~ReportContext.cached` values too).
    progress : bool
        Show a tqdm bar. Without it no tqdm bar is made at all (in a worker process, tqdm's
        default lock would be a named semaphore; see :func:`busctrl.parallel.init_worker`).
    notify : callable, optional
        Called with each section's name after it ran, for a progress display elsewhere.

    Returns
    -------
    list of SectionOutput
        One per section, in order.
    """
    user_params = ctx.params != BusParameters()
    outputs = []
    with contextlib.ExitStack() as stack:
        bar = stack.enter_context(tqdm(total=len(mods), desc="busctrl reproduce", unit="section")) \
            if progress else None
        for mod in mods:
            name = section_name(mod)
            if bar is not None:
                bar.set_postfix_str(name)
            outputs.append(_run_one(mod, name, ctx, user_params))
            if bar is not None:
                bar.update(1)
            if notify is not None:
                notify(name)
    return outputs


def _run_one(mod: Any, name: str, ctx: ReportContext, user_params: bool) -> SectionOutput:
    """Run one section on ``ctx``: its output, or (it raised) why not, with what it left in ``ctx`` undone."""
    n_records, n_figures = len(ctx.records), len(ctx.figures)
    open_figures = _open_figures()
    t0 = time.perf_counter()
    try:
        body = mod.build(ctx)
        if not isinstance(body, str):
            raise TypeError(f"the section returned {type(body).__name__} instead of its text")
    except Exception as exc:
        for key in list(ctx.records)[n_records:]:
            del ctx.records[key]
        for fig in ctx.figures[n_figures:]:
            with contextlib.suppress(OSError):
                os.unlink(ctx.out_dir / fig.filename)
        del ctx.figures[n_figures:]
        _close_figures_except(open_figures)
        return not_computed_output(name, mod.TITLE, reason(exc), time.perf_counter() - t0,
                                   with_params=user_params and isinstance(exc, _COMPUTATION_ERRORS))
    records = dict(list(ctx.records.items())[n_records:])
    return SectionOutput(name, mod.TITLE, body, records, tuple(ctx.figures[n_figures:]), time.perf_counter() - t0)


def _open_figures() -> set[int]:
    """The numbers of the open matplotlib figures (none if pyplot is not loaded)."""
    plt = sys.modules.get("matplotlib.pyplot")
    return set(plt.get_fignums()) if plt is not None else set()


def _close_figures_except(keep: set[int]) -> None:
    """Close the matplotlib figures opened since :func:`_open_figures` gave ``keep``."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        for num in set(plt.get_fignums()) - keep:
            plt.close(num)
