// The plain GR(1) game of the analyses (see plain_game.hpp).
#include "plain_game.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace gk {
namespace {

bdd cube_of_vars(const std::vector<int>& vars) {
    std::vector<int> v(vars);
    return v.empty() ? bddtrue : bdd_makeset(v.data(), static_cast<int>(v.size()));
}

}  // namespace

PlainGame::PlainGame(Game& g, int extra_outputs) : game_(&g) {
    if (extra_outputs < 0) throw std::invalid_argument("PlainGame: negative number of extra outputs");
    const int n = g.spec.num_bits();
    num_bits = n + extra_outputs;
    if (2 * num_bits > bdd_varnum()) bdd_extvarnum(2 * num_bits - bdd_varnum());
    env_init = g.env_init;
    sys_init = g.sys_init;
    env_trans = g.env_trans();
    sys_trans = g.sys_trans;
    env_goals = g.env_goals;
    sys_goals = g.sys_goals;
    std::vector<int> cin, cout, nin, nout;
    for (int b = 0; b < num_bits; ++b) {
        const bool input = b < n && g.spec.is_input(b);
        (input ? cin : cout).push_back(cur_var(b));
        (input ? nin : nout).push_back(next_var(b));
    }
    cube_cur_in = cube_of_vars(cin);
    cube_cur_out = cube_of_vars(cout);
    cube_next_in = cube_of_vars(nin);
    cube_next_out = cube_of_vars(nout);
    cube_cur = cube_cur_in & cube_cur_out;
    to_next_ = bdd_newpair();
    to_cur_ = bdd_newpair();
    for (int b = 0; b < num_bits; ++b) {
        bdd_setpair(to_next_, cur_var(b), next_var(b));
        bdd_setpair(to_cur_, next_var(b), cur_var(b));
    }
}

PlainGame::~PlainGame() {
    bdd_freepair(to_next_);
    bdd_freepair(to_cur_);
}

bdd PlainGame::cpre(const bdd& transitions) const {
    const bdd some_output = bdd_appex(sys_trans, transitions, bddop_and, cube_next_out);
    return bdd_appall(env_trans, some_output, bddop_imp, cube_next_in);
}

bdd PlainGame::winning() const { return reactive_distances(*this, WarmStart(), false).winning; }

bool PlainGame::standard_initial(const bdd& w) const {
    const bdd some_output = bdd_appex(sys_init, w, bddop_and, cube_cur_out);
    return bdd_appall(env_init, some_output, bddop_imp, cube_cur_in) == bddtrue;
}

bool PlainGame::robotics_initial(const bdd& w) const { return bdd_imp(env_init & sys_init, w) == bddtrue; }

// Warm starts. Every fixpoint here is a Kleene iteration of a monotone operator on the finite
// lattice of sets of positions, run as V_{k+1} = G(V_k) & V_k from a start U:
//
//   nu:  if gfp G <= U, then gfp G <= V_k for every k (induction: gfp G = G(gfp G) <= G(V_k),
//        and gfp G <= V_k), and V_k decreases, so it stops at some V with V = G(V) & V,
//        i.e. V <= G(V): V is a post-fixpoint of G, so V <= gfp G (Knaster-Tarski), V = gfp G.
//        From U = TRUE, G(V_k) <= V_k already holds (V_1 <= TRUE and G monotone), so "& V_k"
//        changes no iterate of the textbook iteration.
//
// nu Z. F(Z), F(Z) = /\_j mu Y. \/_i nu X. cpre((J^s_j & Z') | Y' | (!J^e_i & X')), is
// antitone in rho_e (cpre(T) = forall x'. (rho_e -> exists y'. rho_s & T): a larger rho_e
// gives a smaller cpre) and monotone in the set of environment goals (fewer disjuncts give a
// smaller Y). So for a game with rho_e' >= rho_e and env goals a subset (the same system
// goals), F' <= F pointwise and W' = gfp F' <= gfp F = W: start.z = W is a valid U.
//
// nu X, within one iteration m of nu Z: X^m_{k,i}, the X of round k of mu Y and env goal i,
// is monotone in live_k = (J^s_j & Z_m') | Y^m_k'. Z_m <= Z_{m-1} gives Y^m_k <= Y^{m-1}_k
// for every k (induction over k: Y_0 = FALSE in both; then live and so every X and Y_{k+1} =
// Y_k | \/_i X_{k,i} are no larger), and for k past the last round K of iteration m-1,
// Y^m_k <= lfp^m <= lfp^{m-1} = Y^{m-1}_K. Hence X^m_{k,i} <= X^{m-1}_{min(k,K),i}: a valid U.
// The same induction, with F' <= F, bounds the first iteration of the harder game by the
// last iteration of the start's game (there Z = W = start.z), env goal i by the start's
// goal env_goal[i]. (This is SLUGS's --fixedPointRecycling argument, carried across games.)
//
// mu Y is not warm-started: its iterates are the reactive distances --analyzeAssumptions
// prints from, and every change here (a harder game, a smaller Z) makes Y smaller, so the
// previous iterates are upper bounds, not the lower bounds a least fixpoint could start from.
//
// So every limit (W, each X, each Y iterate, and the paths read at the X fixpoints) is the
// one the iteration from TRUE computes, and every output byte is unchanged.
ReactiveDistances reactive_distances(const PlainGame& p, const WarmStart& start, bool keep_paths, bool stop_if_lost) {
    ReactiveDistances out;
    std::vector<bdd> not_env_goal;
    for (const bdd& e : p.env_goals) not_env_goal.push_back(!e);
    const size_t ns = p.sys_goals.size(), ni = not_env_goal.size();
    // The order of the system goals in each iteration of nu Z: start.first_goal first.
    std::vector<size_t> goal_order(ns);
    for (size_t j = 0; j < ns; ++j) goal_order[j] = j;
    if (stop_if_lost && start.first_goal > 0 && static_cast<size_t>(start.first_goal) < ns)
        std::rotate(goal_order.begin(), goal_order.begin() + start.first_goal, goal_order.begin() + start.first_goal + 1);
    if (start.x && !start.env_goal.empty() && start.env_goal.size() != ni)
        throw std::invalid_argument("reactive_distances: env_goal must map every environment goal");
    bdd z = start.z;
    XTable previous;                  // X of the previous nu Z iteration
    const XTable* above = start.x;    // supersets of this iteration's X (nullptr: TRUE)
    bool first = true;
    for (;;) {
        out.distance.assign(ns, {});
        out.paths.assign(keep_paths ? ns : 0, {});
        XTable current(ns);
        bdd next_z = z;
        const bdd z_next = p.prime(z);
        for (const size_t j : goal_order) {
            // live: the transitions that fulfil goal j into Z, or step into the current Y.
            bdd live = p.sys_goals[j] & z_next;
            bdd y = bddfalse;
            const std::vector<std::vector<bdd>>* bound = above && j < above->size() && !(*above)[j].empty()
                                                             ? &(*above)[j] : nullptr;
            for (size_t k = 0;; ++k) {
                live |= p.prime(y);
                p.checkpoint();
                // exists y'. rho_s & (live | S) = (exists y'. rho_s & live) | (exists y'. rho_s & S).
                const bdd live_moves = bdd_appex(p.sys_trans, live, bddop_and, p.cube_next_out);
                bdd new_y = y, found = bddfalse;
                std::vector<bdd> xs(ni);
                for (size_t i = 0; i < ni; ++i) {
                    // nu X. cpre(live | (!J^e_i & X')), from its bound (else TRUE).
                    bdd x = bddtrue;
                    if (bound) {
                        const std::vector<bdd>& round = (*bound)[std::min(k, bound->size() - 1)];
                        x = round[first && !start.env_goal.empty() ? start.env_goal[i] : i];
                    }
                    for (;;) {
                        const bdd stay = bdd_appex(p.sys_trans, p.prime(x) & not_env_goal[i], bddop_and, p.cube_next_out);
                        const bdd next_x = bdd_appall(p.env_trans, live_moves | stay, bddop_imp, p.cube_next_in) & x;
                        if (next_x == x) break;
                        x = next_x;
                        p.checkpoint();
                    }
                    new_y |= x;
                    if (keep_paths) found |= p.sys_trans & (live | (p.prime(x) & not_env_goal[i]));
                    xs[i] = x;
                }
                current[j].push_back(std::move(xs));
                const bool done = new_y == y;
                y = new_y;
                out.distance[j].push_back(y);
                if (keep_paths) out.paths[j].push_back(found);
                if (!p.sifted_first_layer) {
                    // As solve_gr1: the order sifted for the transition relations alone can
                    // be poor for the iterates; sift once more when the first layer exists.
                    p.sifted_first_layer = true;
                    p.checkpoint(true);
                }
                if (done) break;
            }
            next_z &= y;
            // next_z stays above W (Z_m >= W and F is monotone), and the initial condition
            // is monotone in the set: once it fails here it fails for W.
            if (stop_if_lost && !p.standard_initial(next_z)) {
                out.winning = next_z;
                out.complete = false;
                out.lost_at_goal = static_cast<int>(j);
                out.distance.clear();
                out.paths.clear();
                return out;
            }
        }
        previous = std::move(current);
        above = &previous;
        first = false;
        if (next_z == z) break;
        z = next_z;
    }
    out.winning = z;
    out.x = std::move(previous);
    return out;
}

}  // namespace gk
