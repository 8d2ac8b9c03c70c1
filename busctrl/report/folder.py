"""A report folder: written to a temporary place, moved into place atomically, never deleting what it did not write.

The folder's shape: the files :data:`REPORT_FILES` and the figures, and the marker file
:data:`MARKER` (JSON, with the list of every file the report wrote), which makes it a
busctrl report (:func:`is_report_folder`).

- **Written aside.** :func:`new_partial_folder` makes the temporary folder *next to* the
  target (``.NAME.partial-*``), holding :data:`OWNER`, the building process.
- **Never delete what it did not write.** An existing target is replaced only if it is an
  empty folder, or a busctrl report whose marker (a regular file, not a symbolic link)
  lists every file in it; a folder with any other file (notes added to a report, a forged
  marker) is refused with ``FileExistsError`` (:func:`check_target`). Of the replaced
  report only the listed files are deleted.
- **Atomic replace.** :func:`move_into_place` replaces a report by two renames (``NAME`` ->
  ``.NAME.old-*``, then the temporary folder -> ``NAME``), shielded from ``SIGTERM``
  (:func:`busctrl.parallel.shielded_from_sigterm`).
- **Recovery from a dead build.** :func:`recover` undoes what a build that died left: a
  ``.NAME.old-*`` left by a dead process is moved back to ``NAME`` if ``NAME`` is missing
  (else removed), and ``.NAME.partial-*`` folders busctrl made (holding :data:`OWNER`) whose
  builder is dead are removed; a folder of that name without :data:`OWNER` is the user's and stays.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import stat
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

from busctrl.parallel import shielded_from_sigterm

__all__ = ["MARKER", "OWNER", "REPORT_FILES", "is_report_folder", "check_target", "recover", "new_partial_folder",
           "write_marker", "move_into_place", "process_start"]

#: Marker file identifying a folder written by ``busctrl reproduce``.
MARKER = ".busctrl-report"
#: File inside a temporary ``.NAME.partial-*`` folder: the PID (and start time) of the process building it.
OWNER = ".busctrl-owner"
#: Files every report folder holds besides the figures.
REPORT_FILES: tuple[str, ...] = ("report.md", "report.html", "numbers.json", MARKER)


def is_report_folder(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a folder written by :func:`busctrl.report.build.build_report`.

    It holds :data:`MARKER` as a regular file (not a symbolic link) with the list of the
    files the report wrote.

    Parameters
    ----------
    path : path
        The folder.

    Returns
    -------
    bool
        True for a report folder.
    """
    return Path(path).is_dir() and _read_marker(Path(path)) is not None


def _read_marker(folder: Path) -> dict[str, Any] | None:
    """The marker's contents, or None if it is missing, a symbolic link, or not a report's marker."""
    try:
        fd = os.open(folder / MARKER, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            return None
        text = f.read(1_000_000)
    try:
        marker = json.loads(text)
    except ValueError:
        return None
    files = marker.get("files") if isinstance(marker, dict) else None
    if (marker.get("generator") if isinstance(marker, dict) else None) != "busctrl reproduce" or not (
            isinstance(files, list) and all(isinstance(n, str) and _plain_name(n) for n in files)):
        return None
    return marker


def _plain_name(name: str) -> bool:
    return name not in ("", ".", "..") and "/" not in name and (os.altsep is None or os.altsep not in name) \
        and os.sep not in name


def _foreign_entries(folder: Path, marker: dict[str, Any]) -> list[str]:
    """Entries of a report folder its marker does not list (or that are not regular files)."""
    listed = {*marker["files"], MARKER, OWNER}
    foreign = []
    for name in sorted(os.listdir(folder)):
        if name not in listed or not stat.S_ISREG(os.lstat(folder / name).st_mode):
            foreign.append(name)
    return foreign


def check_target(out: Path) -> None:
    """Refuse a target that may not be replaced: anything but a missing or empty folder, or a report of only its files.

    Raises
    ------
    FileExistsError
        ``out`` is not a folder, or not a busctrl report (no valid :data:`MARKER`), or holds
        files its marker does not list.
    """
    if not out.exists() and not out.is_symlink():
        return
    if not out.is_dir() or out.is_symlink():
        raise FileExistsError(f"{out}: exists and is not a folder; refusing to overwrite it")
    if not os.listdir(out):
        return
    marker = _read_marker(out)
    if marker is None:
        raise FileExistsError(f"{out}: exists and is not a busctrl report (no valid {MARKER} file); refusing to "
                              "overwrite it, choose another --out")
    foreign = _foreign_entries(out, marker)
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise FileExistsError(f"{out}: holds files the report did not write ({shown}); refusing to overwrite it, "
                              "move them elsewhere or choose another --out")


def _remove_report(folder: Path) -> bool:
    """Delete a replaced report: only the files its marker lists, then the folder if empty.

    Returns False (and leaves the folder, with a warning) when anything else is in it.
    """
    marker = _read_marker(folder)
    names = [*marker["files"], OWNER, MARKER] if marker is not None else []
    for name in names:
        path = folder / name
        with contextlib.suppress(FileNotFoundError):
            if stat.S_ISREG(os.lstat(path).st_mode):
                os.unlink(path)
    try:
        os.rmdir(folder)
    except OSError:
        warnings.warn(f"{folder}: kept, it holds files the report did not write", stacklevel=3)
        return False
    return True


# ---------------------------------------------------------------- owners of temporary folders
def process_start(pid: int) -> str | None:
    """Start time of process ``pid`` (clock ticks since boot, Linux), to tell a reused PID.

    Parameters
    ----------
    pid : int
        A process ID.

    Returns
    -------
    str or None
        The start time as written in ``/proc/PID/stat``; None if unknown (no such process,
        not Linux).
    """
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return fields[19].decode() if len(fields) > 19 else None


def _alive(pid: int, start: str | None) -> bool:
    """Whether process ``pid`` (started at ``start``, if known) still runs (zombies do not)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
        if fields[0] in (b"Z", b"X") or (start is not None and fields[19].decode() != start):
            return False
    except (OSError, IndexError):
        pass
    return True


def _token() -> str:
    return f"{os.getpid()}-{process_start(os.getpid()) or 'x'}"


def recover(out: Path) -> None:
    """Undo what a build that died left next to ``out``: restore or clean ``.old-*``, clean ``.partial-*``.

    A ``.NAME.old-*`` of a dead process comes back as ``NAME`` if ``NAME`` is missing (the newest
    such, the report that was being replaced), else it is removed (only if it is a report of its
    listed files alone); a ``.NAME.partial-*`` whose owner (:data:`OWNER`) is dead is removed. The
    folders of live processes are left alone.
    """
    parent = out.parent
    try:
        names = os.listdir(parent)
    except OSError:
        return
    old_re = re.compile(rf"^\.{re.escape(out.name)}\.old-(\d+)-(\d+|x)-[A-Za-z0-9_]+$")
    partial_prefix = f".{out.name}.partial-"
    olds = []
    for name in names:
        path = parent / name
        try:
            st = os.lstat(path)
        except OSError:
            continue
        if not stat.S_ISDIR(st.st_mode):
            continue
        match = old_re.match(name)
        if match is not None:
            if not _alive(int(match[1]), None if match[2] == "x" else match[2]):
                olds.append((st.st_mtime, path))
        elif name.startswith(partial_prefix) and re.fullmatch(r"[A-Za-z0-9_]+", name[len(partial_prefix):]):
            _remove_dead_partial(path, st)
    for _, path in sorted(olds, reverse=True):  # the newest first: the report that was being replaced
        if not out.exists() and not out.is_symlink():
            os.replace(path, out)  # a build died between its two renames: the earlier report comes back
        elif is_report_folder(path) and not _foreign_entries(path, _read_marker(path) or {"files": []}):
            _remove_report(path)


def _remove_dead_partial(path: Path, st: os.stat_result) -> None:
    """Remove a ``.NAME.partial-*`` folder only if busctrl made it and its builder is dead.

    busctrl's own hold :data:`OWNER` (a regular file with the builder's PID, written right
    after the folder is made): a folder without it is the user's (e.g. ``.rep.partial-mynotes``)
    and is left alone, except an *empty* one older than a minute (a build that died between
    making the folder and writing its owner; ``rmdir`` removes nothing else).
    """
    try:
        if not stat.S_ISREG(os.lstat(path / OWNER).st_mode):
            return
        owner = json.loads((path / OWNER).read_text(encoding="utf-8"))
        alive = _alive(int(owner["pid"]), owner.get("start"))
    except FileNotFoundError:
        if time.time() - st.st_mtime >= 60.0:
            with contextlib.suppress(OSError):
                os.rmdir(path)  # only if empty
        return
    except (OSError, ValueError, KeyError, TypeError):
        return  # an owner file busctrl cannot read: not provably ours
    if not alive:
        shutil.rmtree(path, ignore_errors=True)


def move_into_place(tmp: Path, out: Path) -> None:
    """Rename ``tmp`` to ``out``; an earlier report at ``out`` goes to ``.NAME.old-PID-START-*`` meanwhile.

    A build that dies between the two renames leaves the earlier report in ``.old-*``, which the next
    build puts back (:func:`recover`). A SIGTERM arriving meanwhile does not interrupt them
    (:func:`~busctrl.parallel.shielded_from_sigterm`), and the build then completes (the report is
    in place).

    Raises
    ------
    FileExistsError
        ``out`` changed while the report was built and may no longer be replaced (:func:`check_target`).
    """
    with shielded_from_sigterm():
        if not out.exists() and not out.is_symlink():
            os.replace(tmp, out)
            old = None
        else:
            check_target(out)  # re-check: it may have changed while the report was built
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-{_token()}-", dir=out.parent))
            os.rmdir(old)
            os.replace(out, old)
            try:
                os.replace(tmp, out)
            except BaseException:
                os.replace(old, out)
                raise
        with contextlib.suppress(FileNotFoundError):
            os.unlink(out / OWNER)
    if old is not None:
        _remove_report(old)


def new_partial_folder(out: Path) -> Path:
    """Make the temporary folder ``.NAME.partial-*`` next to ``out``, owned (:data:`OWNER`) by this process."""
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        pid = os.getpid()
        (tmp / OWNER).write_text(json.dumps({"pid": pid, "start": process_start(pid)}) + "\n", encoding="utf-8")
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return tmp


def write_marker(folder: Path, **fields: Any) -> None:
    """Write :data:`MARKER` into ``folder``: ``fields`` and the list of every file there (the report's files).

    Parameters
    ----------
    folder : pathlib.Path
        The temporary folder, complete but for the marker.
    **fields
        JSON values recorded besides ``"generator"`` and ``"files"`` (the seed, say).
    """
    written = sorted(n for n in os.listdir(folder) if n not in (OWNER, MARKER))
    (folder / MARKER).write_text(json.dumps({"generator": "busctrl reproduce", **fields, "files": written}) + "\n",
                                 encoding="utf-8")
