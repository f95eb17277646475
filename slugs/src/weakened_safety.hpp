// --computeWeakenedSafetyAssumptions: a weaker CNF of the safety assumptions that keeps the
// specification realizable (SLUGS's analysis of that name; docs/slugs.md, "The assumption
// analyses").
#pragma once

#include <ostream>

#include "game.hpp"

namespace gk {

/// Writes SLUGS's list of clauses for `g` to `out`. Variables v_0, v_1, ... are SLUGS's:
/// each declared bit in file order, unprimed then primed. R(A) says whether the game with
/// rho_e := A is realizable (standard semantics).
///  1. A := rho_e; for each primed input, then each unprimed output, then each unprimed
///     input v (in variable order): A := exists v. A whenever R(exists v. A).
///  2. CNF of A, clause by clause: c = the smallest assignment (v_0 first, 0 before 1) of
///     !A, widened by dropping each literal (in variable order) whose removal keeps c
///     inside !A; clause !c; A := A | c; until A is TRUE. Clauses are grouped by length.
///  3. From the longest clauses to the shortest (in order of finding within a length), a
///     clause is dropped when R(kept so far & all clauses after it) holds, kept otherwise.
///  4. Each kept clause, in lexicographic order of its literal vector (-1 < 0 < 1 per
///     variable), loses the literals that do not change P & N & rest, where P is the
///     conjunction of the clauses already shortened, rest the literals still after it or
///     committed, and N -- as SLUGS computes it -- the clause itself while other clauses
///     remain, else TRUE. A variable a clause does not mention counts as the literal !v.
///  5. The distinct shortened clauses, in that order: one line each, literals in variable
///     order written `v ` or `!v ` (primed names end in '), between
///     "# Simplified safety assumption CNF clauses:" and "# End of list".
/// `verbose`: each step's CPU seconds, games solved and live nodes on stderr.
void compute_weakened_safety(Game& g, std::ostream& out, bool verbose = false);

}  // namespace gk
