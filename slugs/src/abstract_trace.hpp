// --computeAbstractWinningTrace: SLUGS's abstract traces of the safety game, one in which the
// environment forces a violation of the guarantees in finite time, and one in which the
// system forces a violation of the assumptions (docs/slugs.md, "The abstract winning trace").
#pragma once

#include <ostream>

#include "game.hpp"

namespace gk {

/// Writes SLUGS's two tables for `g` to `out`: first the environment's ("Abstract
/// countertrace:"), then the system's ("Abstract trace:"). Liveness plays no part. For the
/// environment, the attractor to a system deadlock
///   W_0 = FALSE,  W_{k+1} = W_k | exists x'. (rho_e & forall y'. (rho_s -> W_k'))
/// is iterated until some initial input leaves every initial output in W & theta_e
/// (exists x. forall y. theta_s -> theta_e & W); for the system, the attractor to an
/// environment deadlock
///   W_{k+1} = W_k | forall x'. (rho_e -> exists y'. (rho_s & W_k'))
/// until forall x. exists y. theta_e -> theta_s & W. If the side cannot reach that, its
/// table is left out. Else the trace starts at the smallest state of theta_e & theta_s & W
/// (none: SLUGS's "There is no strategy ..." line) and its rounds are W_{r-1}, ..., W_0,
/// each narrowed, from the last round back to the first and repeatedly until nothing
/// changes, by fixing one bit at a time (1, then 0) whenever the predecessor of the
/// narrowed set still contains the round before. In the environment's trace the last
/// round becomes the smallest next input that forces a deadlock from all of the round
/// before. Each cell prints 0, 1, '*' (either) or X (empty); integers of the structured
/// compiler print as one value or '*'.
void write_abstract_traces(const Game& g, std::ostream& out);

}  // namespace gk
