// --analyzeSafetyLivenessInteraction: how the four parts of a specification (safety and
// liveness, of the assumptions and of the guarantees) interact (SLUGS's analysis of that
// name; docs/slugs.md, "The assumption analyses").
#pragma once

#include <ostream>

#include "game.hpp"

namespace gk {

/// Writes SLUGS's report on `g` to `out`:
///  1. The realizability matrix: for each of the 16 ways of keeping (+) or dropping (-)
///     rho_e, the J^e, rho_s and the J^s (a dropped part is TRUE; dropped goals are the
///     single goal TRUE), whether the game is realizable in the standard semantics
///     (forall x. theta_e -> exists y. theta_s & W) and in the robotics one
///     (theta_e & theta_s -> W).
///  2. When the full specification is unrealizable in either semantics: whether a
///     non-strict implication helps. A new output f ("safetyGuaranteesFailed") records a
///     past violation of rho_s: rho_s is replaced by f' <-> (!rho_s | f) and the goal !f'
///     is added; theta_s leaves f free.
///  3. With rho_e and rho_s only (no goals), when the standard semantics is realizable: the
///     first round k of the least fixpoint A_0 = FALSE, A_{k+1} = A_k | cpre(A_k') (the
///     positions from which the system forces the environment into a dead end, one with no
///     legal next input) at which A_k meets the initial condition; when it is unrealizable,
///     the dual for the environment, E_{k+1} = E_k | exists x'. rho_e & forall y'.
///     (!rho_s | E_k'), stopping at the first round with exists x. forall y. !theta_s |
///     (theta_e & E_k), and whether E meets theta_e & theta_s at all.
void analyze_safety_liveness(Game& g, std::ostream& out);

}  // namespace gk
