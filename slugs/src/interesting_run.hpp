// --computeInterestingRunOfTheSystem: a run of 100 steps in which both players pursue their
// liveness goals, printed as SLUGS's table (docs/slugs.md, "The interesting run").
#pragma once

#include <ostream>

#include "game.hpp"
#include "preferred.hpp"

namespace gk {

/// Writes SLUGS's interesting run for the game `g` with the preferred sets `pm` of the
/// standard fixpoint (Z = pm.winning, realizable or not) to `out`.
///
/// The system plays S_j, the positional strategy of goal j (symbolic.hpp), and moves on
/// to goal j+1 (mod the number of goals) on a transition inside J^s_j. The environment
/// plays E_i for its goal i, which first keeps away from deadlock:
///   D = nu D. exists x'. N(D),   N(D) = rho_e & forall y'. (rho_s -> D')
/// (N = N(D) at the fixpoint: inputs after which every answer of the system stays in D),
/// then works towards J^e_i by the attractor
///   A_0 = FALSE,  M_{k+1} = forall y'. (rho_s -> (J^e_i | A_k') & N),  A_{k+1} = exists x'. M_{k+1}
///   E_i = OR_k (A_{k+1} & !A_k & M_{k+1})  |  !A.
/// From the smallest state of Z & theta_e & theta_s (lexicographic, first bit most
/// significant), each step takes T = s & rho_e & S_j & E_i, an edge of T and, independently,
/// the next state from the successors of T, each chosen bit by bit (inputs, then outputs)
/// with glibc's unseeded rand() as SLUGS does (seeded_random.hpp); the run stops after 100
/// steps or when T is empty (the last row then says which side loses). Columns: the goal
/// pursued ('+' when the step's edge is strictly inside the goal, SLUGS's test: an empty
/// edge fulfils every goal but FALSE), then the inputs and outputs (integers of the
/// structured compiler, `x@0.min.max`, `x@1`, ..., as `x=value`). When no initial state is
/// winning, prints SLUGS's one-line message instead. Throws SpecError for bit names with '@'
/// that do not follow the structured compiler's pattern.
void write_interesting_run(const Game& g, const PreferredMoves& pm, std::ostream& out);

}  // namespace gk
