// --interactiveStrategy: SLUGS's command shell for exploring a strategy step by step.
#pragma once

#include <istream>
#include <ostream>

#include "game.hpp"
#include "preferred.hpp"

namespace gk {

/// Reads commands (one per line, case-insensitive; prompt `> `) until QUIT, EXIT or the end
/// of the input, for a realizable game with preferred sets `pm`. Values are read as
/// whitespace-separated tokens after the command, as SLUGS reads them. Commands (SLUGS's):
///  - STARTPOS: the smallest winning initial position (` - name: 0/1` per bit), made current;
///  - SETPOS: asks for every unprimed bit, makes it current;
///  - CHECKTRANS: asks for a position and a next position; says whether the position is
///    winning, whether the step satisfies ENV_TRANS and SYS_TRANS, which goals it fulfils and
///    for which goals it is a move of the strategy;
///  - MOVE: asks for a goal number and the next inputs; answers with the strategy's smallest
///    next outputs (` - name = v`) and moves on;
///  - XMAKETRANS `bits`: for the next inputs (a 0/1 string), the strategy's step from the
///    current position (for the goal pursued; `ERROR` if the inputs are not allowed); prints
///    the new position as a 0/1 string (inputs, then outputs) and `,goal`;
///  - XMAKETRANSRANDOM `bits`: as XMAKETRANS, with the next outputs chosen among the
///    strategy's moves by glibc's unseeded rand() (bit by bit, as SLUGS; seeded_random.hpp);
///  - XGETINIT: the smallest winning initial position as `bits,0`; XPRINTINPUTS,
///    XPRINTOUTPUTS: the names; XGETNOFLIVENESSPROPERTIES: the numbers of environment and
///    system goals;
///  - XCOMPLETEINIT `bits` (0/1/. per bit): completes the forced bits to a winning initial
///    state, a letter per bit saying what fixed it (or FAILASSUMPTIONS, FAILGUARANTEES and a
///    completion, FORCEDNONWINNING); it does not change the current position;
///  - XSTRATEGYTRANSITION `state` `bits` `a` `g`: the same for the strategy's move from
///    `state` for guarantee g, then the assumption and guarantee numbers moved on.
/// Returns 0 (the exit status).
int run_interactive(const Game& g, const PreferredMoves& pm, std::istream& in, std::ostream& out);

/// The same shell for an unrealizable game, over the ENVIRONMENT's counterstrategy, as
/// SLUGS opens it: the winning region is the environment's (counter.hpp's fixpoint), and
/// the positional strategies are the environment's, one for each liveness assumption (the
/// moves over x, y, x' memorised by that fixpoint; see interactive.cpp), indexed by the
/// guarantee numbers where SLUGS does so (CHECKTRANS, MOVE, XMAKETRANSRANDOM) and by the
/// assumption number in XSTRATEGYTRANSITION. MOVE's outputs are the smallest (the
/// environment's moves leave them free); XMAKETRANSRANDOM draws them from the coins.
/// XMAKETRANS is refused (exit status 1, as SLUGS). XCOMPLETEINIT and XSTRATEGYTRANSITION
/// apply the environment's winning region (strategy) before theta_s (rho_s), so their
/// letters 's'/'S' and 'g'/'G' come in the other order; an XCOMPLETEINIT without winning
/// states is FAILGUARANTEES (and a completion within theta_e) when nothing was forced.
/// XGETINIT without a winning initial state prints the empty position (all zeros) as SLUGS.
int run_counter_interactive(Game& g, std::istream& in, std::ostream& out);

}  // namespace gk
