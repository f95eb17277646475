"""Loading a spec for the automaton tools: its compiled ``.slugsin`` and its variables.

A ``.slugsin`` is read as is, with the symbol table ``<stem>.symbols.json`` beside it when
present (else the variables are inferred from SLUGS's bit naming); any other spec
(``.ltl``, ``.structuredslugs``) is compiled with ``compiler.compile_spec`` (docs/structuredslugs.md, *Python use*).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from compiler.symbols import sha256_text  # the symbol table's slugsin_sha256, one definition
from compiler.diagnostics import SpecError
from synthesis.slugsin_reader import SlugsinSpec, parse_slugsin

from .canonical import read_text_file
from .model import AutomatonError, VarInfo, variables_from_bits, variables_from_symbols

SLUGSIN_SUFFIXES = (".slugsin",)


@dataclass
class LoadedSpec:
    """``name``: the spec's name; ``slugsin_text``/``sha256``: the compiled spec and its
    hash; ``slugsin``: it parsed (synthesis.slugsin_reader); ``variables``: source variables with their bits;
    ``symbols``: the symbol table (None when inferred from bit names)."""

    name: str
    slugsin_text: str
    sha256: str
    slugsin: SlugsinSpec
    variables: tuple[VarInfo, ...]
    symbols: dict | None
    sys_goal_origins: tuple[str | None, ...] = ()  # "path:line:col" of each system goal, when known
    warnings: tuple[str, ...] = ()  # the compiler's warnings, rendered with their line and caret


def from_slugsin_text(text: str, path: str, name: str, symbols: dict | None) -> LoadedSpec:
    """A :class:`LoadedSpec` from slugsin text (raises ``SpecError`` when it is malformed)."""
    spec = parse_slugsin(text, path)
    if symbols is not None:
        variables = variables_from_symbols(symbols)
        bits = [b for v in variables for b in v.bits]
        if sorted(bits) != sorted(spec.inputs + spec.outputs):
            raise AutomatonError(f"{path}: the symbol table does not describe this spec's bits")
    else:
        variables = variables_from_bits(spec.inputs, spec.outputs)
    return LoadedSpec(name, text, sha256_text(text), spec, variables, symbols)


def load_spec(path: str | Path) -> LoadedSpec:
    """Load ``path`` (module docstring). Raises ``SpecError`` (bad spec), ``OSError``
    (unreadable) or :class:`AutomatonError` (bad symbol table)."""
    p = Path(path)
    if p.suffix in SLUGSIN_SUFFIXES:
        text = read_text_file(p, "a .slugsin spec", SpecError)  # a binary file is a located error
        sym_path = p.with_name(p.stem + ".symbols.json")
        symbols = None
        if sym_path.is_file():
            try:
                symbols = json.loads(sym_path.read_text(encoding="utf-8"))
            except ValueError as exc:
                raise AutomatonError(f"{sym_path}: not JSON: {exc}") from None
        name = (symbols or {}).get("spec") or p.stem
        return from_slugsin_text(text, str(p), name, symbols)
    try:
        # From compiler.api itself, not the package: a test folder named ``compiler``
        # can shadow the package's __init__ under pytest.
        from compiler.api import compile_spec
    except ImportError:
        raise AutomatonError(f"{p}: compiling {p.suffix or 'this'} specs needs compiler.compile_spec, "
                             "which is not available (give the .slugsin instead)") from None
    compiled = compile_spec(str(p))
    name = compiled.symbols.get("spec") or getattr(compiled.structured, "name", None) or p.stem
    loaded = from_slugsin_text(compiled.slugsin_text, str(p), name, compiled.symbols)
    loaded.warnings = tuple(w.render(compiled.sources.get(w.path)) for w in getattr(compiled, "warnings", []))
    clauses = list(getattr(compiled.structured, "sys_liveness", []) or [])
    if len(clauses) == len(loaded.slugsin.sys_liveness):  # one slugsin goal per source goal
        loaded.sys_goal_origins = tuple(f"{c.origin[0]}:{c.origin[1]}:{c.origin[2]}" if c.origin else None
                                        for c in clauses)
    return loaded
