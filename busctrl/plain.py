"""Plain JSON types: the one conversion behind every JSON busctrl writes.

:func:`plain` turns results into what :func:`json.dump` takes: numpy scalars become
Python numbers and booleans, arrays and tuples become lists, mapping keys become strings,
and any object with an ``as_json()`` method (an :class:`~busctrl.model.absorber.Absorber`,
a result, even one that is also a mapping) is replaced by what that method returns. The command line's ``--json``, the
comparison's JSON and the report's ``numbers.json`` all go through it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["plain"]


def plain(obj: Any) -> Any:
    """``obj`` with plain JSON types only, recursively.

    Parameters
    ----------
    obj : any
        Mappings, lists, tuples, numpy arrays and scalars, objects with ``as_json()``,
        and plain Python values, nested in any way.

    Returns
    -------
    any
        The same structure built of ``dict`` (string keys), ``list``, ``float``, ``int``,
        ``bool``, ``str`` and ``None``; anything else is returned as it is.

    Examples
    --------
    >>> plain({"f_hz": np.array([0.5, 1.0]), 3: (np.float64(2.0), np.bool_(True))})
    {'f_hz': [0.5, 1.0], '3': [2.0, True]}
    """
    if callable(getattr(obj, "as_json", None)):  # before Mapping: a result that is a mapping says its own JSON
        return plain(obj.as_json())
    if isinstance(obj, Mapping):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, (np.bool_, np.integer, np.floating)):
        return obj.item()
    return obj
