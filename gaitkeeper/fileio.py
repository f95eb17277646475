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

Like ``gaitkeeper.errors``, this module imports nothing of ours and every package may use it.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path
from typing import Iterator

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


@contextlib.contextmanager
def replacing(path) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s new content to (by any means: a library
    that takes a file name, a subprocess). When the block ends normally the file is fsync'ed
    and renamed over ``path``; when it raises, the temporary file is removed and ``path`` is
    untouched. Creates the parent directory."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_name(target)
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (module docstring)."""
    with replacing(path) as tmp:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()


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
