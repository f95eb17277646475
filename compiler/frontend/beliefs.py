"""Belief declarations: ``belief NAME { key: value ... }`` (docs/language.md, *Beliefs*).

The belief abstraction itself (paper Sec. IV-E) is ``compiler/belief.py`` (belief-specs);
this module reads the declaration's items, evaluates them in the spec's namespace and hands
them to it. Until ``compiler/belief.py`` is available a belief declaration is reported as an
error at its name.
"""

from __future__ import annotations


def expand_beliefs(ck) -> None:
    """For every belief declaration in checker ``ck``: declare its variables and add its
    clauses (through compiler.belief), or report why it cannot."""
    beliefs = [s for s in ck.globals.values() if s.kind == "belief"]
    if not beliefs:
        return
    try:
        from compiler import belief as _belief  # noqa: F401
    except ImportError:
        for sym in beliefs:
            ck.error(sym.pos, "belief declarations need compiler/belief.py, which is not available yet")
        return
    for sym in beliefs:
        ck.error(sym.pos, "belief declarations are not connected to compiler/belief.py yet")
