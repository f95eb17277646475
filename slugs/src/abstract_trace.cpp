// Abstract winning traces of the safety game (see abstract_trace.hpp).
#include "abstract_trace.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "explicit_util.hpp"
#include "integer_groups.hpp"

namespace gk {

namespace {

/// A cell of SLUGS's tables that is drawn as a line (a column of one such cell is a
/// vertical line; a row whose label is one is a horizontal line).
const std::string kLine = "\x01";

/// The predecessor operators of the two players over unprimed sets.
class SafetyGame {
public:
    SafetyGame(const Game& g, bool environment) : g_(g), env_(environment), rho_e_(g.env_trans()) {}

    /// Environment: exists x'. rho_e & forall y'. (rho_s -> W'), states from which it can
    /// force W or a system deadlock. System: forall x'. rho_e -> exists y'. rho_s & W'.
    bdd pre(const bdd& w) const {
        const bdd target = g_.prime(w);
        if (env_) return bdd_exist(rho_e_ & bdd_forall(target | !g_.sys_trans, g_.cube_next_out), g_.cube_next_in);
        return bdd_forall(bdd_imp(rho_e_, bdd_exist(g_.sys_trans & target, g_.cube_next_out)), g_.cube_next_in);
    }

    /// Whether the initial states are covered: environment: exists x. forall y.
    /// (theta_s -> theta_e & W); system: forall x. exists y. (theta_e -> theta_s & W).
    bool initial_won(const bdd& w) const {
        if (env_)
            return bdd_exist(bdd_forall(bdd_imp(g_.sys_init, g_.env_init & w), g_.cube_cur_out), g_.cube_cur_in) == bddtrue;
        return bdd_forall(bdd_exist(bdd_imp(g_.env_init, g_.sys_init & w), g_.cube_cur_out), g_.cube_cur_in) == bddtrue;
    }

    /// The environment's last move: the smallest next input that, from every state of
    /// `before` and whatever the answer, is allowed and leaves the system no move, as a set
    /// over unprimed inputs (FALSE when there is none).
    bdd last_input(const bdd& before) const {
        const bdd forcing = bdd_forall(bdd_forall((rho_e_ & !g_.sys_trans) | !before, g_.cube_next_out), g_.cube_cur);
        if (forcing == bddfalse) return bddfalse;
        std::vector<int> vars;
        for (int b = 0; b < g_.n_in; ++b) vars.push_back(next_var(b));
        return g_.unprime(cube_of(vars, smallest_assignment(forcing, vars)));
    }

private:
    const Game& g_;
    bool env_;
    bdd rho_e_;
};

/// The cell of bit `b` in a round `d`: X (empty), 0, 1 or '*'.
std::string bit_cell(const bdd& d, int b) {
    if (d == bddfalse) return "X";
    if ((d & bdd_ithvar(cur_var(b))) == bddfalse) return "0";
    if ((d & bdd_nithvar(cur_var(b))) == bddfalse) return "1";
    return "*";
}

std::string integer_cell(const bdd& d, const IntegerGroup& gr) {
    if (d == bddfalse) return "X";
    unsigned long value = 0, weight = 1;
    bool free = false;
    std::vector<int> bits{gr.master};
    bits.insert(bits.end(), gr.higher.begin(), gr.higher.end());
    for (int b : bits) {
        if ((d & bdd_nithvar(cur_var(b))) == bddfalse) value += weight;
        else if ((d & bdd_ithvar(cur_var(b))) != bddfalse) free = true;
        weight *= 2;
    }
    return free ? "*" : std::to_string(static_cast<unsigned int>(gr.min_value + value));
}

/// Draws SLUGS's table: `columns[c]` top to bottom; a column {kLine} is a vertical line, and
/// a row whose label (column 1) is kLine a horizontal one.
void draw(const std::vector<std::vector<std::string>>& columns, std::ostream& out) {
    std::vector<size_t> width;
    size_t rows = 0;
    for (const auto& col : columns) {
        size_t w = 0;
        for (const auto& cell : col) w = std::max(w, cell.size());
        width.push_back(w);
        rows = std::max(rows, col.size());
    }
    auto is_rule = [](const std::vector<std::string>& col) { return col.size() == 1 && col[0] == kLine; };
    for (size_t r = 0; r < rows; ++r) {
        bool horizontal = false;
        for (const auto& col : columns) {
            if (is_rule(col)) continue;
            horizontal = col[r] == kLine;
            break;
        }
        for (size_t c = 0; c < columns.size(); ++c) {
            if (is_rule(columns[c])) out << (horizontal ? "+" : "|");
            else if (horizontal) out << std::string(width[c] + 2, '-');
            else out << " " << columns[c][r] << std::string(width[c] - columns[c][r].size(), ' ') << " ";
        }
        out << "\n";
    }
}

void write_trace(const Game& g, const IntegerGroups& groups, bool environment, std::ostream& out) {
    const SafetyGame game(g, environment);
    std::vector<bdd> rounds;  // W_0, W_1, ... (then the initial state)
    bdd w = bddfalse, previous = bddtrue;
    bool reached = false;
    while (w != previous && !reached) {
        rounds.push_back(w);
        previous = w;
        w |= game.pre(w);
        reached = game.initial_won(w);
    }
    if (!reached) return;  // the other side wins this safety game
    const bdd start = g.env_init & g.sys_init & w;
    if (start == bddfalse) {
        out << "There is no strategy for the " << (environment ? "environment" : "system")
            << " environment to win in finite time from an initial position.\n\n";
        return;
    }
    std::vector<int> cur;
    for (int b = 0; b < g.spec.num_bits(); ++b) cur.push_back(cur_var(b));
    rounds.push_back(cube_of(cur, smallest_assignment(start, cur)));

    // Narrow each round while the round before stays inside its predecessor.
    for (bool changed = true; changed;) {
        changed = false;
        for (int i = static_cast<int>(rounds.size()) - 2; i >= 0; --i) {
            for (int b = 0; b < g.spec.num_bits(); ++b) {
                for (bool value : {true, false}) {
                    const bdd narrowed = rounds[i] & Game::literal(cur_var(b), value);
                    if (bdd_imp(rounds[i + 1], game.pre(narrowed)) == bddtrue && narrowed != rounds[i]) {
                        rounds[i] = narrowed;
                        changed = true;
                    }
                }
            }
        }
    }
    if (environment && rounds.size() > 1) rounds[0] = game.last_input(rounds[1]);

    // The table: a rule, the labels, two rules, then each round (the start first) and a rule.
    std::vector<std::vector<std::string>> columns;
    columns.push_back({kLine});
    std::vector<std::string> labels{kLine, "Atomic prop./Round", kLine};
    auto side_labels = [&](bool inputs) {
        for (int b = 0; b < g.spec.num_bits(); ++b)
            if (g.spec.is_input(b) == inputs && !groups.grouped[b]) labels.push_back(g.spec.bit_name(b));
        for (const auto& m : groups.master_of)
            if (g.spec.is_input(m.first) == inputs) labels.push_back(m.second);
        labels.push_back(kLine);
    };
    side_labels(true);
    side_labels(false);
    columns.push_back(labels);
    columns.push_back({kLine});
    columns.push_back({kLine});
    for (int i = static_cast<int>(rounds.size()) - 1; i >= 0; --i) {
        const bdd& d = rounds[i];
        std::vector<std::string> col{kLine, std::to_string(rounds.size() - 1 - i), kLine};
        auto side = [&](bool inputs) {
            for (int b = 0; b < g.spec.num_bits(); ++b)
                if (g.spec.is_input(b) == inputs && !groups.grouped[b]) col.push_back(bit_cell(d, b));
            for (const auto& m : groups.master_of)
                if (g.spec.is_input(m.first) == inputs) col.push_back(integer_cell(d, groups.groups.at(m.second)));
            col.push_back(kLine);
        };
        side(true);
        side(false);
        columns.push_back(col);
        columns.push_back({kLine});
    }
    out << (environment ? "Abstract countertrace:\n" : "Abstract trace:\n");
    draw(columns, out);
    out << "\n";
}

}  // namespace

void write_abstract_traces(const Game& g, std::ostream& out) {
    const IntegerGroups groups = integer_groups(g.spec);
    write_trace(g, groups, true, out);
    write_trace(g, groups, false, out);
}

}  // namespace gk
