"""Report sections, discovered automatically (see :mod:`busctrl.report.context`).

Each module here (names not starting with ``_``) defines ``ORDER``, ``TITLE`` and
``build(ctx) -> str``. :func:`discover_sections` imports them all and sorts them by
``ORDER``; a module that fails to import or lacks one of the three names is an error,
never silently skipped.
"""

from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType

__all__ = ["discover_sections"]


def discover_sections() -> list[ModuleType]:
    """Import every section module of this package, sorted by ``(ORDER, name)``.

    Raises
    ------
    ImportError
        A section module failed to import (the original error is chained).
    TypeError
        A section module lacks ``ORDER`` (int), ``TITLE`` (str) or a callable ``build``.
    """
    package = importlib.import_module(__name__)
    modules = []
    for info in pkgutil.iter_modules(package.__path__):
        if info.name.startswith("_"):
            continue
        try:
            module = importlib.import_module(f"{__name__}.{info.name}")
        except Exception as exc:
            raise ImportError(f"report section {info.name!r} failed to import: {exc}") from exc
        if not (isinstance(getattr(module, "ORDER", None), int) and isinstance(getattr(module, "TITLE", None), str)
                and callable(getattr(module, "build", None))):
            raise TypeError(f"report section {info.name!r} must define ORDER: int, TITLE: str and build(ctx) -> str")
        modules.append(module)
    return sorted(modules, key=lambda m: (m.ORDER, m.__name__))
