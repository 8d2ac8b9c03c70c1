"""The report-section plug-in interface: :class:`ReportContext`.

``busctrl reproduce`` builds its report from *sections*. A section is a module
``busctrl/report/sections/<name>.py`` (names starting with ``_`` are ignored) that
defines three names:

``ORDER: int``
    Position in the report, ascending. Ranges in use: 10-49 the paper's own content,
    50-59 "Beyond the paper" (``beyond.py``), 60-69 "Strategy comparison"
    (``strategies.py``), 90-99 errata and appendices.
``TITLE: str``
    The section heading. The report writes it as a level-2 Markdown heading
    (``## TITLE``); the section itself should use ``###`` and deeper.
``build(ctx: ReportContext) -> str``
    Returns the section's Markdown body. Figures go through :meth:`ReportContext.save_figure`,
    every number the text or a table states goes through :meth:`ReportContext.record`
    (tests compare those values with the library's), tables may use
    :meth:`ReportContext.table`. A section that raises is written as not computed (with
    the reason) while the other sections are kept, and ``busctrl reproduce`` exits with
    status 1: do not catch your own errors to "skip" content.

Optionally, ``GROUP: str``: sections of one group always run in one process, in order,
and share :meth:`ReportContext.cached` results; ``busctrl reproduce`` runs different
groups in parallel worker processes (a section without ``GROUP`` is a group of its
own). Results that another section needs must therefore be shared through a common
``GROUP``, or recomputed (deterministically) through ``cached`` in each.

The Markdown a section may emit is deliberately limited, so that the report's own
converter (:mod:`busctrl.report.markdown`) renders it in HTML: headings (``#``...),
paragraphs, ``-`` bullet lists, pipe tables (header row, ``|---|`` separator row),
images ``![alt](file.png)`` on their own line, inline ``**bold**``, ``*italic*``,
code between single backquotes, ``$...$`` (shown verbatim), and fenced code blocks
(three backquotes).

Example
-------
A minimal section module::

    ORDER = 55
    TITLE = "Beyond the paper"

    def build(ctx):
        import matplotlib.pyplot as plt
        value = ctx.record("beyond.h2.p1.reduction_percent", 42.0)
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1])
        image = ctx.save_figure(fig, "beyond_h2.png", "H2 design against eq. 24")
        return f"The H2 design cuts p1 by {value:.1f} %.\\n\\n{image}\\n"

Shared, expensive results (the bus models, the reproduced paper optimum) are
available through :meth:`ReportContext.cached`, so that several sections of one group
do not recompute them; the keys B's sections (group ``"paper"``) fill are listed in
:data:`SHARED_KEYS`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from busctrl.model.parameters import BusParameters
from busctrl.plain import plain

__all__ = ["SHARED_KEYS", "FigureRecord", "ReportContext"]

#: Keys of :meth:`ReportContext.cached` filled by B's own sections (build them through
#: the same key and you get the same object): ``"paper_design"`` is the
#: :class:`busctrl.design.paper.PaperDesignResult` of the default protocol, whose
#: ``.absorbers`` is the reproduced optimum (``dict`` seat -> ``Absorber``);
#: ``"paper_design_simultaneous"`` the same by the simultaneous protocol; ``"paper_road_profile"``
#: the report's :class:`busctrl.road.profiles.RoadProfile` (seed ``ctx.seed``).
SHARED_KEYS: tuple[str, ...] = ("paper_design", "paper_design_simultaneous", "paper_road_profile")

_FILENAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*\.png$")
_KEY = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$")


@dataclass(frozen=True)
class FigureRecord:
    """One saved figure: its file name inside the report folder and its caption."""

    filename: str
    caption: str


@dataclass
class ReportContext:
    """What a report section receives: where to write, what to compute on, and where to record.

    Parameters
    ----------
    out_dir : pathlib.Path
        The (temporary) folder the report is being written into. Sections write
        files only through :meth:`save_figure` (or, for other artefacts, directly into
        this folder under a name that starts with the section's module name).
    params : BusParameters
        The bus the report is about (the paper's by default).
    seed : int
        Seed for every random road realisation in the report; use :meth:`rng`.
    fast : bool
        ``True`` only in tests: sections may use coarser grids and shorter records.
        The ``busctrl reproduce`` command always builds the full report (``fast=False``).
    dpi : int
        Resolution of saved figures [dots per inch].

    Attributes
    ----------
    records : dict of str to object
        Every value passed to :meth:`record`, in insertion order; written to
        ``numbers.json`` in the report folder.
    figures : list of FigureRecord
        Every figure saved, in order.
    """

    out_dir: Path
    params: BusParameters = field(default_factory=BusParameters)
    seed: int = 2024
    fast: bool = False
    dpi: int = 110
    records: dict[str, Any] = field(default_factory=dict)
    figures: list[FigureRecord] = field(default_factory=list)
    _cache: dict[str, Any] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.out_dir = Path(self.out_dir)

    # ------------------------------------------------------------------ numbers
    def record(self, key: str, value: Any) -> Any:
        """Record a number (or a small list/dict of numbers) the report states, and return it.

        Parameters
        ----------
        key : str
            Unique dotted name, prefixed by the section, e.g. ``"paper.optimum.p1.stiffness_N_m"``.
            Letters, digits, ``_``, ``.``, ``-`` only.
        value : float, int, str, bool, list, dict or ndarray
            Stored as given (numpy scalars and arrays converted to Python numbers and lists).

        Returns
        -------
        The value as stored (so ``x = ctx.record("k", f(...))`` reads naturally).

        Raises
        ------
        ValueError
            If ``key`` is malformed or was already recorded (two sections claiming the
            same number is a bug).
        """
        if not isinstance(key, str) or not _KEY.match(key):
            raise ValueError(f"record key {key!r}: use letters, digits, '_', '.', '-'")
        if key in self.records:
            raise ValueError(f"record key {key!r} recorded twice")
        stored = plain(value)
        self.records[key] = stored
        return stored

    # ------------------------------------------------------------------ figures
    def save_figure(self, fig: Any, filename: str, caption: str) -> str:
        """Save a matplotlib figure as a PNG in the report folder, close it, return its Markdown.

        Parameters
        ----------
        fig : matplotlib.figure.Figure
            The figure; it is closed after saving.
        filename : str
            A plain file name ending in ``.png`` (no folders), unique in the report.
        caption : str
            One sentence saying what the figure shows; printed under the image.

        Returns
        -------
        str
            ``"![caption](filename)\\n\\n*caption*\\n"``, ready to insert in the section.
        """
        if not _FILENAME.match(filename):
            raise ValueError(f"figure filename {filename!r}: expected a plain name ending in .png")
        if any(f.filename == filename for f in self.figures):
            raise ValueError(f"figure filename {filename!r} saved twice")
        caption = " ".join(caption.split())
        try:
            fig.savefig(self.out_dir / filename, dpi=self.dpi, bbox_inches="tight")
        finally:
            plt.close(fig)
        self.figures.append(FigureRecord(filename, caption))
        return f"![{caption}]({filename})\n\n*{caption}*\n"

    # ------------------------------------------------------------------ helpers
    def cached(self, key: str, compute: Callable[[], Any]) -> Any:
        """Return ``compute()`` once per report: later calls with the same key reuse it."""
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    def rng(self, offset: int = 0) -> np.random.Generator:
        """A fresh ``numpy.random.default_rng(seed + offset)``, so each use is reproducible."""
        return np.random.default_rng(self.seed + offset)

    @staticmethod
    def table(headers: Sequence[str], rows: Iterable[Sequence[Any]], *, digits: int = 4,
              formats: Sequence[str | None] | None = None) -> str:
        """A Markdown pipe table; floats shown with ``digits`` significant digits.

        Parameters
        ----------
        headers : sequence of str
            Column headings (put units in them: ``"k [N/m]"``).
        rows : iterable of sequences
            Cells: str as is, int as is, float formatted with ``digits`` significant digits.
        digits : int
            Significant digits of float cells.
        formats : sequence of str or None, optional
            Per-column format spec overriding ``digits`` for numeric cells (``"+.1f"``).
        """
        def cell(v: Any) -> str:
            if isinstance(v, str):
                return v.replace("|", "\\|")
            if isinstance(v, (bool, np.bool_)):
                return str(bool(v))
            if isinstance(v, (int, np.integer)):
                return str(int(v))
            if isinstance(v, (float, np.floating)):
                return format_number(float(v), digits)
            return str(v)

        lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
        for r in rows:
            cells = [format(v, formats[j]) if formats is not None and formats[j] and isinstance(
                v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) else cell(v)
                for j, v in enumerate(r)]
            if len(cells) != len(headers):
                raise ValueError(f"table row {cells} has {len(cells)} cells, headers have {len(headers)}")
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"


def format_number(x: float, digits: int = 4) -> str:
    """``x`` with ``digits`` significant digits, no exponent for 1e-3 <= abs(x) < 1e6."""
    if not math.isfinite(x):
        return str(x)
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e6:
        decimals = max(digits - 1 - math.floor(math.log10(abs(x))), 0)
        return f"{x:.{decimals}f}"
    return f"{x:.{digits - 1}e}"
