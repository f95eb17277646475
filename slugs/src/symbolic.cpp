// Symbolic strategies and the DDDMP writer (see symbolic.hpp).
#include "symbolic.hpp"

#include <algorithm>
#include <map>
#include <ostream>
#include <tuple>

namespace gk {

std::vector<bdd> positional_strategies(const Game& g, const PreferredMoves& pm) {
    std::vector<bdd> result;
    for (size_t j = 0; j < pm.sets.size(); ++j) {
        bdd covered = bddfalse, strategy = bddfalse;  // covered: (x, y, x') already answered
        for (const PreferredSet& s : pm.sets[j]) {
            const bdd moves = g.sys_trans & pm.target(g, j, s);
            const bdd fresh = bdd_exist(moves, g.cube_next_out) & !covered;
            strategy |= fresh & moves;
            covered |= fresh;
        }
        result.push_back(strategy);
    }
    return result;
}

namespace {

/// A BDD in complement-edge form (CUDD's): a node id and whether the arc to it is negated.
struct Arc { int id; bool neg; };

/// Converts BuDDy nodes to complement-edge nodes, numbered in post order (then before else);
/// the 1 terminal is node 1, FALSE is its negation.
class ComplementForm {
public:
    struct Node { int var; int then_id; int else_id; bool else_neg; };
    std::vector<Node> nodes{{-1, 0, 0, false}, {-1, 0, 0, false}};  // 0 unused, 1 the terminal

    Arc convert(const bdd& f) {
        if (f == bddtrue) return {1, false};
        if (f == bddfalse) return {1, true};
        auto it = memo_.find(f.id());
        if (it != memo_.end()) return it->second;
        const Arc t = convert(bdd_high(f)), e = convert(bdd_low(f));
        // The then-arc must be regular: f = v ? T : E = !(v ? !T : !E).
        const bool neg = t.neg;
        const Arc e2{e.id, e.neg != neg};
        const auto key = std::make_tuple(bdd_var(f), t.id, e2.id, e2.neg);
        int id;
        auto kt = unique_.find(key);
        if (kt != unique_.end()) id = kt->second;
        else {
            id = static_cast<int>(nodes.size());
            nodes.push_back({bdd_var(f), t.id, e2.id, e2.neg});
            unique_.emplace(key, id);
        }
        const Arc a{id, neg};
        memo_.emplace(f.id(), a);
        return a;
    }

private:
    std::map<int, Arc> memo_;
    std::map<std::tuple<int, int, int, bool>, int> unique_;
};

}  // namespace

void write_dddmp(const bdd& f, const std::vector<std::string>& names, std::ostream& out) {
    ComplementForm cf;
    const Arc root = cf.convert(f);
    const int nvars = bdd_varnum();
    std::vector<int> support;
    for (bdd c = bdd_support(f); c != bddtrue && c != bddfalse; c = bdd_high(c)) support.push_back(bdd_var(c));
    std::sort(support.begin(), support.end());
    std::vector<int> by_level(support);
    std::sort(by_level.begin(), by_level.end(), [](int a, int b) { return bdd_var2level(a) < bdd_var2level(b); });
    std::vector<int> position(nvars, -1);
    for (size_t k = 0; k < by_level.size(); ++k) position[by_level[k]] = static_cast<int>(k);

    auto line = [&](const std::string& key, const std::vector<std::string>& items) {
        out << key;
        for (const std::string& s : items) out << ' ' << s;
        out << '\n';
    };
    std::vector<std::string> s_names, o_names, ids, permids;
    for (int v : support) s_names.push_back(names[v]), ids.push_back(std::to_string(v)),
        permids.push_back(std::to_string(bdd_var2level(v)));
    std::vector<int> order(nvars);
    for (int v = 0; v < nvars; ++v) order[bdd_var2level(v)] = v;
    for (int v : order) o_names.push_back(names[v]);

    out << ".ver DDDMP-2.0\n.mode A\n.varinfo 0\n";
    out << ".nnodes " << cf.nodes.size() - 1 << '\n';
    out << ".nvars " << nvars << '\n';
    out << ".nsuppvars " << support.size() << '\n';
    line(".suppvarnames", s_names);
    line(".orderedvarnames", o_names);
    line(".ids", ids);
    line(".permids", permids);
    line(".auxids", ids);
    out << ".nroots 1\n";
    out << ".rootids " << (root.neg ? "-" : "") << root.id << '\n';
    out << ".nodes\n1 T 1 0 0\n";
    for (size_t id = 2; id < cf.nodes.size(); ++id) {
        const auto& n = cf.nodes[id];
        out << id << ' ' << n.var << ' ' << position[n.var] << ' ' << n.then_id << ' ' << (n.else_neg ? "-" : "")
            << n.else_id << '\n';
    }
    out << ".end\n";
}

void write_symbolic_strategy(Game& g, const PreferredMoves& pm, bool simple, std::ostream& out) {
    const std::vector<bdd> strategies = positional_strategies(g, pm);
    const int n_goals = static_cast<int>(g.sys_goals.size());
    const int base = bdd_varnum();
    std::vector<std::string> names(static_cast<size_t>(base));  // by BDD variable
    for (int b = 0; b < g.spec.num_bits(); ++b) {
        const std::string prefix = simple && g.spec.is_input(b) ? "in_" : "";
        names[static_cast<size_t>(cur_var(b))] = prefix + g.spec.bit_name(b);
        names[static_cast<size_t>(next_var(b))] = prefix + g.spec.bit_name(b) + "'";
    }
    // Counter bits: one for each power of two 1, 2, 4, ... not above the number of goals.
    std::vector<int> counter, counter_next;
    int extra = 0;
    for (int p = 1; p <= n_goals; p <<= 1) {
        counter.push_back(base + extra++);
        names.push_back("_jx_b" + std::to_string(counter.size() - 1));
        if (simple) {
            counter_next.push_back(base + extra++);
            names.push_back(names.back() + "'");
        }
    }
    int strat_type = -1;
    if (!simple) {
        strat_type = base + extra++;
        names.push_back("strat_type");
    }
    bdd_extvarnum(extra);
    auto encode = [](const std::vector<int>& vars, int value) {
        bdd c = bddtrue;
        for (size_t k = 0; k < vars.size(); ++k) c &= (value >> k) & 1 ? bdd_ithvar(vars[k]) : bdd_nithvar(vars[k]);
        return c;
    };
    bdd combined = bddfalse;
    for (int j = 0; j < n_goals; ++j) {
        const bdd here = encode(counter, j) & strategies[j];
        if (simple) {
            const bdd go = encode(counter_next, (j + 1) % n_goals) & g.sys_goals[j];
            const bdd stay = encode(counter_next, j) & !g.sys_goals[j];
            combined |= here & (go | stay);
        } else {
            combined |= here & (bdd_nithvar(strat_type) | g.sys_goals[j]);
        }
    }

    out << "# A symbolic GR(1) strategy written by gaitkeeper's slugs (docs/slugs.md): one BDD,\n"
        "# a relation over the variables below, in the DDDMP text format of CUDD's dddmp library.\n"
        "#\n"
        "# `_jx_b*` are the bits (b0 least significant) of the index of the system goal pursued.\n";
    if (!simple)
        out << "# `strat_type` is 0 on a move towards the current goal, 1 on a move that reaches it\n"
               "# (the goal index may then advance).\n";
    out << "#\n# Num goals: " << n_goals << "\n# Variable names:\n";
    for (size_t v = 0; v < names.size(); ++v) out << "#\t" << v << ": " << names[v] << '\n';
    out << "#\n";
    write_dddmp(combined, names, out);
}

}  // namespace gk
