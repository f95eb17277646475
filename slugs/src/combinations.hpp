// The option combinations SLUGS permits (its main.cpp has a fixed list; a combination not
// in it gives "Error: the chosen option combination is not permissible.").
#pragma once

#include <string>

#include "options.hpp"

namespace gk {

/// Empty when SLUGS accepts the combination of `o`, else why it does not. The rules
/// (equivalent to SLUGS a188d83's list, restricted to the options implemented here):
///  - each analysis stands alone; --restrictToReachableStates only with --analyzeInitialPositions;
///  - at most one output: --explicitStrategy (with --jsonOutput and/or --simpleRecovery),
///    --extractExplicitPermissiveStrategy, --symbolicStrategy or --simpleSymbolicStrategy
///    (with --simpleRecovery), --interactiveStrategy (not with --sysInitRoboticsSemantics),
///    --counterStrategy (only with --sysInitRoboticsSemantics);
///  - --biasForAction and --sysInitRoboticsSemantics go with any of these but the counterstrategy.
/// --fixedPointRecycling is left out of the check: recycling is always on here, so it
/// changes nothing (SLUGS refuses it together with --biasForAction or --counterStrategy).
std::string combination_error(const Options& o);

}  // namespace gk
