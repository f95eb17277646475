// GR(1) realizability: the Piterman-Pnueli-Sa'ar triple fixpoint for the system player.
#pragma once

#include <vector>

#include "game.hpp"

namespace gk {

struct SolveOptions {
    bool robotics_semantics = false;  ///< --sysInitRoboticsSemantics
    bool recycling = false;           ///< --fixedPointRecycling
    bool keep_layers = false;         ///< memorise the Y/X layers for strategy extraction
    bool early_exit = true;           ///< stop as soon as the initial condition fails
    bool verbose = false;             ///< progress on stderr
    bool sift_first_layer = true;     ///< sift the order once the first Y layer exists
    /// The caller reads the result at reachable states only: the verdict (the initial
    /// condition reads initial states) and, with keep_layers, the explicit strategy of
    /// strategy.cpp (Z at the initial states, Z and the layers at the successors of the states
    /// it visits, all reachable), not an analysis. The iterates may then be exact on the
    /// reachable states only (FusedCpre, and targets simplified to those), so
    /// Gr1Result::winning and the layers are exact there and arbitrary elsewhere.
    bool reachable_only = false;
};

/// The system's side of a game: theta_s, rho_s and the goals J^s_j (never empty). The
/// Game's own, or those of a sub-specification (the core search of core.cpp keeps the
/// assumptions and drops guarantees).
struct Guarantees {
    bdd init, trans;
    std::vector<bdd> goals;
    /// The Game's own theta_s, rho_s and J^s.
    static Guarantees of(const Game& g) { return Guarantees{g.sys_init, g.sys_trans, g.sys_goals}; }
};

/// Known bounds on the winning region W of the game being solved: `z_start` >= W (nu Z
/// starts there instead of TRUE) and `y_floor` <= W, a set from which the system wins
/// (every mu Y starts there instead of FALSE). Sound for any bounds, since the iterates
/// stay between the fixpoints (core.cpp derives them from sub- and super-specifications).
struct FixpointBounds {
    bdd z_start = bddtrue;
    bdd y_floor = bddfalse;
};

/// The memorised layers of the middle (mu Y) fixpoint for one system goal j, in the last
/// iteration of the outer fixpoint (Bloem et al., JCSS 2012, Sec. 5): layer k was computed
/// from `y_below[k]` (the Y value before it; FALSE for k = 0) and has one inner value
/// `x[k][i]` per environment goal i.
struct GoalLayers {
    std::vector<bdd> y_below;
    std::vector<std::vector<bdd>> x;
};

/// Result of solving the game for the system.
struct Gr1Result {
    bool realizable = false;
    bool complete = false;             ///< the winning region was computed to its fixpoint
    bdd winning;                       ///< Z (over unprimed bits); an over-approximation if !complete
    std::vector<GoalLayers> layers;    ///< per system goal (keep_layers only)
    int outer_iterations = 0;
    long cpre_calls = 0;               ///< inner (nu X) iterations, for profiling
    int failed_goal = -1;              ///< with early_exit: the system goal j after whose mu Y the initial condition failed
};

/// rho_s = A & B with A = exists y'. rho_s (the part that constrains no primed output: on
/// the belief specs the collision rules, over x, y, x') and B = rho_s restricted to A
/// (bdd_simplify: B agrees with rho_s wherever A holds), used only when B is smaller than
/// rho_s; otherwise A = TRUE and B = rho_s. Since A does not mention y',
///   exists y'. (rho_s & T) = A & exists y'. (B & T),  forall y'. (rho_s -> T) = !A | forall y'. (B -> T).
struct TransFactors {
    bdd a = bddtrue, b;
    bool factored = false;
    int a_nodes = 0, b_nodes = 0;  ///< node counts of the candidate A and B (for --verbose)
};
/// The factors of `trans` (a rho_s over x, y, x', y'), see TransFactors.
TransFactors factor_sys_trans(const Game& g, const bdd& trans);

/// Solves the game (Piterman, Pnueli, Sa'ar, VMCAI 2006; Bloem et al., JCSS 2012, eq. (6)):
///
///   W = nu Z. /\_j mu Y. \/_i nu X. cpre( (J^s_j & Z') | Y' | (!J^e_i & X') )
///   cpre(T) = forall x'. (rho_e -> exists y'. (rho_s & T))
///
/// Goals are read on transitions (they may use primed bits), as SLUGS does. X is
/// restricted below Z (sound: at the fixpoint every Y_j equals Z), which lets the mu Y
/// loop stop as soon as Y reaches Z. With `recycling`, each nu X starts from its value in
/// the previous Z iteration (an upper bound, since Z only shrinks).
Gr1Result solve_gr1(Game& g, const SolveOptions& opts);

/// The same fixpoint with the system's side `sys` in place of the Game's (the assumptions
/// are the Game's), started from `bounds`. When `bounds.z_start` already fails the initial
/// condition (with early_exit), returns at once: unrealizable, not complete, Z = z_start.
Gr1Result solve_gr1(Game& g, const Guarantees& sys, const SolveOptions& opts, const FixpointBounds& bounds);

/// Whether the winning region `w` satisfies the initial condition: standard semantics
/// forall x. theta_e -> exists y. theta_s & w; robotics semantics theta_e & theta_s -> w.
bool initial_condition_holds(const Game& g, const bdd& w, bool robotics);
/// The same with `sys_init` in place of the Game's theta_s.
bool initial_condition_holds(const Game& g, const bdd& sys_init, const bdd& w, bool robotics);

}  // namespace gk
