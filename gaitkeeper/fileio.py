"""Atomic file writes: a reader never sees half a file.

Every artefact gaitkeeper writes (automata, generated specs, cache entries, metrics, figures,
videos, campaign summaries) goes through this module. The bytes are written to a temporary file
in the target's own directory (so the final rename never crosses a filesystem), flushed and
fsync'ed, then renamed over the target with :func:`os.replace`, which POSIX makes atomic. On
any failure (a full disk, ``ulimit -f``, an interrupt) the temporary file is removed and the
target keeps its previous content, or stays absent.

Temporary names are unique per process and call (``.<name>.<pid>.<random>.tmp<suffix>``), so
concurrent writers of one target never share a temporary file; the last rename wins, and every
version a reader can see is complete. The suffix of the target is kept, so tools that pick a
format from the name (matplotlib, ffmpeg) write the right one.

A write that fails (``ENOSPC``, ``EFBIG`` under ``ulimit -f``, ``EDQUOT``, a read-only folder)
raises :class:`gaitkeeper.errors.OutputFileError`, one of the error family and an ``OSError``,
naming the target. A temporary file left by a killed writer (kill -9 runs no cleanup) is removed
by the next write of the same target once its process is gone.

This module imports only ``gaitkeeper.errors`` (a leaf too); every package may use it.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
from pathlib import Path
from typing import Iterator

from gaitkeeper.errors import OutputFileError

TMP_MARK = ".tmp"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: New files get the mode an ordinary ``open(path, "w")`` would give them (0666 & ~umask).
_FILE_MODE = 0o666 & ~_umask()


def temporary_name(path: Path) -> Path:
    """A unique temporary path beside ``path``, keeping its suffix."""
    return path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}{TMP_MARK}{path.suffix}")


def is_temporary(path: Path) -> bool:
    """Whether ``path`` is one of this module's temporary files (left only by a kill -9)."""
    name = Path(path).name
    return name.startswith(".") and TMP_MARK in name


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def remove_stale_temporaries(path) -> list[Path]:
    """Remove the temporary files of ``path`` (see :func:`temporary_name`) whose writing
    process no longer exists -- what a kill -9 leaves behind. Returns the files removed."""
    target = Path(path)
    removed = []
    prefix = f".{target.name}."
    try:
        siblings = list(target.parent.iterdir()) if target.parent.is_dir() else []
    except OSError:
        return removed
    for p in siblings:
        rest = p.name[len(prefix):] if p.name.startswith(prefix) else ""
        pid_text = rest.split(".", 1)[0]
        if TMP_MARK in rest and pid_text.isdigit() and not _alive(int(pid_text)):
            with contextlib.suppress(OSError):
                p.unlink()
                removed.append(p)
    return removed


#: errno values that mean "no room for this file" and the hint shown with them.
_NO_ROOM = {errno.ENOSPC: "the disk is full", errno.EFBIG: "the file-size limit was reached (ulimit -f)",
            errno.EDQUOT: "the disk quota is exhausted"}


def _write_error(target: Path, exc: OSError) -> OutputFileError:
    reason = exc.strerror or str(exc)
    hint = _NO_ROOM.get(exc.errno)
    if hint:
        reason = f"{reason} ({hint}); nothing was written"
    return OutputFileError(target, exc.errno, reason)


@contextlib.contextmanager
def replacing(path) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s new content to (by any means: a library
    that takes a file name, a subprocess). When the block ends normally the file is fsync'ed
    and renamed over ``path``; when it raises, the temporary file is removed and ``path`` is
    untouched. Creates the parent directory."""
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _write_error(target, exc) from None
    remove_stale_temporaries(target)
    tmp = temporary_name(target)
    try:
        try:
            yield tmp
        except OutputFileError:
            raise
        except OSError as exc:  # the block's own write ran out of room: say so, naming the target
            if exc.errno in _NO_ROOM:
                raise _write_error(target, exc) from None
            raise
        try:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
            os.chmod(tmp, _FILE_MODE)
            os.replace(tmp, target)
        except OSError as exc:
            raise _write_error(target, exc) from None
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (module docstring)."""
    target = Path(path)
    with replacing(target) as tmp:
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
        except OSError as exc:
            raise _write_error(target, exc) from None


def write_text(path, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically, with ``\\n`` newlines on every platform."""
    write_bytes(path, text.encode(encoding))


def write_if_changed(path, text: str, encoding: str = "utf-8") -> bool:
    """Write ``text`` atomically unless ``path`` already holds exactly it (keeps mtimes, and
    so make's view of what is up to date). Returns whether it wrote."""
    target = Path(path)
    data = text.encode(encoding)
    try:
        if target.read_bytes() == data:
            return False
    except OSError:
        pass
    write_bytes(target, data)
    return True
