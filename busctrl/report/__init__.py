"""The ``busctrl reproduce`` report: sections, Markdown and self-contained HTML.

See :mod:`busctrl.report.context` for the section plug-in interface and
:mod:`busctrl.report.build` for writing a report folder.
"""

from busctrl.report.context import ReportContext

__all__ = ["ReportContext"]
