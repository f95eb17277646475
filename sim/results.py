"""The campaign's results file: one JSON line per finished episode, appended at once.

``gaitkeeper campaign --results FILE.jsonl`` (default ``build/campaigns/results.jsonl``;
docs/sim.md, "Results that survive"). Each line is one whole ``os.write`` of::

    {"seed": 7, "config_hash": "...", "config": {...}, "spec_hashes": {...},
     "metrics": {...episode dict...} or null, "error": null or "Type: message",
     "wall_time": 0.21, "host": "node-3"}

so a campaign killed at any moment (SIGKILL included) leaves whole lines and at most one torn
last line. ``--resume`` reads the file back: seeds whose ``config_hash`` matches are skipped, a
torn last line is cut off (with a message), and lines of another configuration are refused,
naming the settings that differ. The file is locked (``fcntl.flock``) while a campaign writes
it, so two campaigns never interleave in one file.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import socket
import sys
from pathlib import Path

from gaitkeeper.errors import GaitkeeperError, UsageError

DEFAULT_RESULTS = "build/campaigns/results.jsonl"


class ResultsError(GaitkeeperError):
    """The results file cannot be used: another configuration, a damaged line, in use. The
    message is located: ``file[:line]: error: ...``."""

    def render(self, prog: str = "gaitkeeper") -> str:
        return str(self)


def config_hash(config: dict) -> str:
    """sha256 of the configuration's canonical JSON (keys sorted)."""
    return hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()


def config_difference(old: dict, new: dict) -> str:
    """``key: old -> new`` for every setting that differs (sorted by key)."""
    keys = sorted(set(old) | set(new))
    parts = [f"{k}: {json.dumps(old.get(k))} -> {json.dumps(new.get(k))}" for k in keys if old.get(k) != new.get(k)]
    return "; ".join(parts)


def make_record(seed: int, config: dict, spec_hashes: dict, metrics: dict | None, error: str | None,
                wall_time: float) -> dict:
    """One results line (module docstring)."""
    return {"seed": seed, "config_hash": config_hash(config), "config": config, "spec_hashes": spec_hashes,
            "metrics": metrics, "error": error, "wall_time": round(wall_time, 6), "host": socket.gethostname()}


class ResultsFile:
    """The results file of one campaign, open for appending and locked.

    ``resume``: keep the file's lines (the seeds in :attr:`done`); otherwise start it empty.
    Raises :class:`ResultsError` when the file holds another configuration, a damaged line
    (other than a torn last one) or is locked by another campaign."""

    def __init__(self, path, config: dict, resume: bool, quiet: bool = False):
        self.path = Path(path)
        self.config = config
        self.hash = config_hash(config)
        self.done: dict[int, dict] = {}
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
        except OSError as exc:
            raise ResultsError(f"{self.path}: error: cannot open the results file: {exc.strerror or exc}") from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self.fd)
            raise ResultsError(f"{self.path}: error: another campaign is writing this results file") from None
        try:
            if resume:
                self._read(quiet)
            else:
                os.ftruncate(self.fd, 0)
        except BaseException:
            os.close(self.fd)
            raise

    def _read(self, quiet: bool) -> None:
        data = self.path.read_bytes()
        lines = data.split(b"\n")
        tail = lines.pop()  # the bytes after the last newline: empty, or a torn line
        if tail:
            os.ftruncate(self.fd, len(data) - len(tail))
            if not quiet:
                print(f"{self.path}: ignoring a torn last line ({len(tail)} bytes, from an interrupted run)",
                      file=sys.stderr)
        for number, raw in enumerate(lines, 1):
            if not raw.strip():
                continue
            try:
                rec = json.loads(raw)
                seed, h = int(rec["seed"]), rec["config_hash"]
            except (ValueError, KeyError, TypeError):
                raise ResultsError(f"{self.path}:{number}: error: not a campaign results line") from None
            if h != self.hash:
                diff = config_difference(rec.get("config") or {}, self.config) or "the configuration hash"
                raise ResultsError(f"{self.path}:{number}: error: --resume refused: the file holds episodes of "
                                   f"another configuration ({diff}); use another --results file, or rerun "
                                   "without --resume to start it again")
            self.done.setdefault(seed, rec)

    def append(self, record: dict) -> None:
        """Append ``record`` as one line, in one write."""
        data = (json.dumps(record, sort_keys=True) + "\n").encode()
        view = memoryview(data)
        while view:
            n = os.write(self.fd, view)
            view = view[n:]
        self.done[int(record["seed"])] = json.loads(data)  # what a resumed run will read

    def close(self) -> None:
        if self.fd is not None:
            try:
                os.fsync(self.fd)
            except OSError:
                pass
            os.close(self.fd)  # releases the lock
            self.fd = None

    def __enter__(self) -> "ResultsFile":
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False


def check_resume_flags(resume: bool, path) -> None:
    """``--resume`` needs a results file that exists."""
    if resume and not Path(path).is_file():
        raise UsageError(f"--resume: {path}: no such results file")
