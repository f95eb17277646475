"""Decision maps: what a strategy does where, drawn on the spec's map (``gaitkeeper show``).

Navigation games (a variable whose values are the cells of one of the spec's maps, the robot):
for every reachable state, the robot's cell and the cells its successors put the robot in are
the moves the strategy may take from there (the state's answer, e.g. ``nav``, is what moves the
robot; reading the move off the successors needs no knowledge of what ``nav`` means). A move to
the same cell is a wait. Panels, like the small multiples of the paper's Fig. 7: all situations
together, then, when the spec declares a belief (Sec. IV-E), the obstacle seen, and one panel per
belief value "out of sight" (its possible regions shaded).

Games without a map, such as the action game (Sec. IV-B): the plays. The inputs stay constant
during a play there (the desired coarse transition), so from each initial state the strategy's
run with unchanged inputs is followed until it repeats a state; the positions are the two
integer outputs named like ``fx``/``fy`` (or ``x``/``y``), drawn on the fine grid as the
paper's Fig. 6 does, one panel per value of every input but the last, whose values are
overlaid. Nothing here depends on the action spec's other variables.

Every figure function returns the data it was drawn from (tests check those, not pixels) and
writes a deterministic PNG (matplotlib Agg, no software metadata) through ``gaitkeeper.fileio``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from gaitkeeper import fileio
from gaitkeeper.errors import AutomatonError

from .canonical import reachable
from .model import Automaton

MOVE_NAMES = {(-1, 0): "north", (1, 0): "south", (0, 1): "east", (0, -1): "west", (0, 0): "wait"}


@dataclass
class Panel:
    """One small multiple: ``title``; ``moves``: cell -> sorted moves (d_row, d_col), (0, 0) a
    wait; ``states``: cell -> number of reachable states there; ``shaded``: cells shaded (where
    a hidden obstacle may be); ``highlight``: cells outlined (changed in a diff); ``goals``:
    cell -> the (1-based) system goals the strategy reaches there."""

    title: str
    moves: dict = field(default_factory=dict)
    goals: dict = field(default_factory=dict)  # cell -> numbers of the system goals reached there
    states: dict = field(default_factory=dict)
    shaded: frozenset = frozenset()
    highlight: frozenset = frozenset()


@dataclass
class DecisionMap:
    """The data of a decision map: the grid (``rows``, ``cols``, ``walls``, ``stairs``,
    ``labels``: cell -> name for named cells) and the panels."""

    rows: int
    cols: int
    walls: frozenset
    stairs: frozenset
    labels: dict
    cell_var: str
    belief_var: str | None
    panels: list[Panel]


def _need_map(aut: Automaton, ctx):
    from .review import belief_variable, cell_variable

    cell_var, grid = cell_variable(aut, ctx)
    if cell_var is None or grid is None:
        raise AutomatonError("the automaton has no variable whose values are the cells of a map of the spec "
                             "(a navigation game); games without a map are drawn as plays")
    return cell_var, grid, belief_variable(aut, ctx)


def _hidden_cells(value: str, ctx, grid) -> frozenset:
    """The cells of the regions a belief value ``hidden_<r1>_<r2>...`` names (the belief
    abstraction's names, compiler/belief.py), or none."""
    if not value.startswith("hidden_"):
        return frozenset()
    regions = []
    for model, _ in ctx.beliefs.values():
        regions = list(model.partition)
        break
    rest, cells = value[len("hidden_"):], set()
    for name, members in regions:
        if rest == name or rest.startswith(name + "_"):
            cells |= set(members)
            rest = rest[len(name) + 1:]
    return frozenset(cells)


def decision_map(aut: Automaton, ctx, by: str = "belief", highlight=frozenset()) -> DecisionMap:
    """The decision map of navigation automaton ``aut`` made from spec ``ctx``
    (:class:`synthesis.review.SpecContext`): panels ``all situations`` and, with ``by="belief"``
    and a belief variable, ``obstacle seen`` and one per hidden belief value (module
    docstring). ``highlight``: cell names to outline in every panel."""
    cell_var, grid, belief_var = _need_map(aut, ctx)
    names = [v.name for v in aut.variables]
    ci = names.index(cell_var)
    bi = names.index(belief_var) if belief_var else None
    cvar = aut.variables[ci]
    cell_of = {}

    def cell(s):
        x = aut.values[s][ci]
        if x not in cell_of:
            cell_of[x] = grid.lookup(cvar.show(x))
        return cell_of[x]

    keys = {"all situations": lambda s: True}
    shaded = {}
    if by == "belief" and bi is not None:
        bvar = aut.variables[bi]
        seen = lambda s: grid.lookup(bvar.show(aut.values[s][bi])) is not None  # noqa: E731
        keys["obstacle seen"] = seen
        hidden = sorted({aut.values[s][bi] for s in range(len(aut)) if not seen(s)})
        for x in hidden:
            title = f"{belief_var} = {bvar.show(x)}"
            keys[title] = (lambda v: lambda s: aut.values[s][bi] == v)(x)
            shaded[title] = _hidden_cells(bvar.show(x), ctx, grid)
    marked = frozenset(grid.lookup(h) for h in highlight if grid.lookup(h) is not None)
    from .review import goal_reach

    goals: dict = {}
    if ctx is not None and ctx.loaded.sha256 == aut.slugsin_sha256:
        for j, where in enumerate(goal_reach(aut, ctx, cell_var)):
            for name in sorted(where):
                goals.setdefault(grid.lookup(name), []).append(j + 1)
    panels = []
    order = reachable(aut)
    for title, test in keys.items():
        moves: dict = {}
        states: dict = {}
        for s in order:
            if not test(s):
                continue
            c = cell(s)
            states[c] = states.get(c, 0) + 1
            ms = moves.setdefault(c, set())
            for t in aut.successors[s]:
                n = cell(t)
                ms.add((n[0] - c[0], n[1] - c[1]))
        panels.append(Panel(title, {c: sorted(m) for c, m in sorted(moves.items())}, goals,
                            dict(sorted(states.items())), shaded.get(title, frozenset()), marked))
    labels = {cell: name for name, cell in grid.names.items()}
    return DecisionMap(grid.rows, grid.cols, frozenset(grid.obstacles), frozenset(grid.stairs), labels,
                       cell_var, belief_var, panels)


# --------------------------------------------------------------------------------------------
# Plays of games without a map (the action game)
# --------------------------------------------------------------------------------------------


@dataclass
class Play:
    """One play: ``situation`` (the inputs' text), ``points`` (x, y) per step, ``waits``:
    indices of steps where the position did not change, ``cycle_start``: index where the final
    cycle begins (the play repeats from there)."""

    situation: str
    points: list
    waits: list
    cycle_start: int


def position_variables(aut: Automaton) -> tuple[str, str]:
    """The two integer outputs that hold a position: names ending in ``x`` and ``y`` with the
    same prefix (``fx``/``fy``, ``x``/``y``), the first such pair."""
    ints = [v.name for v in aut.variables if v.owner == "output" and v.kind == "int"]
    for n in ints:
        if n.endswith("x") and n[:-1] + "y" in ints:
            return n, n[:-1] + "y"
    raise AutomatonError("the automaton has no map variable and no pair of integer outputs named like "
                         "fx/fy or x/y to draw its plays with")


def plays(aut: Automaton) -> tuple[tuple[str, str], list[Play]]:
    """The play from every initial input valuation with the inputs kept as they start (module
    docstring), from the first initial state of that valuation in canonical order (the one
    :meth:`Automaton.initial_state` gives the executor): ``((x_var, y_var), plays)``."""
    xv, yv = position_variables(aut)
    names = [v.name for v in aut.variables]
    xi, yi, k = names.index(xv), names.index(yv), aut.n_inputs
    out = []
    firsts: dict = {}
    for s0 in aut.initial:  # the executor's start: the first initial state of each input valuation
        firsts.setdefault(aut.values[s0][:k], s0)
    for inputs, s0 in firsts.items():
        seen: dict = {}
        path = []
        s = s0
        while s is not None and s not in seen:
            seen[s] = len(path)
            path.append(s)
            s = next((t for t in aut.successors[s] if aut.values[t][:k] == inputs), None)
        pts = [(int(aut.values[t][xi]), int(aut.values[t][yi])) for t in path]
        waits = [i for i in range(1, len(pts)) if pts[i] == pts[i - 1]]
        text = " ".join(f"{v.name}={v.show(x)}" for v, x in zip(aut.variables[:k], inputs))
        out.append(Play(text, pts, waits, seen[s] if s is not None else len(path)))
    return (xv, yv), out


# --------------------------------------------------------------------------------------------
# Drawing
# --------------------------------------------------------------------------------------------


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> str:
    with fileio.replacing(Path(path)) as tmp:
        fig.savefig(tmp, dpi=110, metadata={"Software": None}, format="png")
    return str(path)


def _draw_panel(ax, dm: DecisionMap, panel: Panel) -> None:
    from matplotlib.patches import FancyArrow, Rectangle

    for r in range(dm.rows):
        for c in range(dm.cols):
            x, y = c, dm.rows - 1 - r
            if (r, c) in dm.walls:
                color = "#424242"
            elif (r, c) in panel.shaded:
                color = "#ffe0b2"
            elif (r, c) in dm.stairs:
                color = "#d7ccc8"
            else:
                color = "white"
            ax.add_patch(Rectangle((x, y), 1, 1, facecolor=color, edgecolor="#bdbdbd", lw=0.5))
    for cell, moves in panel.moves.items():
        r, c = cell
        cx, cy = c + 0.5, dm.rows - 1 - r + 0.5
        for dr, dc in moves:
            if (dr, dc) == (0, 0):
                ax.add_patch(Rectangle((cx - 0.12, cy - 0.12), 0.24, 0.24, facecolor="#c62828", edgecolor="none"))
            else:
                ax.add_patch(FancyArrow(cx, cy, 0.36 * dc, -0.36 * dr, width=0.05, head_width=0.18,
                                        head_length=0.12, length_includes_head=True, color="#1565c0"))
    for cell in panel.highlight:
        r, c = cell
        ax.add_patch(Rectangle((c + 0.04, dm.rows - 1 - r + 0.04), 0.92, 0.92, facecolor="none",
                               edgecolor="#ff6f00", lw=2.2))
    for cell, numbers in sorted(panel.goals.items()):
        r, c = cell
        ax.text(c + 0.06, dm.rows - 1 - r + 0.08, "G" + ",".join(map(str, numbers)), fontsize=5,
                color="#6a1b9a", weight="bold")
    for cell, name in sorted(dm.labels.items()):
        r, c = cell
        ax.text(c + 0.5, dm.rows - 1 - r + 0.86, name, ha="center", va="center", fontsize=5, color="#2e7d32")
    ax.set_xlim(0, dm.cols)
    ax.set_ylim(0, dm.rows)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(panel.title, fontsize=7)


def _legend(fig, highlight: bool, wide: bool = True) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Line2D([], [], marker=">", ls="-", color="#1565c0", ms=6, label="move the strategy may take"),
               Patch(facecolor="#c62828", label="waits"), Patch(facecolor="#424242", label="wall"),
               Patch(facecolor="#ffe0b2", edgecolor="#bdbdbd", label="hidden obstacle may be here"),
               Patch(facecolor="#d7ccc8", edgecolor="#bdbdbd", label="stairs"),
               Line2D([], [], ls="", marker="$G$", color="#6a1b9a", label="goal j reached (Gj)")]
    if highlight:
        handles.append(Patch(facecolor="none", edgecolor="#ff6f00", lw=2, label="changed"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles) if wide else 3, fontsize=7, frameon=False)


def decision_figure(dm: DecisionMap, path, columns: int = 4, title: str = "") -> dict:
    """Draw ``dm`` as small multiples (``columns`` per row) to PNG ``path``; returns the data
    drawn: ``{"path", "panels": [{"title", "moves": {cell name: [move names]}, "highlight": [...]}]}``."""
    plt = _pyplot()
    n = len(dm.panels)
    cols = min(columns, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols * dm.cols / 11 + 0.4, 1.6 * rows * dm.rows / 5 + 0.8),
                             squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i < n:
            _draw_panel(ax, dm, dm.panels[i])
        else:
            ax.axis("off")
    _legend(fig, any(p.highlight for p in dm.panels), wide=cols >= 3)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0.06 if cols >= 3 else 0.24, 1, 0.97 if title else 1))
    _save(fig, path)
    plt.close(fig)
    return {"path": str(path), "panels": [_panel_data(dm, p) for p in dm.panels]}


def _name(dm: DecisionMap, cell) -> str:
    return dm.labels.get(cell, f"r{cell[0]}c{cell[1]}")


def _panel_data(dm: DecisionMap, p: Panel) -> dict:
    return {"title": p.title,
            "moves": {_name(dm, c): [MOVE_NAMES.get(m, str(m)) for m in ms] for c, ms in p.moves.items()},
            "highlight": sorted(_name(dm, c) for c in p.highlight),
            "goals": {_name(dm, c): list(n) for c, n in sorted(p.goals.items())},
            "shaded": sorted(_name(dm, c) for c in p.shaded)}


def plays_figure(aut: Automaton, path, columns: int = 4, title: str = "") -> dict:
    """Draw the plays of a game without a map (module docstring) to PNG ``path``: one panel
    per value of every input but the last, that input's plays overlaid. Returns
    ``{"path", "variables": (x, y), "panels": [{"title", "plays": [{"situation", "points",
    "waits", "cycle_start"}]}]}``."""
    (xv, yv), ps = plays(aut)
    k = aut.n_inputs
    groups: dict = {}
    for p in ps:
        parts = p.situation.split(" ")
        key = " ".join(parts[: max(k - 1, 0)]) or "all"
        groups.setdefault(key, []).append(p)
    plt = _pyplot()
    n = max(len(groups), 1)
    cols = min(columns, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 3.0 * rows + 0.5), squeeze=False)
    colors = ["#1565c0", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f"]
    xs = [x for p in ps for x, _ in p.points] or [0]
    ys = [y for p in ps for _, y in p.points] or [0]
    for i, ax in enumerate(axes.flat):
        if i >= len(groups):
            ax.axis("off")
            continue
        key = list(groups)[i]
        for j, p in enumerate(groups[key]):
            col = colors[j % len(colors)]
            px, py = [x for x, _ in p.points], [y for _, y in p.points]
            last = p.situation.split(" ")[-1] if k else ""
            ax.plot(px, py, "-o", color=col, ms=2.2, lw=0.9, label=last)
            ax.plot(px[:1], py[:1], "^", color=col, ms=5)
            for w in p.waits:
                ax.plot([px[w]], [py[w]], "s", color=col, ms=4, mfc="none")
        ax.set_xlim(min(xs) - 2, max(xs) + 2)
        ax.set_ylim(min(ys) - 2, max(ys) + 2)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3)
        ax.tick_params(labelsize=6)
        ax.set_title(key, fontsize=7)
        ax.legend(fontsize=5, loc="best")
    fig.suptitle(title or f"plays on the fine grid ({xv}, {yv}); start ^, waits as squares", fontsize=9)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return {"path": str(path), "variables": (xv, yv),
            "panels": [{"title": key, "plays": [p.__dict__ for p in groups[key]]} for key in groups]}


def diff_figure(old: Automaton, new: Automaton, rv, old_ctx, new_ctx, path) -> dict:
    """Old and new decision maps side by side (all situations aggregated), the cells where
    the review ``rv`` found changes outlined; for games without a map, the plays of both,
    situations whose play changed listed. Returns the data drawn:
    ``{"path", "changed_cells", "old", "new"}`` (panel data as :func:`decision_figure`)."""
    ctx_o = old_ctx if old_ctx is not None and old.slugsin_sha256 == old_ctx.loaded.sha256 else None
    ctx_n = new_ctx if new_ctx is not None and new.slugsin_sha256 == new_ctx.loaded.sha256 else None
    if ctx_o is None or ctx_n is None:
        raise AutomatonError("--png needs the specs of both automata (--specs OLD NEW, each compiling to its "
                             "automaton's slugsin-sha256)")
    changed = sorted(g.key for g in rv.groups) if rv.by == "cell" else []
    if rv.by != "cell":
        (_, po), (_, pn) = plays(old), plays(new)
        a = {p.situation: p.points for p in po}
        b = {p.situation: p.points for p in pn}
        diff_s = sorted(s for s in set(a) | set(b) if a.get(s) != b.get(s))
        data = plays_figure(new, path, title=f"new plays; changed situations: {len(diff_s)}")
        return {"path": str(path), "changed_cells": [], "changed_situations": diff_s, "new": data}
    dmo = decision_map(old, ctx_o, by="none", highlight=changed)
    dmn = decision_map(new, ctx_n, by="none", highlight=changed)
    dmo.panels[0].title = f"old: {old.spec} ({len(old)} states)"
    dmn.panels[0].title = f"new: {new.spec} ({len(new)} states)"
    both = DecisionMap(dmn.rows, dmn.cols, dmn.walls, dmn.stairs, dmn.labels, dmn.cell_var, dmn.belief_var,
                       [dmo.panels[0], dmn.panels[0]])
    data = decision_figure(both, path, columns=2, title=f"decisions changed at {len(changed)} cells (outlined)")
    return {"path": str(path), "changed_cells": changed, "old": data["panels"][0], "new": data["panels"][1]}


def show_main(argv: list[str], prog: str = "gaitkeeper show") -> int:
    """``gaitkeeper show AUTOMATON --spec SPEC --png OUT [--by belief|none]``: draw the decision
    map (navigation games) or the plays (games without a map) and print a one-line summary."""
    import sys

    from gaitkeeper.errors import GaitkeeperError, require_input

    from .canonical import read_automaton
    from .cli import UsageParser, _report_error
    from .review import load_context

    p = UsageParser(prog=prog, description="Draw what a strategy decides where: a decision map on the spec's "
                    "map (navigation games), or the plays on the fine grid (the action game).")
    p.add_argument("automaton")
    p.add_argument("--spec", help="the spec the automaton was made from (needed for the map)")
    p.add_argument("--png", required=True, metavar="OUT", help="the PNG to write")
    p.add_argument("--by", choices=("belief", "none"), default="belief",
                   help="panels per belief situation (default) or one aggregated panel")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        require_input(args.automaton, "automaton file")
        aut = read_automaton(args.automaton)
        ctx = None
        if args.spec:
            require_input(args.spec, "spec file")
            ctx = load_context(args.spec)
            if ctx.loaded.sha256 != aut.slugsin_sha256:
                print(f"{args.automaton}: warning: made for another compilation of {args.spec} (slugsin-sha256 "
                      f"{aut.slugsin_sha256[:12]}, the spec compiles to {ctx.loaded.sha256[:12]}); "
                      "drawing on its map anyway", file=sys.stderr)
        from .review import cell_variable

        cell_var, grid = cell_variable(aut, ctx)
        if cell_var is not None and grid is not None:
            data = decision_figure(decision_map(aut, ctx, by=args.by), args.png,
                                   title=f"{aut.spec}: decisions per cell ({len(aut)} states)")
            n = len(data["panels"])
            print(f"{args.png}: decision map of {args.automaton}, {n} panel(s), "
                  f"{len(data['panels'][0]['moves'])} cells")
        elif cell_var is not None:
            raise AutomatonError(f"{args.automaton}: its variable {cell_var} looks like a map cell; give --spec "
                                 "to draw it on the spec's map")
        else:
            data = plays_figure(aut, args.png, title=f"{aut.spec}: plays on the fine grid")
            print(f"{args.png}: {sum(len(x['plays']) for x in data['panels'])} plays of {args.automaton} "
                  f"in {len(data['panels'])} panels")
    except (GaitkeeperError, OSError) as exc:
        _report_error(prog, exc)
        return exc.exit_status if isinstance(exc, GaitkeeperError) else 2
    return 0
