"""Canonical format: round trips, independence from the synthesizer's node numbering,
located errors, minimisation, and the executor's stepping API."""

from __future__ import annotations

import json
import random

import pytest
from automata_support import ARBITER, COUNTER, REQ_GRANT, good_automaton, synthesize

from synthesis.canonical import (canonicalize, minimise, parse_automaton, radix_number, read_automaton,
                                         with_bits, write_automaton, write_text)
from synthesis.loading import from_slugsin_text
from synthesis.model import Automaton, VarInfo, variables_from_bits
from synthesis.strategy import decode_strategy
from synthesis.verify import verify
from synthesis.model import AutomatonSyntaxError


def _renumber(strategy: str, seed: int) -> str:
    """The same strategy with node ids permuted and lists shuffled (another backend's numbering)."""
    data = json.loads(strategy)
    ids = list(data["nodes"])
    rng = random.Random(seed)
    new_ids = [str(i + 100) for i in range(len(ids))]
    rng.shuffle(new_ids)
    mapping = dict(zip(ids, new_ids))
    nodes = {}
    for old in rng.sample(ids, len(ids)):
        node = data["nodes"][old]
        trans = [int(mapping[str(t)]) for t in node["trans"]]
        rng.shuffle(trans)
        nodes[mapping[old]] = {"rank": node["rank"], "state": node["state"], "trans": trans}
    data["nodes"] = nodes
    return json.dumps(data)


@pytest.mark.parametrize("text", [ARBITER, COUNTER, REQ_GRANT])
def test_text_does_not_depend_on_node_numbering(text):
    spec = from_slugsin_text(text, "s.slugsin", "s", None)
    strategy = synthesize(spec.slugsin)
    want = write_text(canonicalize(decode_strategy(strategy, spec)))
    for seed in range(5):
        assert write_text(canonicalize(decode_strategy(_renumber(strategy, seed), spec))) == want


@pytest.mark.parametrize("text", [ARBITER, COUNTER, REQ_GRANT])
def test_write_read_write_is_byte_identical(text, tmp_path):
    _, aut = good_automaton(text)
    path = tmp_path / "a.gka"
    write_automaton(aut, path)
    back = read_automaton(path)
    assert write_text(back) == path.read_text()
    assert back.values == aut.values and back.successors == aut.successors and back.initial == aut.initial


def test_labels_are_valuation_numbers_and_lines_are_sorted():
    _, aut = good_automaton(ARBITER)
    text = write_text(aut).splitlines()
    body = [line for line in text if ":" in line and not line.startswith("#")]
    # r1 r2 g1 g2 = 1 0 1 0 is 0b1010 = 10 (first variable most significant)
    assert any(line.startswith("10: r1=true r2=false | g1=true g2=false ->") for line in body)
    keys = [tuple(int(p) for p in line.split(":")[0].split(".")) for line in body]
    assert keys == sorted(keys)
    for s in range(len(aut)):
        assert aut.labels[s].split(".")[0] == str(radix_number(aut.variables, aut.values[s]))


def test_enum_and_int_values_are_written_by_name_and_number():
    cell = VarInfo("robot", "input", "int", 0, 3, ("robot@0.0.3", "robot@1"), {0: "r0c0", 1: "r0c1", 2: "r1c0", 3: "r1c1"})
    speed = VarInfo("speed", "output", "int", -2, 2, ("speed@0.-2.2", "speed@1", "speed@2"))
    a = Automaton((cell, speed), [(1, -2), (3, 2)], [(1,), (0,)], (0,), "demo", "ab" * 32)
    text = write_text(a)
    assert "input robot int 0 3 names r0c0 r0c1 r1c0 r1c1\n" in text
    assert "output speed int -2 2\n" in text
    # labels: robot index * 5 + (speed + 2)
    assert "5: robot=r0c1 | speed=-2 -> 19\n" in text and "19: robot=r1c1 | speed=2 -> 5\n" in text
    back = parse_automaton(text)
    assert back.decoded(0) == {"robot": "r0c1", "speed": -2}
    assert write_text(back) == text


def test_stepping_api_for_the_executor():
    _, aut = good_automaton(ARBITER)
    s = aut.initial_state({"r1": True, "r2": True})
    assert s is not None and aut.decoded(s)["r1"] is True
    for _ in range(10):
        t = aut.successor(s, {"r1": "true", "r2": True})
        outs = aut.step(s, {"r1": True, "r2": True})
        assert outs == {"g1": aut.decoded(t)["g1"], "g2": aut.decoded(t)["g2"]}
        assert not (outs["g1"] and outs["g2"])
        s = t
    with pytest.raises(KeyError):
        aut.successor(s, {"r1": True})


@pytest.mark.parametrize("bad, message", [
    ("0: r1=false r2=false | g1=false g2=false -> 99\n", "successor 99 is not a state"),
    ("0: r1=false r2=maybe | g1=false g2=false -> 0\n", "'maybe' is not true or false"),
    ("7: r1=false r2=false | g1=false g2=false -> 7\n", "label 7 does not match"),
    ("0: r1=false | g1=false g2=false -> 0\n", "expected 4 values"),
    ("0 r1=false\n", "expected 'LABEL: VALUES -> SUCCESSORS'"),
])
def test_malformed_files_give_located_errors(bad, message):
    head = ("format gaitkeeper-automaton/1\nspec t\nslugsin-sha256 -\ninput r1 bool\ninput r2 bool\n"
            "output g1 bool\noutput g2 bool\nstates 1 transitions 1\ninitial 0\n")
    with pytest.raises(AutomatonSyntaxError) as err:
        parse_automaton(head + bad, "x.gka")
    hits = [d for d in err.value.diagnostics if message in d.message]
    assert hits and hits[0].path == "x.gka" and hits[0].line == 10 and hits[0].column >= 1


def _duplicated(aut: Automaton, seed: int) -> Automaton:
    """``aut`` with every state doubled and edges sent to either copy at random: bisimilar
    to ``aut`` by construction."""
    rng = random.Random(seed)
    n = len(aut)
    values = list(aut.values) * 2
    succ = [tuple(sorted({t + n * rng.randrange(2) for t in aut.successors[s % n]})) for s in range(2 * n)]
    initial = tuple(sorted({s + n * rng.randrange(2) for s in aut.initial}))
    return Automaton(aut.variables, values, succ, initial, aut.spec, aut.slugsin_sha256)


@pytest.mark.parametrize("text", [ARBITER, COUNTER, REQ_GRANT])
def test_minimise_undoes_duplication_and_keeps_winning(text):
    spec, aut = good_automaton(text)
    small = minimise(aut)
    assert len(small) <= len(aut)
    assert verify(spec.slugsin, small).ok
    for seed in range(3):
        big = _duplicated(aut, seed)
        assert len(canonicalize(big)) > len(aut) or seed  # duplication usually survives canonicalize
        assert write_text(minimise(big)) == write_text(small)


def test_minimise_merges_exactly_the_bisimilar_copies():
    # Two copies of "x=0" that behave the same, and one that does not.
    v = (VarInfo("x", "input", "bool", 0, 1, ("x",)),)
    a = Automaton(v, [(False,), (False,), (False,), (True,)], [(3,), (3,), (2,), (0, 1)], (0, 1, 2))
    assert len(canonicalize(a)) == 4
    m = minimise(a)
    assert len(m) == 3 and sorted(m.labels) == ["0", "0.1", "1"]


def test_variables_inferred_from_slugs_bit_names():
    vs = variables_from_bits(["a", "n@0.2.6", "n@1", "n@2", "b"], ["m@0.0.1"])
    assert [(v.name, v.kind, v.lo, v.hi, len(v.bits), v.owner) for v in vs] == [
        ("a", "bool", 0, 1, 1, "input"), ("n", "int", 2, 6, 3, "input"), ("b", "bool", 0, 1, 1, "input"),
        ("m", "int", 0, 1, 1, "output")]
    assert vs[1].encode(5) == {"n@0.2.6": True, "n@1": True, "n@2": False}
    assert vs[1].decode(vs[1].encode(5)) == 5


def test_with_bits_rejects_other_variables():
    _, aut = good_automaton(ARBITER)
    other = variables_from_bits(["r1", "r3"], ["g1", "g2"])
    from synthesis.model import AutomatonError

    with pytest.raises(AutomatonError):
        with_bits(aut, other)


def test_crlf_files_read_like_lf_files(tmp_path):
    """A checked-out-on-Windows automaton (CRLF) is the same automaton (read as text-mode open would)."""
    _spec, aut = good_automaton(ARBITER, "arbiter")
    text = write_text(aut)
    lf, crlf = tmp_path / "lf.gka", tmp_path / "crlf.gka"
    lf.write_bytes(text.encode())
    crlf.write_bytes(text.replace("\n", "\r\n").encode())
    assert write_text(read_automaton(crlf)) == write_text(read_automaton(lf)) == text


def test_a_text_read_twice_gives_equal_automata_of_their_own():
    """The reader remembers the last texts it parsed (a simulator run reads the action game's
    automaton more than once): the second read equals a fresh parse, and changing one result
    changes no other."""
    _, aut = good_automaton(ARBITER)
    text = write_text(aut)
    first, second = parse_automaton(text, "a.gka"), parse_automaton(text, "b.gka")
    assert first is not second and write_text(first) == write_text(second) == text
    first.values[0] = first.values[1]
    first.successors.append(())
    first.labels[0] = "changed"
    first.initial = ()
    third = parse_automaton(text)
    assert write_text(third) == text and third.values == aut.values and third.initial == aut.initial
    # a malformed text is never remembered: each read raises, located in its own file
    bad = text.replace("r2=false", "r2=maybe", 1)
    for name in ("x.gka", "y.gka"):
        with pytest.raises(AutomatonSyntaxError) as err:
            parse_automaton(bad, name)
        assert err.value.diagnostics[0].path == name and "'maybe' is not true or false" in str(err.value)


@pytest.mark.parametrize("row, message", [
    ("0: r2=false r1=false | g1=false g2=false -> 0\n", "expected 'r1=VALUE', found 'r2=false'"),
    ("0: r1=false r2=false g1=false | g2=false -> 0\n", "expected '|' between inputs and outputs"),
    ("0: r1=false r2=false | g1=false g2=0 -> 0\n", "'0' is not true or false"),
    ("0.0: r1=false r2=false | g1=false g2=false -> 0.0\n", "label 0.0 does not match"),
])
def test_rows_with_known_tokens_in_the_wrong_place_are_errors(row, message):
    """Every token of these rows is one the reader has seen in a good row before (tokens are
    remembered while reading): each is still checked where it stands."""
    head = ("format gaitkeeper-automaton/1\nspec t\nslugsin-sha256 -\ninput r1 bool\ninput r2 bool\n"
            "output g1 bool\noutput g2 bool\nstates 2 transitions 2\ninitial 0\n"
            "0: r1=false r2=false | g1=false g2=false -> 0\n")
    parse_automaton(head.replace("states 2 transitions 2", "states 1 transitions 1"))
    with pytest.raises(AutomatonSyntaxError) as err:
        parse_automaton(head + row, "x.gka")
    hits = [d for d in err.value.diagnostics if message in d.message]
    assert hits and hits[0].line == 11, [d.message for d in err.value.diagnostics]
