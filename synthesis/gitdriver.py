"""``gaitkeeper diff`` as git's external diff driver (docs/automata.md, "In code review").

With ``.gitattributes`` saying ``automata/*.gka diff=gaitkeeper`` and the git config
``diff.gaitkeeper.command = gaitkeeper diff`` (README, "Reviewing automata"), git runs
``gaitkeeper diff PATH OLD-FILE OLD-HEX OLD-MODE NEW-FILE NEW-HEX NEW-MODE`` for every changed
automaton (nine arguments for a rename: ``... NEW-PATH RENAME-INFO``), with ``/dev/null`` for
the missing side of an added or removed file (git-diff(1), "GIT_EXTERNAL_DIFF"). git aborts the
whole diff when the driver exits non-zero, so the driver exits 0 whenever it printed a diff.

The specs behind the two automata are found in the repository, so that the review can name the
spec lines that changed: for ``automata/<stem>.gka`` the spec ``specs/<stem>.ltl`` (or
``.structuredslugs``, ``.slugsin``), taken from the commit that introduced the automaton's
blob, from the work tree, or from ``HEAD``, whichever compiles to the automaton's
``slugsin-sha256`` first. A spec that matches none is not used and the review says so.
"""

from __future__ import annotations

import os
import subprocess
import tarfile
import tempfile
import io
from dataclasses import dataclass
from pathlib import Path

from .model import Automaton

NULL = "/dev/null"
ZERO = {"0" * 40, "0" * 64, "."}
SPEC_SUFFIXES = (".ltl", ".structuredslugs", ".slugsin")


@dataclass
class ExternalArgs:
    """git's external diff arguments (git(1), ``GIT_EXTERNAL_DIFF``)."""

    path: str
    old_file: str
    old_hex: str
    old_mode: str
    new_file: str
    new_hex: str
    new_mode: str
    new_path: str | None = None

    @property
    def added(self) -> bool:
        return self.old_file == NULL

    @property
    def removed(self) -> bool:
        return self.new_file == NULL


def parse_external(args: list[str]) -> ExternalArgs | None:
    """The git arguments when ``args`` has their shape (7, or 9 for a rename), else None."""
    if len(args) not in (7, 9):
        return None
    if not all(len(m) == 6 and m.isdigit() or m == "." for m in (args[3], args[6])):
        return None
    return ExternalArgs(*args[:7], new_path=args[7] if len(args) == 9 else None)


def _git(cwd: str, *args: str, binary: bool = False):
    proc = subprocess.run(["git", *args], cwd=cwd, capture_output=True, timeout=120)
    if proc.returncode != 0:
        return None
    return proc.stdout if binary else proc.stdout.decode("utf-8", "replace")


def toplevel(cwd: str = ".") -> str | None:
    """The work tree's top directory (git rev-parse), or None outside a repository."""
    out = _git(cwd, "rev-parse", "--show-toplevel")
    return out.strip() if out else None


def spec_path_for(automaton_path: str, top: str) -> str | None:
    """The repository path of the spec an automaton is made from: ``specs/<stem>.<suffix>``
    for ``automata/<stem>.gka`` (``gaitkeeper synth``'s default output), when such a file
    exists in the work tree or in ``HEAD``."""
    stem = Path(automaton_path).stem
    for suffix in SPEC_SUFFIXES:
        rel = f"specs/{stem}{suffix}"
        if (Path(top) / rel).is_file() or _git(top, "cat-file", "-e", f"HEAD:{rel}") is not None:
            return rel
    return None


def _introducing_commit(top: str, blob: str, path: str) -> str | None:
    if blob in ZERO:
        return None
    out = _git(top, "log", "--all", "--reverse", "--format=%H", f"--find-object={blob}", "--", path)
    lines = (out or "").split()
    return lines[0] if lines else None


def _extract(top: str, commit: str, folder: str, into: Path) -> bool:
    data = _git(top, "archive", "--format=tar", commit, "--", folder, binary=True)
    if not data:
        return False
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    return True


def find_spec(aut: Automaton, automaton_path: str, blob: str, top: str, tmp: Path, side: str,
              prefer_worktree: bool):
    """A :class:`synthesis.review.SpecContext` for ``aut`` (the automaton at ``automaton_path``
    whose blob is ``blob``) that compiles to its slugsin-sha256, and a note when there is none.
    Candidates (module docstring): the commit introducing the blob, the work tree, HEAD."""
    from .review import load_context

    rel = spec_path_for(automaton_path, top)
    if rel is None:
        return None, f"no spec specs/{Path(automaton_path).stem}.ltl found for the {side} automaton"
    folder = str(Path(rel).parent)
    commit = _introducing_commit(top, blob, automaton_path)
    candidates = []
    if commit:
        candidates.append(("commit", commit))
    candidates.insert(0 if prefer_worktree else len(candidates), ("worktree", None))
    candidates.append(("commit", "HEAD"))
    tried = []
    for kind, rev in candidates:
        if kind == "worktree":
            where = Path(top) / rel
            if not where.is_file():
                continue
        else:
            if rev in tried:
                continue
            tried.append(rev)
            dest = tmp / f"{side}-{rev[:12]}"
            if not dest.exists() and not _extract(top, rev, folder, dest):
                continue
            where = dest / rel
            if not where.is_file():
                continue
        try:
            ctx = load_context(where, rel)
        except Exception:  # noqa: BLE001 - a spec that does not compile is simply not this one
            continue
        if ctx.loaded.sha256 == aut.slugsin_sha256:
            return ctx, None
    return None, (f"no version of {rel} (the commit that introduced the {side} automaton, the work tree, "
                  f"HEAD) compiles to its slugsin-sha256 {aut.slugsin_sha256[:12]}")


def specs_for(ext: ExternalArgs, old: Automaton | None, new: Automaton | None):
    """``(old_ctx, new_ctx, notes)`` for git's arguments ``ext`` (module docstring); contexts
    are None where no matching spec was found, or outside a repository."""
    if os.environ.get("GAITKEEPER_DIFF_SPECS", "1") == "0":
        return None, None, []
    top = toplevel(".")
    if top is None:
        return None, None, ["not in a git repository: specs not looked up"]
    notes = []
    with tempfile.TemporaryDirectory(prefix="gaitkeeper-diff-") as tmp:
        ctxs = []
        for side, aut, blob, path in (("old", old, ext.old_hex, ext.path),
                                      ("new", new, ext.new_hex, ext.new_path or ext.path)):
            if aut is None:
                ctxs.append(None)
                continue
            file = ext.old_file if side == "old" else ext.new_file
            in_tree = blob in ZERO or Path(file).resolve() == (Path(top) / path).resolve()
            ctx, note = find_spec(aut, path, blob, top, Path(tmp), side, prefer_worktree=in_tree)
            ctxs.append(ctx)
            if note:
                notes.append(note)
    return ctxs[0], ctxs[1], notes
