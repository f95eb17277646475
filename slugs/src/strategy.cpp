// Explicit strategy extraction (see strategy.hpp).
#include "strategy.hpp"

#include <deque>
#include <map>
#include <string>

#include "explicit_util.hpp"

namespace gk {

namespace {

/// Index of the goal pursued after a transition fulfilling `fulfilled` from rank `j`:
/// advance past every consecutive fulfilled goal, cyclically, stopping after one lap.
size_t next_rank(size_t j, const std::vector<bool>& fulfilled) {
    size_t n = fulfilled.size(), r = j;
    bool first = true;
    while ((r != j || first) && fulfilled[r]) {
        r = (r + 1) % n;
        first = false;
    }
    return r;
}

}  // namespace

long write_explicit_strategy(const Game& g, const Gr1Result& res, bool json, std::ostream& out) {
    const int nbits = g.spec.num_bits();
    const size_t nj = g.sys_goals.size(), ni = g.env_goals.size();
    const bdd& z = res.winning;
    const bdd z_primed = g.prime(z);

    // Per goal j, the ordered targets of the memorised layers (k, i), over primed bits and,
    // through the goals, possibly unprimed ones:
    //   (J^s_j & Z') | Y_{k-1}' | (!J^e_i & X_{k,i}').
    // The strategy for j from a state takes, for each next input, the first target that
    // offers a move; it is computed per explicit state (restricting first keeps every
    // operation on BDDs over the primed bits only), which is the same relation as
    // building it symbolically for all states.
    // Only the goals depend on unprimed bits: targets[j] holds the primed layer values
    // (Y_{k-1}', X_{k,i}') and the goals are restricted to the state once.
    struct Target { bdd y_below; bdd x; size_t i; };
    std::vector<std::vector<Target>> targets(nj);
    for (size_t j = 0; j < nj; ++j) {
        const GoalLayers& L = res.layers[j];
        for (size_t k = 0; k < L.x.size(); ++k) {
            const bdd y_below = g.prime(L.y_below[k]);
            for (size_t i = 0; i < ni; ++i) targets[j].push_back({y_below, g.prime(L.x[k][i]), i});
        }
    }
    const std::vector<bdd> goal_and_z = [&] {
        std::vector<bdd> v;
        for (size_t j = 0; j < nj; ++j) v.push_back(g.sys_goals[j] & z_primed);
        return v;
    }();
    // Moves of the strategy for goal `rank` from the state `here`, for the inputs rho_e allows.
    auto strategy_moves = [&](const bdd& here, size_t rank) {
        const bdd sys_here = bdd_restrict(g.sys_trans, here) & g.env_trans_at(here);
        const bdd env_here = bdd_exist(sys_here, g.cube_next_out);
        const bdd goal_here = bdd_restrict(goal_and_z[rank], here);
        std::vector<bdd> not_env_goal(ni);
        for (size_t i = 0; i < ni; ++i) not_env_goal[i] = bdd_restrict(!g.env_goals[i], here);
        bdd covered = bddfalse, moves = bddfalse;
        for (const Target& t : targets[rank]) {
            bdd m = sys_here & !covered & (goal_here | t.y_below | (not_env_goal[t.i] & t.x));
            if (m == bddfalse) continue;
            moves |= m;
            covered |= bdd_exist(m, g.cube_next_out);
            if (covered == env_here) break;  // every allowed input has its move
        }
        return moves;
    };

    std::vector<int> cur_vars(nbits), next_in_vars(g.n_in), next_out_vars(g.n_out);
    for (int b = 0; b < nbits; ++b) cur_vars[b] = cur_var(b);
    for (int b = 0; b < g.n_in; ++b) next_in_vars[b] = next_var(b);
    for (int b = 0; b < g.n_out; ++b) next_out_vars[b] = next_var(g.n_in + b);

    // Nodes: (bits as '0'/'1' string, rank) -> number.
    std::map<std::pair<std::string, size_t>, long> index;
    std::vector<std::pair<std::vector<bool>, size_t>> nodes;
    std::deque<long> todo;
    auto key_of = [](const std::vector<bool>& bits) {
        std::string k(bits.size(), '0');
        for (size_t t = 0; t < bits.size(); ++t) if (bits[t]) k[t] = '1';
        return k;
    };
    auto intern = [&](const std::vector<bool>& bits, size_t rank) -> long {
        auto key = std::make_pair(key_of(bits), rank);
        auto it = index.find(key);
        if (it != index.end()) return it->second;
        long id = static_cast<long>(nodes.size());
        index.emplace(key, id);
        nodes.push_back({bits, rank});
        todo.push_back(id);
        return id;
    };

    for_each_assignment(z & g.env_init & g.sys_init, cur_vars, [&](const std::vector<bool>& bits) { intern(bits, 0); });

    if (json) {
        out << "{\"version\": 0,\n \"slugs\": \"0.0.1\",\n\n \"variables\": [";
        for (int b = 0; b < nbits; ++b) out << (b ? ", " : "") << '"' << json_escape(g.spec.bit_name(b)) << '"';
        out << "],\n\n \"nodes\": {\n";
    }

    while (!todo.empty()) {
        long id = todo.front();
        todo.pop_front();
        const std::vector<bool> bits = nodes[id].first;
        const size_t rank = nodes[id].second;

        if (json) {
            out << '"' << id << "\": {\n\t\"rank\": " << rank << ",\n\t\"state\": [";
            for (int b = 0; b < nbits; ++b) out << (b ? ", " : "") << (bits[b] ? 1 : 0);
            out << "],\n\t\"trans\": [";
        } else {
            out << "State " << id << " with rank " << rank << " -> <";
            for (int b = 0; b < nbits; ++b) out << (b ? ", " : "") << g.spec.bit_name(b) << ':' << (bits[b] ? 1 : 0);
            out << ">\n\tWith successors : ";
        }

        const bdd here = cube_of(cur_vars, bits);
        const bdd moves = strategy_moves(here, rank);
        std::vector<bdd> goals_here(nj);
        for (size_t j = 0; j < nj; ++j) goals_here[j] = bdd_restrict(g.sys_goals[j], here);
        bool first = true;
        for_each_assignment(bdd_exist(moves, g.cube_next_out), next_in_vars, [&](const std::vector<bool>& in) {
            const bdd in_cube = cube_of(next_in_vars, in);
            const std::vector<bool> outv = smallest_assignment(bdd_restrict(moves, in_cube), next_out_vars);
            const bdd step = in_cube & cube_of(next_out_vars, outv);
            std::vector<bool> fulfilled(nj);
            for (size_t j = 0; j < nj; ++j) fulfilled[j] = bdd_restrict(goals_here[j], step) == bddtrue;
            std::vector<bool> succ(in);
            succ.insert(succ.end(), outv.begin(), outv.end());
            long t = intern(succ, next_rank(rank, fulfilled));
            out << (first ? "" : ", ") << t;
            first = false;
        });

        if (json) {
            out << "]\n}" << (todo.empty() ? "" : ",") << "\n\n";
        } else {
            out << "\n";
        }
    }
    if (json) out << "}}\n";
    return static_cast<long>(nodes.size());
}

}  // namespace gk
