// The ordered "preferred transition sets" from which strategies are extracted, for the
// standard fixpoint and for --biasForAction.
#pragma once

#include <vector>

#include "game.hpp"
#include "gr1.hpp"

namespace gk {

/// One preferred transition set for system goal j, over (x, y, x', y'):
///   rho_s & ( (J^s_j & Z') | reach' | (!J^e_i & stay') )
/// with `reach` and `stay` over unprimed bits (stored primed here), `env_goal` = i, or -1
/// when there is no stay part. The transition sets of goal j are taken in their order: a
/// strategy for j prefers the first set that offers a move (Bloem et al., JCSS 2012, Sec. 5).
struct PreferredSet {
    bdd reach_primed;
    int env_goal = -1;
    bdd stay_primed;
};

/// The preferred sets of every goal, and the winning region Z they were computed for.
struct PreferredMoves {
    bdd winning;
    std::vector<bdd> goal_and_z;                  ///< J^s_j & Z', per goal
    std::vector<std::vector<PreferredSet>> sets;  ///< per goal j, in order of preference

    /// The set as one BDD over (x, y, x', y'), without rho_s.
    bdd target(const Game& g, size_t j, const PreferredSet& s) const;
};

/// The sets of the standard fixpoint, from the layers solve_gr1 kept in its last outer
/// iteration (`res` complete, keep_layers): for each layer k and environment goal i
/// (k outer, i inner), reach = Y_{k-1}, stay = X_{k,i}; last, the layer that confirms the
/// mu Y fixpoint, reach = Z (it only matters for moves after an assumption violation,
/// i.e. for --simpleRecovery).
PreferredMoves standard_preferred(const Game& g, const Gr1Result& res);

/// The sets of --biasForAction for the winning region `winning` (SLUGS's semantics: the
/// last iteration of the outer fixpoint, recomputed once with Z = winning). In each
/// iteration of mu Y, before the nu X of each environment goal, a least fixpoint
///   B_0 = Y,  B_{m+1} = cpre( (J^s_j & Z') | Y' | B_m' )
/// contributes one set per iterate (reach = Y | B_m, no stay part): moves that make
/// progress towards goal j without relying on an environment goal come first. The next Y
/// is B_final | X_1 | ... | X_n.
PreferredMoves bias_preferred(Game& g, const bdd& winning);

}  // namespace gk
