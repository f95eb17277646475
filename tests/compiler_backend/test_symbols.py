"""The symbol table (contract C3): format, encode/decode round trip, files."""

from __future__ import annotations

import json

import pytest

from compiler.lowering import lower
from compiler.symbols import sha256_text
from compiler.structured import Clause, StructuredSpec, Variable
from compiler.symbols import decode, dumps, encode, read_symbols, symbols_path, write_symbols


def _spec():
    spec = StructuredSpec(
        name="sym",
        inputs=[Variable("door"), Variable("robot", "int", 0, 54, {0: "r0c0", 54: "goal"})],
        outputs=[Variable("speed", "int", -1, 2), Variable("one", "int", 7, 7)],
    )
    spec.sys_trans.append(Clause("speed' <= speed + 1"))
    return spec


def test_table_follows_the_contract():
    text, symbols = lower(_spec())
    assert symbols["format"] == "gaitkeeper-symbols/1"
    assert symbols["spec"] == "sym"
    assert symbols["slugsin_sha256"] == sha256_text(text)
    robot = symbols["variables"][1]
    assert robot == {"name": "robot", "owner": "input", "kind": "int", "lo": 0, "hi": 54,
                     "bits": ["robot@0.0.54", "robot@1", "robot@2", "robot@3", "robot@4", "robot@5"],
                     "value_names": {"0": "r0c0", "54": "goal"}}
    assert symbols["variables"][0]["bits"] == ["door"]
    assert symbols["variables"][3]["bits"] == []  # a one-value range has no bits (SLUGS)
    # Variables in slugsin declaration order: the bits concatenated are the slugsin bits.
    declared = [line for line in text.split("[ENV_INIT]")[0].splitlines() if line and not line.startswith("[")]
    assert declared == [b for v in symbols["variables"] for b in v["bits"]]
    # Canonical JSON: sorted keys, 2-space indent, final newline.
    assert dumps(symbols) == json.dumps(symbols, sort_keys=True, indent=2) + "\n"


def test_encode_decode_round_trip():
    _, symbols = lower(_spec())
    for robot in range(55):
        for speed in range(-1, 3):
            for door in (False, True):
                values = {"door": door, "robot": robot, "speed": speed}
                bits = encode(symbols, values)
                # Little-endian bits of value - lo.
                assert sum(1 << i for i, b in enumerate(symbols["variables"][2]["bits"]) if bits[b]) == speed + 1
                shown = decode(symbols, bits)
                expected_robot = {0: "r0c0", 54: "goal"}.get(robot, robot)
                assert shown == {"door": door, "robot": expected_robot, "speed": speed, "one": 7}
    primed = encode(symbols, {"robot": "goal"}, primed=True)
    assert set(primed) == {b + "'" for b in symbols["variables"][1]["bits"]}
    assert decode(symbols, primed, primed=True)["robot"] == "goal"


def test_encode_rejects_bad_values():
    _, symbols = lower(_spec())
    with pytest.raises(ValueError):
        encode(symbols, {"robot": 55})
    with pytest.raises(KeyError):
        encode(symbols, {"robot": "nowhere"})
    with pytest.raises(KeyError):
        encode(symbols, {"nobody": 1})


def test_files(tmp_path):
    _, symbols = lower(_spec())
    path = symbols_path(tmp_path / "sym.slugsin")
    assert path.name == "sym.symbols.json"
    write_symbols(path, symbols)
    assert read_symbols(path) == symbols
    (tmp_path / "other.json").write_text('{"format": "else"}')
    with pytest.raises(ValueError):
        read_symbols(tmp_path / "other.json")


def test_lowering_errors_are_located_at_the_clause_origin():
    """Clauses built by the frontend carry the .ltl position; lowering errors point there."""
    from compiler.diagnostics import SpecError

    spec = StructuredSpec(name="gen", inputs=[Variable("a")], outputs=[Variable("c")])
    spec.env_init.append(Clause("a & c", ("mission.ltl", 7, 3)))     # output in ENV_INIT
    spec.sys_trans.append(Clause("a +", ("mission.ltl", 9, 1)))
    spec.sys_trans.append(Clause("a -> c'", None))                    # fine
    with pytest.raises(SpecError) as info:
        lower(spec)
    diags = info.value.diagnostics
    assert [(d.path, d.line, d.column) for d in diags] == [("mission.ltl", 7, 3), ("mission.ltl", 9, 1)]
    assert "cannot be used in [ENV_INIT]" in diags[0].message and "`a & c`" in diags[0].message
