// Spec debugging (docs/slugs.md, "Explain mode"): minimal unrealizable cores over clause
// groups, vacuity of the assumptions and well-separation, for `gaitkeeper explain`.
#pragma once

namespace gk {

/// `slugs --explain GROUPS INPUT.slugsin [--verbose]`: reads the clause groups (one line
/// `SECTION INDEX GROUP` per grouped formula line; lines not listed are always in force)
/// and writes a line-oriented report on standard output (format in docs/slugs.md). Returns
/// the exit status (0 for any verdict, 1 on errors).
int explain_main(int argc, char** argv);

}  // namespace gk
