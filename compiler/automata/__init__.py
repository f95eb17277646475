"""Strategy automata (issue 7, contract C4): canonical decoded format, independent
verifier, behavioural diff and bisimulation minimisation.

- :func:`read_automaton` / :func:`write_automaton`: the canonical text format.
- :func:`verify`: checks that an automaton is a winning strategy of a ``.slugsin`` spec,
  without the synthesizer's code.
- :func:`diff`: what changed in behaviour between two automata.
- :func:`minimise`: the bisimulation quotient.
"""

from .canonical import (EXTENSION, FORMAT, canonicalize, minimise, parse_automaton, read_automaton,
                        write_automaton, write_text)
from .model import Automaton, AutomatonError, VarInfo, from_slugs_json, variables_from_bits, variables_from_symbols

__all__ = [
    "Automaton", "AutomatonError", "VarInfo", "EXTENSION", "FORMAT", "canonicalize", "minimise",
    "parse_automaton", "read_automaton", "write_automaton", "write_text", "from_slugs_json",
    "variables_from_bits", "variables_from_symbols",
]
