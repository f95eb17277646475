"""Parsing ``.ltl`` text with the Lark LALR grammar ``compiler/grammar.lark``.

:func:`parse_text` returns the Lark parse tree, or raises :class:`SpecError` with one
diagnostic per syntax error. After an error the parser resumes at the next statement (a line
whose first word starts a statement: ``spec import const type env sys define map belief assume
guarantee``), by blanking the broken statement and parsing again, so one run reports every
broken statement, each with the tokens the grammar expected at that point.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from lark import Lark, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from compiler.diagnostics import Diagnostic, SpecError

GRAMMAR_PATH = Path(__file__).resolve().parent.parent / "grammar.lark"

#: Words that begin a top-level statement (used to resynchronise after a syntax error).
STATEMENT_WORDS = ("spec", "import", "const", "type", "env", "sys", "define", "map", "belief",
                   "assume", "guarantee")
_STATEMENT_LINE = re.compile(r"^[ \t]*(%s)\b" % "|".join(STATEMENT_WORDS))

#: Friendly names of the grammar's pattern terminals in "expected ..." lists.
_TERMINAL_NAMES = {
    "NAME": "a name", "INT": "an integer", "DECIMAL": "a decimal number", "STRING": "a string",
"$END": "end of file",
}
_MAX_SYNTAX_ERRORS = 50


@lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser (built once per process; positions propagated to every tree node)."""
    grammar = GRAMMAR_PATH.read_text(encoding="utf-8")
    options = dict(parser="lalr", lexer="basic", propagate_positions=True, maybe_placeholders=False)
    try:   # Lark's cache (a pickle in the temp folder, keyed by the grammar) saves ~0.1 s per run
        return Lark(grammar, cache=True, **options)
    except Exception:  # noqa: BLE001 - an unreadable or half-written cache file: build afresh
        return Lark(grammar, **options)


def _describe(name: str) -> str:
    if name in _TERMINAL_NAMES:
        return _TERMINAL_NAMES[name]
    try:
        pattern = parser().get_terminal(name).pattern
    except KeyError:
        return name.lower()
    if pattern.type == "str":
        return f"'{pattern.value}'"
    return name.lower()


def expected_text(names) -> str:
    """``'a', 'b' or a name``: the expected terminals, sorted for determinism."""
    items = sorted({_describe(n) for n in names}, key=lambda s: (not s.startswith("'"), s))
    if not items:
        return "nothing"
    if len(items) == 1:
        return items[0]
    return ", ".join(items[:-1]) + " or " + items[-1]


def _syntax_diagnostic(exc: UnexpectedInput, path: str, text: str) -> Diagnostic:
    if isinstance(exc, UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if 0 <= exc.pos_in_stream < len(text) else "?"
        # The basic lexer knows no parser state, so no list of expected tokens here.
        message = f"unexpected character {ch!r}"
        return Diagnostic(path, exc.line, exc.column, message)
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        if tok.type == "$END":
            line, col = _end_position(text)
            return Diagnostic(path, line, col, f"unexpected end of file; expected {expected_text(exc.expected)}")
        return Diagnostic(path, tok.line, tok.column,
                          f"unexpected {_token_text(tok)}; expected {expected_text(exc.expected)}"
                          + _hint(tok, text))
    if isinstance(exc, UnexpectedEOF):
        line, col = _end_position(text)
        return Diagnostic(path, line, col, f"unexpected end of file; expected {expected_text(exc.expected)}")
    return Diagnostic(path, getattr(exc, "line", 1) or 1, getattr(exc, "column", 1) or 1, "syntax error")


_WORD_HINTS = {"and": "'&'", "or": "'|'", "not": "'!'", "implies": "'->'", "iff": "'<->'",
               "xor": "'^'", "X": "next(...)", "G": "always", "F": "eventually"}


def _hint(tok, text: str) -> str:
    """A suggestion for a few habits from other languages (``==``, ``&&``, ``and``, ``=>``)."""
    value = str(tok)
    if tok.type == "NAME" and value in _WORD_HINTS:
        return f" (write {_WORD_HINTS[value]} instead of '{value}')"
    before = text[tok.start_pos - 1] if tok.start_pos and tok.start_pos > 0 else ""
    pairs = {("=", "="): "equality is a single '='", ("&", "&"): "'and' is a single '&'",
             ("|", "|"): "'or' is a single '|'", ("=", ">"): "implication is written '->'"}
    hint = pairs.get((before, value))
    return f" ({hint})" if hint else ""


def _token_text(tok) -> str:
    value = str(tok)
    if tok.type == "STRING":
        return f"string {value}"
    if tok.type in ("NAME", "INT", "DECIMAL"):
        return f"{_describe(tok.type)[2:] if tok.type != 'INT' else 'integer'} '{value}'"
    return f"'{value}'"


def _end_position(text: str) -> tuple[int, int]:
    lines = text.split("\n")
    while len(lines) > 1 and not lines[-1].strip():
        lines.pop()
    return len(lines), len(lines[-1]) + 1


def _error_line(exc: UnexpectedInput, text: str) -> int:
    line = getattr(exc, "line", None)
    if isinstance(exc, UnexpectedToken) and exc.token.type == "$END" or not isinstance(line, int) or line < 1:
        return _end_position(text)[0]
    return line


def parse_text(text: str, path: str) -> Tree:
    """Parse one file; raises SpecError listing every syntax error (resynchronising at
    statement boundaries)."""
    problems: list[Diagnostic] = []
    current = text
    while True:
        try:
            tree = parser().parse(current)
        except UnexpectedInput as exc:
            problems.append(_syntax_diagnostic(exc, path, current))
            if len(problems) >= _MAX_SYNTAX_ERRORS:
                break
            lines = current.split("\n")
            bad = min(_error_line(exc, current), len(lines))
            column = getattr(exc, "column", 0) if isinstance(getattr(exc, "column", None), int) else 0
            opening = _STATEMENT_LINE.match(lines[bad - 1])
            if opening and column <= opening.end(1) - len(opening.group(1)) + 1 and bad > 1:
                # The statement keyword itself was unexpected: the previous statement is the
                # unfinished one, so blank that one and keep this line.
                stop = bad
                start = bad - 1
            else:
                start = stop = bad
                stop += 1
            while start > 1 and not _STATEMENT_LINE.match(lines[start - 1]):
                start -= 1
            while stop <= len(lines) and not _STATEMENT_LINE.match(lines[stop - 1]):
                stop += 1
            for i in range(start - 1, stop - 1):
                lines[i] = " " * len(lines[i])
            blanked = "\n".join(lines)
            if blanked == current:
                break
            current = blanked
            continue
        if problems:
            break
        return tree
    raise SpecError(sorted(set(problems)), {path: text})
