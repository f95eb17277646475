"""Types and compile-time terms of the ``.ltl`` language (see docs/language.md, *Types*).

Source values: a bool is ``True``/``False``; an integer an ``int`` (decimals, compile-time
only, a ``float``); an enumeration value its index in the enumeration; a cell its
``(row, col)``. A variable's *encoding* maps its source values to the integers written in
structuredslugs (ints: themselves; enums: the index; cells: the row-major index for
``cell of M``, the position in the region's row-major list for ``cell in R``).

Terms (non-boolean expressions; boolean ones are :class:`compiler.frontend.formula.Node`):

- :class:`Const`: a compile-time value;
- :class:`VarT`: a variable or its next value;
- :class:`LinT`: an integer ``sum(coef * var) + c`` (what structuredslugs arithmetic expresses);
- :class:`CasesT`: a conditional term, ``[(guard, term), ...]`` with exclusive, exhaustive guards;
- :class:`OpaqueT`: a function of a few finite-domain variables (a built-in such as
  ``row(robot)``), expanded over their domains when compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from compiler.frontend.formula import Node


class Type:
    """Base of the types; ``describe()`` is used in messages."""

    def describe(self) -> str:  # pragma: no cover - overridden
        return "value"


class BoolType(Type):
    def describe(self) -> str:
        return "bool"


BOOL = BoolType()


@dataclass(frozen=True)
class IntType(Type):
    lo: float
    hi: float

    def describe(self) -> str:
        return "integer"


@dataclass(eq=False)
class EnumType(Type):
    """An enumeration; identity is the declaration (two ``{left, right}`` differ)."""

    values: tuple[str, ...]
    label: str = ""

    def describe(self) -> str:
        return f"enum {{{', '.join(self.values)}}}"


@dataclass(eq=False)
class AmbiguousEnum(Type):
    """An enum value name shared by several enumerations, resolved from the context."""

    name: str
    candidates: tuple[tuple[EnumType, int], ...]

    def describe(self) -> str:
        return f"enum value '{self.name}'"

    def resolve(self, enum: EnumType) -> int | None:
        for e, i in self.candidates:
            if e is enum:
                return i
        return None


@dataclass(eq=False)
class CellType(Type):
    """A cell of map ``map_name`` (``grid`` is its compiler.maps.GridMap)."""

    map_name: str
    grid: Any

    def describe(self) -> str:
        return f"cell of {self.map_name}"


def same_family(a: Type, b: Type) -> bool:
    """Can values of ``a`` and ``b`` be compared with ``=``?"""
    if isinstance(a, IntType) and isinstance(b, IntType):
        return True
    if isinstance(a, EnumType) and isinstance(b, EnumType):
        return a is b
    if isinstance(a, CellType) and isinstance(b, CellType):
        return a.grid is b.grid
    return False


@dataclass(eq=False)
class VarInfo:
    """A declared variable: ``owner`` is ``"env"`` or ``"sys"``; ``values`` its source values
    in encoding order (encoding = position + ``offset``; ints have offset lo and a ``range``)."""

    name: str
    owner: str
    type: Type
    values: tuple
    offset: int
    position: tuple[str, int, int]
    value_names: dict[int, str] = field(default_factory=dict)
    _index: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.values, range):      # integers: arithmetic, no table
            self._index = {v: i + self.offset for i, v in enumerate(self.values)}

    def encode(self, value) -> int | None:
        """The structuredslugs integer of source ``value``, None when outside the domain."""
        if isinstance(self.values, range):
            if isinstance(value, bool) or not isinstance(value, int) and not (
                    hasattr(value, "denominator") and value.denominator == 1):
                return None
            value = int(value)
            return value - self.values.start + self.offset if value in self.values else None
        return self._index.get(value)

    @property
    def lo(self) -> int:
        return self.offset

    @property
    def hi(self) -> int:
        return self.offset + len(self.values) - 1


# ----------------------------------------------------------------------------- terms
class Term:
    type: Type


@dataclass(eq=False)
class Const(Term):
    type: Type
    value: Any
    literal: tuple[str, int, int] | None = None    # where a literal was written, for range errors


@dataclass(eq=False)
class VarT(Term):
    var: VarInfo
    primed: bool = False

    @property
    def type(self) -> Type:  # type: ignore[override]
        return self.var.type

    @property
    def key(self) -> tuple[str, bool]:
        return (self.var.name, self.primed)


@dataclass(eq=False)
class LinT(Term):
    """``sum(coef * var) + const`` over integer variables; ``terms`` maps VarT key -> (VarInfo, coef)."""

    terms: dict[tuple[str, bool], tuple[VarInfo, int]]
    const: float
    type: Type = field(default_factory=lambda: IntType(float("-inf"), float("inf")))


@dataclass(eq=False)
class CasesT(Term):
    type: Type
    cases: tuple[tuple[Node, Term], ...]


@dataclass(eq=False)
class OpaqueT(Term):
    """``fn(*values)`` of the source values of ``vars`` (each a VarT)."""

    type: Type
    vars: tuple[VarT, ...]
    fn: Callable[..., Any]


@dataclass(eq=False)
class SetVal:
    """A compile-time set of source values (a region, ``{...}``, a range, an enum type)."""

    elem: Type
    values: tuple
    literal: tuple[str, int, int] | None = None


class _Err:
    """The value of an expression that already produced a diagnostic."""

    def __repr__(self) -> str:
        return "ERR"


ERR = _Err()
