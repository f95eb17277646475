// Explicit-state strategy extraction for realizable specifications.
#pragma once

#include <ostream>

#include "game.hpp"
#include "gr1.hpp"

namespace gk {

/// Writes the explicit strategy of a realizable game in SLUGS's text format
/// (`State 0 with rank 0 -> <a:0, b:1>` / `\tWith successors : 1, 2`) or, with `json`,
/// SLUGS's JSON format. `res` must come from solve_gr1 with keep_layers and be complete.
/// Returns the number of states written.
///
/// Construction (Bloem et al., JCSS 2012, Sec. 5): for each system goal j, the memorised
/// layers give an ordered list of transition sets (layer k, environment goal i):
/// rho_s & ((J^s_j & Z') | Y_{k-1}' | (!J^e_i & X_{k,i}')); the strategy for j takes, for
/// each state and next input, the first set of that list offering a move. Nodes are
/// (state, rank j), numbered breadth-first from the initial states (every winning state
/// satisfying theta_e & theta_s, in lexicographic order of the bits); successors follow the
/// next inputs in lexicographic order, and for each input the system takes the smallest
/// allowed output valuation. The rank moves on past every goal the transition fulfils,
/// cyclically, as SLUGS does. Everything is enumerated in declaration order, never in the
/// BDD order, so the output is the same whatever the reordering did.
long write_explicit_strategy(const Game& g, const Gr1Result& res, bool json, std::ostream& out);

}  // namespace gk
