"""TOML files: reading one safely, writing one atomically.

Every file busctrl reads or writes (vehicle files, the flat ``[bus]`` parameter files,
absorber files) goes through :func:`read_toml` and :func:`write_atomic`: a missing,
oversized, non-UTF-8 or malformed file is refused with a :class:`~busctrl.ParameterError`
naming it, and a file is replaced only once its new content is complete on disk.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path
from typing import Any

from busctrl.errors import ParameterError

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = ["MAX_FILE_BYTES", "read_toml", "write_atomic", "toml_string"]

#: Largest parameter, vehicle or absorber file read [bytes]; a larger one (or an endless
#: device such as /dev/zero) is refused after reading this much.
MAX_FILE_BYTES = 4 * 1024 * 1024


def read_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and parse a TOML file of at most :data:`MAX_FILE_BYTES`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ParameterError
        If the file is missing, a folder, unreadable, too large, not UTF-8 or not valid
        TOML; the message names ``path`` (and, for a bad byte, its line).
    """
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):  # an int would be a file descriptor
        raise ParameterError(f"path = {path!r}: expected a file name (str or os.PathLike), got {type(path).__name__}")
    if os.fspath(path) == "":
        raise ParameterError("'': an empty file name; give the path of a TOML file")
    try:
        # O_NONBLOCK: opening a FIFO with no writer must not block; only regular files are read
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with open(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                if stat.S_ISDIR(os.fstat(fh.fileno()).st_mode):
                    raise IsADirectoryError
                raise ParameterError(f"{path}: not a regular file (a FIFO, device or socket); give a TOML file")
            raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such parameter file") from None
    except IsADirectoryError:
        raise ParameterError(f"{path}: is a folder, not a parameter file") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read ({exc.strerror})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ParameterError(f"{path}: more than {MAX_FILE_BYTES} bytes; a parameter file is a short TOML text")
    if raw.startswith(b"\xef\xbb\xbf"):
        raise ParameterError(f"{path}: starts with a UTF-8 byte-order mark (BOM), which TOML does not allow; "
                             "save the file as UTF-8 without BOM")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ParameterError(f"{path}: not a UTF-8 text file (byte 0x{raw[exc.start]:02x} on line {line}); "
                             "TOML files are UTF-8: save it as UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from None


def write_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same folder and a rename.

    A new file gets the mode ``0666 & ~umask`` (as ``open`` would give it); an existing
    file keeps its mode. A symlink is followed: its target is replaced, the link stays.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (its folder must exist).
    text : str
        The whole content, written as UTF-8.

    Raises
    ------
    ParameterError
        If the folder does not exist, ``path`` is a folder, or the file cannot be written;
        the message names ``path``.
    """
    target = Path(os.path.realpath(path))  # write through a symlink onto its target
    if target.is_dir():
        raise ParameterError(f"{path}: is a folder; give a file name")
    if not target.parent.is_dir():
        raise ParameterError(f"{path}: the folder {target.parent} does not exist")
    try:
        mode = target.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as exc:
        raise ParameterError(f"{path}: cannot write ({exc.strerror})") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def toml_string(text: str) -> str:
    """``text`` as a TOML basic string: quoted, with backslash, quote and newline escaped.

    Parameters
    ----------
    text : str
        Any one-line or multi-line text.

    Returns
    -------
    str
        The quoted TOML string, e.g. ``'"a \\"b\\""'`` for ``'a "b"'``.
    """
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'
