"""synthesis: from a compiled spec to a verified, canonical strategy automaton.

The stage between the language (``compiler``) and the executor (``sim``). It runs a GR(1)
synthesizer (our ``slugs/`` or a real SLUGS), decodes its strategy through the symbol table,
and owns everything about strategy automata. It reads ``.slugsin`` through its own reader
(:mod:`synthesis.slugsin_reader`), on purpose independent of the compiler's lowering, so that
the verifier checks the synthesizer against the text it was given.

Modules, each with one job:

- :mod:`synthesis.synth`: ``gaitkeeper synth`` (compile, synthesize, decode, verify, write; a cache
  keyed by the inputs' hashes);
- :mod:`synthesis.slugsin_reader`: the independent ``.slugsin`` reader and evaluator;
- :mod:`synthesis.loading`: a spec (``.ltl``, ``.structuredslugs``, ``.slugsin``) with its variables;
- :mod:`synthesis.strategy`: decoding of SLUGS's strategies and counterstrategies;
- :mod:`synthesis.model`: the :class:`Automaton` model;
- :mod:`synthesis.canonical`: the canonical ``.gka`` text, its reader and :func:`minimise`;
- :mod:`synthesis.verify` (with :mod:`synthesis.residual`): the independent winning-strategy check;
- :mod:`synthesis.diff`: what changed in behaviour between two automata;
- :mod:`synthesis.counterplay`: the short summary play of a counterstrategy;
- :mod:`synthesis.cli`: ``gaitkeeper verify`` and ``gaitkeeper diff``.

May import ``compiler`` (never ``sim`` or ``psp``).
"""

from .canonical import (EXTENSION, FORMAT, canonicalize, minimise, parse_automaton, read_automaton,
                        write_automaton, write_text)
from .diff import diff
from .model import (Automaton, AutomatonError, AutomatonSyntaxError, VarInfo, from_slugs_json, variables_from_bits,
                    variables_from_symbols)
from .verify import verify

__all__ = [
    "Automaton", "AutomatonError", "AutomatonSyntaxError", "VarInfo", "EXTENSION", "FORMAT", "canonicalize",
    "diff", "minimise", "parse_automaton", "read_automaton", "write_automaton", "write_text", "from_slugs_json",
    "variables_from_bits", "variables_from_symbols", "verify",
]
