"""An explicit-state model of SLUGS's ``--computeAbstractWinningTrace`` (nothing shared with
slugs/src), the truth for tests/slugs/test_traces.py.

Definitions (SLUGS a188d83's abstract-trace extension; docs/slugs.md, "The abstract winning
trace"). Only the safety game counts. For the environment, W_{k+1} = W_k plus the states
with an allowed input after which every SYS_TRANS answer lies in W_k (none: a deadlock of
the system); for the system, W_{k+1} = W_k plus the states where every allowed input has a
SYS_TRANS answer in W_k. Iterate from W_0 = {} until the initial condition is covered (the
environment: some initial input all of whose SYS_INIT outputs are in W and ENV_INIT; the
system: every input has an output with ENV_INIT -> SYS_INIT and W) or W stops growing (then
the side prints nothing). The trace: the smallest state of ENV_INIT & SYS_INIT & W, then
W_{r-1}, ..., W_0, each narrowed (last round first, passes until nothing changes) by fixing
one bit to 1, then to 0, whenever the previous round stays inside the predecessor of the
narrowed set. The environment's W_0 becomes the smallest next input that deadlocks the
system from all of the round before.
"""

from __future__ import annotations

from .extensions_model import ExtensionModel

LINE = "\x01"


class AbstractTraceModel:
    def __init__(self, model: ExtensionModel):
        self.m = model
        self.g = model.g

    def _states(self, bits: int) -> list[int]:
        return [s for s in self.g.states if (bits >> s) & 1]

    def pre(self, w: int, environment: bool) -> int:
        m = self.m
        result = 0
        for s in self.g.states:
            answers = [m.rho_s[s] & m.block[x] for x in m.allowed[s]]
            if environment:
                ok = any(a & ~w == 0 for a in answers)
            else:
                ok = all(a & w for a in answers)
            if ok:
                result |= 1 << s
        return result

    def initial_won(self, w: int, environment: bool) -> bool:
        g = self.g
        n_out = g.n - g.n_in
        for x in range(1 << g.n_in):
            states = [x | (y << g.n_in) for y in range(1 << n_out)]
            if environment:
                if all(not g.init_ok(s, "SYS_INIT") or (g.init_ok(s, "ENV_INIT") and (w >> s) & 1) for s in states):
                    return True
            elif not any(not g.init_ok(s, "ENV_INIT") or (g.init_ok(s, "SYS_INIT") and (w >> s) & 1) for s in states):
                return False
        return not environment

    def rounds(self, environment: bool):
        """The rounds (bit sets, W_0 first and the start last); None: no table; "none": the
        no-strategy line."""
        g, m = self.g, self.m
        rounds, w, previous, reached = [], 0, None, False
        while w != previous and not reached:
            rounds.append(w)
            previous = w
            w |= self.pre(w, environment)
            reached = self.initial_won(w, environment)
        if not reached:
            return None
        start = [s for s in g.states if (w >> s) & 1 and g.init_ok(s, "ENV_INIT") and g.init_ok(s, "SYS_INIT")]
        if not start:
            return "none"
        rounds.append(1 << min(start, key=lambda v: m._key(v, g.n)))
        changed = True
        while changed:
            changed = False
            for i in range(len(rounds) - 2, -1, -1):
                for b in range(g.n):
                    for value in (1, 0):
                        narrowed = sum(1 << s for s in self._states(rounds[i]) if (s >> b) & 1 == value)
                        if rounds[i + 1] & ~self.pre(narrowed, environment) == 0 and narrowed != rounds[i]:
                            rounds[i] = narrowed
                            changed = True
        if environment and len(rounds) > 1:
            rho_e = g.rows(g.rho_e)
            forcing = [x for x in range(1 << g.n_in)
                       if all((rho_e[s] >> x) & 1 and not (m.rho_s[s] & m.block[x]) for s in self._states(rounds[1]))]
            # A next input x' forced from every state, whatever the answer (the answers range
            # over all outputs, so x' itself must be allowed and leave no SYS_TRANS move).
            rounds[0] = m.block[min(forcing, key=lambda v: m._key(v, g.n_in))] if forcing else 0
        return rounds

    def _cells(self, d: int, inputs: bool) -> list[str]:
        g = self.g
        names = g.names
        side = [b for b in range(g.n) if (b < g.n_in) == inputs]
        states = self._states(d)

        def bit(b):
            if not states:
                return "X"
            values = {(s >> b) & 1 for s in states}
            return "*" if len(values) == 2 else str(values.pop())

        out = [bit(b) for b in side if "@" not in names[b]]
        for b in side:
            name = names[b]
            at = name.find("@")
            if at < 0 or name[at + 1:at + 3] != "0.":
                continue
            key = name[:at]
            low = int(name[at + 3:].split(".")[0])
            bits = [b] + [v for v in range(g.n) if v != b and names[v].startswith(key + "@") and names[v][at + 1:at + 3] != "0."]
            cells = [bit(v) for v in bits]
            if not states:
                out.append("X")
            elif "*" in cells:
                out.append("*")
            else:
                out.append(str(low + sum(int(c) << k for k, c in enumerate(cells))))
        return out

    def _labels(self, inputs: bool) -> list[str]:
        g = self.g
        side = [b for b in range(g.n) if (b < g.n_in) == inputs]
        names = g.names
        plain = [names[b] for b in side if "@" not in names[b]]
        groups = [names[b][:names[b].find("@")] for b in side if "@0." in names[b]]
        return plain + groups

    def text(self) -> str:
        out = []
        for environment in (True, False):
            rounds = self.rounds(environment)
            if rounds is None:
                continue
            if rounds == "none":
                who = "environment" if environment else "system"
                out.append(f"There is no strategy for the {who} environment to win in finite time from an initial position.\n\n")
                continue
            cols = [[LINE], [LINE, "Atomic prop./Round", LINE, *self._labels(True), LINE, *self._labels(False), LINE],
                    [LINE], [LINE]]
            for r, d in enumerate(reversed(rounds)):
                cols.append([LINE, str(r), LINE, *self._cells(d, True), LINE, *self._cells(d, False), LINE])
                cols.append([LINE])
            out.append("Abstract countertrace:\n" if environment else "Abstract trace:\n")
            width = [max(len(c) for c in col) for col in cols]
            for r in range(len(cols[1])):
                rule = cols[1][r] == LINE
                line = ""
                for col, w in zip(cols, width):
                    if col == [LINE]:
                        line += "+" if rule else "|"
                    else:
                        line += "-" * (w + 2) if rule else " " + col[r].ljust(w) + " "
                out.append(line + "\n")
            out.append("\n")
        return "".join(out)
