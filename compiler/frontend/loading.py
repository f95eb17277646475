"""Reading a ``.ltl`` spec and its imports (docs/language.md, *Imports and generated fragments*).

:func:`load` reads and parses the spec at a path and, depth first, every file it imports
(each once, cycles reported), and returns a :class:`Loaded`: the statements of all files in
order (each import's where it appears), their texts (for carets in messages) and whether a
syntax error was found. Unreadable files, cycles and syntax errors go to the
:class:`.state.Reporter` it is given.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from lark import Tree

from compiler.diagnostics import Diagnostic, SpecError
from compiler.frontend.common import Pos
from compiler.frontend.parser import parse_text
from compiler.frontend.state import Reporter


@dataclass
class Loaded:
    """``items``: ``(display path, statement tree)`` in order; ``sources``: display path ->
    text; ``files``: absolute path -> text of every file read (what the result depends on);
    ``syntax_failed``: some file did not parse."""

    items: list[tuple[str, Tree]] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)
    files: dict[str, str] = field(default_factory=dict)
    syntax_failed: bool = False


def load(path: str, display: str, report: Reporter) -> Loaded:
    """Read and parse ``path`` (shown as ``display`` in messages) and every file it imports."""
    out = Loaded()
    _load(path, display, (), None, report, out, set())
    return out


def _load(path: str, display: str, stack: tuple[str, ...], site: Pos | None, report: Reporter,
          out: Loaded, loaded: set[str]) -> None:
    """Load ``path`` into ``out``, its imports depth first; ``stack`` (resolved paths being
    loaded) detects cycles, ``loaded`` the files already read, ``site`` is the import
    statement's position (None for the spec itself)."""
    real = str(Path(path).resolve())
    if real in stack:
        chain = " -> ".join(Path(p).name for p in stack[stack.index(real):] + (real,))
        report.error(site, f"cyclic import: {chain}")
        return
    if real in loaded:
        return
    loaded.add(real)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else "cannot be read as UTF-8 text"
        if site is None:
            report.diags.append(Diagnostic(display, 1, 1, f"cannot read the spec: {reason}"))
        else:
            report.error(site, f"cannot import {display!r}: {reason}")
        return
    out.sources[display] = text
    out.files[os.path.abspath(path)] = text
    try:
        tree = parse_text(text, display)
    except SpecError as exc:
        report.diags.extend(exc.diagnostics)
        out.syntax_failed = True
        return
    for item in tree.children:
        if item.data == "import_decl":
            report.path = display
            tok = item.children[0]
            target = str(tok)[1:-1]
            target_path = str(Path(path).parent / target)
            target_display = str(Path(display).parent / target) if Path(display).parent != Path(".") else target
            _load(target_path, target_display, stack + (real,), report.pos(tok), report, out, loaded)
        else:
            out.items.append((display, item))
