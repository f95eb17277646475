// GR(1) realizability (see gr1.hpp for the fixpoint formula).
#include "gr1.hpp"

#include <cstdio>
#include <ctime>
#include <string>

#include "resources.hpp"

namespace gk {

bool initial_condition_holds(const Game& g, const bdd& sys_init, const bdd& w, bool robotics) {
    if (robotics) return bdd_imp(g.env_init & sys_init, w) == bddtrue;
    bdd some_output = bdd_appex(sys_init, w, bddop_and, g.cube_cur_out);
    return bdd_appall(g.env_init, some_output, bddop_imp, g.cube_cur_in) == bddtrue;
}

bool initial_condition_holds(const Game& g, const bdd& w, bool robotics) {
    return initial_condition_holds(g, g.sys_init, w, robotics);
}

TransFactors factor_sys_trans(const Game& g, const bdd& trans) {
    TransFactors f;
    f.b = trans;
    const bdd a = bdd_exist(trans, g.cube_next_out);
    if (a == bddtrue) {
        f.a_nodes = 0, f.b_nodes = bdd_nodecount(trans);
        return f;
    }
    const bdd b = bdd_simplify(trans, a);
    f.a_nodes = bdd_nodecount(a), f.b_nodes = bdd_nodecount(b);
    // Only when B is smaller than rho_s: on the paper's fine spec the restrict grows it
    // (8,785 nodes from 8,065; A 5,312) and the factored fixpoint was slower.
    if (f.b_nodes < bdd_nodecount(trans)) f.a = a, f.b = b, f.factored = true;
    return f;
}

Gr1Result solve_gr1(Game& g, const SolveOptions& opts) {
    return solve_gr1(g, Guarantees::of(g), opts, FixpointBounds());
}

Gr1Result solve_gr1(Game& g, const Guarantees& sys, const SolveOptions& opts, const FixpointBounds& bounds) {
    Gr1Result res;
    const size_t nj = sys.goals.size(), ni = g.env_goals.size();
    if (opts.early_exit && bounds.z_start != bddtrue &&
        !initial_condition_holds(g, sys.init, bounds.z_start, opts.robotics_semantics)) {
        res.winning = bounds.z_start;
        return res;
    }

    // rho_s = A & B with A = exists y'. rho_s (the part that constrains no primed output:
    // on the belief specs the collision rules, over x, y, x') and B = rho_s restricted to A
    // (bdd_simplify: B agrees with rho_s wherever A holds). Since A does not mention y',
    //   exists y'. (rho_s & T) = A & exists y'. (B & T),
    // and since forall x' distributes over the conjunction,
    //   cpre(T) = forall x'. (rho_e -> A) & forall x'. (rho_e -> exists y'. (B & T)).
    // The first factor, safe_a, is computed once; every nu X starts inside it, so each
    // step needs only the second, whose operand no longer carries A.
    bdd trans_b = sys.trans, safe_a = bddtrue;
    {
        const TransFactors f = factor_sys_trans(g, sys.trans);
        if (f.factored) {
            trans_b = f.b;
            safe_a = g.forall_env(f.a);
        }
        if (opts.verbose)
            std::fprintf(stderr, "[gr1] rho_s %d nodes = A %d nodes & B %d nodes (%s); forall x'. (rho_e -> A) %d nodes\n", bdd_nodecount(sys.trans),
                         f.a_nodes, f.b_nodes, f.factored ? "factored" : "not factored", bdd_nodecount(safe_a));
    }
    // rho_s & !J^e_i, the transitions that stay in X without the environment goal (its B part).
    std::vector<bdd> sys_trans_not_goal(ni);
    std::vector<bool> never_stays(ni);
    for (size_t i = 0; i < ni; ++i) {
        never_stays[i] = (sys.trans & !g.env_goals[i]) == bddfalse;
        sys_trans_not_goal[i] = trans_b & !g.env_goals[i];
    }
    // A goal J^e_i over unprimed bits only (our belief specs: "the robot moves or the
    // obstacle is away", read in the current state) leaves the universal step:
    //   cpre(reach | (!J^e_i & X')) = J^e_i ? forall x'. (rho_e -> M)
    //                                       : forall x'. (rho_e -> M | exists y'. (B & X'))
    // with M = reach_moves, because J^e_i depends on neither x' nor y'. The first branch is
    // the same for every i and every X step of a Y layer, so it is computed once per layer.
    std::vector<bool> goal_current(ni, false);
    for (size_t i = 0; i < ni; ++i) goal_current[i] = bdd_exist(g.env_goals[i], g.cube_next) == g.env_goals[i];

    // Recycling bounds a nu X by its value in the previous Z iteration, which saves inner
    // iterations. When no environment goal can be stayed in (every J^e_i is TRUE under
    // rho_s, as on the paper's fine spec, which has no ENV_LIVENESS), each nu X is one cpre
    // with no iteration to save, and intersecting with the bound gives the same BDD, so the
    // layers are not kept: on the fine spec they were most of the live nodes when the
    // variable order was sifted (a 22 s sifting of 290K nodes; docs/slugs.md, fifth round).
    // Only with one system goal: on evasion-64 (two goals) the sifting in goal 0, without
    // the stored layers in view, found an order that made the rest 1.45x slower.
    bool stays_possible = false;
    for (size_t i = 0; i < ni; ++i) stays_possible = stays_possible || !never_stays[i];
    const bool recycle = opts.recycling && (stays_possible || nj > 1);
    // Recycled inner fixpoints: recycled[j][k][i] from the previous Z iteration;
    // recycled_final[j] says whether its last layer confirmed the Y fixpoint (then it bounds
    // every later layer too).
    std::vector<std::vector<std::vector<bdd>>> recycled(nj);
    std::vector<bool> recycled_final(nj, false);

    std::vector<GoalLayers> layers(opts.keep_layers ? nj : 0);

    // When every nu X is one cpre and the result is read at reachable states only, the
    // single-valued clusters of rho_e are quantified inside the relational product (game.hpp,
    // FusedCpre): the iterates are then exact on the reachable states only.
    FusedCpre fused;
    if (opts.reachable_only && !stays_possible && bounds.z_start == bddtrue && bounds.y_floor == bddfalse)
        fused = FusedCpre(g, trans_b, opts.verbose);
    // Targets are primed through prime_target: simplified to the inputs rho_e can move to,
    // which changes no cpre (see Game::prime_target) and shrinks what forall_env works on.
    // With the fused cpre only reachable successors are read, so the targets are simplified
    // to the reachable states within that range (on the fine spec the iterates then stay
    // several times smaller: 34 MB peak against 235 MB).
    const bdd care = fused.active() ? fused.reachable() & g.env_range : bddfalse;
    auto target = [&](const bdd& f) { return fused.active() ? g.prime(bdd_simplify(f, care)) : g.prime_target(f); };

    double t_moves = 0, t_stay = 0, t_forall = 0;  // CPU clock ticks, for --verbose
    bdd z = bounds.z_start;
    for (;;) {
        ++res.outer_iterations;
        // With the fused cpre, sift once more when Z iteration 2 starts, the first time the
        // targets carry a Z other than TRUE. Its operations produce fewer nodes per CPU second
        // (about 2.2 us a node on the fine spec, against 0.9-1.9 us elsewhere), so the
        // node-counted trigger (Game::checkpoint) no longer fires after the first layer: the
        // budget it sets there (11M nodes) outlasts the fixpoint's 9.6M. On the fine spec this
        // sifting makes the run 0.87x (docs/slugs.md, tenth round); other games are unchanged.
        if (fused.active() && res.outer_iterations == 2) g.checkpoint(true);
        bdd z_next = z;
        const bdd z_primed = target(z);
        for (size_t j = 0; j < nj; ++j) {
            set_phase("the realizability fixpoint (Z iteration " + std::to_string(res.outer_iterations) + ", system goal " + std::to_string(j) + ")");
            const bdd goal_and_z = sys.goals[j] & z_primed;
            std::vector<std::vector<bdd>> this_rec;
            bool this_final = false;
            if (opts.keep_layers) {
                layers[j].y_below.clear();
                layers[j].x.clear();
            }
            bdd y = bounds.y_floor & z;
            // Every target of this mu Y, goal_and_z | Y', lies between goal_and_z | Y_0' and
            // Z' (Y grows from Y_0 inside Z, and goal_and_z is within Z').
            if (fused.active()) fused.bound_targets(goal_and_z | target(y), z_primed);
            size_t layers_count = 0;
            for (size_t k = 0;; ++k, ++layers_count) {
                // Targets that do not depend on X: the goal inside Z, or a lower Y layer;
                // the states and next inputs from which the system can move there.
                const bdd reach = goal_and_z | target(y);
                g.checkpoint();
                double t0 = opts.verbose ? double(std::clock()) : 0;
                const bdd reach_moves = fused.active() ? bddfalse : bdd_appex(trans_b, reach, bddop_and, g.cube_next_out);  // (x, y, x'), without A
                if (opts.verbose) t_moves += double(std::clock()) - t0;
                std::vector<bdd> xs(ni);
                bdd y_next = y;
                bdd moves_only;  // forall x'. (rho_e -> reach_moves), once per layer (goal_current)
                bool have_moves_only = false;
                for (size_t i = 0; i < ni; ++i) {
                    bdd x = z & safe_a;
                    if (recycle && !recycled[j].empty()) {
                        if (k < recycled[j].size()) x &= recycled[j][k][i];
                        else if (recycled_final[j]) x &= recycled[j].back()[i];
                    }
                    if (never_stays[i]) {
                        ++res.cpre_calls;
                        double t1 = opts.verbose ? double(std::clock()) : 0;
                        x &= fused.active() ? fused.cpre(reach) : g.forall_env(reach_moves);
                        if (opts.verbose) t_forall += double(std::clock()) - t1;
                    } else {
                        for (;;) {
                            ++res.cpre_calls;
                            // cpre(reach | (!J^e_i & X')) =
                            //   forall x'. (rho_e -> (reach_moves | exists y'. rho_s & !J^e_i & X'))
                            double t1 = opts.verbose ? double(std::clock()) : 0;
                            bdd x_new;
                            if (goal_current[i]) {
                                if (!have_moves_only) moves_only = g.forall_env(reach_moves), have_moves_only = true;
                                bdd stay = bdd_appex(trans_b, g.prime_target(x), bddop_and, g.cube_next_out);
                                double t2 = opts.verbose ? double(std::clock()) : 0;
                                x_new = bdd_ite(g.env_goals[i], moves_only, g.forall_env(reach_moves | stay)) & x;
                                if (opts.verbose) t_stay += t2 - t1, t_forall += double(std::clock()) - t2;
                            } else {
                                bdd stay = bdd_appex(sys_trans_not_goal[i], g.prime_target(x), bddop_and, g.cube_next_out);
                                double t2 = opts.verbose ? double(std::clock()) : 0;
                                x_new = g.forall_env(reach_moves | stay) & x;
                                if (opts.verbose) t_stay += t2 - t1, t_forall += double(std::clock()) - t2;
                            }
                            if (x_new == x) break;
                            x = x_new;
                            g.checkpoint();
                        }
                    }
                    xs[i] = x;
                    y_next |= x;
                }
                if (opts.verbose && res.outer_iterations == 1 && (k % 5 == 0))
                    std::fprintf(stderr, "[gr1]   %.2f s cpu: layer %zu, %ld cpre, |Y| %d, |X0| %d, |moves| %d, live %d\n", cpu_seconds(), k,
                                 res.cpre_calls, bdd_nodecount(y_next), bdd_nodecount(xs[0]), bdd_nodecount(reach_moves), bdd_getnodenum());
                // The order chosen for the transition relations alone can be poor for the
                // fixpoint iterates (10x slower cpre on basicEvasion): sift again once the
                // first layer exists.
                if (opts.sift_first_layer && res.outer_iterations == 1 && j == 0 && k == 0) g.checkpoint(true);
                if (recycle) this_rec.push_back(xs);
                if (y_next == y) {
                    this_final = true;
                    break;
                }
                if (opts.keep_layers) {
                    layers[j].y_below.push_back(y);
                    layers[j].x.push_back(xs);
                }
                y = y_next;
                if (y == z) break;  // Y is bounded by Z: no further layer can add states
            }
            if (recycle) {
                recycled[j].swap(this_rec);
                recycled_final[j] = this_final;
            }
            z_next &= y;
            if (opts.verbose)
                std::fprintf(stderr, "[gr1] %.2f s cpu: Z iteration %d, goal %zu: %zu Y layers, %ld cpre so far, |Z| = %d nodes, table %d nodes, %d reorderings; cpu in moves %.1f s, stay %.1f s, forall %.1f s\n",
                             cpu_seconds(), res.outer_iterations, j, layers_count,
                             res.cpre_calls, bdd_nodecount(z_next), bdd_getnodenum(), g.reorderings, t_moves / CLOCKS_PER_SEC,
                             t_stay / CLOCKS_PER_SEC, t_forall / CLOCKS_PER_SEC);
            if (opts.early_exit && !initial_condition_holds(g, sys.init, z_next, opts.robotics_semantics)) {
                res.realizable = false;
                res.complete = false;
                res.winning = z_next;
                res.failed_goal = static_cast<int>(j);
                return res;
            }
        }
        if (z_next == z) break;
        z = z_next;
    }
    res.complete = true;
    res.winning = z;
    res.realizable = initial_condition_holds(g, sys.init, z, opts.robotics_semantics);
    res.layers.swap(layers);
    return res;
}

}  // namespace gk
