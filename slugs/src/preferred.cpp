// Preferred transition sets (see preferred.hpp).
#include "preferred.hpp"

namespace gk {

namespace {

/// cpre(T) = forall x'. (rho_e -> exists y'. (rho_s & T)), T over (x, y, x', y').
bdd cpre(const Game& g, const bdd& target) {
    return g.forall_env(bdd_appex(g.sys_trans, target, bddop_and, g.cube_next_out));
}

std::vector<bdd> goals_in(const Game& g, const bdd& z_primed) {
    std::vector<bdd> v;
    for (const bdd& goal : g.sys_goals) v.push_back(goal & z_primed);
    return v;
}

}  // namespace

bdd PreferredMoves::target(const Game& g, size_t j, const PreferredSet& s) const {
    bdd t = goal_and_z[j] | s.reach_primed;
    if (s.env_goal >= 0) t |= (!g.env_goals[s.env_goal]) & s.stay_primed;
    return t;
}

PreferredMoves standard_preferred(const Game& g, const Gr1Result& res) {
    PreferredMoves pm;
    pm.winning = res.winning;
    const bdd z_primed = g.prime(res.winning);
    pm.goal_and_z = goals_in(g, z_primed);
    pm.sets.resize(g.sys_goals.size());
    for (size_t j = 0; j < g.sys_goals.size(); ++j) {
        const GoalLayers& L = res.layers[j];
        for (size_t k = 0; k < L.x.size(); ++k) {
            const bdd reach = g.prime(L.y_below[k]);
            for (size_t i = 0; i < L.x[k].size(); ++i) pm.sets[j].push_back({reach, static_cast<int>(i), g.prime(L.x[k][i])});
        }
        // The confirming layer: Y = Z, and every X of it lies inside Z.
        pm.sets[j].push_back({z_primed, -1, bddfalse});
    }
    return pm;
}

PreferredMoves bias_preferred(Game& g, const bdd& z) {
    PreferredMoves pm;
    pm.winning = z;
    const bdd z_primed = g.prime(z);
    pm.goal_and_z = goals_in(g, z_primed);
    const size_t nj = g.sys_goals.size(), ni = g.env_goals.size();
    pm.sets.resize(nj);
    // Moves that falsify environment goal i: the same in every iteration, built once.
    std::vector<bdd> stay_moves_of(ni);
    for (size_t i = 0; i < ni; ++i) stay_moves_of[i] = g.sys_trans & !g.env_goals[i];
    for (size_t j = 0; j < nj; ++j) {
        bdd y = bddfalse;
        for (;;) {
            const bdd y_primed = g.prime(y);
            const bdd live = pm.goal_and_z[j] | y_primed;
            // The bias: progress towards the goal without waiting for an environment goal.
            bdd b = y;
            for (;;) {
                const bdd reach = y_primed | g.prime(b);
                pm.sets[j].push_back({reach, -1, bddfalse});
                g.checkpoint();
                const bdd b_next = cpre(g, pm.goal_and_z[j] | reach);
                if (b_next == b) break;
                b = b_next;
            }
            bdd y_next = b;
            // exists y'. rho_s & (goal_j & Z' | Y'): the same for every environment goal i.
            const bdd live_moves = ni > 0 ? bdd_appex(g.sys_trans, live, bddop_and, g.cube_next_out) : bddfalse;
            for (size_t i = 0; i < ni; ++i) {
                // nu X. cpre(live | (!J^e_i & X')), from Z (every such X lies inside Z).
                const bdd& stay_moves = stay_moves_of[i];
                bdd x = z;
                for (;;) {
                    const bdd stay = bdd_appex(stay_moves, g.prime(x), bddop_and, g.cube_next_out);
                    const bdd x_next = g.forall_env(live_moves | stay) & x;
                    if (x_next == x) break;
                    x = x_next;
                    g.checkpoint();
                }
                pm.sets[j].push_back({y_primed, static_cast<int>(i), g.prime(x)});
                y_next |= x;
            }
            if (y_next == y) break;
            y = y_next;
        }
    }
    return pm;
}

}  // namespace gk
