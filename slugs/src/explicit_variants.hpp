// Explicit strategies from preferred transition sets: with --simpleRecovery, with
// --biasForAction (through its sets), and the permissive strategy
// (--extractExplicitPermissiveStrategy).
#pragma once

#include <ostream>

#include "game.hpp"
#include "preferred.hpp"

namespace gk {

struct ExplicitMode {
    bool json = false;        ///< SLUGS's JSON layout instead of its text layout
    bool recovery = false;    ///< --simpleRecovery
    bool permissive = false;  ///< --extractExplicitPermissiveStrategy (text only)
};

/// Writes the explicit strategy of SLUGS's --explicitStrategy (with `mode.recovery`,
/// --simpleRecovery) or of --extractExplicitPermissiveStrategy, from the preferred sets
/// `pm`. Returns the number of nodes.
///
/// Nodes are (state, rank j), numbered breadth-first; states and moves are enumerated in
/// declaration order of the bits (inputs, then outputs; 0 before 1), never in BDD order.
///  - Deterministic strategy for goal j (SLUGS's construction): for a state and a next
///    input, the first preferred set of j with a move for that input gives the moves; the
///    system takes the smallest output among them. Successors follow the next inputs in
///    lexicographic order: those rho_e allows, or with recovery every input for which some
///    set offers a move (so a violation of the environment's safety assumption is
///    answered whenever the system can stay in Z). Initial nodes: every state of
///    Z & theta_e & theta_s (with recovery Z & theta_s), rank 0.
///  - Permissive strategy for goal j: from a state the preferred sets of j are collected
///    in order up to and including the first one after which every input rho_e allows has
///    a move; every (input, output) of their union that rho_e allows is a successor.
///    Initial nodes: every state of Z, rank 0. Text layout:
///    `State N with rank R`, then `a:0, b:1`, then one successor number per line, then an
///    empty line.
/// The rank moves past every goal the transition fulfils, cyclically (one lap at most).
long write_explicit_from_preferred(const Game& g, const PreferredMoves& pm, const ExplicitMode& mode, std::ostream& out);

}  // namespace gk
