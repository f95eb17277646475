// The interesting run of --computeInterestingRunOfTheSystem (see interesting_run.hpp).
#include "interesting_run.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "diagnostics.hpp"
#include "explicit_util.hpp"
#include "integer_groups.hpp"
#include "seeded_random.hpp"
#include "symbolic.hpp"

namespace gk {

namespace {

/// f reduced to one assignment of `vars`, bit by bit in order: a coin (rng() % 2) says
/// which value to try first, the other is taken when the first leaves nothing. FALSE stays
/// FALSE (the coins are drawn all the same).
bdd pick_random(bdd f, const std::vector<int>& vars, GlibcRandom& rng) {
    for (int v : vars) {
        const bool try_zero = rng.next() % 2 != 0;
        const bdd first = f & Game::literal(v, !try_zero);
        f = first == bddfalse ? f & Game::literal(v, try_zero) : first;
    }
    return f;
}

/// Whether a < b as sets (a implies b, a != b): SLUGS's test of an edge against a goal or
/// rho_e. So an empty edge (after a deadlock) fulfils every goal but FALSE, and violates
/// rho_e only when rho_e is FALSE; a goal or rho_e that is exactly the edge is not met.
bool strictly_inside(const bdd& a, const bdd& b) { return a != b && bdd_imp(a, b) == bddtrue; }

/// E_i of interesting_run.hpp for every environment goal i.
std::vector<bdd> environment_strategies(const Game& g) {
    const bdd rho_e = g.env_trans();
    const bdd not_rho_s = !g.sys_trans;
    bdd d = bddtrue, previous = bddfalse, n;
    while (d != previous) {
        previous = d;
        n = bdd_forall(g.prime(d) | not_rho_s, g.cube_next_out) & rho_e;
        d = bdd_exist(n, g.cube_next_in);
    }
    std::vector<bdd> result;
    for (const bdd& goal : g.env_goals) {
        bdd a = bddfalse, moves = bddfalse, a_before;
        do {
            a_before = a;
            const bdd m = bdd_forall(((goal | g.prime(a_before)) & n) | not_rho_s, g.cube_next_out);
            a = bdd_exist(m, g.cube_next_in);
            moves |= a & !a_before & m;
        } while (a != a_before);
        result.push_back(moves | !a);
    }
    return result;
}

/// One row of the run: the state (FALSE after the end of a play) and the goal columns.
struct Row {
    bdd state;
    size_t env_goal = 0, sys_goal = 0;
    bool env_done = false, sys_done = false, env_violated = false;
};

}  // namespace

void write_interesting_run(const Game& g, const PreferredMoves& pm, std::ostream& out) {
    const int nbits = g.spec.num_bits();
    const IntegerGroups cols = integer_groups(g.spec);  // bad names are reported before any work
    const bdd init = pm.winning & g.env_init & g.sys_init;
    if (init == bddfalse) {
        out << "There is no position that is winning for the system and that satisfies both the initialization "
               "assumptions and the initialization guarantees.\n";
        return;
    }
    std::vector<int> cur, next;
    for (int b = 0; b < nbits; ++b) cur.push_back(cur_var(b)), next.push_back(next_var(b));
    const std::vector<bdd> sys_strategy = positional_strategies(g, pm);
    const std::vector<bdd> env_strategy = environment_strategies(g);
    const bdd rho_e = g.env_trans();

    // The play.
    GlibcRandom rng;
    std::vector<Row> rows(1);
    rows[0].state = cube_of(cur, smallest_assignment(init, cur));
    for (int step = 0; step < 100 && rows.back().state != bddfalse; ++step) {
        Row& here = rows.back();
        const bdd moves = here.state & rho_e & sys_strategy[here.sys_goal] & env_strategy[here.env_goal];
        const bdd edge = pick_random(moves, next, rng);
        Row there;
        here.sys_done = strictly_inside(edge, g.sys_goals[here.sys_goal]);
        there.sys_goal = here.sys_done ? (here.sys_goal + 1) % g.sys_goals.size() : here.sys_goal;
        here.env_done = strictly_inside(edge, g.env_goals[here.env_goal]);
        there.env_goal = here.env_done ? (here.env_goal + 1) % g.env_goals.size() : here.env_goal;
        here.env_violated = !strictly_inside(edge, rho_e);
        there.state = pick_random(g.unprime(bdd_exist(moves, g.cube_cur)), cur, rng);
        rows.push_back(there);
    }

    // The table, as strings.
    auto literal = [&](const bdd& s, int b) {
        return ((s & bdd_ithvar(cur_var(b))) == bddfalse ? "!" : "") + g.spec.bit_name(b);
    };
    auto integer = [&](const bdd& s, const std::string& key) {
        const IntegerGroup& gr = cols.groups.at(key);
        unsigned long value = (s & bdd_ithvar(cur_var(gr.master))) == bddfalse ? 0 : 1, weight = 2;
        for (int b : gr.higher) {
            if ((s & bdd_ithvar(cur_var(b))) != bddfalse) value += weight;
            weight *= 2;
        }
        return key + "=" + std::to_string(static_cast<unsigned int>(value + gr.min_value));
    };
    auto bits_of = [&](const bdd& s, bool inputs, std::vector<std::string>& line) {
        for (int b = 0; b < nbits; ++b)
            if (g.spec.is_input(b) == inputs && !cols.grouped[b]) line.push_back(literal(s, b));
        for (int b = 0; b < nbits; ++b) {
            auto it = cols.master_of.find(b);
            if (g.spec.is_input(b) == inputs && it != cols.master_of.end()) line.push_back(integer(s, it->second));
        }
    };
    std::vector<std::vector<std::string>> table;
    size_t input_columns = 0;
    for (size_t r = 0; r < rows.size(); ++r) {
        const Row& row = rows[r];
        std::vector<std::string> line;
        line.push_back(std::to_string(row.env_goal) + (row.env_done ? "+" : " ") +
                       (row.env_violated ? " (safety prop. violation)" : ""));
        line.push_back("|");
        line.push_back(std::to_string(row.sys_goal) + (row.sys_done ? "+" : " "));
        line.push_back("|");
        if (row.state != bddfalse) {
            bits_of(row.state, true, line);
            if (r == 0) input_columns = line.size() - 4;
            line.push_back("|");
            bits_of(row.state, false, line);
        } else {
            line.push_back((rows[r - 1].state & g.env_trans_at(rows[r - 1].state)) == bddfalse ? "Env.Loses" : "Sys.Loses");
            line.resize(table[0].size());
        }
        table.push_back(line);
    }

    // Right-aligned columns, each followed by a space; the goal columns at least 8 wide.
    std::vector<size_t> width(table[0].size(), 0);
    width[0] = width[2] = 8;
    width[1] = width[3] = 1;
    for (const auto& line : table)
        for (size_t k = 0; k < line.size(); ++k) width[k] = std::max(width[k], line[k].size());
    long input_pad = -5, output_pad = -7;
    for (size_t k = 4; k < 4 + input_columns; ++k) input_pad += static_cast<long>(width[k]) + 1;
    for (size_t k = 5 + input_columns; k < width.size(); ++k) output_pad += static_cast<long>(width[k]) + 1;
    out << "Env.L.A. | Sys.L.G. | Input" << std::string(std::max(0L, input_pad), ' ') << "| Output"
        << std::string(std::max(0L, output_pad), ' ') << "\n---------+----------+-"
        << std::string(std::max(0L, input_pad + 5), '-') << "+" << std::string(std::max(0L, output_pad + 7), '-') << "\n";
    for (const auto& line : table) {
        for (size_t k = 0; k < line.size(); ++k) out << std::string(width[k] - line[k].size(), ' ') << line[k] << " ";
        out << "\n";
    }
    out << "\n";
}

}  // namespace gk
