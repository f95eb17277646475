"""``gaitkeeper explain SPEC [--json] [--strict]``: why a spec is unrealizable, or why its
realizability may be hollow (docs/language.md, "When a spec is unrealizable").

The spec is compiled (``compiler.compile_spec``) and its clauses are grouped by source
origin: every ``.slugsin`` formula line that a source clause produced -- one line per clause,
or many when a quantifier, a define or a belief declaration expands -- belongs to the group of
that clause's ``file:line:col`` and kind (assumption or guarantee). Generated lines with no
clause of their own (the range limits of variables) are always in force. The groups go to
``slugs --explain`` (slugs/src/core.cpp), which does the fixpoint work:

- *unrealizable*: a minimal unrealizable core by QuickXplain over the guarantee groups with
  cached, reused fixpoints and contained sets. With the assumptions fixed, dropping a
  guarantee only helps the system and dropping an assumption only helps the environment, so
  a set of clauses that is unrealizable on its own and turns realizable when any one clause
  is dropped consists of guarantees (all assumptions in force). The assumptions that
  constrain the variables the core reads are listed after it as the ones that take part.
- *realizable*: vacuity (no play at all meets every assumption; then a minimal unsatisfiable
  set of assumptions is printed) and well-separation (Maoz and Ringert, FSE 2016: the system,
  keeping its initial condition and safety guarantees, cannot force the environment to break
  an assumption from an initial state; otherwise the play that does it is printed).

Exit statuses (gaitkeeper/errors.py): 3 unrealizable, 0 realizable, 4 realizable with a
warning under ``--strict``, 1 a bad spec, 2 usage.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from gaitkeeper.usage import UsageParser, report_error
from synthesis.loading import LoadedSpec, from_slugsin_text, load_spec
from synthesis.model import AutomatonError, VarInfo
from synthesis.slugsin_reader import SECTIONS as _ALL_SECTIONS, variables_of
from gaitkeeper.errors import EXIT_UNREALIZABLE, EXIT_WARNINGS, BackendError, GaitkeeperError, require_input
from gaitkeeper import interrupt, resources

#: Our synthesizer: slugs/build/slugs of a checkout, or the one an installed package carries
#: (gaitkeeper/resources.py), as for synth.
OUR_SLUGS = resources.synthesizer()
SECTIONS = _ALL_SECTIONS[2:]  # the formula sections
_ENV_SECTIONS = ("ENV_INIT", "ENV_TRANS", "ENV_LIVENESS")


class ExplainError(BackendError):
    """``slugs --explain`` failed or said something we cannot read."""


@dataclass
class Group:
    """The formula lines of one source clause: ``kind`` is ``assume`` or ``guarantee``;
    ``lines`` are ``(section, index)`` pairs into the compiled spec."""

    gid: int
    kind: str
    file: str
    line: int
    col: int
    text: str
    lines: list[tuple[str, int]] = field(default_factory=list)

    def location(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    def as_json(self) -> dict:
        return {"file": self.file, "line": self.line, "col": self.col, "kind": self.kind, "text": self.text}


# ---- the text of a clause as written ---------------------------------------------------------

def _strip_comment(line: str) -> str:
    """``line`` without a trailing ``# comment`` (a ``#`` inside a string is kept)."""
    quoted = False
    for k, ch in enumerate(line):
        if ch == '"':
            quoted = not quoted
        elif ch == "#" and not quoted:
            return line[:k]
    return line


def clause_text(lines: list[str], line: int, col: int) -> str:
    """The source clause starting at ``line``:``col`` (1-based) as one line: its first line
    from the column on, then the continuation lines (indented, not blank, not a comment; a
    ``{`` block up to its closing brace), comments dropped and blanks collapsed."""
    if not 1 <= line <= len(lines):
        return ""
    first = lines[line - 1]
    head = first[:col - 1].strip()
    # a declaration located at its name ("belief obstacle {" at "obstacle") keeps its keyword
    start = col - 1 if not re.fullmatch(r"[A-Za-z_]+", head) else len(first) - len(first.lstrip())
    parts = [_strip_comment(first[start:])]
    depth = parts[0].count("{") - parts[0].count("}")
    k = line
    while k < len(lines):
        nxt = lines[k]
        body = _strip_comment(nxt)
        if depth > 0:
            if body.strip():
                parts.append(body)
            depth += body.count("{") - body.count("}")
            k += 1
            continue
        if not nxt[:1].isspace() or not body.strip():
            break
        parts.append(body)
        k += 1
    return " ".join(" ".join(p.split()) for p in parts if p.strip())


class _Sources:
    """Source files read once each (for clause texts)."""

    def __init__(self, known: dict | None = None):
        self.cache: dict[str, list[str]] = {k: v.splitlines() for k, v in (known or {}).items()}

    def lines(self, path: str) -> list[str]:
        if path not in self.cache:
            try:
                self.cache[path] = Path(path).read_text(encoding="utf-8").splitlines()
            except (OSError, UnicodeDecodeError):
                self.cache[path] = []
        return self.cache[path]


# ---- grouping ---------------------------------------------------------------------------------

def _slugsin_line_numbers(text: str) -> dict[str, list[int]]:
    """For a ``.slugsin`` text: the 1-based file line of every formula line, per section."""
    out: dict[str, list[int]] = {s: [] for s in SECTIONS}
    section = None
    for k, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            section = line[1:-1]
            continue
        if section in out:
            out[section].append(k)
    return out


def group_clauses(path: str, loaded: LoadedSpec, structured, sources: dict | None = None) -> list[Group]:
    """The clause groups of a compiled spec (module docstring), numbered in order of first
    appearance (sections in slugsin order, clauses in order)."""
    src = _Sources(sources)
    groups: list[Group] = []
    by_key: dict[tuple, Group] = {}

    def add(key, kind, file, line, col, text, sec, idx):
        g = by_key.get(key)
        if g is None:
            g = Group(len(groups), kind, file, line, col, text)
            by_key[key] = g
            groups.append(g)
        g.lines.append((sec, idx))

    slug = loaded.slugsin
    if structured is None:  # a raw .slugsin: every formula line is a clause of its own
        numbers = _slugsin_line_numbers(loaded.slugsin_text)
        text_lines = loaded.slugsin_text.splitlines()
        for sec in SECTIONS:
            kind = "assume" if sec in _ENV_SECTIONS else "guarantee"
            for idx, ln in enumerate(numbers[sec]):
                add((sec, idx), kind, path, ln, 1, f"[{sec}] {text_lines[ln - 1].strip()}", sec, idx)
        return groups
    for sec in SECTIONS:
        kind = "assume" if sec in _ENV_SECTIONS else "guarantee"
        clauses = structured.section(sec)
        n_lines = len(slug.section(sec))
        for idx, clause in enumerate(clauses[:n_lines]):
            if clause.origin is None:
                add(("generated", sec, idx), kind, path, 1, 1, f"(generated) {clause.text}", sec, idx)
                continue
            file, line, col = clause.origin
            add((kind, file, line, col), kind, file, line, col,
                clause_text(src.lines(file), line, col) or clause.text, sec, idx)
    return groups


# ---- running slugs --explain ------------------------------------------------------------------

@dataclass
class Report:
    """What ``slugs --explain`` found, with the groups it refers to."""

    verdict: str
    core: list[Group] = field(default_factory=list)
    vacuous: bool = False
    vacuity_core: list[Group] = field(default_factory=list)
    well_separated: bool = True
    play_bits: list[str] = field(default_factory=list)
    play_end: str = ""
    stats: str = ""
    seconds: float = 0.0
    #: groups with the same compiled lines as a group the search kept (``same_lines:``):
    #: the kept group's id -> the others
    same_lines: dict[int, list[Group]] = field(default_factory=dict)
    core_guess: str = ""  #: with a guess: hit (it was the core), shrunk (clauses to spare) or missed


def _explain_files(tmp: Path, slugsin_text: str, groups: list[Group]) -> tuple[Path, Path]:
    """Write the spec and its groups file (``SECTION INDEX GROUP`` rows, docs/slugs.md, "Explain
    mode") into the folder ``tmp``; returns their paths."""
    spec_path = Path(tmp) / "spec.slugsin"
    spec_path.write_text(slugsin_text, encoding="utf-8")
    return spec_path, _groups_file(tmp, groups)


def _groups_file(tmp: Path, groups: list[Group]) -> Path:
    """Write the groups file (``SECTION INDEX GROUP`` rows) into the folder ``tmp``; returns its path."""
    groups_path = Path(tmp) / "spec.groups"
    rows = [f"{sec} {idx} {g.gid}" for g in groups for sec, idx in g.lines]
    groups_path.write_text("# SECTION INDEX GROUP\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return groups_path


def _missing_binary(binary: Path) -> ExplainError:
    fix = resources.synthesizer_fix() if binary == OUR_SLUGS else "name a built slugs binary"
    return ExplainError(f"the synthesizer {binary} does not exist ({fix})")


def run_explain(slugsin_text: str, groups: list[Group], binary: Path = OUR_SLUGS,
                on_verdict=None, core_guess: list[Group] | None = None) -> Report:
    """Run ``slugs --explain`` on ``slugsin_text`` with ``groups`` (the checks alone, for a
    spec known to be realizable, run beside synth's verification: :class:`SynthChecks`);
    ``on_verdict(verdict)`` is called as soon as the verdict is known (the core search may
    then run for a while). ``core_guess``: guarantee groups the core search starts from
    (``--coreGuess``, docs/slugs.md, "Explain mode"; the core is minimal whatever the guess).
    The child dies with us (``gaitkeeper.interrupt``). Raises :class:`ExplainError` when it
    fails."""
    if not binary.is_file():
        raise _missing_binary(binary)
    t0 = time.monotonic()
    out_lines: list[str] = []
    with tempfile.TemporaryDirectory(prefix="gk-explain-") as tmp:
        spec_path, groups_path = _explain_files(Path(tmp), slugsin_text, groups)
        cmd = [str(binary), "--explain", "--groups", str(groups_path), str(spec_path)]
        if core_guess:
            cmd[2:2] = ["--coreGuess", ",".join(str(g.gid) for g in core_guess)]
        with open(Path(tmp) / "stderr", "w+", encoding="utf-8") as err_file:
            try:
                proc = interrupt.spawn(cmd, stdout=subprocess.PIPE,
                                       stderr=err_file, text=True, preexec_fn=interrupt.child_preexec())
            except OSError as exc:
                raise ExplainError(f"cannot run {binary}: {exc.strerror or exc}") from None
            try:
                for line in proc.stdout:  # type: ignore[union-attr]
                    out_lines.append(line.rstrip("\n"))
                    if line.startswith("verdict: ") and on_verdict is not None:
                        on_verdict(line.split(": ", 1)[1].strip())
                interrupt.wait(proc)
            except BaseException:
                proc.kill()
                proc.wait()
                raise
            err_file.seek(0)
            stderr = err_file.read()
    rep = _read_report(binary, proc.returncode, out_lines, stderr, groups, checks_only=False)
    rep.seconds = time.monotonic() - t0
    return rep


def _read_report(binary: Path, returncode: int, out_lines: list[str], stderr: str, groups: list[Group],
                 checks_only: bool) -> Report:
    """The :class:`Report` of one ``slugs --explain`` run from its exit status, its stdout's
    ``key: value`` lines (docs/slugs.md, "Explain mode") and its stderr; raises
    :class:`ExplainError` when the run failed or gave no verdict."""
    if returncode != 0:
        err = [ln for ln in stderr.splitlines() if ln.strip()] or [f"exit status {returncode}"]
        raise ExplainError(f"{binary.name} --explain failed: " + "; ".join(err[:3]))
    rep = Report(verdict="")
    by_id = {g.gid: g for g in groups}

    def ids(text: str) -> list[Group]:
        return [by_id[int(t)] for t in text.split()]

    for line in out_lines:
        key, _, value = line.partition(": ")
        if key == "verdict":
            rep.verdict = value.strip()
        elif key == "core":
            rep.core = ids(value)
        elif key == "vacuous":
            rep.vacuous = value.strip() == "1"
        elif key == "vacuity_core":
            rep.vacuity_core = ids(value)
        elif key == "well_separated":
            rep.well_separated = value.strip() == "1"
        elif key == "play":
            rep.play_bits.append(value.strip())
        elif key == "play_end":
            rep.play_end = value.strip()
        elif key == "stats":
            rep.stats = value.strip()
        elif key == "core_guess":
            rep.core_guess = value.strip()
        elif key == "same_lines":
            first, *others = value.split()
            rep.same_lines[int(first)] = ids(" ".join(others))
    if checks_only:
        rep.verdict = "realizable"
    if rep.verdict not in ("realizable", "unrealizable"):
        raise ExplainError(f"{binary.name} --explain gave no verdict")
    return rep


# ---- source terms -----------------------------------------------------------------------------

def _values(bits_text: str, loaded: LoadedSpec) -> dict[str, str]:
    names = list(loaded.slugsin.inputs) + list(loaded.slugsin.outputs)
    bits = {n: c == "1" for n, c in zip(names, bits_text)}
    out = {}
    for v in loaded.variables:
        try:
            out[v.name] = v.show(v.decode(bits))
        except (ValueError, KeyError):
            out[v.name] = "?"
    return out


def _show(values: dict[str, str], variables: tuple[VarInfo, ...]) -> str:
    ins = " ".join(f"{v.name}={values[v.name]}" for v in variables if v.owner == "input")
    outs = " ".join(f"{v.name}={values[v.name]}" for v in variables if v.owner == "output")
    return f"{ins} | {outs}"


def forcing_play(rep: Report, loaded: LoadedSpec, groups: list[Group]) -> dict:
    """The play of a non-well-separated spec in source terms: ``steps`` (values per step),
    ``end`` and the rendered ``lines``."""
    steps = [_values(b, loaded) for b in rep.play_bits]
    end = rep.play_end
    start = None
    m = re.match(r"cycle (\d+) goal (\d+)", end)
    if m:
        start, goal = int(m.group(1)), int(m.group(2))
    lines = [f"  {'cycle>' if k == start else '      '} {k:>3}. {_show(s, loaded.variables)}"
             for k, s in enumerate(steps)]
    env_goals = [g for g in groups for sec, _ in g.lines if sec == "ENV_LIVENESS"]
    if end == "deadlock":
        lines[-1] += "  <- the environment has no move its assumptions allow"
        why = "the environment is left with no legal move"
    elif m:
        named = (f"{env_goals[goal].location()} ({env_goals[goal].text})" if goal < len(env_goals)
                 else f"environment goal {goal}")
        lines.append(f"         back to step {start}, forever: the assumption {named} never holds")
        why = f"the assumption {named} never holds again"
    else:
        why = end or "unknown"
    return {"kind": "forcing", "end": end, "why": why, "steps": steps, "bits": list(rep.play_bits),
            "lines": lines}


def _variables_read(loaded: LoadedSpec, g: Group) -> set[str]:
    """The source variables the formula lines of ``g`` read."""
    bit_owner = {b: v.name for v in loaded.variables for b in v.bits}
    names: set[str] = set()
    for sec, idx in g.lines:
        for bit in variables_of(loaded.slugsin.section(sec)[idx]):
            name = bit_owner.get(bit.rstrip("'"))
            if name:
                names.add(name)
    return names


def related_assumptions(loaded: LoadedSpec, groups: list[Group], core: list[Group]) -> list[Group]:
    """The assumption groups that constrain a variable some clause of ``core`` reads."""
    read: set[str] = set()
    for g in core:
        read |= _variables_read(loaded, g)
    return [g for g in groups if g.kind == "assume" and _variables_read(loaded, g) & read]


# ---- the command ------------------------------------------------------------------------------

@dataclass
class Explanation:
    """Everything ``explain`` prints, and the JSON object of ``--json``."""

    verdict: str
    core: list[Group]
    related: list[Group]
    vacuous: bool
    vacuity_core: list[Group]
    well_separated: bool
    play: dict
    warnings: list[str]
    stats: str
    seconds: float
    #: per core clause with the same compiled lines as other clauses: (it, the others); a
    #: core with one of the others in its place is minimal too
    alternatives: list[tuple[Group, list[Group]]] = field(default_factory=list)
    core_guess: str = ""  #: with ``core_guess``: hit, shrunk or missed (Report.core_guess)

    def as_json(self) -> dict:
        return {"verdict": self.verdict, "core": [g.as_json() for g in self.core],
                "core_alternatives": [{"clause": g.as_json(), "same_lines": [o.as_json() for o in others]}
                                      for g, others in self.alternatives],
                "assumptions_in_play": [g.as_json() for g in self.related],
                "notes": untracked_belief_notes(self.related),
                "vacuous": self.vacuous, "vacuity_core": [g.as_json() for g in self.vacuity_core],
                "well_separated": self.well_separated, "play": self.play, "warnings": self.warnings}


def _compile(path: Path):
    """(LoadedSpec, StructuredSpec or None, sources, compiler warnings as text)."""
    if path.suffix == ".slugsin":
        return load_spec(path), None, {}, []
    from compiler.api import compile_spec

    compiled = compile_spec(str(path))
    loaded = from_slugsin_text(compiled.slugsin_text, str(path), compiled.symbols.get("spec") or path.stem,
                               compiled.symbols)
    # compiler warnings, among them constants outside a variable's range (compiler/ranges.py)
    warnings = [d.headline() for d in compiled.warnings]
    goals = list(compiled.structured.sys_liveness)
    if len(goals) == len(loaded.slugsin.sys_liveness):  # as synthesis/loading.py: the goals' origins
        loaded.sys_goal_origins = tuple(f"{c.origin[0]}:{c.origin[1]}:{c.origin[2]}" if c.origin else None
                                        for c in goals)
    return loaded, compiled.structured, dict(compiled.sources), warnings


def guess_groups(groups: list[Group], locations: list[str]) -> list[Group]:
    """The guarantee clauses of ``groups`` at ``locations`` (``FILE:LINE``, the file as the
    report names it or any path to it). Raises :class:`ExplainError` for a location with no
    guarantee clause."""
    out = []
    for loc in locations:
        file, _, line = loc.rpartition(":")
        hits = [g for g in groups if g.kind == "guarantee" and line.isdigit() and g.line == int(line)
                and (g.file == file or Path(g.file).resolve() == Path(file).resolve())]
        if not file or not hits:
            raise ExplainError(f"--core-guess: no guarantee clause at '{loc}' (give FILE:LINE of a guarantee "
                               "as the core lines name it)")
        out += hits
    return out


def explain(path: Path, counterplay: bool = True, progress=None, core_guess: list[str] | None = None) -> Explanation:
    """Explain the spec at ``path`` (module docstring). For an unrealizable spec the
    counterstrategy (for the summary play) is computed while the core search runs.
    ``progress`` (a synthesis.synth.Progress, or None) shows the stages. ``core_guess``:
    ``FILE:LINE`` of guarantee clauses the core search starts from (:func:`guess_groups`)."""
    stage = progress.start if progress is not None else (lambda text: None)
    stage(f"compiling {path}")
    loaded, structured, sources, warnings = _compile(path)
    groups = group_clauses(str(path), loaded, structured, sources)
    guess = guess_groups(groups, core_guess) if core_guess else None
    stage(f"deciding {path} ({len(groups)} clauses)")
    with tempfile.TemporaryDirectory(prefix="gk-explain-") as tmp:
        counter: list = []

        def start_counterstrategy(verdict: str) -> None:
            stage("searching a minimal unrealizable core" if verdict == "unrealizable"
                  else "checking vacuity and well-separation")
            if verdict == "unrealizable" and counterplay:
                spec_path = Path(tmp) / "counter.slugsin"
                spec_path.write_text(loaded.slugsin_text, encoding="utf-8")
                out = open(Path(tmp) / "counter.txt", "w+", encoding="utf-8")
                err = open(Path(tmp) / "counter.err", "w+", encoding="utf-8")
                counter.append((interrupt.spawn([str(OUR_SLUGS), "--counterStrategy", str(spec_path)],
                                                stdout=out, stderr=err, text=True,
                                                preexec_fn=interrupt.child_preexec()), out, err))

        try:
            rep = run_explain(loaded.slugsin_text, groups, on_verdict=start_counterstrategy, core_guess=guess)
        except BaseException:
            for proc, out, err in counter:
                proc.kill()
                proc.wait()
                out.close()
                err.close()
            raise
        play: dict = {}
        related: list[Group] = []
        if rep.verdict == "unrealizable":
            related = related_assumptions(loaded, groups, rep.core)
            for proc, out, err in counter:
                interrupt.wait(proc)
                out.seek(0)
                err.seek(0)
                play = _counterplay(loaded, proc.returncode, out.read(), err.read())
                out.close()
                err.close()
        elif not rep.well_separated and rep.play_bits:
            play = forcing_play(rep, loaded, groups)
    if progress is not None:
        progress.finish()
    alternatives = [(g, rep.same_lines[g.gid]) for g in rep.core if g.gid in rep.same_lines]
    return Explanation(rep.verdict, rep.core, related, rep.vacuous, rep.vacuity_core, rep.well_separated,
                       play, warnings, rep.stats, rep.seconds, alternatives, rep.core_guess)


def _counterplay(loaded: LoadedSpec, status: int, text: str, stderr: str) -> dict:
    """The summary play (synthesis/counterplay.py) of the whole spec's counterstrategy ``text``."""
    from synthesis.counterplay import summary
    from synthesis.strategy import parse_counterstrategy

    if status != 0:
        return {"kind": "counterplay", "lines": [f"(no counterstrategy: {stderr.strip()[:200]})"]}
    try:
        states = parse_counterstrategy(text, loaded.variables)
        shown = summary(states, loaded.slugsin, loaded.variables, loaded.sys_goal_origins)
    except AutomatonError as exc:
        shown = f"(could not decode the counterstrategy: {exc})"
    return {"kind": "counterplay", "lines": shown.splitlines()}


def untracked_belief_notes(related: list[Group]) -> list[str]:
    """A note for each belief declaration among ``related`` that is not tracked
    (``track: false``, docs/belief.md): the paper's Sec. V-A explanation of why such a spec
    can be unrealizable."""
    return [f"{g.location()}: note: this belief is not tracked (track: false): while the obstacle is out of "
            "sight it may be in any cell the robot cannot see, right next to it included (the paper's Sec. V-A); "
            "with track: true the belief keeps only the cells it can have reached"
            for g in related if re.match(r"belief\b", g.text) and re.search(r"\btrack:\s*false\b", g.text)]


def render(path: Path, ex: Explanation) -> str:
    """The text report (docs/language.md, "When a spec is unrealizable")."""
    out = list(ex.warnings)
    if ex.verdict == "unrealizable":
        out.append(f"{path}: unrealizable; a minimal unrealizable core of {len(ex.core)} clause(s) "
                   "(every assumption in force; dropping any one of these makes the spec realizable):")
        out += [f"{g.location()}: core: {g.text}" for g in ex.core]
        out += [f"{o.location()}: note: compiles to the same line(s) as the core clause at {g.location()}, so the "
                f"core with it in that clause's place is minimal too (the minimal core is not unique): {o.text}"
                for g, others in ex.alternatives for o in others]
        if not ex.core:
            out.append(f"{path}: core: (no guarantee: the assumptions and the variables' ranges alone are unrealizable)")
        if ex.related:
            out.append("the assumptions that take part (they constrain what the core reads):")
            out += [f"{g.location()}: assumption: {g.text}" for g in ex.related]
            out += untracked_belief_notes(ex.related)
        out += ex.play.get("lines", [])
        return "\n".join(out) + "\n"
    out.append(f"{path}: realizable")
    if ex.vacuous:
        out.append(f"{path}: warning: vacuous: no behaviour of the environment satisfies the assumptions, "
                   "so every strategy wins; these assumptions contradict each other:")
        out += [f"{g.location()}: vacuity core: {g.text}" for g in ex.vacuity_core]
    if not ex.well_separated:
        out.append(f"{path}: warning: not well-separated: the system can force the environment to violate "
                   f"its assumptions ({ex.play.get('why', 'from the start')}); a play where it does, "
                   "environment | system:")
        out += ex.play.get("lines", [])
    if not ex.vacuous and ex.well_separated:
        out.append(f"{path}: the assumptions are satisfiable and well-separated")
    return "\n".join(out) + "\n"


def explain_main(argv: list[str], prog: str = "gaitkeeper explain") -> int:
    """``gaitkeeper explain SPEC [--json] [--strict] [--core-guess FILE:LINE,...]`` (module docstring for the exit statuses)."""
    p = UsageParser(prog=prog, description="Explain an unrealizable spec (a minimal core) or check a realizable "
                                           "one for vacuity and well-separation.")
    p.add_argument("spec", help="the spec (.ltl, .structuredslugs or .slugsin)")
    p.add_argument("--json", action="store_true", help="one JSON object on standard output")
    p.add_argument("--strict", action="store_true", help="exit 4 when a realizable spec has a warning")
    p.add_argument("--core-guess", metavar="FILE:LINE,...", default="",
                   help="start the core search from these guarantee clauses (e.g. the core of a similar spec); "
                        "the core is minimal whatever the guess")
    args = p.parse(argv)
    if isinstance(args, int):
        return args
    try:
        require_input(args.spec, "spec file")
        path = Path(args.spec)
        from synthesis.synth import Progress  # (synth imports this module)

        progress = Progress(sys.stderr.isatty())  # elapsed time on a terminal only
        try:
            ex = explain(path, progress=progress,
                         core_guess=[loc for loc in args.core_guess.split(",") if loc] or None)
        finally:
            progress.finish()
    except GaitkeeperError as exc:
        return report_error(exc, prog)
    if args.json:
        print(json.dumps(ex.as_json(), indent=2, sort_keys=True))
    else:
        print(render(path, ex), end="")
    if ex.verdict == "unrealizable":
        return EXIT_UNREALIZABLE
    if args.strict and (ex.vacuous or not ex.well_separated or ex.warnings):
        return EXIT_WARNINGS
    return 0


class SynthChecks:
    """``gaitkeeper synth``'s vacuity and well-separation checks of a realizable spec
    (``slugs --explain --checksOnly``: two fixpoints, no core search) as a child process that
    runs *while* the caller goes on (decoding and verifying the strategy, on the other core).

    ``with SynthChecks(slugsin_text) as checks: ...; lines = checks.lines()``: the child starts
    on entry; :meth:`lines` waits for it and returns the two summary lines; leaving the block
    in any other way (an interrupt, a failed verification, any exception) stops the child
    (SIGTERM, then SIGKILL; :func:`gaitkeeper.interrupt.terminate`) and removes its files. The
    child also dies with us when we are killed outright (``gaitkeeper.interrupt.child_preexec``).
    ``binary``: the synthesizer (default our slugs, looked up when the checks start).
    ``slugsin_path``: a file that already holds ``slugsin_text`` (synth's build copy), read by the
    child in place of a second copy written here."""

    def __init__(self, slugsin_text: str, binary: Path | None = None, slugsin_path: Path | None = None):
        self.slugsin_text = slugsin_text
        self.binary = binary
        self.slugsin_path = slugsin_path
        self.proc: subprocess.Popen | None = None
        self._tmp: tempfile.TemporaryDirectory | None = None
        self._files: list = []
        self._lines: list[str] | None = None
        self._error: ExplainError | None = None  # a child that could not be started, raised by lines()

    def __enter__(self) -> "SynthChecks":
        binary = self.binary = self.binary or OUR_SLUGS
        if not binary.is_file():  # reported by lines(), after the work that does not need it
            self._error = _missing_binary(binary)
            return self
        self._tmp = tempfile.TemporaryDirectory(prefix="gk-checks-")
        try:
            if self.slugsin_path is not None:
                spec_path, groups_path = self.slugsin_path, _groups_file(Path(self._tmp.name), [])
            else:
                spec_path, groups_path = _explain_files(Path(self._tmp.name), self.slugsin_text, [])
            self._files = [open(Path(self._tmp.name) / name, "w+", encoding="utf-8") for name in ("stdout", "stderr")]
            self.proc = interrupt.spawn([str(binary), "--explain", "--groups", str(groups_path), str(spec_path),
                                         "--checksOnly"], stdout=self._files[0], stderr=self._files[1],
                                        text=True, preexec_fn=interrupt.child_preexec())
        except OSError as exc:
            self.stop()
            self._error = ExplainError(f"cannot run {binary}: {exc.strerror or exc}")
        except BaseException:
            self.stop()
            raise
        return self

    def lines(self) -> list[str]:
        """Wait for the checks and return their two lines (vacuity, well-separation) in the
        words ``gaitkeeper synth`` prints; raises :class:`ExplainError` when the child failed."""
        if self._lines is None:
            if self._error is not None:
                raise self._error
            if self.proc is None:
                raise ExplainError("the vacuity and well-separation checks were not started")
            interrupt.wait(self.proc)
            for f in self._files:
                f.seek(0)
            out, err = (f.read() for f in self._files)
            rep = _read_report(self.binary, self.proc.returncode, out.splitlines(), err, [], checks_only=True)
            hint = " (run 'gaitkeeper explain' for the evidence)"
            vac = ("warning: vacuous: no behaviour of the environment satisfies the assumptions, so every strategy "
                   "wins" + hint) if rep.vacuous else "assumptions: satisfiable (not vacuous)"
            sep = ("warning: not well-separated: the system can force the environment to violate its assumptions"
                   + hint) if not rep.well_separated else "assumptions: well-separated"
            self._lines = [vac, sep]
        return self._lines

    def stop(self) -> None:
        """End the child if it still runs and remove its files (safe to call twice)."""
        if self.proc is not None:
            interrupt.terminate(self.proc, grace=0.3)
        for f in self._files:
            f.close()
        self._files = []
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __exit__(self, *exc) -> bool:
        self.stop()
        return False


def synth_checks(slugsin_text: str) -> list[str]:
    """For ``gaitkeeper synth`` on a realizable spec: one line for vacuity and one for
    well-separation (``slugs --explain --checksOnly``: two fixpoints, no core search), waited
    for at once (:class:`SynthChecks` runs them beside other work)."""
    with SynthChecks(slugsin_text) as checks:
        return checks.lines()
