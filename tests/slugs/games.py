"""A seeded generator of small random GR(1) games written as ``.slugsin`` text.

``random_game(rng)`` returns the text of one game with 0-3 input bits and 1-4 output bits
(at most 7 in all, so that tests/slugs/reference.py can enumerate it). The games exercise
what the synthesizer must read and decide: repeated sections in shuffled order, comments
and blank lines, empty or unsatisfiable initial conditions, safety clauses on both sides,
liveness goals with primed bits, no goals at all, and memo buffers (``$``/``?``, nested).
The generator builds formulas as small trees and writes them in SLUGS's prefix syntax;
the meaning of the text is whatever synthesis/slugsin_reader.py reads from it.

``write_games(folder, seed, count)`` writes the first ``count`` games of one seed to files and
reads each back as an explicit game (the fixtures of the extension, analysis and trace tests).

``run_ours(flags, spec)`` runs our synthesizer once; ``games_of(tmp_path_factory, name, seed,
count)`` is the body of the test modules' seeded-games fixtures.

``mutate_to_error(rng, text)`` breaks one formula line of a game in one of the ways the
format forbids, for the error-agreement test.
"""

from __future__ import annotations

import random
import subprocess
from pathlib import Path

#: Our synthesizer, as ``make build`` leaves it.
OURS = Path(__file__).resolve().parents[2] / "slugs" / "build" / "slugs"

# A formula tree: ("v", name) | ("c", "0"/"1") | ("!", a) | (op, a, b) with op in "&|^".


def _literal(rng: random.Random, names):
    leaf = ("v", rng.choice(names))
    return ("!", leaf) if rng.random() < 0.5 else leaf


def _tree(rng: random.Random, names, depth: int):
    if depth <= 0 or rng.random() < 0.25:
        if rng.random() < 0.06:
            return ("c", rng.choice("01"))
        return _literal(rng, names)
    r = rng.random()
    if r < 0.12:
        return ("!", _tree(rng, names, depth - 1))
    op = "|" if r < 0.55 else "&" if r < 0.85 else "^"
    return (op, _tree(rng, names, depth - 1), _tree(rng, names, depth - 1))


def _clause(rng: random.Random, names, width: int):
    """A disjunction of ``width`` literals (safety constraints are mostly of this form)."""
    f = _literal(rng, names)
    for _ in range(width - 1):
        f = ("|", f, _literal(rng, names))
    return f


def _subtrees(f):
    yield f
    for child in f[1:]:
        if isinstance(child, tuple):
            yield from _subtrees(child)


def _size(f) -> int:
    return sum(1 for _ in _subtrees(f))


def _emit(rng: random.Random, f, repl: dict, p_buffer: float) -> str:
    """Prefix text of tree ``f``; subtrees in ``repl`` become ``? i`` recalls. A memo
    buffer is introduced only where no outer recall is pending (recalls refer to the
    innermost buffer)."""
    if f in repl:
        return f"? {repl[f]}"
    if f[0] in ("v", "c"):
        return f[1]
    if not repl and rng.random() < p_buffer:
        compound = sorted({g for g in _subtrees(f) if g != f and g[0] not in ("v", "c")}, key=repr)
        if compound or rng.random() < 0.3:
            rng.shuffle(compound)
            chosen = sorted(compound[: rng.randint(1, 2)], key=_size) if compound else []
            entries = []
            for i, g in enumerate(chosen):
                earlier = {h: j for j, h in enumerate(chosen[:i]) if h != g}
                entries.append(_emit(rng, g, earlier, p_buffer / 2))
            entries.append(_emit(rng, f, {g: j for j, g in enumerate(chosen)}, 0.0))
            return f"$ {len(entries)} " + " ".join(entries)
    if f[0] == "!":
        return "! " + _emit(rng, f[1], repl, p_buffer)
    return f"{f[0]} {_emit(rng, f[1], repl, p_buffer)} {_emit(rng, f[2], repl, p_buffer)}"


def random_game(rng: random.Random) -> str:
    """The ``.slugsin`` text of one random game drawn from ``rng`` (deterministic)."""
    n_in = rng.choice([0, 1, 1, 2, 2, 2, 3])
    n_out = rng.choice([1, 1, 2, 2, 3, 3, 4])
    if n_in + n_out > 7:
        n_out = 7 - n_in
    style = rng.random()
    inputs = [f"e{k}" if style < 0.7 else f"env@{k}.0.{n_in}" for k in range(n_in)]
    outputs = [f"s{k}" if style < 0.7 else f"sys_{k}" for k in range(n_out)]
    ins, outs = inputs, outputs
    ins_p = [v + "'" for v in ins]
    outs_p = [v + "'" for v in outs]
    everything = ins + outs + ins_p + outs_p

    sections: dict[str, list] = {s: [] for s in
                                  ("ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS")}
    if ins:
        for _ in range(rng.choice([0, 0, 1, 1, 2])):
            sections["ENV_INIT"].append(_tree(rng, ins, 2))
    if rng.random() < 0.05:
        sections["ENV_INIT"].append(("c", "0") if not ins or rng.random() < 0.5 else
                                    ("&", ("v", ins[0]), ("!", ("v", ins[0]))))
    for _ in range(rng.choice([0, 1, 1, 2])):
        sections["SYS_INIT"].append(_tree(rng, ins + outs, 2))
    if rng.random() < 0.05:
        sections["SYS_INIT"].append(("c", "0"))
    if ins:
        for _ in range(rng.choice([0, 1, 1, 2])):
            sections["ENV_TRANS"].append(_clause(rng, ins + outs + ins_p, rng.randint(1, 3))
                                         if rng.random() < 0.7 else _tree(rng, ins + outs + ins_p, 3))
    for _ in range(rng.choice([0, 1, 2, 2, 3])):
        sections["SYS_TRANS"].append(_clause(rng, everything, rng.randint(1, 3))
                                     if rng.random() < 0.7 else _tree(rng, everything, 3))
    for _ in range(rng.choice([0, 0, 1, 1, 2])):
        sections["ENV_LIVENESS"].append(_tree(rng, ins + ins_p + outs if ins else everything, 2))
    for _ in range(rng.choice([0, 1, 1, 2, 3])):
        sections["SYS_LIVENESS"].append(_tree(rng, everything, 2))

    p_buffer = 0.25
    out: list[str] = []

    def filler():
        r = rng.random()
        if r < 0.08:
            out.append("# " + rng.choice(["comment", "[NOT_A_SECTION]", "$ 3 ? 9", ""]))
        elif r < 0.15:
            out.append("")

    # Declarations first (a formula may only use bits declared before it), split at random.
    for header, names in (("INPUT", inputs), ("OUTPUT", outputs)):
        cut = rng.randint(0, len(names)) if rng.random() < 0.3 else len(names)
        for part in (names[:cut], names[cut:]):
            if part or rng.random() < 0.3:
                out.append(f"[{header}]")
                filler()
                out.extend(("  " + n) if rng.random() < 0.1 else n for n in part)
                filler()
    # Formula sections in shuffled order, some split into two headers of the same kind.
    chunks = []
    for name, formulas in sections.items():
        if not formulas and rng.random() < 0.5:
            continue
        cut = rng.randint(0, len(formulas)) if len(formulas) > 1 and rng.random() < 0.4 else len(formulas)
        chunks.append((name, formulas[:cut]))
        if cut < len(formulas):
            chunks.append((name, formulas[cut:]))
    rng.shuffle(chunks)
    for name, formulas in chunks:
        out.append(f"[{name}]")
        for f in formulas:
            filler()
            out.append(_emit(rng, f, {}, p_buffer))
        filler()
    return "\n".join(out) + "\n"


def mutate_to_error(rng: random.Random, text: str) -> str:
    """``text`` with one formula line broken (an unknown variable, a primed output in an
    assumption, a stray token, a missing operand, a bad recall), or an unknown section."""
    lines = text.splitlines()
    section = None
    candidates = []
    for k, line in enumerate(lines):
        s = line.strip()
        if s.startswith("["):
            section = s
        elif s and not s.startswith("#") and section not in ("[INPUT]", "[OUTPUT]"):
            candidates.append((k, section))
    kind = rng.choice(["unknown", "stray", "missing", "recall", "section", "primed"])
    if not candidates or kind == "section":
        lines.insert(rng.randint(0, len(lines)), "[ENV_SAFETY]")
        return "\n".join(lines) + "\n"
    k, section = rng.choice(candidates)
    if kind == "unknown":
        lines[k] = "& nosuchbit " + lines[k]
    elif kind == "stray":
        lines[k] = lines[k] + " 1"
    elif kind == "missing":
        lines[k] = "| " + lines[k]
    elif kind == "recall":
        lines[k] = "$ 2 " + lines[k] + " ? 5"
    else:
        outputs = []
        sec = None
        for line in lines:
            s = line.strip()
            if s.startswith("["):
                sec = s
            elif sec == "[OUTPUT]" and s and not s.startswith("#"):
                outputs.append(s)
        if section in ("[ENV_INIT]", "[SYS_INIT]", "[ENV_TRANS]"):
            lines[k] = f"& {outputs[0]}' " + lines[k]
        else:
            lines[k] = "& nosuchbit' " + lines[k]
    return "\n".join(lines) + "\n"


def write_game_files(folder, seed: int, count: int) -> list:
    """The first ``count`` games of ``random.Random(seed)``, written to
    ``folder/gameNNN.slugsin``: their paths."""
    rng = random.Random(seed)
    paths = []
    for k in range(count):
        path = folder / f"game{k:03d}.slugsin"
        path.write_text(random_game(rng))
        paths.append(path)
    return paths


def write_games(folder, seed: int, count: int) -> list:
    """write_game_files, each game also read back: a list of (path, text, the explicit game
    read from it)."""
    from synthesis.slugsin_reader import parse_slugsin

    from .reference import ExplicitGame

    out = []
    for path in write_game_files(folder, seed, count):
        text = path.read_text()
        out.append((path, text, ExplicitGame(parse_slugsin(text, str(path)))))
    return out


def run_ours(flags, spec, stdin: str | None = None) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of one run of OURS with ``flags`` on ``spec`` (60 s at most)."""
    proc = subprocess.run([str(OURS), *map(str, flags), str(spec)], capture_output=True, text=True, timeout=60,
                          input=stdin)
    return proc.returncode, proc.stdout, proc.stderr


def games_of(tmp_path_factory, name: str, seed: int, count: int) -> list:
    """write_games into a fresh temporary folder ``name``; fails the test, without a traceback,
    when OURS has not been built."""
    import pytest

    if not OURS.is_file():
        pytest.fail(f"{OURS} is missing: run `make build`", pytrace=False)
    return write_games(tmp_path_factory.mktemp(name), seed, count)
