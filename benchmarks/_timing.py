"""Timing helper shared by the benchmarks."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def best_time(func: Callable[[], Any], *, repeat: int = 5, min_total: float = 0.2) -> tuple[float, Any]:
    """Best wall-clock time [s] of ``func()`` over ``repeat`` runs (more if they are fast), and its result."""
    best, result, total, runs = float("inf"), None, 0.0, 0
    while runs < repeat or total < min_total:
        start = time.perf_counter()
        result = func()
        elapsed = time.perf_counter() - start
        best, total, runs = min(best, elapsed), total + elapsed, runs + 1
        if runs >= 50:
            break
    return best, result
