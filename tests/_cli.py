"""Shared checks: the command line's refusals, and its JSON (or any dict of numbers) against the library's results."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pytest

from busctrl.cli import main


def assert_refused(capsys, argv: Sequence[str], *needles: str) -> str:
    """``busctrl argv`` exits with status 2 and one line on stderr holding every needle (no traceback)."""
    try:
        status = main(list(argv))
    except SystemExit as exc:  # argparse's own errors (bad option values)
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err
    return err


def assert_same_json(printed: Any, library: Any, *, rel: float = 1e-12, path: str = "") -> None:
    """``printed`` (parsed JSON) has the structure, keys and strings of ``library``, its numbers equal to ``rel``.

    The command and the test compute the same result twice in one process; the two can differ
    by round-off (BLAS kernels need not add in the same order on every call). The same holds for
    any two nested dicts/lists of numbers computed by two routes (e.g. a default argument and the
    same value given explicitly): pass them as ``printed`` and ``library``. Integers, strings and
    booleans are compared exactly; a float 0.0 in ``library`` must be exactly 0.0 (``abs=0``).
    """
    if isinstance(library, dict):
        assert isinstance(printed, dict) and printed.keys() == library.keys(), path
        for key, value in library.items():
            assert_same_json(printed[key], value, rel=rel, path=f"{path}.{key}")
    elif isinstance(library, (list, tuple)):
        assert isinstance(printed, list) and len(printed) == len(library), path
        for i, (a, b) in enumerate(zip(printed, library)):
            assert_same_json(a, b, rel=rel, path=f"{path}[{i}]")
    elif isinstance(library, float) and not isinstance(printed, bool):
        assert printed == pytest.approx(library, rel=rel, abs=0.0), path
    else:
        assert printed == library, path
