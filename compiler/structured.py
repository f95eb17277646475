"""The structuredslugs level: a typed, in-memory SLUGS structuredslugs specification.

Contract C3 (``/work/coord/CONTRACTS.md``): the frontend produces a :class:`StructuredSpec`
from a ``.ltl`` file; the backend lowers it to ``.slugsin`` (:mod:`compiler.lowering`).
A ``StructuredSpec`` is also read directly from SLUGS's own ``.structuredslugs`` text
(:func:`parse_structuredslugs`) and written back (:func:`render_structuredslugs`).

The format (documented in SLUGS's README, section "structuredslugs"): sections headed
``[INPUT]``, ``[OUTPUT]``, ``[ENV_INIT]``, ``[SYS_INIT]``, ``[ENV_TRANS]``, ``[SYS_TRANS]``,
``[ENV_LIVENESS]``, ``[SYS_LIVENESS]``; variable lines ``name`` (a bool) or ``name:lo...hi``
(a bounded integer); one formula per line elsewhere; ``#`` starts a comment.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: The eight formula sections, in the order SLUGS's slugsin lists them.
SECTIONS: tuple[str, ...] = (
    "ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS",
)
#: The two declaration sections.
DECLARATIONS: tuple[str, ...] = ("INPUT", "OUTPUT")

#: Attribute of :class:`StructuredSpec` holding each section's clauses.
SECTION_FIELD: dict[str, str] = {s: s.lower() for s in SECTIONS}


@dataclass(frozen=True)
class Variable:
    """One declared variable.

    ``kind`` is ``"bool"`` or ``"int"``; for ints ``lo <= hi`` are the inclusive bounds
    (bools carry ``lo=0, hi=1``). ``value_names`` maps integer values to display names
    (enumeration values, map cells such as ``"r2c3"``); it is passed through to the
    symbol table and does not affect the lowering.
    """

    name: str
    kind: str = "bool"
    lo: int = 0
    hi: int = 1
    value_names: dict[int, str] = field(default_factory=dict, hash=False, compare=True)

    def __post_init__(self) -> None:
        if self.kind not in ("bool", "int"):
            raise ValueError(f"variable {self.name!r}: kind must be 'bool' or 'int', not {self.kind!r}")
        if self.kind == "int" and self.lo > self.hi:
            raise ValueError(f"variable {self.name!r}: empty range {self.lo}...{self.hi}")

    @property
    def width(self) -> int:
        """Number of slugsin bits: 1 for a bool, else the bits needed for ``hi - lo``."""
        if self.kind == "bool":
            return 1
        return max(1, (self.hi - self.lo).bit_length())


@dataclass(frozen=True)
class Clause:
    """One structuredslugs formula line (infix or prefix syntax) and where it came from.

    ``origin`` is ``(path, line, column)`` of the source construct (a ``.ltl`` clause or a
    ``.structuredslugs`` line), used to locate errors found later; ``None`` if generated.
    """

    text: str
    origin: tuple[str, int, int] | None = None


@dataclass
class StructuredSpec:
    """A whole structuredslugs specification (C3).

    ``inputs`` are environment-owned variables, ``outputs`` system-owned, each in
    declaration order. The six clause lists are conjoined (init, trans) or are the list
    of liveness goals (liveness; an empty list means the single goal TRUE, as in SLUGS).
    """

    name: str = "spec"
    inputs: list[Variable] = field(default_factory=list)
    outputs: list[Variable] = field(default_factory=list)
    env_init: list[Clause] = field(default_factory=list)
    sys_init: list[Clause] = field(default_factory=list)
    env_trans: list[Clause] = field(default_factory=list)
    sys_trans: list[Clause] = field(default_factory=list)
    env_liveness: list[Clause] = field(default_factory=list)
    sys_liveness: list[Clause] = field(default_factory=list)

    def section(self, name: str) -> list[Clause]:
        """The clause list of section ``name`` (e.g. ``"SYS_TRANS"``)."""
        return getattr(self, SECTION_FIELD[name])

    def variables(self) -> list[tuple[str, Variable]]:
        """All variables as ``(owner, variable)``, owner ``"input"`` or ``"output"``, inputs first."""
        return [("input", v) for v in self.inputs] + [("output", v) for v in self.outputs]
