"""The symbol table of a lowered spec (contract C3): from slugsin bits back to variables.

JSON, written beside the ``.slugsin`` as ``<stem>.symbols.json`` (keys sorted, 2-space
indent, final newline)::

    {"format": "gaitkeeper-symbols/1", "spec": NAME, "slugsin_sha256": HEX,
     "variables": [{"name": "robot", "owner": "input", "kind": "int", "lo": 0, "hi": 54,
                    "bits": ["robot@0.0.54", "robot@1", ...], "value_names": {"0": "r0c0"}}]}

Bits are little-endian of ``value - lo`` (SLUGS's convention); a bool has one bit named as
the variable (and ``lo = 0, hi = 1``); variables are in slugsin declaration order.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Mapping
from gaitkeeper import fileio

FORMAT = "gaitkeeper-symbols/1"


def sha256_text(text: str) -> str:
    """Hex SHA-256 of ``text`` encoded as UTF-8 (the symbol table's ``slugsin_sha256``)."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def make_symbols(spec, slugsin_text: str) -> dict:
    """The symbol table of ``spec`` (a StructuredSpec) lowered to ``slugsin_text``."""
    variables = []
    for owner, v in spec.variables():
        variables.append({
            "name": v.name,
            "owner": owner,
            "kind": v.kind,
            "lo": v.lo if v.kind == "int" else 0,
            "hi": v.hi if v.kind == "int" else 1,
            "bits": list(v.bits),
            "value_names": {str(k): v.value_names[k] for k in sorted(v.value_names)},
        })
    return {
        "format": FORMAT,
        "spec": spec.name,
        "slugsin_sha256": sha256_text(slugsin_text),
        "variables": variables,
    }


def dumps(symbols: dict) -> str:
    """The canonical JSON text (sorted keys, 2-space indent, trailing newline)."""
    return json.dumps(symbols, sort_keys=True, indent=2) + "\n"


def symbols_path(slugsin_path) -> Path:
    """``dir/stem.slugsin`` -> ``dir/stem.symbols.json``."""
    p = Path(slugsin_path)
    return p.with_name(p.stem + ".symbols.json")


def write_symbols(path, symbols: dict) -> None:
    """Write ``symbols`` to ``path`` in the canonical form of :func:`dumps`."""
    fileio.write_text(path, dumps(symbols))


def read_symbols(path) -> dict:
    """Read a symbol table; raises ValueError when it is not ``gaitkeeper-symbols/1``."""
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path}: not a {FORMAT} symbol table")
    return data


def decode(symbols: dict, bits: Mapping[str, bool], primed: bool = False) -> dict[str, int | bool | str]:
    """Values of the variables from a bit assignment (e.g. one strategy state).

    ``bits`` maps bit names (with a trailing ``'`` when ``primed``) to truth values; every
    variable whose bits are all present is decoded: bools to bool, ints to
    ``lo + sum(bit_i << i)``, shown as the value's name when ``value_names`` has one.
    An int whose bits encode a value above ``hi`` decodes to that integer (not a name).
    """
    suffix = "'" if primed else ""
    out: dict[str, int | bool | str] = {}
    for v in symbols["variables"]:
        names = [b + suffix for b in v["bits"]]
        if not all(n in bits for n in names):
            continue
        if v["kind"] == "bool":
            out[v["name"]] = bool(bits[names[0]])
            continue
        value = v["lo"] + sum(1 << i for i, n in enumerate(names) if bits[n])
        out[v["name"]] = v["value_names"].get(str(value), value)
    return out


def encode(symbols: dict, values: Mapping[str, int | bool | str], primed: bool = False) -> dict[str, bool]:
    """Bits of variable values (the inverse of :func:`decode`).

    ``values`` maps variable names to a bool, an int in ``lo..hi``, or one of the
    variable's value names. Raises KeyError for an unknown variable or value name and
    ValueError for an int out of range.
    """
    suffix = "'" if primed else ""
    by_name = {v["name"]: v for v in symbols["variables"]}
    out: dict[str, bool] = {}
    for name, value in values.items():
        v = by_name[name]
        if v["kind"] == "bool":
            out[v["bits"][0] + suffix] = bool(value)
            continue
        if isinstance(value, str):
            matches = [int(k) for k, label in v["value_names"].items() if label == value]
            if not matches:
                raise KeyError(f"{name} has no value named {value!r}")
            value = matches[0]
        value = int(value)
        if not v["lo"] <= value <= v["hi"]:
            raise ValueError(f"{name} = {value} is outside {v['lo']}...{v['hi']}")
        offset = value - v["lo"]
        for i, b in enumerate(v["bits"]):
            out[b + suffix] = bool(offset >> i & 1)
    return out
