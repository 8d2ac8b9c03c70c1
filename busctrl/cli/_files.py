"""Output files of the command line: one safe way to write ``--out``, ``--save`` and ``--save-params``.

Every file a command writes for the user goes through :func:`check_output` (before any
work: a bad path must not cost a whole computation, and the message names the user's
path, never a temporary file) and :func:`write_output` (after it). Together they

- never overwrite an input of the same command (``--params``, ``--absorbers``): the
  paths are compared resolved (symlinks followed) and by inode;
- never replace a file the user may not write (a write-protected file: ``os.replace``
  would replace it all the same, since only the folder's permission counts for a
  rename; a file with no write permission bit at all counts as protected even for
  root, whom ``access`` always allows), nor a non-regular file (a FIFO, a device);
- write through a symlink: its target is replaced atomically (a temporary file in the
  *target's* folder, then a rename), the link stays a link pointing where it pointed;
- give a new file the mode ``open`` would give it (``0o666 & ~umask``; not the 0600 of a
  temporary file) and keep an existing file's mode;
- never replace a complete earlier result with a partial one: partial results (an
  interrupted sweep) go beside it, as ``NAME.partial.EXT`` (:func:`partial_path`).
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Callable, Iterable

from busctrl.errors import ParameterError

__all__ = ["check_output", "check_same_output", "write_output", "partial_path", "new_file_mode"]


def new_file_mode() -> int:
    """The mode a file made by ``open(path, "w")`` gets: ``0o666 & ~umask``."""
    try:  # Linux >= 4.7: read the umask without changing it (os.umask is process-wide, not thread-safe)
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def partial_path(path: str) -> str:
    """Where partial results of ``path`` go: ``X.parquet`` -> ``X.partial.parquet`` (beside it)."""
    root, ext = os.path.splitext(path)
    return f"{root}.partial{ext}"


def check_same_output(a: str, b: str) -> bool:
    """Whether two output paths name one file (resolved, or the same inode if both exist)."""
    return _same_file(a, b)


def _same_file(a: str, b: str) -> bool:
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)  # hard links: the same inode under another name
    except OSError:
        return False


def check_output(path: str, option: str, *, inputs: Iterable[tuple[str, str | None]] = (),
                 example: str = "out.toml") -> str:
    """Refuse an output path that would lose data or cannot be written, before any work.

    Parameters
    ----------
    path : str
        The output file as the user wrote it.
    option : str
        Its option (``"--out"``), named in the message.
    inputs : iterable of (option, path or None)
        The command's input files (e.g. ``[("--params", args.params)]``); ``None`` and
        names that are not existing files (a shipped example's name) are skipped.
    example : str
        A file name suggested when ``path`` is a folder.

    Returns
    -------
    str
        ``path``.

    Raises
    ------
    ParameterError
        ``path`` is a folder, lies in a missing or unwritable folder, is an input of the
        command, is write-protected or is not a regular file. One line, naming ``path``.
    """
    text = os.fspath(path)
    if text == "":
        raise ParameterError(f"{option} '': give a file name such as {example}")
    if text.endswith(os.sep) or os.path.isdir(text):
        raise ParameterError(f"{option} {text!r}: is a folder; give a file name such as {os.path.join(text, example)}")
    for name, value in inputs:
        if value is not None and os.path.isfile(value) and os.path.exists(text) and _same_file(text, value):
            raise ParameterError(f"{option} {text!r}: is also this command's {name} file; writing it would replace "
                                 "the input: choose another file name")
    target = os.path.realpath(text)  # a symlink is written through: its target is what is replaced
    folder = os.path.dirname(target)
    if not os.path.isdir(folder):
        raise ParameterError(f"{option} {text!r}: the folder {os.path.dirname(os.path.abspath(text))} does not exist")
    if os.path.lexists(target):
        mode = os.stat(target).st_mode if os.path.exists(target) else 0
        if not stat.S_ISREG(mode):
            raise ParameterError(f"{option} {text!r}: exists and is not a regular file; give a file name")
        if not os.access(target, os.W_OK) or not mode & 0o222:  # no write bit: protected, even from root
            raise ParameterError(f"{option} {text!r}: is write-protected; busctrl does not replace a file you may "
                                 "not write (make it writable or choose another file name)")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError(f"{option} {text!r}: cannot create files in the folder {folder} (permission denied)")
    return text


def write_output(path: str, write: Callable[[str], object], *, option: str, partial: bool = False,
                 inputs: Iterable[tuple[str, str | None]] = ()) -> str:
    """Write an output file safely (see the module notes); return the path written.

    Parameters
    ----------
    path : str
        The output file as the user wrote it (checked by :func:`check_output` again).
    write : callable
        ``write(tmp_path)`` writes the whole file to ``tmp_path`` (a name in the target's
        folder ending like ``path``, e.g. ``.NAME.XXXX.tmp.parquet``).
    option : str
        The option, for messages.
    partial : bool
        The result is incomplete: it goes to :func:`partial_path` beside ``path``, never over it.
    inputs : iterable of (option, path or None)
        As :func:`check_output`.

    Returns
    -------
    str
        The path written (``path``, or its partial name).

    Raises
    ------
    ParameterError
        As :func:`check_output`, or the file could not be written (naming ``path``).
    """
    where = partial_path(path) if partial else path
    check_output(where, option, inputs=inputs)
    target = os.path.realpath(where)
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        mode = new_file_mode()
    name = os.path.basename(target)
    ext = os.path.splitext(name)[1]
    try:
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(target), prefix=f".{name}.", suffix=f".tmp{ext}")
    except OSError as exc:
        raise ParameterError(f"{option} {where!r}: cannot write ({exc.strerror})") from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as exc:
        raise ParameterError(f"{option} {where!r}: cannot write ({exc.strerror or exc})") from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
    return where
