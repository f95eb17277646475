// --analyzeInitialPositions [--restrictToReachableStates]: how the winning region meets the
// initial conditions (SLUGS's analysis of the starting positions).
#pragma once

#include <ostream>

#include "game.hpp"

namespace gk {

/// Writes SLUGS's report for the winning region `winning` (complete fixpoint):
///  - counts of positions (valuations of the unprimed bits) within the variable limits L
///    (the INIT lines marked "## Variable limits: ", TRUE when none; with `reachable`,
///    intersected with the states reachable from theta_e & theta_s under rho_e & rho_s):
///    winning ones out of all, of those satisfying theta_e, theta_s, both; the initial
///    inputs allowed for the environment, and those from which every initial output
///    satisfying theta_s is losing. Counts are printed like C++ streams print doubles
///    (6 significant digits), each is the fraction of satisfying assignments of the set
///    times 2^(number of counted bits), as CUDD counts minterms.
///  - up to 7 cubes of each of: winning, non-winning, and these within theta_e, theta_s,
///    both, and winning positions from which ENV_TRANS allows no next input. A line is
///    ` - a !b c` (literals in declaration order; bits of an integer variable encoded by
///    SLUGS's structured compiler, `x@0.min.max`, `x@1`, ..., as `x=value`); a set covering
///    L is `- TRUE`, an empty one `--(none)`. The cubes are ours: the lexicographically
///    smallest remaining position, widened bit by bit (declaration order) while the cube
///    stays inside the set or outside L.
void analyze_initial_positions(const Game& g, const bdd& winning, bool reachable, std::ostream& out);

/// The BDD of formula node `root` of `spec` (unprimed/primed bits as in Game).
bdd formula_bdd(const Spec& spec, int root);

}  // namespace gk
