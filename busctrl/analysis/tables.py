"""Tables to files: a :class:`pandas.DataFrame` to Parquet or CSV, written atomically.

``busctrl sweep --out`` and :meth:`busctrl.SweepResult.to_file` write through
:func:`write_table`; :func:`check_table_path` refuses a bad path before anything is computed.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any

from busctrl.errors import ParameterError

__all__ = ["write_table", "check_table_path"]


def write_table(df: Any, path: str | os.PathLike[str], *, what: str = "out") -> None:
    """Write a DataFrame to ``FILE.parquet`` (pyarrow) or ``FILE.csv``, atomically.

    The table goes to a temporary file in the same folder, which is then renamed over
    ``path``; an error leaves nothing at ``path`` (and no temporary file).

    Parameters
    ----------
    df : pandas.DataFrame
        The table (its index is not written).
    path : str or os.PathLike
        Ending in ``.parquet`` or ``.csv`` (:func:`check_table_path`).
    what : str
        The argument's name in error messages.
    """
    target = check_table_path(path, what=what)
    folder = os.path.dirname(os.path.abspath(target))
    suffix = os.path.splitext(target)[1].lower()
    fd, tmp = tempfile.mkstemp(prefix=".sweep-", suffix=suffix, dir=folder)
    os.close(fd)
    try:
        if suffix == ".csv":
            df.to_csv(tmp, index=False)
        else:
            df.to_parquet(tmp, index=False, engine="pyarrow")
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def check_table_path(path: str | os.PathLike[str], *, what: str = "out") -> str:
    """Refuse an output path that is a folder, lies in a missing folder, or is not .parquet/.csv.

    Parameters
    ----------
    path : str or os.PathLike
        Where a table is to be written.
    what : str
        The argument's name in error messages (``"--out"`` on the command line).

    Returns
    -------
    str
        ``path`` as a string.

    Raises
    ------
    ParameterError
        Naming ``what`` and what is wrong with the path.
    """
    text = os.fspath(path)
    if text.endswith(os.sep) or os.path.isdir(text):
        raise ParameterError(f"{what} {text!r}: is a folder; give a file name such as "
                             f"{os.path.join(text, 'sweep.parquet')}")
    if os.path.splitext(text)[1].lower() not in (".parquet", ".csv"):
        raise ParameterError(f"{what} {text!r}: expected a file name ending in .parquet or .csv")
    folder = os.path.dirname(os.path.abspath(text))
    if not os.path.isdir(folder):
        raise ParameterError(f"{what} {text!r}: the folder {folder} does not exist")
    return text
