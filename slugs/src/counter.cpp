// Environment counterstrategies (see counter.hpp).
#include "counter.hpp"

#include <deque>
#include <stdexcept>
#include <tuple>
#include <map>
#include <string>

#include "explicit_util.hpp"
#include "gr1.hpp"

namespace gk {

EnvSolution solve_env(Game& g, bool keep_final_layer) {
    EnvSolution sol;
    const size_t nj = g.sys_goals.size(), ni = g.env_goals.size();
    // The same partitioned machinery as the system's fixpoint (gr1.cpp), dualised; every
    // epre below is computed exactly, so the iterates (and the layers write_counterstrategy
    // reads) are the sets of the plain formula.
    //  - rho_s = A & B (factor_sys_trans): forall y'. (rho_s -> T) = !A | forall y'. (B -> T),
    //    so epre(T) = D | exists x'. (rho_e & forall y'. (B -> T)) with D = exists x'.
    //    (rho_e & !A), the states where the environment can leave the system no legal
    //    move; D is computed once.
    //  - forall y'. (B -> T) splits over the conjuncts of T: env_ok = forall y'. (B -> avoid
    //    & Y') once per Y iteration, and the goal part per X step.
    //  - a goal J^e_i over unprimed bits leaves the step: forall y'. (B -> (J | X')) =
    //    J | forall y'. (B -> X'), and exists x' distributes over the disjunction, so
    //    epre(avoid & Y' & (J | X')) = D | (J & exists x'. (rho_e & env_ok))
    //                                    | exists x'. (rho_e & env_ok & forall y'. (B -> X')),
    //    the middle term once per Y iteration (shared by every i and X step).
    //  - primed targets go through prime_target (simplified to env_range): only x' that
    //    rho_e allows reach the exists x'. (rho_e & ...), and those lie in the range.
    //  - exists x'. (rho_e & m) is EnvClusters' early quantification (exists_env).
    const TransFactors f = factor_sys_trans(g, g.sys_trans);
    const bdd& trans_b = f.b;
    const bdd dead = f.factored ? g.exists_env(!f.a) : bddfalse;
    std::vector<bool> goal_current(ni);
    std::vector<bdd> not_b_or_goal(ni);  // !B | J^e_i, for goals that read primed bits
    const bdd not_b = !trans_b;
    for (size_t i = 0; i < ni; ++i) {
        goal_current[i] = bdd_exist(g.env_goals[i], g.cube_next) == g.env_goals[i];
        if (!goal_current[i]) not_b_or_goal[i] = not_b | g.env_goals[i];
    }

    bdd z = bddfalse;
    sol.z.push_back(z);
    for (;;) {
        const bdd z_primed = g.prime_target(z);
        bdd z_next = z;
        std::vector<bdd> ys(nj);
        std::vector<std::vector<std::vector<bdd>>> xs(nj);
        for (size_t j = 0; j < nj; ++j) {
            const bdd avoid = (!g.sys_goals[j]) | z_primed;
            bdd y = bddtrue;
            for (;;) {
                // forall y'. (B -> (avoid & Y'))   (over x, y, x'); rho_e is added by exists_env
                const bdd env_ok = bdd_appall(trans_b, avoid & g.prime_target(y), bddop_imp, g.cube_next_out);
                bdd ok_moves;  // exists x'. (rho_e & env_ok), for the goals over unprimed bits
                bool have_ok_moves = false;
                bdd y_next = y;
                std::vector<std::vector<bdd>> x_layers(ni);
                for (size_t i = 0; i < ni; ++i) {
                    bdd x = bddfalse;
                    x_layers[i].push_back(x);
                    bdd fixed = dead;  // the part of epre that does not depend on X
                    if (goal_current[i]) {
                        if (!have_ok_moves) ok_moves = g.exists_env(env_ok), have_ok_moves = true;
                        fixed |= g.env_goals[i] & ok_moves;
                    }
                    for (;;) {
                        bdd step;
                        if (goal_current[i])
                            step = g.exists_env(env_ok & bdd_appall(trans_b, g.prime_target(x), bddop_imp, g.cube_next_out));
                        else
                            step = g.exists_env(env_ok & bdd_appall(not_b_or_goal[i], g.prime_target(x), bddop_or, g.cube_next_out));
                        bdd x_new = fixed | step | x;
                        if (x_new == x) break;
                        x = x_new;
                        g.checkpoint();
                        x_layers[i].push_back(x);
                    }
                    y_next &= x;
                }
                xs[j].swap(x_layers);
                if (y_next == y) break;
                y = y_next;
            }
            ys[j] = y;
            z_next |= y;
        }
        sol.y.push_back(ys);
        sol.x.push_back(xs);
        if (z_next == z) {
            // The last layer added nothing: drop it so that z.back() is the fixpoint and
            // every y[l] / x[l] belongs to a layer that exists (unless asked to keep it).
            if (!keep_final_layer) {
                sol.y.pop_back();
                sol.x.pop_back();
            }
            break;
        }
        z = z_next;
        sol.z.push_back(z);
    }
    return sol;
}

namespace {

size_t advance(size_t i, const std::vector<bool>& fulfilled) {
    size_t n = fulfilled.size(), r = i;
    bool first = true;
    while ((r != i || first) && fulfilled[r]) {
        r = (r + 1) % n;
        first = false;
    }
    return r;
}

struct Node {
    std::vector<bool> bits;  // all bits, or only the inputs for a deadlock node
    bool deadlock;
    size_t i, j;
};

}  // namespace

long write_counterstrategy(const Game& g, const EnvSolution& env, bool robotics, std::ostream& out) {
    const int nbits = g.spec.num_bits();
    const size_t nj = g.sys_goals.size(), ni = g.env_goals.size();
    const bdd& win = env.z.back();
    std::vector<int> cur_vars(nbits), cur_in_vars(g.n_in), cur_out_vars(g.n_out), next_in_vars(g.n_in), next_out_vars(g.n_out);
    for (int b = 0; b < nbits; ++b) cur_vars[b] = cur_var(b);
    for (int b = 0; b < g.n_in; ++b) cur_in_vars[b] = cur_var(b), next_in_vars[b] = next_var(b);
    for (int b = 0; b < g.n_out; ++b) cur_out_vars[b] = cur_var(g.n_in + b), next_out_vars[b] = next_var(g.n_in + b);

    // Layer of a (full) state: the smallest l with the state in z[l+1].
    auto layer_of = [&](const bdd& here) -> size_t {
        for (size_t l = 0; l + 1 < env.z.size(); ++l)
            if (bdd_restrict(env.z[l + 1], here) == bddtrue) return l;
        return env.z.size();  // not winning for the environment (cannot happen)
    };
    auto choose_j = [&](const bdd& here, size_t l, size_t j) -> size_t {
        if (l >= env.y.size()) return j;
        if (bdd_restrict(env.y[l][j], here) == bddtrue) return j;
        for (size_t jj = 0; jj < nj; ++jj)
            if (bdd_restrict(env.y[l][jj], here) == bddtrue) return jj;
        return j;
    };

    // prime() of the memorised layers, each made once (keyed by the BDD's root node; the
    // layers stay alive in `env`, and the order is frozen).
    std::map<int, bdd> primed;
    auto primed_of = [&](const bdd& f) -> const bdd& {
        auto it = primed.find(f.id());
        if (it == primed.end()) it = primed.emplace(f.id(), g.prime(f)).first;
        return it->second;
    };

    std::map<std::tuple<std::string, bool, size_t, size_t>, long> index;
    std::vector<Node> nodes;
    std::deque<long> todo;
    auto intern = [&](const std::vector<bool>& bits, bool deadlock, size_t i, size_t j) -> long {
        std::string k(bits.size(), '0');
        for (size_t t = 0; t < bits.size(); ++t) if (bits[t]) k[t] = '1';
        auto key = std::make_tuple(k, deadlock, i, j);
        auto it = index.find(key);
        if (it != index.end()) return it->second;
        long id = static_cast<long>(nodes.size());
        index.emplace(key, id);
        nodes.push_back({bits, deadlock, i, j});
        todo.push_back(id);
        return id;
    };
    auto intern_state = [&](const std::vector<bool>& bits, size_t i, size_t j) -> long {
        bdd here = cube_of(cur_vars, bits);
        return intern(bits, false, i, choose_j(here, layer_of(here), j));
    };

    // Initial states.
    if (robotics) {
        for_each_assignment(g.env_init & g.sys_init & win, cur_vars, [&](const std::vector<bool>& bits) { intern_state(bits, 0, 0); });
    } else {
        // Inputs from which every admissible initial output is losing for the system.
        bdd bad_inputs = g.env_init & bdd_appall(g.sys_init, win, bddop_imp, g.cube_cur_out);
        for_each_assignment(bad_inputs, cur_in_vars, [&](const std::vector<bool>& in) {
            bdd outs = bdd_restrict(g.sys_init, cube_of(cur_in_vars, in));
            if (outs == bddfalse) {
                intern(in, true, 0, 0);
                return;
            }
            for_each_assignment(outs, cur_out_vars, [&](const std::vector<bool>& o) {
                std::vector<bool> bits(in);
                bits.insert(bits.end(), o.begin(), o.end());
                intern_state(bits, 0, 0);
            });
        });
    }

    while (!todo.empty()) {
        long id = todo.front();
        todo.pop_front();
        const Node node = nodes[id];
        out << "State " << id << " with rank (" << node.i << "," << node.j << ") -> <";
        for (size_t b = 0; b < node.bits.size(); ++b) out << (b ? ", " : "") << g.spec.bit_name(static_cast<int>(b)) << ':' << (node.bits[b] ? 1 : 0);
        if (node.deadlock) {
            out << ">\n\tWith no successors.\n";
            continue;
        }
        out << ">\n\tWith successors : ";
        const bdd here = cube_of(cur_vars, node.bits);
        const bdd env_here = g.env_trans_at(here);
        const bdd sys_here = bdd_restrict(g.sys_trans, here);
        // A next input that leaves the system no legal output ends the game at once.
        const bdd deadlocks = env_here & !bdd_exist(sys_here, g.cube_next_out);
        if (deadlocks != bddfalse) {
            std::vector<bool> in = smallest_assignment(deadlocks, next_in_vars);
            out << intern(in, true, node.i, node.j) << "\n";
            continue;
        }
        const size_t l = layer_of(here), i = node.i, j = node.j;
        if (l >= env.y.size()) throw std::logic_error("counterstrategy left the environment's winning region");
        const std::vector<bdd>& xl = env.x[l][j][i];
        size_t m = 1;
        while (m < xl.size() && bdd_restrict(xl[m], here) != bddtrue) ++m;
        // target = ((!J^s_j | Z_l') & Y_lj' & (J^e_i | X_m-1')) restricted to `here`. The
        // cofactor by a cube distributes over the Boolean operators and leaves the primed
        // layers alone, so only the goals are restricted and the primed layers are made
        // once (primed_of): building the whole target per state was most of the time
        // (docs/slugs.md, Counterstrategy).
        const bdd target = ((!bdd_restrict(g.sys_goals[j], here)) | primed_of(env.z[l])) & primed_of(env.y[l][j]) &
                           (bdd_restrict(g.env_goals[i], here) | primed_of(xl[m - 1]));
        const bdd good = env_here & bdd_appall(sys_here, target, bddop_imp, g.cube_next_out);
        std::vector<bool> in = smallest_assignment(good, next_in_vars);
        const bdd in_cube = cube_of(next_in_vars, in);
        const bdd answers = bdd_restrict(sys_here, in_cube);
        std::vector<bdd> goals_here(ni);
        for (size_t k = 0; k < ni; ++k) goals_here[k] = bdd_restrict(g.env_goals[k], here & in_cube);
        bool first = true;
        for_each_assignment(answers, next_out_vars, [&](const std::vector<bool>& o) {
            const bdd out_cube = cube_of(next_out_vars, o);
            std::vector<bool> fulfilled(ni);
            for (size_t k = 0; k < ni; ++k) fulfilled[k] = bdd_restrict(goals_here[k], out_cube) == bddtrue;
            std::vector<bool> succ(in);
            succ.insert(succ.end(), o.begin(), o.end());
            long t = intern_state(succ, advance(i, fulfilled), j);
            out << (first ? "" : ", ") << t;
            first = false;
        });
        out << "\n";
    }
    return static_cast<long>(nodes.size());
}

}  // namespace gk
