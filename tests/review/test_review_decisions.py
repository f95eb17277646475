"""Decision maps and plays (synthesis/decisions.py), checked from the data the figures are
drawn from: moves per cell against a second reading of the ``.gka`` text that shares no code
with the automaton model, the highlighted cells of a diff, plays of a hand-made game, and the
PNG files (written, PNG, byte-identical when drawn twice)."""

from __future__ import annotations

import re

from review_support import CORRIDOR, moved_goal, synth

from synthesis.canonical import canonicalize, read_automaton
from synthesis.decisions import decision_figure, decision_map, diff_figure, plays, plays_figure
from synthesis.diff import diff
from synthesis.model import Automaton, VarInfo
from synthesis.review import load_context, review

PNG = b"\x89PNG\r\n\x1a\n"
CELLS = {"home": (0, 0), "far": (0, 4)}


def _cell(name: str) -> tuple[int, int]:
    if name in CELLS:
        return CELLS[name]
    m = re.fullmatch(r"r(\d+)c(\d+)", name)
    return int(m.group(1)), int(m.group(2))


def _moves_from_text(text: str) -> dict:
    """Cell name -> set of (d_row, d_col) read straight off the .gka lines (every state is
    reachable in a canonical file)."""
    robot, succ = {}, {}
    for line in text.splitlines():
        m = re.fullmatch(r"(\S+): .*robot=(\S+) -> (.*)", line)
        if m:
            robot[m.group(1)] = m.group(2)
            succ[m.group(1)] = m.group(3).split()
    out: dict = {}
    for label, name in robot.items():
        r, c = _cell(name)
        for t in succ[label]:
            rt, ct = _cell(robot[t])
            out.setdefault(name, set()).add((rt - r, ct - c))
    return out


def test_moves_per_cell_match_the_file_and_the_png_is_deterministic(tmp_path):
    spec = tmp_path / "corridor.ltl"
    spec.write_text(CORRIDOR)
    synth(spec, tmp_path / "c.gka", tmp_path / "build")
    aut = read_automaton(tmp_path / "c.gka")
    ctx = load_context(spec)
    dm = decision_map(aut, ctx)
    assert [p.title for p in dm.panels] == ["all situations"]  # no belief: one panel
    want = _moves_from_text((tmp_path / "c.gka").read_text())
    got = {ctx.maps["hall"].value_name(c): set(ms) for c, ms in dm.panels[0].moves.items()}
    assert got == want
    assert (0, 3) in dm.walls
    data = decision_figure(dm, tmp_path / "a.png")
    names = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1), "wait": (0, 0)}
    assert {c: {names[m] for m in ms} for c, ms in data["panels"][0]["moves"].items()} == want
    first = (tmp_path / "a.png").read_bytes()
    assert first.startswith(PNG) and len(first) > 1000
    decision_figure(decision_map(aut, ctx), tmp_path / "b.png")
    assert (tmp_path / "b.png").read_bytes() == first
    assert b"Software" not in first and b"matplotlib" not in first.lower()


def test_the_diff_figure_highlights_exactly_the_changed_cells(tmp_path):
    (tmp_path / "o").mkdir()
    (tmp_path / "n").mkdir()
    so, sn = tmp_path / "o" / "corridor.ltl", tmp_path / "n" / "corridor.ltl"
    so.write_text(CORRIDOR)
    sn.write_text(moved_goal())
    synth(so, tmp_path / "o.gka", tmp_path / "bo")
    synth(sn, tmp_path / "n.gka", tmp_path / "bn")
    old, new = read_automaton(tmp_path / "o.gka"), read_automaton(tmp_path / "n.gka")
    co, cn = load_context(so), load_context(sn)
    rv = review(old, new, diff(old, new), co, cn)
    data = diff_figure(old, new, rv, co, cn, tmp_path / "d.png")
    assert (tmp_path / "d.png").read_bytes().startswith(PNG)
    # the changed cells: every cell where the review found a change, and nothing else
    assert data["changed_cells"] == sorted(g.key for g in rv.groups)
    assert data["old"]["highlight"] == data["new"]["highlight"] == data["changed_cells"]
    # the new goal cell r1c4 is where the robot now turns back, so it changed; the wall never does
    assert "r1c4" in data["changed_cells"] and "r0c3" not in data["changed_cells"]
    # the goals as the spec says: 'robot = far' then 'robot = r1c4'; 'robot = home' in both
    assert data["old"]["goals"] == {"far": [1], "home": [2]}
    assert data["new"]["goals"] == {"home": [2], "r1c4": [1]}
    # moves differ between the two panels exactly at some highlighted cells
    differ = {c for c in set(data["old"]["moves"]) | set(data["new"]["moves"])
              if data["old"]["moves"].get(c) != data["new"]["moves"].get(c)}
    assert differ and differ <= set(data["changed_cells"])


def test_belief_panels_and_shaded_regions_on_pickup(repo):
    ctx = load_context(repo / "specs" / "pickup.ltl")
    aut = read_automaton(repo / "automata" / "pickup.gka")
    dm = decision_map(aut, ctx)
    titles = [p.title for p in dm.panels]
    assert titles[:2] == ["all situations", "obstacle seen"]
    hidden = {t.split(" = ")[1] for t in titles[2:]}
    used = {aut.variables[1].show(v[1]) for v in aut.values} - {n for n in aut.variables[0].value_names.values()}
    assert hidden == used  # one panel per hidden belief value the strategy meets
    grid = ctx.maps["floor"]
    hall = next(p for p in dm.panels if p.title == "obstacle = hidden_hall")
    assert hall.shaded == grid.regions["e"]  # region 'hall' is the letter e of the region layer
    # aggregation: every panel's moves are among the 'all situations' moves
    agg = dm.panels[0].moves
    assert all(set(ms) <= set(agg[c]) for p in dm.panels[1:] for c, ms in p.moves.items())


def test_plays_of_a_hand_made_game_on_a_grid(tmp_path):
    req = VarInfo("request", "input", "int", 0, 1, (), {0: "north", 1: "east"})
    fx = VarInfo("fx", "output", "int", 0, 3)
    fy = VarInfo("fy", "output", "int", 0, 3)
    # north: (0,0) -> (0,1) -> (0,2) and stays; east: (0,0) -> (1,0) -> (1,0) ... stays
    vals = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 0), (1, 1, 0)]
    succ = [(1, 3), (2,), (2,), (4,), (4,)]
    aut = canonicalize(Automaton((req, fx, fy), vals, succ, (0, 3)))
    (xv, yv), ps = plays(aut)
    assert (xv, yv) == ("fx", "fy")
    by = {p.situation: p for p in ps}
    assert by["request=north"].points == [(0, 0), (0, 1), (0, 2)] and by["request=north"].cycle_start == 2
    assert by["request=east"].points == [(0, 0), (1, 0)] and by["request=east"].cycle_start == 1
    data = plays_figure(aut, tmp_path / "p.png")
    assert (tmp_path / "p.png").read_bytes().startswith(PNG)
    assert [len(p["plays"]) for p in data["panels"]] == [2]
