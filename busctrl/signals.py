"""Selecting a system's signals by name."""

from __future__ import annotations

from collections.abc import Sequence

from busctrl.errors import ParameterError

__all__ = ["signal_indices"]


def signal_indices(labels: Sequence[str], wanted: Sequence[str] | str | None, kind: str,
                   sysname: str) -> list[int]:
    """Positions of the signals ``wanted`` among ``labels`` (all of them for ``None``).

    Parameters
    ----------
    labels : sequence of str
        A system's ``input_labels``, ``output_labels`` or ``state_labels``.
    wanted : str, sequence of str or None
        The names asked for, in the order wanted.
    kind : str
        ``"input"``, ``"output"``, ... for the error message.
    sysname : str
        The system's name, for the error message.

    Raises
    ------
    ParameterError
        Naming every missing signal and listing the available ones.
    """
    labels = list(labels)
    if wanted is None:
        return list(range(len(labels)))
    if isinstance(wanted, str):
        wanted = [wanted]
    missing = [w for w in wanted if w not in labels]
    if missing:
        raise ParameterError(f"{kind}(s) {missing} not in system {sysname!r}; available: {labels}")
    return [labels.index(w) for w in wanted]
