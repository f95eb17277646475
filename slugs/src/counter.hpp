// Environment counterstrategies for unrealizable specifications.
#pragma once

#include <ostream>

#include "game.hpp"

namespace gk {

/// The environment's winning region and its memorised layers, from the dual fixpoint
/// (the negation of the system's, Bloem et al. JCSS 2012 Sec. 4; Koenighofer, Hofferek,
/// Bloem, "Debugging formal specifications", STTT 2013):
///
///   E = mu Z. \/_j nu Y. /\_i mu X. epre( (!J^s_j | Z') & Y' & (J^e_i | X') )
///   epre(T) = exists x'. (rho_e & forall y'. (rho_s -> T))
///
/// `z[l]` is the l-th Z iterate (z[0] = FALSE, z.back() = E); `y[l][j]` the nu Y value
/// computed from z[l]; `x[l][j][i]` the increasing mu X iterates (x[..][0] = FALSE) of the
/// last nu Y iteration. With `keep_final_layer`, y and x also hold the layer computed from
/// z.back() itself (the iteration that finds the fixpoint), so y.size() == z.size(): SLUGS's
/// counterstrategy shell reads the moves memorised there too.
struct EnvSolution {
    std::vector<bdd> z;
    std::vector<std::vector<bdd>> y;
    std::vector<std::vector<std::vector<std::vector<bdd>>>> x;
};

EnvSolution solve_env(Game& g, bool keep_final_layer = false);

/// Writes an explicit environment strategy in SLUGS's counterstrategy text format:
/// `State N with rank (i,j) -> <a:0, b:1, c:0>` then `\tWith successors : 3, 4`, where i is
/// the environment goal pursued and j the system goal being prevented; a state in which the
/// system has no legal move (a deadlock forced by the environment) lists the inputs only
/// and is followed by `\tWith no successors.`. States are numbered breadth-first from the
/// initial states (lexicographic order); the environment picks the smallest next input
/// that forces a deadlock, else the smallest that makes progress; successors follow the
/// system's legal answers in lexicographic order. Returns the number of states.
long write_counterstrategy(const Game& g, const EnvSolution& env, bool robotics, std::ostream& out);

}  // namespace gk
