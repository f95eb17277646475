// Symbolic (BDD) strategies: --symbolicStrategy and --simpleSymbolicStrategy, written as
// DDDMP text files (the format of CUDD's dddmp library, which SLUGS uses).
#pragma once

#include <ostream>
#include <string>

#include "game.hpp"
#include "preferred.hpp"

namespace gk {

/// For each goal j, the positional strategy of the preferred sets as one relation over
/// (x, y, x', y'): for every state and next input (any, not only those rho_e allows), all
/// moves of the first set of j that has a move for them (SLUGS's construction).
std::vector<bdd> positional_strategies(const Game& g, const PreferredMoves& pm);

/// Writes the symbolic strategy to `out` (main.cpp's output stream: OUTPUT through its
/// temporary file, docs/slugs.md "The output file"). The goal pursued is a binary counter over new
/// variables `_jx_b0, _jx_b1, ...` (b0 least significant; one bit for each power of two up
/// to the number of goals, as SLUGS counts them), appended after the game's variables.
///  - `simple` (--simpleSymbolicStrategy): the counter has next-step copies `_jx_bk'`; the
///    relation is  OR_j [j] & S_j & ( (J^s_j & [j+1 mod n]') | (!J^s_j & [j]') ).
///  - otherwise (--symbolicStrategy): one more variable `strat_type`; the relation is
///    OR_j [j] & S_j & (!strat_type | J^s_j)  (strat_type = 1: a transition that reaches
///    goal j and may switch to the next goal).
/// The header lists the number of goals and the variable numbers with their names (inputs
/// prefixed `in_` in the simple form), as LTLMoP's BDD strategy reader expects.
/// A failed write sets the stream's badbit (which main.cpp's stream throws on).
void write_symbolic_strategy(Game& g, const PreferredMoves& pm, bool simple, std::ostream& out);

/// Writes `f` as a DDDMP-2.0 text dump (mode A, variable ids, CUDD's complement-edge form:
/// only the 1 terminal, else-arcs possibly complemented) with `names[v]` for BDD variable v.
void write_dddmp(const bdd& f, const std::vector<std::string>& names, std::ostream& out);

}  // namespace gk
