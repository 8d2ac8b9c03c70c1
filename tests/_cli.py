"""Shared check of the command line's refusals."""

from __future__ import annotations

from collections.abc import Sequence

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
