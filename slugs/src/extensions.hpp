// SLUGS's extensions beyond plain strategies and counterstrategies: --simpleRecovery,
// --biasForAction, --extractExplicitPermissiveStrategy, the symbolic strategies, the
// interactive strategy and the analyses (docs/slugs.md, "Coverage of SLUGS's options").
#pragma once

#include <ostream>

#include "game.hpp"
#include "gr1.hpp"
#include "options.hpp"

namespace gk {

/// What the extension needs from solve_gr1 (kept layers, no early exit).
void adjust_solve_options(const Options& opts, SolveOptions& sopts);

/// Whether the run prints SLUGS's verdict line (the analyses do not).
bool prints_verdict(const Options& opts);

/// Whether the extension replaces the main synthesis, as SLUGS's analyses do (their
/// execute() never calls SLUGS's checkRealizability before its own games): the assumption
/// analyses and the abstract winning trace solve their own games and read neither the
/// verdict nor the winning region of solve_gr1, so main() skips it for them.
bool replaces_synthesis(const Options& opts);

/// Runs the extension `opts` selects after solve_gr1 gave `res` (the verdict line is already
/// printed). Text for the output file (or standard output) goes to `text`, with `write` set;
/// files the extension writes itself (a BDD dump) are written here. Returns the exit status.
int run_extension(Game& g, Gr1Result& res, const Options& opts, std::ostream& text, bool& write);

}  // namespace gk
